//! The whole-run figures of `qnav bench`. The timed training workload (100 episodes of a fresh
//! agent) sees only the first, short and collision-heavy episodes; a user's run is thousands of
//! longer ones with a greedy test every 100. So the benchmark also runs a complete color-RLPR
//! training run through the training protocol itself (tests and files included), and, where
//! valgrind is installed, counts the instructions of a short one under callgrind: a figure that
//! does not move with the machine's load.

use super::BenchSettings;
use crate::error::{Error, Result};
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use crate::run::train::train;
use crate::sim::BackendKind;
use serde::Serialize;
use std::path::PathBuf;
use std::process::Command;

/// One complete training run.
#[derive(Debug, Clone, Serialize)]
pub struct WholeRun {
    /// Backend.
    pub backend: String,
    /// Training episodes.
    pub episodes: u64,
    /// Wall time, seconds (tests and files included).
    pub seconds: f64,
    /// Episodes per second of wall time.
    pub episodes_per_s: f64,
    /// Training basic actions per second of wall time.
    pub basic_actions_per_s: f64,
    /// Successes of the last greedy test, of its starts.
    pub final_test: (usize, usize),
}

/// Instructions of a short training run, counted by callgrind.
#[derive(Debug, Clone, Serialize)]
pub struct InstructionCount {
    /// Training episodes of the counted run.
    pub episodes: u64,
    /// Instructions of the whole process (start-up, tests and files included).
    pub instructions: u64,
    /// Its training basic actions.
    pub basic_actions: u64,
    /// Instructions per training basic action.
    pub per_basic_action: f64,
}

/// The run's configuration: `qnav train`'s defaults for color-RLPR in the benchmark's world.
fn config(settings: &BenchSettings, kind: BackendKind, episodes: u64) -> Result<TrainConfig> {
    let mut c = TrainConfig::paper(&settings.world, ReprKind::ColorRlpr)?;
    c.robot.clone_from(&settings.robot);
    c.xacro_args = settings.xacro_args.clone();
    c.backend = kind;
    c.episodes = episodes;
    c.seed = settings.seed;
    Ok(c)
}

/// A scratch directory of this process, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(what: &str) -> Self {
        Self(std::env::temp_dir().join(format!("qnav-bench-{}-{what}", std::process::id())))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A complete color-RLPR training run of `settings.whole_run_episodes` on `kind`.
pub fn whole_run(settings: &BenchSettings, kind: BackendKind) -> Result<WholeRun> {
    let c = config(settings, kind, settings.whole_run_episodes)?;
    let dir = Scratch::new(kind.name());
    let s = train(&c, &dir.0, false, &|_| {})?;
    Ok(WholeRun {
        backend: kind.name().to_owned(),
        episodes: s.episodes,
        seconds: s.wall_time_s,
        episodes_per_s: s.episodes as f64 / s.wall_time_s.max(1e-9),
        basic_actions_per_s: s.basic_actions as f64 / s.wall_time_s.max(1e-9),
        final_test: (s.final_test_successes, s.test_starts),
    })
}

/// Whether `valgrind` runs here.
pub fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The instructions of `qnav train` (this executable) for `settings.instruction_episodes`
/// color-RLPR episodes on the planar backend, under callgrind; `None` without valgrind.
pub fn count_instructions(settings: &BenchSettings) -> Result<Option<InstructionCount>> {
    if !valgrind_available() {
        return Ok(None);
    }
    let dir = Scratch::new("callgrind");
    let exe = std::env::current_exe().map_err(|e| Error::io("current executable", e))?;
    let run_dir = dir.0.join("run");
    let mut cmd = Command::new("valgrind");
    cmd.arg("--tool=callgrind")
        .arg(format!(
            "--callgrind-out-file={}",
            dir.0.join("callgrind.out").display()
        ))
        .arg(&exe)
        .args(["train", "--repr", "color-rlpr", "--backend", "planar"])
        .args(["--world", &settings.world, "--robot", &settings.robot])
        .args(["--episodes", &settings.instruction_episodes.to_string()])
        .args(["--seed", &settings.seed.to_string(), "--quiet", "--out"])
        .arg(&run_dir);
    for (k, v) in settings.xacro_args.iter() {
        cmd.arg("--xacro-arg").arg(format!("{k}={v}"));
    }
    std::fs::create_dir_all(&dir.0).map_err(|e| Error::io(&dir.0, e))?;
    let out = cmd.output().map_err(|e| Error::io("valgrind", e))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let collected = stderr
        .lines()
        .find_map(|l| {
            l.split_once("Collected :")
                .map(|(_, n)| n.trim().to_owned())
        })
        .and_then(|n| n.replace(',', "").parse::<u64>().ok());
    let Some(instructions) = collected.filter(|_| out.status.success()) else {
        return Err(Error::config(
            "bench.instructions",
            format!(
                "callgrind did not count the training run: {}",
                stderr.lines().last().unwrap_or("no output")
            ),
        ));
    };
    let summary = run_dir.join("summary.json");
    let s: serde_json::Value = std::fs::read(&summary)
        .map_err(|e| Error::io(&summary, e))
        .and_then(|b| {
            serde_json::from_slice(&b)
                .map_err(|e| Error::config("bench.instructions", e.to_string()))
        })?;
    let count = |k: &str| s.get(k).and_then(serde_json::Value::as_u64).unwrap_or(0);
    Ok(Some(InstructionCount {
        episodes: count("episodes"),
        instructions,
        basic_actions: count("basic_actions"),
        per_basic_action: instructions as f64 / count("basic_actions").max(1) as f64,
    }))
}
