//! PNG renderings of the SVG figures, for viewers and documents that do not show SVG. Text is set
//! in DejaVu Sans, bundled (`assets/fonts`, its licence beside it), so a figure looks the same on
//! a machine without fonts.

use crate::error::{Error, Result, write_atomic};
use resvg::{tiny_skia, usvg};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The fonts: DejaVu Sans, also standing in for the figures' other families.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(include_bytes!("../../assets/fonts/DejaVuSans.ttf").to_vec());
            db.set_sans_serif_family("DejaVu Sans");
            Arc::new(db)
        })
        .clone()
}

/// Renders an SVG document to PNG bytes at its own size, on white.
pub fn render(svg: &str) -> std::result::Result<Vec<u8>, String> {
    render_with(svg, |_| {})
}

/// [`render`] over a raster image drawn first, placed by `transform` (its pixels to the
/// document's units), with its cells kept sharp.
pub fn render_over(
    svg: &str,
    under: &tiny_skia::Pixmap,
    transform: tiny_skia::Transform,
) -> std::result::Result<Vec<u8>, String> {
    render_with(svg, |p| {
        let paint = tiny_skia::PixmapPaint {
            quality: tiny_skia::FilterQuality::Nearest,
            ..Default::default()
        };
        p.draw_pixmap(0, 0, under.as_ref(), &paint, transform, None);
    })
}

fn render_with(
    svg: &str,
    under: impl FnOnce(&mut tiny_skia::PixmapMut),
) -> std::result::Result<Vec<u8>, String> {
    let options = usvg::Options {
        fontdb: fonts(),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| format!("SVG not readable: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width().max(1), size.height().max(1))
        .ok_or_else(|| format!("no image of {}x{} pixels", size.width(), size.height()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    under(&mut pixmap.as_mut());
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| format!("PNG not written: {e}"))
}

/// Writes `svg` to `path` and its rendering to the same path with `.png`, creating the directory.
pub fn save_svg_png(path: &Path, svg: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    write_atomic(path, svg.as_bytes())?;
    let png = render(svg).map_err(|m| Error::invalid(path, "-", m))?;
    write_atomic(&path.with_extension("png"), &png)
}
