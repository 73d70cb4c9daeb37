//! Stage 2: the strategy's IK choice on one Cartesian segment's samples.

use nalgebra::Isometry3;

use super::subdivide::{CartesianStep, Refinement};
use super::validate::no_solution;
use crate::error::PlanError;
use crate::path::Strategy;
use crate::settings::PlanSettings;
use crate::strategy::{self, Choice};

/// The IK choices of a Cartesian segment's samples at `grid` (their poses `poses`), from `from`.
pub(super) fn choose_cartesian(
    settings: &PlanSettings,
    step: &CartesianStep,
    grid: &[f64],
    poses: &[Isometry3<f64>],
    from: &Choice,
    first_sample: usize,
    segment: usize,
) -> Result<Vec<Choice>, PlanError> {
    let solver = &step.solver;
    match settings.strategy {
        Strategy::Optimal => {
            let limits = vec![step.limit; poses.len()];
            // A step the continuity check will subdivide into smooth pieces is no jump.
            let mut resolves = |k: usize, a: &Choice, b: &Choice| {
                let u0 = if k == 0 { 0.0 } else { grid[k - 1] };
                matches!(step.refine(u0, a, grid[k], b, 0), Refinement::Resolved(_))
            };
            strategy::optimal(solver, poses, from, &limits, &mut resolves)
                .map_err(|i| no_solution(solver, first_sample + i, segment, &poses[i]))
        }
        greedy => {
            let mut previous = *from;
            let mut out = Vec::with_capacity(poses.len());
            for (i, pose) in poses.iter().enumerate() {
                let choice = solver
                    .greedy(greedy, pose, &previous.q)?
                    .ok_or_else(|| no_solution(solver, first_sample + i, segment, pose))?;
                out.push(choice);
                previous = choice;
            }
            Ok(out)
        }
    }
}
