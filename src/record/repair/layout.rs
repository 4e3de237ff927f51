//! The field layout of every MCAP record, checked before the mcap crate parses one: every
//! length-prefixed field must fit in what is left of the record, and the fields must fill the
//! record exactly. The crate reserves a string's or a map's stated length before it reads it, so
//! a damaged length would otherwise ask for up to 4 GiB at once; and a record whose length was
//! damaged, but whose fields still parse, would make the walk step past intact records. (The
//! MCAP writers qnav knows of, its own and the mcap crate's, write records with no trailing
//! bytes, so exact filling refuses only damage.)

use mcap::records::op;

/// One field of a record body.
#[derive(Debug, Clone, Copy)]
enum Field {
    /// So many bytes.
    Fixed(usize),
    /// A string: a u32 length, then its bytes.
    Str,
    /// A map of strings: a u32 length in bytes, then key and value strings filling it.
    StrMap,
    /// An array of fixed-size entries: a u32 length in bytes, then whole entries.
    Array(usize),
    /// Bytes with a u32 length before them.
    Bytes32,
    /// Bytes with a u64 length before them.
    Bytes64,
    /// The rest of the record, whatever its length (a message's data).
    Rest,
}

use Field::{Array, Bytes32, Bytes64, Fixed, Rest, Str, StrMap};

/// The fields of a record of `opcode`, or `None` for an opcode MCAP leaves open (private
/// records and ones reserved for later versions), whose body is opaque.
fn layout(opcode: u8) -> Option<&'static [Field]> {
    Some(match opcode {
        op::HEADER => &[Str, Str],
        op::FOOTER => &[Fixed(20)],
        op::SCHEMA => &[Fixed(2), Str, Str, Bytes32],
        op::CHANNEL => &[Fixed(4), Str, Str, StrMap],
        op::MESSAGE => &[Fixed(22), Rest],
        // Times, uncompressed size and CRC; compression; the compressed records.
        op::CHUNK => &[Fixed(28), Str, Bytes64],
        op::MESSAGE_INDEX => &[Fixed(2), Array(16)],
        op::CHUNK_INDEX => &[Fixed(32), Array(10), Fixed(8), Str, Fixed(16)],
        // Times, name, media type, data, CRC.
        op::ATTACHMENT => &[Fixed(16), Str, Str, Bytes64, Fixed(4)],
        op::ATTACHMENT_INDEX => &[Fixed(40), Str, Str],
        op::STATISTICS => &[Fixed(42), Array(10)],
        op::METADATA => &[Str, StrMap],
        op::METADATA_INDEX => &[Fixed(16), Str],
        op::SUMMARY_OFFSET => &[Fixed(17)],
        op::DATA_END => &[Fixed(4)],
        _ => return None,
    })
}

/// Checks that `body` holds the fields of a record of `opcode`, exactly; the error says which
/// field does not fit.
pub(super) fn check(opcode: u8, body: &[u8]) -> Result<(), String> {
    let Some(fields) = layout(opcode) else {
        return Ok(());
    };
    let mut at = 0usize;
    for (i, field) in fields.iter().enumerate() {
        let left = body.len() - at;
        let need = match *field {
            Fixed(n) => n,
            Str => 4 + len32(body, at)?,
            Bytes32 => 4 + len32(body, at)?,
            Bytes64 => {
                let n = body
                    .get(at..at + 8)
                    .and_then(|b| <[u8; 8]>::try_from(b).ok())
                    .map(u64::from_le_bytes)
                    .ok_or_else(|| format!("field {i} cut short"))?;
                usize::try_from(n).map_or(usize::MAX, |n| n.saturating_add(8))
            }
            StrMap => {
                let n = len32(body, at)?;
                if n > left.saturating_sub(4) {
                    return Err(format!("a map of {n} bytes in {left}"));
                }
                strings_fill(&body[at + 4..at + 4 + n])?;
                4 + n
            }
            Array(entry) => {
                let n = len32(body, at)?;
                if n % entry != 0 {
                    return Err(format!(
                        "an array of {n} bytes, not whole {entry}-byte entries"
                    ));
                }
                4 + n
            }
            Rest => left,
        };
        if need > left {
            return Err(format!("field {i} needs {need} bytes, {left} are left"));
        }
        at += need;
    }
    if at != body.len() {
        return Err(format!("{} bytes after its last field", body.len() - at));
    }
    Ok(())
}

/// The u32 length at `at`.
fn len32(body: &[u8], at: usize) -> Result<usize, String> {
    body.get(at..at + 4)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(|b| u32::from_le_bytes(b) as usize)
        .ok_or_else(|| "a length cut short".to_owned())
}

/// Checks that `map` is a sequence of whole (key, value) string pairs.
fn strings_fill(map: &[u8]) -> Result<(), String> {
    let mut at = 0;
    let mut strings = 0usize;
    while at < map.len() {
        let n = len32(map, at)?;
        if n > map.len() - at - 4 {
            return Err(format!("a string of {n} bytes in a map"));
        }
        at += 4 + n;
        strings += 1;
    }
    if strings % 2 == 1 {
        return Err("a map with a key and no value".to_owned());
    }
    Ok(())
}

/// The record framed at `at` of an in-memory run of records (a chunk's content, the summary
/// section): its opcode and body, or what is wrong with its frame.
pub(super) fn frame_at(records: &[u8], at: usize) -> Result<(u8, &[u8]), String> {
    let frame = records
        .get(at..at + 9)
        .ok_or_else(|| format!("a record cut inside its length (at {at})"))?;
    let mut len = [0u8; 8];
    len.copy_from_slice(&frame[1..9]);
    let len = u64::from_le_bytes(len);
    let left = (records.len() - at - 9) as u64;
    if len > left {
        return Err(format!(
            "a record of {len} bytes where {left} are left (at {at})"
        ));
    }
    // `len <= left` here.
    Ok((frame[0], &records[at + 9..at + 9 + len as usize]))
}
