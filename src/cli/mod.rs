//! Command-line front ends: argument definitions and commands for `hint2c` and
//! `hint2`. The binaries in `src/bin/` only call [`hint2c::main`] and
//! [`hint2::main`].
//!
//! Exit codes (both tools): [`EXIT_OK`] 0, [`EXIT_REJECTED`] 1 (the spec was
//! refused), [`EXIT_USAGE`] 2 (bad arguments, unreadable or invalid input files).

pub mod eval;
pub mod family;
pub mod hint2;
pub mod hint2c;
pub mod models;
pub mod runtime;
pub mod sim;

use std::path::Path;

use crate::env::Env;

pub const EXIT_OK: i32 = 0;
pub const EXIT_REJECTED: i32 = 1;
pub const EXIT_USAGE: i32 = 2;

/// Stack size of the thread that runs a command: deep formulas recurse.
const STACK: usize = 256 << 20;

/// `print!` for the commands: writes to standard output and turns a write
/// error into a [`Failure`] (`?` it): a closed pipe (`hint2c … | head`) ends
/// the command quietly with exit 0, any other error (`> /dev/full`) is exit 2
/// naming it. Nothing panics on a bad standard output.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!($($t)*))?
    };
}

/// `println!` for the commands; see [`out!`].
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))?
    };
    ($($t:tt)*) => {{
        $crate::cli::write_stdout(format_args!($($t)*))?;
        $crate::cli::write_stdout(format_args!("\n"))?
    }};
}

pub(crate) use {out, outln};

/// Writes `args` to standard output; see [`out!`].
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<(), Failure> {
    use std::io::Write;
    std::io::stdout()
        .lock()
        .write_fmt(args)
        .map_err(Failure::stdout)
}

/// Runs `f` on a thread with a large stack and returns its exit code.
pub(crate) fn run_with_big_stack(f: impl FnOnce() -> i32 + Send + 'static) -> i32 {
    match std::thread::Builder::new().stack_size(STACK).spawn(f) {
        Ok(h) => h.join().unwrap_or_else(|_| {
            eprintln!("error: internal error (a bug in hint2); please report it");
            EXIT_USAGE
        }),
        Err(e) => {
            eprintln!("error: cannot start the worker thread: {e}");
            EXIT_USAGE
        }
    }
}

/// A failure that ends a command with a message and an exit code.
pub(crate) struct Failure {
    pub code: i32,
    pub message: Option<String>,
}

impl Failure {
    pub fn usage(message: impl Into<String>) -> Failure {
        Failure {
            code: EXIT_USAGE,
            message: Some(message.into()),
        }
    }

    /// Standard output failed: a closed pipe is not an error (exit 0, no
    /// message), anything else is exit 2 with the error.
    pub fn stdout(e: std::io::Error) -> Failure {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Failure {
                code: EXIT_OK,
                message: None,
            }
        } else {
            Failure::usage(format!("cannot write to standard output: {e}"))
        }
    }

    /// The spec was refused; diagnostics were already printed.
    pub fn rejected() -> Failure {
        Failure {
            code: EXIT_REJECTED,
            message: None,
        }
    }
}

/// A runtime error ends a command with exit 2 and its message.
impl From<crate::runtime::ControlError> for Failure {
    fn from(e: crate::runtime::ControlError) -> Failure {
        Failure::usage(e.to_string())
    }
}

pub(crate) fn finish(r: Result<(), Failure>) -> i32 {
    use std::io::Write;
    match r {
        // What is still buffered must reach standard output, or be an error.
        Ok(()) => match std::io::stdout().flush() {
            Ok(()) => EXIT_OK,
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => EXIT_OK,
            Err(e) => {
                eprintln!("error: cannot write to standard output: {e}");
                EXIT_USAGE
            }
        },
        Err(f) => {
            if let Some(m) = f.message {
                eprintln!("error: {m}");
            }
            f.code
        }
    }
}

pub(crate) use crate::fsutil::{MAX_ENV_INPUT, MAX_TEXT_INPUT as MAX_INPUT};

pub(crate) fn read_file(path: &Path, what: &str) -> Result<String, Failure> {
    read_file_limited(path, what, MAX_INPUT)
}

/// Reads a UTF-8 text file of at most `limit` bytes (checked while reading, so
/// a device or a file that grows is stopped too).
pub(crate) fn read_file_limited(path: &Path, what: &str, limit: u64) -> Result<String, Failure> {
    use crate::fsutil::{ReadError, read_text_limited};
    read_text_limited(path, limit).map_err(|e| {
        let why = match &e {
            ReadError::TooLarge(_) => format!(
                "{e}, the limit for a{} {what}",
                if what.starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "n"
                } else {
                    ""
                }
            ),
            _ => e.to_string(),
        };
        Failure::usage(format!("cannot read {what} `{}`: {why}", path.display()))
    })
}

pub(crate) fn load_env(path: &Path) -> Result<Env, Failure> {
    load_env_with_text(path).map(|(env, _)| env)
}

/// An env file and its text (an artifact records the text's hash).
pub(crate) fn load_env_with_text(path: &Path) -> Result<(Env, String), Failure> {
    let text = read_file_limited(path, "env file", MAX_ENV_INPUT)?;
    let env = Env::from_json(&text)
        .map_err(|e| Failure::usage(format!("env file `{}`: {e}", path.display())))?;
    Ok((env, text))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder,
/// then a rename, so a reader never sees half a file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    crate::fsutil::write_atomic(path, bytes)
        .map_err(|e| Failure::usage(format!("cannot write `{}`: {e}", path.display())))
}

/// Refuses (exit 2, naming both) an output path that is the same file as
/// one of `inputs` (by device and inode: links and other spellings caught).
pub(crate) fn refuse_same(
    flag: &str,
    out: &Path,
    inputs: &[std::path::PathBuf],
) -> Result<(), Failure> {
    match crate::fsutil::same_as_any(out, inputs) {
        Some(i) => Err(Failure::usage(format!(
            "{flag} `{}` is the same file as the input `{}`; choose another output path",
            out.display(),
            i.display()
        ))),
        None => Ok(()),
    }
}

/// Refuses (exit 2) outputs that are any of `inputs` or one another: `outs`
/// are (flag, path) pairs; the check is by device and inode where the files
/// exist, by name where they do not.
pub(crate) fn refuse_outputs(
    outs: &[(&str, &Path)],
    inputs: &[std::path::PathBuf],
) -> Result<(), Failure> {
    for (flag, p) in outs {
        refuse_same(flag, p, inputs)?;
    }
    for (i, (f1, p1)) in outs.iter().enumerate() {
        for (f2, p2) in &outs[i + 1..] {
            if p1 == p2 || crate::fsutil::same_file(p1, p2) {
                return Err(Failure::usage(format!(
                    "{f1} and {f2} are the same file `{}`",
                    p1.display()
                )));
            }
        }
    }
    Ok(())
}

/// A clap parser for a count in `lo..=hi`: a value outside is refused
/// (exit 2) with the allowed range, before anything is allocated.
pub(crate) fn count(lo: u64, hi: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(lo..=hi)
}
