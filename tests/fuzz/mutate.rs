//! The mutations: what a seed input is turned into.

use super::*;

// ---------------------------------------------------------------------------------------------
// Mutations.

/// The syntax a seed is written in, for the structure-aware mutations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Format {
    Toml,
    Xml,
    Json,
    /// `field=value`, as given to `--set`.
    Assign,
}

/// Numbers a number token is replaced with.
pub(super) const EXTREMES: &[&str] = &[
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
pub(super) enum Mutation {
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
pub(super) enum Case {
    Mutated {
        seed: Index,
        mutations: Vec<Mutation>,
    },
    Random(Vec<u8>),
}

pub(super) fn mutation() -> impl Strategy<Value = Mutation> {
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

pub(super) fn case() -> impl Strategy<Value = Case> {
    prop_oneof![
        9 => (any::<Index>(), prop::collection::vec(mutation(), 1..=4))
            .prop_map(|(seed, mutations)| Case::Mutated { seed, mutations }),
        1 => prop::collection::vec(any::<u8>(), 0..512).prop_map(Case::Random),
    ]
}

/// Byte offsets of every line start.
pub(super) fn line_starts(t: &[u8]) -> Vec<usize> {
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
pub(super) fn line_at(t: &[u8], start: usize) -> std::ops::Range<usize> {
    let end = t[start..]
        .iter()
        .position(|b| *b == b'\n')
        .map_or(t.len(), |i| start + i + 1);
    start..end
}

/// Spans of number tokens: a digit run (with sign, point, exponent) not inside a word.
pub(super) fn numbers(t: &[u8]) -> Vec<std::ops::Range<usize>> {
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
pub(super) fn toml_tables(t: &[u8]) -> Vec<std::ops::Range<usize>> {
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
pub(super) fn xml_elements(t: &[u8]) -> Vec<std::ops::Range<usize>> {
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
pub(super) fn json_value_end(t: &[u8], mut i: usize) -> usize {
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
pub(super) fn json_string_end(t: &[u8], mut i: usize) -> usize {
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
pub(super) fn json_members(t: &[u8]) -> Vec<std::ops::Range<usize>> {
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
pub(super) fn assign_parts(t: &[u8]) -> Vec<std::ops::Range<usize>> {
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

pub(super) fn units(format: Format, t: &[u8]) -> Vec<std::ops::Range<usize>> {
    match format {
        Format::Toml => toml_tables(t),
        Format::Xml => xml_elements(t),
        Format::Json => json_members(t),
        Format::Assign => assign_parts(t),
    }
}

pub(super) const TOML_TOKENS: &[&str] = &[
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

pub(super) const XML_TOKENS: &[&str] = &[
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

pub(super) const JSON_TOKENS: &[&str] = &[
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

pub(super) const ASSIGN_TOKENS: &[&str] = &[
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

pub(super) fn tokens(format: Format) -> &'static [&'static str] {
    match format {
        Format::Toml => TOML_TOKENS,
        Format::Xml => XML_TOKENS,
        Format::Json => JSON_TOKENS,
        Format::Assign => ASSIGN_TOKENS,
    }
}

pub(super) const DEPTHS: &[usize] = &[
    2, 10, 100, 127, 128, 129, 255, 256, 257, 1_000, 10_000, 100_000,
];

/// `depth` levels of nesting in the format: arrays or inline tables (TOML), elements (XML),
/// arrays or objects (JSON), dotted keys (`--set`).
pub(super) fn nesting(format: Format, depth: usize, objects: bool) -> Vec<u8> {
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

pub(super) fn apply(m: &Mutation, t: &mut Vec<u8>, format: Format, seeds: &[Vec<u8>]) {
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

pub(super) fn pick_idx<'a, T>(i: &Index, v: &'a [T]) -> Option<&'a T> {
    (!v.is_empty()).then(|| &v[i.index(v.len())])
}

pub(super) fn build(case: &Case, seeds: &[Vec<u8>], format: Format) -> Vec<u8> {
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
