//! The protocol of a reproduction (`protocols/paper.toml`, bundled): every parameter of every
//! experiment, each marked as the paper's (with the sentence it comes from and where) or qnav's
//! (with the reason and what it was calibrated on). It is the only source of the reproduction's
//! values: every field of every planned run's configuration is set from its entry, and a field
//! without one is an error, so nothing a run does is left to a default the protocol does not show.
//!
//! A key is the JSON path of a field in a run's `config.json` (`params.alpha`), optionally scoped:
//! `office.episodes` (the experiment's runs), `variant.NAME.FIELD` (one set-up of the baselines'
//! sweep), `quick.KEY` (what `--quick` uses instead), or one of the reproduction's own settings
//! (`wander.noise_seeds`). A few entries record what qnav has no setting for (the rewards, the
//! algorithm, the seed blocks); they are checked against the code and cannot be changed.

use crate::error::{Error, Result};
use crate::repr::ReprKind;
use crate::run::config::TrainConfig;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Sec. 5.1's long runs' representations ("when using color-RLPR or color-GRLPR").
pub const LONG: [ReprKind; 2] = [ReprKind::ColorRlpr, ReprKind::ColorGrlpr];

/// Table 2's worlds: the training world, then the modified ones.
pub const TABLE2_WORLDS: [&str; 4] = [
    "office-transfer",
    "office-transfer-squeezed",
    "office-transfer-skewed-mild",
    "office-transfer-skewed",
];

/// A variant of a metric baseline's set-up in the parameter sweep: what it changes from Table 1's
/// set-up is the protocol's `variant.NAME.FIELD` entries.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// Its name in keys, tables and the protocol.
    pub name: &'static str,
    /// The representation.
    pub kind: ReprKind,
}

/// The sweep of the metric baselines (the paper reports their best over a sweep it does not
/// give), beside Table 1's set-up, and three set-ups trained from random start poses.
pub const VARIANTS: [Variant; 9] = [
    Variant {
        name: "coordinates-tile-0.25m",
        kind: ReprKind::Coordinates,
    },
    Variant {
        name: "coordinates-tile-1m",
        kind: ReprKind::Coordinates,
    },
    Variant {
        name: "coordinates-16-tilings",
        kind: ReprKind::Coordinates,
    },
    Variant {
        name: "color-distance-tile-0.25m",
        kind: ReprKind::ColorDistance,
    },
    Variant {
        name: "color-distance-tile-1m",
        kind: ReprKind::ColorDistance,
    },
    Variant {
        name: "color-distance-18-rays",
        kind: ReprKind::ColorDistance,
    },
    Variant {
        name: "coordinates-random-starts",
        kind: ReprKind::Coordinates,
    },
    Variant {
        name: "color-distance-random-starts",
        kind: ReprKind::ColorDistance,
    },
    Variant {
        name: "color-rlpr-random-starts",
        kind: ReprKind::ColorRlpr,
    },
];

/// The protocols shipped with qnav, by name.
pub const BUNDLED: [(&str, &str); 1] = [("paper", include_str!("../../../protocols/paper.toml"))];

/// Where an entry's value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// Stated in the paper.
    Paper,
    /// qnav's choice.
    Qnav,
}

/// One parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Its key.
    pub key: String,
    /// Its value.
    pub value: Value,
    /// The paper's or qnav's.
    pub source: Source,
    /// The paper's sentence, verbatim (source `paper`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quote: Option<String>,
    /// Where in the paper (source `paper`).
    #[serde(default, rename = "where", skip_serializing_if = "Option::is_none")]
    pub where_: Option<String>,
    /// Why this value (source `qnav`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// What it was tuned on, or "not calibrated" (source `qnav`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrated_on: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    entry: Vec<Entry>,
}

/// `KEY=VALUE` from `qnav reproduce --set`: one entry's value replaced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Override {
    /// The entry's key.
    pub key: String,
    /// Its new value.
    pub value: Value,
}

impl Override {
    /// Parses `KEY=VALUE`; VALUE is read as a TOML value (`0.1`, `true`, `[1, 2]`, `"x"`), and as
    /// a string when it is none (`full`).
    pub fn parse(s: &str) -> Result<Self> {
        let Some((key, value)) = s.split_once('=') else {
            return Err(Error::config(
                "reproduce.set",
                format!("{s:?}; expected KEY=VALUE, like spec.actions.turn_deg=10"),
            ));
        };
        let text = value.trim();
        let value = toml::from_str::<toml::Table>(&format!("v = {text}"))
            .ok()
            .and_then(|t| t.get("v").cloned())
            .and_then(|v| serde_json::to_value(v).ok())
            .unwrap_or_else(|| Value::String(text.to_owned()));
        Ok(Self {
            key: key.trim().to_owned(),
            value,
        })
    }

    /// As `--set` says it.
    pub fn text(&self) -> String {
        match &self.value {
            Value::String(s) => format!("{}={s}", self.key),
            v => format!("{}={v}", self.key),
        }
    }
}

/// What `results.json` and a reproduction's directory record of its protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Its name (the file's `name`).
    pub name: String,
    /// The bundled name or the file's path.
    pub origin: String,
    /// SHA-256 of the file's bytes, in hex.
    pub sha256: String,
    /// The `--set` overrides, in order.
    pub overrides: Vec<Override>,
}

/// A protocol, read and checked, with its overrides applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// What identifies it.
    pub record: Record,
    /// The entries, in file order, with the overrides' values.
    pub entries: Vec<Entry>,
    /// The file it was read from (for errors), `protocols/NAME.toml` when bundled.
    path: PathBuf,
}

/// Leaves a plan sets per cell, not from an entry of the same path: the world and episodes come
/// from the experiment's scoped entries, the representation and the seed from the plan.
const CELL_LEAVES: [&str; 4] = ["world", "episodes", "seed", "spec.repr.kind"];

/// The reproduction's own settings (not fields of a run's configuration).
const SETTINGS: &[&str] = &[
    "office.world",
    "office.episodes",
    "office.starts",
    "transfer.world",
    "transfer.episodes",
    "transfer.starts",
    "corridors.world",
    "corridors.episodes",
    "corridors.starts",
    "corridors-early.episodes",
    "table2.worlds",
    "table2.noise_seeds",
    "fig8.policy",
    "fig9.world",
    "wander.noise_seeds",
    "wander.max_basic_actions",
    "sweep.seeds",
    "ablation.seeds",
    "ablation.worlds",
    "long.episodes",
    "long.seeds",
    "table2.angles_deg",
    "table2.paper_runs",
    "verdict.state_action_pairs",
    "verdict.state_action_factor",
    "verdict.table2_angle_deg",
    "verdict.coverage_share",
    "verdict.wall_follow_width_frac",
    "verdict.wall_follow_share",
    "verdict.sustained_successes",
    "verdict.sustained_tests",
    "verdict.spin_basic_actions",
    "verdict.spin_displacement_d",
    "verdict.collision_free_share",
    "verdict.early_colliding_starts_min",
    "verdict.early_colliding_starts_max",
    "verdict.training_factor",
    "verdict.test_factor",
    "verdict.stable_share",
    "verdict.instability",
    "verdict.auc_margin",
    "verdict.table2_success",
    "verdict.table2_rlpr_collision_share",
    "verdict.table2_grlpr_collision_share",
];

/// Entries that record what qnav has no setting for, with the value the code runs.
fn fixed() -> Vec<(&'static str, Value)> {
    use super::blocks::{CALIBRATION, CONFIRMATION};
    use serde_json::json;
    vec![
        ("learner.algorithm", json!("watkins-q-lambda")),
        ("learner.traces", json!("replacing")),
        ("rewards.goal", json!(crate::env::GOAL_REWARD)),
        ("rewards.collision", json!(crate::env::COLLISION_REWARD)),
        ("rewards.step", json!(0.0)),
        ("representation.grlpr_tile_size", json!(1.0)),
        ("representation.rlpr_bits", json!("binary")),
        ("seeds.calibration", json!(CALIBRATION.collect::<Vec<_>>())),
        (
            "seeds.confirmation",
            json!(CONFIRMATION.collect::<Vec<_>>()),
        ),
        ("table2.worlds", json!(TABLE2_WORLDS)),
        ("fig8.policy", json!("best")),
        ("fig9.world", json!("unknown")),
        ("long.representations", json!(LONG.map(ReprKind::name))),
    ]
}

/// An entry's fields by name, each with whether it is there.
type Fields<'a> = &'a [(&'a str, bool)];

/// Scopes a key may have before a run's field or a setting.
fn scope_ok(scope: &str) -> bool {
    matches!(
        scope,
        "office" | "transfer" | "corridors" | "corridors-early" | "long"
    ) || scope
        .strip_prefix("variant.")
        .is_some_and(|v| VARIANTS.iter().any(|x| x.name == v))
}

/// Every leaf of `v` as (JSON path, value); arrays of scalars are one leaf.
pub fn leaves(v: &Value) -> Vec<(String, Value)> {
    fn walk(v: &Value, path: String, out: &mut Vec<(String, Value)>) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(x, p, out);
                }
            }
            _ => out.push((path, v.clone())),
        }
    }
    let mut out = Vec::new();
    walk(v, String::new(), &mut out);
    out
}

fn set_leaf(v: &mut Value, path: &str, value: Value) {
    let mut at = v;
    for part in path.split('.') {
        let Some(next) = at.get_mut(part) else {
            return;
        };
        at = next;
    }
    *at = value;
}

/// Whether two values are the same parameter value (numbers compared as numbers: `20` and `20.0`
/// are one turn).
pub fn same_value(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_value(a, b))
        }
        _ => a == b,
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "nothing",
        Value::Bool(_) => "true or false",
        Value::Number(n) if n.is_f64() => "a number",
        Value::Number(_) => "a whole number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "a table",
    }
}

/// Whether `value` may replace `was`: the same kind of value (a whole number where one was).
fn fits(was: &Value, value: &Value) -> bool {
    match (was, value) {
        (Value::Number(w), Value::Number(v)) => w.is_f64() || !v.is_f64(),
        (Value::Array(_), Value::Array(_)) => true,
        _ => std::mem::discriminant(was) == std::mem::discriminant(value),
    }
}

impl Protocol {
    /// The protocol `name_or_path`: a bundled name (`paper`) or a TOML file, with `overrides`
    /// applied, checked.
    pub fn load(name_or_path: &str, overrides: &[Override]) -> Result<Self> {
        let (bytes, path) = match BUNDLED.iter().find(|(n, _)| *n == name_or_path) {
            Some((n, text)) => (
                text.as_bytes().to_vec(),
                PathBuf::from(format!("protocols/{n}.toml")),
            ),
            None => {
                let path = PathBuf::from(name_or_path);
                if !path.exists() {
                    return Err(Error::config(
                        "reproduce.protocol",
                        format!(
                            "{name_or_path:?} is neither a bundled protocol ({}) nor a file",
                            BUNDLED.map(|b| b.0).join(", ")
                        ),
                    ));
                }
                (std::fs::read(&path).map_err(|e| Error::io(&path, e))?, path)
            }
        };
        Self::parse(&bytes, name_or_path, &path, overrides)
    }

    /// The protocol in `bytes`, read from `path` (named `origin`), with `overrides` applied.
    pub fn parse(bytes: &[u8], origin: &str, path: &Path, overrides: &[Override]) -> Result<Self> {
        use sha2::Digest as _;
        let sha256: String = sha2::Sha256::digest(bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let text = std::str::from_utf8(bytes)
            .map_err(|e| Error::invalid(path, "-", format!("not UTF-8: {e}")))?;
        let file: File =
            toml::from_str(text).map_err(|e| Error::invalid(path, "-", e.to_string()))?;
        let mut p = Protocol {
            record: Record {
                name: file.name,
                origin: origin.to_owned(),
                sha256,
                overrides: overrides.to_vec(),
            },
            entries: file.entry,
            path: path.to_owned(),
        };
        p.check_entries()?;
        for o in overrides {
            let Some(e) = p.entries.iter_mut().find(|e| e.key == o.key) else {
                return Err(Error::config(
                    "reproduce.set",
                    format!(
                        "{}: the protocol has no entry {:?} to override",
                        o.text(),
                        o.key
                    ),
                ));
            };
            let world_colors = o.key.ends_with("spec.repr.grlpr_colors") && o.value == "world";
            if !world_colors && !fits(&e.value, &o.value) {
                return Err(Error::config(
                    "reproduce.set",
                    format!(
                        "{}: {} where the protocol has {} ({})",
                        o.text(),
                        kind_of(&o.value),
                        kind_of(&e.value),
                        e.value
                    ),
                ));
            }
            e.value = o.value.clone();
        }
        p.check_fixed()?;
        // Every run's configuration must come out whole and valid: tried on one of each kind.
        for kind in crate::repr::ReprKind::ALL {
            for scope in ["office", "transfer", "corridors"] {
                let world = p.text(&[scope], "world")?;
                let mut c = TrainConfig::paper(&world, kind)?;
                p.apply(&mut c, &[scope])?;
                c.validate().map_err(|e| e.in_file(&p.path, "entry"))?;
            }
        }
        Ok(p)
    }

    fn bad(&self, i: usize, key: &str, field: &str, message: impl Into<String>) -> Error {
        Error::invalid(
            &self.path,
            format!("entry {} ({key}).{field}", i + 1),
            message,
        )
    }

    /// Every entry is well-formed, once, and names a parameter qnav has.
    fn check_entries(&self) -> Result<()> {
        let paper = serde_json::to_value(TrainConfig::paper(
            "office",
            crate::repr::ReprKind::ColorGrlpr,
        )?)
        .map_err(|e| Error::config("reproduce.protocol", e.to_string()))?;
        let fields: Vec<String> = leaves(&paper).into_iter().map(|l| l.0).collect();
        let fixed: Vec<&str> = fixed().into_iter().map(|f| f.0).collect();
        let known = |k: &str| {
            let field = |k: &str| fields.iter().any(|f| f == k) && !CELL_LEAVES.contains(&k);
            let plain = |k: &str| SETTINGS.contains(&k) || fixed.contains(&k) || field(k);
            let scoped = |k: &str| {
                // `variant.NAME.FIELD` or `office.FIELD`: the scope is everything before a field.
                fields.iter().any(|f| {
                    k.strip_suffix(f.as_str())
                        .and_then(|s| s.strip_suffix('.'))
                        .is_some_and(scope_ok)
                })
            };
            let one = |k: &str| plain(k) || scoped(k);
            one(k) || k.strip_prefix("quick.").is_some_and(one)
        };
        let mut seen = std::collections::BTreeSet::new();
        for (i, e) in self.entries.iter().enumerate() {
            let key = e.key.as_str();
            if !seen.insert(key) {
                return Err(self.bad(i, key, "key", "given twice; expected each key once"));
            }
            if !known(key) {
                return Err(self.bad(
                    i,
                    key,
                    "key",
                    "no such parameter; expected a field of a run's config.json (params.alpha), \
                     scoped (office.episodes, variant.NAME.FIELD, quick.KEY) or a setting of the \
                     reproduction (wander.noise_seeds)",
                ));
            }
            let text = |f: &Option<String>| f.as_deref().is_some_and(|s| !s.trim().is_empty());
            let (need, other): (Fields<'_>, Fields<'_>) = match e.source {
                Source::Paper => (
                    &[("quote", text(&e.quote)), ("where", text(&e.where_))],
                    &[
                        ("reason", e.reason.is_some()),
                        ("calibrated_on", e.calibrated_on.is_some()),
                    ],
                ),
                Source::Qnav => (
                    &[
                        ("reason", text(&e.reason)),
                        ("calibrated_on", text(&e.calibrated_on)),
                    ],
                    &[("quote", e.quote.is_some()), ("where", e.where_.is_some())],
                ),
            };
            let source = match e.source {
                Source::Paper => "paper",
                Source::Qnav => "qnav",
            };
            if let Some((f, _)) = need.iter().find(|(_, ok)| !ok) {
                return Err(self.bad(
                    i,
                    key,
                    f,
                    format!("missing; an entry of source {source:?} gives it"),
                ));
            }
            if let Some((f, _)) = other.iter().find(|(_, has)| *has) {
                return Err(self.bad(
                    i,
                    key,
                    f,
                    format!("not a field of an entry of source {source:?}"),
                ));
            }
        }
        Ok(())
    }

    /// The entries qnav has no setting for hold what the code runs.
    fn check_fixed(&self) -> Result<()> {
        for (key, code) in fixed() {
            let (i, e) = self.entry_at(key)?;
            if !same_value(&e.value, &code) {
                return Err(self.bad(
                    i,
                    key,
                    "value",
                    format!(
                        "{}; qnav runs {code} and has no setting for it (the entry records it, \
                         and a pre-registered seed block cannot change)",
                        e.value
                    ),
                ));
            }
        }
        for scope in ["office", "transfer", "corridors"] {
            let world = crate::bundled::world(&self.text(&[scope], "world")?)?;
            let key = format!("{scope}.starts");
            let (i, e) = self.entry_at(&key)?;
            if e.value.as_u64() != Some(world.starts.len() as u64) {
                return Err(self.bad(
                    i,
                    &key,
                    "value",
                    format!(
                        "{}; the world {} has {} starts",
                        e.value,
                        world.name,
                        world.starts.len()
                    ),
                ));
            }
        }
        Ok(())
    }

    fn entry_at(&self, key: &str) -> Result<(usize, &Entry)> {
        self.entries
            .iter()
            .enumerate()
            .find(|(_, e)| e.key == key)
            .ok_or_else(|| {
                Error::invalid(
                    &self.path,
                    key,
                    "missing; the reproduction needs this entry",
                )
            })
    }

    /// The entry of `key` under the first of `scopes` that has one, else unscoped.
    pub fn lookup(&self, scopes: &[&str], key: &str) -> Option<&Entry> {
        scopes
            .iter()
            .map(|s| format!("{s}.{key}"))
            .chain(std::iter::once(key.to_owned()))
            .find_map(|k| self.entries.iter().find(|e| e.key == k))
    }

    /// The value of `key` under `scopes`, or an error naming the missing key.
    pub fn value(&self, scopes: &[&str], key: &str) -> Result<&Value> {
        self.lookup(scopes, key).map(|e| &e.value).ok_or_else(|| {
            let scoped = scopes
                .first()
                .map_or_else(|| key.to_owned(), |s| format!("{s}.{key}"));
            Error::invalid(
                &self.path,
                scoped,
                "missing; the reproduction needs this entry",
            )
        })
    }

    /// A whole number.
    pub fn count(&self, scopes: &[&str], key: &str) -> Result<u64> {
        let v = self.value(scopes, key)?;
        v.as_u64()
            .ok_or_else(|| Error::invalid(&self.path, key, format!("{v}; expected a whole number")))
    }

    /// A number.
    pub fn number(&self, scopes: &[&str], key: &str) -> Result<f64> {
        let v = self.value(scopes, key)?;
        v.as_f64()
            .ok_or_else(|| Error::invalid(&self.path, key, format!("{v}; expected a number")))
    }

    /// A string.
    pub fn text(&self, scopes: &[&str], key: &str) -> Result<String> {
        let v = self.value(scopes, key)?;
        v.as_str()
            .map(str::to_owned)
            .ok_or_else(|| Error::invalid(&self.path, key, format!("{v}; expected a string")))
    }

    /// A list of strings, at least one.
    pub fn texts(&self, scopes: &[&str], key: &str) -> Result<Vec<String>> {
        let v = self.value(scopes, key)?;
        let bad = || Error::invalid(&self.path, key, format!("{v}; expected a list of strings"));
        let list = v.as_array().filter(|a| !a.is_empty()).ok_or_else(bad)?;
        list.iter()
            .map(|x| x.as_str().map(str::to_owned).ok_or_else(bad))
            .collect()
    }

    /// A list of numbers, at least one.
    pub fn numbers(&self, scopes: &[&str], key: &str) -> Result<Vec<f64>> {
        let v = self.value(scopes, key)?;
        let bad = || Error::invalid(&self.path, key, format!("{v}; expected a list of numbers"));
        let list = v.as_array().filter(|a| !a.is_empty()).ok_or_else(bad)?;
        list.iter().map(|x| x.as_f64().ok_or_else(bad)).collect()
    }

    /// Sets every field of `config` but the cell's own ([`CELL_LEAVES`]) from its entry under
    /// `scopes`; a field without an entry, or an entry whose value the field cannot take, is an
    /// error naming it.
    pub fn apply(&self, config: &mut TrainConfig, scopes: &[&str]) -> Result<()> {
        let json = |c: &TrainConfig| {
            serde_json::to_value(c).map_err(|e| Error::config("reproduce.protocol", e.to_string()))
        };
        let base = json(config)?;
        let mut v = base.clone();
        let mut set = Vec::new();
        for (path, was) in leaves(&base) {
            if CELL_LEAVES.contains(&path.as_str()) {
                continue;
            }
            let Some(e) = self.lookup(scopes, &path) else {
                return Err(Error::invalid(
                    &self.path,
                    path,
                    "no entry for this field of a run's configuration; every field needs one",
                ));
            };
            if path == "spec.repr.grlpr_colors" && config.spec.repr.kind.grlpr_patterns().is_none()
            {
                // Only GRLPR's tiles read N: every other representation keeps the paper's 25, so
                // that its runs are the same cells (and trained once) under every N a block sets.
                let paper = crate::repr::ReprConfig::new(config.spec.repr.kind).grlpr_colors;
                set_leaf(&mut v, &path, Value::from(paper));
                continue;
            }
            if path == "spec.repr.grlpr_colors" && e.value == "world" {
                // N from the run's training world (ReprConfig::for_world), not the paper's 25.
                let world = crate::bundled::world(&config.world)?;
                let n = crate::repr::colors_expected(&world);
                set_leaf(&mut v, &path, Value::from(n));
                continue;
            }
            if !fits(&was, &e.value) {
                return Err(Error::invalid(
                    &self.path,
                    format!("{}.value", e.key),
                    format!("{}; expected {}", e.value, kind_of(&was)),
                ));
            }
            set_leaf(&mut v, &path, e.value.clone());
            set.push((path, e));
        }
        match serde_json::from_value::<TrainConfig>(v) {
            Ok(c) => {
                *config = c;
                Ok(())
            }
            Err(whole) => {
                // Which entry: the first whose value alone the configuration cannot take.
                for (path, e) in set {
                    let mut one = base.clone();
                    set_leaf(&mut one, &path, e.value.clone());
                    if let Err(err) = serde_json::from_value::<TrainConfig>(one) {
                        return Err(Error::invalid(
                            &self.path,
                            format!("{}.value", e.key),
                            err.to_string(),
                        ));
                    }
                }
                Err(Error::invalid(&self.path, "-", whole.to_string()))
            }
        }
    }

    /// The episode counts and evaluation sizes, `--quick`'s (`quick.KEY`) with `quick`.
    pub fn scale(&self, quick: bool) -> Result<super::Scale> {
        let scopes: &[&str] = if quick { &["quick"] } else { &[] };
        let n = |key: &str| self.count(scopes, key);
        Ok(super::Scale {
            office_episodes: n("office.episodes")?,
            transfer_episodes: n("transfer.episodes")?,
            corridors_episodes: n("corridors.episodes")?,
            early_episodes: n("corridors-early.episodes")?,
            test_every: n("test_every")?,
            wander_actions: usize::try_from(n("wander.max_basic_actions")?).unwrap_or(usize::MAX),
            table2_noise_seeds: n("table2.noise_seeds")?,
            wander_noise_seeds: n("wander.noise_seeds")?,
            sweep_seeds: n("sweep.seeds")?,
            ablation_seeds: n("ablation.seeds")?,
            long_episodes: n("long.episodes")?,
            long_seeds: n("long.seeds")?,
        })
    }

    /// The settings of the evaluations' trajectory measures (`verdict.wall_follow_width_frac`,
    /// `verdict.spin_basic_actions`, `verdict.spin_displacement_d`).
    pub fn measures(&self) -> Result<crate::sweep::measures::MeasureSettings> {
        Ok(crate::sweep::measures::MeasureSettings {
            wall_width_frac: self.number(&[], "verdict.wall_follow_width_frac")?,
            spin_basic_actions: usize::try_from(self.count(&[], "verdict.spin_basic_actions")?)
                .unwrap_or(usize::MAX),
            spin_displacement_d: self.number(&[], "verdict.spin_displacement_d")?,
        })
    }

    /// The entries of a variant of the baselines' sweep (`variant.NAME.`), applied over `config`.
    pub fn apply_variant(&self, config: &mut TrainConfig, variant: &str) -> Result<()> {
        self.apply(config, &[&format!("variant.{variant}"), "office"])
    }
}
