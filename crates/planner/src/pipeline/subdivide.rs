//! Checking one Cartesian step and halving it: whether the joint motion between two IK choices
//! follows the path (no joint beyond the jump limit, the joint-space mid-point's TCP near the
//! path), and the samples that make it do so, or the cause of the discontinuity.

use std::f64::consts::PI;

use urkin_kinematics::{Family, Joints, Margins, RobotModel};

use super::{Context, SegmentPath};
use crate::geometry::CartesianPath;
use crate::path::Strategy;
use crate::plan::{CROSSING_MARGIN, MAX_SUBDIVISION_DEPTH};
use crate::report::JumpCause;
use crate::strategy::{Choice, Solver, is_jump};

/// The singularity family nearest to either end of a step, and its margin.
pub(super) fn nearest_singularity(model: &RobotModel, a: &Joints, b: &Joints) -> (Family, f64) {
    let (fa, ma) = Margins::of(model, a).nearest();
    let (fb, mb) = Margins::of(model, b).nearest();
    if ma <= mb { (fa, ma) } else { (fb, mb) }
}

/// One Cartesian segment's step checks: its path, its jump limit, the mid-point tolerance.
pub(super) struct CartesianStep<'a> {
    pub solver: Solver<'a>,
    pub geometry: &'a CartesianPath,
    pub limit: Joints,
    pub tolerance: f64,
}

impl<'a> CartesianStep<'a> {
    /// A step of `segment`, or `None` when the segment follows no Cartesian path (PTP).
    pub fn on(ctx: &Context<'a>, segment: &'a SegmentPath) -> Option<CartesianStep<'a>> {
        Some(CartesianStep {
            solver: ctx.solver,
            geometry: segment.geometry.as_ref()?,
            limit: segment.jump_limit,
            tolerance: ctx.settings.midpoint_tolerance,
        })
    }
}

/// What halving a step found.
pub(super) enum Refinement {
    /// Points to insert between the two ends (possibly none).
    Resolved(Vec<(f64, Choice)>),
    /// A real discontinuity, with its cause.
    Discontinuity(JumpCause),
}

impl CartesianStep<'_> {
    /// How far (m) the TCP at the joint-space mid-point of `a` and `b` lies from the path's
    /// pose half-way between `u0` and `u1`.
    pub fn midpoint_deviation(&self, u0: f64, a: &Joints, u1: f64, b: &Joints) -> f64 {
        let mid: Joints = std::array::from_fn(|j| 0.5 * (a[j] + b[j]));
        let Ok(tcp) = self.solver.model.forward(&mid) else {
            return f64::INFINITY;
        };
        let wanted = self.geometry.pose(0.5 * (u0 + u1));
        (tcp.translation.vector - wanted.translation.vector).norm()
    }

    /// Whether the step from `a` at `u0` to `b` at `u1` follows the path.
    pub fn is_smooth(&self, u0: f64, a: &Joints, u1: f64, b: &Joints) -> bool {
        !is_jump(&self.limit, a, b) && self.midpoint_deviation(u0, a, u1, b) <= self.tolerance
    }

    /// The cause of a discontinuity between `a` and `b`.
    pub fn classify(&self, a: &Choice, b: &Choice) -> JumpCause {
        let (family, margin) = nearest_singularity(self.solver.model, &a.q, &b.q);
        if margin < CROSSING_MARGIN {
            JumpCause::SingularCrossing { family, margin }
        } else if a.slot != b.slot {
            JumpCause::BranchChange {
                from: a.slot,
                to: b.slot,
            }
        } else if (0..6).any(|j| (b.q[j] - a.q[j]).abs() > PI) {
            JumpCause::Winding
        } else {
            JumpCause::Unresolved
        }
    }

    /// The sampling every strategy chooses on: the equal steps `base`, plus the samples that make
    /// Algorithm 1's greedy path smooth where the joints move fast (next to a singularity), plus
    /// those that make the start's own branch smooth for as long as it continues. With one grid
    /// for all strategies, legitimately fast motion is not mistaken for a jump by the optimal
    /// search, and the strategies' travels compare like for like. The start's branch needs its
    /// own samples: past a near miss of the wrist singular set, Algorithm 1 takes the other wrist
    /// branch, while staying on the start's turns q4 and q6 by up to pi within a few base steps,
    /// and a step of more than pi would be taken at the wrong winding.
    pub fn adaptive_grid(&self, from: &Choice, base: &[f64]) -> Vec<f64> {
        let mut grid = Vec::with_capacity(base.len());
        let mut previous = (0.0, *from);
        let mut branch = Vec::new();
        // Where the start's branch has been followed to; `None` once it did not continue.
        let mut branch_end = Some((0.0, *from));
        for &u in base {
            // One solve per base sample serves both the greedy path and the branch.
            let Ok(solutions) = self.solver.inverse(&self.geometry.pose(u)) else {
                return base.to_vec();
            };
            let Some(choice) = self.solver.least_motion(&solutions, &previous.1.q) else {
                // No solution here: the strategy will say so; keep the plain sampling.
                return base.to_vec();
            };
            if let Refinement::Resolved(extra) = self.refine(previous.0, &previous.1, u, &choice, 0)
            {
                grid.extend(extra.iter().map(|(v, _)| *v));
            }
            grid.push(u);
            previous = (u, choice);
            if let Some((u0, a)) = branch_end {
                let start = branch.len();
                let followed = self
                    .solver
                    .slot_solution(&solutions, &a.q, a.slot)
                    .is_some_and(|b| self.follow_branch_to(u0, &a, u, &b, 0, &mut branch));
                branch_end = if followed {
                    branch.last().copied()
                } else {
                    branch.truncate(start);
                    None
                };
            }
        }
        grid.extend(branch.iter().map(|(v, _)| *v));
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        grid
    }

    /// Follows `a`'s branch from `u0` to `u1`, halving every step that is not smooth, and
    /// appends the samples after `u0` up to `u1` to `out`. Each sample takes the windings nearest
    /// the one before it, so a joint that turns more than pi over the whole step is carried
    /// along. False if the branch has no solution somewhere, or is still not smooth after
    /// [`MAX_SUBDIVISION_DEPTH`] halvings.
    fn follow_branch(
        &self,
        u0: f64,
        a: &Choice,
        u1: f64,
        depth: u32,
        out: &mut Vec<(f64, Choice)>,
    ) -> bool {
        let pose = self.geometry.pose(u1);
        let Ok(Some(b)) = self.solver.in_slot(&pose, &a.q, a.slot) else {
            return false;
        };
        self.follow_branch_to(u0, a, u1, &b, depth, out)
    }

    /// [`CartesianStep::follow_branch`] with the branch's solution `b` at `u1` already found.
    fn follow_branch_to(
        &self,
        u0: f64,
        a: &Choice,
        u1: f64,
        b: &Choice,
        depth: u32,
        out: &mut Vec<(f64, Choice)>,
    ) -> bool {
        if self.is_smooth(u0, &a.q, u1, &b.q) {
            out.push((u1, *b));
            return true;
        }
        if depth >= MAX_SUBDIVISION_DEPTH {
            return false;
        }
        let um = 0.5 * (u0 + u1);
        if !self.follow_branch(u0, a, um, depth + 1, out) {
            return false;
        }
        let mid = out.last().expect("a followed step ends at um").1;
        self.follow_branch(um, &mid, u1, depth + 1, out)
    }

    /// Halves the step until every piece is smooth, or until it is clear that it cannot be.
    pub fn refine(&self, u0: f64, a: &Choice, u1: f64, b: &Choice, depth: u32) -> Refinement {
        if self.is_smooth(u0, &a.q, u1, &b.q) {
            return Refinement::Resolved(Vec::new());
        }
        if depth >= MAX_SUBDIVISION_DEPTH {
            return Refinement::Discontinuity(self.classify(a, b));
        }
        let um = 0.5 * (u0 + u1);
        let pose = self.geometry.pose(um);
        let mid = match self.solver.greedy(Strategy::Alg1, &pose, &a.q) {
            Ok(Some(choice)) => choice,
            _ => return Refinement::Discontinuity(JumpCause::NoSolution),
        };
        let left = self.refine(u0, a, um, &mid, depth + 1);
        let right = self.refine(um, &mid, u1, b, depth + 1);
        match (left, right) {
            (Refinement::Resolved(mut l), Refinement::Resolved(r)) => {
                l.push((um, mid));
                l.extend(r);
                Refinement::Resolved(l)
            }
            (Refinement::Discontinuity(cause), _) | (_, Refinement::Discontinuity(cause)) => {
                Refinement::Discontinuity(cause)
            }
        }
    }
}
