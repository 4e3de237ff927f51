//! Observation encodings: RLPR from a lidar scan, RLPR from exact visible walls, and each
//! representation's full encoding, on an office observation; and the cost per scan of each
//! segment source that reads the scan (wall-grouped hits, extracted lines) over random office
//! poses. Run: `cargo bench --bench repr`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use qnav::geom::Pose2;
use qnav::repr::{Encoder, ReprConfig, ReprKind, SegmentSource, rlpr};
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{BackendKind, DynamicsProfile};
use std::hint::black_box;

fn encodings(c: &mut Criterion) {
    let world = qnav::bundled::world("office").expect("office");
    let robot = qnav::bundled::robot("diffbot").expect("diffbot");
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    let mut backend = BackendKind::Reference
        .build(&world, &robot)
        .expect("backend");
    // At the junction left of the goal's dead end: many walls in view.
    backend.reset(Pose2::new(11.5, 4.0, 0.0));
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    let obs = sensors.observe(backend.as_ref(), &mut rng);

    let mut g = c.benchmark_group("rlpr");
    g.throughput(Throughput::Elements(1));
    for source in [
        SegmentSource::Lidar,
        SegmentSource::Extracted,
        SegmentSource::Exact,
    ] {
        let mut config = ReprConfig::new(ReprKind::ColorRlpr);
        config.segments = source;
        let enc = Encoder::new(config, &robot, &world, &sensors).expect("encoder");
        g.bench_function(format!("segments_{}", source.name()), |b| {
            b.iter(|| black_box(enc.segments(&obs)));
        });
        let segs = enc.segments(&obs);
        g.bench_function(format!("bits_from_{}_segments", source.name()), |b| {
            b.iter(|| black_box(rlpr(black_box(&segs), enc.regions()).bits()));
        });
    }
    g.finish();

    let mut g = c.benchmark_group("encode");
    g.throughput(Throughput::Elements(1));
    for kind in ReprKind::ALL {
        let enc = Encoder::new(ReprConfig::new(kind), &robot, &world, &sensors).expect("encoder");
        g.bench_function(kind.name(), |b| {
            b.iter(|| black_box(enc.encode(black_box(&obs))));
        });
    }
    g.finish();
}

/// Segments from one scan, per source, over 64 scans from random free office poses (a training
/// run's mix of open and cluttered views rather than one junction), at 72 and 360 rays.
fn segments_per_scan(c: &mut Criterion) {
    let world = qnav::bundled::world("office").expect("office");
    let robot = qnav::bundled::robot("diffbot").expect("diffbot");
    let free = qnav::world::free_space::FreeSpace::new(&world, 0.15, 0.05);
    let mut rng = qnav::rng::stream(3, qnav::rng::Stream::Starts);
    let poses: Vec<Pose2> = (0..64)
        .filter_map(|_| free.sample(&world, &mut rng))
        .collect();
    let mut g = c.benchmark_group("segments_per_scan");
    g.throughput(Throughput::Elements(poses.len() as u64));
    for rays in [72, 360] {
        let sensors = Sensors::new(
            &SensorConfig {
                lidar_rays: rays,
                ..SensorConfig::default()
            },
            &robot,
            &world,
            DynamicsProfile::ideal().sensor,
        );
        let mut backend = BackendKind::Reference
            .build(&world, &robot)
            .expect("backend");
        let mut noise = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        let observations: Vec<_> = poses
            .iter()
            .map(|p| {
                backend.reset(*p);
                sensors.observe(backend.as_ref(), &mut noise)
            })
            .collect();
        for source in [
            SegmentSource::Lidar,
            SegmentSource::LidarHits,
            SegmentSource::Extracted,
        ] {
            let mut config = ReprConfig::new(ReprKind::ColorRlpr);
            config.segments = source;
            let enc = Encoder::new(config, &robot, &world, &sensors).expect("encoder");
            g.bench_function(format!("{}_{rays}_rays", source.name()), |b| {
                b.iter(|| {
                    for obs in &observations {
                        black_box(enc.segments(black_box(obs)));
                    }
                });
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = encodings, segments_per_scan
}
criterion_main!(benches);
