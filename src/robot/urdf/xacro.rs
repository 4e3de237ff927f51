//! The small part of xacro that published descriptions such as ROBOTIS's TurtleBot3 URDFs use:
//! `<xacro:arg>`, `<xacro:property name=.. value=..>`, `$(arg NAME)` and `${...}` (a property, or
//! arithmetic on numbers and properties, see `xacro_expr`), in attribute values and in text.
//!
//! Those files are URDF but for a namespace prefix on every link and joint name, so a user
//! without ROS could not load them at all; running xacro needs a ROS install. Everything else
//! xacro does (macros, includes, conditionals, Python in `${...}`) is an error that names the
//! element or expression and its line and says to run xacro, never a silently different robot.
//!
//! The expansion edits the text in place: xacro elements become blank, substitutions are written
//! over the `${...}` they replace, and newlines in values become spaces, so that every line of
//! the output is the same line of the input and the URDF checks after this one report the line
//! the user sees in their file. It walks quick-xml's events in one loop, holding no stack: the
//! nesting limit is the scan's (`xml_scan`), which runs on the output. On malformed XML it stops
//! and hands the rest on unexpanded, so that the scan reports the error with its own messages.

use super::xacro_expr;
use crate::error::{Error, Result};
use quick_xml::events::{BytesStart, Event};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::cell::Cell;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// Values for the `<xacro:arg>`s of a robot description, by name: what
/// `xacro robot.urdf namespace:=tb3_` passes on its command line.
///
/// ```
/// use qnav::robot::urdf::XacroArgs;
/// let args = XacroArgs::new().with("namespace", "tb3_");
/// assert_eq!(args.get("namespace"), Some("tb3_"));
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct XacroArgs(BTreeMap<String, String>);

impl XacroArgs {
    /// No arguments: every `<xacro:arg>` takes its default.
    pub fn new() -> Self {
        Self::default()
    }

    /// The arguments with `name` set to `value` (a later value for a name replaces the earlier).
    #[must_use]
    pub fn with(mut self, name: impl Into<String>, value: impl Into<String>) -> Self {
        self.set(name, value);
        self
    }

    /// Sets `name` to `value`, replacing an earlier value.
    pub fn set(&mut self, name: impl Into<String>, value: impl Into<String>) {
        self.0.insert(name.into(), value.into());
    }

    /// The value given for `name`.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.0.get(name).map(String::as_str)
    }

    /// Whether no argument is set.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The arguments in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v.as_str()))
    }
}

impl<K: Into<String>, V: Into<String>> FromIterator<(K, V)> for XacroArgs {
    fn from_iter<I: IntoIterator<Item = (K, V)>>(iter: I) -> Self {
        let mut args = Self::new();
        for (k, v) in iter {
            args.set(k, v);
        }
        args
    }
}

/// The file's name and the name of the plain URDF to make from it, for the `xacro` command that
/// messages suggest.
pub(super) fn xacro_command(path: &Path) -> String {
    let name = path.file_name().map_or_else(
        || "robot.urdf.xacro".to_string(),
        |f| f.to_string_lossy().into_owned(),
    );
    let out = name.strip_suffix(".xacro").map_or_else(
        || format!("{}.urdf", name.trim_end_matches(".urdf")),
        str::to_string,
    );
    // A published description often is a `.urdf` with xacro in it: the output needs a new name.
    let out = if out == name {
        format!("{}.expanded.urdf", name.trim_end_matches(".urdf"))
    } else {
        out
    };
    format!("run `xacro {name} > {out}` first and load {out}")
}

/// Expands the xacro subset in `text` with `args`; text without xacro comes back borrowed.
pub(super) fn expand<'t>(text: &'t str, path: &Path, args: &XacroArgs) -> Result<Cow<'t, str>> {
    if !text.contains("xacro:") && !text.contains('$') {
        check_args(path, args, &BTreeMap::new())?;
        return Ok(Cow::Borrowed(text));
    }
    let mut line_starts = vec![0];
    line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    let mut x = Expander {
        text,
        path,
        args,
        line_starts,
        declared: BTreeMap::new(),
        properties: HashMap::new(),
        edits: Vec::new(),
        produced: Cell::new(0),
    };
    if x.run()? {
        check_args(path, args, &x.declared)?;
    }
    if x.edits.is_empty() {
        return Ok(Cow::Borrowed(text));
    }
    let mut out = String::with_capacity(text.len());
    let mut last = 0;
    for (start, end, with) in &x.edits {
        out.push_str(&text[last..*start]);
        out.push_str(with);
        last = *end;
    }
    out.push_str(&text[last..]);
    Ok(Cow::Owned(out))
}

/// Every given argument must be one the file declares: a misspelt name would otherwise leave
/// the default in place without a word.
fn check_args(path: &Path, args: &XacroArgs, declared: &BTreeMap<String, String>) -> Result<()> {
    match args.iter().find(|(name, _)| !declared.contains_key(*name)) {
        None => Ok(()),
        Some((name, _)) => Err(Error::config(
            "xacro_args",
            format!(
                "`{name}` is not an argument of {}; expected {}",
                path.display(),
                if declared.is_empty() {
                    "none: it declares no <xacro:arg>".to_string()
                } else {
                    format!(
                        "one it declares: {}",
                        declared.keys().cloned().collect::<Vec<_>>().join(", ")
                    )
                }
            ),
        )),
    }
}

struct Expander<'a> {
    text: &'a str,
    path: &'a Path,
    args: &'a XacroArgs,
    line_starts: Vec<usize>,
    /// Each declared argument's value: given, or else its default.
    declared: BTreeMap<String, String>,
    /// Properties as raw attribute text (escaped as in the file), already expanded.
    properties: HashMap<String, String>,
    /// (start, end, replacement) byte ranges of `text`, in order and apart.
    edits: Vec<(usize, usize, String)>,
    /// Bytes of every substitution so far (properties and edits), held to
    /// [`MAX_EXPANSION_BYTES`].
    produced: Cell<usize>,
}

/// The most text the expansion produces (properties and substituted text together): 16 MiB.
/// Published descriptions expand to some kB (TurtleBot3: under 20 kB), the largest to a few MB;
/// a property that doubles another, 60 deep, would ask for 2^61 bytes (xacro's billion laughs).
pub const MAX_EXPANSION_BYTES: usize = 16 << 20;

/// Where `part`, a slice of `whole`, starts in it.
fn offset_of(whole: &str, part: &[u8]) -> Option<usize> {
    (part.as_ptr() as usize)
        .checked_sub(whole.as_ptr() as usize)
        .filter(|&d| d + part.len() <= whole.len())
}

/// Only the newlines of `s`, so that blanking it keeps the lines where they were.
fn newlines_of(s: &str) -> String {
    s.chars().filter(|&c| c == '\n').collect()
}

/// A given value (plain text) as raw XML that neither ends the attribute it lands in nor adds a
/// line, and whose `&` stays an ampersand.
fn escaped(value: &str) -> String {
    value
        .replace('&', "&amp;")
        .replace(['\n', '\r'], " ")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
        .replace('<', "&lt;")
}

const SUPPORTED: &str = "qnav expands only <xacro:arg>, <xacro:property name=.. value=..>, \
                         $(arg NAME) and ${...} arithmetic";

impl Expander<'_> {
    fn line(&self, pos: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= pos)
    }

    fn err(&self, pos: usize, message: impl Into<String>) -> Error {
        Error::invalid(self.path, format!("line {}", self.line(pos)), message)
    }

    /// Walks the document; false if it stopped at malformed XML, which the scan reports.
    fn run(&mut self) -> Result<bool> {
        let text = self.text;
        // As in the scan, so that both stop at the same markup; offsets are into `text`.
        let (mut reader, bom_len) = super::xml_scan::lenient_reader(text);
        // An open `<xacro:arg>` or `<xacro:property>` whose end tag must come next: (tag, line).
        let mut open: Option<(String, usize)> = None;
        loop {
            let at = bom_len + reader.buffer_position() as usize;
            let Ok(event) = reader.read_event() else {
                return Ok(false);
            };
            let end = bom_len + reader.buffer_position() as usize;
            if let Some((tag, line)) = &open {
                match &event {
                    Event::End(e) if e.name().0 == tag.as_bytes() => {
                        self.blank(at, end);
                        open = None;
                        continue;
                    }
                    Event::Text(t) if t.iter().all(u8::is_ascii_whitespace) => continue,
                    Event::Comment(_) => continue,
                    Event::Eof => return Ok(false),
                    _ => {
                        return Err(Error::invalid(
                            self.path,
                            format!("line {line}"),
                            format!(
                                "<{tag}> has content (a block property or argument), which is \
                                 not supported; {SUPPORTED}: expected <{tag} name=\"..\" \
                                 value=\"..\"/>, or else {}",
                                xacro_command(self.path)
                            ),
                        ));
                    }
                }
            }
            match event {
                Event::Start(e) => open = self.start_tag(&e, at, end, false)?,
                Event::Empty(e) => {
                    self.start_tag(&e, at, end, true)?;
                }
                Event::Text(t) => {
                    if let Some(pos) = offset_of(text, &t) {
                        self.substitute_in_place(pos, t.len())?;
                    }
                }
                Event::Eof => return Ok(true),
                _ => {}
            }
        }
    }

    fn blank(&mut self, start: usize, end: usize) {
        let kept = newlines_of(&self.text[start..end]);
        self.edits.push((start, end, kept));
    }

    /// Substitutes inside `text[pos..pos + len]` and records the edit if anything changed.
    fn substitute_in_place(&mut self, pos: usize, len: usize) -> Result<()> {
        let raw = &self.text[pos..pos + len];
        if !raw.contains('$') {
            return Ok(());
        }
        let done = self.substitute(raw, pos)?;
        if done != raw {
            self.edits.push((pos, pos + len, done));
        }
        Ok(())
    }

    /// A tag spanning `text[at..end]`; for a xacro element whose end tag must follow, its tag and
    /// line.
    fn start_tag(
        &mut self,
        e: &BytesStart,
        at: usize,
        end: usize,
        self_closing: bool,
    ) -> Result<Option<(String, usize)>> {
        let tag = String::from_utf8_lossy(e.name().0).into_owned();
        let mut attrs = Vec::new();
        for attr in e.attributes() {
            // A malformed attribute is the scan's to report, with its own message.
            let Ok(attr) = attr else {
                return Ok(None);
            };
            let name = String::from_utf8_lossy(attr.key.0).into_owned();
            // Borrowed from the input, which is what quick-xml gives for a `&str`; a copy (never
            // seen) is left alone and any `${` in it is reported by the scan as unexpanded.
            if let Some(pos) = offset_of(self.text, &attr.value) {
                attrs.push((name, pos, attr.value.len()));
            }
        }
        let Some(kind) = tag.strip_prefix("xacro:") else {
            for (_, pos, len) in attrs {
                self.substitute_in_place(pos, len)?;
            }
            return Ok(None);
        };
        let value_of = |n: &str| {
            attrs
                .iter()
                .find(|a| a.0 == n)
                .map(|&(_, pos, len)| (&self.text[pos..pos + len], pos))
        };
        let allowed: &[&str] = match kind {
            "arg" => &["name", "default"],
            "property" => &["name", "value", "default"],
            _ => {
                let what = match kind {
                    "macro" | "include" | "if" | "unless" | "call" | "element" | "attribute"
                    | "insert_block" => format!("<{tag}> is not supported"),
                    _ => format!("<{tag}> is not a xacro element qnav knows"),
                };
                return Err(self.err(
                    at,
                    format!(
                        "{what}: {SUPPORTED}; expected plain URDF for the rest: {}",
                        xacro_command(self.path)
                    ),
                ));
            }
        };
        if let Some((name, _, _)) = attrs.iter().find(|a| !allowed.contains(&a.0.as_str())) {
            return Err(self.err(
                at,
                format!(
                    "<{tag}> has the attribute `{name}`, which is not supported; expected only {}",
                    allowed.join(", ")
                ),
            ));
        }
        let Some((name, _)) = value_of("name") else {
            return Err(self.err(
                at,
                format!("<{tag}> has no `name` attribute; expected name=\"...\""),
            ));
        };
        let name = name.to_string();
        if kind == "arg" {
            let value = match (self.args.get(&name), value_of("default")) {
                (Some(given), _) => escaped(given),
                (None, Some((default, pos))) => self.substitute(default, pos)?,
                (None, None) => {
                    return Err(self.err(
                        at,
                        format!(
                            "<xacro:arg name=\"{name}\"> has no default and no value was given; \
                             expected a value for `{name}` in the xacro arguments"
                        ),
                    ));
                }
            };
            self.declared.insert(name, value);
        } else {
            let (raw, pos, only_default) = match (value_of("value"), value_of("default")) {
                (Some((v, pos)), _) => (v, pos, false),
                (None, Some((v, pos))) => (v, pos, true),
                (None, None) => {
                    return Err(self.err(
                        at,
                        format!(
                            "<xacro:property name=\"{name}\"> has no `value`; block properties \
                             are not supported: {SUPPORTED}; expected value=\"...\""
                        ),
                    ));
                }
            };
            // xacro's `default` sets a property only if nothing has set it before.
            if !(only_default && self.properties.contains_key(&name)) {
                let mut value = self.substitute(raw, pos)?;
                // As xacro reads a literal: a number is a number (`1.8e-2` is written `0.018`).
                if let Ok(v) = value.trim().parse::<f64>()
                    && v.is_finite()
                {
                    value = xacro_expr::format(v);
                }
                self.properties.insert(name, value);
            }
        }
        self.blank(at, end);
        Ok((!self_closing).then(|| (tag, self.line(at))))
    }

    /// `raw` (raw XML text starting at byte `pos` of the file) with every `${...}` and
    /// `$(arg NAME)` replaced. Other `$(...)` (`find`, `env`, ...) stay for the scan to report.
    fn substitute(&self, raw: &str, pos: usize) -> Result<String> {
        let mut out = String::with_capacity(raw.len());
        let mut i = 0;
        while let Some(d) = raw[i..].find('$') {
            let start = i + d;
            out.push_str(&raw[i..start]);
            let rest = &raw[start..];
            if let Some(body) = rest.strip_prefix("${") {
                let Some(close) = body.find('}') else {
                    let shown: String = rest.chars().take(24).collect();
                    return Err(self.err(
                        pos + start,
                        format!("`{shown}` has no closing `}}`; expected ${{...}}"),
                    ));
                };
                let expr = &body[..close];
                let value = self
                    .evaluate(expr)
                    .map_err(|m| self.err(pos + start, format!("`${{{expr}}}`: {m}")))?;
                self.budget(&out, &value, pos + start, || format!("`${{{expr}}}`"))?;
                out.push_str(&value);
                i = start + 2 + close + 1;
            } else if let Some(body) = rest.strip_prefix("$(") {
                let close = body.find(')');
                let words: Vec<&str> = close
                    .map_or(body, |c| &body[..c])
                    .split_whitespace()
                    .collect();
                match (words.as_slice(), close) {
                    (["arg", name], Some(close)) => {
                        let Some(value) = self.declared.get(*name) else {
                            return Err(self.err(
                                pos + start,
                                format!(
                                    "`$(arg {name})`: no <xacro:arg name=\"{name}\"> before it; \
                                     expected the argument declared first"
                                ),
                            ));
                        };
                        self.budget(&out, value, pos + start, || format!("`$(arg {name})`"))?;
                        out.push_str(value);
                        i = start + 2 + close + 1;
                    }
                    _ => {
                        out.push('$');
                        i = start + 1;
                    }
                }
            } else {
                out.push('$');
                i = start + 1;
            }
        }
        out.push_str(&raw[i..]);
        self.produced.set(self.produced.get() + out.len());
        Ok(out)
    }

    /// Fails if appending `value` to `out` would take the expansion past
    /// [`MAX_EXPANSION_BYTES`]; checked before the memory is taken.
    fn budget(
        &self,
        out: &str,
        value: &str,
        pos: usize,
        what: impl FnOnce() -> String,
    ) -> Result<()> {
        let total = self.produced.get() + out.len() + value.len();
        if total > MAX_EXPANSION_BYTES {
            return Err(self.err(
                pos,
                format!(
                    "{}: the expansion would grow past {} MiB (to {total} bytes), the most \
                     qnav expands; expected properties that expand to less (a property that \
                     repeats others, level upon level, doubles in size with each)",
                    what(),
                    MAX_EXPANSION_BYTES >> 20
                ),
            ));
        }
        Ok(())
    }

    /// A `${...}`'s value: a property's text as it is (`${namespace}` may be any string), or
    /// else the arithmetic's number.
    fn evaluate(&self, expr: &str) -> std::result::Result<Cow<'_, str>, String> {
        let name = expr.trim();
        let is_name = name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if is_name && let Some(v) = self.properties.get(name) {
            return Ok(Cow::Borrowed(v));
        }
        let lookup = |n: &str| self.properties.get(n).map(String::as_str);
        xacro_expr::eval(expr, &lookup).map(|v| Cow::Owned(xacro_expr::format(v)))
    }
}

#[cfg(test)]
#[path = "xacro_tests.rs"]
mod tests;
