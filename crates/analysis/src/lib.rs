//! Workspace sweeps for UR/TM-type arms: where the singular regions are, how often Algorithms 1
//! and 2 agree, and how the planner's strategies behave on random paths.

pub mod error;
pub mod paths;

pub use error::{AnalysisError, Result};
