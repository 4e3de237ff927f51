//! Simulation speed per backend on the paper's office world: one physics substep, one sensor sweep
//! (7 landmark rays + 72 lidar rays), one basic action (0.25 s: 10 substeps of 25 ms, which the full
//! backend runs as 50 physics steps of 5 ms, + the sweep) and one qualitative action (color-RLPR:
//! basic actions until the observation changes).
//! `control_step` is `qnav bench`'s control step (10 physics steps of 5 ms, one landmark scan, one
//! lidar scan over 4 m, the contact check), through the same code.
//! Run: `cargo bench --bench sim`.
//! The reference backend is the baseline in the same run.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{ActionSpec, BackendKind, DynamicsProfile, Simulator, WheelCommand};
use std::hint::black_box;

const KINDS: [BackendKind; 3] = [
    BackendKind::Reference,
    BackendKind::Planar,
    BackendKind::Full,
];

fn setup() -> (qnav::world::World, qnav::robot::DiffDrive) {
    let world = qnav::bundled::world("office").expect("bundled office world");
    let robot = qnav::bundled::robot("diffbot").expect("bundled diffbot");
    (world, robot)
}

fn physics_step(c: &mut Criterion) {
    let (world, robot) = setup();
    let mut g = c.benchmark_group("physics_step");
    g.throughput(Throughput::Elements(1));
    for kind in KINDS {
        let mut backend = kind.build(&world, &robot).expect("backend");
        backend.reset(world.starts[0]);
        // Slow in-place turning keeps the robot clear of walls for as long as the bench runs.
        let turn = WheelCommand {
            left_radps: -1.0,
            right_radps: 1.0,
        };
        g.bench_function(kind.name(), |b| {
            b.iter(|| backend.step(black_box(&turn), 0.005));
        });
    }
    g.finish();
}

fn sensor_sweep(c: &mut Criterion) {
    let (world, robot) = setup();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    let mut g = c.benchmark_group("sensor_sweep_7_plus_72_rays");
    g.throughput(Throughput::Elements(1));
    for kind in KINDS {
        let mut backend = kind.build(&world, &robot).expect("backend");
        backend.reset(world.starts[0]);
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        g.bench_function(kind.name(), |b| {
            b.iter(|| black_box(sensors.observe(backend.as_ref(), &mut rng)));
        });
    }
    // The same sweep through rapier's BVH scene queries instead of the static-wall caster.
    let mut rapier = qnav::sim::planar::PlanarBackend::new(&world, &robot);
    rapier.use_rapier_rays(true);
    qnav::sim::Backend::reset(&mut rapier, world.starts[0]);
    let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
    g.bench_function("planar_rapier_queries", |b| {
        b.iter(|| black_box(sensors.observe(&rapier, &mut rng)));
    });
    g.finish();
}

fn control_step(c: &mut Criterion) {
    use qnav::bench::{BenchSettings, workloads};
    let (world, robot) = setup();
    let settings = BenchSettings::default();
    let sensors = Sensors::new(
        &workloads::sensor_config(&settings, &robot),
        &robot,
        &world,
        DynamicsProfile::ideal().sensor,
    );
    let wheels = workloads::turn_command(&robot, settings.turn_rate_radps);
    let mut g = c.benchmark_group("control_step_10x5ms_7_plus_72_rays_4m");
    g.throughput(Throughput::Elements(1));
    for kind in KINDS {
        let mut backend = kind.build(&world, &robot).expect("backend");
        backend.reset(world.starts[0]);
        let mut rng = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                workloads::control_step(backend.as_mut(), &sensors, &wheels, &settings, &mut rng);
            });
        });
    }
    g.finish();
}

fn basic_action(c: &mut Criterion) {
    let (world, robot) = setup();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        DynamicsProfile::paper().sensor,
    );
    let mut g = c.benchmark_group("basic_action_with_sensing");
    g.throughput(Throughput::Elements(1));
    for kind in KINDS {
        let mut sim = Simulator::new(
            kind.build(&world, &robot).expect("backend"),
            robot.clone(),
            ActionSpec::default(),
            DynamicsProfile::paper(),
        );
        sim.reset(world.starts[0]);
        let mut rng_s = qnav::rng::stream(0, qnav::rng::Stream::Sensors);
        // An action's worth of substeps turning in place: the robot never reaches a wall, so
        // every iteration costs a full action (contact would end it early).
        let (l, r) = robot.wheel_speeds(0.0, 0.7);
        let turn = WheelCommand {
            left_radps: l,
            right_radps: r,
        };
        let substeps = sim.actions().substeps();
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                let out = sim.run(black_box(&turn), substeps);
                black_box((out, sensors.observe(sim.backend(), &mut rng_s)))
            });
        });
    }
    g.finish();
}

fn qualitative_action(c: &mut Criterion) {
    use qnav::agent::setup::{AgentSpec, build_env};
    let (world, robot) = setup();
    let spec = AgentSpec {
        repr: qnav::repr::ReprConfig::new(qnav::repr::ReprKind::ColorRlpr),
        sensors: SensorConfig::default(),
        actions: ActionSpec::default(),
        env: qnav::env::EnvConfig::default(),
    };
    let mut g = c.benchmark_group("qualitative_action_color_rlpr");
    for kind in KINDS {
        let mut env =
            build_env(&spec, &world, &robot, kind, &DynamicsProfile::ideal()).expect("env");
        // Office start 0, facing along the bottom corridor: one forward qualitative action.
        g.bench_function(kind.name(), |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    env.reset(0, world.starts[0]).expect("reset");
                    let t = std::time::Instant::now();
                    black_box(env.step(0));
                    total += t.elapsed();
                }
                total
            });
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = physics_step, sensor_sweep, control_step, basic_action, qualitative_action
}
criterion_main!(benches);
