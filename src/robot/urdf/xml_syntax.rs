//! quick-xml's syntax errors, said the way the rest of the scan says things: with the line, the
//! tag and, where one is to blame, the attribute.

use super::xml_scan::Scan;
use crate::error::Error;
use quick_xml::errors::{Error as XmlError, SyntaxError};
use quick_xml::events::attributes::AttrError;

fn is_name_end(c: char) -> bool {
    c.is_ascii_whitespace() || c == '/' || c == '>' || c == '='
}

/// Whether an element or attribute name as quick-xml cut it is one. quick-xml ends names at spaces
/// only, so `<a/b>` would be element `a/b`, and `<box =size="1">` would have attribute `=size`.
pub(super) fn is_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(is_name_char)
}

pub(super) fn is_name_char(c: char) -> bool {
    !(is_name_end(c) || matches!(c, '"' | '\'' | '<'))
}

/// The name that starts at byte `start` of `s`.
fn name_at(s: &str, start: usize) -> &str {
    let rest = s.get(start..).unwrap_or("");
    rest.find(is_name_end).map_or(rest, |end| &rest[..end])
}

/// The attribute name that ends just before byte `end` of `tag` (spaces and one `=` between),
/// and where it starts.
fn name_before(tag: &str, end: usize) -> (&str, usize) {
    let head = tag.get(..end).unwrap_or(tag).trim_end();
    let head = head.strip_suffix('=').unwrap_or(head).trim_end();
    let start = head.rfind(|c| !is_name_char(c)).map_or(0, |i| i + 1);
    (&head[start..], start)
}

impl Scan<'_> {
    /// quick-xml's syntax errors, said the way the rest of this scan says things. `pos` is where
    /// quick-xml puts the error: the `<` of the markup it could not finish.
    pub(super) fn xml_error(&self, e: &XmlError, pos: usize) -> Error {
        let rest = self.text.get(pos..).unwrap_or("");
        let message = match e {
            XmlError::Syntax(SyntaxError::UnclosedComment) => {
                "comment `<!--` is never closed with `-->`".to_string()
            }
            XmlError::Syntax(SyntaxError::UnclosedPI | SyntaxError::UnclosedXmlDecl) => {
                "processing instruction `<?` is never closed with `?>`".to_string()
            }
            XmlError::Syntax(SyntaxError::UnclosedCData) => {
                "CDATA section is never closed with `]]>`".to_string()
            }
            XmlError::Syntax(SyntaxError::UnclosedDoctype) => {
                "declaration `<!` is never closed with `>`".to_string()
            }
            XmlError::Syntax(SyntaxError::InvalidBangMarkup) => {
                "`<!` starts no comment `<!--`, CDATA section `<![CDATA[` or `<!DOCTYPE`"
                    .to_string()
            }
            XmlError::Syntax(SyntaxError::UnclosedTag) if rest.starts_with("</") => {
                "end tag `</` is never closed with `>`".to_string()
            }
            XmlError::Syntax(SyntaxError::UnclosedTag) => match name_at(rest, 1) {
                "" => "`<` is not followed by an element name".to_string(),
                tag => format!("<{tag} is never closed with `>`"),
            },
            XmlError::Syntax(
                SyntaxError::UnclosedSingleQuotedAttributeValue
                | SyntaxError::UnclosedDoubleQuotedAttributeValue,
            ) => return self.unclosed_quote(pos),
            other => other.to_string(),
        };
        self.syntax(pos, message)
    }

    /// A tag at byte `pos` whose quotes run to the end of the file. quick-xml names only the tag;
    /// the quote to blame is the first one without an `=` before it, or else the first value
    /// that is never closed.
    fn unclosed_quote(&self, pos: usize) -> Error {
        let rest = self.text.get(pos..).unwrap_or("");
        let end_tag = rest.starts_with("</");
        let tag = name_at(rest, if end_tag { 2 } else { 1 });
        let mut i = 1;
        let mut prev = '<';
        while let Some(c) = rest.get(i..).and_then(|r| r.chars().next()) {
            match c {
                '>' => break,
                '"' | '\'' if prev == '=' && !end_tag => {
                    let Some(len) = rest.get(i + 1..).and_then(|r| r.find(c)) else {
                        return self.syntax(
                            pos + i,
                            format!(
                                "in <{tag}>: the value of `{}` is never closed",
                                name_before(rest, i).0
                            ),
                        );
                    };
                    i += len + 2;
                    prev = c;
                    continue;
                }
                '"' | '\'' if end_tag => {
                    let open = self.stack.last().map_or(tag, |f| f.tag.as_str());
                    return self.syntax(
                        pos + i,
                        format!("in </{tag}>: stray `{c}`; expected </{open}>"),
                    );
                }
                '"' | '\'' => {
                    return self.syntax(
                        pos + i,
                        format!(
                            "in <{tag}>: stray `{c}` with no `=` before it; expected attributes \
                             like name=\"value\""
                        ),
                    );
                }
                c if prev == '=' && !c.is_whitespace() => {
                    return self.syntax(
                        pos + i,
                        format!(
                            "in <{tag}>: the value of `{}` must be quoted",
                            name_before(rest, i).0
                        ),
                    );
                }
                c if !c.is_whitespace() => prev = c,
                _ => {}
            }
            i += c.len_utf8();
        }
        self.syntax(
            pos,
            format!("<{tag} holds a quoted value that is never closed"),
        )
    }

    /// Attribute errors; `tag_text` is the tag after its `<`, which starts at byte `tag_at`.
    pub(super) fn attr_error(
        &self,
        tag: &str,
        tag_text: &str,
        tag_at: usize,
        e: AttrError,
    ) -> Error {
        let (pos, message) = match e {
            AttrError::ExpectedEq(p) => (
                name_before(tag_text, p).1,
                format!("in <{tag}>: expected an attribute like name=\"value\""),
            ),
            AttrError::ExpectedValue(p) | AttrError::UnquotedValue(p) => {
                match name_before(tag_text, p) {
                    (name, _) if is_name(name) => (
                        p,
                        format!("in <{tag}>: the value of `{name}` must be quoted"),
                    ),
                    (_, start) => (
                        start,
                        format!("in <{tag}>: expected an attribute like name=\"value\""),
                    ),
                }
            }
            AttrError::ExpectedQuote(p, quote) => {
                let quote_at = tag_text.rfind(char::from(quote)).unwrap_or(p);
                (
                    quote_at,
                    format!(
                        "in <{tag}>: the value of `{}` is never closed",
                        name_before(tag_text, quote_at).0
                    ),
                )
            }
            AttrError::Duplicated(p, _) => (
                p,
                format!(
                    "in <{tag}>: attribute `{}` given twice",
                    name_at(tag_text, p)
                ),
            ),
        };
        self.syntax(tag_at + pos, message)
    }
}
