//! What a careless or hostile user does to the binary: closed pipes, full disks, special files as
//! outputs, two runs on one directory, and run settings that cannot work. Each ends in a clear
//! message and an exit code, never a panic, and loses nothing.

use crate::common;

use common::{fails, ok};
use std::process::{Command, Stdio};

fn ms(n: u64) -> std::time::Duration {
    std::time::Duration::from_millis(n)
}

fn qnav_cmd(dir: &std::path::Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_qnav"));
    c.current_dir(dir).args(args);
    c
}

#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = qnav_cmd(dir.path(), &["world", "check", "office"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the first line (`qnav ... | head -0`).
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_code_writes_stderr_but_through_the_note_that_survives_a_failed_stderr() {
    // `eprintln!` panics when stderr is full or a closed pipe (rc 101 everywhere); the library's
    // `note!` drops the line instead. A new `eprintln!` (a merge brings them) comes back here.
    let mut files = Vec::new();
    for dir in ["src", "python/src"] {
        rust_files(&common::repo_path(dir), &mut files);
    }
    assert!(files.len() > 50, "{} files", files.len());
    let own = common::repo_path("src/error.rs");
    let mut found = Vec::new();
    for f in files.iter().filter(|f| **f != own) {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if line.contains("eprintln!") || line.contains("eprint!") {
                found.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "use crate::error::note!:\n{}",
        found.join("\n")
    );
}

#[test]
#[cfg(target_os = "linux")]
fn a_full_disk_on_stdout_is_an_error_not_a_panic() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // no /dev/full in this sandbox
    };
    let dir = tempfile::tempdir().unwrap();
    let out = qnav_cmd(dir.path(), &["world", "check", "office"])
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("stdout") && err.contains("No space left"),
        "{err}"
    );
}

#[test]
#[cfg(target_os = "linux")]
fn a_stderr_that_cannot_be_written_loses_the_message_not_the_exit_code() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full");
    let Ok(stderr) = full() else {
        return; // no /dev/full in this sandbox
    };
    // An error keeps its own code (2, a usage error) when its message cannot be written.
    let out = qnav_cmd(d, &["world", "check", "nonexistent"])
        .stderr(stderr)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A success stays a success when its "wrote" note cannot be written, and the file is there.
    let out = qnav_cmd(d, &["sim", "--steps", "3", "--csv", "x.csv"])
        .stderr(full().unwrap())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(d.join("x.csv").is_file());
    // The same with stderr a pipe whose reader went away.
    let mut child = qnav_cmd(d, &["sim", "--steps", "3", "--csv", "y.csv"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(0));
    assert!(d.join("y.csv").is_file());
    // Help that cannot be written is a failure, not a success.
    let out = qnav_cmd(d, &["--help"])
        .stdout(full().unwrap())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("No space left"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[cfg(unix)]
fn an_output_on_stdout_streams_through_a_pipe_and_appends_to_a_log() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let header = "step,episode,time_s,action";
    // A pipe: written straight through, not renamed over `pipe:[N]`.
    let out = qnav_cmd(d, &["sim", "--steps", "3", "--csv", "/dev/stdout"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(header), "{stdout}");
    // `>> log`: the CSV and the summary line are appended; the log's earlier lines stay.
    let log = d.join("log");
    std::fs::write(&log, "old line\n").unwrap();
    let append = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let out = qnav_cmd(d, &["sim", "--steps", "3", "--csv", "/dev/stdout"])
        .stdout(append)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.starts_with("old line\n"), "{text}");
    assert!(
        text.contains(header) && text.contains("actions in 1 episodes"),
        "{text}"
    );
    assert!(
        std::fs::symlink_metadata(&log)
            .unwrap()
            .file_type()
            .is_file(),
        "the log is the same file"
    );
    // A recording on stdout: streamed whole through a pipe (it cannot seek) and appended to a
    // log, the same bytes as in a file, with the summary line on stderr instead of inside it.
    ok(d, &["sim", "--steps", "20", "--mcap", "a.mcap"]);
    let recording = std::fs::read(d.join("a.mcap")).unwrap();
    let out = qnav_cmd(d, &["sim", "--steps", "20", "--mcap", "/dev/stdout"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout == recording, "the piped recording is the file's");
    assert!(String::from_utf8_lossy(&out.stderr).contains("actions in 1 episodes"));
    std::fs::write(&log, "old line\n").unwrap();
    let append = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let out = qnav_cmd(d, &["sim", "--steps", "20", "--mcap", "/dev/stdout"])
        .stdout(append)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read(&log).unwrap();
    assert!(text[..9] == *b"old line\n" && text[9..] == recording[..]);
    // So does a repaired recording.
    let out = qnav_cmd(d, &["record", "repair", "a.mcap", "-o", "/dev/stdout"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout == recording);
    assert!(String::from_utf8_lossy(&out.stderr).contains("complete already"));
}

#[test]
fn a_run_of_no_episodes_is_refused_before_anything_is_written() {
    let dir = common::tiny_dir();
    let err = fails(
        dir.path(),
        &[
            "train",
            "--world",
            "tiny.toml",
            "--episodes",
            "0",
            "--out",
            "r",
        ],
        2,
    );
    assert!(
        err.contains("--episodes") && err.contains("at least 1"),
        "{err}"
    );
    assert!(!dir.path().join("r").exists(), "no half directory");
}

#[test]
fn resuming_a_finished_run_says_so() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let args = [
        "train",
        "--quiet",
        "--world",
        "tiny.toml",
        "--repr",
        "color-rlpr",
        "--test-every",
        "50",
        "--out",
        "r",
        "--episodes",
    ];
    ok(d, &[&args[..], &["100"]].concat());
    let out = qnav_cmd(d, &[&args[..], &["50", "--resume"]].concat())
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("already complete") && err.contains("100"),
        "{err}"
    );
}

#[test]
fn too_many_seeds_say_what_the_limit_is() {
    let dir = common::tiny_dir();
    let err = fails(
        dir.path(),
        &[
            "train",
            "--world",
            "tiny.toml",
            "--seeds",
            "0..100000",
            "--out",
            "r",
        ],
        2,
    );
    assert!(err.contains("1024"), "{err}");
}

#[test]
fn a_second_run_on_a_directory_in_use_fails_naming_the_holder() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let mut first = qnav_cmd(d, &common::tiny_train_as("color-grlpr", "r", "100000", &[]))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = d.join("r/.lock");
    let pid = first.id().to_string();
    common::wait_until("the first run never took the lock", 60, ms(20), || {
        std::fs::read_to_string(&lock).unwrap_or_default() == pid
    });
    let err = fails(
        d,
        &common::tiny_train_as("color-grlpr", "r", "10", &["--resume"]),
        2,
    );
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(err.contains("in use") && err.contains(&pid), "{err}");
}

#[test]
fn a_run_killed_between_its_policy_and_its_curve_row_resumes_to_the_same_curve() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let args = [
        "train",
        "--quiet",
        "--world",
        "tiny.toml",
        "--repr",
        "color-rlpr",
        "--test-every",
        "50",
        "--episodes",
        "100",
        "--out",
        "r",
    ];
    ok(d, &args);
    let curve_path = d.join("r/curve.csv");
    let whole = std::fs::read_to_string(&curve_path).unwrap();
    let lines: Vec<&str> = whole.lines().collect();
    // The policy is committed, its row not yet written; and a torn row from an earlier kill.
    let cut = lines[..lines.len() - 1].join("\n") + "\n";
    for damaged in [cut.clone(), cut + "100,1,"] {
        std::fs::write(&curve_path, damaged).unwrap();
        std::fs::write(d.join("r/.summary.json.tmp4242"), "{").unwrap();
        ok(d, &[&args[..], &["--resume"]].concat());
        assert_eq!(std::fs::read_to_string(&curve_path).unwrap(), whole);
        assert!(
            !d.join("r/.summary.json.tmp4242").exists(),
            "stray temporary removed"
        );
    }
}

#[test]
#[cfg(unix)]
fn outputs_through_a_link_or_to_a_device_keep_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("real.svg"), "old").unwrap();
    std::os::unix::fs::symlink("real.svg", d.join("link.svg")).unwrap();
    ok(d, &["world", "render", "office", "-o", "link.svg"]);
    let link = std::fs::symlink_metadata(d.join("link.svg")).unwrap();
    assert!(link.file_type().is_symlink(), "the link is still a link");
    let svg = std::fs::read_to_string(d.join("real.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "its target got the figure"
    );
    // A device is written in place, never replaced by a regular file.
    ok(d, &["sim", "--steps", "5", "--csv", "/dev/null"]);
    // So is a repaired recording: through a link, to a device, into a FIFO.
    ok(d, &["sim", "--steps", "5", "--mcap", "a.mcap"]);
    let recording = std::fs::read(d.join("a.mcap")).unwrap();
    std::fs::write(d.join("t.mcap"), "keep").unwrap();
    std::os::unix::fs::symlink("t.mcap", d.join("l.mcap")).unwrap();
    ok(d, &["record", "repair", "a.mcap", "-o", "l.mcap"]);
    assert!(
        std::fs::symlink_metadata(d.join("l.mcap"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(std::fs::read(d.join("t.mcap")).unwrap() == recording);
    ok(d, &["record", "repair", "a.mcap", "-o", "/dev/null"]);
    let made = Command::new("mkfifo")
        .arg(d.join("fifo"))
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let fifo = d.join("fifo");
        let reader = std::thread::spawn(move || std::fs::read(fifo).unwrap());
        ok(d, &["record", "repair", "a.mcap", "-o", "fifo"]);
        assert!(reader.join().unwrap() == recording, "streamed whole");
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::metadata(d.join("fifo"))
                .unwrap()
                .file_type()
                .is_fifo()
        );
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device(),
        "/dev/null is still a device"
    );
}

#[test]
#[cfg(unix)]
fn ctrl_c_stops_at_an_episode_boundary_and_resume_gives_the_uninterrupted_run() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let args = |out: &'static str| {
        vec![
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--repr",
            "color-rlpr",
            "--test-every",
            "50",
            "--episodes",
            "3000",
            "--seed",
            "5",
            "--out",
            out,
        ]
    };
    let child = qnav_cmd(d, &args("stopped"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let curve = d.join("stopped/curve.csv");
    // After the first test, somewhere between two tests.
    common::wait_until("no test was written", 120, ms(5), || {
        std::fs::read_to_string(&curve)
            .unwrap_or_default()
            .lines()
            .count()
            >= 2
    });
    std::thread::sleep(std::time::Duration::from_millis(37));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("--resume") && !err.contains("panicked"),
        "{err}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("stopped/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["interrupted"], true);
    assert!(summary["episodes"].as_u64().unwrap() < 3000);
    assert!(
        d.join("stopped/trajectories.svg").exists(),
        "the figures are drawn"
    );
    ok(d, &[&args("stopped")[..], &["--resume"]].concat());
    ok(d, &args("whole"));
    assert_eq!(
        std::fs::read_to_string(d.join("stopped/curve.csv")).unwrap(),
        std::fs::read_to_string(d.join("whole/curve.csv")).unwrap(),
        "stopped and resumed is the uninterrupted run"
    );
    let values = |run: &str| common::policy_values(&d.join(run));
    assert_eq!(
        values("stopped"),
        values("whole"),
        "the same values, bit for bit"
    );
}

#[test]
#[cfg(unix)]
fn kills_at_random_instants_then_resume_give_the_uninterrupted_run() {
    use rand::{Rng, SeedableRng};
    let dir = common::tiny_dir();
    let d = dir.path();
    let args = |out: &'static str| {
        vec![
            "train",
            "--quiet",
            "--world",
            "tiny.toml",
            "--repr",
            "color-rlpr",
            "--test-every",
            "25",
            "--episodes",
            "1500",
            "--seed",
            "9",
            "--out",
            out,
        ]
    };
    ok(d, &args("whole"));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut kills = 0;
    for _ in 0..4 {
        let mut run = args("killed");
        if d.join("killed/policy.qnav").exists() {
            run.push("--resume");
        }
        let mut child = qnav_cmd(d, &run)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Somewhere after a few more tests, at a random instant within an episode or a write.
        let rows = |p: &std::path::Path| {
            std::fs::read_to_string(p.join("killed/curve.csv")).map_or(0, |c| c.lines().count())
        };
        let target = (rows(d) + rng.random_range(1..5)).min(20);
        common::wait_until("the run made no progress", 120, ms(1), || {
            rows(d) >= target || child.try_wait().unwrap().is_some()
        });
        std::thread::sleep(std::time::Duration::from_micros(
            rng.random_range(0..20_000),
        ));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL: no handler runs
            kills += 1;
        }
        child.wait().unwrap();
    }
    ok(d, &[&args("killed")[..], &["--resume"]].concat());
    assert!(kills > 0, "no run was killed; the test proves nothing");
    assert_eq!(
        std::fs::read_to_string(d.join("killed/curve.csv")).unwrap(),
        std::fs::read_to_string(d.join("whole/curve.csv")).unwrap(),
        "{kills} kills, then resume: the uninterrupted curve"
    );
    let values = |run: &str| common::policy_values(&d.join(run));
    assert_eq!(values("killed"), values("whole"));
}

#[test]
#[cfg(unix)]
fn ctrl_c_during_a_recorded_drive_leaves_a_whole_recording() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = qnav_cmd(
        d,
        &[
            "sim",
            "--world",
            "office",
            "--steps",
            "100000000",
            "--mcap",
            "drive.mcap",
        ],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let mcap = d.join("drive.mcap");
    common::wait_until("the recording never grew", 120, ms(10), || {
        std::fs::metadata(&mcap).map_or(0, |m| m.len()) >= 200_000
    });
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let bytes = std::fs::read(&mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap();
    assert!(
        summary.is_some_and(|s| s.stats.is_some_and(|st| st.message_count > 0)),
        "a summary and footer, with the messages so far"
    );
}

#[test]
fn a_lock_that_is_a_link_or_not_a_regular_file_is_refused_and_never_followed() {
    // A `.lock -> ../victim.txt` planted in a run directory had victim.txt truncated and given
    // the run's pid; a dangling one had its target created.
    let dir = common::tiny_dir();
    let d = dir.path();
    std::fs::write(d.join("victim.txt"), "important\n").unwrap();
    for (run, target) in [("r1", "../victim.txt"), ("r2", "../made.txt")] {
        std::fs::create_dir(d.join(run)).unwrap();
        std::os::unix::fs::symlink(target, d.join(run).join(".lock")).unwrap();
        let err = fails(d, &common::tiny_train(run, "3", &[]), 1);
        assert!(
            err.contains(&format!("{run}/.lock")) && err.contains("symbolic link"),
            "{err}"
        );
        assert!(!d.join(run).join("config.json").exists(), "{run} trained");
    }
    assert_eq!(
        std::fs::read_to_string(d.join("victim.txt")).unwrap(),
        "important\n"
    );
    assert!(!d.join("made.txt").exists(), "a dangling link was followed");
    std::fs::create_dir_all(d.join("r3/.lock")).unwrap();
    let err = fails(d, &common::tiny_train("r3", "3", &[]), 1);
    assert!(err.contains("is a directory"), "{err}");
    // A lock qnav made itself is taken again.
    ok(d, &common::tiny_train("r4", "3", &[]));
    ok(d, &common::tiny_train("r4", "4", &["--resume"]));
}

#[test]
fn resume_removes_only_the_temporaries_of_atomic_writes() {
    let made = qnav::error::temp_path_beside(std::path::Path::new("r/curve.csv")).unwrap();
    let made = made.file_name().unwrap();
    assert!(qnav::error::is_temp_name(made), "{made:?}");
    // Before the nonce, qnav's temporaries were `.NAME.tmpPID`.
    assert!(qnav::error::is_temp_name(".summary.json.tmp4242".as_ref()));
    for other in [
        ".notes.tmp.txt",
        ".x.tmp",
        ".tmp12-ab-0",
        "x.tmp12-ab-0",
        ".x.tmp12-ab",
        ".x.tmp-1",
        ".x.tmp12-ab-0-1",
        ".x.tmp1z-ab-0",
        ".x.tmp12-xy-0",
    ] {
        assert!(!qnav::error::is_temp_name(other.as_ref()), "{other}");
    }
    let dir = common::tiny_dir();
    let d = dir.path();
    ok(d, &common::tiny_train("r", "3", &[]));
    let (mine, stale) = (
        d.join("r/.notes.tmp.txt"),
        d.join("r/.curve.csv.tmp12-ab-0"),
    );
    std::fs::write(&mine, "keep").unwrap();
    std::fs::write(&stale, "half a write").unwrap();
    ok(d, &common::tiny_train("r", "4", &["--resume"]));
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "keep");
    assert!(!stale.exists(), "a killed write's temporary was left");
}
