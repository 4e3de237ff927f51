//! Repairs an MCAP file that was cut short (a run killed with SIGKILL, a full disk, a copy that
//! stopped) or damaged (a flipped bit, a bad sector): such a file has no summary or footer, or
//! records that cannot be read, so indexed readers see nothing in it and streaming readers stop
//! at the damage. [`repair`] reads it front to back, record by record, keeps every intact record
//! of the data section (schemas, channels, the messages of every intact chunk, attachments,
//! metadata) and writes them, in order and with their ids, into a new file with qnav's writer
//! settings, which gains a summary, indexes and a footer.
//!
//! A damaged stretch (a chunk whose CRC does not match, a record whose length or fields are
//! wrong) is skipped up to the next intact chunk, and reported with its byte range and what was
//! found there; the chunks after it are kept. What follows the last intact record, the torn
//! tail, is dropped and counted. Channels whose declaration was in a damaged chunk are taken
//! from the summary section, if the file has an intact one; messages on channels declared
//! nowhere intact are dropped and counted.
//!
//! The top level of an MCAP file is a sequence of `opcode (1 byte), length (8 bytes), body`
//! records after the magic; this module walks that framing itself (input.rs), checks every
//! record's field lengths before the mcap crate parses it (layout.rs), and decompresses and
//! checks chunks itself (chunk.rs), so that no damaged length makes anything allocate more than
//! the file holds or the stated bounds. A chunk is kept whole or not at all. Each chunk of the
//! input closes a chunk of the output, so a complete qnav recording repairs to the same bytes.

mod chunk;
mod input;
mod layout;
mod summary;

pub use chunk::MAX_CHUNK_BYTES;
pub use input::MAX_RECORD_BYTES;

use super::mcap_file::write_options;
use crate::error::{Error, Result};
use input::{Framed, Input, Raw};
use mcap::records::{Record, op};
use std::collections::{BTreeSet, VecDeque};
use std::io::{self, Seek, Write};
use std::path::Path;

/// What [`repair`] kept and dropped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RepairReport {
    /// Size of the input, bytes.
    pub input_bytes: u64,
    /// Messages kept (all of the input's intact records).
    pub messages: u64,
    /// Channels kept.
    pub channels: usize,
    /// Schemas kept.
    pub schemas: usize,
    /// Intact chunks read.
    pub chunks: usize,
    /// Attachments kept.
    pub attachments: usize,
    /// Metadata records kept.
    pub metadata: usize,
    /// The earliest and the latest log time of the kept messages, nanoseconds.
    pub log_time_ns: Option<(u64, u64)>,
    /// Whether the input's data section ends with its data end record: nothing was cut from it
    /// (its summary or footer may be).
    pub data_complete: bool,
    /// Whether the input ended with a footer and the end magic.
    pub complete: bool,
    /// Bytes of the input before its torn tail (all of it if there is none).
    pub kept_bytes: u64,
    /// Bytes of the torn tail, dropped (0 if there is none).
    pub dropped_bytes: u64,
    /// What the torn tail begins with, like "a chunk that was never finished"; `None` if there
    /// is none.
    pub dropped: Option<String>,
    /// The damaged stretches that were skipped, in file order; the intact records after each
    /// were kept.
    pub damaged: Vec<Damage>,
    /// Channels declared from the summary section, because their own declaration was in a
    /// damaged stretch.
    pub channels_from_summary: usize,
    /// Messages dropped from intact chunks because their channel was declared nowhere intact.
    pub undeclared_messages: u64,
    /// Records of intact chunks the output could not take (a channel on a schema declared
    /// nowhere intact, two different schemas with one id), each with where it is and why.
    pub refused: Vec<String>,
}

/// A stretch of the input that could not be read and was skipped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    /// Where it begins: the first record that could not be read.
    pub start: u64,
    /// Where the next intact record begins.
    pub end: u64,
    /// What was found at `start`, like "a chunk whose content does not match its CRC".
    pub what: String,
}

/// Reads the MCAP file `input`, complete, cut short or damaged, and writes every intact message
/// of it (with its schemas and channels, attachments and metadata) into a complete MCAP file at
/// `output`, through [`crate::error::write_atomic_with`]: a regular file is written beside and
/// renamed over `output`, so a failure leaves nothing, and a link, a device or a pipe keeps what
/// it is. `output` must not be `input`; `input` must be a regular file.
pub fn repair(input: &Path, output: &Path) -> Result<RepairReport> {
    if same_file(input, output) {
        return Err(Error::config(
            "repair.output",
            format!(
                "{} is the input file; write the repaired recording to another path",
                output.display()
            ),
        ));
    }
    crate::error::claim_stdout_for(output);
    let mut src = Input::open(input)?;
    let declarations = summary::declarations(&mut src)?;
    let first = src.record(mcap::MAGIC.len() as u64)?;
    let profile = match &first {
        Framed::Record(raw) if raw.opcode == op::HEADER => {
            match (
                layout::check(op::HEADER, &raw.body),
                mcap::parse_record(op::HEADER, &raw.body),
            ) {
                (Ok(()), Ok(Record::Header(h))) => h.profile,
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    crate::error::write_atomic_with(output, |out| {
        let copy = Copy {
            input,
            output,
            declarations,
            schemas: BTreeSet::new(),
            channels: BTreeSet::new(),
            report: RepairReport {
                input_bytes: src.len(),
                messages: 0,
                channels: 0,
                schemas: 0,
                chunks: 0,
                attachments: 0,
                metadata: 0,
                log_time_ns: None,
                data_complete: false,
                complete: false,
                kept_bytes: src.len(),
                dropped_bytes: 0,
                dropped: None,
                damaged: Vec::new(),
                channels_from_summary: 0,
                undeclared_messages: 0,
                refused: Vec::new(),
            },
        };
        let options = write_options().profile(profile);
        if out.seekable() {
            let writer = options.create(out).map_err(|e| write_error(output, e))?;
            copy.run(&mut src, writer)
        } else {
            // A pipe: the writer keeps each chunk in memory until it is complete.
            let writer = options
                .disable_seeking(true)
                .create(mcap::write::NoSeek::new(out))
                .map_err(|e| write_error(output, e))?;
            copy.run(&mut src, writer)
        }
    })
}

/// Whether `a` and `b` name the same file (through links, `./` and the like too).
fn same_file(a: &Path, b: &Path) -> bool {
    if a == b {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return ma.dev() == mb.dev() && ma.ino() == mb.ino();
        }
    }
    let canon = |p: &Path| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(dir).ok()?.join(p.file_name()?))
    };
    matches!((canon(a), canon(b)), (Some(x), Some(y)) if x == y)
}

/// An mcap error while writing the repaired file, as an error on it.
fn write_error(output: &Path, e: mcap::McapError) -> Error {
    let source = match e {
        mcap::McapError::Io(e) if e.kind() == io::ErrorKind::StorageFull => io::Error::new(
            e.kind(),
            format!("the disk is full; the repaired file could not be written ({e})"),
        ),
        mcap::McapError::Io(e) => {
            io::Error::new(e.kind(), format!("writing the repaired file failed: {e}"))
        }
        other => io::Error::other(format!("writing the repaired file failed: {other}")),
    };
    Error::io(output, source)
}

/// A record's kind, for messages.
fn record_name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "the header".into(),
        op::FOOTER => "the footer".into(),
        op::SCHEMA => "a schema".into(),
        op::CHANNEL => "a channel".into(),
        op::MESSAGE => "a message".into(),
        op::CHUNK => "a chunk".into(),
        op::MESSAGE_INDEX => "a message index".into(),
        op::CHUNK_INDEX => "a chunk index".into(),
        op::ATTACHMENT => "an attachment".into(),
        op::ATTACHMENT_INDEX => "an attachment index".into(),
        op::STATISTICS => "the statistics".into(),
        op::METADATA => "a metadata record".into(),
        op::METADATA_INDEX => "a metadata index".into(),
        op::SUMMARY_OFFSET => "a summary offset".into(),
        op::DATA_END => "the data end record".into(),
        other => format!("a record with opcode {other:#04x}"),
    }
}

/// Copies the intact records of the input into the writer, counting them.
struct Copy<'p> {
    input: &'p Path,
    output: &'p Path,
    /// The summary section's schemas and channels, for those declared in damaged stretches.
    declarations: summary::Declarations,
    /// Ids of the schemas and channels written so far.
    schemas: BTreeSet<u16>,
    channels: BTreeSet<u16>,
    report: RepairReport,
}

/// How the walk through the input ended.
enum End {
    /// A footer followed by the end magic, at the end of the file.
    Complete,
    /// The file stops at a record boundary.
    Clean,
    /// The torn tail: from this byte on nothing was kept, for this reason.
    Torn(u64, String),
}

/// The most records that wait for later ones to confirm their lengths: between two chunks
/// there are a few message indexes; a file without chunks has its messages at the top level,
/// and the 1024th after one confirms it.
const MAX_PENDING: usize = 1024;
/// The most bytes such records may hold while they wait.
const MAX_PENDING_BYTES: u64 = 64 << 20;

/// A top-level record of the data section, checked.
enum Checked {
    /// A chunk whose content (here, uncompressed) checks out against its sizes and CRC.
    Chunk(Vec<u8>),
    /// The data end record: the summary section follows.
    DataEnd,
    /// The footer.
    Footer,
    /// Any other record whose fields parse. Unlike the three above, such a record does not
    /// vouch for its own length: it is taken once the record after it begins where it ends.
    Other,
}

impl Copy<'_> {
    /// Walks the input from its header to its end, copying what is intact, and finishes the
    /// output.
    fn run<W: Write + Seek>(
        mut self,
        src: &mut Input,
        mut writer: mcap::Writer<W>,
    ) -> Result<RepairReport> {
        let mut pos = mcap::MAGIC.len() as u64;
        let mut data_ended = false;
        // The records since the last one that vouches for its own length (a chunk), which wait
        // for more to confirm theirs.
        let mut pending: VecDeque<Raw> = VecDeque::new();
        let mut pending_bytes = 0u64;
        let end = loop {
            let bad = match src.record(pos)? {
                Framed::End => {
                    self.flush(&mut writer, pending.drain(..))?;
                    break End::Clean;
                }
                Framed::Bad(what) => what,
                // The summary section repeats what the data section holds; the writer makes
                // its own. Only its footer matters.
                Framed::Record(raw) if data_ended && raw.opcode != op::FOOTER => {
                    pos = raw.end;
                    continue;
                }
                Framed::Record(raw) => match self.check(&raw)? {
                    Err(what) => what,
                    Ok(checked) => {
                        if !matches!(checked, Checked::Other) {
                            self.flush(&mut writer, pending.drain(..))?;
                            pending_bytes = 0;
                        }
                        match checked {
                            Checked::Other => {
                                pos = raw.end;
                                pending_bytes += raw.body.len() as u64;
                                pending.push_back(raw);
                                // A long run of them (a file without chunks) is confirmed by
                                // its length.
                                while pending.len() > MAX_PENDING
                                    || pending_bytes > MAX_PENDING_BYTES
                                {
                                    let Some(first) = pending.pop_front() else {
                                        break;
                                    };
                                    pending_bytes -= first.body.len() as u64;
                                    self.flush(&mut writer, std::iter::once(first))?;
                                }
                                continue;
                            }
                            Checked::Chunk(content) => {
                                self.chunk(&mut writer, raw.start, &content)?;
                                pos = raw.end;
                                continue;
                            }
                            Checked::DataEnd => {
                                data_ended = true;
                                pos = raw.end;
                                continue;
                            }
                            Checked::Footer => match self.footer(src, raw.end)? {
                                Ok(end) => break end,
                                Err(what) => what,
                            },
                        }
                    }
                },
            };
            // Nothing after the data end is lost: the summary is rebuilt.
            if data_ended {
                break End::Torn(pos, format!("the summary section: {bad}"));
            }
            // A record whose length was damaged ends in the wrong place, and the records read
            // after it are garbage that happened to parse: the search starts inside the first
            // record still waiting, and an intact chunk found inside one of them shows which.
            let from = pending.front().map_or(pos + 1, |p| p.start + 1);
            let next = src.next_intact(from)?;
            let wrong = next.and_then(|n| pending.iter().position(|p| n < p.end));
            match (next, wrong) {
                (Some(next), Some(i)) => {
                    self.flush(&mut writer, pending.drain(..i))?;
                    if let Some(p) = pending.front() {
                        self.report.damaged.push(Damage {
                            start: p.start,
                            end: next,
                            what: format!(
                                "{} whose length runs past the start of an intact chunk",
                                record_name(p.opcode)
                            ),
                        });
                    }
                    pending.clear();
                    pos = next;
                }
                (Some(next), None) => {
                    self.flush(&mut writer, pending.drain(..))?;
                    self.report.damaged.push(Damage {
                        start: pos,
                        end: next,
                        what: bad,
                    });
                    pos = next;
                }
                (None, _) => {
                    self.flush(&mut writer, pending.drain(..))?;
                    break End::Torn(pos, bad);
                }
            }
            pending_bytes = 0;
        };
        let mut report = self.report;
        report.data_complete = data_ended;
        match end {
            End::Complete => report.complete = true,
            End::Clean => {}
            End::Torn(at, what) => {
                report.kept_bytes = at;
                report.dropped_bytes = report.input_bytes - at;
                report.dropped = Some(what);
            }
        }
        writer.finish().map_err(|e| write_error(self.output, e))?;
        drop(writer);
        Ok(report)
    }

    /// Checks one top-level record of the data section: its fields, and a chunk's content.
    /// The error says what is wrong; a chunk qnav cannot decompress fails the repair.
    fn check(&self, raw: &Raw) -> Result<Result<Checked, String>> {
        let name = record_name(raw.opcode);
        if let Err(e) = layout::check(raw.opcode, &raw.body) {
            return Ok(Err(format!("{name} whose fields do not fit it: {e}")));
        }
        let record = match mcap::parse_record(raw.opcode, &raw.body) {
            Ok(r) => r,
            Err(e) => return Ok(Err(format!("{name} that cannot be read ({e})"))),
        };
        Ok(Ok(match record {
            Record::DataEnd(_) => Checked::DataEnd,
            Record::Footer(_) => Checked::Footer,
            Record::Chunk { header, data } => {
                let content = match chunk::content(&header, &data) {
                    Ok(c) => c.into_owned(),
                    Err(chunk::Refused::Unsupported(m)) => {
                        return Err(Error::invalid(self.input, format!("byte {}", raw.start), m));
                    }
                    Err(chunk::Refused::Damaged(m)) => return Ok(Err(m)),
                };
                if let Err(m) = chunk::records(&content) {
                    return Ok(Err(m));
                }
                Checked::Chunk(content)
            }
            _ => Checked::Other,
        }))
    }

    /// Writes a checked chunk's records (its uncompressed `content`) as one chunk of the
    /// output; `offset` is where it begins in the input.
    fn chunk<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        offset: u64,
        content: &[u8],
    ) -> Result<()> {
        for r in chunk::records(content).unwrap_or_default() {
            self.record(writer, offset, r, true)?;
        }
        writer.flush().map_err(|e| write_error(self.output, e))?;
        self.report.chunks += 1;
        Ok(())
    }

    /// Writes records that waited for more to confirm their lengths, now confirmed.
    fn flush<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        confirmed: impl Iterator<Item = Raw>,
    ) -> Result<()> {
        for raw in confirmed {
            // Checked before it was held back.
            if let Ok(r) = mcap::parse_record(raw.opcode, &raw.body) {
                self.record(writer, raw.start, r, false)?;
            }
        }
        Ok(())
    }

    /// What a footer that ends at `end` means: the end of an intact file if the end magic
    /// follows it; damage if anything else does (a byte that only looks like a footer).
    fn footer(&self, src: &mut Input, end: u64) -> Result<Result<End, String>> {
        let magic = mcap::MAGIC;
        let after = src.len() - end;
        let mut tail = vec![0u8; after.min(magic.len() as u64) as usize];
        src.read_at(end, &mut tail)?;
        Ok(if tail == *magic && after == magic.len() as u64 {
            Ok(End::Complete)
        } else if tail == *magic {
            Ok(End::Torn(
                end + magic.len() as u64,
                "bytes after the end magic".into(),
            ))
        } else if after < magic.len() as u64 && magic.starts_with(&tail) {
            Ok(End::Torn(end, "the end magic, cut short".into()))
        } else {
            Err("a footer that the end magic does not follow".into())
        })
    }

    /// Writes one record of the data section; `offset` is where it (or its chunk) begins in the
    /// input, for messages about it.
    fn record<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        offset: u64,
        record: Record<'_>,
        in_chunk: bool,
    ) -> Result<()> {
        let out = self.output;
        match record {
            Record::Schema { header, data } => {
                self.schema(
                    writer,
                    offset,
                    header.id,
                    &header.name,
                    &header.encoding,
                    &data,
                )?;
            }
            Record::Channel(c) => self.channel(writer, offset, &c)?,
            Record::Message { header, data } => {
                if !self.channels.contains(&header.channel_id) {
                    let declared = self.declarations.channels.get(&header.channel_id).cloned();
                    if let Some(c) = declared {
                        self.channel(writer, offset, &c)?;
                        if self.channels.contains(&c.id) {
                            self.report.channels_from_summary += 1;
                        }
                    }
                }
                if !self.channels.contains(&header.channel_id) {
                    self.report.undeclared_messages += 1;
                    return Ok(());
                }
                writer
                    .write_to_known_channel(&header, &data)
                    .map_err(|e| write_error(out, e))?;
                self.report.messages += 1;
                let t = header.log_time;
                self.report.log_time_ns = Some(match self.report.log_time_ns {
                    None => (t, t),
                    Some((a, b)) => (a.min(t), b.max(t)),
                });
            }
            Record::Attachment { header, data, .. } => {
                writer
                    .attach(&mcap::Attachment {
                        log_time: header.log_time,
                        create_time: header.create_time,
                        name: header.name,
                        media_type: header.media_type,
                        data,
                    })
                    .map_err(|e| write_error(out, e))?;
                self.report.attachments += 1;
            }
            Record::Metadata(m) => {
                writer.write_metadata(&m).map_err(|e| write_error(out, e))?;
                self.report.metadata += 1;
            }
            Record::Unknown { opcode, data } if opcode >= 0x80 => {
                let options = if in_chunk {
                    mcap::write::PrivateRecordOptions::IncludeInChunks.into()
                } else {
                    Default::default()
                };
                writer
                    .write_private_record(opcode, &data, options)
                    .map_err(|e| write_error(out, e))?;
            }
            // Indexes, statistics and summary offsets are rebuilt; a second header or a reserved
            // opcode carries nothing to keep.
            _ => {}
        }
        Ok(())
    }

    /// Declares a schema in the output; one the output cannot take is refused and reported.
    fn schema<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        offset: u64,
        id: u16,
        name: &str,
        encoding: &str,
        data: &[u8],
    ) -> Result<()> {
        match writer.add_schema_with_id(id, name, encoding, data) {
            Ok(_) => {
                self.schemas.insert(id);
                self.report.schemas = self.schemas.len();
            }
            Err(e @ mcap::McapError::Io(_)) => return Err(write_error(self.output, e)),
            Err(e) => self.report.refused.push(format!(
                "schema {id} {name:?} in the record at byte {offset}: {e}"
            )),
        }
        Ok(())
    }

    /// Declares a channel in the output, and its schema from the summary section if no intact
    /// record declared it; one the output cannot take is refused and reported.
    fn channel<W: Write + Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        offset: u64,
        c: &mcap::records::Channel,
    ) -> Result<()> {
        let undeclared = c.schema_id != 0 && !self.schemas.contains(&c.schema_id);
        if undeclared
            && let Some((name, encoding, data)) =
                self.declarations.schemas.get(&c.schema_id).cloned()
        {
            self.schema(writer, offset, c.schema_id, &name, &encoding, &data)?;
        }
        match writer.add_channel_with_id(
            c.id,
            c.schema_id,
            &c.topic,
            &c.message_encoding,
            &c.metadata,
        ) {
            Ok(_) => {
                self.channels.insert(c.id);
                self.report.channels = self.channels.len();
            }
            Err(e @ mcap::McapError::Io(_)) => return Err(write_error(self.output, e)),
            Err(e) => self.report.refused.push(format!(
                "channel {} {:?} in the record at byte {offset}: {e}",
                c.id, c.topic
            )),
        }
        Ok(())
    }
}
