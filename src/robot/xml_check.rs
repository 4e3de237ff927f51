//! The raw-XML checks urdf-rs 0.9 does not make, or makes without saying where.
//!
//! urdf-rs reads numbers leniently (`"1 2 x 3"` becomes `[1, 2, 3]`, `nan` and `inf` pass), its
//! XML errors have no line numbers ("Elements not properly nested"), it reports a missing
//! attribute as "missing field `velocity`" without the element, and it ignores xacro elements, so
//! an unexpanded xacro file would load as a robot with parts missing. This scan, in one pass over
//! the text with comments skipped, turns each of those into a message with the item and the line.

use crate::error::{Error, Result};
use std::path::Path;

/// An open element.
struct Frame {
    tag: String,
    /// `tag[name]` or `tag[index]`, for locations.
    label: String,
    line: usize,
    children: Vec<String>,
}

struct Scan<'a> {
    text: &'a str,
    path: &'a Path,
    line_starts: Vec<usize>,
    stack: Vec<Frame>,
    /// Per open element, how many `visual` / `collision` children it has had so far.
    counts: Vec<(usize, usize)>,
    root_seen: bool,
}

const SHAPES: [&str; 5] = ["box", "cylinder", "sphere", "capsule", "mesh"];
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Runs all checks; see the module docs.
pub(super) fn check(text: &str, path: &Path) -> Result<()> {
    let mut line_starts = vec![0];
    line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    let mut scan = Scan {
        text,
        path,
        line_starts,
        stack: Vec::new(),
        counts: Vec::new(),
        root_seen: false,
    };
    scan.run()
}

fn is_name_end(b: u8) -> bool {
    b.is_ascii_whitespace() || b == b'/' || b == b'>' || b == b'='
}

impl<'a> Scan<'a> {
    fn line(&self, pos: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= pos)
    }

    fn syntax(&self, pos: usize, message: impl Into<String>) -> Error {
        Error::invalid(
            self.path,
            format!("line {}", self.line(pos)),
            format!("malformed XML: {}", message.into()),
        )
    }

    fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| "robot.urdf.xacro".to_string())
    }

    fn skip_to(&self, from: usize, end: &str, what: &str) -> Result<usize> {
        self.text[from..]
            .find(end)
            .map(|i| from + i + end.len())
            .ok_or_else(|| self.syntax(from, format!("{what} is never closed with `{end}`")))
    }

    fn run(&mut self) -> Result<()> {
        let text = self.text;
        let mut i = 0;
        while let Some(off) = text[i..].find('<') {
            let lt = i + off;
            self.check_text(i, lt)?;
            let rest = &text[lt..];
            i = if rest.starts_with("<!--") {
                self.skip_to(lt + 4, "-->", "comment `<!--`")?
            } else if rest.starts_with("<?") {
                self.skip_to(lt + 2, "?>", "processing instruction `<?`")?
            } else if rest.starts_with("<![CDATA[") {
                self.skip_to(lt + 9, "]]>", "CDATA section")?
            } else if rest.starts_with("<!") {
                self.skip_to(lt + 2, ">", "declaration `<!`")?
            } else if rest.starts_with("</") {
                self.end_tag(lt)?
            } else {
                self.start_tag(lt)?
            };
        }
        self.check_text(i, text.len())?;
        if let Some(open) = self.stack.last() {
            return Err(Error::invalid(
                self.path,
                format!("line {}", open.line),
                format!(
                    "malformed XML: <{}> is never closed; expected </{}> before the end of \
                     the file",
                    open.tag, open.tag
                ),
            ));
        }
        if !self.root_seen {
            return Err(Error::invalid(
                self.path,
                "-",
                "no XML element found; expected a URDF <robot> element",
            ));
        }
        Ok(())
    }

    /// Text between tags: only whitespace is allowed outside the root element.
    fn check_text(&self, from: usize, to: usize) -> Result<()> {
        if self.stack.is_empty() {
            let t = self.text[from..to].trim_start_matches('\u{feff}');
            if let Some(p) = t.find(|c: char| !c.is_whitespace()) {
                let at = from + (self.text[from..to].len() - t.len()) + p;
                let what = if self.root_seen {
                    "text after the </robot> element"
                } else {
                    "text before the first element"
                };
                return Err(self.syntax(at, format!("{what}; expected only the <robot> element")));
            }
        }
        Ok(())
    }

    fn end_tag(&mut self, lt: usize) -> Result<usize> {
        let gt = self.skip_to(lt, ">", "end tag `</`")?;
        let name = self.text[lt + 2..gt - 1].trim();
        let Some(open) = self.stack.pop() else {
            return Err(self.syntax(lt, format!("</{name}> closes no open element")));
        };
        self.counts.pop();
        if open.tag != name {
            return Err(self.syntax(
                lt,
                format!(
                    "</{name}> closes <{}> opened on line {}; expected </{}>",
                    open.tag, open.line, open.tag
                ),
            ));
        }
        self.close(&open)?;
        Ok(gt)
    }

    fn start_tag(&mut self, lt: usize) -> Result<usize> {
        let bytes = self.text.as_bytes();
        let mut j = lt + 1;
        while j < bytes.len() && !is_name_end(bytes[j]) {
            j += 1;
        }
        let tag = &self.text[lt + 1..j];
        if tag.is_empty() {
            return Err(self.syntax(lt, "`<` is not followed by an element name"));
        }
        let mut attrs: Vec<(&str, &str, usize)> = Vec::new();
        let self_closing;
        loop {
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            match bytes.get(j) {
                None => return Err(self.syntax(lt, format!("<{tag} is never closed with `>`"))),
                Some(b'>') => {
                    self_closing = false;
                    j += 1;
                    break;
                }
                Some(b'/') if bytes.get(j + 1) == Some(&b'>') => {
                    self_closing = true;
                    j += 2;
                    break;
                }
                Some(_) => {}
            }
            let name_start = j;
            while j < bytes.len() && !is_name_end(bytes[j]) {
                j += 1;
            }
            let name = &self.text[name_start..j];
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            if name.is_empty() || bytes.get(j) != Some(&b'=') {
                return Err(self.syntax(
                    name_start,
                    format!("in <{tag}>: expected an attribute like name=\"value\""),
                ));
            }
            j += 1;
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            let quote = match bytes.get(j) {
                Some(&q) if q == b'"' || q == b'\'' => q,
                _ => {
                    return Err(self.syntax(
                        j,
                        format!("in <{tag}>: the value of `{name}` must be quoted"),
                    ));
                }
            };
            let value_start = j + 1;
            let Some(len) = bytes[value_start..].iter().position(|&b| b == quote) else {
                return Err(self.syntax(
                    j,
                    format!("in <{tag}>: the value of `{name}` is never closed"),
                ));
            };
            if attrs.iter().any(|(n, _, _)| *n == name) {
                return Err(self.syntax(
                    name_start,
                    format!("in <{tag}>: attribute `{name}` given twice"),
                ));
            }
            attrs.push((name, &self.text[value_start..value_start + len], name_start));
            j = value_start + len + 1;
        }
        self.element(tag, &attrs, lt)?;
        if self.stack.is_empty() {
            self.root_seen = true;
        }
        let attr = |n: &str| attrs.iter().find(|a| a.0 == n).map(|a| a.1);
        let label = match tag {
            "link" | "joint" | "material" => match attr("name") {
                Some(n) => format!("{tag}[{n}]"),
                None => tag.to_string(),
            },
            "visual" | "collision" => {
                let k = match self.counts.last_mut() {
                    Some(c) if tag == "visual" => {
                        c.0 += 1;
                        c.0 - 1
                    }
                    Some(c) => {
                        c.1 += 1;
                        c.1 - 1
                    }
                    None => 0,
                };
                format!("{tag}[{k}]")
            }
            _ => tag.to_string(),
        };
        if let Some(parent) = self.stack.last_mut() {
            parent.children.push(tag.to_string());
        }
        let frame = Frame {
            tag: tag.to_string(),
            label,
            line: self.line(lt),
            children: Vec::new(),
        };
        if self_closing {
            self.close(&frame)?;
        } else {
            self.stack.push(frame);
            self.counts.push((0, 0));
        }
        Ok(j)
    }

    /// The element's tags from below `<robot>` down to it, if it is inside the root.
    fn chain<'s>(&'s self, tag: &'s str) -> Option<Vec<&'s str>> {
        let first = self.stack.first()?;
        if first.tag != "robot" {
            return None;
        }
        Some(
            self.stack[1..]
                .iter()
                .map(|f| f.tag.as_str())
                .chain(std::iter::once(tag))
                .collect(),
        )
    }

    fn location(&self, label: &str) -> String {
        let mut parts: Vec<&str> = self
            .stack
            .iter()
            .skip(1)
            .map(|f| f.label.as_str())
            .collect();
        parts.push(label);
        parts.join(".")
    }

    /// Checks on a start tag: root, xacro, substitutions, required attributes, numbers.
    fn element(&self, tag: &str, attrs: &[(&str, &str, usize)], lt: usize) -> Result<()> {
        let line = self.line(lt);
        if self.stack.is_empty() {
            if self.root_seen {
                return Err(self.syntax(
                    lt,
                    format!("a second root element <{tag}>; expected a single <robot>"),
                ));
            }
            if tag != "robot" {
                let hint = if tag == "sdf" {
                    " (this looks like an SDF file, which is not URDF)"
                } else {
                    ""
                };
                return Err(Error::invalid(
                    self.path,
                    format!("line {line}"),
                    format!("the root element is <{tag}>{hint}; expected <robot>"),
                ));
            }
            if !attrs.iter().any(|a| a.0 == "name") {
                return Err(Error::invalid(
                    self.path,
                    format!("line {line}"),
                    "<robot> has no `name` attribute; expected <robot name=\"...\">",
                ));
            }
        }
        if let Some(macro_name) = tag.strip_prefix("xacro:") {
            let name = self.file_name();
            let out = name
                .strip_suffix(".xacro")
                .map(str::to_string)
                .unwrap_or_else(|| format!("{}.urdf", name.trim_end_matches(".urdf")));
            let out = if out == name {
                format!("{out}.urdf")
            } else {
                out
            };
            return Err(Error::invalid(
                self.path,
                format!("line {line}"),
                format!(
                    "<xacro:{macro_name}> is a xacro element: xacro files are not supported; \
                     expected plain URDF: run `xacro {name} > {out}` first and load {out}"
                ),
            ));
        }
        let label = match tag {
            "link" | "joint" | "material" => attrs
                .iter()
                .find(|a| a.0 == "name")
                .map(|a| format!("{tag}[{}]", a.1))
                .unwrap_or_else(|| tag.to_string()),
            _ => tag.to_string(),
        };
        for &(name, value, pos) in attrs {
            for open in ["$(", "${"] {
                if let Some(p) = value.find(open) {
                    let sub = &value[p..];
                    let sub = sub.find(['}', ')']).map_or(sub, |e| &sub[..=e]);
                    return Err(Error::invalid(
                        self.path,
                        format!("{}.{name}", self.location(&label)),
                        format!(
                            "unexpanded substitution `{sub}` (line {}): the file has not been \
                             through xacro; expected plain values: run xacro on the source \
                             .xacro file, or write the value in",
                            self.line(pos)
                        ),
                    ));
                }
            }
        }
        let Some(chain) = self.chain(tag) else {
            return Ok(());
        };
        let required: &[&str] = match chain.as_slice() {
            ["link"] | ["material"] => &["name"],
            ["joint"] => &["name", "type"],
            ["joint", "parent" | "child"] => &["link"],
            ["joint", "axis"] => &["xyz"],
            ["joint", "limit"] => &["velocity"],
            ["link", "inertial", "mass"] => &["value"],
            ["link", "inertial", "inertia"] => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
            ["link", "visual" | "collision", "geometry", shape] => match *shape {
                "box" => &["size"],
                "cylinder" | "capsule" => &["radius", "length"],
                "sphere" => &["radius"],
                "mesh" => &["filename"],
                _ => &[],
            },
            ["link", "visual", "material"] => &["name"],
            [.., "material", "color"] => &["rgba"],
            _ => &[],
        };
        for r in required {
            if !attrs.iter().any(|a| a.0 == *r) {
                let why = if chain.as_slice() == ["joint", "axis"] {
                    " (urdf-rs 0.9 cannot read an <axis> without it; the URDF default is \
                     xyz=\"1 0 0\")"
                } else {
                    ""
                };
                return Err(Error::invalid(
                    self.path,
                    self.location(&label),
                    format!(
                        "<{tag}> has no `{r}` attribute (line {line}){why}; expected {r}=\"...\""
                    ),
                ));
            }
        }
        if let ["joint"] = chain.as_slice()
            && let Some(&(_, t, _)) = attrs.iter().find(|a| a.0 == "type")
            && !JOINT_TYPES.contains(&t)
        {
            return Err(Error::invalid(
                self.path,
                format!("{}.type", self.location(&label)),
                format!(
                    "joint type \"{t}\" (line {line}); expected one of {}",
                    JOINT_TYPES.join(", ")
                ),
            ));
        }
        let numeric = matches!(
            chain.as_slice(),
            ["joint", "origin" | "axis" | "limit"]
                | ["link", "visual" | "collision" | "inertial", "origin"]
                | ["link", "visual" | "collision", "geometry", _]
                | ["link", "inertial", "mass" | "inertia"]
                | [.., "material", "color"]
        );
        if numeric {
            for &(name, value, pos) in attrs {
                let count = match name {
                    "xyz" | "rpy" | "size" | "scale" => 3,
                    "rgba" => 4,
                    "radius" | "length" | "value" | "lower" | "upper" | "effort" | "velocity"
                    | "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz" => 1,
                    _ => continue,
                };
                self.numbers(&label, name, value, count, pos)?;
            }
        }
        Ok(())
    }

    fn numbers(
        &self,
        label: &str,
        name: &str,
        value: &str,
        count: usize,
        pos: usize,
    ) -> Result<()> {
        let tokens: Vec<&str> = value.split_whitespace().collect();
        let bad = tokens
            .iter()
            .find(|t| !t.parse::<f64>().is_ok_and(f64::is_finite));
        let problem = match bad {
            Some(t) => Some(format!("`{t}` is not a finite number")),
            None if tokens.len() != count => Some(format!("found {} numbers", tokens.len())),
            None => None,
        };
        match problem {
            None => Ok(()),
            Some(p) => Err(Error::invalid(
                self.path,
                format!("{}.{name}", self.location(label)),
                format!(
                    "\"{value}\" (line {}): {p}; expected {count} finite number{} separated \
                     by spaces",
                    self.line(pos),
                    if count == 1 { "" } else { "s" }
                ),
            )),
        }
    }

    /// Checks on a closed element: the children urdf-rs requires, with the element named.
    fn close(&self, frame: &Frame) -> Result<()> {
        let Some(chain) = self.chain(&frame.tag) else {
            return Ok(());
        };
        // The frame is already off the stack (popped, or never pushed if self-closing), so
        // `chain` and the location end with it.
        let chain = chain.as_slice();
        let has = |t: &str| frame.children.iter().any(|c| c == t);
        let location = || self.location(&frame.label);
        let need: &[&str] = match chain {
            ["joint"] => &["parent", "child"],
            ["link", "visual" | "collision"] => &["geometry"],
            ["link", "inertial"] => &["mass", "inertia"],
            _ => &[],
        };
        for n in need {
            if !has(n) {
                return Err(Error::invalid(
                    self.path,
                    location(),
                    format!(
                        "<{}> (line {}) has no <{n}>; expected a <{n}> element in it",
                        frame.tag, frame.line
                    ),
                ));
            }
        }
        if let ["link", "visual" | "collision", "geometry"] = chain {
            let shapes = frame
                .children
                .iter()
                .filter(|c| SHAPES.contains(&c.as_str()))
                .count();
            if shapes != 1 || frame.children.len() != 1 {
                return Err(Error::invalid(
                    self.path,
                    location(),
                    format!(
                        "<geometry> (line {}) holds <{}>; expected exactly one of <box>, \
                         <cylinder>, <sphere>, <capsule>, <mesh> (urdf-rs 0.9 reads nothing \
                         else there)",
                        frame.line,
                        if frame.children.is_empty() {
                            "nothing".to_string()
                        } else {
                            frame.children.join("> <")
                        }
                    ),
                ));
            }
        }
        Ok(())
    }
}
