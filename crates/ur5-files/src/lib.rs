//! The files of a `ur5 move-place` or `ur5 trace` run, for the `ur5` command and the Python
//! binding alike: the MCAP log for Foxglove ([`log`], written through the Foxglove SDK), the PNG
//! figure ([`plot`]), both from the run's [`RunView`], the run for a UR controller (a URScript
//! program and a CSV file, [`export`]), and any other file written whole or not at all
//! ([`write_whole`]). Nothing here parses arguments or prints.

#![deny(missing_docs)]

mod atomic;
pub mod export;
#[cfg(test)]
mod fixtures;
pub mod log;
pub mod plot;
pub mod run;

pub use atomic::{exit_removing_partial_files, same_file, write_whole};
pub use export::{ExportError, Replay, ServoOptions, write_csv, write_urscript};
pub use log::{LogError, write_mcap, write_mcap_to};
pub use plot::{
    PLOT_SIZE, PlotError, write_plot, write_plot_to, write_trace_plot, write_trace_plot_to,
    write_trajectory_plot,
};
pub use run::{
    RunLog, RunView, SegmentOutcome, TRAJECTORY_SEGMENTS, TraceLog, TrajectoryLog, trajectory_steps,
};
