//! Repairs an MCAP file cut short (a run killed with SIGKILL, a full disk, a copy that stopped):
//! such a file has no summary and no footer, so indexed readers see nothing in it. [`repair`]
//! reads it front to back, record by record, keeps every complete record of the data section
//! (schemas, channels, the messages of every complete chunk, attachments, metadata) and writes
//! them, in order and with their ids, into a new file with qnav's writer settings, which gains a
//! summary, indexes and a footer. What follows the last complete record, the torn tail, is
//! dropped and counted.
//!
//! The top level of an MCAP file is a sequence of `opcode (1 byte), length (8 bytes), body`
//! records after the magic; this module walks that framing itself so that it knows the byte
//! offset of every record, and leaves the parsing of each record and the decompression and CRC
//! check of each chunk to the mcap crate ([`mcap::parse_record`], [`mcap::read::ChunkReader`]).
//! A chunk is kept whole or not at all. Each chunk of the input closes a chunk of the output, so
//! a complete qnav recording repairs to the same bytes.

use super::mcap_file::write_options;
use crate::error::{Error, Result};
use mcap::records::{Record, op};
use std::collections::BTreeSet;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// What [`repair`] kept and dropped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RepairReport {
    /// Size of the input, bytes.
    pub input_bytes: u64,
    /// Messages kept (all of the input's complete records).
    pub messages: u64,
    /// Channels kept.
    pub channels: usize,
    /// Schemas kept.
    pub schemas: usize,
    /// Complete chunks read.
    pub chunks: usize,
    /// Attachments kept.
    pub attachments: usize,
    /// Metadata records kept.
    pub metadata: usize,
    /// The earliest and the latest log time of the kept messages, nanoseconds.
    pub log_time_ns: Option<(u64, u64)>,
    /// Whether the input's data section was complete (it has the data end record): only its
    /// summary or footer, if anything, was cut.
    pub data_complete: bool,
    /// Whether the input was already complete: it ended with a footer and the end magic.
    pub complete: bool,
    /// Bytes of the input up to the end of its last complete record.
    pub kept_bytes: u64,
    /// Bytes after it: the torn tail, dropped (0 for a complete input).
    pub dropped_bytes: u64,
    /// What the torn tail begins with, like "a chunk that was never finished"; `None` if nothing
    /// was dropped.
    pub dropped: Option<String>,
}

/// Reads the MCAP file `input`, complete or cut short, and writes every complete message of it
/// (with its schemas and channels, attachments and metadata) into a complete MCAP file at
/// `output`, atomically: the file is written beside `output` and renamed over it, so a failure
/// leaves nothing. `output` must not be `input`.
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
    if output.is_dir() {
        return Err(Error::io(
            output,
            io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory; expected the path of an .mcap file to create",
            ),
        ));
    }
    let bytes = std::fs::read(input).map_err(|e| Error::io(input, e))?;
    check_magic(input, &bytes)?;

    let tmp = crate::error::temp_path_beside(output)?;
    let file = std::fs::File::create(&tmp).map_err(|e| {
        let why = match output.parent() {
            Some(d) if !d.as_os_str().is_empty() && !d.is_dir() => {
                format!("directory {} does not exist", d.display())
            }
            _ => e.to_string(),
        };
        Error::io(
            output,
            io::Error::new(e.kind(), format!("cannot create the repaired file: {why}")),
        )
    })?;
    let written =
        write_repaired(input, &bytes, BufWriter::new(file), output).and_then(|(report, file)| {
            file.sync_all()
                .and_then(|()| std::fs::rename(&tmp, output))
                .map_err(|e| Error::io(output, e))?;
            Ok(report)
        });
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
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

/// Fails unless `bytes` begin with the MCAP magic.
fn check_magic(input: &Path, bytes: &[u8]) -> Result<()> {
    let magic = mcap::MAGIC;
    if bytes.is_empty() {
        return Err(Error::invalid(
            input,
            "-",
            "the file is empty; expected an MCAP recording",
        ));
    }
    if bytes.len() < magic.len() && magic.starts_with(bytes) {
        return Err(Error::invalid(
            input,
            "-",
            format!(
                "only {} bytes, cut inside the MCAP magic; there is nothing to recover",
                bytes.len()
            ),
        ));
    }
    if !bytes.starts_with(magic) {
        return Err(Error::invalid(
            input,
            "-",
            "not an MCAP file: it does not begin with the MCAP magic bytes (89 4D 43 41 50 30 0D 0A)",
        ));
    }
    Ok(())
}

/// What the walk through the input found at its end.
enum End {
    /// A footer followed by the end magic.
    Complete,
    /// The file stops at a record boundary.
    Clean,
    /// A record that is cut short or cannot be read begins here; the string says what it is.
    Torn(String),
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

/// Copies the complete records of `bytes` (a file that begins with the magic) into an MCAP
/// writer on `w`, finishes it and hands back the file for syncing.
fn write_repaired(
    input: &Path,
    bytes: &[u8],
    w: BufWriter<std::fs::File>,
    output: &Path,
) -> Result<(RepairReport, std::fs::File)> {
    let records = walk(bytes);
    let profile = match records.first() {
        Some((_, Item::Record(Record::Header(h)))) => h.profile.clone(),
        _ => String::new(),
    };
    let mut writer = write_options()
        .profile(profile)
        .create(w)
        .map_err(|e| write_error(output, e))?;
    let mut copy = Copy {
        input,
        output,
        schemas: BTreeSet::new(),
        channels: BTreeSet::new(),
        report: RepairReport {
            input_bytes: bytes.len() as u64,
            messages: 0,
            channels: 0,
            schemas: 0,
            chunks: 0,
            attachments: 0,
            metadata: 0,
            log_time_ns: None,
            data_complete: false,
            complete: false,
            kept_bytes: mcap::MAGIC.len() as u64,
            dropped_bytes: 0,
            dropped: None,
        },
    };
    let mut end = End::Clean;
    let mut data_ended = false;
    for (at, item) in records {
        let record = match item {
            Item::Record(r) => r,
            Item::End(e) => {
                end = e;
                break;
            }
        };
        let offset = at.start;
        match record {
            Record::DataEnd(_) => data_ended = true,
            Record::Footer(_) => {}
            // The summary section repeats what the data section holds; the writer makes its own.
            _ if data_ended => {}
            Record::Chunk { header, data } => {
                // Decompress (checking the CRC) before writing anything, so that a chunk goes
                // in whole or not at all.
                let inner: mcap::McapResult<Vec<Record<'_>>> =
                    mcap::read::ChunkReader::new(header, &data[..]).and_then(Iterator::collect);
                match inner {
                    Ok(inner) => {
                        for r in inner {
                            copy.record(&mut writer, offset, r, true)?;
                        }
                        writer.flush().map_err(|e| write_error(output, e))?;
                        copy.report.chunks += 1;
                    }
                    Err(mcap::McapError::UnsupportedCompression(c)) => {
                        return Err(Error::invalid(
                            input,
                            format!("byte {offset}"),
                            format!(
                                "a chunk compressed with {c:?}; qnav reads zstd and \
                                 uncompressed chunks only"
                            ),
                        ));
                    }
                    Err(e) => {
                        end = End::Torn(format!("a chunk that cannot be read ({e})"));
                        copy.report.kept_bytes = offset;
                        break;
                    }
                }
            }
            other => copy.record(&mut writer, offset, other, false)?,
        }
        copy.report.kept_bytes = at.end;
    }
    let mut report = copy.report;
    report.data_complete = data_ended;
    match end {
        End::Complete => {
            report.complete = true;
            report.kept_bytes = report.input_bytes;
        }
        End::Clean => {}
        End::Torn(what) => report.dropped = Some(what),
    }
    report.dropped_bytes = report.input_bytes - report.kept_bytes;
    writer.finish().map_err(|e| write_error(output, e))?;
    let file = writer
        .into_inner()
        .into_inner()
        .map_err(|e| Error::io(output, e.into_error()))?;
    Ok((report, file))
}

/// The byte range of a top-level record in the input.
#[derive(Debug, Clone, Copy)]
struct Span {
    start: u64,
    end: u64,
}

/// A top-level record, or what ends the walk.
enum Item<'a> {
    Record(Record<'a>),
    End(End),
}

/// The top-level records of `bytes` (which begin with the magic), each with its byte range, up
/// to the first one that is cut short or unreadable, the footer and end magic, or the end.
fn walk(bytes: &[u8]) -> Vec<(Span, Item<'_>)> {
    let mut out = Vec::new();
    let mut pos = mcap::MAGIC.len();
    let span = |start: usize, end: usize| Span {
        start: start as u64,
        end: end as u64,
    };
    loop {
        let rest = &bytes[pos..];
        let torn = |what: String| (span(pos, bytes.len()), Item::End(End::Torn(what)));
        let Some((&opcode, len)) = rest.split_first() else {
            out.push((span(pos, pos), Item::End(End::Clean)));
            return out;
        };
        let name = record_name(opcode);
        let Some(len) = len.get(..8).and_then(|l| <[u8; 8]>::try_from(l).ok()) else {
            out.push(torn(format!("{name} cut inside its length")));
            return out;
        };
        let len = u64::from_le_bytes(len);
        let available = (rest.len() - 9) as u64;
        if len > available {
            let what = if opcode == op::CHUNK && len == u64::MAX {
                "a chunk that was never finished (its header still has the writer's placeholder)"
                    .to_owned()
            } else {
                format!("{name} of {len} bytes cut after {available}")
            };
            out.push(torn(what));
            return out;
        }
        // `len <= available < usize::MAX` here.
        let end = pos + 9 + len as usize;
        let body = &bytes[pos + 9..end];
        match mcap::parse_record(opcode, body) {
            Ok(r) => {
                let footer = matches!(r, Record::Footer(_));
                out.push((span(pos, end), Item::Record(r)));
                if footer {
                    let item = if bytes[end..] == *mcap::MAGIC {
                        (span(end, bytes.len()), Item::End(End::Complete))
                    } else if mcap::MAGIC.starts_with(&bytes[end..]) {
                        (
                            span(end, bytes.len()),
                            Item::End(End::Torn("the end magic, cut short".into())),
                        )
                    } else {
                        (
                            span(end, bytes.len()),
                            Item::End(End::Torn("bytes after the footer".into())),
                        )
                    };
                    out.push(item);
                    return out;
                }
                pos = end;
            }
            Err(e) => {
                out.push(torn(format!("{name} that cannot be read ({e})")));
                return out;
            }
        }
    }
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

/// Copies records into the writer, counting them.
struct Copy<'p> {
    input: &'p Path,
    output: &'p Path,
    /// Ids of the schemas and channels written so far.
    schemas: BTreeSet<u16>,
    channels: BTreeSet<u16>,
    report: RepairReport,
}

impl Copy<'_> {
    /// Writes one record of the data section; `offset` is where it (or its chunk) begins in the
    /// input, for messages about it.
    fn record<W: Write + io::Seek>(
        &mut self,
        writer: &mut mcap::Writer<W>,
        offset: u64,
        record: Record<'_>,
        in_chunk: bool,
    ) -> Result<()> {
        let out = self.output;
        let bad = |e: mcap::McapError| {
            Error::invalid(
                self.input,
                format!("byte {offset}"),
                format!("{e}; the input is inconsistent, not just cut short"),
            )
        };
        match record {
            Record::Schema { header, data } => {
                if header.id == 0 {
                    return Err(bad(mcap::McapError::InvalidSchemaId));
                }
                writer
                    .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                    .map_err(bad)?;
                self.schemas.insert(header.id);
                self.report.schemas = self.schemas.len();
            }
            Record::Channel(c) => {
                writer
                    .add_channel_with_id(
                        c.id,
                        c.schema_id,
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .map_err(bad)?;
                self.channels.insert(c.id);
                self.report.channels = self.channels.len();
            }
            Record::Message { header, data } => {
                writer
                    .write_to_known_channel(&header, &data)
                    .map_err(|e| match e {
                        mcap::McapError::Io(_) => write_error(out, e),
                        e => bad(e),
                    })?;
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
}
