//! The trajectory measures of an evaluation run on hand-made trajectories, golden values worked
//! out by hand: a straight run along one wall, a spin in place, a run through one curve.

use qnav::geom::Pose2;
use qnav::sweep::measures::{MeasureSettings, curve_passes, measure_path, sides};
use qnav::world::World;
use qnav::world::regions::Region;

fn corridors() -> (World, Vec<Region>) {
    qnav::bundled::world_annotated("corridors").unwrap()
}

const S: MeasureSettings = MeasureSettings {
    wall_width_frac: 0.35,
    spin_basic_actions: 18,
    spin_displacement_d: 1.0,
};

/// Poses from (x0, y) heading `heading_deg`, `n` steps of `dx` along x.
fn along_x(x0: f64, y: f64, dx: f64, n: usize, heading_deg: f64) -> Vec<Pose2> {
    (0..=n)
        .map(|k| Pose2::new(x0 + dx * k as f64, y, heading_deg.to_radians()))
        .collect()
}

#[test]
fn a_straight_run_along_one_wall_follows_it_at_every_basic_action() {
    let (w, regions) = corridors();
    // The bottom corridor (y in [0, 1]) between x = 1.5 and 4.5, 0.3 m from its bottom wall,
    // heading east: the wall on the right at 0.3 m, the block's wall on the left at 0.7 m, the
    // width 1.0 m, and 0.3 < 0.35 x 1.0 at each of the 30 basic actions.
    let path = along_x(1.5, 0.3, 0.1, 30, 0.0);
    let (l, r) = sides(&w, &path[3]).unwrap();
    assert!(
        (l - 0.7).abs() < 1e-12 && (r - 0.3).abs() < 1e-12,
        "{l} {r}"
    );
    let m = measure_path(&path, &w, &regions, 0.2, &S);
    assert_eq!(m.wall_following, 30);
    assert_eq!(m.regions, ["bottom-left"]);
    assert_eq!((m.spin_actions, m.ends_in_spin), (0, false));
    assert!(m.curve_passes.is_empty());
    // On the centre line neither wall is near (0.5 of the width), heading west the same.
    let centre = along_x(4.5, 0.5, -0.1, 30, 180.0);
    assert_eq!(
        measure_path(&centre, &w, &regions, 0.2, &S).wall_following,
        0
    );
    // Heading west at 0.3 m the same wall is on the left: still one side throughout.
    let west = along_x(4.5, 0.3, -0.1, 30, 180.0);
    assert_eq!(
        measure_path(&west, &w, &regions, 0.2, &S).wall_following,
        30
    );
    // Switching sides: the first action after the switch does not count.
    let mut zigzag = along_x(1.5, 0.3, 0.1, 10, 0.0);
    zigzag.extend(along_x(2.6, 0.7, 0.1, 9, 0.0));
    assert_eq!(
        measure_path(&zigzag, &w, &regions, 0.2, &S).wall_following,
        19
    );
}

#[test]
fn a_spin_in_place_is_a_spin_at_every_basic_action_and_ends_the_run() {
    let (w, regions) = corridors();
    // 36 turns of 10 degrees on one spot in the middle of the 1 x 1 m bottom-left curve: every
    // window of 18 actions has displacement 0.
    let spin: Vec<Pose2> = (0..=36)
        .map(|k| Pose2::new(0.5, 0.5, (10.0 * f64::from(k)).to_radians()))
        .collect();
    let m = measure_path(&spin, &w, &regions, 0.2, &S);
    assert_eq!((m.spin_actions, m.ends_in_spin), (36, true));
    assert_eq!(m.regions, ["curve-bottom-left"]);
    // In the middle of a square room both rays meet walls equally far at every heading: never
    // near a wall.
    let room = crate::common::room(2.0, 2.0);
    let centre: Vec<Pose2> = (0..=36)
        .map(|k| Pose2::new(1.0, 1.0, (10.0 * f64::from(k)).to_radians()))
        .collect();
    let m = measure_path(&centre, &room, &[], 0.2, &S);
    assert_eq!((m.wall_following, m.spin_actions), (0, 36));
    assert!(m.regions.is_empty());
    // 10 steps of 0.1 m, then 20 turns on the spot, robot size 0.25 m: window i (actions
    // i+1..i+18) has displacement (10 - i) x 0.1 m for i < 10, so windows 8..12 are spins (0.2 and
    // 0.1 m, then 0), and they hold actions 9..30: 22 of the 30.
    let mut path = along_x(1.5, 0.5, 0.1, 10, 0.0);
    let end = *path.last().unwrap();
    path.extend((1..=20).map(|k| Pose2::new(end.x_m, end.y_m, (15.0 * f64::from(k)).to_radians())));
    assert_eq!(path.len(), 31);
    let m = measure_path(&path, &w, &regions, 0.25, &S);
    assert_eq!((m.spin_actions, m.ends_in_spin), (22, true));
    // Fewer basic actions than a window: no spin.
    let short = &path[20..];
    assert_eq!(measure_path(short, &w, &regions, 0.25, &S).spin_actions, 0);
}

#[test]
fn a_run_through_one_curve_is_one_pass_from_its_edge_in_to_its_edge_out() {
    let (w, regions) = corridors();
    // West along y = 0.5 into the bottom-left curve ([0, 1] x [0, 1]), turning at (0.5, 0.5),
    // north out of it: inside from (1.0, 0.5) to (0.5, 0.5) to (0.5, 1.0), 1.0 m, whatever the
    // steps (here 0.1 m, not landing on the region's edges).
    let mut path: Vec<Pose2> = (0..16)
        .map(|k| Pose2::new(2.05 - 0.1 * f64::from(k), 0.5, std::f64::consts::PI))
        .collect();
    path.push(Pose2::new(0.5, 0.5, std::f64::consts::FRAC_PI_2));
    path.extend(
        (0..16).map(|k| Pose2::new(0.5, 0.55 + 0.1 * f64::from(k), std::f64::consts::FRAC_PI_2)),
    );
    let m = measure_path(&path, &w, &regions, 0.2, &S);
    assert_eq!(m.curve_passes.len(), 1);
    assert_eq!(m.curve_passes[0].region, "curve-bottom-left");
    assert!(
        (m.curve_passes[0].path_m - 1.0).abs() < 1e-6,
        "{:?}",
        m.curve_passes
    );
    assert_eq!(m.regions, ["curve-bottom-left", "bottom-left", "left"]);
    // Starting inside the curve: no complete pass there.
    assert!(curve_passes(&path[15..], &regions).is_empty());
    // Through it and back through another: two passes, in the order entered.
    let mut both = path.clone();
    both.extend((1..=55).map(|k| Pose2::new(0.5, 2.05 + 0.1 * f64::from(k), 0.0)));
    both.extend((1..=20).map(|k| Pose2::new(0.5 + 0.1 * f64::from(k), 7.55, 0.0)));
    let passes = curve_passes(&both, &regions);
    let names: Vec<&str> = passes.iter().map(|p| p.region.as_str()).collect();
    assert_eq!(names, ["curve-bottom-left", "curve-top-left"]);
}

#[test]
fn the_measures_settings_without_a_protocol_are_the_pre_registered_ones() {
    let p = qnav::studies::reproduce::protocol::Protocol::load("paper", &[]).unwrap();
    assert_eq!(p.measures().unwrap(), MeasureSettings::PRE_REGISTERED);
}
