//! A map's image: PGM and PPM (binary P5/P6 and ASCII P2/P3, 8- or 16-bit) read here, PNG through
//! the `png` crate (already built for the figures' PNGs). What a map needs of a pixel is its grey
//! shade and whether it is opaque; colour pixels are averaged over their channels, as ROS
//! map_server documents ("color_avg").

use crate::error::{Error, Result};
use std::path::Path;

/// The most cells an image may have: a 8192 x 8192 map, over 400 m on a side at 5 cm.
pub const MAX_CELLS: usize = 1 << 26;

/// An image as a map reads it, rows from the top as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct MapImage {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The largest sample value (255 for 8-bit images, 65535 for 16-bit; a PGM's maxval).
    pub maxval: u16,
    /// Each pixel's shade, 0 (black) to `maxval` (white): the mean of its colour channels.
    pub shade: Vec<f32>,
    /// Whether each pixel is fully opaque; `None` for an image without an alpha channel.
    pub opaque: Option<Vec<bool>>,
}

/// Reads a PGM, PPM or PNG image, told apart by their first bytes.
pub fn load(path: &Path) -> Result<MapImage> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode(&bytes, path)
}

/// Decodes an image's bytes; `path` names it in messages.
pub fn decode(bytes: &[u8], path: &Path) -> Result<MapImage> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        return png_image(bytes, path);
    }
    match bytes.get(..2) {
        Some(b"P2" | b"P3" | b"P5" | b"P6") => pnm(bytes, path),
        _ => Err(Error::invalid(
            path,
            "-",
            "not a PGM (P2/P5), PPM (P3/P6) or PNG image; expected one of these, as map_saver \
             writes (convert other formats to PNG)",
        )),
    }
}

fn check_size(width: usize, height: usize, path: &Path) -> Result<usize> {
    let cells = width
        .checked_mul(height)
        .filter(|&c| c > 0 && c <= MAX_CELLS);
    cells.ok_or_else(|| {
        Error::invalid(
            path,
            "header",
            format!(
                "{width} x {height} pixels; expected an image of 1 to {MAX_CELLS} pixels \
                 (8192 x 8192)"
            ),
        )
    })
}

/// The header tokens of a PNM file (magic, width, height, maxval), with `#` comments skipped, and
/// the offset just after the last one.
fn pnm_header(bytes: &[u8], path: &Path) -> Result<([usize; 3], usize)> {
    let mut at = 2;
    let mut nums = [0usize; 3];
    for (k, name) in ["width", "height", "maxval"].iter().enumerate() {
        loop {
            match bytes.get(at) {
                Some(b) if b.is_ascii_whitespace() => at += 1,
                Some(b'#') => {
                    while bytes.get(at).is_some_and(|&b| b != b'\n' && b != b'\r') {
                        at += 1;
                    }
                }
                _ => break,
            }
        }
        let start = at;
        while bytes.get(at).is_some_and(u8::is_ascii_digit) {
            at += 1;
        }
        let token = std::str::from_utf8(&bytes[start..at]).unwrap_or("");
        nums[k] = token.parse().map_err(|_| {
            Error::invalid(
                path,
                format!("header.{name}"),
                "missing or not a whole number; expected a header `P5 WIDTH HEIGHT MAXVAL`",
            )
        })?;
        if k < 2 && !bytes.get(at).is_some_and(u8::is_ascii_whitespace) {
            return Err(Error::invalid(
                path,
                format!("header.{name}"),
                "not followed by a blank; expected a header `P5 WIDTH HEIGHT MAXVAL`",
            ));
        }
    }
    Ok((nums, at))
}

fn pnm(bytes: &[u8], path: &Path) -> Result<MapImage> {
    let binary = matches!(&bytes[..2], b"P5" | b"P6");
    let channels = if matches!(&bytes[..2], b"P3" | b"P6") {
        3
    } else {
        1
    };
    let ([width, height, maxval], end) = pnm_header(bytes, path)?;
    let cells = check_size(width, height, path)?;
    let maxval = u16::try_from(maxval)
        .ok()
        .filter(|&m| m > 0)
        .ok_or_else(|| {
            Error::invalid(
                path,
                "header.maxval",
                format!("{maxval}; expected 1 to 65535"),
            )
        })?;
    let samples = cells * channels;
    let values: Vec<u16> = if binary {
        // Exactly one blank ends the header; the samples follow, big-endian when 16-bit.
        if !bytes.get(end).is_some_and(u8::is_ascii_whitespace) {
            return Err(Error::invalid(
                path,
                "header.maxval",
                "not followed by a blank; expected a header `P5 WIDTH HEIGHT MAXVAL`",
            ));
        }
        let data = &bytes[end + 1..];
        let size = if maxval > 255 { 2 } else { 1 };
        if data.len() != samples * size {
            return Err(Error::invalid(
                path,
                "pixels",
                format!(
                    "{} bytes of pixels; the header's {width} x {height} pixels of {channels} \
                     sample(s) of {size} byte(s) need exactly {}: the header and the data disagree \
                     on the image's size",
                    data.len(),
                    samples * size
                ),
            ));
        }
        if size == 2 {
            data.chunks_exact(2)
                .map(|c| u16::from_be_bytes([c[0], c[1]]))
                .collect()
        } else {
            data.iter().map(|&b| u16::from(b)).collect()
        }
    } else {
        let text = &bytes[end..];
        let mut values = Vec::with_capacity(samples);
        for token in text
            .split(u8::is_ascii_whitespace)
            .filter(|t| !t.is_empty())
        {
            if token.starts_with(b"#") {
                return Err(Error::invalid(
                    path,
                    "pixels",
                    "a comment among the pixel values; expected only numbers after the header",
                ));
            }
            let v: Option<u16> = std::str::from_utf8(token).ok().and_then(|s| s.parse().ok());
            match v {
                Some(v) if values.len() < samples => values.push(v),
                Some(_) => {
                    return Err(Error::invalid(
                        path,
                        "pixels",
                        format!(
                            "more than the header's {width} x {height} pixels of {channels} \
                             sample(s); the header and the data disagree on the image's size"
                        ),
                    ));
                }
                None => {
                    return Err(Error::invalid(
                        path,
                        "pixels",
                        format!(
                            "{:?} is not a pixel value; expected whole numbers 0 to {maxval}",
                            String::from_utf8_lossy(&token[..token.len().min(20)])
                        ),
                    ));
                }
            }
        }
        if values.len() != samples {
            return Err(Error::invalid(
                path,
                "pixels",
                format!(
                    "{} sample(s); the header's {width} x {height} pixels of {channels} sample(s) \
                     need {samples}: the header and the data disagree on the image's size",
                    values.len()
                ),
            ));
        }
        values
    };
    if let Some(k) = values.iter().position(|&v| v > maxval) {
        return Err(Error::invalid(
            path,
            "pixels",
            format!(
                "pixel {} (row {}, column {}) is {}, above the header's maxval {maxval}",
                k / channels,
                k / channels / width,
                k / channels % width,
                values[k]
            ),
        ));
    }
    let shade = values
        .chunks_exact(channels)
        .map(|c| (c.iter().map(|&v| f64::from(v)).sum::<f64>() / channels as f64) as f32)
        .collect();
    Ok(MapImage {
        width,
        height,
        maxval,
        shade,
        opaque: None,
    })
}

fn png_image(bytes: &[u8], path: &Path) -> Result<MapImage> {
    let bad =
        |e: png::DecodingError| Error::invalid(path, "-", format!("not a readable PNG image: {e}"));
    let mut decoder = png::Decoder::new_with_limits(
        std::io::Cursor::new(bytes),
        png::Limits {
            bytes: MAX_CELLS * 8,
        },
    );
    // Palettes and transparency chunks become colour and alpha; 1-, 2- and 4-bit grey becomes
    // 8-bit. 16-bit samples stay 16-bit.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(bad)?;
    let (w, h) = reader.info().size();
    let (width, height) = (w as usize, h as usize);
    let cells = check_size(width, height, path)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    let (color, depth) = reader.output_color_type();
    let (channels, alpha) = match color {
        png::ColorType::Grayscale => (1, false),
        png::ColorType::GrayscaleAlpha => (2, true),
        png::ColorType::Rgb => (3, false),
        png::ColorType::Rgba => (4, true),
        png::ColorType::Indexed => {
            return Err(Error::invalid(
                path,
                "-",
                "a palette PNG that was not expanded; expected grey or colour pixels",
            ));
        }
    };
    let wide = depth == png::BitDepth::Sixteen;
    let maxval: u16 = if wide { u16::MAX } else { 255 };
    let size = if wide { 2 } else { 1 };
    let line = frame.line_size;
    let mut shade = Vec::with_capacity(cells);
    let mut opaque = Vec::with_capacity(if alpha { cells } else { 0 });
    for row in buf[..frame.buffer_size()].chunks_exact(line).take(height) {
        for px in row.chunks_exact(channels * size).take(width) {
            let sample = |k: usize| {
                if wide {
                    f64::from(u16::from_be_bytes([px[2 * k], px[2 * k + 1]]))
                } else {
                    f64::from(px[k])
                }
            };
            let colours = if alpha { channels - 1 } else { channels };
            shade.push(((0..colours).map(sample).sum::<f64>() / colours as f64) as f32);
            if alpha {
                opaque.push(sample(channels - 1) >= f64::from(maxval));
            }
        }
    }
    if shade.len() != cells {
        return Err(Error::invalid(
            path,
            "pixels",
            format!(
                "{} pixels decoded; the header's {width} x {height} need {cells}",
                shade.len()
            ),
        ));
    }
    Ok(MapImage {
        width,
        height,
        maxval,
        shade,
        opaque: alpha.then_some(opaque),
    })
}
