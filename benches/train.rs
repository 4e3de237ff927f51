//! Training throughput per representation on the planar backend in the office world: one
//! learning episode (Watkins Q(lambda) on qualitative actions) from an agent trained for 300
//! episodes, so that the measured episode is a typical mid-training one. Throughput is in basic
//! actions; episodes/s is the inverse of the time. Run: `cargo bench --bench train`.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use qnav::agent::episode::{Agent, run_episode};
use qnav::agent::setup::{AgentSpec, build_env};
use qnav::env::EnvConfig;
use qnav::learn::QLambdaParams;
use qnav::repr::{ReprConfig, ReprKind};
use qnav::sensors::SensorConfig;
use qnav::sim::{ActionSpec, BackendKind, DynamicsProfile};

fn training(c: &mut Criterion) {
    let world = qnav::bundled::world("office").expect("office");
    let robot = qnav::bundled::robot("diffbot").expect("diffbot");
    let mut g = c.benchmark_group("training_episode");
    g.sample_size(20);
    // The reference backend (analytic, exact geometry) is the baseline, measured in the same run.
    for (kind, backend) in [
        (ReprKind::ColorRlpr, BackendKind::Reference),
        (ReprKind::ColorRlpr, BackendKind::Planar),
        (ReprKind::ColorGrlpr, BackendKind::Planar),
        (ReprKind::ColorOnly, BackendKind::Planar),
        (ReprKind::Coordinates, BackendKind::Planar),
        (ReprKind::ColorDistance, BackendKind::Planar),
    ] {
        let spec = AgentSpec {
            repr: ReprConfig::new(kind),
            sensors: SensorConfig::default(),
            actions: ActionSpec::default(),
            env: EnvConfig::default(),
        };
        let mut env =
            build_env(&spec, &world, &robot, backend, &DynamicsProfile::paper()).expect("env");
        let mut agent = Agent::new(
            kind,
            env.encoder().tiles_per_input(),
            spec.repr.table_size,
            QLambdaParams::default(),
        );
        for ep in 0..300 {
            let start = world.starts[ep as usize % world.starts.len()];
            run_episode(&mut env, &mut agent, 0, ep, start, true).expect("episode");
        }
        // The measured episode: always the same one (episode 300 from start 0), so every sample
        // does the same work.
        let probe = run_episode(&mut env, &mut agent.clone(), 0, 300, world.starts[0], true)
            .expect("episode");
        g.throughput(Throughput::Elements(probe.basic_actions as u64));
        g.bench_function(
            format!(
                "{}_{}_{}_basic_actions",
                backend.name(),
                kind.name(),
                probe.basic_actions
            ),
            |b| {
                b.iter_batched(
                    || agent.clone(),
                    |mut a| {
                        run_episode(&mut env, &mut a, 0, 300, world.starts[0], true)
                            .expect("episode")
                    },
                    BatchSize::LargeInput,
                );
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = training
}
criterion_main!(benches);
