//! Files written whole or not at all: into a temporary file beside the destination, synced and
//! renamed over it on success. A temporary file that is dropped before [`commit`] is deleted, so
//! an error at any point leaves the destination as it was (absent, or the previous file).

use std::ffi::{OsStr, OsString};
use std::io::{self, Write};
use std::path::Path;

use tempfile::NamedTempFile;

/// The directory and the file name of `path` (the directory is `.` for a bare name); `None` if
/// the path names no file (`/`, `..`).
pub(crate) fn split(path: &Path) -> Option<(&Path, &OsStr)> {
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some((dir, name))
}

/// A new temporary file in `dir`, hidden and named after `name`: `.NAME.XXXXXX.partial`, with the
/// permissions of any new file (0666 less the umask on Unix).
pub(crate) fn temp_in(dir: &Path, name: &OsStr) -> io::Result<NamedTempFile> {
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // The creation mode is masked by the umask, like any new file's.
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}

/// Syncs `tmp` and renames it over `path`; on failure the temporary file is removed.
pub(crate) fn commit(tmp: NamedTempFile, path: &Path) -> io::Result<()> {
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Writes `contents` to `path` whole or not at all.
pub fn write_whole(path: &Path, contents: &[u8]) -> io::Result<()> {
    let (dir, name) = split(path)
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    let mut tmp = temp_in(dir, name)?;
    tmp.write_all(contents)?;
    commit(tmp, path)
}
