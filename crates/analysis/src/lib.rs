//! Workspace sweeps for UR/TM-type arms: where the singular regions are, how often Algorithms 1
//! and 2 agree, and how the planner's strategies behave on random paths.
//!
//! An [`Experiment`] (parsed from a TOML file by `urkin_formats::experiment`) names a robot, a previous
//! configuration and one or more sweeps over a [`Region`]. [`run_experiment`] computes every
//! sample in parallel (rayon; one shared immutable model, scratch per worker) and streams the
//! rows to Parquet in fixed chunks ([`sweep`]), cutting large sweeps into part files
//! ([`parts`]), so memory stays bounded whatever the sweep's size and the files are
//! byte-identical for any thread count. `--shard K/N` style [`Shard`]s split a sweep into
//! independent jobs; [`merge_shards`] joins them.

mod columns;
pub mod error;
pub mod merge;
pub mod parts;
pub mod paths;
pub mod region;
pub mod run;
pub mod sample;
pub mod schema;
pub mod summary;
pub mod sweep;

pub use error::{AnalysisError, Result};
pub use merge::merge_shards;
pub use region::{CartesianGrid, Orientations, Region, Sampler};
pub use run::{RunManifest, RunOutput, run_experiment};
pub use sample::SampleRow;
pub use schema::{PathColumn, SweepColumn, sweep_columns, sweep_schema};
pub use summary::SweepSummary;
pub use sweep::{Shard, SweepOptions, SweepRecord};
pub use urkin_formats::experiment::{Experiment, SweepSpec};
