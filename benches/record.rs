//! What recording costs: the same run with and without an MCAP recording of every basic action
//! (into memory, so that the disk does not enter the figure), on the planar backend in the office
//! world. Two runs: greedy test runs from all 20 starts (at most 300 basic actions each) of a
//! color-RLPR agent trained for 300 episodes, recorded into one file as `qnav eval --mcap` does,
//! and a 400-action random drive (`qnav sim --mcap`). Throughput is in basic actions. After
//! criterion's figures it prints the ratio of medians, timed alternately in the same process, and
//! the bytes per basic action. Run: `cargo bench --bench record`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use qnav::agent::episode::{Agent, run_episode, test_episode};
use qnav::agent::setup::{AgentSpec, build_env};
use qnav::env::{EnvConfig, NavEnv};
use qnav::learn::QLambdaParams;
use qnav::record::{McapSink, MemoryFile, Recorder, RecordingSetup, RecordingStats, RunKind};
use qnav::repr::{ReprConfig, ReprKind};
use qnav::run::drive::{self, DrivePolicy, OnContact};
use qnav::run::stop::StopToken;
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{ActionSpec, BackendKind, DynamicsProfile, Simulator};
use qnav::world::World;
use std::time::{Duration, Instant};

const DRIVE_STEPS: usize = 400;

fn memory_recorder(setup: RecordingSetup) -> (Recorder, MemoryFile) {
    let file = MemoryFile::new();
    let mut r = Recorder::new(setup);
    r.add_sink(Box::new(
        McapSink::new(file.clone(), "memory").expect("sink"),
    ))
    .expect("channels");
    (r, file)
}

struct Evaluation {
    env: NavEnv,
    agent: Agent,
    world: World,
}

impl Evaluation {
    fn new(world: &World) -> Self {
        let robot = qnav::bundled::robot("diffbot").expect("diffbot");
        let kind = ReprKind::ColorRlpr;
        let spec = AgentSpec {
            repr: ReprConfig::new(kind),
            sensors: SensorConfig::default(),
            actions: ActionSpec::default(),
            env: EnvConfig {
                max_basic_actions: 300,
                ..EnvConfig::default()
            },
        };
        let mut env = build_env(
            &spec,
            world,
            &robot,
            BackendKind::Planar,
            &DynamicsProfile::paper(),
        )
        .expect("env");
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
        Self {
            env,
            agent,
            world: world.clone(),
        }
    }

    /// A greedy run from every start, one after another: the same work every time.
    fn run(&mut self, record: bool) -> (usize, Option<(RecordingStats, usize)>) {
        let mut recorder = record
            .then(|| memory_recorder(RecordingSetup::for_env(&self.env, RunKind::Evaluation)));
        let mut steps = 0;
        for (i, start) in self.world.starts.iter().enumerate() {
            let (env, agent, e) = (&mut self.env, &mut self.agent, i as u64);
            let r = match recorder.as_mut() {
                Some((rec, _)) => test_episode(env, agent, 0, e, *start, rec),
                None => run_episode(env, agent, 0, e, *start, false),
            };
            steps += r.expect("run").basic_actions;
        }
        let recording = recorder.map(|(rec, file)| (rec.finish().expect("recording"), file.len()));
        (steps, recording)
    }
}

struct Drive {
    sim: Simulator,
    sensors: Sensors,
    world: World,
}

impl Drive {
    fn new(world: &World) -> Self {
        let robot = qnav::bundled::robot("diffbot").expect("diffbot");
        let dynamics = DynamicsProfile::paper();
        let sensors = Sensors::new(
            &SensorConfig::default(),
            &robot,
            world,
            dynamics.sensor.clone(),
        );
        let backend = BackendKind::Planar
            .build_with(world, &robot, &dynamics.physics)
            .expect("backend");
        let sim = Simulator::new(backend, robot, ActionSpec::default(), dynamics);
        Self {
            sim,
            sensors,
            world: world.clone(),
        }
    }

    fn run(&mut self, record: bool) -> (usize, Option<(RecordingStats, usize)>) {
        let starts = self.world.starts.clone();
        let drive = drive::Drive {
            policy: DrivePolicy::Random,
            starts: &starts,
            on_contact: OnContact::Restart,
            steps: DRIVE_STEPS,
            seed: 1,
        };
        if !record {
            drive.run(&mut self.sim, &self.sensors).expect("drive");
            return (DRIVE_STEPS, None);
        }
        let setup =
            RecordingSetup::for_drive(&self.world, &self.sim, &self.sensors).expect("setup");
        let (mut rec, file) = memory_recorder(setup);
        let s = &self.sensors;
        drive
            .run_observed(&mut self.sim, s, &mut rec, &StopToken::new())
            .expect("drive");
        let stats = rec.finish().expect("recording");
        (DRIVE_STEPS, Some((stats, file.len())))
    }
}

/// Medians of alternate timings of the two variants, and the recording's sizes.
fn compare(name: &str, mut run: impl FnMut(bool) -> (usize, Option<(RecordingStats, usize)>)) {
    let (mut plain, mut recorded) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..15 {
        let t = Instant::now();
        run(false);
        plain.push(t.elapsed());
        let t = Instant::now();
        let (steps, rec) = run(true);
        recorded.push(t.elapsed());
        last = rec.map(|r| (steps, r));
    }
    let median = |v: &mut Vec<Duration>| {
        v.sort();
        v[v.len() / 2]
    };
    let (p, r) = (median(&mut plain), median(&mut recorded));
    if let Some((steps, (stats, file_bytes))) = last {
        let n = steps as f64;
        println!(
            "{name}: recording every basic action takes {:.2}x the time of not recording \
             ({:.0} vs {:.0} us per basic action); {:.0} bytes per basic action in the file \
             (zstd), {:.0} before compression; {} messages for {steps} basic actions",
            r.as_secs_f64() / p.as_secs_f64(),
            r.as_secs_f64() * 1e6 / n,
            p.as_secs_f64() * 1e6 / n,
            file_bytes as f64 / n,
            stats.bytes() as f64 / n,
            stats.messages()
        );
    }
}

fn recording(c: &mut Criterion) {
    let world = qnav::bundled::world("office").expect("office");
    let mut evaluation = Evaluation::new(&world);
    let mut drive = Drive::new(&world);
    let (steps, _) = evaluation.run(false);
    let mut g = c.benchmark_group("record");
    g.sample_size(20);
    g.throughput(Throughput::Elements(steps as u64));
    for record in [false, true] {
        let what = if record { "recorded" } else { "plain" };
        g.bench_function(format!("eval_{steps}_basic_actions_{what}"), |b| {
            b.iter(|| evaluation.run(record));
        });
    }
    g.throughput(Throughput::Elements(DRIVE_STEPS as u64));
    for record in [false, true] {
        let what = if record { "recorded" } else { "plain" };
        g.bench_function(format!("drive_{DRIVE_STEPS}_basic_actions_{what}"), |b| {
            b.iter(|| drive.run(record));
        });
    }
    g.finish();
    compare("greedy test runs", |r| evaluation.run(r));
    compare("random drive", |r| drive.run(r));
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = recording
}
criterion_main!(benches);
