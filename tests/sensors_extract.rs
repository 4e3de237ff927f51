//! Line extraction from a scan's points alone (`--segments extracted`): golden scans built by
//! hand from walls around a sensor at the origin, every hit labelled wall 0 so that nothing can
//! lean on the simulator's wall identities.

use crate::common;

use qnav::geom::{P2, Segment2, V2, ray_segment};
use qnav::sensors::{
    ExtractedLine, LidarHit, LidarScan, LineExtraction, SensorConfig, extract_lines,
};
use rand::SeedableRng;
use std::sync::Arc;

/// The diffbot's size, metres.
const D_M: f64 = 0.2;
/// The lidar's range, metres (20 d).
const RANGE_M: f64 = 4.0;

/// A wall as its two ends (x, y), metres.
type Ends = ((f64, f64), (f64, f64));

/// The scan of `walls` from the origin with `n` rays, counter-clockwise from +x, each range
/// plus `noise(i)` (clamped to the range, as the simulated lidar does).
fn scan(walls: &[Ends], n: usize, noise: impl Fn(usize) -> f64) -> LidarScan {
    let segs: Vec<Segment2> = walls
        .iter()
        .map(|&((ax, ay), (bx, by))| Segment2::new(P2::new(ax, ay), P2::new(bx, by)))
        .collect();
    let angles_rad: Vec<f64> = (0..n)
        .map(|i| qnav::geom::wrap_angle(std::f64::consts::TAU * i as f64 / n as f64))
        .collect();
    let dirs: Vec<V2> = angles_rad
        .iter()
        .map(|a| V2::new(a.cos(), a.sin()))
        .collect();
    let hits = dirs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let d = segs
                .iter()
                .filter_map(|s| ray_segment(&P2::origin(), u, s, RANGE_M))
                .fold(f64::INFINITY, f64::min);
            d.is_finite().then(|| LidarHit {
                distance_m: (d + noise(i)).clamp(0.0, RANGE_M),
                wall: 0,
            })
        })
        .collect();
    LidarScan {
        angles_rad: angles_rad.into(),
        hits,
        origin_in_robot: [0.0, 0.0],
        range_m: RANGE_M,
        dirs_in_robot: Arc::from(dirs),
    }
}

fn clean(_: usize) -> f64 {
    0.0
}

/// The default settings' lines of `scan`, noise assumed `sigma_m`.
fn lines_with(scan: &LidarScan, settings: &LineExtraction, sigma_m: f64) -> Vec<ExtractedLine> {
    extract_lines(
        scan,
        &settings.resolve(D_M, scan.hits.len(), RANGE_M, sigma_m),
    )
}

fn lines(scan: &LidarScan) -> Vec<ExtractedLine> {
    lines_with(scan, &LineExtraction::default(), 0.0)
}

/// Distance of `p` from the closest of `points`.
fn off(p: P2, points: &[(f64, f64)]) -> f64 {
    points
        .iter()
        .map(|&(x, y)| (p - P2::new(x, y)).norm())
        .fold(f64::INFINITY, f64::min)
}

/// The 4 m x 3 m room around the origin at (1.7, 1.2) of its corner.
const ROOM: [Ends; 4] = [
    ((-1.7, -1.2), (2.3, -1.2)),
    ((2.3, -1.2), (2.3, 1.8)),
    ((2.3, 1.8), (-1.7, 1.8)),
    ((-1.7, 1.8), (-1.7, -1.2)),
];
const ROOM_CORNERS: [(f64, f64); 4] = [(-1.7, -1.2), (2.3, -1.2), (2.3, 1.8), (-1.7, 1.8)];

#[test]
fn a_closed_room_gives_four_lines_ending_in_its_corners_and_the_seam_splits_none() {
    // Every point links to the next all the way round; the wall ahead (x = 2.3) crosses the scan's
    // seam at ray 0.
    for n in [72, 360] {
        let found = lines(&scan(&ROOM, n, clean));
        assert_eq!(found.len(), 4, "{n} rays: {found:?}");
        let across = found.iter().filter(|l| l.first_ray > l.last_ray).count();
        assert_eq!(across, 1, "{n} rays: one line crosses the seam: {found:?}");
        for l in &found {
            let s = l.segment();
            assert!(
                off(s.a, &ROOM_CORNERS) < 1e-6 && off(s.b, &ROOM_CORNERS) < 1e-6,
                "{n} rays: {l:?} does not end in corners"
            );
        }
    }
}

#[test]
fn an_extraction_carries_nothing_over_from_the_scan_before() {
    // Extraction reuses its buffers from scan to scan: a long ring, a short run, a noisy room
    // and an empty scan, in turn, must each give what they give alone, first or after others.
    let noisy = |i: usize| 0.02 * ((i * 7919 % 13) as f64 / 6.0 - 1.0);
    let scans = [
        scan(&ROOM, 360, clean),
        scan(&[((2.0, -1.0), (2.0, 1.5))], 72, clean),
        scan(&ROOM, 72, noisy),
        scan(&[], 72, clean),
    ];
    let alone: Vec<Vec<ExtractedLine>> = scans
        .iter()
        .map(|s| std::thread::scope(|t| t.spawn(|| lines(s)).join().unwrap()))
        .collect();
    for order in [[0, 1, 2, 3], [3, 2, 1, 0], [2, 0, 3, 1]] {
        for i in order {
            assert_eq!(
                lines(&scans[i]),
                alone[i],
                "scan {i} in the order {order:?}"
            );
        }
    }
}

#[test]
fn a_lone_wall_across_the_seam_is_one_line_on_the_wall() {
    // Wall x = 2, y in -1..1.5: rays from -26.6 to 36.9 degrees, across the seam at 0.
    let found = lines(&scan(&[((2.0, -1.0), (2.0, 1.5))], 72, clean));
    assert_eq!(found.len(), 1, "{found:?}");
    let s = found[0].segment();
    assert!(found[0].first_ray > found[0].last_ray, "{:?}", found[0]);
    assert!(
        (s.a.x - 2.0).abs() < 1e-9 && (s.b.x - 2.0).abs() < 1e-9,
        "{s:?}"
    );
    // Its ends lie in the gaps beyond the outermost rays: within half a ray spacing (5 degrees at
    // 72 rays: 2.5 degrees, under 0.1 m at 2.5 m) of the wall's true ends.
    assert!(
        (s.a.y + 1.0).abs() < 0.1 && (s.b.y - 1.5).abs() < 0.1,
        "{s:?}"
    );
}

#[test]
fn a_single_wall_alone_is_found() {
    // ROS laser_line_extraction's users reported a lone wall not detected; here one off the seam.
    for n in [72, 360, 1440] {
        let found = lines(&scan(&[((-1.0, 1.0), (2.0, 1.0))], n, clean));
        assert_eq!(found.len(), 1, "{n} rays: {found:?}");
        let s = found[0].segment();
        assert!(
            (s.a.y - 1.0).abs() < 1e-9 && (s.b.y - 1.0).abs() < 1e-9,
            "{s:?}"
        );
    }
}

#[test]
fn a_corner_gives_two_lines_meeting_in_it() {
    // An L seen from inside: x = 2 for y in -1..2, and y = 2 for x in -1..2.
    let corner = [((2.0, -1.0), (2.0, 2.0)), ((2.0, 2.0), (-1.0, 2.0))];
    for n in [72, 360] {
        let found = lines(&scan(&corner, n, clean));
        assert_eq!(found.len(), 2, "{n} rays: {found:?}");
        let (first, second) = (found[0].segment(), found[1].segment());
        assert!(
            off(first.b, &[(2.0, 2.0)]) < 1e-6 && off(second.a, &[(2.0, 2.0)]) < 1e-6,
            "{n} rays: {found:?}"
        );
    }
}

#[test]
fn dropped_rays_and_max_range_readings_break_a_wall_instead_of_bending_it() {
    let wall = [((2.0, -1.5), (2.0, 1.5))];
    let mut dropped = scan(&wall, 360, clean);
    // A gap of 1 degree in the middle of the wall (rays 5 and 6).
    dropped.hits[5] = None;
    dropped.hits[6] = None;
    let found = lines(&dropped);
    assert_eq!(found.len(), 2, "dropped rays: {found:?}");
    let mut at_limit = scan(&wall, 360, clean);
    // A reading at the range limit is "no return", not a point 4 m away.
    if let Some(h) = at_limit.hits[10].as_mut() {
        h.distance_m = RANGE_M;
    }
    let found = lines(&at_limit);
    assert_eq!(found.len(), 2, "max-range reading: {found:?}");
    for l in &found {
        let s = l.segment();
        assert!(
            (s.a.x - 2.0).abs() < 1e-9 && (s.b.x - 2.0).abs() < 1e-9,
            "bent: {l:?}"
        );
    }
}

#[test]
fn a_range_gap_breaks_two_walls_at_different_depths() {
    // A pillar x = 1.5, y in -0.3..0.3 in front of the wall x = 3: three lines, none bridging.
    let found = lines(&scan(
        &[((3.0, -2.0), (3.0, 2.0)), ((1.5, -0.3), (1.5, 0.3))],
        360,
        clean,
    ));
    assert_eq!(found.len(), 3, "{found:?}");
    for l in &found {
        let s = l.segment();
        let on = |x: f64| (s.a.x - x).abs() < 1e-6 && (s.b.x - x).abs() < 1e-6;
        assert!(on(1.5) || on(3.0), "a line off both walls: {l:?}");
    }
}

#[test]
fn range_noise_of_two_centimetres_does_not_shatter_walls() {
    // Over 200 noisy scans of the room at 72 and 360 rays: at most 2 % give other than four lines
    // ending near the corners (a few corner points cut off as a short line of their own, at 360
    // rays), and in none is a wall cut into long pieces: the four longest lines hold 90 % of the
    // points.
    let normal = rand_distr_normal();
    for n in [72, 360] {
        let mut wrong = Vec::new();
        for seed in 0..200 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let noise: Vec<f64> = (0..n).map(|_| 0.02 * normal(&mut rng)).collect();
            let s = scan(&ROOM, n, |i| noise[i]);
            // The extractor is told its scanner's sigma, as ROS's range_std_dev is.
            let found = lines_with(&s, &LineExtraction::default(), 0.02);
            let at_corners = found.iter().all(|l| {
                let s = l.segment();
                off(s.a, &ROOM_CORNERS) < 0.1 && off(s.b, &ROOM_CORNERS) < 0.1
            });
            if found.len() != 4 || !at_corners {
                wrong.push(seed);
            }
            let mut sizes: Vec<usize> = found.iter().map(|l| l.points).collect();
            sizes.sort_unstable_by(|a, b| b.cmp(a));
            let held: usize = sizes.iter().take(4).sum();
            assert!(
                10 * held >= 9 * n,
                "seed {seed}, {n} rays: walls shattered: {found:?}"
            );
        }
        assert!(
            wrong.len() <= 4,
            "{n} rays: {} of 200 scans not four lines at the corners (seeds {wrong:?})",
            wrong.len()
        );
    }
}

/// A standard normal sampler (Box-Muller), so the test needs no distribution crate.
fn rand_distr_normal() -> impl Fn(&mut rand_chacha::ChaCha8Rng) -> f64 {
    |rng| {
        use rand::Rng;
        let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[test]
fn too_few_points_give_no_line() {
    // A 0.1 m stub 3 m away at 72 rays: at most one ray hits it, and one point is no line.
    let stub = [((3.0, 0.05), (3.0, 0.15))];
    assert!(lines(&scan(&stub, 72, clean)).is_empty());
    // Three points of a short wall: a line by default, none when lines need four.
    let short = [((2.0, 0.02), (2.0, 0.11))];
    let s = scan(&short, 360, clean);
    let hit = s.hits.iter().filter(|h| h.is_some()).count();
    assert_eq!(hit, 3, "rays on the short wall");
    assert_eq!(lines(&s).len(), 1);
    let four = LineExtraction {
        min_line_points: 4,
        ..LineExtraction::default()
    };
    assert!(lines_with(&s, &four, 0.0).is_empty());
}

#[test]
fn sensor_files_without_line_extraction_load_and_bad_thresholds_name_their_field() {
    let old: SensorConfig = toml::from_str("lidar_rays = 360").unwrap();
    assert_eq!(old.line_extraction, LineExtraction::default());
    old.validate("sensors.toml").unwrap();
    let cases = [
        ("min_line_points = 1", "line_extraction.min_line_points"),
        ("split_distance_d = 0.0", "line_extraction.split_distance_d"),
        ("max_gap_d = -1.0", "line_extraction.max_gap_d"),
        (
            "min_line_length_d = nan",
            "line_extraction.min_line_length_d",
        ),
        ("split_sigmas = -2.0", "line_extraction.split_sigmas"),
        ("merge_chi2 = -1.0", "line_extraction.merge_chi2"),
        ("range_sigma_m = 11.0", "line_extraction.range_sigma_m"),
        (
            "breakpoint_incidence_deg = 90.0",
            "line_extraction.breakpoint_incidence_deg",
        ),
    ];
    for (setting, field) in cases {
        let c: SensorConfig = toml::from_str(&format!("[line_extraction]\n{setting}")).unwrap();
        let err = c.validate("sensors.toml").unwrap_err().to_string();
        assert!(
            err.contains("sensors.toml") && err.contains(field),
            "{setting}: {err}"
        );
    }
    let unknown = toml::from_str::<SensorConfig>("[line_extraction]\nsplit_m = 0.1");
    assert!(unknown.is_err(), "an unknown setting is refused");
}

#[test]
fn observe_json_names_the_extracted_source_and_its_segments() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::ok(
        dir.path(),
        &[
            "observe",
            "--pose",
            "1.5,0.6,0",
            "--segments",
            "extracted",
            "--json",
        ],
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["segments_source"], "extracted", "{v}");
    let segs = v["segments"].as_array().unwrap();
    assert!(segs.len() >= 2, "{v}");
    let lines = v["extracted_lines"].as_array().unwrap();
    assert_eq!(lines.len(), segs.len(), "{v}");
    assert!(lines[0]["points"].as_u64().unwrap() >= 2, "{v}");
}

#[test]
fn world_render_and_sim_draw_the_extracted_lines_over_the_walls() {
    let dir = tempfile::tempdir().unwrap();
    common::ok(
        dir.path(),
        &[
            "world",
            "render",
            "office",
            "-o",
            "r.svg",
            "--pose",
            "1.5,0.6,0",
            "--segments",
            "extracted",
        ],
    );
    let svg = std::fs::read_to_string(dir.path().join("r.svg")).unwrap();
    assert!(svg.contains("(extracted)"), "caption names the source");
    let teal = svg
        .matches(qnav::plot::sensor_overlay::EXTRACTED_COLOR)
        .count();
    // A line and its two end dots per extracted line, at least two lines at this pose.
    assert!(teal >= 6 && teal.is_multiple_of(3), "{teal} teal shapes");
    common::ok(
        dir.path(),
        &[
            "sim",
            "--steps",
            "20",
            "--segments",
            "extracted",
            "--svg",
            "s.svg",
        ],
    );
    let svg = std::fs::read_to_string(dir.path().join("s.svg")).unwrap();
    assert!(svg.contains(qnav::plot::sensor_overlay::EXTRACTED_COLOR));
}

#[test]
fn garbage_ranges_give_lines_or_none_but_never_a_panic() {
    use rand::Rng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let odd = [f64::NAN, f64::INFINITY, -1.0, 0.0, RANGE_M, 1e-300];
    for case in 0..300 {
        let n = [3, 4, 7, 72, 360][case % 5];
        let mut s = scan(&ROOM, n, clean);
        for h in &mut s.hits {
            match rng.random_range(0..4) {
                0 => *h = None,
                1 => {
                    if let Some(h) = h.as_mut() {
                        h.distance_m = odd[rng.random_range(0..odd.len())];
                    }
                }
                2 => {
                    if let Some(h) = h.as_mut() {
                        h.distance_m = rng.random_range(0.0..RANGE_M);
                    }
                }
                _ => {}
            }
        }
        for l in lines(&s) {
            let g = l.segment();
            assert!(g.a.x.is_finite() && g.b.y.is_finite(), "case {case}: {l:?}");
            assert!(l.points >= 2 && l.points <= n, "case {case}: {l:?}");
        }
    }
}
