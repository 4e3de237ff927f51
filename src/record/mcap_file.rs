//! MCAP output: Foxglove's schemas written with the mcap crate in zstd chunks. A chunk is
//! written whenever it fills and at the end of every episode, so an interrupted run leaves a file
//! that a reader can stream up to its last complete chunk.
//!
//! Files are deterministic: the header names the library by version only, compression runs in
//! the calling thread (zstd's multi-threaded frames differ from single-threaded ones, and the
//! thread count would follow the machine's cores), and every time is simulation time.

use super::sink::Sink;
use super::topics::Schema;
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::{self, BufWriter, Cursor, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

/// The MCAP writer options of every recording.
pub fn write_options() -> mcap::WriteOptions {
    mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .compression_level(1)
        .library(format!(
            "qnav/{} {}",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ))
}

/// An MCAP file, or any seekable writer.
pub struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    /// What the output is called in messages.
    name: PathBuf,
    /// The file this sink created, removed if the recording fails.
    file: Option<PathBuf>,
    channels: Vec<u16>,
    sequences: Vec<u32>,
}

/// The file a recording streams into: seekable (a regular file, `/dev/null`), or a pipe or
/// terminal, which the writer fills front to back, keeping each chunk in memory until it is done.
pub enum McapOut {
    /// A file the writer may seek in (to fill in a chunk's length when it ends).
    Seekable(BufWriter<std::fs::File>),
    /// A pipe or a terminal.
    Stream(mcap::write::NoSeek<BufWriter<std::fs::File>>),
}

impl Write for McapOut {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            McapOut::Seekable(w) => w.write(buf),
            McapOut::Stream(w) => w.write(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            McapOut::Seekable(w) => w.flush(),
            McapOut::Stream(w) => w.flush(),
        }
    }
}

impl Seek for McapOut {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match self {
            McapOut::Seekable(w) => w.seek(pos),
            McapOut::Stream(w) => w.seek(pos),
        }
    }
}

impl McapSink<McapOut> {
    /// Creates (or truncates) the file at `path`; a link is followed, and a descriptor
    /// (`/dev/stdout`), a pipe or a device is written through, never replaced or truncated (see
    /// [`crate::error::create_streaming`]). Fails at once, naming the path, if it cannot be
    /// created, so that a run does not start only to lose its recording.
    pub fn create(path: &Path) -> Result<Self> {
        crate::error::claim_stdout_for(path);
        let out = crate::error::create_streaming(path).map_err(|e| match e {
            Error::Io { path, source } => Error::io(
                path,
                io::Error::new(
                    source.kind(),
                    format!("cannot create the recording: {source}"),
                ),
            ),
            e => e,
        })?;
        let (w, options) = if out.seekable {
            (McapOut::Seekable(BufWriter::new(out.file)), write_options())
        } else {
            (
                McapOut::Stream(mcap::write::NoSeek::new(BufWriter::new(out.file))),
                write_options().disable_seeking(true),
            )
        };
        let name = path.to_path_buf();
        let writer = options.create(w).map_err(|e| write_error(&name, e))?;
        Ok(Self {
            writer,
            name,
            // A device like /dev/full is opened, written and reported, never removed; nor is
            // the file a link names.
            file: (out.regular
                && std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_file()))
            .then(|| path.to_path_buf()),
            channels: Vec::new(),
            sequences: Vec::new(),
        })
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// A recording into `w`; `name` names it in error messages.
    pub fn new(w: W, name: impl Into<PathBuf>) -> Result<Self> {
        let name = name.into();
        let writer = write_options()
            .create(w)
            .map_err(|e| write_error(&name, e))?;
        Ok(Self {
            writer,
            name,
            file: None,
            channels: Vec::new(),
            sequences: Vec::new(),
        })
    }

    fn remove_file(&mut self) {
        if let Some(f) = self.file.take() {
            let _ = std::fs::remove_file(f);
        }
    }
}

/// An mcap error as an I/O error on the output, saying plainly when the disk is full.
fn write_error(name: &Path, e: mcap::McapError) -> Error {
    let source = match e {
        mcap::McapError::Io(e) if e.kind() == io::ErrorKind::StorageFull => io::Error::new(
            e.kind(),
            format!("the disk is full; the recording could not be written ({e})"),
        ),
        mcap::McapError::Io(e) => {
            io::Error::new(e.kind(), format!("writing the recording failed: {e}"))
        }
        other => io::Error::other(format!("writing the recording failed: {other}")),
    };
    Error::io(name, source)
}

impl<W: Write + Seek> Sink for McapSink<W> {
    fn add_channel(&mut self, topic: &str, schema: &Schema) -> Result<()> {
        let sid = self
            .writer
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(|e| write_error(&self.name, e))?;
        let cid = self
            .writer
            .add_channel(sid, topic, &schema.message_encoding, &BTreeMap::new())
            .map_err(|e| write_error(&self.name, e))?;
        self.channels.push(cid);
        self.sequences.push(0);
        Ok(())
    }

    fn write(&mut self, channel: usize, log_time_ns: u64, data: &[u8]) -> Result<()> {
        let (Some(&channel_id), Some(seq)) =
            (self.channels.get(channel), self.sequences.get_mut(channel))
        else {
            return Err(Error::io(
                &self.name,
                io::Error::other(format!("channel {channel} was never declared")),
            ));
        };
        *seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *seq,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| write_error(&self.name, e))
    }

    fn end_episode(&mut self) -> Result<()> {
        self.writer.flush().map_err(|e| write_error(&self.name, e))
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        // finish() writes the summary and flushes the stream, so a full disk shows here at last.
        let done = self
            .writer
            .finish()
            .map(|_| ())
            .map_err(|e| write_error(&self.name, e));
        if done.is_err() {
            self.remove_file();
        }
        done
    }

    fn abandon(mut self: Box<Self>) {
        self.remove_file();
    }
}

/// An in-memory MCAP file that can be shared: the recorder writes into one handle, a test or a
/// benchmark reads the bytes from another.
#[derive(Debug, Clone, Default)]
pub struct MemoryFile(Arc<Mutex<Cursor<Vec<u8>>>>);

impl MemoryFile {
    /// An empty file.
    pub fn new() -> Self {
        Self::default()
    }

    /// A copy of the bytes written so far.
    pub fn bytes(&self) -> Vec<u8> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get_ref()
            .clone()
    }

    /// Bytes written so far.
    pub fn len(&self) -> usize {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get_ref()
            .len()
    }

    /// Whether nothing was written yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Write for MemoryFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for MemoryFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .seek(pos)
    }
}
