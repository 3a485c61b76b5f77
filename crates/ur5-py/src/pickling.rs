//! Pickling and copying of the binding's objects: `__reduce__` gives `ur5._pickle.restore`
//! and the object's kind and state, its core values serialized by serde in postcard's binary
//! form (floats bit for bit) behind the version of ur5 that wrote them and followed by a
//! checksum of them, so that damaged bytes are refused rather than read. (Like any pickle, a
//! state crafted on purpose is not safe to load: pickle itself runs what it is given.)

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error;

/// What `__reduce__` returns: the function that rebuilds, and its arguments (kind, state).
pub(crate) type Reduced<'py> = (Bound<'py, PyAny>, (&'static str, Bound<'py, PyBytes>));

/// The reduction of an object of class `kind` whose state is `value`.
pub(crate) fn reduce<'py, T: Serialize>(
    py: Python<'py>,
    kind: &'static str,
    value: &T,
) -> PyResult<Reduced<'py>> {
    let bytes = state(kind, value)?;
    let restore = py.import("ur5._pickle")?.getattr("restore")?;
    Ok((restore, (kind, PyBytes::new(py, &bytes))))
}

/// The stored state of `value` (a `kind`): the version of ur5, the value, and the
/// [`checksum`] of the value's bytes (8 bytes, little-endian).
pub(crate) fn state<T: Serialize>(kind: &str, value: &T) -> PyResult<Vec<u8>> {
    let fault = |e: postcard::Error| error(format!("pickle: cannot store a {kind}: {e}"));
    let mut bytes = postcard::to_stdvec(env!("CARGO_PKG_VERSION")).map_err(fault)?;
    let value = postcard::to_stdvec(value).map_err(fault)?;
    bytes.extend_from_slice(&value);
    bytes.extend_from_slice(&checksum(&value).to_le_bytes());
    Ok(bytes)
}

/// FNV-1a (64 bits) of `bytes`: a check against damage, not against intent.
pub(crate) fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The state of a `kind` stored by [`reduce`]; Ur5Error for bytes that are not one, or were
/// written by another version of ur5.
pub(crate) fn restore<T: DeserializeOwned>(kind: &str, state: &[u8]) -> PyResult<T> {
    let not_one = |e: postcard::Error| error(format!("state: not a pickled ur5.{kind} ({e})"));
    // The version first: another version's layout is not read.
    let (version, rest): (String, &[u8]) = postcard::take_from_bytes(state).map_err(not_one)?;
    if version != env!("CARGO_PKG_VERSION") {
        return Err(error(format!(
            "state: a ur5.{kind} pickled by ur5 {version}, this is ur5 {}",
            env!("CARGO_PKG_VERSION")
        )));
    }
    let damaged = || error(format!("state: not a pickled ur5.{kind} (damaged)"));
    let (value, sum) = rest
        .split_at_checked(rest.len().wrapping_sub(8))
        .ok_or_else(damaged)?;
    if sum != checksum(value).to_le_bytes() {
        return Err(damaged());
    }
    match postcard::take_from_bytes(value).map_err(not_one)? {
        (value, []) => Ok(value),
        _ => Err(damaged()),
    }
}
