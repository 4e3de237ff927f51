//! Recordings in memory, read back with the mcap crate: the channels and their schemas, message
//! counts against what was simulated, simulation-time stamps that only increase, byte-identical
//! files for the same seed, runs that recording does not change, and files cut short (an
//! interrupted run) that still read up to their last complete chunk.

use crate::common;

use qnav::agent::episode::{Agent, EpisodeResult, run_episode, test_episode, train_episode};
use qnav::agent::setup::{AgentSpec, build_env};
use qnav::env::{EnvConfig, NavEnv};
use qnav::learn::QLambdaParams;
use qnav::record::{
    EPISODE_GAP_NS, EPOCH_NS, McapSink, MemoryFile, Recorder, RecordingSetup, RecordingStats,
    RunKind, Topic,
};
use qnav::repr::{ReprConfig, ReprKind};
use qnav::run::drive::{Drive, DrivePolicy, OnContact};
use qnav::run::stop::StopToken;
use qnav::sensors::{SensorConfig, Sensors};
use qnav::sim::{ActionSpec, BackendKind, DynamicsProfile, Simulator};
use std::collections::BTreeMap;
use std::path::Path;

fn world() -> qnav::world::World {
    qnav::world::file::parse(common::TINY_WORLD, Path::new("tiny.toml")).unwrap()
}

fn env() -> NavEnv {
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let spec = AgentSpec {
        repr: ReprConfig::new(ReprKind::ColorRlpr),
        sensors: SensorConfig::default(),
        actions: ActionSpec::default(),
        env: EnvConfig {
            max_basic_actions: 200,
            ..EnvConfig::default()
        },
    };
    let dynamics = DynamicsProfile::resolve("paper").unwrap();
    build_env(&spec, &world(), &robot, BackendKind::Planar, &dynamics).unwrap()
}

fn agent(env: &NavEnv) -> Agent {
    Agent::new(
        ReprKind::ColorRlpr,
        env.encoder().tiles_per_input(),
        1 << 16,
        QLambdaParams::default(),
    )
}

/// `episodes` learning episodes from the first start, recorded in memory when `record`.
fn run(episodes: u64, record: bool) -> (Vec<EpisodeResult>, Option<(Vec<u8>, RecordingStats)>) {
    let mut env = env();
    let mut agent = agent(&env);
    let start = env.world().starts[0];
    let file = MemoryFile::new();
    let mut recorder = record.then(|| {
        let mut r = Recorder::new(RecordingSetup::for_env(&env, RunKind::Training));
        r.add_sink(Box::new(McapSink::new(file.clone(), "memory").unwrap()))
            .unwrap();
        r
    });
    let results = (0..episodes)
        .map(|e| match recorder.as_mut() {
            Some(r) => train_episode(&mut env, &mut agent, 5, e, start, r),
            None => run_episode(&mut env, &mut agent, 5, e, start, true),
        })
        .collect::<qnav::Result<Vec<_>>>()
        .unwrap();
    let recording = recorder.map(|r| {
        let stats = r.finish().unwrap();
        (file.bytes(), stats)
    });
    (results, recording)
}

struct Read {
    topic: String,
    schema: String,
    schema_encoding: String,
    encoding: String,
    log_time: u64,
    publish_time: u64,
    data: Vec<u8>,
}

/// Every message of a recording in file order, and the first error if it was cut short.
fn read(bytes: &[u8]) -> (Vec<Read>, Option<mcap::McapError>) {
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        match m {
            Ok(m) => {
                let schema = m.channel.schema.as_ref().unwrap();
                out.push(Read {
                    topic: m.channel.topic.clone(),
                    schema: schema.name.clone(),
                    schema_encoding: schema.encoding.clone(),
                    encoding: m.channel.message_encoding.clone(),
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                    data: m.data.into_owned(),
                });
            }
            Err(e) => return (out, Some(e)),
        }
    }
    (out, None)
}

fn count(messages: &[Read], topic: Topic) -> u64 {
    messages.iter().filter(|m| m.topic == topic.name()).count() as u64
}

/// How often the path is written in an episode of `n` basic actions: at its start, every tenth
/// action and at its last.
fn path_messages(n: u64) -> u64 {
    1 + n / 10 + u64::from(!n.is_multiple_of(10))
}

#[test]
fn a_recording_has_every_channel_and_a_message_per_instant() {
    let (results, recording) = run(3, true);
    let (bytes, stats) = recording.unwrap();
    let (messages, err) = read(&bytes);
    assert!(err.is_none(), "a finished file reads to its end: {err:?}");

    let mut channels = BTreeMap::new();
    for m in &messages {
        channels.insert(
            m.topic.clone(),
            (
                m.schema.clone(),
                m.schema_encoding.clone(),
                m.encoding.clone(),
            ),
        );
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let declared: BTreeMap<String, (String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (
                c.topic.clone(),
                (
                    s.name.clone(),
                    s.encoding.clone(),
                    c.message_encoding.clone(),
                ),
            )
        })
        .collect();
    let pb = |name: &str| {
        (
            name.to_owned(),
            "protobuf".to_owned(),
            "protobuf".to_owned(),
        )
    };
    let want: BTreeMap<String, (String, String, String)> = [
        ("/tf", pb("foxglove.FrameTransforms")),
        ("/scene/walls", pb("foxglove.SceneUpdate")),
        ("/scene/goal", pb("foxglove.SceneUpdate")),
        ("/scene/robot", pb("foxglove.SceneUpdate")),
        ("/scan", pb("foxglove.LaserScan")),
        ("/landmarks", pb("foxglove.SceneUpdate")),
        ("/rlpr", pb("foxglove.SceneUpdate")),
        ("/trajectory", pb("foxglove.PosesInFrame")),
        ("/pose", pb("foxglove.PoseInFrame")),
        (
            "/rl/step",
            ("qnav.RlStep".into(), "jsonschema".into(), "json".into()),
        ),
        ("/log", pb("foxglove.Log")),
    ]
    .into_iter()
    .map(|(t, s)| (t.to_owned(), s))
    .collect();
    assert_eq!(declared, want, "declared channels");
    assert_eq!(channels, want, "channels with messages");
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd"),
        "zstd chunks"
    );
    assert!(
        summary.chunk_indexes.len() >= 3,
        "a chunk per episode at least"
    );

    let episodes = results.len() as u64;
    let basic: u64 = results.iter().map(|r| r.basic_actions as u64).sum();
    let qualitative: u64 = results.iter().map(|r| r.qualitative_actions as u64).sum();
    for t in [Topic::Tf, Topic::Pose, Topic::Scan, Topic::Landmarks] {
        assert_eq!(
            count(&messages, t),
            episodes + basic,
            "{t:?}: one per instant"
        );
    }
    for t in [Topic::Walls, Topic::Goal, Topic::Robot] {
        assert_eq!(count(&messages, t), 1, "{t:?} once");
    }
    assert_eq!(count(&messages, Topic::RlStep), qualitative);
    assert_eq!(count(&messages, Topic::Log), 2 * episodes, "begin and end");
    let path: u64 = results
        .iter()
        .map(|r| path_messages(r.basic_actions as u64))
        .sum();
    assert_eq!(count(&messages, Topic::Trajectory), path);
    let rlpr = count(&messages, Topic::Rlpr);
    assert!(rlpr >= episodes && rlpr <= episodes + basic, "{rlpr}");

    assert_eq!(stats.episodes, episodes);
    assert_eq!(stats.basic_actions, basic);
    assert_eq!(stats.messages(), messages.len() as u64);
    let payload: u64 = messages.iter().map(|m| m.data.len() as u64).sum();
    assert_eq!(stats.bytes(), payload);
}

#[test]
fn times_are_simulation_time_and_only_increase() {
    let (results, recording) = run(3, true);
    let (bytes, _) = recording.unwrap();
    let (messages, _) = read(&bytes);
    assert_eq!(
        messages[0].log_time, EPOCH_NS,
        "the first instant is the epoch"
    );
    let mut last_on: BTreeMap<&str, u64> = BTreeMap::new();
    for (i, m) in messages.iter().enumerate() {
        assert_eq!(m.publish_time, m.log_time);
        if i > 0 {
            assert!(
                m.log_time >= messages[i - 1].log_time,
                "message {i} went back"
            );
        }
        if let Some(prev) = last_on.insert(&m.topic, m.log_time) {
            assert!(m.log_time > prev, "{}: two messages at {prev}", m.topic);
        }
    }
    // Each episode lasts its basic actions' simulated time (0.25 s each, shorter on contact).
    let tf: Vec<u64> = messages
        .iter()
        .filter(|m| m.topic == "/tf")
        .map(|m| m.log_time)
        .collect();
    let mut at = 0;
    let mut prev_end = None;
    for r in &results {
        let begin = tf[at];
        let end = tf[at + r.basic_actions];
        if let Some(p) = prev_end {
            assert_eq!(begin, p + EPISODE_GAP_NS, "episodes are one gap apart");
        }
        let per_action = (end - begin) as f64 / r.basic_actions as f64;
        assert!(
            per_action <= 0.25e9 + 1.0 && per_action > 0.2e9,
            "{per_action} ns per basic action"
        );
        prev_end = Some(end);
        at += r.basic_actions + 1;
    }
    // The timestamp inside a message is its log time.
    use prost::Message;
    for m in messages.iter().filter(|m| m.topic == "/tf") {
        let tf = foxglove::messages::FrameTransforms::decode(m.data.as_slice()).unwrap();
        let names: Vec<(&str, &str)> = tf
            .transforms
            .iter()
            .map(|t| (t.parent_frame_id.as_str(), t.child_frame_id.as_str()))
            .collect();
        assert_eq!(
            names,
            [
                ("map", "odom"),
                ("odom", "base_link"),
                ("base_link", "base_scan")
            ]
        );
        for t in &tf.transforms {
            assert_eq!(t.timestamp.unwrap().total_nanos(), m.log_time);
        }
    }
    for m in messages.iter().filter(|m| m.topic == "/rl/step") {
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let ns = v["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
            + v["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(ns, m.log_time);
        assert!(v["q_values"]["forward"].is_number(), "{v}");
        assert_eq!(v["observation"]["landmarks"].as_array().unwrap().len(), 7);
        assert_eq!(v["observation"]["rlpr"].as_array().unwrap().len(), 11);
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_recording_changes_nothing() {
    let (a, ra) = run(2, true);
    let (b, rb) = run(2, true);
    let (plain, _) = run(2, false);
    assert_eq!(ra.unwrap().0, rb.unwrap().0, "byte-identical recordings");
    assert_eq!(a, b);
    assert_eq!(a, plain, "recording does not change the episodes");
}

#[test]
fn a_file_cut_short_reads_up_to_its_last_complete_chunk() {
    let (_, recording) = run(3, true);
    let (bytes, _) = recording.unwrap();
    let (all, _) = read(&bytes);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let last = summary
        .chunk_indexes
        .iter()
        .max_by_key(|c| c.chunk_start_offset)
        .unwrap();
    let cut = (last.chunk_start_offset + last.chunk_length / 2) as usize;
    let (got, err) = read(&bytes[..cut]);
    assert!(
        err.is_some(),
        "a cut file ends in an error after its last message"
    );
    let before = all
        .iter()
        .filter(|m| m.log_time < last.message_start_time)
        .count();
    assert!(before > 0);
    assert_eq!(got.len(), before, "every message before the cut chunk");
    for (g, a) in got.iter().zip(&all) {
        assert_eq!(
            (&g.topic, g.log_time, &g.data),
            (&a.topic, a.log_time, &a.data)
        );
    }
}

#[test]
fn a_recorder_dropped_mid_run_leaves_a_complete_file() {
    let mut env = env();
    let mut agent = agent(&env);
    let file = MemoryFile::new();
    {
        let mut r = Recorder::new(RecordingSetup::for_env(&env, RunKind::Evaluation));
        r.add_sink(Box::new(McapSink::new(file.clone(), "memory").unwrap()))
            .unwrap();
        let start = env.world().starts[1];
        test_episode(&mut env, &mut agent, 1, 0, start, &mut r).unwrap();
        // Dropped without finish: the writer completes the file on the way out.
    }
    let bytes = file.bytes();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    let (messages, err) = read(&bytes);
    assert!(err.is_none());
    assert!(count(&messages, Topic::Tf) > 1);
}

#[test]
fn an_observed_drive_is_the_same_drive_and_records_every_action() {
    let world = world();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let dynamics = DynamicsProfile::resolve("noisy").unwrap();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        dynamics.sensor.clone(),
    );
    let sim = || {
        let b = BackendKind::Planar.build(&world, &robot).unwrap();
        Simulator::new(b, robot.clone(), ActionSpec::default(), dynamics.clone())
    };
    let starts = world.starts.clone();
    let mut plain_sim = sim();
    let drive = Drive {
        policy: DrivePolicy::Random,
        starts: &starts,
        on_contact: OnContact::Restart,
        steps: 300,
        seed: 4,
    };
    let plain = drive.run(&mut plain_sim, &sensors).unwrap();
    let mut s = sim();
    let file = MemoryFile::new();
    let mut r = Recorder::new(RecordingSetup::for_drive(&world, &s, &sensors).unwrap());
    r.add_sink(Box::new(McapSink::new(file.clone(), "memory").unwrap()))
        .unwrap();
    let observed = drive
        .run_observed(&mut s, &sensors, &mut r, &StopToken::new())
        .unwrap();
    let stats = r.finish().unwrap();
    assert_eq!(
        plain, observed,
        "the observer's lidar draws from its own stream"
    );
    let (messages, _) = read(&file.bytes());
    let episodes = observed.last().unwrap().episode as u64 + 1;
    assert!(episodes > 1, "the drive restarted after contact");
    assert_eq!(count(&messages, Topic::Tf), episodes + 300);
    assert_eq!(count(&messages, Topic::RlStep), 0);
    assert!(
        !stats.topics.iter().any(|t| t.topic == Topic::RlStep),
        "no learner, no /rl/step"
    );
    assert_eq!(count(&messages, Topic::Log), 2 * episodes);
}

#[test]
fn unevenly_spaced_lidar_rays_are_recorded_as_lines() {
    let env = env();
    let mut setup = RecordingSetup::for_env(&env, RunKind::Evaluation);
    let uneven = [0.0, 0.1, 0.3, 0.7];
    setup = RecordingSetup::new(
        &setup.world,
        &setup.robot,
        env.sensors(),
        setup.encoder.clone(),
        &uneven,
        RunKind::Evaluation,
    );
    let file = MemoryFile::new();
    let mut r = Recorder::new(setup);
    r.add_sink(Box::new(McapSink::new(file.clone(), "memory").unwrap()))
        .unwrap();
    qnav::env::EpisodeObserver::begin_episode(&mut r, 0, env.snapshot());
    r.finish().unwrap();
    let (messages, _) = read(&file.bytes());
    let scan = messages.iter().find(|m| m.topic == "/scan").unwrap();
    assert_eq!(scan.schema, "foxglove.SceneUpdate");
    use prost::Message;
    let u = foxglove::messages::SceneUpdate::decode(scan.data.as_slice()).unwrap();
    assert!(!u.entities[0].lines[0].points.is_empty());
}

#[test]
fn the_full_backend_adds_its_spinning_wheels_to_the_transforms() {
    let world = world();
    let robot = qnav::bundled::robot("diffbot").unwrap();
    let dynamics = DynamicsProfile::resolve("ideal").unwrap();
    let sensors = Sensors::new(
        &SensorConfig::default(),
        &robot,
        &world,
        dynamics.sensor.clone(),
    );
    let backend = BackendKind::Full
        .build_with(&world, &robot, &dynamics.physics)
        .unwrap();
    let mut sim = Simulator::new(backend, robot.clone(), ActionSpec::default(), dynamics);
    let file = MemoryFile::new();
    let mut r = Recorder::new(RecordingSetup::for_drive(&world, &sim, &sensors).unwrap());
    r.add_sink(Box::new(McapSink::new(file.clone(), "memory").unwrap()))
        .unwrap();
    let starts = [world.starts[0]];
    let drive = Drive {
        policy: DrivePolicy::Forward,
        starts: &starts,
        on_contact: OnContact::Stop,
        steps: 4,
        seed: 1,
    };
    drive
        .run_observed(&mut sim, &sensors, &mut r, &StopToken::new())
        .unwrap();
    r.finish().unwrap();
    let (messages, _) = read(&file.bytes());
    use prost::Message;
    let wheel = |m: &Read| {
        let tf = foxglove::messages::FrameTransforms::decode(m.data.as_slice()).unwrap();
        let t = tf
            .transforms
            .into_iter()
            .find(|t| t.child_frame_id == "wheel_left_link")
            .expect("the left wheel's transform");
        assert_eq!(t.parent_frame_id, "base_link");
        (t.translation.unwrap(), t.rotation.unwrap())
    };
    let tfs: Vec<&Read> = messages.iter().filter(|m| m.topic == "/tf").collect();
    let (p0, q0) = wheel(tfs[0]);
    let (_, q1) = wheel(tfs[tfs.len() - 1]);
    assert!(
        p0.y > 0.05 && (p0.z - robot.axle_height_m).abs() < 0.01,
        "{p0:?}"
    );
    let dot = q0.x * q1.x + q0.y * q1.y + q0.z * q1.z + q0.w * q1.w;
    assert!(dot.abs() < 0.999, "the wheel turned: {q0:?} -> {q1:?}");
}

/// Every topic the layout shows is one a recording has.
#[test]
fn the_foxglove_layout_shows_the_recorded_topics() {
    let text = std::fs::read_to_string(common::repo_path("docs/foxglove-layout.json")).unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let names: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
    let panels = layout["configById"].as_object().unwrap();
    let mut shown = Vec::new();
    for (id, config) in panels {
        if id.starts_with("3D!") {
            shown.extend(config["topics"].as_object().unwrap().keys().cloned());
        }
        for p in config["paths"].as_array().into_iter().flatten() {
            let path = p["value"].as_str().unwrap();
            shown.push(path.split('.').next().unwrap().to_owned());
        }
        for key in ["topicPath", "topicToRender"] {
            if let Some(t) = config[key].as_str() {
                shown.push(t.to_owned());
            }
        }
    }
    for t in &shown {
        assert!(
            names.contains(&t.as_str()),
            "the layout shows {t}, which is never recorded"
        );
    }
    // The 3D panel reads every FrameTransforms topic for its frames, whatever its settings.
    for t in names.into_iter().filter(|t| *t != "/tf") {
        assert!(shown.iter().any(|s| s == t), "the layout does not show {t}");
    }
}

/// An MCAP file of two chunks (20 messages on two channels each, one channel without a schema)
/// with an attachment, a metadata record and a private record between them.
fn mixed_file() -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("test")
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let s = w.add_schema("t.Json", "jsonschema", b"{}").unwrap();
    let a = w.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
    let b = w.add_channel(0, "/b", "raw", &BTreeMap::new()).unwrap();
    let write = |w: &mut mcap::Writer<_>, range: std::ops::Range<u32>| {
        for i in range {
            let t = u64::from(i);
            let header = |channel_id| mcap::records::MessageHeader {
                channel_id,
                sequence: i,
                log_time: t,
                publish_time: t,
            };
            w.write_to_known_channel(&header(a), format!("{{\"i\":{i}}}").as_bytes())
                .unwrap();
            w.write_to_known_channel(&header(b), &i.to_le_bytes())
                .unwrap();
        }
        w.flush().unwrap();
    };
    write(&mut w, 0..10);
    w.attach(&mcap::Attachment {
        log_time: 5,
        create_time: 6,
        name: "notes.txt".into(),
        media_type: "text/plain".into(),
        data: std::borrow::Cow::Borrowed(b"hello"),
    })
    .unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: "run".into(),
        metadata: BTreeMap::from([("seed".to_owned(), "7".to_owned())]),
    })
    .unwrap();
    w.write_private_record(0x90, b"private", Default::default())
        .unwrap();
    write(&mut w, 10..20);
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// (topic, log time, data) of every message of `bytes`, streamed.
fn stream(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
        .unwrap()
        .map_while(Result::ok)
        .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
        .collect()
}

#[test]
fn repair_keeps_attachments_metadata_and_channels_without_a_schema() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = mixed_file();
    let all = stream(&bytes);
    assert_eq!(all.len(), 40);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let second = summary
        .chunk_indexes
        .iter()
        .max_by_key(|c| c.chunk_start_offset)
        .unwrap();
    let cut = second.chunk_start_offset + second.chunk_length - 7;
    let input = dir.path().join("cut.mcap");
    let output = dir.path().join("fixed.mcap");
    std::fs::write(&input, &bytes[..cut as usize]).unwrap();

    let report = qnav::record::repair(&input, &output).unwrap();
    assert_eq!(report.messages, 20);
    assert_eq!((report.channels, report.schemas, report.chunks), (2, 1, 1));
    assert_eq!((report.attachments, report.metadata), (1, 1));
    assert_eq!(report.log_time_ns, Some((0, 9)));
    assert!(!report.complete && !report.data_complete);
    assert_eq!(report.kept_bytes, second.chunk_start_offset);
    assert_eq!(report.dropped_bytes, cut - second.chunk_start_offset);
    assert!(report.dropped.unwrap().starts_with("a chunk of"));

    let fixed = std::fs::read(&output).unwrap();
    let s = mcap::Summary::read(&fixed).unwrap().unwrap();
    assert_eq!(s.stats.as_ref().unwrap().message_count, 20);
    assert_eq!(
        (s.attachment_indexes.len(), s.metadata_indexes.len()),
        (1, 1)
    );
    let attachment = mcap::read::attachment(&fixed, &s.attachment_indexes[0]).unwrap();
    assert_eq!(
        (attachment.name.as_str(), &attachment.data[..]),
        ("notes.txt", &b"hello"[..])
    );
    let metadata = mcap::read::metadata(&fixed, &s.metadata_indexes[0]).unwrap();
    assert_eq!(metadata.metadata["seed"], "7");
    assert_eq!(stream(&fixed), all[..20]);
    let header = mcap::read::LinearReader::new(&fixed)
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert!(
        matches!(&header, mcap::records::Record::Header(h) if h.profile == "test"),
        "{header:?}"
    );
    let private = mcap::read::LinearReader::new(&fixed)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|r| matches!(r, mcap::records::Record::Unknown { opcode: 0x90, .. }))
        .count();
    assert_eq!(private, 1, "the private record is kept");

    // The complete file keeps all 40, and the library refuses to write over its input.
    let whole = dir.path().join("whole.mcap");
    std::fs::write(&whole, &bytes).unwrap();
    let report = qnav::record::repair(&whole, &output).unwrap();
    assert!(report.complete && report.data_complete);
    assert_eq!(
        (report.messages, report.chunks, report.dropped_bytes),
        (40, 2, 0)
    );
    assert_eq!(stream(&std::fs::read(&output).unwrap()), all);
    let err = qnav::record::repair(&whole, &whole).unwrap_err();
    assert!(
        matches!(&err, qnav::Error::Config { field, .. } if field == "repair.output"),
        "{err}"
    );
    assert_eq!(std::fs::read(&whole).unwrap(), bytes);
}
