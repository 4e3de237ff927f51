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
    /// A run directory is locked by another process, which is training it now.
    #[error(
        "{} is in use by another qnav run (pid {holder}); wait for it or choose another directory",
        dir.display()
    )]
    Busy {
        /// The run directory.
        dir: PathBuf,
        /// The process that holds it, as its lock file names it.
        holder: String,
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

/// `v` as pretty JSON with a final newline, the text of every JSON file qnav writes for `path`.
pub fn json_text<T: serde::Serialize + ?Sized>(path: &std::path::Path, v: &T) -> Result<String> {
    let mut text =
        serde_json::to_string_pretty(v).map_err(|e| Error::invalid(path, "-", e.to_string()))?;
    text.push('\n');
    Ok(text)
}

/// Writes `v` to `path` as [`json_text`], atomically ([`write_atomic`]).
pub fn write_json<T: serde::Serialize + ?Sized>(path: &std::path::Path, v: &T) -> Result<()> {
    write_atomic(path, json_text(path, v)?.as_bytes())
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
/// rename stays on one file system), named for the writing process and unique to this write (`.NAME.tmpPID-NONCE-N`).
pub fn temp_path_beside(path: &std::path::Path) -> Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::invalid(path, "-", "expected a file path, not a directory"))?;
    // The pid alone is not unique where processes of several hosts share a directory (every
    // Kubernetes pod's first process is pid 1): a per-process nonce and a counter make it so.
    static NONCE: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    static COUNT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let nonce = NONCE.get_or_init(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        t ^ u64::from(std::process::id()).rotate_left(32)
    });
    let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    Ok(dir.join(format!(
        ".{}.tmp{}-{nonce:x}-{n}",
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
