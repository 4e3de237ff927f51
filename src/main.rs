//! The `qnav` command: parses the command line and hands over to `qnav::cli`.

use clap::Parser;

fn main() {
    let args = qnav::cli::Cli::parse();
    if let Err(e) = qnav::cli::run(args) {
        // A reader that went away (`qnav eval ... | head -1`) is not an error of ours.
        if let qnav::Error::Io { source, .. } = &e
            && source.kind() == std::io::ErrorKind::BrokenPipe
        {
            return;
        }
        eprintln!("qnav: error: {e}");
        std::process::exit(match e {
            qnav::Error::Usage { .. } | qnav::Error::Config { .. } | qnav::Error::Busy { .. } => 2,
            qnav::Error::Interrupted { .. } => 130,
            _ => 1,
        });
    }
}
