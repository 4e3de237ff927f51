//! `--mcap`, `--record-every` and `--mcap-dir` end to end in temporary directories: what each
//! command records, that the same seed gives the same file, that bad paths fail at once with the
//! path in the message and leave nothing behind, and that a killed run leaves a readable file.

use crate::common;

use common::{fails, ok, qnav};
use std::path::Path;

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tiny.toml"), common::TINY_WORLD).unwrap();
    dir
}

/// (topic, log time, data) of every message, and whether the file read to its end.
fn read(path: &Path) -> (Vec<(String, u64, Vec<u8>)>, bool) {
    let bytes = std::fs::read(path).unwrap();
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        match m {
            Ok(m) => out.push((m.channel.topic.clone(), m.log_time, m.data.into_owned())),
            Err(_) => return (out, false),
        }
    }
    (out, true)
}

fn count(messages: &[(String, u64, Vec<u8>)], topic: &str) -> usize {
    messages.iter().filter(|m| m.0 == topic).count()
}

fn logs(messages: &[(String, u64, Vec<u8>)]) -> Vec<String> {
    use prost::Message;
    messages
        .iter()
        .filter(|m| m.0 == "/log")
        .map(|m| {
            foxglove::messages::Log::decode(m.2.as_slice())
                .unwrap()
                .message
        })
        .collect()
}

const SIM: [&str; 8] = [
    "sim",
    "--world",
    "tiny.toml",
    "--steps",
    "150",
    "--seed",
    "2",
    "--policy",
];

#[test]
fn sim_records_every_action_the_same_way_twice_and_leaves_the_csv_alone() {
    let dir = setup();
    let d = dir.path();
    let run = |extra: &[&str]| {
        let mut args = SIM.to_vec();
        args.push("random");
        args.extend_from_slice(extra);
        let out = qnav(d, &args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let stderr = run(&["--mcap", "a.mcap", "--csv", "a.csv"]);
    assert!(stderr.contains("wrote a.mcap"), "{stderr}");
    run(&["--mcap", "b.mcap"]);
    run(&["--csv", "plain.csv"]);
    let a = std::fs::read(d.join("a.mcap")).unwrap();
    assert_eq!(
        a,
        std::fs::read(d.join("b.mcap")).unwrap(),
        "same seed, same bytes"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("a.csv")).unwrap(),
        std::fs::read_to_string(d.join("plain.csv")).unwrap(),
        "recording does not change the drive"
    );
    let (messages, complete) = read(&d.join("a.mcap"));
    assert!(complete);
    let csv = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let rows = csv.lines().count() - 1; // one per action plus one per episode start
    assert_eq!(count(&messages, "/tf"), rows);
    assert_eq!(count(&messages, "/scene/walls"), 1);
    let log = logs(&messages);
    assert!(
        log[0].starts_with("drive 0 begins at (0.50, 0.50, 0 deg)"),
        "{log:?}"
    );
}

#[test]
fn eval_records_every_test_run_one_after_another() {
    let dir = setup();
    let d = dir.path();
    ok(
        d,
        &[
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--repr",
            "color-rlpr",
            "--episodes",
            "20",
            "--test-every",
            "10",
            "--out",
            "run",
        ],
    );
    let stderr = ok_stderr(
        d,
        &[
            "eval",
            "--policy",
            "run/policy.qnav",
            "--mcap",
            "eval.mcap",
            "--max-actions",
            "300",
        ],
    );
    assert!(stderr.contains("wrote eval.mcap: 2 episodes"), "{stderr}");
    let (messages, complete) = read(&d.join("eval.mcap"));
    assert!(complete);
    let log = logs(&messages);
    let begins: Vec<&String> = log.iter().filter(|l| l.contains("begins")).collect();
    assert_eq!(begins.len(), 2, "{log:?}");
    assert!(
        begins[0].starts_with("test run 0 begins at (0.50, 0.50"),
        "{log:?}"
    );
    assert!(
        begins[1].starts_with("test run 1 begins at (1.00, 0.50"),
        "{log:?}"
    );
    assert!(count(&messages, "/rl/step") >= 2);
    let times: Vec<u64> = messages.iter().map(|m| m.1).collect();
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "runs follow each other in time"
    );
}

/// Runs `qnav`, requires success, returns stderr.
fn ok_stderr(dir: &Path, args: &[&str]) -> String {
    let out = qnav(dir, args);
    assert!(
        out.status.success(),
        "qnav {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn train_records_every_kth_episode_to_its_own_file() {
    let dir = setup();
    let d = dir.path();
    ok(
        d,
        &[
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--repr",
            "color-rlpr",
            "--episodes",
            "7",
            "--test-every",
            "7",
            "--seed",
            "3",
            "--out",
            "run",
            "--record-every",
            "3",
            "--mcap-dir",
            "rec",
        ],
    );
    let mut names: Vec<String> = std::fs::read_dir(d.join("rec"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "tiny_color-rlpr_seed3_episode-000000.mcap",
            "tiny_color-rlpr_seed3_episode-000003.mcap",
            "tiny_color-rlpr_seed3_episode-000006.mcap",
        ]
    );
    for (i, name) in names.iter().enumerate() {
        let (messages, complete) = read(&d.join("rec").join(name));
        assert!(complete, "{name}");
        let log = logs(&messages);
        assert!(
            log[0].starts_with(&format!("training episode {} begins", 3 * i)),
            "{log:?}"
        );
        assert_eq!(log.len(), 2, "one episode per file: {log:?}");
        assert!(count(&messages, "/rl/step") >= 1);
    }
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn bad_recording_paths_fail_at_once_and_leave_nothing() {
    let dir = setup();
    let d = dir.path();
    let sim = |mcap: &str| -> Vec<String> {
        let mut v: Vec<String> = SIM.iter().map(std::string::ToString::to_string).collect();
        v.extend(["forward", "--csv", "out.csv", "--mcap", mcap].map(String::from));
        v
    };

    let v = sim("missing/dir/run.mcap");
    let err = fails(d, &strs(&v), 1);
    assert!(
        err.contains("missing/dir/run.mcap")
            && err.contains("directory missing/dir does not exist"),
        "{err}"
    );
    assert!(!d.join("missing").exists() && !d.join("out.csv").exists());

    std::fs::create_dir(d.join("adir")).unwrap();
    let v = sim("adir");
    let err = fails(d, &strs(&v), 1);
    assert!(
        err.contains("adir") && err.contains("is a directory"),
        "{err}"
    );

    if Path::new("/dev/full").exists() {
        let v = sim("/dev/full");
        let err = fails(d, &strs(&v), 1);
        assert!(
            err.contains("/dev/full") && err.contains("disk is full"),
            "{err}"
        );
        assert!(
            !d.join("out.csv").exists(),
            "a failed recording fails the run"
        );
    }

    // A directory the user cannot write to (root can write anywhere, so only checked if not).
    let locked = d.join("locked");
    std::fs::create_dir(&locked).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o500)).unwrap();
    if std::fs::write(locked.join("probe"), b"x").is_err() {
        let v = sim("locked/run.mcap");
        let err = fails(d, &strs(&v), 1);
        assert!(
            err.contains("locked/run.mcap") && err.contains("ermission"),
            "{err}"
        );
    } else {
        eprintln!("note: running as root; the no-permission case cannot be provoked here");
    }
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o700)).unwrap();

    std::fs::write(d.join("afile"), b"x").unwrap();
    let err = fails(
        d,
        &[
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--episodes",
            "2",
            "--out",
            "run",
            "--record-every",
            "1",
            "--mcap-dir",
            "afile",
        ],
        1,
    );
    assert!(
        err.contains("afile") && err.contains("not a directory"),
        "{err}"
    );
    assert!(!d.join("run").exists(), "training did not start");
    let err = fails(
        d,
        &[
            "train",
            "--world",
            "tiny.toml",
            "--out",
            "run",
            "--record-every",
            "2",
        ],
        2,
    );
    assert!(err.contains("--mcap-dir"), "{err}");
}

#[cfg(not(feature = "live"))]
#[test]
fn live_needs_the_live_feature() {
    let dir = setup();
    let err = fails(dir.path(), &["sim", "--world", "tiny.toml", "--live"], 2);
    assert!(err.contains("--features live"), "{err}");
}

#[test]
fn a_killed_run_leaves_a_file_readable_up_to_its_last_chunk() {
    let dir = setup();
    let d = dir.path();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_qnav"))
        .current_dir(d)
        .args([
            "sim",
            "--world",
            "tiny.toml",
            "--steps",
            "2000000",
            "--policy",
            "random",
            "--mcap",
            "big.mcap",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let path = d.join("big.mcap");
    let waited = std::time::Instant::now();
    while std::fs::metadata(&path).map_or(0, |m| m.len()) < 300_000 {
        assert!(
            waited.elapsed().as_secs() < 120,
            "the recording did not grow to 300 kB"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(
        !matches!(mcap::Summary::read(&bytes), Ok(Some(_))),
        "a killed run has no summary"
    );
    let (messages, complete) = read(&path);
    assert!(!complete, "the file ends where the run was killed");
    assert!(count(&messages, "/tf") > 100, "{} messages", messages.len());
    assert_eq!(count(&messages, "/scene/walls"), 1);
}
