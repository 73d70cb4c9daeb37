//! The urkin report run: what `urkin report` does between its command line and the report
//! library.
//!
//! [`load_set`] reads and validates a report set ([`set`]: the set file, its experiments and its
//! example path file, or the built-in default set embedded in the binary) before anything is
//! computed; [`build_report`] ([`build`]) runs the experiments with urkin-analysis (or reads
//! their stored results), plans and exports the trajectory, turns the results into the plain
//! tables and series `urkin-report` draws, and commits the report atomically.
//!
//! This is application code, kept out of `urkin-report` so that the report library knows
//! nothing of experiments, plans or exports; it is a library (not a module of the binary) so
//! its tests can build reports directly.

#![warn(missing_docs)]

pub mod build;
pub mod calibration_rows;
pub mod set;

pub use build::{BuildOptions, BuildOutcome, StageTime, build_report};
pub use set::{ReportSet, SetSource, load_set, preset_robot};
