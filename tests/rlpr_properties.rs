//! RLPR's invariances over many random poses in the shipped worlds: mirroring swaps left and right
//! bits, turning world and robot together changes nothing, splitting walls changes nothing, and the
//! lidar's segments agree with the exact ones except where the lidar is too coarse.

use qnav::geom::{P2, Pose2, Segment2, wrap_angle};
use qnav::repr::{Encoder, ReprConfig, ReprKind, RlprBits, SegmentSource};
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{BackendKind, DynamicsProfile};
use qnav::world::transform::WorldTransform;
use qnav::world::{Wall, World};
use rand::{Rng, SeedableRng};

const WORLDS: [&str; 3] = ["office", "corridors", "unknown"];

fn bits(world: &World, pose: Pose2, source: SegmentSource, rays: usize) -> RlprBits {
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let sensors = Sensors::new(
        &SensorConfig {
            lidar_rays: rays,
            ..SensorConfig::default()
        },
        &robot,
        world,
        DynamicsProfile::ideal().sensor,
    );
    let mut config = ReprConfig::new(ReprKind::ColorRlpr);
    config.segments = source;
    let encoder = Encoder::new(config, &robot, world, &sensors).unwrap();
    let mut backend = BackendKind::Reference.build(world, &robot).unwrap();
    backend.reset(pose);
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    encoder
        .encode(&sensors.observe(backend.as_ref(), &mut rng))
        .rlpr
}

/// Random poses at least 0.2 m from every wall.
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

#[test]
fn mirroring_world_and_pose_swaps_left_and_right_bits() {
    let mirror = WorldTransform {
        mirror: true,
        ..Default::default()
    };
    for name in WORLDS {
        let w = qnav::bundled::world(name).unwrap();
        let m = mirror.apply(&w).unwrap();
        for (i, p) in poses(&w, 150, 1).into_iter().enumerate() {
            let pm = Pose2::new(
                -p.x_m,
                p.y_m,
                wrap_angle(std::f64::consts::PI - p.heading_rad),
            );
            for (source, rays) in [(SegmentSource::Exact, 72), (SegmentSource::Lidar, 72)] {
                let (a, b) = (bits(&w, p, source, rays), bits(&m, pm, source, rays));
                assert_eq!(
                    b,
                    a.mirrored(),
                    "{name} pose {i} {p:?} ({}): {a} mirrored is {}, but the mirror world gives {b}",
                    source.name(),
                    a.mirrored()
                );
            }
        }
    }
}

#[test]
fn turning_world_and_pose_together_changes_nothing() {
    for name in WORLDS {
        let w = qnav::bundled::world(name).unwrap();
        for (k, theta) in [0.7f64, -2.1, 1.0].into_iter().enumerate() {
            let t = WorldTransform {
                rotate_rad: Some(theta),
                ..Default::default()
            };
            let r = t.apply(&w).unwrap();
            for (i, p) in poses(&w, 60, 10 + k as u64).into_iter().enumerate() {
                let (c, s) = (theta.cos(), theta.sin());
                let pr = Pose2::new(
                    c * p.x_m - s * p.y_m,
                    s * p.x_m + c * p.y_m,
                    wrap_angle(p.heading_rad + theta),
                );
                for (source, rays) in [(SegmentSource::Exact, 72), (SegmentSource::Lidar, 72)] {
                    let (a, b) = (bits(&w, p, source, rays), bits(&r, pr, source, rays));
                    assert_eq!(
                        a,
                        b,
                        "{name} pose {i} {p:?} turned by {theta} rad ({})",
                        source.name()
                    );
                }
            }
        }
    }
}

#[test]
fn splitting_walls_into_pieces_changes_no_bit() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for name in WORLDS {
        let w = qnav::bundled::world(name).unwrap();
        let mut split = w.clone();
        split.walls = w
            .walls
            .iter()
            .flat_map(|wall| {
                let (t1, t2) = (rng.random_range(0.05..0.5), rng.random_range(0.5..0.95));
                let s = wall.segment;
                [(0.0, t1), (t1, t2), (t2, 1.0)].map(|(a, b)| Wall {
                    segment: Segment2::new(s.at(a), s.at(b)),
                    landmark: None,
                    color: None,
                })
            })
            .collect();
        for (i, p) in poses(&w, 150, 2).into_iter().enumerate() {
            let (a, b) = (
                bits(&w, p, SegmentSource::Exact, 72),
                bits(&split, p, SegmentSource::Exact, 72),
            );
            assert_eq!(
                a, b,
                "{name} pose {i} {p:?}: splitting every wall in three changed the bits"
            );
        }
    }
}

/// Measures how often lidar and exact segments give different bits, at 72 and 360 rays. Raw hit
/// runs lie on the visible walls, so they can only miss what exact geometry sees, never add to
/// it: a run's ends fall up to one ray spacing short of a wall's visible ends (5 degrees at 72
/// rays: 17 cm at 2 m), so a wall that just reaches into the next region may not span it, and a
/// piece shorter than the spacing is missed. Estimating the ends in the gaps (corners where two
/// walls meet, the middle of the gap elsewhere) must at least halve the disagreements at 72 rays.
#[test]
fn estimated_ends_agree_with_exact_geometry_far_more_often_than_raw_hits() {
    let w = qnav::bundled::world("office").unwrap();
    let ps = poses(&w, 400, 3);
    let differing = |source: SegmentSource, rays: usize| {
        let mut n = 0;
        for p in &ps {
            let (l, e) = (
                bits(&w, *p, source, rays),
                bits(&w, *p, SegmentSource::Exact, rays),
            );
            if source == SegmentSource::LidarHits {
                assert_eq!(
                    l.0 & !e.0,
                    0,
                    "{p:?} at {rays} rays: raw hits {l} have a bit that exact {e} lacks"
                );
            }
            n += usize::from(l != e);
        }
        n
    };
    let pct = |n: usize| 100.0 * n as f64 / ps.len() as f64;
    let (h72, h360) = (
        differing(SegmentSource::LidarHits, 72),
        differing(SegmentSource::LidarHits, 360),
    );
    let (e72, e360) = (
        differing(SegmentSource::Lidar, 72),
        differing(SegmentSource::Lidar, 360),
    );
    println!(
        "bits differing from exact over {} random office poses: raw hits {h72} at 72 rays ({:.1} %), \
         {h360} at 360 ({:.1} %); estimated ends {e72} at 72 ({:.1} %), {e360} at 360 ({:.1} %)",
        ps.len(),
        pct(h72),
        pct(h360),
        pct(e72),
        pct(e360)
    );
    assert!(
        h360 * 2 < h72,
        "five times the rays should at least halve the disagreements ({h360} vs {h72})"
    );
    assert!(
        e72 * 2 < h72,
        "estimated ends should at least halve the disagreements at 72 rays ({e72} vs {h72})"
    );
    assert!(
        e360 <= h360,
        "estimated ends worse at 360 rays ({e360} vs {h360})"
    );
    assert!(
        h360 * 10 < ps.len(),
        "{h360} of {} differ at 360 rays",
        ps.len()
    );
}
