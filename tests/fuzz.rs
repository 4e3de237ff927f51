//! Property tests of the input parsers: whatever a file holds, the world parser, the URDF loader,
//! the action-spec parser, the dynamics-profile loader (and `--set`) and the policy loader return
//! `Ok` or `Err`, never panic and never hang.
//!
//! The inputs are the repository's own files (and a policy trained here) put through random
//! mutations: byte flips, inserts, deletes and truncations; structure-aware ones (a number
//! replaced by an extreme value, a line or a TOML table, XML element or JSON key duplicated or
//! removed, deep nesting, format tokens); and fully random bytes. proptest drives them from a fixed
//! seed (set `QNAV_FUZZ_SEED` to explore others), so a run is reproducible, and shrinks a failing
//! case to a small one before reporting the input.
//!
//! The default run tries a few hundred cases per parser; the long one is
//! `cargo test --release --test main -- fuzz:: --ignored`.

use crate::common;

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
// Mutations.

/// The syntax a seed is written in, for the structure-aware mutations.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Toml,
    Xml,
    Json,
    /// `field=value`, as given to `--set`.
    Assign,
}

/// Numbers a number token is replaced with.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e309",
    "NaN",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "1e-320",
    "5e-324",
    "18446744073709551616",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "-9223372036854775809",
    "4294967296",
    "4294967295",
    "-1",
    "1",
    "2",
    "3",
    "64",
    "65",
    "1e9",
    "1e10",
    "0x7fffffff",
    "1_000",
    "1.",
    ".5",
    "1e",
    "--1",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// XOR one byte with a mask.
    Flip(Index, u8),
    /// Insert a byte.
    Insert(Index, u8),
    /// Delete up to the given number of bytes.
    Delete(Index, u8),
    /// Cut the input short.
    Truncate(Index),
    /// Replace a number token with an extreme value.
    Number(Index, Index),
    /// Replace a number token with a huge one (digits) or a huge string.
    Huge(Index, bool, u32),
    /// Duplicate a line.
    DupLine(Index),
    /// Remove a line.
    DropLine(Index),
    /// Duplicate a TOML table, XML element, JSON key or `--set` key part.
    DupUnit(Index),
    /// Remove one.
    DropUnit(Index),
    /// Insert deep nesting (arrays, inline tables, elements) at a line start or value.
    Nest(Index, Index, bool),
    /// Insert a token of the format.
    Token(Index, Index),
    /// Insert a line of another seed.
    Splice(Index, Index, Index),
}

#[derive(Debug, Clone)]
enum Case {
    Mutated {
        seed: Index,
        mutations: Vec<Mutation>,
    },
    Random(Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let i = || any::<Index>();
    prop_oneof![
        3 => (i(), 1..=255u8).prop_map(|(a, m)| Mutation::Flip(a, m)),
        2 => (i(), any::<u8>()).prop_map(|(a, b)| Mutation::Insert(a, b)),
        2 => (i(), 1..=16u8).prop_map(|(a, n)| Mutation::Delete(a, n)),
        1 => i().prop_map(Mutation::Truncate),
        4 => (i(), i()).prop_map(|(a, b)| Mutation::Number(a, b)),
        1 => (i(), any::<bool>(), 1..=200_000u32).prop_map(|(a, s, n)| Mutation::Huge(a, s, n)),
        1 => i().prop_map(Mutation::DupLine),
        1 => i().prop_map(Mutation::DropLine),
        2 => i().prop_map(Mutation::DupUnit),
        2 => i().prop_map(Mutation::DropUnit),
        1 => (i(), i(), any::<bool>()).prop_map(|(a, d, k)| Mutation::Nest(a, d, k)),
        2 => (i(), i()).prop_map(|(a, t)| Mutation::Token(a, t)),
        1 => (i(), i(), i()).prop_map(|(a, s, l)| Mutation::Splice(a, s, l)),
    ]
}

fn case() -> impl Strategy<Value = Case> {
    prop_oneof![
        9 => (any::<Index>(), prop::collection::vec(mutation(), 1..=4))
            .prop_map(|(seed, mutations)| Case::Mutated { seed, mutations }),
        1 => prop::collection::vec(any::<u8>(), 0..512).prop_map(Case::Random),
    ]
}

/// Byte offsets of every line start.
fn line_starts(t: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            t.iter()
                .enumerate()
                .filter(|(_, b)| **b == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i < t.len())
        .collect()
}

/// The line (with its newline) that starts at `start`.
fn line_at(t: &[u8], start: usize) -> std::ops::Range<usize> {
    let end = t[start..]
        .iter()
        .position(|b| *b == b'\n')
        .map_or(t.len(), |i| start + i + 1);
    start..end
}

/// Spans of number tokens: a digit run (with sign, point, exponent) not inside a word.
fn numbers(t: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let word_before = i > 0 && (t[i - 1].is_ascii_alphanumeric() || t[i - 1] == b'_');
        let starts =
            t[i].is_ascii_digit() || (t[i] == b'-' && t.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && !word_before {
            let s = i;
            i += 1;
            while i < t.len()
                && (t[i].is_ascii_digit()
                    || matches!(t[i], b'.' | b'e' | b'E' | b'_')
                    || (matches!(t[i], b'+' | b'-') && matches!(t[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push(s..i);
        } else {
            i += 1;
        }
    }
    out
}

/// TOML tables: a header line up to the next header.
fn toml_tables(t: &[u8]) -> Vec<std::ops::Range<usize>> {
    let headers: Vec<usize> = line_starts(t)
        .into_iter()
        .filter(|&s| t[s..].iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'['))
        .collect();
    headers
        .iter()
        .enumerate()
        .map(|(k, &s)| s..headers.get(k + 1).copied().unwrap_or(t.len()))
        .collect()
}

/// XML elements, from their start tag to the end of their end tag (or the self-closing tag).
fn xml_elements(t: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut stack: Vec<(Vec<u8>, usize)> = Vec::new();
    let mut i = 0;
    while let Some(lt) = t[i..].iter().position(|b| *b == b'<').map(|p| i + p) {
        let Some(gt) = t[lt..].iter().position(|b| *b == b'>').map(|p| lt + p) else {
            break;
        };
        let tag = &t[lt + 1..gt];
        let name = |s: &[u8]| {
            s.iter()
                .take_while(|b| !b.is_ascii_whitespace() && **b != b'/')
                .copied()
                .collect::<Vec<u8>>()
        };
        if let Some(rest) = tag.strip_prefix(b"/") {
            let n = name(rest);
            if let Some(k) = stack.iter().rposition(|(m, _)| *m == n) {
                let (_, s) = stack[k].clone();
                stack.truncate(k);
                out.push(s..gt + 1);
            }
        } else if tag.first().is_some_and(|b| matches!(b, b'?' | b'!')) {
        } else if tag.ends_with(b"/") {
            out.push(lt..gt + 1);
        } else {
            stack.push((name(tag), lt));
        }
        i = gt + 1;
    }
    out
}

/// The end of the JSON value that starts at or after `i`.
fn json_value_end(t: &[u8], mut i: usize) -> usize {
    while i < t.len() && t[i].is_ascii_whitespace() {
        i += 1;
    }
    match t.get(i) {
        Some(b'"') => json_string_end(t, i),
        Some(b'{' | b'[') => {
            let mut depth = 0usize;
            while i < t.len() {
                match t[i] {
                    b'"' => {
                        i = json_string_end(t, i);
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return i + 1;
                        }
                    }
                    _ => {}
                }
                i += 1;
            }
            t.len()
        }
        _ => {
            while i < t.len() && !matches!(t[i], b',' | b'}' | b']') {
                i += 1;
            }
            i
        }
    }
}

/// The end (after the closing quote) of the JSON string whose quote is at `i`.
fn json_string_end(t: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < t.len() {
        match t[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    t.len()
}

/// JSON members: `"key": value`, with a following comma if there is one.
fn json_members(t: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        if t[i] == b'"' {
            let end = json_string_end(t, i);
            let mut j = end;
            while j < t.len() && t[j].is_ascii_whitespace() {
                j += 1;
            }
            if t.get(j) == Some(&b':') {
                let mut v = json_value_end(t, j + 1);
                if t.get(v) == Some(&b',') {
                    v += 1;
                }
                out.push(i..v);
            }
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// `--set` key parts: the runs between dots and the `=`.
fn assign_parts(t: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, b) in t.iter().enumerate() {
        if matches!(b, b'.' | b'=') {
            out.push(s..i + 1);
            s = i + 1;
        }
    }
    out.push(s..t.len());
    out
}

fn units(format: Format, t: &[u8]) -> Vec<std::ops::Range<usize>> {
    match format {
        Format::Toml => toml_tables(t),
        Format::Xml => xml_elements(t),
        Format::Json => json_members(t),
        Format::Assign => assign_parts(t),
    }
}

const TOML_TOKENS: &[&str] = &[
    "[[walls]]\n",
    "[[starts]]\n",
    "[goal]\n",
    "[physics]\n",
    "[sensor]\n",
    "\n[a.b.c]\n",
    "x = ",
    " = ",
    "=",
    "\"",
    "'",
    "'''",
    "\"\"\"",
    "[",
    "]",
    "{",
    "}",
    ",",
    "#",
    "\n",
    "\r",
    "\\",
    "\\u",
    "\\U0010FFFF",
    "\\uD800",
    "polygon = []\n",
    "polygon = [[0, 0], [0, 0], [0, 0]]\n",
    "landmark = 4294967296\n",
    "landmark = -1\n",
    "color = \"#zzzzzz\"\n",
    "color = \"#é23456\"\n",
    "name = \"\"\n",
    "solver_iterations = 0\n",
    "solver_iterations = 18446744073709551615\n",
    "1979-05-27T07:32:00Z",
    "true",
    "nan",
    "inf",
    "\u{0}",
    "\u{feff}",
    "é",
];

const XML_TOKENS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "\"",
    "'",
    "=",
    "&",
    "&amp;",
    "&#0;",
    "&#x110000;",
    "&#xD800;",
    "&undefined;",
    "<![CDATA[",
    "]]>",
    "<!--",
    "-->",
    "<?xml version=\"1.0\"?>",
    "<!DOCTYPE robot [<!ENTITY a \"aaaaaaaa\">]>",
    "</link>",
    "</robot>",
    "<link name=\"x\"/>",
    "<link name=\"base_link\"/>",
    "<joint name=\"j\" type=\"continuous\"><parent link=\"base_link\"/><child link=\"x\"/></joint>",
    "<joint name=\"k\" type=\"fixed\"><parent link=\"x\"/><child link=\"base_link\"/></joint>",
    "<collision><geometry><cylinder radius=\"0.03\" length=\"0.02\"/></geometry></collision>",
    "<inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>",
    "<limit lower=\"0\" upper=\"6.3\" effort=\"1\" velocity=\"1e308\"/>",
    "<axis xyz=\"0 0 0\"/>",
    "<origin xyz=\"nan nan nan\" rpy=\"inf 0 0\"/>",
    "<mesh filename=\"package://x.stl\"/>",
    "type=\"revolute\"",
    " name=\"\"",
    "${",
    "}",
    "${1/0}",
    "${-(((((1)))))}",
    "${p}",
    "$(arg namespace)",
    "$(arg nope)",
    "$(find x)",
    "<xacro:property name=\"p\" value=\"${p}\"/>",
    "<xacro:property name=\"q\" value=\"1e308\"/>",
    "<xacro:arg name=\"namespace\" default=\"\"/>",
    "<xacro:macro name=\"m\"/>",
    " xmlns:xacro=\"http://www.ros.org/wiki/xacro\"",
    "\u{0}",
    "\u{feff}",
    "é",
];

const JSON_TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    "\"",
    ":",
    ",",
    "null",
    "true",
    "false",
    "1e400",
    "-1",
    "\"\\ud800\"",
    "\\u0000",
    "\"kind\": \"tabular\",",
    "\"kind\": \"tile-coded\",",
    "\"kind\": \"tile-index\",",
    "\"actions\": 0,",
    "\"actions\": 18446744073709551615,",
    "\"capacity\": 0,",
    "\"tilings\": 0,",
    "\"q\": [[]],",
    "\"keys\": [[]],",
    "\"version\": 2,",
    "\"format\": \"qnav-policy\",",
    "\"kind\": \"color-grlpr\",",
    "\"kind\": \"coordinates\",",
    "\"kind\": \"near-rlpr\",",
    "\u{0}",
    "é",
];

const ASSIGN_TOKENS: &[&str] = &[
    "=",
    ".",
    " ",
    "physics",
    "sensor",
    "name",
    "solver_iterations",
    "physics.",
    "..",
    "\u{0}",
    "é",
    "+",
    "-",
    "e",
    "nan",
    "inf",
];

fn tokens(format: Format) -> &'static [&'static str] {
    match format {
        Format::Toml => TOML_TOKENS,
        Format::Xml => XML_TOKENS,
        Format::Json => JSON_TOKENS,
        Format::Assign => ASSIGN_TOKENS,
    }
}

const DEPTHS: &[usize] = &[
    2, 10, 100, 127, 128, 129, 255, 256, 257, 1_000, 10_000, 100_000,
];

/// `depth` levels of nesting in the format: arrays or inline tables (TOML), elements (XML),
/// arrays or objects (JSON), dotted keys (`--set`).
fn nesting(format: Format, depth: usize, objects: bool) -> Vec<u8> {
    let (open, close, prefix, suffix): (&str, &str, &str, &str) = match (format, objects) {
        (Format::Toml, false) => ("[", "]", "deep = ", "\n"),
        (Format::Toml, true) => ("{a=", "}", "deep = ", "\n"),
        (Format::Xml, false) => ("<a>", "</a>", "", ""),
        (Format::Xml, true) => ("<link name=\"n\">", "</link>", "", ""),
        (Format::Json, false) => ("[", "]", "", ""),
        (Format::Json, true) => ("{\"a\":", "}", "", ""),
        (Format::Assign, _) => ("a.", "", "", ""),
    };
    let mut s = String::from(prefix);
    s.push_str(&open.repeat(depth));
    if objects && format != Format::Xml {
        s.push('1');
    }
    s.push_str(&close.repeat(depth));
    s.push_str(suffix);
    s.into_bytes()
}

fn apply(m: &Mutation, t: &mut Vec<u8>, format: Format, seeds: &[Vec<u8>]) {
    // Positions in an empty input are 0; `Index::index` needs a non-empty range.
    let at = |i: &Index, len: usize| if len == 0 { 0 } else { i.index(len) };
    let pick = |i: &Index, spans: &[std::ops::Range<usize>]| {
        (!spans.is_empty()).then(|| spans[i.index(spans.len())].clone())
    };
    match m {
        Mutation::Flip(i, mask) => {
            if !t.is_empty() {
                let k = i.index(t.len());
                t[k] ^= mask;
            }
        }
        Mutation::Insert(i, b) => {
            let k = at(i, t.len() + 1);
            t.insert(k, *b);
        }
        Mutation::Delete(i, n) => {
            if !t.is_empty() {
                let k = i.index(t.len());
                let e = (k + usize::from(*n)).min(t.len());
                t.drain(k..e);
            }
        }
        Mutation::Truncate(i) => {
            let k = at(i, t.len() + 1);
            t.truncate(k);
        }
        Mutation::Number(i, e) => {
            if let Some(r) = pick(i, &numbers(t)) {
                let v = EXTREMES[e.index(EXTREMES.len())];
                t.splice(r, v.bytes());
            }
        }
        Mutation::Huge(i, string, n) => {
            if let Some(r) = pick(i, &numbers(t)) {
                let n = *n as usize;
                let v = if *string {
                    let q = if format == Format::Xml { "" } else { "\"" };
                    format!("{q}{}{q}", "x".repeat(n))
                } else {
                    format!("1{}", "0".repeat(n))
                };
                t.splice(r, v.into_bytes());
            }
        }
        Mutation::DupLine(i) => {
            if let Some(&s) = pick_idx(i, &line_starts(t)) {
                let r = line_at(t, s);
                let line = t[r.clone()].to_vec();
                t.splice(r.end..r.end, line);
            }
        }
        Mutation::DropLine(i) => {
            if let Some(&s) = pick_idx(i, &line_starts(t)) {
                let r = line_at(t, s);
                t.drain(r);
            }
        }
        Mutation::DupUnit(i) => {
            if let Some(r) = pick(i, &units(format, t)) {
                let unit = t[r.clone()].to_vec();
                t.splice(r.end..r.end, unit);
            }
        }
        Mutation::DropUnit(i) => {
            if let Some(r) = pick(i, &units(format, t)) {
                t.drain(r);
            }
        }
        Mutation::Nest(i, d, objects) => {
            let depth = DEPTHS[d.index(DEPTHS.len())];
            let deep = nesting(format, depth, *objects);
            match format {
                // A new key on its own line (inside whichever table the line is in).
                Format::Toml => {
                    let starts = line_starts(t);
                    let k = pick_idx(i, &starts).copied().unwrap_or(0);
                    t.splice(k..k, deep);
                }
                // A value replaced by nesting (a number, or after a member's colon).
                Format::Json => {
                    if let Some(r) = pick(i, &numbers(t)) {
                        t.splice(r, deep);
                    } else {
                        t.extend(deep);
                    }
                }
                // Inside an element: after the end of some tag.
                Format::Xml => {
                    let ends: Vec<usize> = t
                        .iter()
                        .enumerate()
                        .filter(|(_, b)| **b == b'>')
                        .map(|(k, _)| k + 1)
                        .collect();
                    let k = pick_idx(i, &ends).copied().unwrap_or(0);
                    t.splice(k..k, deep);
                }
                Format::Assign => {
                    t.splice(0..0, deep);
                }
            }
        }
        Mutation::Token(i, k) => {
            let list = tokens(format);
            let tok = list[k.index(list.len())];
            let p = at(i, t.len() + 1);
            t.splice(p..p, tok.bytes());
        }
        Mutation::Splice(i, s, l) => {
            let other = &seeds[s.index(seeds.len())];
            if let Some(&start) = pick_idx(l, &line_starts(other)) {
                let line = other[line_at(other, start)].to_vec();
                let starts = line_starts(t);
                let p = pick_idx(i, &starts).copied().unwrap_or(t.len());
                t.splice(p..p, line);
            }
        }
    }
}

fn pick_idx<'a, T>(i: &Index, v: &'a [T]) -> Option<&'a T> {
    (!v.is_empty()).then(|| &v[i.index(v.len())])
}

fn build(case: &Case, seeds: &[Vec<u8>], format: Format) -> Vec<u8> {
    match case {
        Case::Random(bytes) => bytes.clone(),
        Case::Mutated { seed, mutations } => {
            let mut t = seeds[seed.index(seeds.len())].clone();
            for m in mutations {
                let before = t.clone();
                apply(m, &mut t, format, seeds);
                if t.len() > MAX_INPUT {
                    t = before;
                }
            }
            t
        }
    }
}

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
// Seeds and parsers.

fn read_dir(rel: &str, ext: &[&str]) -> Vec<Vec<u8>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::repo_path(rel))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            ext.iter().any(|e| name.ends_with(e))
        })
        .collect();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

fn world_seeds() -> Vec<Vec<u8>> {
    let mut s = read_dir("worlds", &[".toml"]);
    s.push(common::TINY_WORLD.as_bytes().to_vec());
    s
}

fn world_case(input: &[u8]) -> bool {
    qnav::world::file::parse(&String::from_utf8_lossy(input), Path::new("fuzz.toml")).is_ok()
}

fn urdf_seeds() -> Vec<Vec<u8>> {
    let mut s = read_dir("robots", &[".urdf"]);
    s.extend(read_dir("tests/fixtures/urdf", &[".urdf", ".xacro"]));
    s
}

fn urdf_case(input: &[u8]) -> bool {
    use qnav::robot::urdf::{XacroArgs, parse, parse_with_args};
    let text = String::from_utf8_lossy(input);
    let path = Path::new("fuzz.urdf");
    let accepted = parse(&text, path).is_ok();
    // With values for the arguments the text declares (or one it does not): an ordinary one, an
    // empty one or ones that look like substitutions, one per case.
    if text.contains("xacro:arg") {
        let declared: Vec<&str> = text
            .split("xacro:arg")
            .skip(1)
            .filter_map(|r| r.split("name=\"").nth(1)?.split('"').next())
            .collect();
        let values = [
            "tb3_",
            "",
            "${1/0}",
            "$(arg namespace)",
            "${namespace}",
            "<a/>",
        ];
        let args: XacroArgs = match input.len() % (values.len() + 1) {
            k if k < values.len() => declared.iter().map(|n| (*n, values[k])).collect(),
            _ => XacroArgs::new().with("undeclared", "x"),
        };
        let _ = parse_with_args(&text, path, &args);
    }
    accepted
}

fn action_seeds() -> Vec<Vec<u8>> {
    let default = toml::to_string(&qnav::sim::ActionSpec::default()).unwrap();
    vec![
        default.clone().into_bytes(),
        b"forward_d = 0.5\nturn_deg = -45.0\n".to_vec(),
        format!("# the paper's actions\n{default}\n").into_bytes(),
        Vec::new(),
    ]
}

/// A file-based loader's case: the input written to `file` in a directory of its own.
fn in_file(dir: &Path, file: &str, input: &[u8], load: impl Fn(&Path) -> bool) -> bool {
    let path = dir.join(file);
    std::fs::write(&path, input).unwrap();
    load(&path)
}

fn action_case(dir: &Path, input: &[u8]) -> bool {
    let accepted = in_file(dir, "actions.toml", input, |p| {
        qnav::experiment::setup::load_actions(Some(p)).is_ok()
    });
    // The same text as a library user parses it.
    if let Ok(spec) = toml::from_str::<qnav::sim::ActionSpec>(&String::from_utf8_lossy(input)) {
        let _ = spec.validate("actions");
    }
    accepted
}

fn dynamics_seeds() -> Vec<Vec<u8>> {
    let mut s: Vec<Vec<u8>> = qnav::sim::DynamicsProfile::named()
        .unwrap()
        .iter()
        .map(|p| toml::to_string(p).unwrap().into_bytes())
        .collect();
    // The bundled file's own text, profile by profile as written there.
    let text = qnav::sim::dynamics::PROFILES;
    let mut parts: Vec<String> = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        let top = t.starts_with('[') && !t.trim_matches(['[', ']']).contains('.');
        if top || parts.is_empty() {
            parts.push(String::new());
        }
        // `[noisy.sensor]` is `[sensor]` in a file of one profile.
        let line = match t.strip_prefix('[').and_then(|r| r.split_once('.')) {
            Some((_, sub)) => format!("[{sub}"),
            None if top => format!("name = {:?}", t.trim_matches(['[', ']'])),
            None => line.to_owned(),
        };
        let last = parts.last_mut().unwrap();
        last.push_str(&line);
        last.push('\n');
    }
    s.extend(parts.into_iter().map(String::into_bytes));
    s.push(text.as_bytes().to_vec());
    s
}

fn dynamics_case(dir: &Path, input: &[u8]) -> bool {
    in_file(dir, "profile.toml", input, |p| {
        qnav::sim::DynamicsProfile::load(p).is_ok()
    })
}

fn set_seeds() -> Vec<Vec<u8>> {
    let p = qnav::sim::DynamicsProfile::noisy();
    let tree = toml::Table::try_from(&p).unwrap();
    let mut s = Vec::new();
    for (k, v) in &tree {
        match v {
            toml::Value::Table(sub) => {
                for (k2, v2) in sub {
                    s.push(format!("{k}.{k2}={v2}"));
                }
            }
            v => s.push(format!("{k}={v}")),
        }
    }
    s.push("physics.wheel_friction_left=0.4".into());
    s.push("physics.solver_iterations = 2".into());
    s.into_iter().map(String::into_bytes).collect()
}

fn set_case(input: &[u8]) -> bool {
    let text = String::from_utf8_lossy(input);
    let mut accepted = false;
    for mut p in [
        qnav::sim::DynamicsProfile::paper(),
        qnav::sim::DynamicsProfile::noisy(),
    ] {
        accepted |= p.set(&text).is_ok();
    }
    accepted
}

/// Two small trained policies, tabular (color-rlpr) and tile-coded (color-grlpr), trained once.
fn policy_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let world = dir.path().join("tiny.toml");
        std::fs::write(&world, common::TINY_WORLD).unwrap();
        let world = world.display().to_string();
        [qnav::ReprKind::ColorRlpr, qnav::ReprKind::ColorGrlpr]
            .into_iter()
            .map(|kind| {
                let config = qnav::TrainConfig {
                    episodes: 20,
                    test_every: 20,
                    ..qnav::TrainConfig::paper(&world, kind).unwrap()
                };
                let out = dir.path().join(kind.name());
                qnav::experiment::train::train(&config, &out, false, &|_| {}).unwrap();
                let policy = std::fs::read(out.join("policy.qnav")).unwrap();
                eprintln!(
                    "fuzz policy: seed {} of {} bytes",
                    kind.name(),
                    policy.len()
                );
                policy
            })
            .collect()
    })
}

fn policy_case(dir: &Path, input: &[u8]) -> bool {
    in_file(dir, "policy.qnav", input, |p| {
        qnav::experiment::policy_file::PolicyFile::load(p).is_ok()
    })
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
