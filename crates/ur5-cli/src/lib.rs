//! The files of a `ur5 move-place` run, for the `ur5` command and other front ends (the Python
//! binding): the MCAP log for Foxglove ([`log`]) and the PNG figure ([`plot`]), each written
//! whole or not at all. Nothing here parses arguments or prints.

mod atomic;
pub mod log;
pub mod plot;

pub use atomic::write_whole;
pub use log::{LogError, RunLog, write_mcap, write_mcap_to};
pub use plot::{PLOT_SIZE, PlotError, write_plot, write_plot_to};
