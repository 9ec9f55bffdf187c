//! The `hugbench` benchmark suite: CLI, experiment protocols and their shared machinery
//! (atomic I/O, the demonstration dataset format, progress reporting, statistics,
//! parameter sweeps, thread pools).

pub mod cli;
pub mod commands;
pub mod dataset;
pub mod error;
pub mod generate;
pub mod io;
pub mod jobs;
pub mod offline;
pub mod online;
pub mod plots;
pub mod progress;
pub mod render;
pub mod report;
pub mod stats;
pub mod sweep;

pub use error::{Error, Result};
