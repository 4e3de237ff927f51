//! The URDF rules of the raw-XML scan: the root element, xacro leftovers, the attributes and
//! children urdf-rs needs, and numbers it would misread. `xml_scan` walks the document and calls
//! these on every start tag and every closed element.

use super::xml_scan::{Frame, Scan};
use crate::error::{Error, Result};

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

impl Scan<'_> {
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
    pub(super) fn element(
        &self,
        tag: &str,
        attrs: &[(&str, &str, usize)],
        lt: usize,
    ) -> Result<()> {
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
            // The expansion before this scan removes or rejects every xacro element; one left here
            // is in a file read without it.
            return Err(Error::invalid(
                self.path,
                format!("line {line}"),
                format!(
                    "<xacro:{macro_name}> is a xacro element left unexpanded; expected plain \
                     URDF: {}",
                    super::xacro::xacro_command(self.path)
                ),
            ));
        }
        let label = match tag {
            "link" | "joint" | "material" => attrs
                .iter()
                .find(|a| a.0 == "name")
                .map_or_else(|| tag.to_string(), |a| format!("{tag}[{}]", a.1)),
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
                            "unexpanded substitution `{sub}` (line {}): qnav expands only \
                             `$(arg NAME)` and `${{...}}` arithmetic; expected plain values: run \
                             xacro on the source .xacro file, or write the value in",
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
            ["link" | "material"] => &["name"],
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
    pub(super) fn close(&self, frame: &Frame) -> Result<()> {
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
