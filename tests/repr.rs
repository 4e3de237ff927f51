//! The representations encode what they should: the discrete keys hold exactly their parts,
//! GRLPR generalises over landmarks but never over RLPR, and the metric ones tile-code sensibly.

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

fn tiles(e: &Encoded) -> Vec<u64> {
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
    let sa: BTreeSet<u64> = ta.iter().copied().collect();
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
    let shared = |a: &[u64], b: &[u64]| a.iter().zip(b).filter(|(x, y)| x == y).count();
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

/// The tilings in which the landmarks-off vector (every reading the unknown colour, N - 1) lands
/// in a tile that a vector of known colours can also occupy, for a world with `landmarks`
/// landmarks (colours 0 = none and 1..=landmarks). A tile is shared only if every dimension is.
fn tilings_shared_with_unknown(offsets: qnav::tiles::Displacement, landmarks: usize) -> Vec<usize> {
    let n = 25;
    let tc = qnav::tiles::TileCoder::new(n, offsets);
    let scale = |c: usize| vec![c as f64 / n as f64; 7];
    let unknown = tc.coords(&scale(n - 1), &[], &[]);
    let known: Vec<Vec<Vec<i64>>> = (0..=landmarks)
        .map(|c| tc.coords(&scale(c), &[], &[]))
        .collect();
    (0..n)
        .filter(|&t| (1..=7).all(|k| known.iter().any(|coords| coords[t][k] == unknown[t][k])))
        .collect()
}

/// Worked out by hand (Sec. 4.3's colour scale (i - 1) / N with N = 25, tile size 1): with uniform
/// offsets tiling t splits every colour at 25 - t, so the all-unknown vector joins every known
/// vector whose colours all lie at or above that split, in the twelve tilings 13..24 of a world
/// with 12 landmarks (`corridors`): a coherent, often visited part of the training world. With
/// Sutton's offsets (colour k split at 25 - (t (2k + 1) mod 25)) the seven splits differ, and only
/// tiling 0 (all colours in one tile) and tiling 13 (splits 12, 11, ..., 6: every ray on a
/// high-numbered wall at once) can be shared.
#[test]
fn with_sutton_offsets_the_unknown_colour_shares_almost_only_tiling_zero() {
    use qnav::tiles::Displacement;
    assert_eq!(
        tilings_shared_with_unknown(Displacement::Uniform, 12),
        [vec![0], (13..25).collect()].concat()
    );
    assert_eq!(
        tilings_shared_with_unknown(Displacement::Asymmetric, 12),
        vec![0, 13]
    );
    // The default encodes with Sutton's offsets.
    assert_eq!(
        ReprConfig::new(ReprKind::ColorGrlpr).grlpr_offsets,
        Displacement::Asymmetric
    );
}

/// Policy files written before the offsets and the tie rule were settings keep what they were
/// trained with: uniform offsets, the lowest index among ties.
#[test]
fn settings_missing_from_old_files_keep_their_old_meaning() {
    let mut repr = serde_json::to_value(ReprConfig::new(ReprKind::ColorGrlpr)).unwrap();
    repr.as_object_mut().unwrap().remove("grlpr_offsets");
    let repr: ReprConfig = serde_json::from_value(repr).unwrap();
    assert_eq!(repr.grlpr_offsets, qnav::tiles::Displacement::Uniform);
    let params: qnav::learn::QLambdaParams =
        serde_json::from_str(r#"{"alpha": 0.2, "gamma": 0.98, "lambda": 0.9, "epsilon": 0.15}"#)
            .unwrap();
    assert_eq!(params.ties, qnav::learn::policy::TieBreak::Lowest);
    assert_eq!(
        qnav::learn::QLambdaParams::default().ties,
        qnav::learn::policy::TieBreak::Random
    );
}

#[test]
fn near_grlpr_sees_only_the_immediate_surroundings_of_grlpr() {
    let rig = Rig::new("office");
    let near = rig.encoder(ReprConfig::new(ReprKind::NearGrlpr));
    let full = rig.encoder(ReprConfig::new(ReprKind::ColorGrlpr));
    // Poses on a grid: pairs with the same landmark readings and the same bits of R9..R13 but
    // different outer bits are one state to near-grlpr and two to color-grlpr.
    let mut seen: Vec<(qnav::repr::Encoding, Vec<u64>, Vec<u64>)> = Vec::new();
    let mut pairs = 0;
    for i in 0..40 {
        for j in 0..20 {
            for h in 0..4 {
                let pose = Pose2::new(
                    0.3 + 0.25 * f64::from(i),
                    0.3 + 0.25 * f64::from(j),
                    f64::from(h) * std::f64::consts::FRAC_PI_2,
                );
                if rig
                    .world
                    .nearest_wall(&pose.position())
                    .is_none_or(|(d, _)| d < 0.2)
                {
                    continue;
                }
                let obs = rig.observe(pose);
                let e = full.encode(&obs);
                let (tn, tf) = (tiles(&near.encode(&obs).encoded), tiles(&e.encoded));
                assert_eq!(tn.len(), tf.len(), "near-grlpr has GRLPR's N tilings");
                for (o, on, of) in &seen {
                    if o.landmarks == e.landmarks
                        && o.rlpr.0 >> 6 == e.rlpr.0 >> 6
                        && o.rlpr != e.rlpr
                    {
                        pairs += 1;
                        assert_eq!(on, &tn, "the outer regions are not part of near-grlpr");
                        assert_ne!(of, &tf, "color-grlpr tells them apart");
                    }
                }
                seen.push((e, tn, tf));
            }
        }
    }
    assert!(
        pairs > 0,
        "the grid has poses that differ only outside the immediate surroundings"
    );
}
