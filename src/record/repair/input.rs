//! The input of a repair, read with bounds: only a regular file (its length is known before a
//! byte is read, so `/dev/zero` or a FIFO is refused instead of read until memory runs out or
//! forever), one top-level record at a time, each at most [`MAX_RECORD_BYTES`]; and the search
//! for the next intact record after a damaged stretch.

use super::{chunk, layout, record_name};
use crate::error::{Error, Result};
use mcap::records::op;
use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The most one top-level record may hold: 256 MiB, as much as a chunk may hold uncompressed
/// ([`chunk::MAX_CHUNK_BYTES`]); a compressed chunk is smaller, and attachments of recordings
/// (calibration files, maps) are far smaller.
pub const MAX_RECORD_BYTES: u64 = chunk::MAX_CHUNK_BYTES;

/// A recording opened for repair.
pub(super) struct Input {
    file: File,
    path: PathBuf,
    /// Its length when opened; what is appended later is not read.
    len: u64,
    /// The bytes read last, from `window_at`: the walk reads small frames and records one
    /// after another, which this serves from one read.
    window: Vec<u8>,
    window_at: u64,
}

/// How much [`Input`] reads at once for small reads.
const WINDOW: usize = 64 << 10;

/// A top-level record: where it begins and ends, its opcode and body.
pub(super) struct Raw {
    pub start: u64,
    pub end: u64,
    pub opcode: u8,
    pub body: Vec<u8>,
}

/// What is found at a position of the input.
pub(super) enum Framed {
    /// A record whose length fits in the file.
    Record(Raw),
    /// The end of the file, exactly.
    End,
    /// Something that cannot be a whole record; the string says what.
    Bad(String),
}

impl Input {
    /// Opens `path`, which must be a regular file beginning with the MCAP magic.
    pub fn open(path: &Path) -> Result<Self> {
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if !meta.is_file() {
            return Err(Error::invalid(
                path,
                "-",
                format!(
                    "is {}, not a regular file; qnav repairs a recording stored in a file \
                     (copy it to one first)",
                    kind(&meta)
                ),
            ));
        }
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let mut input = Self {
            file,
            path: path.to_path_buf(),
            len,
            window: Vec::new(),
            window_at: 0,
        };
        input.check_magic()?;
        Ok(input)
    }

    /// The input's length, bytes.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Reads `buf.len()` bytes at `pos`.
    pub fn read_at(&mut self, pos: u64, buf: &mut [u8]) -> Result<()> {
        let in_window = pos
            .checked_sub(self.window_at)
            .and_then(|at| usize::try_from(at).ok())
            .filter(|&at| at + buf.len() <= self.window.len());
        if let Some(at) = in_window {
            buf.copy_from_slice(&self.window[at..at + buf.len()]);
            return Ok(());
        }
        if buf.len() >= WINDOW {
            return self.read_exact_at(pos, buf);
        }
        let n = (WINDOW as u64).min(self.len.saturating_sub(pos)) as usize;
        let mut window = std::mem::take(&mut self.window);
        window.resize(n.max(buf.len()), 0);
        let read = self.read_exact_at(pos, &mut window);
        self.window = window;
        self.window_at = pos;
        if read.is_err() {
            self.window.clear();
        }
        read?;
        buf.copy_from_slice(&self.window[..buf.len()]);
        Ok(())
    }

    /// Reads `buf.len()` bytes at `pos` from the file.
    fn read_exact_at(&mut self, pos: u64, buf: &mut [u8]) -> Result<()> {
        self.file
            .seek(SeekFrom::Start(pos))
            .and_then(|_| self.file.read_exact(buf))
            .map_err(|e| {
                let e = if e.kind() == io::ErrorKind::UnexpectedEof {
                    io::Error::new(e.kind(), "the file became shorter while it was read")
                } else {
                    e
                };
                Error::io(&self.path, e)
            })
    }

    /// Fails unless the input begins with the MCAP magic.
    fn check_magic(&mut self) -> Result<()> {
        let magic = mcap::MAGIC;
        let n = self.len.min(magic.len() as u64) as usize;
        let mut head = vec![0u8; n];
        self.read_at(0, &mut head)?;
        let bad = |m: String| Err(Error::invalid(&self.path, "-", m));
        if n == 0 {
            return bad("the file is empty; expected an MCAP recording".into());
        }
        if n < magic.len() && magic.starts_with(&head) {
            return bad(format!(
                "only {n} bytes, cut inside the MCAP magic; there is nothing to recover"
            ));
        }
        if head != magic {
            return bad(
                "not an MCAP file: it does not begin with the MCAP magic bytes \
                        (89 4D 43 41 50 30 0D 0A)"
                    .into(),
            );
        }
        Ok(())
    }

    /// The opcode and length of the record at `pos`, if 9 bytes are left there.
    fn frame_at(&mut self, pos: u64) -> Result<Option<(u8, u64)>> {
        if self.len - pos < 9 {
            return Ok(None);
        }
        let mut frame = [0u8; 9];
        self.read_at(pos, &mut frame)?;
        let mut len = [0u8; 8];
        len.copy_from_slice(&frame[1..]);
        Ok(Some((frame[0], u64::from_le_bytes(len))))
    }

    /// The record at `pos` (`pos <= len`), read whole if it fits in the file and in
    /// [`MAX_RECORD_BYTES`].
    pub fn record(&mut self, pos: u64) -> Result<Framed> {
        if pos == self.len {
            return Ok(Framed::End);
        }
        let Some((opcode, len)) = self.frame_at(pos)? else {
            return Ok(Framed::Bad(format!(
                "{} cut inside its length",
                record_name(self.peek(pos)?)
            )));
        };
        let name = record_name(opcode);
        let available = self.len - pos - 9;
        if len > available {
            return Ok(Framed::Bad(if opcode == op::CHUNK && len == u64::MAX {
                "a chunk that was never finished (its header still has the writer's placeholder)"
                    .to_owned()
            } else {
                format!("{name} of {len} bytes cut after {available}")
            }));
        }
        if len > MAX_RECORD_BYTES {
            return Ok(Framed::Bad(format!(
                "{name} of {len} bytes, more than the {} MiB qnav reads as one record",
                MAX_RECORD_BYTES >> 20
            )));
        }
        // `len <= MAX_RECORD_BYTES` fits in usize.
        let mut body = vec![0u8; len as usize];
        self.read_at(pos + 9, &mut body)?;
        Ok(Framed::Record(Raw {
            start: pos,
            end: pos + 9 + len,
            opcode,
            body,
        }))
    }

    /// The byte at `pos`.
    fn peek(&mut self, pos: u64) -> Result<u8> {
        let mut b = [0u8];
        self.read_at(pos, &mut b)?;
        Ok(b[0])
    }

    /// The first position at or after `from` where an intact record begins that the walk can go
    /// on from: a chunk whose content checks out (fields, size, CRC, the records inside), the
    /// data end record, or the footer with the end magic after it. Other records cannot be
    /// told from damage with any confidence, so a damaged stretch ends at one of these.
    pub fn next_intact(&mut self, from: u64) -> Result<Option<u64>> {
        // Blocks overlap by the most a candidate's first check reads, so that every candidate
        // is checked from one block.
        const BLOCK: u64 = 1 << 20;
        const PEEK: usize = 96;
        let mut base = from;
        while base < self.len {
            let n = BLOCK.min(self.len - base) as usize;
            let mut block = vec![0u8; n];
            self.read_at(base, &mut block)?;
            let last = base + n as u64 == self.len;
            let usable = if last { n } else { n - PEEK };
            for i in 0..usable {
                let head = &block[i..(i + PEEK).min(n)];
                if self.intact_at(base + i as u64, head)? {
                    return Ok(Some(base + i as u64));
                }
            }
            base += usable as u64;
        }
        Ok(None)
    }

    /// Whether an intact chunk, data end or footer begins at `pos`, whose first bytes are
    /// `head` (up to 96).
    fn intact_at(&mut self, pos: u64, head: &[u8]) -> Result<bool> {
        let (Some(&opcode), Some(len)) = (
            head.first(),
            head.get(1..9)
                .and_then(|l| <[u8; 8]>::try_from(l).ok())
                .map(u64::from_le_bytes),
        ) else {
            return Ok(false);
        };
        let available = self.len - pos - 9;
        match opcode {
            op::DATA_END => Ok(len == 4 && available >= 4),
            op::FOOTER => Ok(len == 20 && available == 20 + mcap::MAGIC.len() as u64 && {
                let mut magic = [0u8; 8];
                self.read_at(self.len - 8, &mut magic)?;
                magic == *mcap::MAGIC
            }),
            op::CHUNK if len <= available.min(MAX_RECORD_BYTES) && chunk_sizes_agree(head, len) => {
                let Framed::Record(raw) = self.record(pos)? else {
                    return Ok(false);
                };
                Ok(intact_chunk(&raw.body))
            }
            _ => Ok(false),
        }
    }
}

/// Whether the chunk record whose first bytes are `head` has a compression name of a sane
/// length and a compressed size that fills its length `len` exactly: a cheap test that almost
/// every byte that only looks like a chunk's opcode fails.
fn chunk_sizes_agree(head: &[u8], len: u64) -> bool {
    let at = 9 + 28;
    let Some(clen) = head
        .get(at..at + 4)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
    else {
        return false;
    };
    if clen > 32 {
        return false;
    }
    let at = at + 4 + clen as usize;
    let Some(compressed) = head
        .get(at..at + 8)
        .and_then(|b| <[u8; 8]>::try_from(b).ok())
        .map(u64::from_le_bytes)
    else {
        return false;
    };
    compressed.checked_add(28 + 4 + u64::from(clen) + 8) == Some(len)
}

/// Whether `body` is a chunk record whose content checks out.
fn intact_chunk(body: &[u8]) -> bool {
    if layout::check(op::CHUNK, body).is_err() {
        return false;
    }
    let Ok(mcap::records::Record::Chunk { header, data }) = mcap::parse_record(op::CHUNK, body)
    else {
        return false;
    };
    chunk::content(&header, &data).is_ok_and(|c| chunk::records(&c).is_ok())
}

/// What a file that is not a regular file is, for the message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}
