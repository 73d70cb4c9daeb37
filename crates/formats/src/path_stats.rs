//! The `[paths]` table of an experiment file: how many seeded random LIN paths to plan, of what
//! size, with which of the planner's strategies. `urkin-analysis` draws and plans them.

use std::f64::consts::PI;

use urkin_kinematics::RobotModel;
use urkin_planner::plan::MAX_SEGMENT_SAMPLES;
use urkin_planner::{PlanSettings, Strategy};

use crate::experiment::ExperimentError;

/// The strategies in the order rows are sorted by, with their names.
pub const STRATEGY_ORDER: [Strategy; 3] = [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal];

/// Most paths one experiment may ask for.
pub const MAX_PATH_COUNT: usize = 100_000;

/// Longest path length (m) an experiment may ask for; no UR/TM arm reaches this far across.
pub const MAX_PATH_LENGTH_M: f64 = 5.0;

fn experiment(message: String) -> ExperimentError {
    ExperimentError::Invalid(message)
}

fn default_strategies() -> Vec<String> {
    STRATEGY_ORDER
        .iter()
        .map(|s| s.name().to_string())
        .collect()
}

/// A path-statistics experiment: how many random LIN paths, of what size, planned how.
///
/// In TOML or JSON, every field but `count`, `seed`, `length_m` and `rotation_rad` is optional:
///
/// ```toml
/// count = 100
/// seed = 7
/// length_m = [0.1, 0.4]          # uniform in [min, max] (m)
/// rotation_rad = [0.0, 1.0]      # uniform in [min, max] (rad)
/// strategies = ["alg1", "alg2", "optimal"]   # the default
/// max_linear_step = 0.005        # optional: overrides the planner's default sampling (m)
/// max_angular_step = 0.02        # optional: overrides the planner's default sampling (rad)
/// ```
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PathStatsSpec {
    /// Number of paths, 1 to [`MAX_PATH_COUNT`]; their ids are `0..count`.
    pub count: usize,
    /// Seed of the experiment; path `i` depends only on `(seed, i)`.
    pub seed: u64,
    /// Range `[min, max]` of the TCP translation from start to end (m), `0 < min <= max <=`
    /// [`MAX_PATH_LENGTH_M`].
    pub length_m: [f64; 2],
    /// Range `[min, max]` of the TCP rotation from start to end (rad), `0 <= min <= max <= pi`.
    pub rotation_rad: [f64; 2],
    /// Strategy names (`alg1`, `alg2`, `optimal`), each at most once; default all three.
    #[serde(default = "default_strategies")]
    pub strategies: Vec<String>,
    /// Overrides the planner's largest TCP translation between path samples (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_linear_step: Option<f64>,
    /// Overrides the planner's largest TCP rotation between path samples (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_angular_step: Option<f64>,
}

fn check_range(
    field: &str,
    range: [f64; 2],
    min_allowed: f64,
    strict: bool,
    max_allowed: f64,
) -> Result<(), ExperimentError> {
    let [lo, hi] = range;
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(experiment(format!(
            "{field} = [{lo}, {hi}] must hold two finite numbers"
        )));
    }
    let low_ok = if strict {
        lo > min_allowed
    } else {
        lo >= min_allowed
    };
    if !low_ok {
        let relation = if strict { ">" } else { ">=" };
        return Err(experiment(format!(
            "{field} = [{lo}, {hi}]: the minimum must be {relation} {min_allowed}"
        )));
    }
    if lo > hi {
        return Err(experiment(format!(
            "{field} = [{lo}, {hi}]: the minimum exceeds the maximum"
        )));
    }
    if hi > max_allowed {
        return Err(experiment(format!(
            "{field} = [{lo}, {hi}]: the maximum must be at most {max_allowed}"
        )));
    }
    Ok(())
}

impl PathStatsSpec {
    /// Checks every field; the message names the field at fault.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        if self.count == 0 || self.count > MAX_PATH_COUNT {
            return Err(experiment(format!(
                "count = {} must lie in 1..={MAX_PATH_COUNT}",
                self.count
            )));
        }
        check_range("length_m", self.length_m, 0.0, true, MAX_PATH_LENGTH_M)?;
        check_range("rotation_rad", self.rotation_rad, 0.0, false, PI)?;
        self.selected_strategies()?;
        for (field, value) in [
            ("max_linear_step", self.max_linear_step),
            ("max_angular_step", self.max_angular_step),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(experiment(format!(
                    "{field} = {v} must be a positive finite number"
                )));
            }
        }
        // The planner refuses segments cut into too many samples; say so up front (the
        // default sampling, 5 mm and 0.02 rad, is well inside the limit for these ranges).
        for (field, extent, step) in [
            ("max_linear_step", self.length_m[1], self.max_linear_step),
            (
                "max_angular_step",
                self.rotation_rad[1],
                self.max_angular_step,
            ),
        ] {
            let Some(step) = step else { continue };
            let samples = (extent / step).ceil();
            if samples > MAX_SEGMENT_SAMPLES as f64 {
                return Err(experiment(format!(
                    "{field} = {step} would cut the longest path into {samples:.0} samples (the \
                     planner allows {MAX_SEGMENT_SAMPLES}); raise it"
                )));
            }
        }
        Ok(())
    }

    /// The strategies asked for, in the order rows are sorted by ([`STRATEGY_ORDER`]).
    pub fn selected_strategies(&self) -> Result<Vec<Strategy>, ExperimentError> {
        if self.strategies.is_empty() {
            return Err(experiment(
                "strategies is empty; give at least one of alg1, alg2, optimal".into(),
            ));
        }
        let mut seen: Vec<Strategy> = Vec::with_capacity(self.strategies.len());
        for name in &self.strategies {
            let strategy = Strategy::from_name(name).map_err(|_| {
                experiment(format!(
                    "strategies: unknown strategy {name:?}; known: alg1, alg2, optimal"
                ))
            })?;
            if seen.contains(&strategy) {
                return Err(experiment(format!(
                    "strategies: {name:?} is listed more than once"
                )));
            }
            seen.push(strategy);
        }
        Ok(STRATEGY_ORDER
            .into_iter()
            .filter(|s| seen.contains(s))
            .collect())
    }

    /// The planner settings for `model` and `strategy`: the model's defaults with jumps allowed
    /// and this experiment's sampling overrides.
    pub fn plan_settings(&self, model: &RobotModel, strategy: Strategy) -> PlanSettings {
        let mut s = PlanSettings::defaults_for(model);
        s.strategy = strategy;
        s.allow_jumps = true;
        if let Some(v) = self.max_linear_step {
            s.max_linear_step = v;
        }
        if let Some(v) = self.max_angular_step {
            s.max_angular_step = v;
        }
        s
    }
}
