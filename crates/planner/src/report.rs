//! The plan report: what the planner found along the path.

use serde::Serialize;
use urkin_kinematics::{Family, Joints};

/// Why a step is a jump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum JumpCause {
    /// The branch (IK slot) changes across the step and no finer sampling joins the two sides.
    BranchChange {
        /// Slot before.
        from: usize,
        /// Slot after.
        to: usize,
    },
    /// The step crosses (or touches) a singularity: a singular factor (`s5`, `s3`, the shoulder
    /// term) changes sign across it or is zero at one of its ends, on the path samples or on the
    /// exported trajectory (margin 0: the continuous motion passes through the singular set), or
    /// the margin falls below 1e-3 inside a step finer sampling cannot resolve.
    SingularCrossing {
        /// The family.
        family: Family,
        /// The smallest margin found inside the step.
        margin: f64,
    },
    /// Some point inside the step has no valid IK solution.
    NoSolution,
    /// Same branch, but a joint turns by about a full turn: the winding nearest the previous
    /// value left the joint limits.
    Winding,
    /// The joints change faster than finer sampling can resolve, on the same branch.
    Unresolved,
}

impl JumpCause {
    /// One phrase for messages.
    pub fn describe(&self) -> String {
        match self {
            JumpCause::BranchChange { from, to } => {
                format!("branch change from slot {from} to {to}")
            }
            JumpCause::SingularCrossing { family, margin } => {
                format!(
                    "{} singularity crossed (margin {margin:.1e})",
                    family.name()
                )
            }
            JumpCause::NoSolution => "no IK solution inside the step".into(),
            JumpCause::Winding => "a joint changes winding (its limit is reached)".into(),
            JumpCause::Unresolved => "unresolved at the finest subdivision".into(),
        }
    }
}

/// One jump.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Jump {
    /// Index of the path sample before the jump (the jump is to the next one).
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// Joints (1-based) whose change exceeds the limit, or all moving joints for a mid-point jump
    /// or a singular crossing found by a factor's sign change.
    pub joints: Vec<usize>,
    /// Largest joint change across the step (rad).
    pub size_rad: f64,
    /// Largest deviation of the TCP at the joint-space mid-point from the path (m); 0 for a
    /// crossing found between exported samples (not measured there).
    pub midpoint_deviation_m: f64,
    /// Why.
    pub cause: JumpCause,
    /// Index of the path sample the jump lands on: the next one, unless the jump is played as a
    /// joint move (jumps allowed), whose samples lie in between.
    pub end_sample: usize,
    /// Largest distance of an exported sample's TCP inside the played jump from the path
    /// between the jump's two ends (m). The plan's `max_path_deviation_m` leaves jumps out, so
    /// this is where an exported file's excursion off the path shows; 0 when the jump is not
    /// played, follows the path itself (a singular crossing), or lies on no Cartesian segment.
    pub path_deviation_m: f64,
    /// Largest angle between such a sample's orientation and the path's there (rad).
    pub orientation_deviation_rad: f64,
}

impl Jump {
    /// The jump over the step from `a` to `b` after path sample `sample`, on segment `segment`
    /// (0-based). Its joints are those whose change exceeds `limit`, or, without a limit or with
    /// none beyond it, every joint that moves.
    pub(crate) fn across(
        sample: usize,
        segment: usize,
        a: &Joints,
        b: &Joints,
        limit: Option<&Joints>,
        midpoint_deviation_m: f64,
        cause: JumpCause,
    ) -> Jump {
        let changes: Joints = std::array::from_fn(|j| (b[j] - a[j]).abs());
        let over = |bound: &dyn Fn(usize) -> f64| -> Vec<usize> {
            (0..6)
                .filter(|&j| changes[j] > bound(j))
                .map(|j| j + 1)
                .collect()
        };
        let mut joints = limit.map_or_else(Vec::new, |limit| over(&|j| limit[j]));
        if joints.is_empty() {
            joints = over(&|_| 0.0);
        }
        Jump {
            sample,
            segment: segment + 1,
            joints,
            size_rad: changes.iter().copied().fold(0.0, f64::max),
            midpoint_deviation_m,
            cause,
            end_sample: sample + 1,
            path_deviation_m: 0.0,
            orientation_deviation_rad: 0.0,
        }
    }
}

/// One change of IK slot between consecutive path samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchChange {
    /// Index of the sample after the change.
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// Slot before.
    pub from: usize,
    /// Slot after.
    pub to: usize,
    /// Whether the joints stay continuous across it (e.g. moving through a wrist flip smoothly).
    pub continuous: bool,
    /// Joints (1-based) that change by more than 1e-9 rad across the step.
    pub joints: Vec<usize>,
    /// Largest joint change across the step (rad).
    pub size_rad: f64,
    /// The singularity family nearest at the change, and its margin: a change of slot while
    /// the joints stay continuous happens where a branch sign passes through zero.
    pub nearest_family: urkin_kinematics::Family,
    /// See `nearest_family`.
    pub margin: f64,
}

/// Where the motion comes closest to a singularity: the smallest margin over the path samples,
/// every sample of the exported trajectory (when the plan got that far), and the singular
/// crossings (margin 0 inside a step where a singular factor changes sign, since the continuous
/// motion passes through zero there).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinimumMargin {
    /// The margin (dimensionless, see `urkin_kinematics::singularity`).
    pub margin: f64,
    /// Its family.
    pub family: Family,
    /// Path sample index; for a minimum between path samples, the sample before it.
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// TCP position there (m); at a crossing, that of the path sample before it.
    pub tcp_position_m: [f64; 3],
    /// Time (s) of the exported trajectory sample where the minimum lies (of the one just before
    /// it for a crossing found on the trajectory); `None` when it is at a path sample or inside a
    /// step between path samples.
    pub trajectory_time_s: Option<f64>,
}

/// Everything `urkin plan` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// Robot name.
    pub robot: String,
    /// Strategy name.
    pub strategy: &'static str,
    /// Duration (s).
    pub duration_s: f64,
    /// Path samples after refinement.
    pub path_samples: usize,
    /// Samples inserted where finer sampling resolved an apparent jump.
    pub refined_samples: usize,
    /// Trajectory samples at the controller rate.
    pub trajectory_samples: usize,
    /// Controller period (s).
    pub controller_period_s: f64,
    /// Jumps that finer sampling could not resolve.
    pub jumps: Vec<Jump>,
    /// Changes of IK slot.
    pub branch_changes: Vec<BranchChange>,
    /// The closest approach to a singularity.
    pub minimum_margin: MinimumMargin,
    /// Total weighted joint travel over the path samples, refinement included (rad).
    pub travel_rad: f64,
    /// Total weighted joint travel over the samples the strategy chose from, before refinement:
    /// the quantity the `optimal` strategy minimises (rad).
    pub selection_travel_rad: f64,
    /// Largest single-joint change between consecutive path samples (rad).
    pub largest_joint_step_rad: f64,
    /// Peak |qd| over the trajectory as a fraction of each joint's speed limit.
    pub peak_velocity_fraction: [f64; 6],
    /// Peak |qdd| as a fraction of each joint's acceleration limit.
    pub peak_acceleration_fraction: [f64; 6],
    /// Peak |jerk| of each joint (rad/s^3), by finite differences of the exported positions
    /// ([`crate::finite_difference_jerk`]).
    pub peak_jerk: [f64; 6],
    /// [`Self::peak_jerk`] as a fraction of each joint's jerk limit; `None` without one.
    pub peak_jerk_fraction: Option<[f64; 6]>,
    /// How much longer than the acceleration-limited optimum the jerk limit makes the motion
    /// (s): the averaging window (0 without a jerk limit).
    pub jerk_window_s: f64,
    /// Smallest factor any path step's Cartesian caps were tightened by so that they hold
    /// between the timing's grid points too (1 when they held at once); only the steps where the
    /// output was too fast are tightened (per step in `Plan::cap_scales`).
    pub cap_scale: f64,
    /// Largest distance of an exported sample's TCP from the commanded path of its Cartesian
    /// segment (m); at most the plan's `midpoint_tolerance`.
    pub max_path_deviation_m: f64,
    /// Largest angle between an exported sample's TCP orientation and the nearest commanded
    /// orientation of its path step's poses within `midpoint_tolerance` of it (rad), over the
    /// Cartesian segments; at most the plan's `orientation_tolerance`.
    pub max_orientation_deviation_rad: f64,
    /// Joint speed limits used (rad/s).
    pub max_velocity: [f64; 6],
    /// Joint acceleration limits used (rad/s^2).
    pub max_acceleration: [f64; 6],
    /// Joint jerk limits used (rad/s^3); `None` for the acceleration-limited optimum.
    pub max_jerk: Option<[f64; 6]>,
}

fn list(values: &[f64], digits: usize) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:.digits$}")).collect();
    format!("[{}]", items.join(", "))
}

impl PlanReport {
    /// The key figures as `[label, value]` rows, the table `urkin plan` prints and `urkin report`
    /// shows for its example trajectory.
    pub fn summary_rows(&self) -> Vec<[String; 2]> {
        let m = &self.minimum_margin;
        let row = |label: &str, value: String| [label.to_string(), value];
        vec![
            row("duration", format!("{:.3} s", self.duration_s)),
            row(
                "samples",
                format!(
                    "{} path samples ({} inserted by refinement), {} trajectory samples at {} s",
                    self.path_samples,
                    self.refined_samples,
                    self.trajectory_samples,
                    self.controller_period_s
                ),
            ),
            row("jumps", self.jumps.len().to_string()),
            row("branch changes", self.branch_changes.len().to_string()),
            row(
                "minimum singularity margin",
                format!(
                    "{:.3e} ({}) at sample {} (segment {}){}, TCP {} m",
                    m.margin,
                    m.family.name(),
                    m.sample,
                    m.segment,
                    m.trajectory_time_s
                        .map(|t| format!(" on the trajectory at t = {t:.3} s"))
                        .unwrap_or_default(),
                    list(&m.tcp_position_m, 4)
                ),
            ),
            row(
                "largest path deviation",
                format!("{:.4} mm", self.max_path_deviation_m * 1e3),
            ),
            row(
                "largest orientation deviation",
                format!("{:.4} mrad", self.max_orientation_deviation_rad * 1e3),
            ),
            row("joint travel", format!("{:.4} rad", self.travel_rad)),
            row(
                "largest joint step",
                format!("{:.4} rad", self.largest_joint_step_rad),
            ),
            row("peak speed / limit", list(&self.peak_velocity_fraction, 3)),
            row(
                "peak acceleration / limit",
                list(&self.peak_acceleration_fraction, 3),
            ),
            match &self.peak_jerk_fraction {
                Some(fraction) => row(
                    "peak jerk / limit",
                    format!(
                        "{} (limits {} rad/s^3; {:.3} s longer than without)",
                        list(fraction, 3),
                        list(self.max_jerk.as_ref().unwrap_or(&[0.0; 6]), 1),
                        self.jerk_window_s
                    ),
                ),
                None => row(
                    "peak jerk (no limit)",
                    format!("{} rad/s^3", list(&self.peak_jerk, 1)),
                ),
            },
        ]
    }
}
