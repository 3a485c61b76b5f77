//! Umbrella crate of the `ur5` workspace: re-exports [`ur5_core`] so that the
//! top-level integration tests and benchmarks can use it under one name.
pub use ur5_core::*;
