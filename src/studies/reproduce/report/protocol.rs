//! The protocol in REPORT.md: what it is (name, SHA-256, overrides) and what the robot ran with
//! at the top, every entry as a table at the end.

use crate::studies::reproduce::protocol::{Protocol, Source};
use serde_json::Value;
use std::fmt::Write as _;

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// Markdown table cells hold no `|` and no line break.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn value_of(p: &Protocol, key: &str) -> String {
    p.lookup(&[], key)
        .map_or_else(|| "-".to_owned(), |e| show(&e.value))
}

/// The protocol's identity and the action sizes and noise it ran with.
pub(super) fn protocol_summary(s: &mut String, p: &Protocol) {
    let r = &p.record;
    let overrides: Vec<String> = r
        .overrides
        .iter()
        .map(|o| format!("`{}`", o.text()))
        .collect();
    let _ = writeln!(
        s,
        "**Protocol** `{}` ({}), SHA-256 `{}`; overrides: {}. Every parameter of every run is one of \
         its entries, the paper's (with the sentence it comes from) or qnav's (with the reason and what it \
         was calibrated on): the table is at the end of this report.\n",
        r.name,
        r.origin,
        r.sha256,
        if overrides.is_empty() {
            "none".to_owned()
        } else {
            overrides.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "The robot turns {} degrees a basic turn, moving {} robot sizes forward with it, and {} robot sizes a \
         basic forward action (qnav's: the paper turns \"a few degrees\"). Its actions run with the `{}` \
         dynamics' noise: each translation scaled by a factor drawn uniformly in 1 +- {}, each rotation in 1 +- {}, \
         and a heading jitter drawn uniformly in +- {} degrees. That noise is qnav's: the paper says \"a small amount of noise is added to \
         all actions\" and gives no amount.\n",
        value_of(p, "spec.actions.turn_deg"),
        value_of(p, "spec.actions.turn_forward_d"),
        value_of(p, "spec.actions.forward_d"),
        value_of(p, "dynamics.name"),
        value_of(p, "dynamics.translation_noise_frac"),
        value_of(p, "dynamics.rotation_noise_frac"),
        value_of(p, "dynamics.heading_jitter_deg"),
    );
}

/// Every entry: key, value, source, and the quote and where, or the reason and calibration.
pub(super) fn protocol_table(s: &mut String, p: &Protocol) {
    let changed = |key: &str| p.record.overrides.iter().any(|o| o.key == key);
    let _ = writeln!(
        s,
        "## The protocol\n\n`{}`, SHA-256 `{}`. Source `paper`: the paper's sentence and where; source `qnav`: \
         the reason and what the value was calibrated on.\n\n| key | value | source | the paper's sentence, or qnav's reason | where, or calibrated on |\n|---|---|---|---|---|",
        p.record.origin, p.record.sha256
    );
    for e in &p.entries {
        let (text, at) = match e.source {
            Source::Paper => (e.quote.as_deref(), e.where_.as_deref()),
            Source::Qnav => (e.reason.as_deref(), e.calibrated_on.as_deref()),
        };
        let _ = writeln!(
            s,
            "| `{}` | {}{} | {} | {} | {} |",
            e.key,
            cell(&show(&e.value)),
            if changed(&e.key) { " (overridden)" } else { "" },
            match e.source {
                Source::Paper => "paper",
                Source::Qnav => "qnav",
            },
            cell(text.unwrap_or("-")),
            cell(at.unwrap_or("-"))
        );
    }
    let _ = writeln!(s);
}
