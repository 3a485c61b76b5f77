//! The files of a `ur5 move-place` run, for the `ur5` command and other front ends (the Python
//! binding): the MCAP log for Foxglove ([`log`]). Nothing here parses arguments or prints.

mod atomic;
pub mod log;

pub use log::{LogError, RunLog, write_mcap, write_mcap_to};
