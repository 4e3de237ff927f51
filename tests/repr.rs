//! The representations encode what they should: the discrete keys hold exactly their parts,
//! GRLPR generalises over landmarks but never over RLPR, and the metric ones tile-code sensibly.

mod common;

use qnav::geom::Pose2;
use qnav::repr::{Encoded, Encoder, ReprConfig, ReprKind, UNKNOWN_CODE};
use qnav::sensors::{Observation, SensorConfig, Sensors};
use qnav::sim::{BackendKind, DynamicsProfile};
use qnav::world::World;
use std::collections::BTreeSet;

struct Rig {
    world: World,
    robot: qnav::robot::DiffDrive,
    sensors: Sensors,
}

impl Rig {
    fn new(world: &str) -> Self {
        let world = qnav::bundled::world(world).unwrap();
        let robot = qnav::bundled::robot("diffbot").unwrap();
        let sensors = Sensors::new(
            &SensorConfig::default(),
            &robot,
            &world,
            DynamicsProfile::ideal().sensor,
        );
        Self {
            world,
            robot,
            sensors,
        }
    }

    fn observe(&self, pose: Pose2) -> Observation {
        let mut b = BackendKind::Reference
            .build(&self.world, &self.robot)
            .unwrap();
        b.reset(pose);
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        self.sensors.observe(b.as_ref(), &mut rng)
    }

    fn encoder(&self, config: ReprConfig) -> Encoder {
        Encoder::new(config, &self.robot, &self.world, &self.sensors).unwrap()
    }
}

fn key(e: &Encoded) -> Vec<u32> {
    match e {
        Encoded::Key(k) => k.0.clone(),
        Encoded::Tiles(_) => panic!("expected a key"),
    }
}

fn tiles(e: &Encoded) -> Vec<u32> {
    match e {
        Encoded::Tiles(t) => t.clone(),
        Encoded::Key(_) => panic!("expected tiles"),
    }
}

// Office start 0: (1.5, 0.6) facing +x; landmarks [0 0 0 - 17 17 17]; RLPR 110011 00000.
fn start0() -> Pose2 {
    Pose2::new(1.5, 0.6, 0.0)
}

#[test]
fn discrete_keys_hold_their_parts() {
    let rig = Rig::new("office");
    let obs = rig.observe(start0());
    let only = key(&rig
        .encoder(ReprConfig::new(ReprKind::ColorOnly))
        .encode(&obs)
        .encoded);
    assert_eq!(
        only,
        vec![1, 1, 1, 0, 18, 18, 18],
        "landmark id + 1, none = 0"
    );
    let enc = rig
        .encoder(ReprConfig::new(ReprKind::ColorRlpr))
        .encode(&obs);
    assert_eq!(enc.rlpr.to_string(), "110011 00000");
    assert_eq!(
        key(&enc.encoded),
        [only.clone(), vec![u32::from(enc.rlpr.0)]].concat()
    );
    let near = key(&rig
        .encoder(ReprConfig::new(ReprKind::NearRlpr))
        .encode(&obs)
        .encoded);
    assert_eq!(
        near,
        [only, vec![0]].concat(),
        "near-rlpr keeps only tau(R9..R13)"
    );
}

#[test]
fn landmarks_off_makes_every_reading_unknown() {
    let rig = Rig::new("office");
    let mut c = ReprConfig::new(ReprKind::ColorRlpr);
    c.landmarks = false;
    let e = rig.encoder(c);
    // Two corridors far apart with the same structure: the same key without landmarks.
    let (a, b) = (
        rig.observe(start0()),
        rig.observe(Pose2::new(7.5, 0.6, 0.0)),
    );
    let (ka, kb) = (key(&e.encode(&a).encoded), key(&e.encode(&b).encoded));
    assert_eq!(&ka[..7], &[UNKNOWN_CODE; 7]);
    assert_eq!(ka, kb);
}

#[test]
fn grlpr_shares_tiling_zero_across_landmarks_but_never_across_rlpr() {
    let rig = Rig::new("office");
    let e = rig.encoder(ReprConfig::new(ReprKind::ColorGrlpr));
    let a = e.encode(&rig.observe(start0()));
    let b = e.encode(&rig.observe(Pose2::new(7.5, 0.6, 0.0)));
    let c = e.encode(&rig.observe(Pose2::new(13.0, 4.0, 0.0)));
    assert_eq!(a.rlpr, b.rlpr);
    assert_ne!(a.landmarks, b.landmarks);
    assert_ne!(a.rlpr, c.rlpr);
    let (ta, tb, tc) = (tiles(&a.encoded), tiles(&b.encoded), tiles(&c.encoded));
    assert_eq!(ta.len(), 25, "N = 25 tilings");
    assert_eq!(
        ta[0], tb[0],
        "tiling 0 holds every colour in one tile: same RLPR, same tile"
    );
    assert_ne!(ta, tb, "different landmarks are still told apart");
    let sa: BTreeSet<u32> = ta.iter().copied().collect();
    assert!(
        tc.iter().all(|t| !sa.contains(t)),
        "a different RLPR part shares no tile"
    );
    // The unknown colour generalises too: landmarks off still lands in the same tiling-0 tile.
    let mut off = ReprConfig::new(ReprKind::ColorGrlpr);
    off.landmarks = false;
    let u = rig.encoder(off).encode(&rig.observe(start0()));
    assert_eq!(tiles(&u.encoded)[0], ta[0]);
}

#[test]
fn coordinates_tile_nearby_poses_together_and_wrap_heading() {
    let rig = Rig::new("office");
    let e = rig.encoder(ReprConfig::new(ReprKind::Coordinates));
    let t = |x: f64, y: f64, deg: f64| {
        tiles(
            &e.encode(&rig.observe(Pose2::new(x, y, deg.to_radians())))
                .encoded,
        )
    };
    let shared = |a: &[u32], b: &[u32]| a.iter().zip(b).filter(|(x, y)| x == y).count();
    let base = t(3.0, 0.6, 0.0);
    assert_eq!(base.len(), 8);
    assert!(
        shared(&base, &t(3.02, 0.6, 0.0)) >= 6,
        "2 cm away shares most tiles"
    );
    assert_eq!(shared(&base, &t(6.0, 0.6, 0.0)), 0, "3 m away shares none");
    assert!(
        shared(&t(3.0, 0.6, 359.0), &t(3.0, 0.6, 1.0)) >= 6,
        "heading wraps at 360"
    );
}

#[test]
fn color_distance_uses_landmarks_exactly_and_distances_loosely() {
    let rig = Rig::new("office");
    let e = rig.encoder(ReprConfig::new(ReprKind::ColorDistance));
    let a = tiles(&e.encode(&rig.observe(start0())).encoded);
    let b = tiles(&e.encode(&rig.observe(Pose2::new(1.52, 0.6, 0.0))).encoded);
    assert_eq!(a.len(), 8);
    assert!(a.iter().zip(&b).filter(|(x, y)| x == y).count() >= 5);
}

/// Drives randomly through the office (restarting at the next start after each contact) and
/// counts the distinct RLPR values and color-RLPR keys. The paper reports about 550,000
/// state-action pairs over a whole training run; a random drive visits a fraction of them.
fn count_distinct(actions: usize) -> (usize, usize, usize) {
    let rig = Rig::new("office");
    let e = rig.encoder(ReprConfig::new(ReprKind::ColorRlpr));
    let mut sim = qnav::sim::Simulator::new(
        BackendKind::Planar.build(&rig.world, &rig.robot).unwrap(),
        rig.robot.clone(),
        qnav::sim::ActionSpec::default(),
        DynamicsProfile::paper(),
    );
    let mut rng = qnav::rng::stream(9, qnav::rng::Stream::Dynamics);
    let mut rng_a = qnav::rng::stream(9, qnav::rng::Stream::Policy);
    let mut rng_s = qnav::rng::stream(9, qnav::rng::Stream::Sensors);
    let (mut rlpr, mut keys, mut pairs) = (BTreeSet::new(), BTreeSet::new(), BTreeSet::new());
    let mut start = 0;
    sim.reset(rig.world.starts[0]);
    let mut obs = rig.sensors.observe(sim.backend(), &mut rng_s);
    for _ in 0..actions {
        let enc = e.encode(&obs);
        let a: usize = rand::Rng::random_range(&mut rng_a, 0..3);
        rlpr.insert(enc.rlpr);
        let k = key(&enc.encoded);
        pairs.insert((k.clone(), a));
        keys.insert(k);
        let out = sim.act(qnav::sim::BasicAction::ALL[a], &mut rng);
        if out.contact {
            start = (start + 1) % rig.world.starts.len();
            sim.reset(rig.world.starts[start]);
        }
        obs = rig.sensors.observe(sim.backend(), &mut rng_s);
    }
    (rlpr.len(), keys.len(), pairs.len())
}

#[test]
fn a_random_drive_visits_many_rlpr_values() {
    let (rlpr, keys, pairs) = count_distinct(3000);
    println!(
        "3000 random actions in office: {rlpr} RLPR values, {keys} color-RLPR keys, {pairs} pairs"
    );
    assert!((20..=2048).contains(&rlpr), "{rlpr} RLPR values");
    assert!(
        keys > rlpr,
        "landmarks split RLPR values: {keys} keys for {rlpr} values"
    );
}

#[test]
#[ignore = "long: 200,000 random actions (about a minute); run for the figures"]
fn a_long_random_drive_in_the_office() {
    let (rlpr, keys, pairs) = count_distinct(200_000);
    println!(
        "200000 random actions in office: {rlpr} RLPR values, {keys} color-RLPR keys, {pairs} state-action pairs"
    );
    assert!(rlpr <= 2048);
}
