//! Benchmark figures: medians with their spread over repeats, ratios to the reference backend,
//! as a table for people and JSON for tracking.

pub use super::stat::Stat;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The figures of one backend. Rates are per second of wall time on one thread unless named
/// parallel.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BackendReport {
    /// Bare physics steps per second (median over repeats).
    pub physics_steps_per_s: f64,
    /// Control steps per second: substeps + landmark scan + lidar scan + contact check.
    pub control_steps_per_s: f64,
    /// Microseconds per control step (the inverse of the median).
    pub control_step_us: f64,
    /// RLPR counts (segments from the scan, then the regions) per second.
    pub rlpr_encodings_per_s: f64,
    /// Full color-RLPR keys per second.
    pub color_rlpr_keys_per_s: f64,
    /// Training episodes per second (color-RLPR, Watkins Q(lambda), `qnav train`'s action spec).
    pub train_episodes_per_s: f64,
    /// Qualitative actions per second while training.
    pub train_qualitative_actions_per_s: f64,
    /// Basic actions per second while training.
    pub train_basic_actions_per_s: f64,
    /// Basic actions per second while training color-GRLPR (its tile coding and 24-tiling
    /// updates), the same episodes.
    pub train_grlpr_basic_actions_per_s: f64,
    /// Threads of the parallel measurement (absent without `--threads`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parallel_threads: Option<usize>,
    /// Control steps per second summed over the parallel environments.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parallel_control_steps_per_s: Option<f64>,
    /// Parallel control steps per second over one thread's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parallel_speedup: Option<f64>,
    /// Resident bytes one environment adds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub environment_resident_bytes: Option<u64>,
    /// Heap bytes of the color-RLPR agent after the training workload.
    pub agent_heap_bytes: usize,
    /// Distinct observations the agent has seen.
    pub agent_states: usize,
    /// Each rate above as its median and min/max over the repeats.
    pub spread: BTreeMap<String, Stat>,
    /// This backend's median rates over the reference backend's, same run (absent without it).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub ratio_to_reference: BTreeMap<String, f64>,
}

/// The rates that are compared across backends, in table order: (JSON key, label).
pub const RATES: [(&str, &str); 8] = [
    ("physics_steps_per_s", "physics steps/s"),
    ("control_steps_per_s", "control steps/s"),
    ("rlpr_encodings_per_s", "RLPR encodings/s"),
    ("color_rlpr_keys_per_s", "color-RLPR keys/s"),
    ("train_episodes_per_s", "training episodes/s"),
    (
        "train_qualitative_actions_per_s",
        "training qualitative actions/s",
    ),
    ("train_basic_actions_per_s", "training basic actions/s"),
    (
        "train_grlpr_basic_actions_per_s",
        "color-GRLPR training basic actions/s",
    ),
];

impl BackendReport {
    /// Records the repeats of one rate under `key`; keeps the median in its field.
    pub fn set(&mut self, key: &str, samples: &[f64]) {
        let Some(stat) = Stat::of(samples) else {
            return;
        };
        let field = match key {
            "physics_steps_per_s" => &mut self.physics_steps_per_s,
            "control_steps_per_s" => &mut self.control_steps_per_s,
            "rlpr_encodings_per_s" => &mut self.rlpr_encodings_per_s,
            "color_rlpr_keys_per_s" => &mut self.color_rlpr_keys_per_s,
            "train_episodes_per_s" => &mut self.train_episodes_per_s,
            "train_qualitative_actions_per_s" => &mut self.train_qualitative_actions_per_s,
            "train_basic_actions_per_s" => &mut self.train_basic_actions_per_s,
            "train_grlpr_basic_actions_per_s" => &mut self.train_grlpr_basic_actions_per_s,
            "parallel_control_steps_per_s" => {
                self.parallel_control_steps_per_s = Some(stat.median);
                self.spread.insert(key.to_owned(), stat);
                return;
            }
            _ => return,
        };
        *field = stat.median;
        if key == "control_steps_per_s" && stat.median > 0.0 {
            self.control_step_us = 1e6 / stat.median;
        }
        self.spread.insert(key.to_owned(), stat);
    }

    /// The median of a rate by its key.
    pub fn median(&self, key: &str) -> Option<f64> {
        self.spread.get(key).map(|s| s.median)
    }
}

/// Everything `qnav bench` measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// qnav's version.
    pub qnav_version: String,
    /// rapier2d and rapier3d version.
    pub rapier_version: String,
    /// Whether the binary was optimised (figures from a debug build mean little).
    pub optimized_build: bool,
    /// CPU model.
    pub cpu: String,
    /// Hardware threads available.
    pub available_threads: usize,
    /// The settings that shape the cost.
    pub settings: super::BenchSettings,
    /// Per backend, by name, in the order run.
    #[serde(flatten)]
    pub backends: BTreeMap<String, BackendReport>,
    /// Backends in the order they were run.
    pub backend_order: Vec<String>,
    /// Complete training runs (`--whole-run`), per backend.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub whole_runs: Vec<super::whole_run::WholeRun>,
    /// Instructions per training basic action (`--instructions`), where valgrind is installed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instructions: Option<super::whole_run::InstructionCount>,
    /// The memory of the trained agent given with `--agent`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trained_agent: Option<super::AgentMemory>,
    /// Peak resident bytes of the whole benchmark process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_resident_bytes: Option<u64>,
}

impl BenchReport {
    /// Fills each backend's ratios against the reference backend, if it ran.
    pub fn compute_ratios(&mut self) {
        let Some(reference) = self.backends.get("reference").cloned() else {
            return;
        };
        for (name, r) in self.backends.iter_mut() {
            if name == "reference" {
                continue;
            }
            for (key, _) in RATES {
                if let (Some(mine), Some(base)) = (r.median(key), reference.median(key))
                    && base > 0.0
                {
                    r.ratio_to_reference.insert(key.to_owned(), mine / base);
                }
            }
        }
    }

    /// The report as a table: one row per rate, one column per backend, medians with the spread
    /// and the ratio to the reference backend.
    pub fn to_table(&self) -> String {
        let s = &self.settings;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "qnav bench: world {}, robot {}, dt {} s x {} substeps, {} landmark + {} lidar rays over {} m, {} repeats of {} s",
            s.world,
            s.robot,
            s.dt_s,
            s.substeps,
            s.landmark_rays,
            s.lidar_rays,
            s.range_m,
            s.repeats,
            s.seconds
        );
        let _ = writeln!(
            out,
            "cpu: {} ({} threads available); qnav {}, rapier {}{}",
            self.cpu,
            self.available_threads,
            self.qnav_version,
            self.rapier_version,
            if self.optimized_build {
                ""
            } else {
                "; DEBUG BUILD: use --release"
            }
        );
        let _ = writeln!(
            out,
            "medians [min - max] over repeats; (x) = ratio to the reference backend in this run\n"
        );
        let (width, cell_width) = (34, 34);
        let _ = write!(out, "{:<width$}", "");
        for name in &self.backend_order {
            let _ = write!(out, "{name:>cell_width$}");
        }
        out.push('\n');
        let mut row = |label: &str, cell: &dyn Fn(&BackendReport) -> String| {
            let _ = write!(out, "{label:<width$}");
            for name in &self.backend_order {
                let c = self.backends.get(name).map_or_else(String::new, cell);
                let _ = write!(out, "{c:>cell_width$}");
            }
            out.push('\n');
        };
        for (key, label) in RATES {
            // A workload that was skipped (--train-episodes 0) gets no row.
            if !self.backends.values().any(|r| r.spread.contains_key(key)) {
                continue;
            }
            row(label, &|r: &BackendReport| match r.spread.get(key) {
                Some(st) => {
                    let ratio = r
                        .ratio_to_reference
                        .get(key)
                        .map_or_else(String::new, |x| format!(" ({x:.2}x)"));
                    format!("{} [{}-{}]{ratio}", si(st.median), si(st.min), si(st.max))
                }
                None => "-".to_owned(),
            });
        }
        row("microseconds per control step", &|r: &BackendReport| {
            format!("{:.1}", r.control_step_us)
        });
        if let Some(n) = self.backends.values().find_map(|r| r.parallel_threads) {
            row(
                &format!("control steps/s, {n} in parallel"),
                &|r: &BackendReport| match r.spread.get("parallel_control_steps_per_s") {
                    Some(st) => format!(
                        "{} [{}-{}] ({:.2}x one)",
                        si(st.median),
                        si(st.min),
                        si(st.max),
                        r.parallel_speedup.unwrap_or(f64::NAN)
                    ),
                    None => "-".to_owned(),
                },
            );
        }
        row("resident bytes per environment", &|r: &BackendReport| {
            r.environment_resident_bytes
                .map_or_else(|| "-".to_owned(), |b| bytes(b as f64))
        });
        if self.settings.train_episodes > 0 {
            row("color-RLPR agent heap (states)", &|r: &BackendReport| {
                format!("{} ({})", bytes(r.agent_heap_bytes as f64), r.agent_states)
            });
        }
        for w in &self.whole_runs {
            let _ = writeln!(
                out,
                "\nwhole color-RLPR run on {}: {} episodes in {:.1} s, {:.0} episodes/s ({:.0}-{:.0} over {} repeats), {} training basic actions/s (medians; tests and files included; final test {}/{})",
                w.backend,
                w.episodes,
                w.seconds,
                w.episodes_per_s,
                w.episodes_per_s_spread.min,
                w.episodes_per_s_spread.max,
                w.repeats,
                si(w.basic_actions_per_s),
                w.final_test.0,
                w.final_test.1
            );
        }
        if self.settings.instruction_episodes > 0 {
            let _ = match &self.instructions {
                Some(c) => writeln!(
                    out,
                    "\ninstructions (callgrind, planar, {} color-RLPR episodes): {} in all, {:.1}k per training basic action",
                    c.episodes,
                    si(c.instructions as f64),
                    c.per_basic_action / 1e3
                ),
                None => writeln!(
                    out,
                    "\ninstructions: not counted (valgrind is not installed)"
                ),
            };
        }
        if let Some(a) = &self.trained_agent {
            let _ = writeln!(
                out,
                "\ntrained agent {} ({}, {} episodes): {} states, {} heap{}",
                a.path,
                a.repr,
                a.episodes,
                a.states,
                bytes(a.heap_bytes as f64),
                a.resident_bytes
                    .map_or_else(String::new, |r| format!(", {} resident", bytes(r as f64)))
            );
        }
        if let Some(p) = self.peak_resident_bytes {
            let _ = writeln!(
                out,
                "\npeak resident size of the benchmark: {}",
                bytes(p as f64)
            );
        }
        out
    }
}

/// A rate with an SI suffix and three significant digits: 41.2k, 1.03M.
fn si(x: f64) -> String {
    let (v, suffix) = if x >= 1e6 {
        (x / 1e6, "M")
    } else if x >= 1e3 {
        (x / 1e3, "k")
    } else {
        (x, "")
    };
    if v >= 100.0 {
        format!("{v:.0}{suffix}")
    } else if v >= 10.0 {
        format!("{v:.1}{suffix}")
    } else {
        format!("{v:.2}{suffix}")
    }
}

/// Bytes in KiB or MiB.
fn bytes(b: f64) -> String {
    if b >= 1024.0 * 1024.0 {
        format!("{:.1} MiB", b / (1024.0 * 1024.0))
    } else {
        format!("{:.0} KiB", b / 1024.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        let s = Stat::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (2.0, 1.0, 3.0));
        let s = Stat::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (2.5, 1.0, 4.0));
        assert!(Stat::of(&[]).is_none());
    }

    #[test]
    fn si_suffixes() {
        assert_eq!(si(41_234.0), "41.2k");
        assert_eq!(si(1_030_000.0), "1.03M");
        assert_eq!(si(512.0), "512");
        assert_eq!(si(7.25), "7.25");
    }
}
