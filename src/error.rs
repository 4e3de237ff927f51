//! The one error type of the library. Every message says where (file, item, field), what went
//! wrong and what was expected, so that a user can fix the input without reading the code.

use std::path::PathBuf;

/// Everything that can go wrong in qnav, as a value the binary turns into a message and an exit code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file was read but its content is not acceptable. `location` names the item and field
    /// (`walls[3].b`), `message` says what is wrong and what was expected.
    #[error("{}: {location}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Item and field inside the file, like `walls[3].b`, or `-` for the file as a whole.
        location: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A configuration value given to the library is not acceptable. `field` is its path in the
    /// config structs (`repr.near_depth_d`, `physics.mass_scale`), the same name a run's
    /// `summary.json` and a policy file's `spec` use; the command line maps it to its flag.
    #[error("{field}: {message}")]
    Config {
        /// The field, like `train.test_every`.
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A run was stopped by a signal after committing its work; `resume` continues it.
    #[error("interrupted: {message}")]
    Interrupted {
        /// What was kept and how to continue.
        message: String,
    },
    /// A command-line value is not acceptable.
    #[error("{option}: {message}")]
    Usage {
        /// The option, like `--pose`.
        option: String,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl Error {
    /// Builds an [`Error::Invalid`].
    pub fn invalid(
        path: impl Into<PathBuf>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Invalid {
            path: path.into(),
            location: location.into(),
            message: message.into(),
        }
    }

    /// Builds an [`Error::Config`].
    pub fn config(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Config {
            field: field.into(),
            message: message.into(),
        }
    }

    /// Builds an [`Error::Usage`].
    pub fn usage(option: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Usage {
            option: option.into(),
            message: message.into(),
        }
    }

    /// The error as one about the file `path` in which the checked values were found under
    /// `prefix` (`spec`): a field error becomes `path: spec.repr.near_depth_d: ...`.
    pub fn in_file(self, path: &std::path::Path, prefix: &str) -> Self {
        let join = |inner: &str| match (prefix, inner) {
            (p, "" | "-") => p.to_owned(),
            ("" | "-", i) => i.to_owned(),
            (p, i) => format!("{p}.{i}"),
        };
        match self {
            Error::Config { field, message } => Error::invalid(path, join(&field), message),
            e => e,
        }
    }

    /// Builds an [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Reads a whole file as UTF-8, with the path in the error.
pub fn read_to_string(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// Writes a file atomically: the content goes to a temporary file beside it, which is then renamed
/// over the target, so a reader never sees a partial file and an interrupted run leaves none.
/// Only regular files are replaced so: a symbolic link is followed to its target (the link stays),
/// and anything else that exists (`/dev/null`, a pipe, a terminal) is written in place.
pub fn write_atomic(path: &std::path::Path, content: &[u8]) -> Result<()> {
    let target = resolve_links(path)?;
    match std::fs::metadata(&target) {
        Ok(m) if !m.is_file() => {
            use std::io::Write;
            let write = || -> std::io::Result<()> {
                let mut f = std::fs::OpenOptions::new().write(true).open(&target)?;
                f.write_all(content)?;
                f.flush()
            };
            write().map_err(|e| Error::io(path, e))
        }
        _ => replace_regular(&target, content).map_err(|e| match e {
            Error::Io { source, .. } => Error::io(path, source),
            e => e,
        }),
    }
}

/// Follows symbolic links from `path` to the file they name (which may not exist yet).
fn resolve_links(path: &std::path::Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    // The kernel's own limit on links in a path (Linux: 40).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = std::fs::read_link(&p).map_err(|e| Error::io(&p, e))?;
                p = match p.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::invalid(
        path,
        "-",
        "too many levels of symbolic links",
    ))
}

/// The temporary file an atomic write of `path` goes through: hidden, beside it (so that the
/// rename stays on one file system), named for the writing process (`.NAME.tmpPID`).
pub fn temp_path_beside(path: &std::path::Path) -> Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::invalid(path, "-", "expected a file path, not a directory"))?;
    Ok(dir.join(format!(
        ".{}.tmp{}",
        file_name.to_string_lossy(),
        std::process::id()
    )))
}

fn replace_regular(path: &std::path::Path, content: &[u8]) -> Result<()> {
    use std::io::Write;
    let tmp = temp_path_beside(path)?;
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(content)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}
