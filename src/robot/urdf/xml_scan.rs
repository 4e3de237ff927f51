//! The raw-XML checks urdf-rs 0.9 does not make, or makes without saying where.
//!
//! urdf-rs reads numbers leniently (`"1 2 x 3"` becomes `[1, 2, 3]`, `nan` and `inf` pass), its
//! XML errors have no line numbers ("Elements not properly nested"), it reports a missing
//! attribute as "missing field `velocity`" without the element, and it ignores xacro elements, so
//! a xacro construct the expansion before this scan missed would load as a robot with parts
//! missing. This scan, in one pass over
//! the text with comments skipped, turns each of those into a message with the item and the line.
//!
//! The tokens come from quick-xml, the copy urdf-rs itself builds on. This module adds what a
//! tokenizer does not know: lines instead of byte offsets, URDF item names (`joint[j].axis`) for
//! locations, messages for quick-xml's errors that point at the culprit (`xml_syntax`), and the
//! URDF rules themselves (`xml_rules`). Open elements live on an explicit
//! stack, so the walk never recurses, and nesting deeper than [`MAX_DEPTH`] is an error: urdf-rs
//! reads with serde, which recurses once per level, so a deep document must stop here, before
//! urdf-rs ever sees it.

use super::xml_syntax::{is_name, is_name_char};
use crate::error::{Error, Result};
use quick_xml::Reader;
use quick_xml::errors::{Error as XmlError, IllFormedError};
use quick_xml::events::{BytesEnd, BytesStart, Event};
use std::borrow::Cow;
use std::path::Path;

/// A quick-xml reader over `text` that leaves judgement to qnav, and the length of the
/// byte-order mark it skipped. quick-xml drops a leading mark without counting it in its offsets;
/// adding the length back keeps every offset an offset into `text`. Stray and mismatched end tags
/// are reported by the scan, with the line of the open element, which quick-xml's own check does
/// not give; a lone `&` in text is urdf-rs's to judge: the scan checks markup only.
pub(super) fn lenient_reader(text: &str) -> (Reader<&[u8]>, usize) {
    let bom_len = if text.starts_with('\u{feff}') {
        '\u{feff}'.len_utf8()
    } else {
        0
    };
    let mut reader = Reader::from_str(&text[bom_len..]);
    let config = reader.config_mut();
    config.check_end_names = false;
    config.allow_unmatched_ends = true;
    config.allow_dangling_amp = true;
    (reader, bom_len)
}

/// How deeply elements may nest, the root `<robot>` counting as 1. A URDF needs 5
/// (`robot/link/collision/geometry/box`) and vendor blocks such as `<gazebo>` plugins a few more,
/// so 256 never stops a real robot, while it keeps urdf-rs's recursive reading, which gets the
/// document next, far from the end of a thread's stack.
pub(super) const MAX_DEPTH: usize = 256;

/// An open element.
pub(super) struct Frame {
    pub(super) tag: String,
    /// `tag[name]` or `tag[index]`, for locations.
    pub(super) label: String,
    pub(super) line: usize,
    pub(super) children: Vec<String>,
}

pub(super) struct Scan<'a> {
    pub(super) text: &'a str,
    pub(super) path: &'a Path,
    line_starts: Vec<usize>,
    pub(super) stack: Vec<Frame>,
    /// Per open element, how many `visual` / `collision` children it has had so far.
    counts: Vec<(usize, usize)>,
    pub(super) root_seen: bool,
}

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

/// Document bytes as text. The input is a `&str` and quick-xml cuts it only at ASCII bytes, so
/// nothing is ever replaced and nothing copied.
fn text_of(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// [`text_of`] for bytes that may be borrowed or owned.
fn cow_text(bytes: Cow<'_, [u8]>) -> Cow<'_, str> {
    match bytes {
        Cow::Borrowed(b) => text_of(b),
        Cow::Owned(b) => Cow::Owned(String::from_utf8_lossy(&b).into_owned()),
    }
}

/// Where `part` starts inside `whole`. quick-xml's attributes carry no positions, but their bytes
/// are slices of the tag's, so the distance between the two addresses is the attribute's place in
/// the tag; 0 (the tag's start, still the right line in most files) should `part` be a copy.
fn offset_in(whole: &[u8], part: &[u8]) -> usize {
    (part.as_ptr() as usize)
        .checked_sub(whole.as_ptr() as usize)
        .filter(|&d| d <= whole.len())
        .unwrap_or(0)
}

impl<'a> Scan<'a> {
    pub(super) fn line(&self, pos: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= pos)
    }

    pub(super) fn syntax(&self, pos: usize, message: impl Into<String>) -> Error {
        Error::invalid(
            self.path,
            format!("line {}", self.line(pos)),
            format!("malformed XML: {}", message.into()),
        )
    }

    fn run(&mut self) -> Result<()> {
        let (mut reader, bom_len) = lenient_reader(self.text);
        loop {
            let at = bom_len + reader.buffer_position() as usize;
            let event = match reader.read_event() {
                Ok(event) => event,
                // An empty `<!DOCTYPE>` is urdf-rs's to judge too (this scan checks URDF, not
                // DTDs), and quick-xml can go on after it.
                Err(XmlError::IllFormed(IllFormedError::MissingDoctypeName)) => continue,
                Err(e) => {
                    return Err(self.xml_error(&e, bom_len + reader.error_position() as usize));
                }
            };
            match event {
                Event::Start(e) => self.start_tag(&e, at, false)?,
                Event::Empty(e) => self.start_tag(&e, at, true)?,
                Event::End(e) => self.end_tag(&e, at)?,
                Event::Text(t) => self.check_text(&text_of(&t), at)?,
                Event::GeneralRef(_) => self.check_text("&", at)?,
                Event::Comment(_)
                | Event::CData(_)
                | Event::Decl(_)
                | Event::PI(_)
                | Event::DocType(_) => {}
                Event::Eof => break,
            }
        }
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

    /// Text between tags, starting at byte `at`: only whitespace is allowed outside the root
    /// element.
    fn check_text(&self, text: &str, at: usize) -> Result<()> {
        if self.stack.is_empty() {
            let t = text.trim_start_matches('\u{feff}');
            if let Some(p) = t.find(|c: char| !c.is_whitespace()) {
                let pos = at + (text.len() - t.len()) + p;
                let what = if self.root_seen {
                    "text after the </robot> element"
                } else {
                    "text before the first element"
                };
                return Err(self.syntax(pos, format!("{what}; expected only the <robot> element")));
            }
        }
        Ok(())
    }

    fn end_tag(&mut self, e: &BytesEnd, at: usize) -> Result<()> {
        let name = text_of(e.name().0);
        let name = name.trim();
        let Some(open) = self.stack.pop() else {
            return Err(self.syntax(at, format!("</{name}> closes no open element")));
        };
        self.counts.pop();
        if open.tag != name {
            return Err(self.syntax(
                at,
                format!(
                    "</{name}> closes <{}> opened on line {}; expected </{}>",
                    open.tag, open.line, open.tag
                ),
            ));
        }
        self.close(&open)
    }

    /// A start tag (or an empty-element tag) whose `<` is at byte `at`.
    fn start_tag(&mut self, e: &BytesStart, at: usize, self_closing: bool) -> Result<()> {
        let raw: &[u8] = e;
        let tag = text_of(e.name().0);
        if !is_name(&tag) {
            let end = tag.find(|c| !is_name_char(c)).unwrap_or(0);
            if end == 0 {
                return Err(self.syntax(at, "`<` is not followed by an element name"));
            }
            return Err(self.syntax(
                at + 1 + end,
                format!(
                    "in <{}>: expected an attribute like name=\"value\"",
                    &tag[..end]
                ),
            ));
        }
        let depth = self.stack.len() + 1;
        if depth > MAX_DEPTH {
            return Err(Error::invalid(
                self.path,
                format!("line {}", self.line(at)),
                format!(
                    "<{tag}> is nested {depth} elements deep, beyond the nesting limit of \
                     {MAX_DEPTH}; expected a URDF, whose elements nest a few levels deep"
                ),
            ));
        }
        let mut owned = Vec::new();
        for attr in e.attributes() {
            let attr = attr.map_err(|err| self.attr_error(&tag, &text_of(raw), at + 1, err))?;
            let key = attr.key.0;
            let key_at = at + 1 + offset_in(raw, key);
            if !is_name(&text_of(key)) {
                return Err(self.syntax(
                    key_at,
                    format!("in <{tag}>: expected an attribute like name=\"value\""),
                ));
            }
            owned.push((text_of(key), cow_text(attr.value), key_at));
        }
        let attrs: Vec<(&str, &str, usize)> = owned
            .iter()
            .map(|(name, value, pos)| (name.as_ref(), value.as_ref(), *pos))
            .collect();
        self.element(&tag, &attrs, at)?;
        if self.stack.is_empty() {
            self.root_seen = true;
        }
        let attr = |n: &str| attrs.iter().find(|a| a.0 == n).map(|a| a.1);
        let label = match tag.as_ref() {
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
            tag: tag.into_owned(),
            label,
            line: self.line(at),
            children: Vec::new(),
        };
        if self_closing {
            self.close(&frame)?;
        } else {
            self.stack.push(frame);
            self.counts.push((0, 0));
        }
        Ok(())
    }
}
