//! The robot model: DH geometry, joint limits, joint names, base and tool frames.
//!
//! A [`RobotModel`] is immutable once built and validated; share it by reference (across threads,
//! too). Everything that changes per call lives in the caller's stack.

use std::f64::consts::TAU;

use nalgebra::Isometry3;

use crate::error::{KinematicsError, Result, ensure_finite};
use crate::pose::validate_isometry;

/// Standard (distal) Denavit-Hartenberg lengths of a UR/TM-type arm, in metres.
///
/// The twist angles are fixed by the geometry (alpha = pi/2, 0, 0, pi/2, -pi/2, 0) and every other
/// DH length is zero; only these six numbers vary between models (docs/kinematics.md, section 1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DhParameters {
    /// Base to shoulder height (m).
    pub d1: f64,
    /// Upper arm length (m). Negative in Universal Robots' own tables.
    pub a2: f64,
    /// Forearm length (m). Negative in Universal Robots' own tables.
    pub a3: f64,
    /// Shoulder offset along joint 4 (m).
    pub d4: f64,
    /// Wrist 1 to wrist 2 offset (m).
    pub d5: f64,
    /// Wrist 2 to flange offset (m).
    pub d6: f64,
}

/// Which way `q = 0` points the arm, told by the sign of `a2` and `a3`.
///
/// The paper's table has positive lengths, Universal Robots' negative ones; the same joint vector
/// then gives different poses. Models carry this so the two are never mixed silently.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ZeroConvention {
    /// `a2, a3 > 0`: the paper's (Villalobos et al.) table.
    PositiveLengths,
    /// `a2, a3 < 0`: Universal Robots' published DH tables; joint angles match the teach pendant.
    UniversalRobots,
    /// `a2` and `a3` of opposite signs (a custom model).
    Mixed,
    /// The controller counts its joints from other zeros or the other way round, through a
    /// [`JointMap`] (Techman's and AUBO's arms stand upright at all zeros); given by
    /// [`RobotModel::zero_convention`], never by the DH table alone.
    JointMap,
}

impl DhParameters {
    /// Smallest |a2|, |a3| (m) the analytic solution accepts; the elbow equation divides by `a2 a3`.
    pub const MIN_LINK_LENGTH: f64 = 1e-6;

    /// Largest |length| (m) accepted: several times the longest arm of this geometry (UR30's
    /// upper arm is 0.637 m). A larger value is almost always a table in millimetres.
    pub const MAX_LENGTH: f64 = 10.0;

    /// Checks that every length is finite and at most [`Self::MAX_LENGTH`], and that the arm links
    /// are not degenerate.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.named() {
            ensure_finite(|| format!("DH parameter {name}"), value)?;
            if value.abs() > Self::MAX_LENGTH {
                // Millimetre tables read best as written; absurd values in exponent form.
                let shown = if value.abs() < 1e6 {
                    value.to_string()
                } else {
                    format!("{value:e}")
                };
                return Err(KinematicsError::DegenerateGeometry(format!(
                    "{name} = {shown} m is beyond {} m, longer than any arm of this kind; DH \
                     lengths are in metres (is the table in millimetres?)",
                    Self::MAX_LENGTH
                )));
            }
        }
        for (name, value) in [("a2", self.a2), ("a3", self.a3)] {
            if value.abs() < Self::MIN_LINK_LENGTH {
                return Err(KinematicsError::DegenerateGeometry(format!(
                    "{name} = {value} m; |{name}| must be at least {} m for the analytic elbow solution",
                    Self::MIN_LINK_LENGTH
                )));
            }
        }
        Ok(())
    }

    /// The six lengths with their names, in table order.
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("d1", self.d1),
            ("a2", self.a2),
            ("a3", self.a3),
            ("d4", self.d4),
            ("d5", self.d5),
            ("d6", self.d6),
        ]
    }

    /// The largest value the shoulder term `c2 a2 + c23 a3 + s234 d5` can take, `|a2| + |a3| + |d5|`.
    ///
    /// This is the length every dimensionless singularity margin and the scaled Jacobian use.
    pub fn characteristic_length(&self) -> f64 {
        self.a2.abs() + self.a3.abs() + self.d5.abs()
    }

    /// The zero-pose convention told by the signs of `a2` and `a3`.
    pub fn zero_convention(&self) -> ZeroConvention {
        match (self.a2 > 0.0, self.a3 > 0.0) {
            (true, true) => ZeroConvention::PositiveLengths,
            (false, false) => ZeroConvention::UniversalRobots,
            _ => ZeroConvention::Mixed,
        }
    }
}

/// The widest position limit urkin accepts (rad): two turns each way, past every arm of this
/// geometry (+-2 pi on Universal Robots' arms, less on Techman's). Every winding of an angle inside
/// the limits is a candidate for the planner and the selection, so their work grows with the
/// number of turns the limits span, to the power of six in the planner's search; a joint without
/// end stops is given as these limits.
pub const MAX_JOINT_ANGLE: f64 = 2.0 * TAU;

/// Joint position limits (rad) and velocity limits (rad/s), joints 1 to 6.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JointLimits {
    /// Lowest allowed angle of each joint (rad).
    pub lower: [f64; 6],
    /// Highest allowed angle of each joint (rad).
    pub upper: [f64; 6],
    /// Largest allowed speed of each joint (rad/s).
    pub max_velocity: [f64; 6],
}

impl JointLimits {
    /// `+-2 pi` on every joint (Universal Robots' range) with the given speeds in degrees per second.
    pub fn full_turns_with_speeds_deg(speeds_deg: [f64; 6]) -> Self {
        Self {
            lower: [-TAU; 6],
            upper: [TAU; 6],
            max_velocity: speeds_deg.map(f64::to_radians),
        }
    }

    /// Checks finiteness, `lower < upper`, limits within [`MAX_JOINT_ANGLE`] and positive speeds.
    pub fn validate(&self) -> Result<()> {
        for j in 0..6 {
            let (lo, hi, v) = (self.lower[j], self.upper[j], self.max_velocity[j]);
            ensure_finite(|| format!("lower limit of joint {}", j + 1), lo)?;
            ensure_finite(|| format!("upper limit of joint {}", j + 1), hi)?;
            ensure_finite(|| format!("velocity limit of joint {}", j + 1), v)?;
            if let Some(limit) = [lo, hi].into_iter().find(|l| l.abs() > MAX_JOINT_ANGLE) {
                return Err(KinematicsError::InvalidLimits(format!(
                    "joint {}: position limit {limit:e} rad is beyond +-{MAX_JOINT_ANGLE:.6} rad \
                     (two turns each way, the widest range urkin accepts; +-2 pi is Universal \
                     Robots' range)",
                    j + 1
                )));
            }
            if lo >= hi {
                return Err(KinematicsError::InvalidLimits(format!(
                    "joint {}: lower limit {lo} rad is not below upper limit {hi} rad",
                    j + 1
                )));
            }
            if v <= 0.0 {
                return Err(KinematicsError::InvalidLimits(format!(
                    "joint {}: velocity limit {v} rad/s must be positive",
                    j + 1
                )));
            }
        }
        Ok(())
    }

    /// Whether `angle` lies within joint `joint`'s position limits (0-based index).
    pub fn contains(&self, joint: usize, angle: f64) -> bool {
        angle >= self.lower[joint] && angle <= self.upper[joint]
    }
}

/// How the controller's joint angles relate to the DH angles of [`DhParameters`]: joint `j`'s DH
/// angle is `signs[j] * angle + offsets[j]`.
///
/// Universal Robots' tables need no map (their DH angles are the pendant's). Other makers of arms
/// with this geometry count some joints the other way round or from another zero: a Techman arm
/// stands upright at all zeros, and its joints 2 to 4 turn against the DH axes (an AUBO arm
/// stands upright too, and only its joint 3 turns against them). Everything a [`RobotModel`]
/// takes or returns (joint limits, IK solutions, selection, the Jacobian and det J) and everything
/// the planner and the exports handle is in the controller's angles. DH angles remain in the free
/// functions that take [`DhParameters`], in the `s3`, `s5` of the singularity report, and in the
/// branch signs and labels ([`crate::Branch`]: "elbow up" is `sin q3 >= 0` of the DH q3, which is
/// `-sin` of a Techman or AUBO arm's joint 3). Signs of +-1 and constant offsets keep every
/// distance between configurations and every +-2 pi winding as it is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JointMap {
    /// `+1` where the joint turns with its DH axis, `-1` where it turns against it.
    pub signs: [f64; 6],
    /// DH angle of each joint at the controller's zero (rad).
    pub offsets: [f64; 6],
}

impl JointMap {
    /// The controller's angles are the DH angles (Universal Robots' arms, the paper's table).
    pub const IDENTITY: JointMap = JointMap {
        signs: [1.0; 6],
        offsets: [0.0; 6],
    };

    /// Checks that every sign is +1 or -1 and every offset finite and within +-2 pi.
    pub fn validate(&self) -> Result<()> {
        for j in 0..6 {
            let (sign, offset) = (self.signs[j], self.offsets[j]);
            if sign != 1.0 && sign != -1.0 {
                return Err(KinematicsError::InvalidSetting(format!(
                    "joint {}: the sign of the joint map is {sign}, not 1 or -1",
                    j + 1
                )));
            }
            ensure_finite(|| format!("joint {} zero offset", j + 1), offset)?;
            if offset.abs() > TAU {
                return Err(KinematicsError::InvalidSetting(format!(
                    "joint {}: zero offset {offset} rad is beyond +-2 pi",
                    j + 1
                )));
            }
        }
        Ok(())
    }

    /// Whether the map changes nothing.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// The DH angles of a configuration given in the controller's angles.
    pub fn to_dh(&self, q: &[f64; 6]) -> crate::DhAngles {
        crate::DhAngles(std::array::from_fn(|j| {
            self.signs[j] * q[j] + self.offsets[j]
        }))
    }

    /// Joint `joint`'s controller angle for its DH angle `dh_angle` (not wrapped).
    pub fn from_dh(&self, joint: usize, dh_angle: f64) -> f64 {
        self.signs[joint] * (dh_angle - self.offsets[joint])
    }

    /// The product of the signs: the Jacobian in the controller's angles is the DH one with its
    /// columns multiplied by the signs, so its determinant is the DH one times this.
    pub fn determinant_sign(&self) -> f64 {
        self.signs.iter().product()
    }

    /// A DH Jacobian's determinant as that of the Jacobian in the controller's angles (a zero
    /// stays +0, not -0, so a singular pose never prints as "-0").
    pub fn controller_determinant(&self, dh_determinant: f64) -> f64 {
        if self.determinant_sign() < 0.0 {
            0.0 - dh_determinant
        } else {
            dh_determinant
        }
    }
}

/// Universal Robots' joint names, base to flange.
pub const UR_JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// An immutable, validated UR/TM-type robot model.
///
/// ```
/// use urkin_kinematics::RobotModel;
/// let ur5e = RobotModel::preset("ur5e").unwrap();
/// assert_eq!(ur5e.dh().a2, -0.425);
/// assert_eq!(ur5e.joint_names()[0], "shoulder_pan_joint");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    name: String,
    dh: DhParameters,
    limits: JointLimits,
    joint_names: [String; 6],
    base: Isometry3<f64>,
    tool: Isometry3<f64>,
    /// `None` for the identity, so the hot paths test one discriminant instead of twelve numbers.
    joint_map: Option<JointMap>,
    /// The exact kinematics of a calibrated arm; `None` for an exact UR-type table. Shared, so a
    /// model stays cheap to clone.
    pub(crate) calibration: Option<std::sync::Arc<crate::calibrated::Calibration>>,
}

impl RobotModel {
    /// Builds a model with identity base and tool frames and UR's joint names.
    pub fn new(name: impl Into<String>, dh: DhParameters, limits: JointLimits) -> Result<Self> {
        dh.validate()?;
        limits.validate()?;
        Ok(Self {
            name: name.into(),
            dh,
            limits,
            joint_names: UR_JOINT_NAMES.map(String::from),
            base: Isometry3::identity(),
            tool: Isometry3::identity(),
            joint_map: None,
            calibration: None,
        })
    }

    /// Sets how the controller's joint angles map to the DH angles ([`JointMap`]). The joint
    /// limits stay in the controller's angles.
    pub fn with_joint_map(mut self, joint_map: JointMap) -> Result<Self> {
        joint_map.validate()?;
        self.joint_map = (!joint_map.is_identity()).then_some(joint_map);
        Ok(self)
    }

    /// Replaces the joint names.
    pub fn with_joint_names(mut self, names: [String; 6]) -> Self {
        self.joint_names = names;
        self
    }

    /// Largest offset (m) of the base from the world origin and of the TCP from the flange: a
    /// robot cell or a gantry is metres, not kilometres, across; much larger offsets would make the
    /// world-frame poses lose their millimetres to rounding or overflow.
    pub const MAX_FRAME_OFFSET: f64 = 1000.0;

    /// Sets the world-to-base transform (the robot base expressed in the world frame); its
    /// translation at most [`Self::MAX_FRAME_OFFSET`] long.
    pub fn with_base(mut self, world_to_base: Isometry3<f64>) -> Result<Self> {
        validate_frame(&world_to_base, "base transform")?;
        self.base = world_to_base;
        Ok(self)
    }

    /// Sets the flange-to-TCP transform (the tool centre point expressed in the flange frame); its
    /// translation at most [`Self::MAX_FRAME_OFFSET`] long.
    pub fn with_tool(mut self, flange_to_tcp: Isometry3<f64>) -> Result<Self> {
        validate_frame(&flange_to_tcp, "tool transform")?;
        self.tool = flange_to_tcp;
        Ok(self)
    }

    /// The model's name (the preset name for presets).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// DH lengths in metres: of the arm, or for a calibrated model
    /// ([`RobotModel::with_calibration`]) of the nearby UR-type table that seeds its IK.
    pub fn dh(&self) -> &DhParameters {
        &self.dh
    }

    /// Joint position and velocity limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Joint names, base to flange.
    pub fn joint_names(&self) -> &[String; 6] {
        &self.joint_names
    }

    /// World-to-base transform.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// Flange-to-TCP transform.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// How the controller's joint angles map to the DH angles.
    pub fn joint_map(&self) -> &JointMap {
        self.joint_map.as_ref().unwrap_or(&JointMap::IDENTITY)
    }

    /// The factors of eq 46 that vanish at the singularities, `(s3, s5, shoulder term)`, of a
    /// configuration in the controller's angles ([`crate::singular_factors`] of its DH
    /// angles).
    ///
    /// On a calibrated model they are the chain's own factors (see
    /// [`crate::JointChain`]), equal to the nearby table's to about the calibration's size.
    pub fn singular_factors(&self, q: &[f64; 6]) -> (f64, f64, f64) {
        if let Some(calibration) = &self.calibration {
            let chain = calibration.chain();
            return chain.frames(q).singular_factors(chain.signs());
        }
        crate::jacobian::singular_factors(&self.dh, &self.dh_angles(q))
    }

    /// The IK branch (and so the slot) a configuration in the controller's angles lies on
    /// ([`crate::Branch::of_joints`] of its DH angles).
    pub fn branch_of(&self, q: &[f64; 6]) -> crate::Branch {
        let (s3, s5, shoulder) = self.singular_factors(q);
        crate::Branch::of_factors(s3, s5, shoulder)
    }

    /// Where the controller's `q = 0` points the arm: [`ZeroConvention::JointMap`] for a mapped
    /// model, otherwise the DH table's convention ([`DhParameters::zero_convention`]).
    pub fn zero_convention(&self) -> ZeroConvention {
        match self.joint_map {
            Some(_) => ZeroConvention::JointMap,
            None => self.dh.zero_convention(),
        }
    }

    /// The joint map unless it is the identity.
    pub(crate) fn mapped_joints(&self) -> Option<&JointMap> {
        self.joint_map.as_ref()
    }

    /// Joint `joint`'s controller angle for its DH angle (not wrapped).
    #[inline(always)]
    pub(crate) fn controller_angle(&self, joint: usize, dh_angle: f64) -> f64 {
        match &self.joint_map {
            None => dh_angle,
            Some(map) => map.from_dh(joint, dh_angle),
        }
    }

    /// The DH angles of `q` (given in the controller's angles), as the DH-level functions of
    /// [`crate::flange_closed_form`], [`crate::geometric_jacobian`] and [`crate::Branch::of_joints`] take them.
    pub fn dh_angles(&self, q: &[f64; 6]) -> crate::DhAngles {
        match &self.joint_map {
            None => crate::DhAngles(*q),
            Some(map) => map.to_dh(q),
        }
    }

    /// Looks up a named preset; see [`crate::preset_names`].
    pub fn preset(name: &str) -> Result<Self> {
        crate::presets::preset(name)
    }
}

/// [`validate_isometry`] and a translation at most [`RobotModel::MAX_FRAME_OFFSET`] long.
fn validate_frame(frame: &Isometry3<f64>, what: &str) -> Result<()> {
    validate_isometry(frame, what)?;
    let offset = frame.translation.vector.norm();
    if offset > RobotModel::MAX_FRAME_OFFSET {
        return Err(KinematicsError::DegenerateGeometry(format!(
            "{what} translation is {offset} m long, beyond {} m; frames are in metres",
            RobotModel::MAX_FRAME_OFFSET
        )));
    }
    Ok(())
}
