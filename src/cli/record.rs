//! `qnav record repair`.

use crate::error::{Error, Result};
use clap::Subcommand;
use std::path::PathBuf;

/// Recording subcommands.
#[derive(Debug, Subcommand)]
pub enum RecordCommand {
    /// Rewrite an MCAP recording that was cut short (a killed run) into a complete file: every
    /// message of its complete chunks, with a summary, indexes and a footer.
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
            let name = input.display();
            if r.complete {
                println!("{name}: complete already (footer and summary present)");
            } else if r.data_complete {
                println!("{name}: every chunk is complete; the summary or footer was cut");
            } else {
                println!("{name}: cut short: no footer");
            }
            let times = match r.log_time_ns {
                Some((first, last)) => format!(
                    ", log times {} s to {} s (the last complete message)",
                    seconds(first),
                    seconds(last)
                ),
                None => String::new(),
            };
            println!(
                "kept: {} messages on {} channels ({} schemas) from {} complete chunks{times}",
                r.messages, r.channels, r.schemas, r.chunks
            );
            if r.attachments > 0 || r.metadata > 0 {
                println!(
                    "kept: {} attachments, {} metadata records",
                    r.attachments, r.metadata
                );
            }
            match &r.dropped {
                Some(what) => println!(
                    "dropped: the torn tail, {} of {} bytes, from byte {}: {what}",
                    r.dropped_bytes, r.input_bytes, r.kept_bytes
                ),
                None => println!("dropped: nothing ({} bytes read)", r.input_bytes),
            }
            eprintln!("wrote {}", output.display());
            Ok(())
        }
    }
}

/// Nanoseconds as exact seconds, like 12.345000000.
fn seconds(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}
