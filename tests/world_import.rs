//! `qnav world import`: occupancy-grid maps as ROS map_server reads them, walls fitted to their
//! free space's boundary. The golden case is a room drawn here with known walls (shipped as
//! worlds/maps/qnav-room); the real maps are TurtleBot3's world and nav2's depot.

use crate::common::{self, fails, ok};
use qnav::geom::P2;
use qnav::world::map_image;
use qnav::world::map_yaml;
use qnav::world::occupancy::{Cell, OccupancyGrid};
use qnav::worldgen::import::{ImportConfig, import};
use std::path::Path;

/// The room's known walls: an outer polygon with a 32-degree wall, and a block inside it.
const ROOM: [[f64; 2]; 5] = [[0.0, 0.0], [5.0, 0.0], [5.0, 2.4], [3.4, 3.4], [0.0, 3.4]];
const BLOCK: [[f64; 2]; 4] = [[1.2, 1.2], [2.4, 1.2], [2.4, 2.0], [1.2, 2.0]];
/// The map: 120 x 100 cells of 5 cm from (-0.5, -0.5).
const CELLS: (usize, usize) = (120, 100);
const RES_M: f64 = 0.05;
const ORIGIN_M: [f64; 2] = [-0.5, -0.5];

fn inside(poly: &[[f64; 2]], p: &P2) -> bool {
    let pts: Vec<P2> = poly.iter().map(|q| P2::new(q[0], q[1])).collect();
    qnav::geom::polygon_contains(&pts, p)
}

fn edges(poly: &[[f64; 2]]) -> Vec<(P2, P2)> {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (P2::new(a[0], a[1]), P2::new(b[0], b[1]))
        })
        .collect()
}

/// The room as map_saver would write it: free 254, occupied 0, unknown 205; walls 15 cm thick
/// outside the room, with a 0.5 m gap in the left one (unknown beyond); one occupied speck in the
/// room and one free pocket outside it. Rows from the top, as in the image.
fn room_pixels() -> Vec<u8> {
    let (w, h) = CELLS;
    let walls: Vec<qnav::geom::Segment2> = edges(&ROOM)
        .into_iter()
        .map(|(a, b)| qnav::geom::Segment2::new(a, b))
        .collect();
    let mut px = vec![205u8; w * h];
    for row in 0..h {
        for col in 0..w {
            let y = ORIGIN_M[1] + ((h - 1 - row) as f64 + 0.5) * RES_M;
            let x = ORIGIN_M[0] + (col as f64 + 0.5) * RES_M;
            let c = P2::new(x, y);
            let near = walls
                .iter()
                .map(|s| s.distance_to_point(&c))
                .fold(f64::INFINITY, f64::min);
            let gap = x < 0.0 && (1.5..2.0).contains(&y);
            px[row * w + col] = if inside(&BLOCK, &c) {
                0
            } else if inside(&ROOM, &c) {
                254
            } else if near <= 0.15 && !gap {
                0
            } else {
                205
            };
        }
    }
    // The speck at (4.0, 1.0) and the pocket at (1.0, 4.1), by cell centres.
    let cell = |x: f64, y: f64| {
        let col = ((x - ORIGIN_M[0]) / RES_M) as usize;
        let row = h - 1 - ((y - ORIGIN_M[1]) / RES_M) as usize;
        row * w + col
    };
    px[cell(4.025, 1.025)] = 0;
    for (x, y) in [
        (1.025, 4.125),
        (1.075, 4.125),
        (1.025, 4.175),
        (1.075, 4.175),
    ] {
        px[cell(x, y)] = 254;
    }
    px
}

fn pgm(pixels: &[u8]) -> Vec<u8> {
    let mut out = format!("P5\n# CREATOR: qnav tests\n{} {}\n255\n", CELLS.0, CELLS.1).into_bytes();
    out.extend_from_slice(pixels);
    out
}

const ROOM_YAML: &str = "image: qnav-room.pgm\nresolution: 0.05\norigin: [-0.5, -0.5, 0.0]\n\
                         negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

/// The shipped golden map is this file's room, byte for byte.
#[test]
fn shipped_room_map_is_the_room_drawn_here() {
    let dir = common::repo_path("worlds/maps/qnav-room");
    assert_eq!(
        std::fs::read(dir.join("qnav-room.pgm")).unwrap(),
        pgm(&room_pixels()),
        "regenerate with: cargo test --release --test main world_import::write_room_map -- --ignored"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("qnav-room.yaml")).unwrap(),
        ROOM_YAML
    );
}

#[test]
#[ignore = "writes worlds/maps/qnav-room (run after changing the room)"]
fn write_room_map() {
    let dir = common::repo_path("worlds/maps/qnav-room");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("qnav-room.pgm"), pgm(&room_pixels())).unwrap();
    std::fs::write(dir.join("qnav-room.yaml"), ROOM_YAML).unwrap();
}

/// The golden case: the room imports to its 9 known walls, each end within the tolerance; the
/// speck and the pocket are dropped; every boundary point lies within the tolerance.
#[test]
fn the_room_imports_to_its_known_walls_within_the_tolerance() {
    let yaml = common::repo_path("worlds/maps/qnav-room/qnav-room.yaml");
    let (world, report) = import(&yaml, &ImportConfig::default()).unwrap();
    let tol = report.tolerance_m;
    assert_eq!(tol, 1.5 * RES_M);
    assert_eq!(report.specks_dropped, 1, "{report:?}");
    assert_eq!(report.speck_cells_dropped, 1);
    assert_eq!(
        (report.free_regions_dropped, report.free_cells_dropped),
        (1, 4)
    );
    assert!(report.fit_max_m <= tol, "{report:?}");
    assert!(report.boundary_edges_facing_unknown == 10, "{report:?}");
    let known: Vec<(P2, P2)> = edges(&ROOM).into_iter().chain(edges(&BLOCK)).collect();
    assert_eq!(world.walls.len(), known.len(), "{:#?}", world.walls);
    for (a, b) in &known {
        let found = world.walls.iter().any(|w| {
            let (p, q) = (w.segment.a, w.segment.b);
            let same = (p - a).norm() <= tol && (q - b).norm() <= tol;
            let flipped = (p - b).norm() <= tol && (q - a).norm() <= tol;
            same || flipped
        });
        assert!(
            found,
            "no fitted wall within {tol} m of {a:?}-{b:?}: {:#?}",
            world.walls
        );
    }
    // Unique landmarks, every start clear of the walls and in the room, outside the block.
    assert_eq!(world.landmarks().len(), world.walls.len());
    assert_eq!(world.starts.len(), 20);
    for s in &world.starts {
        let p = s.position();
        assert!(inside(&ROOM, &p) && !inside(&BLOCK, &p), "{s:?}");
        let (d, _) = world.nearest_wall(&p).unwrap();
        assert!(
            d >= 0.1 + 0.5 * qnav::worldgen::place::START_MARGIN_M,
            "{s:?} {d}"
        );
    }
}

/// The same room as PNG (grey, grey with alpha, RGB), as an ASCII PGM, as a 16-bit PGM, and
/// negated: map_server reads them all to the same grid.
#[test]
fn every_image_form_reads_to_the_same_grid() {
    let px = room_pixels();
    let meta = map_yaml::parse(ROOM_YAML, Path::new("room.yaml")).unwrap();
    let grid = |bytes: &[u8], meta: &map_yaml::MapMeta| {
        OccupancyGrid::from_image(meta, &map_image::decode(bytes, Path::new("x")).unwrap())
    };
    let reference = grid(&pgm(&px), &meta);
    assert_eq!(
        reference.counts().occupied,
        px.iter().filter(|&&p| p == 0).count()
    );
    let (w, h) = CELLS;
    let png = |color: png::ColorType, depth: png::BitDepth, data: Vec<u8>| {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(color);
        enc.set_depth(depth);
        let mut wr = enc.write_header().unwrap();
        wr.write_image_data(&data).unwrap();
        wr.finish().unwrap();
        out
    };
    let grey = png(png::ColorType::Grayscale, png::BitDepth::Eight, px.clone());
    let rgb = png(
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        px.iter().flat_map(|&p| [p, p, p]).collect(),
    );
    let alpha = png(
        png::ColorType::GrayscaleAlpha,
        png::BitDepth::Eight,
        px.iter().flat_map(|&p| [p, 255]).collect(),
    );
    let wide = png(
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        px.iter()
            .flat_map(|&p| (u16::from(p) * 257).to_be_bytes())
            .collect(),
    );
    let mut ascii = format!("P2\n{w} {h}\n255\n");
    for p in &px {
        ascii.push_str(&format!("{p}\n"));
    }
    let mut pgm16 = format!("P5\n{w} {h}\n65535\n").into_bytes();
    pgm16.extend(px.iter().flat_map(|&p| (u16::from(p) * 257).to_be_bytes()));
    for bytes in [grey, rgb, alpha, wide, ascii.into_bytes(), pgm16] {
        assert_eq!(grid(&bytes, &meta), reference);
    }
    let negated: Vec<u8> = px.iter().map(|&p| 255 - p).collect();
    let neg_meta =
        map_yaml::parse(&ROOM_YAML.replace("negate: 0", "negate: 1"), Path::new("r")).unwrap();
    assert_eq!(grid(&pgm(&negated), &neg_meta), reference);
}

/// Raw mode: the grey value is the occupancy in percent (above 100 unknown); scale mode: a
/// transparent pixel is unknown; the thresholds are inclusive, as in nav2.
#[test]
fn raw_and_scale_modes_and_the_thresholds_follow_nav2() {
    let meta = |extra: &str| {
        map_yaml::parse(
            &format!("image: x.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n{extra}"),
            Path::new("m.yaml"),
        )
        .unwrap()
    };
    let img = |values: &[u8]| {
        let mut b = format!("P5\n{} 1\n255\n", values.len()).into_bytes();
        b.extend_from_slice(values);
        map_image::decode(&b, Path::new("x.pgm")).unwrap()
    };
    use Cell::{Free, Occupied, Unknown};
    let raw = OccupancyGrid::from_image(
        &meta("mode: raw"),
        &img(&[0, 25, 26, 64, 65, 100, 101, 255]),
    );
    assert_eq!(
        raw.cells,
        [
            Free, Free, Unknown, Unknown, Occupied, Occupied, Unknown, Unknown
        ]
    );
    // Trinary: occupancy 1 - v/255; 89 is 0.651 (occupied), 90 is 0.647 (unknown); 191 is
    // 0.251 (unknown), 192 is 0.247 (free).
    let tri = OccupancyGrid::from_image(&meta(""), &img(&[0, 89, 90, 191, 192, 255]));
    assert_eq!(
        tri.cells,
        [Occupied, Occupied, Unknown, Unknown, Free, Free]
    );
    let mut transparent = img(&[0, 255]);
    transparent.opaque = Some(vec![true, false]);
    let scale = OccupancyGrid::from_image(&meta("mode: Scale"), &transparent);
    assert_eq!(scale.cells, [Occupied, Unknown]);
}

/// The real maps import with every boundary point within the tolerance of the walls, closed
/// off at unknown cells, starts reachable and clear.
#[test]
fn shipped_real_maps_import() {
    for (name, walls_at_least) in [("tb3_world", 40), ("depot", 200)] {
        let yaml = common::repo_path(&format!("worlds/maps/{name}/{name}.yaml"));
        let (world, report) = import(&yaml, &ImportConfig::default()).unwrap();
        assert!(world.walls.len() >= walls_at_least, "{name}: {report:?}");
        assert!(
            report.fit_max_m <= report.tolerance_m + 1e-9,
            "{name}: {report:?}"
        );
        assert_eq!(world.starts.len(), 20);
        let text = qnav::world::file::to_toml(&world);
        qnav::world::file::parse(&text, Path::new(name)).unwrap();
    }
}

/// The CLI end to end: import, check, render over the map (SVG with the map embedded, PNG
/// beside), with landmarks or none and a given goal.
#[test]
fn cli_imports_checks_and_renders_over_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let yaml = common::repo_path("worlds/maps/qnav-room/qnav-room.yaml");
    let yaml = yaml.to_str().unwrap();
    let out = ok(d, &["world", "import", yaml, "-o", "room.toml"]);
    assert!(
        out.contains("dropped: 1 specks") && out.contains("fit error"),
        "{out}"
    );
    let check = ok(d, &["world", "check", "room.toml"]);
    assert!(check.contains("walls 9, landmarks 9, starts 20"), "{check}");
    ok(d, &["world", "render", "room.toml", "-o", "room.svg"]);
    let svg = std::fs::read_to_string(d.join("room.svg")).unwrap();
    assert!(
        svg.contains("data:image/png;base64,"),
        "the map is embedded"
    );
    assert!(
        std::fs::read(d.join("room.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    ok(
        d,
        &["world", "render", "room.toml", "-o", "bare.svg", "--no-map"],
    );
    assert!(
        !std::fs::read_to_string(d.join("bare.svg"))
            .unwrap()
            .contains("<image")
    );
    let out = ok(
        d,
        &[
            "world",
            "import",
            yaml,
            "-o",
            "plain.toml",
            "--landmarks",
            "none",
            "--goal",
            "4,1,0.3",
            "--starts",
            "5",
            "--json",
        ],
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["walls"], 9);
    let w = qnav::world::file::load(&d.join("plain.toml")).unwrap();
    assert!(w.landmarks().is_empty());
    assert_eq!(w.starts.len(), 5);
    assert_eq!(w.goal.center(), P2::new(4.0, 1.0));
    // Determinism: the same map and settings give the same file.
    ok(d, &["world", "import", yaml, "-o", "again.toml"]);
    assert_eq!(
        std::fs::read(d.join("room.toml")).unwrap(),
        std::fs::read(d.join("again.toml")).unwrap()
    );
}

/// A trained robot's trajectories in an imported world are drawn over its map (`qnav eval --svg`,
/// a PNG beside), and without it when the map the world records is gone.
#[test]
fn eval_draws_the_trajectories_over_the_imported_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let yaml = common::repo_path("worlds/maps/qnav-room/qnav-room.yaml");
    std::fs::copy(&yaml, d.join("room.yaml")).unwrap();
    std::fs::copy(yaml.with_extension("pgm"), d.join("qnav-room.pgm")).unwrap();
    ok(d, &["world", "import", "room.yaml", "-o", "room.toml"]);
    ok(
        d,
        &common::train_in(
            "room.toml",
            "color-grlpr",
            "run",
            "20",
            &["--test-every", "10"],
        ),
    );
    let eval = |svg: &str| {
        let policy = "run/policy.qnav";
        ok(
            d,
            &[
                "eval",
                "--policy",
                policy,
                "--world",
                "room.toml",
                "--svg",
                svg,
            ],
        )
    };
    eval("runs.svg");
    let svg = std::fs::read_to_string(d.join("runs.svg")).unwrap();
    assert!(
        svg.contains("data:image/png;base64,"),
        "the map is embedded"
    );
    assert!(svg.contains("polyline"), "the trajectories are drawn");
    assert!(
        std::fs::read(d.join("runs.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    std::fs::remove_file(d.join("qnav-room.pgm")).unwrap();
    std::fs::remove_file(d.join("room.yaml")).unwrap();
    eval("bare.svg");
    let bare = std::fs::read_to_string(d.join("bare.svg")).unwrap();
    assert!(
        !bare.contains("<image") && bare.contains("polyline"),
        "{bare}"
    );
}

/// A bad map: what is wrong, its YAML, an image to write beside it, and what the error says.
type BadMap = (
    &'static str,
    String,
    Option<Vec<u8>>,
    &'static [&'static str],
);

/// Bad maps: each error names the file and the field, and nothing is written.
#[test]
fn bad_maps_name_the_file_and_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good_pgm = pgm(&room_pixels());
    std::fs::write(d.join("qnav-room.pgm"), &good_pgm).unwrap();
    let cases: Vec<BadMap> = vec![
        (
            "missing image",
            ROOM_YAML.replace("qnav-room.pgm", "nope.pgm"),
            None,
            &["nope.pgm"],
        ),
        (
            "unreadable image",
            ROOM_YAML.replace("qnav-room.pgm", "junk.pgm"),
            Some(b"GIF89a not a map".to_vec()),
            &["junk.pgm", "not a PGM"],
        ),
        (
            "header and data disagree",
            ROOM_YAML.replace("qnav-room.pgm", "short.pgm"),
            Some(good_pgm[..good_pgm.len() - 7].to_vec()),
            &["short.pgm", "pixels", "disagree on the image's size"],
        ),
        (
            "threshold above 1",
            ROOM_YAML.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
            None,
            &["occupied_thresh", "out of [0, 1]"],
        ),
        (
            "negative threshold",
            ROOM_YAML.replace("free_thresh: 0.196", "free_thresh: -0.1"),
            None,
            &["free_thresh", "out of [0, 1]"],
        ),
        (
            "occupied not above free",
            ROOM_YAML.replace("free_thresh: 0.196", "free_thresh: 0.65"),
            None,
            &["occupied_thresh", "not above free_thresh"],
        ),
        (
            "unknown mode",
            format!("{ROOM_YAML}mode: fuzzy\n"),
            None,
            &["mode", "\"fuzzy\"", "trinary, scale or raw"],
        ),
        (
            "zero resolution",
            ROOM_YAML.replace("resolution: 0.05", "resolution: 0"),
            None,
            &["resolution", "not a positive size"],
        ),
        (
            "negative resolution",
            ROOM_YAML.replace("resolution: 0.05", "resolution: -0.05"),
            None,
            &["resolution"],
        ),
        (
            "origin of two numbers",
            ROOM_YAML.replace("[-0.5, -0.5, 0.0]", "[-0.5, -0.5]"),
            None,
            &["origin", "three finite numbers"],
        ),
        (
            "missing negate",
            ROOM_YAML.replace("negate: 0\n", ""),
            None,
            &["negate", "missing"],
        ),
    ];
    for (what, yaml, image, expect) in cases {
        if let Some(bytes) = &image {
            let name = yaml.lines().next().unwrap().trim_start_matches("image: ");
            std::fs::write(d.join(name), bytes).unwrap();
        }
        std::fs::write(d.join("map.yaml"), &yaml).unwrap();
        let out = common::qnav(d, &["world", "import", "map.yaml", "-o", "w.toml"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{what}: accepted");
        assert!(
            err.contains("map.yaml") || err.contains(".pgm"),
            "{what}: {err}"
        );
        for e in expect {
            assert!(err.contains(e), "{what}: {err:?} lacks {e:?}");
        }
        assert!(!d.join("w.toml").exists(), "{what}: wrote a world");
    }
    // A goal in a wall, and flags out of range.
    let yaml = common::repo_path("worlds/maps/qnav-room/qnav-room.yaml");
    let yaml = yaml.to_str().unwrap();
    let err = fails(
        d,
        &[
            "world",
            "import",
            yaml,
            "-o",
            "w.toml",
            "--goal",
            "1.8,1.6,0.3",
        ],
        2,
    );
    assert!(
        err.contains("--goal") && err.contains("not in free space"),
        "{err}"
    );
    let err = fails(
        d,
        &["world", "import", yaml, "-o", "w.toml", "--tolerance=-1"],
        2,
    );
    assert!(err.contains("--tolerance"), "{err}");
    assert!(!d.join("w.toml").exists());
}
