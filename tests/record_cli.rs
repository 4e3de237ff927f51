//! `--mcap`, `--record-every` and `--mcap-dir` end to end in temporary directories: what each
//! command records, that the same seed gives the same file, that bad paths fail at once with the
//! path in the message and leave nothing behind, and that a killed run leaves a readable file.

use crate::common;

use common::{fails, names, ok, qnav};
use std::path::Path;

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
    let dir = common::tiny_dir();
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
    let dir = common::tiny_dir();
    let d = dir.path();
    ok(d, &common::tiny_train("run", "20", &["--test-every", "10"]));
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
    let dir = common::tiny_dir();
    let d = dir.path();
    ok(
        d,
        &common::tiny_train(
            "run",
            "7",
            &[
                "--test-every",
                "7",
                "--seed",
                "3",
                "--record-every",
                "3",
                "--mcap-dir",
                "rec",
            ],
        ),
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
    let dir = common::tiny_dir();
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
        &common::tiny_train_as(
            "color-grlpr",
            "run",
            "2",
            &["--record-every", "1", "--mcap-dir", "afile"],
        ),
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
    let dir = common::tiny_dir();
    let err = fails(dir.path(), &["sim", "--world", "tiny.toml", "--live"], 2);
    assert!(err.contains("--features live"), "{err}");
}

#[test]
fn a_killed_run_leaves_a_file_readable_up_to_its_last_chunk() {
    let dir = common::tiny_dir();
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

    // The repair keeps every message a streaming reader gets, in a file with a summary.
    let out = ok(d, &["record", "repair", "big.mcap", "-o", "fixed.mcap"]);
    assert!(out.contains("big.mcap: cut short: no footer"), "{out}");
    assert!(
        out.contains(&format!("kept: {} messages", messages.len())),
        "{out}"
    );
    // The kill mostly lands inside a chunk being written, which is dropped; when it lands just
    // after a complete one there is no torn tail, and nothing may then be dropped.
    assert!(
        out.contains("dropped: the torn tail") || out.contains("dropped: nothing"),
        "{out}"
    );
    check_repaired(&d.join("fixed.mcap"), &messages, messages.len());
}

/// Records a short random drive in the tiny world to `name` (several episodes, so several
/// chunks) and returns its bytes.
fn record_drive(d: &Path, name: &str) -> Vec<u8> {
    let mut args = SIM.to_vec();
    args.extend_from_slice(&["random", "--mcap", name]);
    ok(d, &args);
    std::fs::read(d.join(name)).unwrap()
}

/// (start, end, messages) of every chunk of a complete file, in file order.
fn chunks(bytes: &[u8]) -> Vec<(u64, u64, usize)> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut out: Vec<(u64, u64, usize)> = summary
        .chunk_indexes
        .iter()
        .map(|c| {
            let n = summary.stream_chunk(bytes, c).unwrap().count();
            (
                c.chunk_start_offset,
                c.chunk_start_offset + c.chunk_length,
                n,
            )
        })
        .collect();
    out.sort_unstable();
    out
}

/// Messages in the chunks that end at or before byte `cut`.
fn messages_before(chunks: &[(u64, u64, usize)], cut: u64) -> usize {
    chunks.iter().filter(|c| c.1 <= cut).map(|c| c.2).sum()
}

/// Repairs `input` into `output` in `d`, requires success, returns stdout.
fn repair(d: &Path, input: &str, output: &str) -> String {
    ok(d, &["record", "repair", input, "-o", output])
}

/// Checks that `path` is a complete file whose messages are the first `n` of `original`, in
/// order, and that it has the channels of the original.
fn check_repaired(path: &Path, original: &[(String, u64, Vec<u8>)], n: usize) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a repaired file has a summary");
    let stats = summary.stats.as_ref().expect("and statistics");
    assert_eq!(stats.message_count, n as u64, "{}", path.display());
    let (messages, complete) = read(path);
    assert!(complete, "{}", path.display());
    assert_eq!(messages.len(), n, "{}", path.display());
    assert!(
        messages == original[..n],
        "{}: the messages are the original's first {n}, in order",
        path.display()
    );
    if n > 0 {
        assert_eq!(
            summary.channels.len(),
            10,
            "every channel is declared in chunk 0"
        );
    }
    // The chunks are indexed: the summary's chunks hold every message.
    let indexed: usize = chunks(&bytes).iter().map(|c| c.2).sum();
    assert_eq!(indexed, n);
}

#[test]
fn repair_recovers_the_complete_chunks_of_a_file_cut_anywhere() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let bytes = record_drive(d, "a.mcap");
    let (original, complete) = read(&d.join("a.mcap"));
    assert!(complete);
    let chunks = chunks(&bytes);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    let len = bytes.len() as u64;
    let header_end = 8 + 9 + u64::from_le_bytes(bytes[9..17].try_into().unwrap());
    let last = chunks[chunks.len() - 1];
    let second = chunks[1];
    // (where, byte, whether a record is torn there rather than the file ending between two)
    let cuts = [
        (
            "in the middle of the last chunk",
            (last.0 + last.1) / 2,
            true,
        ),
        (
            "in the middle of the second chunk",
            (second.0 + second.1) / 2,
            true,
        ),
        ("right after the second chunk", second.1, false),
        ("inside the footer", len - 8 - 10, true),
        ("inside the end magic", len - 3, true),
        ("just after the header", header_end, false),
        ("inside the header", header_end - 5, true),
        ("just after the magic", 8, false),
    ];
    for (i, (what, cut, torn)) in cuts.iter().enumerate() {
        let cut_name = format!("cut{i}.mcap");
        let fixed_name = format!("fixed{i}.mcap");
        std::fs::write(d.join(&cut_name), &bytes[..*cut as usize]).unwrap();
        let n = messages_before(&chunks, *cut);
        let out = repair(d, &cut_name, &fixed_name);
        assert!(
            out.contains(&format!("kept: {n} messages")),
            "{what}: {out}"
        );
        assert!(!out.contains("complete already"), "{what}: {out}");
        let dropped = if *torn {
            "dropped: the torn tail"
        } else {
            "dropped: nothing"
        };
        assert!(out.contains(dropped), "{what}: {out}");
        if *what == "in the middle of the last chunk" {
            let torn = cut - last.0;
            assert!(
                out.contains(&format!("dropped: the torn tail, {torn} of {cut} bytes")),
                "{what}: {out}"
            );
        }
        check_repaired(&d.join(&fixed_name), &original, n);
        if n == original.len() {
            // Every chunk survived: the repaired file is the original, byte for byte.
            assert!(
                std::fs::read(d.join(&fixed_name)).unwrap() == bytes,
                "{what}: the repaired file is the original"
            );
        }
    }
    assert!(
        messages_before(&chunks, (last.0 + last.1) / 2) < original.len()
            && messages_before(&chunks, (last.0 + last.1) / 2) > 0,
        "the cut in the last chunk loses some messages, not all"
    );
}

#[test]
fn repair_skips_a_damaged_chunk_and_keeps_every_chunk_around_it() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let bytes = record_drive(d, "a.mcap");
    let (original, _) = read(&d.join("a.mcap"));
    let chunks = chunks(&bytes);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    // One flipped byte in the middle of the second chunk, and in the middle of the first (the
    // one that declares the channels, which the summary section declares again).
    for (k, name) in [(1usize, "second"), (0, "first")] {
        let (start, end, n) = chunks[k];
        let mut damaged = bytes.clone();
        damaged[((start + end) / 2) as usize] ^= 0xFF;
        std::fs::write(d.join("bad.mcap"), &damaged).unwrap();
        let out = repair(d, "bad.mcap", "fixed.mcap");
        let kept = original.len() - n;
        assert!(
            out.contains("bad.mcap: damaged: 1 stretch could not be read and was skipped"),
            "{name}: {out}"
        );
        assert!(
            out.contains(&format!("kept: {kept} messages")),
            "{name}: {out}"
        );
        assert!(
            out.contains(&format!("skipped: bytes {start} to ")) && out.contains("CRC"),
            "{name}: {out}"
        );
        assert!(out.contains("dropped: no torn tail"), "{name}: {out}");
        let (fixed, complete) = read(&d.join("fixed.mcap"));
        assert!(complete);
        let before = messages_before(&chunks, start);
        assert!(
            fixed[..before] == original[..before],
            "{name}: the chunks before"
        );
        assert!(
            fixed[before..] == original[before + n..],
            "{name}: every chunk after the damaged one"
        );
    }
    // Cut short as well, after the damage: no summary to declare the channels again, so the
    // messages of later chunks on channels declared in the damaged first chunk are counted.
    let (start, end, _) = chunks[0];
    let mut damaged = bytes[..chunks[2].1 as usize - 10].to_vec();
    damaged[((start + end) / 2) as usize] ^= 0xFF;
    std::fs::write(d.join("bad.mcap"), &damaged).unwrap();
    let out = repair(d, "bad.mcap", "fixed.mcap");
    assert!(out.contains("cut short: no footer"), "{out}");
    assert!(
        out.contains("on channels declared only in damaged stretches"),
        "{out}"
    );
    assert!(out.contains("dropped: the torn tail"), "{out}");
}

#[test]
fn repair_reads_only_regular_files() {
    let dir = common::tiny_dir();
    let d = dir.path();
    // `/dev/zero` would be read until memory runs out, a FIFO would block forever.
    let err = fails(d, &["record", "repair", "/dev/zero", "-o", "out.mcap"], 1);
    assert!(
        err.contains("is a character device, not a regular file"),
        "{err}"
    );
    let made = std::process::Command::new("mkfifo")
        .arg(d.join("fifo"))
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let err = fails(d, &["record", "repair", "fifo", "-o", "out.mcap"], 1);
        assert!(err.contains("is a FIFO"), "{err}");
    }
    assert!(!d.join("out.mcap").exists());
}

#[test]
fn repairing_a_complete_file_keeps_every_message_and_the_bytes() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let bytes = record_drive(d, "a.mcap");
    let (original, _) = read(&d.join("a.mcap"));
    let out = repair(d, "a.mcap", "b.mcap");
    assert!(out.contains("complete already"), "{out}");
    assert!(
        out.contains(&format!("kept: {} messages on 10 channels", original.len())),
        "{out}"
    );
    assert!(out.contains("dropped: nothing"), "{out}");
    check_repaired(&d.join("b.mcap"), &original, original.len());
    assert!(std::fs::read(d.join("b.mcap")).unwrap() == bytes);
    // An existing output is replaced.
    std::fs::write(d.join("c.mcap"), b"old").unwrap();
    repair(d, "a.mcap", "c.mcap");
    check_repaired(&d.join("c.mcap"), &original, original.len());
}

#[test]
fn repair_refuses_what_is_not_mcap_and_its_own_input_and_writes_nothing() {
    let dir = common::tiny_dir();
    let d = dir.path();
    let bytes = record_drive(d, "a.mcap");
    std::fs::write(d.join("notes.mcap"), b"this is not a recording\n").unwrap();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    std::fs::write(d.join("magic.mcap"), &bytes[..5]).unwrap();
    let before = names(d);

    let err = fails(d, &["record", "repair", "notes.mcap", "-o", "out.mcap"], 1);
    assert!(
        err.contains("notes.mcap") && err.contains("not an MCAP file"),
        "{err}"
    );
    let err = fails(d, &["record", "repair", "empty.mcap", "-o", "out.mcap"], 1);
    assert!(
        err.contains("empty.mcap") && err.contains("the file is empty"),
        "{err}"
    );
    let err = fails(d, &["record", "repair", "magic.mcap", "-o", "out.mcap"], 1);
    assert!(
        err.contains("magic.mcap") && err.contains("cut inside the MCAP magic"),
        "{err}"
    );
    let err = fails(
        d,
        &["record", "repair", "missing.mcap", "-o", "out.mcap"],
        1,
    );
    assert!(err.contains("missing.mcap"), "{err}");
    for same in ["a.mcap", "./a.mcap"] {
        let err = fails(d, &["record", "repair", "a.mcap", "-o", same], 2);
        assert!(
            err.contains("-o/--output") && err.contains("is the input file"),
            "{err}"
        );
    }
    std::os::unix::fs::symlink("a.mcap", d.join("link.mcap")).unwrap();
    let err = fails(d, &["record", "repair", "a.mcap", "-o", "link.mcap"], 2);
    assert!(err.contains("is the input file"), "{err}");
    std::fs::remove_file(d.join("link.mcap")).unwrap();
    let err = fails(
        d,
        &["record", "repair", "a.mcap", "-o", "no/dir/out.mcap"],
        1,
    );
    assert!(
        err.contains("no/dir/out.mcap") && err.contains("directory no/dir does not exist"),
        "{err}"
    );
    let err = fails(d, &["record", "repair", "a.mcap"], 2);
    assert!(err.contains("--output"), "{err}");

    assert_eq!(names(d), before, "nothing written, no temporary file left");
    assert!(
        std::fs::read(d.join("a.mcap")).unwrap() == bytes,
        "the input is untouched"
    );
}
