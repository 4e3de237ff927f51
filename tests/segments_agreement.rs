//! How often each segment source's 11 RLPR bits differ from exact geometry's, over random free
//! poses of the bundled worlds, with and without range noise. The default run checks office at 72
//! rays; the full table (3 worlds x 72/360 rays x 4 noise levels x 3 sources) is behind
//! `#[ignore]`:
//!
//! ```text
//! cargo test --release --test main segments_agreement::table -- --ignored --nocapture
//! ```
//!
//! `QNAV_LINE_EXTRACTION` takes the `line_extraction` settings to try as TOML, for example
//! `QNAV_LINE_EXTRACTION='split_distance_d = 0.5'`; `QNAV_AGREEMENT_POSES` the poses per world;
//! `QNAV_AGREEMENT_RAYS` the lidar ray counts, comma-separated (default `72,360`).

use qnav::geom::{P2, Pose2};
use qnav::repr::{Encoder, ReprConfig, ReprKind, SegmentSource};
use qnav::sensors::{LineExtraction, SensorConfig, Sensors};
use qnav::sim::{BackendKind, SensorNoise};
use qnav::world::World;
use rand::{Rng, SeedableRng};

/// The sources compared with exact geometry, in the table's order.
const SOURCES: [SegmentSource; 3] = [
    SegmentSource::Extracted,
    SegmentSource::Lidar,
    SegmentSource::LidarHits,
];

/// Random poses at least 0.2 m from every wall (as `rlpr_properties` samples them).
fn poses(world: &World, n: usize, seed: u64) -> Vec<Pose2> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = world.bounds();
    let mut out = Vec::new();
    while out.len() < n {
        let p = P2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if world.nearest_wall(&p).is_some_and(|(d, _)| d >= 0.2) {
            out.push(Pose2::new(
                p.x,
                p.y,
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            ));
        }
    }
    out
}

/// The fraction of `poses` at which each of [`SOURCES`] gives other bits than exact geometry,
/// with `rays` lidar rays and range noise `sigma_m` (one noisy scan per pose, read by every
/// source).
fn disagreement(
    world: &World,
    poses: &[Pose2],
    rays: usize,
    sigma_m: f64,
    extraction: &LineExtraction,
) -> [f64; 3] {
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let config = SensorConfig {
        lidar_rays: rays,
        line_extraction: extraction.clone(),
        ..SensorConfig::default()
    };
    let noise = SensorNoise {
        range_sigma_m: sigma_m,
        ..SensorNoise::default()
    };
    let sensors = Sensors::new(&config, &robot, world, noise);
    let encoder = |source| {
        let mut c = ReprConfig::new(ReprKind::ColorRlpr);
        c.segments = source;
        Encoder::new(c, &robot, world, &sensors).unwrap()
    };
    let exact = encoder(SegmentSource::Exact);
    let others = SOURCES.map(encoder);
    let mut backend = BackendKind::Reference.build(world, &robot).unwrap();
    let mut rng = qnav::rng::stream(7, qnav::rng::Stream::Sensors);
    let mut differing = [0usize; 3];
    for p in poses {
        backend.reset(*p);
        let obs = sensors.observe(backend.as_ref(), &mut rng);
        let want = exact.rlpr(&obs).bits();
        for (k, e) in others.iter().enumerate() {
            differing[k] += usize::from(e.rlpr(&obs).bits() != want);
        }
    }
    differing.map(|d| d as f64 / poses.len().max(1) as f64)
}

/// The extraction settings to measure: the defaults, or `QNAV_LINE_EXTRACTION`'s.
fn extraction_under_test() -> LineExtraction {
    match std::env::var("QNAV_LINE_EXTRACTION") {
        Ok(s) => toml::from_str(&s).expect("QNAV_LINE_EXTRACTION: line_extraction TOML"),
        Err(_) => LineExtraction::default(),
    }
}

/// Office at 72 rays, noise-free and at 0.02 m: extracted lines must be within 1.5 times the
/// wall-grouped `lidar` segments' disagreement with exact geometry (the issue's goal), and noise
/// of 0.02 m (ROS's default range sigma) must not make them much worse.
#[test]
fn extracted_lines_agree_with_exact_geometry_nearly_as_often_as_wall_grouped_hits() {
    let w = qnav::bundled::world("office").unwrap();
    let ps = poses(&w, 300, 3);
    let settings = LineExtraction::default();
    let [ext, lidar, hits] = disagreement(&w, &ps, 72, 0.0, &settings);
    assert!(
        ext <= 1.5 * lidar,
        "noise-free: extracted {ext:.3}, lidar {lidar:.3}, lidar-hits {hits:.3}"
    );
    let [ext_noisy, lidar_noisy, _] = disagreement(&w, &ps, 72, 0.02, &settings);
    assert!(
        ext_noisy <= 1.5 * lidar_noisy.max(lidar) && ext_noisy <= ext + 0.05,
        "0.02 m noise: extracted {ext_noisy:.3} (noise-free {ext:.3}), lidar {lidar_noisy:.3}"
    );
}

/// Prints the table of the issue's measurement.
#[test]
#[ignore = "about a minute in release; prints the agreement table"]
fn table() {
    let settings = extraction_under_test();
    let n: usize = std::env::var("QNAV_AGREEMENT_POSES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let ray_counts: Vec<usize> = match std::env::var("QNAV_AGREEMENT_RAYS") {
        Ok(s) => s
            .split(',')
            .map(|r| {
                r.trim()
                    .parse()
                    .expect("QNAV_AGREEMENT_RAYS: ray counts like 48,72")
            })
            .collect(),
        Err(_) => vec![72, 360],
    };
    println!("line_extraction: {settings:?}; {n} random free poses per world");
    println!("| world | rays | sigma m | extracted | lidar | lidar-hits |");
    println!("|---|---|---|---|---|---|");
    for name in ["office", "corridors", "unknown"] {
        let w = qnav::bundled::world(name).unwrap();
        let ps = poses(&w, n, 3);
        for &rays in &ray_counts {
            for sigma in [0.0, 0.01, 0.02, 0.05] {
                let d = disagreement(&w, &ps, rays, sigma, &settings);
                println!(
                    "| {name} | {rays} | {sigma} | {:.1} % | {:.1} % | {:.1} % |",
                    100.0 * d[0],
                    100.0 * d[1],
                    100.0 * d[2]
                );
            }
        }
    }
}
