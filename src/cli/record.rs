//! `qnav record repair`.

use crate::error::{Error, Result};
use clap::Subcommand;
use std::path::PathBuf;

/// Recording subcommands.
#[derive(Debug, Subcommand)]
pub enum RecordCommand {
    /// Rewrite an MCAP recording that was cut short (a killed run) or damaged into a complete
    /// file: every message of its intact chunks, with a summary, indexes and a footer. Damaged
    /// stretches are skipped and listed; the chunks after them are kept.
    ///
    /// Example: qnav record repair killed.mcap -o fixed.mcap
    Repair {
        /// The recording to read.
        input: PathBuf,
        /// Where to write the repaired recording (not the input itself).
        #[arg(short, long, value_name = "OUT.mcap")]
        output: PathBuf,
    },
}

/// Runs a recording subcommand.
pub fn run(cmd: RecordCommand) -> Result<()> {
    match cmd {
        RecordCommand::Repair { input, output } => {
            if output.as_os_str().is_empty() {
                return Err(Error::usage(
                    "-o/--output",
                    "is empty; expected a file path",
                ));
            }
            let r = crate::record::repair(&input, &output)?;
            report(&input.display().to_string(), &r)?;
            crate::error::note!("wrote {}", output.display());
            Ok(())
        }
    }
}

/// The most damaged stretches and refused records listed one by one; the rest are counted.
const LISTED: usize = 20;

/// What a repair kept and dropped, on stdout (on stderr when the repaired file went to stdout).
fn report(name: &str, r: &crate::record::RepairReport) -> Result<()> {
    let end = if r.complete {
        "footer and summary present"
    } else if r.data_complete {
        "every chunk is there; the summary or footer was cut"
    } else {
        "cut short: no footer"
    };
    match r.damaged.len() {
        0 if r.complete => outln!("{name}: complete already ({end})")?,
        0 => outln!("{name}: {end}")?,
        n => outln!(
            "{name}: damaged: {n} stretch{} could not be read and {} skipped; {end}",
            if n == 1 { "" } else { "es" },
            if n == 1 { "was" } else { "were" }
        )?,
    }
    let times = match r.log_time_ns {
        Some((first, last)) => format!(
            ", log times {} s to {} s (the last complete message)",
            seconds(first),
            seconds(last)
        ),
        None => String::new(),
    };
    outln!(
        "kept: {} messages on {} channels ({} schemas) from {} complete chunks{times}",
        r.messages,
        r.channels,
        r.schemas,
        r.chunks
    )?;
    if r.attachments > 0 || r.metadata > 0 {
        outln!(
            "kept: {} attachments, {} metadata records",
            r.attachments,
            r.metadata
        )?;
    }
    if r.channels_from_summary > 0 {
        outln!(
            "kept: {} channels declared from the summary section (their own declaration was damaged)",
            r.channels_from_summary
        )?;
    }
    for d in r.damaged.iter().take(LISTED) {
        outln!(
            "skipped: bytes {} to {} ({} bytes): {}; the next intact record begins at byte {}",
            d.start,
            d.end,
            d.end - d.start,
            d.what,
            d.end
        )?;
    }
    if r.damaged.len() > LISTED {
        outln!(
            "skipped: {} more damaged stretches",
            r.damaged.len() - LISTED
        )?;
    }
    if r.undeclared_messages > 0 {
        outln!(
            "dropped: {} messages of intact chunks, on channels declared only in damaged stretches",
            r.undeclared_messages
        )?;
    }
    for what in r.refused.iter().take(LISTED) {
        outln!("dropped: {what}")?;
    }
    if r.refused.len() > LISTED {
        outln!("dropped: {} more records", r.refused.len() - LISTED)?;
    }
    match &r.dropped {
        Some(what) => outln!(
            "dropped: the torn tail, {} of {} bytes, from byte {}: {what}",
            r.dropped_bytes,
            r.input_bytes,
            r.kept_bytes
        ),
        None if r.damaged.is_empty() => {
            outln!("dropped: nothing ({} bytes read)", r.input_bytes)
        }
        None => outln!("dropped: no torn tail ({} bytes read)", r.input_bytes),
    }
}

/// Nanoseconds as exact seconds, like 12.345000000.
fn seconds(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}
