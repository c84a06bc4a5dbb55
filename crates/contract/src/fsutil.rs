//! File-system helpers shared by the compiler and the runtime: the one
//! atomic writer, the same-file check, and the one SHA-256 of file contents
//! (artifacts record their spec's and env's, bundles their models').

use std::path::Path;

use sha2::{Digest, Sha256};

/// SHA-256 of bytes, as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes `bytes` to `path` so that nothing but a regular file is ever
/// replaced, and a reader never sees half of one:
/// - a regular file (or a new path) is written through a temporary file in
///   the same folder (`tempfile`, a fresh name each time) and a rename;
/// - a symbolic link is followed: its target is replaced the same way, and
///   the link stays;
/// - anything else that exists (a device such as `/dev/null`, a FIFO, a
///   terminal, `/dev/stdout`) is opened and written in place, never renamed
///   over.
///
/// The one file-writing helper of the project.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let target = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path)?,
        _ => path.to_path_buf(),
    };
    match std::fs::metadata(&target) {
        Ok(m) if !m.is_file() => {
            if m.is_dir() {
                return Err(std::io::Error::other("it is a folder"));
            }
            let mut f = std::fs::OpenOptions::new().write(true).open(&target)?;
            return f.write_all(bytes).and_then(|()| f.flush());
        }
        _ => {}
    }
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // A new file gets the mode any new file gets (0666 less the umask, which
    // the OS applies at creation), not tempfile's private 0600.
    use std::os::unix::fs::PermissionsExt;
    let mut tmp = tempfile::Builder::new()
        .prefix(".hint2-")
        .suffix(".tmp")
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    // Keep the permissions of a file that is replaced.
    if let Ok(m) = std::fs::metadata(&target) {
        let _ = std::fs::set_permissions(tmp.path(), m.permissions());
    }
    tmp.persist(&target).map(|_| ()).map_err(|e| e.error)
}

/// Largest text input read (a spec, an artifact, a table): larger files are
/// refused before they are read. The CLI's and the Python package's.
pub const MAX_TEXT_INPUT: u64 = 64 << 20;

/// Largest env file read (a real one is a few kilobytes).
pub const MAX_ENV_INPUT: u64 = 1 << 20;

/// Why [`read_text_limited`] read no text.
#[derive(Debug)]
pub enum ReadError {
    Io(std::io::Error),
    /// The file has more than this many bytes.
    TooLarge(u64),
    NotUtf8(std::string::FromUtf8Error),
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "{e}"),
            ReadError::TooLarge(limit) => write!(f, "it is larger than {} MiB", limit >> 20),
            ReadError::NotUtf8(e) => write!(f, "not UTF-8 text ({e})"),
        }
    }
}

impl std::error::Error for ReadError {}

/// Reads a UTF-8 text file of at most `limit` bytes, the limit checked while
/// reading (so a device, or a file that grows, is stopped too): the one
/// bounded reader of specs, env files and artifacts (the CLI's and the
/// Python package's).
pub fn read_text_limited(path: &Path, limit: u64) -> Result<String, ReadError> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(ReadError::Io)?;
    let mut bytes = Vec::new();
    f.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge(limit));
    }
    String::from_utf8(bytes).map_err(ReadError::NotUtf8)
}

/// The first of `inputs` that is the same file as `out` (by device and
/// inode), if any.
pub fn same_as_any<'a>(out: &Path, inputs: &'a [std::path::PathBuf]) -> Option<&'a Path> {
    inputs
        .iter()
        .map(|p| p.as_path())
        .find(|i| same_file(out, i))
}

/// Are `a` and `b` the same file (same device and inode; false when either
/// does not exist)? Names are not compared: links and `./x` vs `x` are caught.
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn new_files_get_the_mode_of_any_new_file_and_replaced_files_keep_theirs() {
        let d = tempfile::tempdir().unwrap();
        let plain = d.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        let ours = d.path().join("ours");
        write_atomic(&ours, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&ours), mode(&plain));
        std::fs::set_permissions(&ours, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&ours, b"y").unwrap();
        assert_eq!(mode(&ours), 0o640);
        assert_eq!(std::fs::read(&ours).unwrap(), b"y");
    }
}
