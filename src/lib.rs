//! Umbrella crate of the `ur5` workspace: re-exports [`ur5_core`] so that the top-level
//! benchmarks can use it under one name. The core's tests live in `crates/ur5-core/tests/`.
pub use ur5_core::*;
