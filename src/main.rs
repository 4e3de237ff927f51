//! The `qnav` command: parses the command line and hands over to `qnav::cli`.
//!
//! Exit codes: 0 success, 1 a failure, 2 a usage or config error (and a run directory in use),
//! 130 interrupted. A message that cannot be written (stderr full or a closed pipe) changes
//! none of them: the code is then the only report left, so it must still say what happened, and
//! a success stays a success. Help or version text that cannot be written to stdout is a
//! failure (1), except for a reader that went away (`qnav --help | head -1`).

use std::io::Write;

fn main() {
    let args = match qnav::cli::Cli::try_parse_args() {
        Ok(args) => args,
        Err(e) => std::process::exit(parse_error(&e)),
    };
    if let Err(e) = qnav::cli::run(args) {
        // A reader that went away (`qnav eval ... | head -1`) is not an error of ours.
        if let qnav::Error::Io { source, .. } = &e
            && source.kind() == std::io::ErrorKind::BrokenPipe
        {
            return;
        }
        let _ = writeln!(std::io::stderr(), "qnav: error: {e}");
        std::process::exit(match e {
            qnav::Error::Usage { .. } | qnav::Error::Config { .. } | qnav::Error::Busy { .. } => 2,
            qnav::Error::Interrupted { .. } => 130,
            _ => 1,
        });
    }
}

/// Prints what clap has to say (help and version on stdout, usage errors on stderr) and gives
/// the exit code: clap's own, or 1 if help or version text could not be written.
fn parse_error(e: &clap::Error) -> i32 {
    let printed = e
        .print()
        .and_then(|()| std::io::stdout().flush())
        .and_then(|()| std::io::stderr().flush());
    let to_stdout = !e.use_stderr();
    match printed {
        Err(err) if to_stdout && err.kind() != std::io::ErrorKind::BrokenPipe => {
            let _ = writeln!(std::io::stderr(), "qnav: error: stdout: {err}");
            1
        }
        _ => e.exit_code(),
    }
}
