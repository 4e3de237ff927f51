//! A chunk's records, decompressed within bounds and checked: qnav decompresses chunks itself
//! rather than through the mcap crate's chunk reader, which reserves the uncompressed size a
//! chunk's header states before it reads a byte (a damaged header asked for 99 TB).
//! Here the output grows only as the zstd stream really produces bytes, up to the stated size
//! and never past [`MAX_CHUNK_BYTES`]; then the CRC, the framing of the records inside and each
//! record's fields are checked, so a chunk is taken whole or not at all.

use super::layout;
use mcap::records::{ChunkHeader, Record, op};
use std::borrow::Cow;
use std::io::Read;

/// The most a chunk may hold uncompressed: 256 MiB. qnav closes a chunk at 1 MiB (the mcap
/// crate's default) and at every episode's end, as do the other MCAP writers by default; a
/// chunk is larger only to hold one big message (a raw 4K camera frame is 25 MB, a dense point
/// cloud some tens of MB), which this leaves room for ten times over.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Why a chunk was not taken.
pub(super) enum Refused {
    /// Compressed in a way qnav does not read (lz4): the file is not damaged, qnav cannot read it.
    Unsupported(String),
    /// Damaged; the string says how.
    Damaged(String),
}

/// The uncompressed records of a chunk whose compressed records are `data`, checked.
pub(super) fn content<'a>(header: &ChunkHeader, data: &'a [u8]) -> Result<Cow<'a, [u8]>, Refused> {
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(Refused::Damaged(format!(
            "a chunk stating {size} bytes uncompressed, more than the {} MiB qnav reads as one chunk",
            MAX_CHUNK_BYTES >> 20
        )));
    }
    let out: Cow<'a, [u8]> = match header.compression.as_str() {
        "" => Cow::Borrowed(data),
        "zstd" => {
            let mut out = Vec::new();
            let decoder = zstd::stream::read::Decoder::with_buffer(data).map_err(|e| {
                Refused::Damaged(format!("a chunk whose zstd data cannot be read ({e})"))
            })?;
            // One byte more than stated shows a stream that is longer than its header says.
            decoder.take(size + 1).read_to_end(&mut out).map_err(|e| {
                Refused::Damaged(format!("a chunk whose zstd data cannot be read ({e})"))
            })?;
            Cow::Owned(out)
        }
        "lz4" => {
            return Err(Refused::Unsupported(
                "a chunk compressed with lz4; qnav reads zstd and uncompressed chunks only"
                    .to_owned(),
            ));
        }
        other => {
            return Err(Refused::Damaged(format!(
                "a chunk with an unknown compression {other:?}"
            )));
        }
    };
    if out.len() as u64 != size {
        return Err(Refused::Damaged(format!(
            "a chunk holding {}{} bytes uncompressed where its header says {size}",
            out.len(),
            if out.len() as u64 > size {
                " or more"
            } else {
                ""
            },
        )));
    }
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(&out);
        if crc != header.uncompressed_crc {
            return Err(Refused::Damaged(format!(
                "a chunk whose content does not match its CRC ({crc:08X}, stated {:08X})",
                header.uncompressed_crc
            )));
        }
    }
    Ok(out)
}

/// The records inside a chunk's uncompressed `content`, each parsed; they must fill it exactly
/// and be of the kinds MCAP allows in a chunk (schemas, channels, messages, private records).
pub(super) fn records(content: &[u8]) -> Result<Vec<Record<'_>>, String> {
    let mut out = Vec::new();
    let mut at = 0usize;
    while at < content.len() {
        let (opcode, body) =
            layout::frame_at(content, at).map_err(|e| format!("a chunk holding {e}"))?;
        if !matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) && opcode < 0x80 {
            return Err(format!(
                "a chunk holding {} (at {at}), which MCAP does not put in chunks",
                super::record_name(opcode)
            ));
        }
        layout::check(opcode, body).map_err(|e| {
            format!(
                "a chunk holding {} that does not fit: {e}",
                super::record_name(opcode)
            )
        })?;
        let record = mcap::parse_record(opcode, body).map_err(|e| {
            format!(
                "a chunk holding {} that cannot be read ({e})",
                super::record_name(opcode)
            )
        })?;
        out.push(record);
        at += 9 + body.len();
    }
    Ok(out)
}
