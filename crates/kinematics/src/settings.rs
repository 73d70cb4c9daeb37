//! Validity thresholds and angle policy, grouped into profiles.

use crate::angles::AnglePolicy;
use crate::error::{KinematicsError, Result};

/// When an IK candidate is rejected (docs/kinematics.md, section 5). All lengths in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ValidityThresholds {
    /// A q5 candidate is wrist-singular when `|s5| <= wrist_sin`.
    pub wrist_sin: f64,
    /// A q3 candidate is elbow-singular when `|s3| <= elbow_sin`.
    pub elbow_sin: f64,
    /// A (q2, q4) candidate is shoulder-singular when `|d5 s234 + a2 c2 + a3 c23| <= shoulder_m` (m).
    pub shoulder_m: f64,
    /// `c3^2` up to `1 + elbow_reach_slack` counts as the stretched (or folded) arm, i.e. elbow
    /// singular, instead of out of reach; it absorbs rounding at exactly singular targets.
    pub elbow_reach_slack: f64,
    /// `B^2 + A^2 - d4^2` down to `-shoulder_reach_slack_m2` (m^2) counts as zero (both q1 branches
    /// coincide: shoulder singular) instead of unreachable; it absorbs rounding likewise.
    pub shoulder_reach_slack_m2: f64,
}

impl ValidityThresholds {
    /// The paper's values: 1e-12 for both sines, 1e-9 mm = 1e-12 m for the shoulder term, no slack.
    pub const PAPER: ValidityThresholds = ValidityThresholds {
        wrist_sin: 1e-12,
        elbow_sin: 1e-12,
        shoulder_m: 1e-9 * 1e-3,
        elbow_reach_slack: 0.0,
        shoulder_reach_slack_m2: 0.0,
    };

    /// Thresholds the arithmetic can actually decide: 1e-7 for both sines and 1e-7 m for the
    /// shoulder term, plus rounding slack so that a target computed from an exactly singular joint
    /// vector is labelled singular rather than unreachable.
    ///
    /// Why not the paper's 1e-12: near the elbow and shoulder singularities the pose determines
    /// `s3` and the shoulder term only through a square root of a rounded difference, so in double
    /// precision they are resolved to about 1.5e-8 and 2e-9 m (measured: an exactly stretched
    /// arm comes back with `|s3| = 2^-26`). Below that, a 1e-12 threshold is decided by rounding,
    /// not by the geometry. 1e-7 sits well above that noise and well below the 1e-6 margin from
    /// which every regular configuration must be recovered. At `|s5| = 1e-7`, q4 and q6 are still
    /// determined to about 1e-9 rad.
    pub const DEFAULT: ValidityThresholds = ValidityThresholds {
        wrist_sin: 1e-7,
        elbow_sin: 1e-7,
        shoulder_m: 1e-7,
        elbow_reach_slack: 1e-12,
        shoulder_reach_slack_m2: 1e-16,
    };

    /// Checks every threshold is finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("wrist_sin", self.wrist_sin),
            ("elbow_sin", self.elbow_sin),
            ("shoulder_m", self.shoulder_m),
            ("elbow_reach_slack", self.elbow_reach_slack),
            ("shoulder_reach_slack_m2", self.shoulder_reach_slack_m2),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(KinematicsError::InvalidSetting(format!(
                    "threshold {name} = {v} must be finite and non-negative"
                )));
            }
        }
        if self.wrist_sin >= 1.0 || self.elbow_sin >= 1.0 {
            return Err(KinematicsError::InvalidSetting(
                "wrist_sin and elbow_sin must be below 1, or every candidate is singular".into(),
            ));
        }
        Ok(())
    }
}

impl Default for ValidityThresholds {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Everything that decides which IK candidates are valid and how their angles are represented.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SolverSettings {
    /// Rejection thresholds.
    pub thresholds: ValidityThresholds,
    /// Angle representation and comparison.
    pub angles: AnglePolicy,
}

impl SolverSettings {
    /// The paper's profile: its thresholds and its wrap-and-snap angle convention.
    pub const PAPER: SolverSettings = SolverSettings {
        thresholds: ValidityThresholds::PAPER,
        angles: AnglePolicy::PAPER,
    };

    /// The default profile: thresholds the arithmetic can decide (see
    /// [`ValidityThresholds::DEFAULT`]) and continuous angles.
    pub const DEFAULT: SolverSettings = SolverSettings {
        thresholds: ValidityThresholds::DEFAULT,
        angles: AnglePolicy::Continuous,
    };

    /// Looks a profile up by name: `paper` or `default`.
    pub fn profile(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::PAPER),
            "default" => Ok(Self::DEFAULT),
            other => Err(KinematicsError::InvalidSetting(format!(
                "unknown profile {other:?}; known profiles: paper, default"
            ))),
        }
    }

    /// Checks thresholds and the snap tolerance.
    pub fn validate(&self) -> Result<()> {
        self.thresholds.validate()?;
        if let AnglePolicy::Paper { snap_tolerance } = self.angles
            && !(snap_tolerance.is_finite() && (0.0..0.1).contains(&snap_tolerance))
        {
            return Err(KinematicsError::InvalidSetting(format!(
                "snap tolerance {snap_tolerance} rad must be finite, non-negative and below 0.1"
            )));
        }
        Ok(())
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}
