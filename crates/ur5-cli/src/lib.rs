//! The files of a `ur5 move-place` or `ur5 trace` run, for the `ur5` command and other front
//! ends (the Python binding): the MCAP log for Foxglove ([`log`]) and the PNG figure
//! ([`plot`]), each written whole or not at all ([`write_whole`] for other files). Nothing here
//! parses arguments or prints.

mod atomic;
#[cfg(test)]
mod fixtures;
pub mod log;
pub mod plot;
pub mod run;

pub use atomic::write_whole;
pub use log::{
    LogError, write_mcap, write_mcap_to, write_trace_mcap, write_trace_mcap_to, write_view_mcap,
    write_view_mcap_to,
};
pub use plot::{
    PLOT_SIZE, PlotError, write_plot, write_plot_to, write_trace_plot, write_trace_plot_to,
};
pub use run::{RunLog, RunView, SegmentOutcome, TraceLog};
