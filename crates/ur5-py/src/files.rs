//! The files of a task result, `write_mcap` and `plot` of `MovePlaceResult` and `TraceResult`:
//! the errors of [`ur5_files`]'s writers as Python exceptions.

use std::io;
use std::path::Path;

use pyo3::exceptions::{PyFileNotFoundError, PyIsADirectoryError, PyOSError};
use pyo3::prelude::*;
use ur5_files::{LogError, PlotError};

use crate::error;

/// `ENOENT` and `EISDIR`, alike on Linux, macOS, the BSDs and Windows' C runtime.
const ENOENT: i32 = 2;
const EISDIR: i32 = 21;

/// A file-system error of writing `path`: the OSError of its errno with `filename` set
/// (FileNotFoundError for a missing directory, PermissionError for an unwritable one, …), as
/// Python's own `open(path, "w")` raises it.
fn os_error(path: &Path, e: &io::Error) -> PyErr {
    let text = e.to_string();
    let filename = path.to_string_lossy().into_owned();
    // The errno, or the `(os error N)` that std writes after the message of an OS error, kept
    // in the text of tempfile's error that wraps one with the temporary file's path.
    let os_error = text.find(" (os error ").map(|i| {
        let code = text[i + " (os error ".len()..]
            .split(')')
            .next()
            .unwrap_or("");
        (&text[..i], code.parse::<i32>().ok())
    });
    match (e.raw_os_error(), os_error) {
        // OSError(errno, strerror, filename) picks the subclass of the errno.
        (Some(errno), Some((strerror, _))) => {
            PyOSError::new_err((errno, strerror.to_owned(), filename))
        }
        (Some(errno), None) => PyOSError::new_err((errno, text, filename)),
        (None, Some((strerror, Some(errno)))) => {
            PyOSError::new_err((errno, strerror.to_owned(), filename))
        }
        // No errno: the subclass of the error's kind, with the path in the message.
        _ => PyErr::from(io::Error::new(e.kind(), format!("{text}: {filename}"))),
    }
}

/// A path that names no file: "" as FileNotFoundError, "/" or "dir/.." as IsADirectoryError.
fn no_file(path: &Path, message: String) -> PyErr {
    let filename = path.to_string_lossy().into_owned();
    if path.as_os_str().is_empty() {
        PyFileNotFoundError::new_err((ENOENT, message, filename))
    } else {
        PyIsADirectoryError::new_err((EISDIR, message, filename))
    }
}

/// The first I/O error in the chain of `e`, however deep the writers wrapped it
/// (`LogError::Io`, the MCAP writer's `Io`, `PlotError::Io`).
fn io_source<'a>(e: &'a (dyn std::error::Error + 'static)) -> Option<&'a io::Error> {
    let mut next = Some(e);
    while let Some(e) = next {
        if let Some(io) = e.downcast_ref::<io::Error>() {
            return Some(io);
        }
        next = e.source();
    }
    None
}

/// A log that could not be written to `path`: OSError for the file system, Ur5Error (the
/// message starting with `path:`) for anything else.
pub(crate) fn log_error(path: &Path, e: &LogError) -> PyErr {
    match (e, io_source(e)) {
        (LogError::Path(_), _) => no_file(path, e.to_string()),
        (_, Some(io)) => os_error(path, io),
        _ => error(format!("path: {}: {e}", path.display())),
    }
}

/// An export that could not be written to `path`: OSError for the file system, Ur5Error for a
/// refused run or options (the reason).
pub(crate) fn export_error(path: &Path, e: &ur5_files::ExportError) -> PyErr {
    match e {
        ur5_files::ExportError::Io(io) => os_error(path, io),
        ur5_files::ExportError::Refused(reason) => error(reason.clone()),
    }
}

/// `result.to_urscript`: the program of `replay` written to `path`, as [`export_error`].
pub(crate) fn to_urscript(
    path: &Path,
    replay: &ur5_files::Replay,
    lookahead_time: f64,
    gain: f64,
) -> PyResult<()> {
    let options = ur5_files::ServoOptions {
        lookahead_time,
        gain,
    };
    ur5_files::write_urscript(path, replay, &options).map_err(|e| export_error(path, &e))
}

/// `result.to_csv`: the CSV of `replay` written to `path`; OSError.
pub(crate) fn to_csv(path: &Path, replay: &ur5_files::Replay) -> PyResult<()> {
    ur5_files::write_csv(path, replay).map_err(|e| os_error(path, &e))
}

/// A figure that could not be written to `path`, as [`log_error`].
pub(crate) fn plot_error(path: &Path, e: &PlotError) -> PyErr {
    match (e, io_source(e)) {
        (PlotError::Path(_), _) => no_file(path, e.to_string()),
        (_, Some(io)) => os_error(path, io),
        _ => error(format!("path: {}: {e}", path.display())),
    }
}
