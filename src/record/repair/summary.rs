//! The schemas and channels a complete input's summary section declares. qnav (like most
//! writers) declares them once, in the first chunk that uses them, and repeats them in the
//! summary: when that chunk is damaged, the summary's copies let the messages of every later
//! chunk be kept.

use super::input::{Input, MAX_RECORD_BYTES};
use super::layout;
use crate::error::Result;
use mcap::records::{Channel, Record, op};
use std::collections::BTreeMap;

/// A schema as declared: name, encoding, data.
pub(super) type SchemaDecl = (String, String, Vec<u8>);

/// Declarations read from the summary section.
#[derive(Default)]
pub(super) struct Declarations {
    pub schemas: BTreeMap<u16, SchemaDecl>,
    pub channels: BTreeMap<u16, Channel>,
}

/// The declarations of `input`'s summary section, if it has one whose CRC checks out (none if
/// the file was cut or its footer or summary is damaged).
pub(super) fn declarations(input: &mut Input) -> Result<Declarations> {
    let mut decl = Declarations::default();
    let magic = mcap::MAGIC.len() as u64;
    let footer_len = 9 + 20;
    let len = input.len();
    if len < magic + footer_len + magic {
        return Ok(decl);
    }
    let mut tail = vec![0u8; (footer_len + magic) as usize];
    input.read_at(len - magic - footer_len, &mut tail)?;
    if tail[0] != op::FOOTER || tail[1..9] != 20u64.to_le_bytes() || tail[29..] != *mcap::MAGIC {
        return Ok(decl);
    }
    let Ok(Record::Footer(footer)) = mcap::parse_record(op::FOOTER, &tail[9..29]) else {
        return Ok(decl);
    };
    let footer_at = len - magic - footer_len;
    let start = footer.summary_start;
    let section = match pointed_summary(input, start, footer_at, footer.summary_crc)? {
        Some(section) => section,
        None => match summary_after_data_end(input, footer_at)? {
            Some(section) => section,
            None => return Ok(decl),
        },
    };
    let mut at = 0;
    let mut found = Declarations::default();
    while at < section.len() {
        let Ok((opcode, body)) = layout::frame_at(&section, at) else {
            return Ok(decl);
        };
        at += 9 + body.len();
        if layout::check(opcode, body).is_err() {
            return Ok(decl);
        }
        match mcap::parse_record(opcode, body) {
            Ok(Record::Schema { header, data }) => {
                found
                    .schemas
                    .insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Ok(Record::Channel(c)) => {
                found.channels.insert(c.id, c);
            }
            Ok(_) => {}
            Err(_) => return Ok(decl),
        }
    }
    decl = found;
    Ok(decl)
}

/// The summary section where the footer says it begins (`start`, ending at the footer at
/// `footer_at`), if the CRC over it and the footer checks out.
fn pointed_summary(
    input: &mut Input,
    start: u64,
    footer_at: u64,
    crc: u32,
) -> Result<Option<Vec<u8>>> {
    let magic = mcap::MAGIC.len() as u64;
    if start < magic || start >= footer_at || footer_at - start > MAX_RECORD_BYTES {
        return Ok(None);
    }
    // The CRC covers the summary section and the footer up to its CRC field.
    let mut section = vec![0u8; (footer_at - start) as usize + 9 + 16];
    input.read_at(start, &mut section)?;
    if crc != 0 && crc32fast::hash(&section) != crc {
        return Ok(None);
    }
    section.truncate((footer_at - start) as usize);
    Ok(Some(section))
}

/// The summary section as what lies between the data end record and the footer at
/// `footer_at`, for a file whose footer points to the wrong place (bytes were lost or added
/// before it): its records must then parse and fill it exactly.
fn summary_after_data_end(input: &mut Input, footer_at: u64) -> Result<Option<Vec<u8>>> {
    const DATA_END: [u8; 9] = [op::DATA_END, 4, 0, 0, 0, 0, 0, 0, 0];
    let from = footer_at
        .saturating_sub(MAX_RECORD_BYTES)
        .max(mcap::MAGIC.len() as u64);
    let mut tail = vec![0u8; (footer_at - from) as usize];
    input.read_at(from, &mut tail)?;
    let Some(at) = tail.windows(DATA_END.len()).rposition(|w| w == DATA_END) else {
        return Ok(None);
    };
    let start = at + DATA_END.len() + 4;
    Ok((start <= tail.len()).then(|| tail.split_off(start)))
}
