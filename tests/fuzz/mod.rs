//! Property tests of the input parsers: whatever a file holds, the world parser, the URDF loader,
//! the action-spec parser, the dynamics-profile loader (and `--set`), the policy loader, and the
//! occupancy-grid map's YAML parser and image decoder (with the whole import of what decodes)
//! return `Ok` or `Err`, never panic and never hang.
//!
//! The inputs are the repository's own files (and a policy trained here) put through random
//! mutations: byte flips, inserts, deletes and truncations; structure-aware ones (a number
//! replaced by an extreme value, a line or a TOML table, XML element or JSON key duplicated or
//! removed, deep nesting, format tokens); and fully random bytes. proptest drives them from a fixed
//! seed (set `QNAV_FUZZ_SEED` to explore others), so a run is reproducible, and shrinks a failing
//! case to a small one before reporting the input.
//!
//! `record repair` is fuzzed apart (repair.rs): damage at every byte of a recording.
//!
//! The default run tries a few hundred cases per parser; the long one is
//! `cargo test --release --test main -- fuzz:: --ignored`.

use crate::common;

mod mutate;
mod repair;
mod targets;

use mutate::*;
use targets::*;

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, Once, OnceLock};
use std::thread::ThreadId;
use std::time::{Duration, Instant};

/// Cases per parser in the default run.
const SHORT: u32 = 500;
/// Cases per parser in the long (`--ignored`) run.
const LONG: u32 = 20_000;
/// The most one case may take (a debug build; the point is no hang).
const CASE_LIMIT: Duration = Duration::from_secs(2);
/// Mutations that would make an input longer than this are skipped: the parsers are linear, so
/// bigger inputs only cost time (a debug build reads about 2 MB a second).
const MAX_INPUT: usize = 512 * 1024;
/// A case still running after this long is a hang: the watchdog prints its input and aborts.
const HANG_LIMIT: Duration = Duration::from_secs(30);

// ---------------------------------------------------------------------------------------------
// Running cases: every panic caught and reported with its input, every case timed, a watchdog
// for the case that never returns.

/// The case each fuzzing thread is running: when it started, which parser, and its input.
type Running = Mutex<HashMap<ThreadId, (Instant, String, Vec<u8>)>>;

fn running() -> &'static Running {
    static RUNNING: OnceLock<Running> = OnceLock::new();
    RUNNING.get_or_init(Default::default)
}

/// A thread that aborts the test binary, printing the input, when a case runs past
/// [`HANG_LIMIT`]: a hang would otherwise stall the run with no word of what hung.
fn start_watchdog() {
    static WATCHDOG: Once = Once::new();
    WATCHDOG.call_once(|| {
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(Duration::from_millis(200));
                let map = running()
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                if let Some((_, name, input)) =
                    map.values().find(|(t, _, _)| t.elapsed() > HANG_LIMIT)
                {
                    eprintln!(
                        "fuzz {name}: a case has run for over {HANG_LIMIT:?} (a hang); input: {}",
                        show(input)
                    );
                    std::process::abort();
                }
            }
        });
    });
}

/// An input for a message: escaped, and cut in the middle when long.
fn show(input: &[u8]) -> String {
    const KEEP: usize = 1500;
    let esc = |b: &[u8]| b.escape_ascii().to_string();
    if input.len() <= 2 * KEEP {
        format!("({} bytes) b\"{}\"", input.len(), esc(input))
    } else {
        format!(
            "({} bytes) b\"{}\" ... b\"{}\"",
            input.len(),
            esc(&input[..KEEP]),
            esc(&input[input.len() - KEEP..])
        )
    }
}

/// Runs one case: `Ok` if `run` returned (whatever the parser said), a failure naming the input
/// if it panicked or took longer than [`CASE_LIMIT`].
fn check(name: &str, input: &[u8], run: &dyn Fn(&[u8]) -> bool) -> Result<bool, TestCaseError> {
    let me = std::thread::current().id();
    running()
        .lock()
        .unwrap()
        .insert(me, (Instant::now(), name.to_owned(), input.to_vec()));
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| run(input)));
    let took = start.elapsed();
    running().lock().unwrap().remove(&me);
    let accepted = match outcome {
        Ok(accepted) => accepted,
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default();
            return Err(TestCaseError::fail(format!(
                "{name} panicked ({msg}) on input {}",
                show(input)
            )));
        }
    };
    if took > CASE_LIMIT {
        return Err(TestCaseError::fail(format!(
            "{name} took {took:?} (limit {CASE_LIMIT:?}) on input {}",
            show(input)
        )));
    }
    Ok(accepted)
}

/// Runs `cases` mutated inputs through `run` and returns how many ran.
fn fuzz(
    name: &str,
    format: Format,
    seeds: &[Vec<u8>],
    cases: u32,
    run: &dyn Fn(&[u8]) -> bool,
) -> u64 {
    assert!(!seeds.is_empty(), "{name}: no seeds");
    start_watchdog();
    // Every seed itself first: the real inputs must pass untouched too.
    let seeds_ok = seeds
        .iter()
        .filter(|s| check(name, s, run).unwrap_or_else(|e| panic!("{e}")))
        .count();
    let seed: u64 = std::env::var("QNAV_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    // Each parser its own stream, so that adding one does not change the cases of another.
    for (k, b) in name.bytes().enumerate() {
        key[8 + k % 24] ^= b;
    }
    let config = Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        max_shrink_iters: 4096,
        // A slow case is slow to shrink too: stop shrinking after a minute.
        max_shrink_time: 60_000,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
    let ran = AtomicU64::new(0);
    let accepted = AtomicU64::new(0);
    let start = Instant::now();
    let result = runner.run(&case(), |c| {
        ran.fetch_add(1, Ordering::Relaxed);
        if check(name, &build(&c, seeds, format), run)? {
            accepted.fetch_add(1, Ordering::Relaxed);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("fuzz {name} (QNAV_FUZZ_SEED={seed}): {e}");
    }
    let n = u64::from(cases);
    eprintln!(
        "fuzz {name}: {n} cases ({} run, {} accepted) + {} seeds ({seeds_ok} accepted) in {:.2?}, \
         no panic, no hang",
        ran.load(Ordering::Relaxed),
        accepted.load(Ordering::Relaxed),
        seeds.len(),
        start.elapsed()
    );
    n
}

// ---------------------------------------------------------------------------------------------
// The runs: the default one (a few hundred cases per parser) and the long one.

fn world(cases: u32) {
    fuzz("world", Format::Toml, &world_seeds(), cases, &world_case);
}

fn urdf(cases: u32) {
    fuzz("urdf", Format::Xml, &urdf_seeds(), cases, &urdf_case);
}

fn actions(cases: u32) {
    let dir = tempfile::tempdir().unwrap();
    fuzz("actions", Format::Toml, &action_seeds(), cases, &|i| {
        action_case(dir.path(), i)
    });
}

fn dynamics(cases: u32) {
    let dir = tempfile::tempdir().unwrap();
    fuzz("dynamics", Format::Toml, &dynamics_seeds(), cases, &|i| {
        dynamics_case(dir.path(), i)
    });
    fuzz(
        "dynamics-set",
        Format::Assign,
        &set_seeds(),
        cases,
        &set_case,
    );
}

fn policy(cases: u32) {
    let dir = tempfile::tempdir().unwrap();
    fuzz("policy", Format::Json, policy_seeds(), cases, &|i| {
        policy_case(dir.path(), i)
    });
}

fn map_yaml(cases: u32) {
    fuzz(
        "map-yaml",
        Format::Toml,
        &map_yaml_seeds(),
        cases,
        &map_yaml_case,
    );
}

fn map_image(cases: u32) {
    fuzz(
        "map-image",
        Format::Toml,
        &map_image_seeds(),
        cases,
        &map_image_case,
    );
}

#[test]
fn map_yaml_parser_never_panics_or_hangs() {
    map_yaml(SHORT);
}

#[test]
fn map_image_decoder_and_import_never_panic_or_hang() {
    map_image(SHORT);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_map_yaml_parser() {
    map_yaml(LONG);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_map_image_decoder_and_import() {
    map_image(LONG);
}

#[test]
fn world_parser_never_panics_or_hangs() {
    world(SHORT);
}

#[test]
fn urdf_loader_never_panics_or_hangs() {
    urdf(SHORT);
}

#[test]
fn action_spec_parser_never_panics_or_hangs() {
    actions(SHORT);
}

#[test]
fn dynamics_profile_loader_never_panics_or_hangs() {
    dynamics(SHORT);
}

#[test]
fn policy_loader_never_panics_or_hangs() {
    policy(SHORT);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_world_parser() {
    world(LONG);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_urdf_loader() {
    urdf(LONG);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_action_spec_parser() {
    actions(LONG);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_dynamics_profile_loader() {
    dynamics(LONG);
}

#[test]
#[ignore = "long: cargo test --release --test main -- fuzz:: --ignored"]
fn long_policy_loader() {
    policy(LONG);
}

/// The mutators themselves: each structure-aware one finds what it means to change.
#[test]
fn mutators_find_their_structure() {
    let toml = b"a = 1\n[t]\nb = -2.5e3\n[[u]]\nc = [3, 4]\n";
    assert_eq!(numbers(toml).len(), 4);
    assert_eq!(toml_tables(toml).len(), 2);
    let xml = b"<robot name=\"r\"><link name=\"a\"><visual/></link><link name=\"b\"/></robot>";
    let el = xml_elements(xml);
    assert_eq!(el.len(), 4, "{el:?}");
    assert!(el.contains(&(0..xml.len())));
    let json = br#"{"a": 1, "b": {"c": [1, "x,]"]}, "d": "e"}"#;
    let m: Vec<&[u8]> = json_members(json).into_iter().map(|r| &json[r]).collect();
    assert_eq!(
        m,
        [
            &br#""a": 1,"#[..],
            br#""b": {"c": [1, "x,]"]},"#,
            br#""c": [1, "x,]"]"#,
            br#""d": "e""#
        ]
    );
    assert_eq!(assign_parts(b"physics.mass_scale=2").len(), 3);
}
