//! RLPR on hand-worked cases (`tests/fixtures/rlpr_golden.toml`, each with the reasoning behind
//! its bits), for both segment sources.

use crate::common;

use qnav::geom::{P2, Pose2, Segment2};
use qnav::repr::{Encoder, ReprConfig, ReprKind, RlprBits, SegmentSource};
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{BackendKind, DynamicsProfile};
use qnav::world::{Goal, Wall, World};
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Fixture {
    case: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    why: String,
    pose: [f64; 3],
    walls: Vec<[[f64; 2]; 2]>,
    bits: String,
}

fn world_of(case: &Case) -> World {
    World {
        name: case.name.clone(),
        description: case.why.clone(),
        wall_height_m: 0.5,
        wall_thickness_m: 0.05,
        robot_radius_m: 0.1,
        walls: case
            .walls
            .iter()
            .map(|[a, b]| Wall {
                segment: Segment2::new(P2::new(a[0], a[1]), P2::new(b[0], b[1])),
                landmark: None,
                color: None,
            })
            .collect(),
        starts: vec![Pose2::new(
            case.pose[0],
            case.pose[1],
            case.pose[2].to_radians(),
        )],
        goal: Goal::Circle {
            center: P2::new(100.0, 100.0),
            radius_m: 1.0,
        },
    }
}

fn bits_of(case: &Case, source: SegmentSource, lidar_rays: usize) -> RlprBits {
    let world = world_of(case);
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let sensors = Sensors::new(
        &SensorConfig {
            lidar_rays,
            ..SensorConfig::default()
        },
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    let mut config = ReprConfig::new(ReprKind::ColorRlpr);
    config.segments = source;
    let encoder = Encoder::new(config, &robot, &world, &sensors).unwrap();
    let mut backend = BackendKind::Reference.build(&world, &robot).unwrap();
    backend.reset(world.starts[0]);
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    let obs = sensors.observe(backend.as_ref(), &mut rng);
    encoder.encode(&obs).rlpr
}

#[test]
fn golden_cases_hold_for_every_segment_source() {
    let text =
        std::fs::read_to_string(common::repo_path("tests/fixtures/rlpr_golden.toml")).unwrap();
    let fixture: Fixture = toml::from_str(&text).unwrap();
    assert!(fixture.case.len() >= 7);
    let mut failures = Vec::new();
    for case in &fixture.case {
        let want = RlprBits::parse(&case.bits).unwrap_or_else(|| panic!("{}: bad bits", case.name));
        for (source, rays) in [
            (SegmentSource::Exact, 72),
            (SegmentSource::Lidar, 72),
            (SegmentSource::Lidar, 360),
            (SegmentSource::LidarHits, 360),
            (SegmentSource::Extracted, 72),
            (SegmentSource::Extracted, 360),
        ] {
            let got = bits_of(case, source, rays);
            if got != want {
                failures.push(format!(
                    "{} ({} {rays} rays): got {got}, expected {want}",
                    case.name,
                    source.name()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
