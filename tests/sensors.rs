//! Ray casts match hand-worked cases on every backend, and lidar hits group into the wall
//! segments they lie on.

use crate::common;

use qnav::geom::{P2, Pose2, V2};
use qnav::sensors::{SensorConfig, Sensors, detect_segments};
use qnav::sim::{BackendKind, DynamicsProfile};

const BACKENDS: [BackendKind; 2] = [BackendKind::Planar, BackendKind::Reference];

/// rapier2d casts rays in f32.
const RANGE_TOL_M: f64 = 1e-5;

#[test]
fn rays_hit_the_walls_worked_out_by_hand() {
    // Room [0, 4] x [0, 3]: 0 bottom, 1 right, 2 top, 3 left.
    let world = common::room(4.0, 3.0);
    let robot = common::robot();
    let s2 = std::f64::consts::SQRT_2;
    // (origin, direction, range, expected (distance, wall))
    type Case = ((f64, f64), (f64, f64), f64, Option<(f64, usize)>);
    let cases: [Case; 7] = [
        ((1.0, 1.0), (1.0, 0.0), 20.0, Some((3.0, 1))),
        ((1.0, 1.0), (-1.0, 0.0), 20.0, Some((1.0, 3))),
        ((1.0, 1.0), (0.0, 1.0), 20.0, Some((2.0, 2))),
        ((1.0, 1.0), (0.0, -1.0), 20.0, Some((1.0, 0))),
        // 45 degrees up-right from (1, 1): meets the top wall y = 3 at (3, 3).
        ((1.0, 1.0), (1.0 / s2, 1.0 / s2), 20.0, Some((2.0 * s2, 2))),
        // Out of range.
        ((1.0, 1.0), (1.0, 0.0), 2.5, None),
        // 3-4-5 triangle: from (0.5, 0.5) towards (+4, +3)/5 hits the right wall at y = 3.125? no:
        // x = 4 is reached after t = 3.5 / 0.8 = 4.375 at y = 0.5 + 0.6 * 4.375 = 3.125 > 3, so the
        // top wall comes first at t = 2.5 / 0.6 = 4.1667.
        ((0.5, 0.5), (0.8, 0.6), 20.0, Some((2.5 / 0.6, 2))),
    ];
    for kind in BACKENDS {
        let backend = kind.build(&world, &robot).unwrap();
        for (o, d, range, want) in cases {
            let got = backend.cast_ray(&P2::new(o.0, o.1), &V2::new(d.0, d.1), range);
            match (got, want) {
                (None, None) => {}
                (Some(h), Some((dist, wall))) => {
                    assert_eq!(h.wall, wall, "{kind:?} ray {o:?} {d:?}: wall");
                    assert!(
                        (h.distance_m - dist).abs() < RANGE_TOL_M,
                        "{kind:?} ray {o:?} {d:?}: {} m, expected {dist} m",
                        h.distance_m
                    );
                }
                _ => panic!("{kind:?} ray {o:?} {d:?}: got {got:?}, expected {want:?}"),
            }
        }
    }
}

#[test]
fn the_robot_does_not_see_itself() {
    let world = common::room(4.0, 3.0);
    let robot = common::robot();
    for kind in BACKENDS {
        let mut b = kind.build(&world, &robot).unwrap();
        b.reset(Pose2::new(2.0, 1.5, 0.0));
        // From inside the robot's own footprint, the first hit is the wall.
        let h = b
            .cast_ray(&P2::new(2.0, 1.5), &V2::new(1.0, 0.0), 20.0)
            .unwrap();
        assert_eq!(h.wall, 1, "{kind:?}");
        assert!((h.distance_m - 2.0).abs() < RANGE_TOL_M, "{kind:?}: {h:?}");
    }
}

#[test]
fn landmark_scan_in_a_room() {
    let world = common::room(4.0, 3.0);
    let robot = common::robot();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    for kind in BACKENDS {
        let mut b = kind.build(&world, &robot).unwrap();
        b.reset(Pose2::new(2.0, 1.5, 0.0));
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        let obs = sensors.observe(b.as_ref(), &mut rng);
        // Rays at -90, -60, -30, 0, 30, 60, 90 deg from the sensor at (1.97, 1.5): bottom, bottom,
        // right, right, right, top, top. The -60 ray reaches y = 0 at x = 1.97 + 1.5 / tan 60 = 2.84.
        assert_eq!(
            obs.landmarks,
            vec![
                Some(10),
                Some(10),
                Some(11),
                Some(11),
                Some(11),
                Some(12),
                Some(12)
            ],
            "{kind:?}"
        );
        assert!((obs.landmark_distances_m[3].unwrap() - 2.03).abs() < RANGE_TOL_M);
        assert!(!obs.contact);
    }
}

#[test]
fn lidar_hits_group_into_one_segment_per_visible_wall() {
    let world = common::room(4.0, 3.0);
    let robot = common::robot();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    let mut b = BackendKind::Reference.build(&world, &robot).unwrap();
    b.reset(Pose2::new(2.0, 1.5, 0.0));
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    let scan = sensors.lidar_scan(b.as_ref(), &b.pose(), &mut rng);
    let segs = detect_segments(&scan);
    let mut walls: Vec<usize> = segs.iter().map(|s| s.wall).collect();
    walls.sort_unstable();
    // Four walls, four segments: the right wall's run crosses the scan's seam at 0 degrees and is
    // still one segment.
    assert_eq!(walls, vec![0, 1, 2, 3], "{segs:?}");
    assert_eq!(segs.iter().map(|s| s.rays).sum::<usize>(), 72);
    for s in &segs {
        let (a, bb) = s.ends();
        let (pa, pb) = (b.pose().transform_point(&a), b.pose().transform_point(&bb));
        let wall = &world.walls[s.wall].segment;
        assert!(wall.distance_to_point(&pa) < 1e-9 && wall.distance_to_point(&pb) < 1e-9);
    }
}

/// The scan of `world` from `pose` with `rays` noise-free rays.
fn scan_at(world: &qnav::world::World, pose: Pose2, rays: usize) -> qnav::sensors::LidarScan {
    let robot = common::robot();
    let sensors = Sensors::new(
        &SensorConfig {
            lidar_rays: rays,
            ..SensorConfig::default()
        },
        &robot,
        world,
        DynamicsProfile::ideal().sensor,
    );
    let mut b = BackendKind::Reference.build(world, &robot).unwrap();
    b.reset(pose);
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    sensors.lidar_scan(b.as_ref(), &b.pose(), &mut rng)
}

#[test]
fn estimated_ends_meet_in_the_corners_of_a_room() {
    let world = common::room(4.0, 3.0);
    let pose = Pose2::new(1.7, 1.2, 0.3);
    let scan = scan_at(&world, pose, 72);
    let corners = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)].map(|(x, y)| P2::new(x, y));
    let off_corner = |p: P2| {
        let w = pose.transform_point(&p);
        corners
            .iter()
            .map(|c| (w - c).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let estimated = detect_segments(&scan);
    assert_eq!(estimated.len(), 4, "{estimated:?}");
    for s in &estimated {
        let (a, b) = s.ends();
        assert!(off_corner(a) < 1e-9 && off_corner(b) < 1e-9, "{s:?}");
    }
    // The raw runs stop short of the corners, which is what the estimate is for.
    let raw = qnav::sensors::hit_segments(&scan);
    let short = raw
        .iter()
        .flat_map(|s| [s.ends().0, s.ends().1])
        .map(off_corner)
        .fold(0.0, f64::max);
    assert!(short > 0.02, "raw ends {short} m from a corner at most");
}

#[test]
fn an_occluded_wall_ends_in_the_middle_of_the_gap_to_the_next_ray() {
    // A pillar in front of the right wall: the wall is seen on both sides of it, and the pieces'
    // ends next to the pillar are unknown within one ray spacing.
    let mut world = common::room(10.0, 10.0);
    world
        .walls
        .extend(common::walls(&[((8.0, 4.8), (8.0, 5.2), Some(99))]));
    let pose = Pose2::new(6.5, 5.0, 0.0);
    let scan = scan_at(&world, pose, 72);
    let segs = detect_segments(&scan);
    let right: Vec<_> = segs.iter().filter(|s| s.wall == 1).collect();
    assert_eq!(right.len(), 2, "{segs:?}");
    let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
    let n = scan.hits.len();
    let step = std::f64::consts::TAU / n as f64;
    for s in right {
        let (a, b) = s.ends();
        // The end toward the pillar: after the last ray of the piece below it, before the first
        // ray of the piece above it.
        let (end, ray, toward) = if a.y < 0.0 {
            (b, s.last_ray, 1.0)
        } else {
            (a, s.first_ray, -1.0)
        };
        let v = end - origin;
        let want = scan.angles_rad[ray] + toward * 0.5 * step;
        assert!(
            qnav::geom::wrap_angle(v.y.atan2(v.x) - want).abs() < 1e-9,
            "{s:?}"
        );
        let w = pose.transform_point(&end);
        assert!((w.x - 10.0).abs() < 1e-9, "end on the wall's line: {w:?}");
    }
}

#[test]
fn estimated_ends_stay_on_their_wall_within_range_and_one_ray_spacing() {
    let world = qnav::bundled::world("office").unwrap();
    let mut rng = qnav::rng::stream(5, qnav::rng::Stream::Sensors);
    let free = qnav::world::free_space::FreeSpace::new(&world, 0.15, 0.05);
    for _ in 0..200 {
        let pose = free.sample(&world, &mut rng).unwrap();
        let scan = scan_at(&world, pose, 72);
        let origin = P2::new(scan.origin_in_robot[0], scan.origin_in_robot[1]);
        let step = std::f64::consts::TAU / 72.0;
        for s in detect_segments(&scan) {
            let wall = &world.walls[s.wall].segment;
            let dir = (wall.b - wall.a).normalize();
            for (end, ray) in [(s.ends().0, s.first_ray), (s.ends().1, s.last_ray)] {
                let w = pose.transform_point(&end);
                let off_line = qnav::geom::cross(&dir, &(w - wall.a)).abs();
                assert!(
                    off_line < 1e-6,
                    "{pose:?} {s:?}: {off_line} m off the wall's line"
                );
                let v = end - origin;
                assert!(
                    v.norm() <= scan.range_m + 1e-9,
                    "{pose:?} {s:?} beyond range"
                );
                let gap = qnav::geom::wrap_angle(v.y.atan2(v.x) - scan.angles_rad[ray]).abs();
                assert!(gap <= step + 1e-9, "{pose:?} {s:?}: {gap} rad from its ray");
            }
        }
    }
}

#[test]
fn occlusion_splits_a_wall_into_two_segments() {
    // A long wall behind a short pillar wall: the far wall (3.5 m away, inside the 4 m range) is
    // seen on both sides of the pillar.
    let mut world = common::room(10.0, 10.0);
    world
        .walls
        .extend(common::walls(&[((8.0, 4.8), (8.0, 5.2), Some(99))]));
    let scan = scan_at(&world, Pose2::new(6.5, 5.0, 0.0), 360);
    let segs = detect_segments(&scan);
    let right: Vec<_> = segs.iter().filter(|s| s.wall == 1).collect();
    let pillar: Vec<_> = segs.iter().filter(|s| s.wall == 4).collect();
    assert_eq!(right.len(), 2, "right wall seen in two pieces: {segs:?}");
    assert_eq!(pillar.len(), 1);
}

#[test]
fn sensor_noise_changes_readings_only_when_on() {
    let world = common::room(4.0, 3.0);
    let robot = common::robot();
    let noisy = DynamicsProfile::noisy().sensor;
    let sensors = Sensors::new(&SensorConfig::default(), &robot, &world, noisy);
    let mut b = BackendKind::Reference.build(&world, &robot).unwrap();
    b.reset(Pose2::new(2.0, 1.5, 0.0));
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    let scan = sensors.lidar_scan(b.as_ref(), &b.pose(), &mut rng);
    let clean = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    )
    .lidar_scan(b.as_ref(), &b.pose(), &mut rng);
    let differing = scan
        .hits
        .iter()
        .zip(&clean.hits)
        .filter(|(a, c)| a.map(|h| h.distance_m) != c.map(|h| h.distance_m))
        .count();
    assert!(
        differing > 60,
        "only {differing} of 72 rays changed under range noise"
    );
}

#[test]
fn rapier_rays_agree_with_the_exact_static_caster() {
    let world = qnav::bundled::world("office").unwrap();
    let robot = common::robot();
    let mut exact = qnav::sim::planar::PlanarBackend::new(&world, &robot);
    let mut rapier = qnav::sim::planar::PlanarBackend::new(&world, &robot);
    rapier.use_rapier_rays(true);
    use qnav::sim::Backend;
    let mut n = 0;
    for (i, s) in world.starts.iter().enumerate() {
        exact.reset(*s);
        rapier.reset(*s);
        for k in 0..72 {
            let th = s.heading_rad + f64::from(k) * 5f64.to_radians();
            let dir = V2::new(th.cos(), th.sin());
            let (a, b) = (
                exact.cast_ray(&s.position(), &dir, 4.0),
                rapier.cast_ray(&s.position(), &dir, 4.0),
            );
            match (a, b) {
                (None, None) => {}
                // A wall exactly at the range limit (start 13 looks 4.0 m down to wall 0) is in
                // range for f64 and out of it after rounding to f32.
                (Some(h), None) | (None, Some(h)) if h.distance_m > 4.0 - 1e-4 => {}
                (Some(a), Some(b)) => {
                    assert!(
                        (a.distance_m - b.distance_m).abs() < 1e-4,
                        "start {i} ray {k}: {a:?} vs {b:?}"
                    );
                    // At a corner both walls are hit at the same distance; either may be named.
                    if a.wall != b.wall {
                        let wa = &world.walls[a.wall].segment;
                        let wb = &world.walls[b.wall].segment;
                        assert!(
                            wa.distance_to_segment(wb) < 1e-9,
                            "start {i} ray {k}: walls {} vs {}",
                            a.wall,
                            b.wall
                        );
                    }
                    n += 1;
                }
                _ => panic!("start {i} ray {k}: {a:?} vs {b:?}"),
            }
        }
    }
    assert!(n > 500, "only {n} hits compared");
}

/// The batched fan caster gives what casting each ray alone gives, bit for bit: at random poses,
/// for coarse and fine fans, and at the awkward origins (on a wall, at a corner, on a wall's line).
#[test]
fn fan_casts_equal_ray_by_ray_casts_bit_for_bit() {
    use qnav::geom::{Fan, SegmentCaster, circle_dirs};
    use rand::Rng;
    let mut rng = qnav::rng::stream(11, qnav::rng::Stream::Starts);
    let mut checked = 0;
    for name in ["office", "corridors", "unknown", "office-transfer-skewed"] {
        let world = qnav::bundled::world(name).unwrap();
        let walls = SegmentCaster::new(world.walls.iter().map(|w| w.segment));
        let (lo, hi) = world.bounds();
        let mut origins: Vec<P2> = (0..150)
            .map(|_| P2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y)))
            .collect();
        for w in world.walls.iter().take(6) {
            let (a, b) = (w.segment.a, w.segment.b);
            origins.push(a);
            origins.push(a + (b - a) * 0.5);
            // On the wall's line, beyond its end.
            origins.push(b + (b - a) * 0.25);
            // Just off the wall and just off its line beyond the end, either side of the
            // millimetre where the fan stops widening its runs by a whole ray: grazing rays.
            let normal = qnav::geom::V2::new(a.y - b.y, b.x - a.x).normalize();
            for off_m in [0.9e-3, 1.05e-3, 3e-3, -2e-3] {
                origins.push(a + (b - a) * 0.5 + normal * off_m);
                origins.push(b + normal * off_m);
                origins.push(b + (b - a) * 0.25 + normal * off_m);
            }
        }
        for (k, origin) in origins.into_iter().enumerate() {
            let first = rng.random_range(-4.0..4.0);
            // 3000 rays: nearly the finest fan whose runs take the fast arctangent; fewer origins.
            for n in [3, 7, 72, 360, 3000] {
                for range in [0.5, 4.0, 50.0] {
                    if n > 360 && (k % 15 != 0 || range != 4.0) {
                        continue;
                    }
                    let dirs = circle_dirs(first, n);
                    let mut fan_hits = Vec::new();
                    walls.cast_fan(
                        &origin,
                        &Fan {
                            first_rad: first,
                            dirs: &dirs,
                        },
                        range,
                        &mut fan_hits,
                    );
                    let one_by_one: Vec<_> = dirs
                        .iter()
                        .map(|d| walls.cast_ray(&origin, d, range))
                        .collect();
                    assert_eq!(fan_hits.len(), n);
                    for (i, (f, o)) in fan_hits.iter().zip(&one_by_one).enumerate() {
                        let bits = |h: &Option<qnav::geom::RayHit>| {
                            h.map(|h| (h.distance_m.to_bits(), h.wall))
                        };
                        assert_eq!(
                            bits(f),
                            bits(o),
                            "{name}: origin {origin:?}, first {first}, {n} rays, range {range}, ray {i}"
                        );
                    }
                    checked += n;
                }
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

/// Representations that read no lidar take the landmark rays alone: the same readings, bit for
/// bit, and the same noise draws after them, on every backend and with landmark misreads.
#[test]
fn landmark_only_observations_read_what_full_ones_do() {
    use rand::Rng;
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let free = qnav::world::free_space::FreeSpace::new(&world, robot.radius_m() + 0.05, 0.1);
    let noise = qnav::sim::SensorNoise {
        misread_prob: 0.3,
        ..qnav::sim::SensorNoise::default()
    };
    let sensors = Sensors::new(&SensorConfig::default(), &robot, &world, noise);
    assert!(sensors.lidar_draws_nothing());
    let mut poses_rng = qnav::rng::stream(3, qnav::rng::Stream::Starts);
    let poses: Vec<Pose2> = (0..40)
        .filter_map(|_| free.sample(&world, &mut poses_rng))
        .collect();
    assert!(poses.len() > 30);
    for kind in [
        BackendKind::Planar,
        BackendKind::Reference,
        BackendKind::Full,
    ] {
        let mut backend = kind.build(&world, &robot).unwrap();
        let (mut a, mut b) = (
            qnav::rng::stream(7, qnav::rng::Stream::Sensors),
            qnav::rng::stream(7, qnav::rng::Stream::Sensors),
        );
        for p in &poses {
            backend.reset(*p);
            let full = sensors.observe(backend.as_ref(), &mut a);
            let lean = sensors.observe_landmarks(backend.as_ref(), &mut b);
            assert_eq!(full.landmarks, lean.landmarks, "{kind:?} at {p:?}");
            let bits = |v: &[Option<f64>]| -> Vec<Option<u64>> {
                v.iter().map(|d| d.map(f64::to_bits)).collect()
            };
            assert_eq!(
                bits(&full.landmark_distances_m),
                bits(&lean.landmark_distances_m),
                "{kind:?} at {p:?}"
            );
            assert_eq!((full.pose, full.contact), (lean.pose, lean.contact));
            assert!(lean.scan.hits.is_empty());
            assert_eq!(full.scan.angles_rad, lean.scan.angles_rad);
        }
        assert_eq!(
            a.random::<u64>(),
            b.random::<u64>(),
            "{kind:?}: the streams stay in step"
        );
    }
}

/// An episode of a representation that reads no lidar is the same whether an observer (which
/// needs the scans) looks or not: the scans it skips change nothing.
#[test]
fn skipping_unread_scans_changes_no_episode() {
    use qnav::env::{EpisodeObserver, Outcome, Snapshot, Step};
    use qnav::sim::{ActionOutcome, BasicAction};
    struct Looks(usize);
    impl EpisodeObserver for Looks {
        fn begin_episode(&mut self, _: u64, _: Snapshot<'_>) {}
        fn basic_action(
            &mut self,
            _: BasicAction,
            _: &ActionOutcome,
            _: Option<Outcome>,
            now: Snapshot<'_>,
        ) {
            self.0 += now.observation.scan.hits.len();
        }
        fn qualitative_action(&mut self, _: usize, _: Option<&[f64]>, _: &Step) {}
    }
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    for kind in [
        qnav::repr::ReprKind::Coordinates,
        qnav::repr::ReprKind::ColorOnly,
    ] {
        let spec = qnav::agent::setup::AgentSpec {
            repr: qnav::repr::ReprConfig::new(kind),
            sensors: SensorConfig::default(),
            actions: qnav::sim::ActionSpec::default(),
            env: qnav::env::EnvConfig::default(),
        };
        let build = || {
            qnav::agent::setup::build_env(
                &spec,
                &world,
                &robot,
                BackendKind::Planar,
                &DynamicsProfile::paper(),
            )
            .unwrap()
        };
        let (mut plain, mut watched) = (build(), build());
        let start = world.first_start();
        plain.reset(11, start).unwrap();
        watched.reset(11, start).unwrap();
        let mut looks = Looks(0);
        for i in 0..300 {
            let a = (i * 7 + i / 5) % 3;
            let (p, w) = (plain.step(a), watched.step_observed(a, &mut looks));
            assert_eq!(p.encoding.encoded, w.encoding.encoded, "{kind:?} step {i}");
            assert_eq!((p.outcome, p.basic_actions), (w.outcome, w.basic_actions));
            assert_eq!(plain.sim().pose(), watched.sim().pose());
            if p.terminated || p.truncated {
                plain.reset(12 + i as u64, start).unwrap();
                watched.reset(12 + i as u64, start).unwrap();
            }
        }
        assert!(looks.0 > 0, "the observer saw the scans");
        plain.step(0);
        assert!(
            plain.observation().scan.hits.is_empty(),
            "{kind:?}: no scan was taken"
        );
    }
}

/// Reading into a reused observation gives what a fresh one gives, bit for bit, with the same
/// noise draws, for the full scan and for the landmark rays alone, with every kind of noise.
#[test]
fn observing_in_place_equals_observing_afresh() {
    let world = qnav::bundled::world("office").unwrap();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let free = qnav::world::free_space::FreeSpace::new(&world, robot.radius_m() + 0.05, 0.1);
    let noise = qnav::sim::SensorNoise {
        range_sigma_m: 0.01,
        dropout_prob: 0.1,
        misread_prob: 0.2,
    };
    let sensors = Sensors::new(&SensorConfig::default(), &robot, &world, noise);
    let mut poses_rng = qnav::rng::stream(4, qnav::rng::Stream::Starts);
    let mut backend = BackendKind::Planar.build(&world, &robot).unwrap();
    let (mut a, mut b) = (
        qnav::rng::stream(9, qnav::rng::Stream::Sensors),
        qnav::rng::stream(9, qnav::rng::Stream::Sensors),
    );
    let mut reused = sensors.blank_observation();
    let mut checked = 0;
    for k in 0..60 {
        let Some(p) = free.sample(&world, &mut poses_rng) else {
            continue;
        };
        backend.reset(p);
        let (fresh, lean) = (k % 3 == 0, k % 3 == 1);
        let want = if lean {
            sensors.observe_landmarks(backend.as_ref(), &mut a)
        } else {
            sensors.observe(backend.as_ref(), &mut a)
        };
        if fresh {
            reused = sensors.blank_observation();
        }
        if lean {
            sensors.observe_landmarks_into(backend.as_ref(), &mut b, &mut reused);
        } else {
            sensors.observe_into(backend.as_ref(), &mut b, &mut reused);
        }
        assert_eq!(format!("{want:?}"), format!("{reused:?}"), "pose {k}");
        checked += 1;
    }
    assert!(checked > 40);
    use rand::Rng;
    assert_eq!(
        a.random::<u64>(),
        b.random::<u64>(),
        "the streams stay in step"
    );
}
