//! Universal Robots' `default_kinematics.yaml` (from the ROS description packages).
//!
//! The file gives, for each of the six joints, the URDF origin of the joint in its parent link:
//! a translation `x, y, z` (m) and a rotation `roll, pitch, yaw` (rad, URDF convention
//! `Rz(yaw) Ry(pitch) Rx(roll)`). For a UR-type arm with nominal geometry these origins have a fixed
//! layout: six translation components carry the DH lengths, every other translation component is
//! zero and every rotation is a fixed quarter turn about x (or none). The DH lengths are then
//!
//! | DH   | file            |
//! |------|-----------------|
//! | `d1` | `shoulder.z`    |
//! | `a2` | `forearm.x`     |
//! | `a3` | `wrist_1.x`     |
//! | `d4` | `wrist_1.z`     |
//! | `d5` | `-wrist_2.y`    |
//! | `d6` | `wrist_3.y`     |
//!
//! A file within [`LAYOUT_TRANSLATION_TOLERANCE`] and [`LAYOUT_ROTATION_TOLERANCE`] of the layout
//! (Universal Robots' nominal files) loads as the exact UR-type model. A file further off (the
//! factory calibration of one arm, as `ur_calibration` writes it) loads as a calibrated model:
//! the chain of its six joint origins is the exact kinematics, and the table above, read off the
//! same components, is the nearby UR-type table that seeds the IK (docs/calibrated-arms.md). A file
//! beyond [`CALIBRATION_TRANSLATION_LIMIT`] or [`CALIBRATION_ROTATION_LIMIT`] of the layout is
//! not a calibration of a UR-type arm and is refused with [`ModelFileError::NotUrType`].

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use urkin_kinematics::{DhParameters, JointChain, JointLimits, RobotModel};

use crate::CONSERVATIVE_MAX_VELOCITY_DEG;
use crate::error::{ModelFileError, ModelFormat, TextLocation};

const FORMAT: ModelFormat = ModelFormat::UrKinematicsYaml;

/// Largest deviation (m) of a translation component from the nominal UR layout that is still
/// accepted. Universal Robots' nominal files carry about 2e-11 m of numerical noise.
pub const LAYOUT_TRANSLATION_TOLERANCE: f64 = 1e-6;

/// Largest rotation angle (rad) between a joint origin's rotation and the nominal one that is still
/// accepted. Universal Robots' nominal files write pi/2 as `1.570796327` (2e-10 rad off).
pub const LAYOUT_ROTATION_TOLERANCE: f64 = 1e-6;

/// Largest deviation (m) of a translation component from the layout in a calibrated file: ten
/// times the largest offsets of real factory calibrations (a few millimetres).
pub const CALIBRATION_TRANSLATION_LIMIT: f64 = 0.05;

/// Largest rotation angle (rad) between a joint origin's rotation and the layout's in a
/// calibrated file; real calibrations tilt the axes by milliradians.
pub const CALIBRATION_ROTATION_LIMIT: f64 = 0.1;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct UrYamlFile {
    kinematics: UrYamlKinematics,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct UrYamlKinematics {
    shoulder: Option<UrYamlLink>,
    upper_arm: Option<UrYamlLink>,
    forearm: Option<UrYamlLink>,
    wrist_1: Option<UrYamlLink>,
    wrist_2: Option<UrYamlLink>,
    wrist_3: Option<UrYamlLink>,
    /// The calibration's identifier (`calib_<digits>`), kept with a calibrated model.
    hash: Option<serde_norway::Value>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct UrYamlLink {
    x: f64,
    y: f64,
    z: f64,
    roll: f64,
    pitch: f64,
    yaw: f64,
}

/// The nominal layout of one joint origin.
struct LinkLayout {
    name: &'static str,
    /// For each of x, y, z: whether the component carries a DH length (else it must be zero).
    free: [bool; 3],
    /// The nominal rotation is `Rx(rotation_x)`.
    rotation_x: f64,
    /// How the nominal rotation is written in messages.
    rotation_label: &'static str,
}

const LAYOUT: [LinkLayout; 6] = [
    LinkLayout {
        name: "shoulder",
        free: [false, false, true],
        rotation_x: 0.0,
        rotation_label: "the identity",
    },
    LinkLayout {
        name: "upper_arm",
        free: [false, false, false],
        rotation_x: FRAC_PI_2,
        rotation_label: "Rx(+pi/2), e.g. (1.5707963267948966, 0, 0)",
    },
    LinkLayout {
        name: "forearm",
        free: [true, false, false],
        rotation_x: 0.0,
        rotation_label: "the identity",
    },
    LinkLayout {
        name: "wrist_1",
        free: [true, false, true],
        rotation_x: 0.0,
        rotation_label: "the identity",
    },
    LinkLayout {
        name: "wrist_2",
        free: [false, true, false],
        rotation_x: FRAC_PI_2,
        rotation_label: "Rx(+pi/2), e.g. (1.5707963267948966, 0, 0)",
    },
    LinkLayout {
        name: "wrist_3",
        free: [false, true, false],
        rotation_x: -FRAC_PI_2,
        rotation_label: "Rx(-pi/2), e.g. (-1.5707963267948966, 0, 0) or (pi/2, pi, pi)",
    },
];

/// The rotation angle between two unit quaternions, accurate also for tiny angles.
fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let relative = a.inverse() * b;
    let q = relative.quaternion();
    2.0 * q.imag().norm().atan2(q.w.abs())
}

/// How far a joint origin is from the layout: `Nominal` within the layout tolerances,
/// `Calibrated` within the calibration limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fit {
    Nominal,
    Calibrated,
}

/// Checks one joint origin against the nominal layout.
fn check_link(layout: &LinkLayout, link: &UrYamlLink) -> Result<Fit, ModelFileError> {
    let named = [
        ("x", link.x),
        ("y", link.y),
        ("z", link.z),
        ("roll", link.roll),
        ("pitch", link.pitch),
        ("yaw", link.yaw),
    ];
    for (component, value) in named {
        if !value.is_finite() {
            return Err(ModelFileError::schema(
                FORMAT,
                None,
                format!(
                    "kinematics.{}.{component} = {value} is not finite",
                    layout.name
                ),
            ));
        }
    }
    let mut fit = Fit::Nominal;
    for (i, (component, value)) in named[..3].iter().enumerate() {
        if layout.free[i] || value.abs() <= LAYOUT_TRANSLATION_TOLERANCE {
            continue;
        }
        if value.abs() > CALIBRATION_TRANSLATION_LIMIT {
            return Err(ModelFileError::NotUrType {
                link: layout.name,
                component,
                value: format!("{value} m"),
                expected: "0 m".to_owned(),
                deviation: value.abs(),
                tolerance: CALIBRATION_TRANSLATION_LIMIT,
            });
        }
        fit = Fit::Calibrated;
    }
    // Compare rotations, not numbers: (pi/2, pi, pi) and (-pi/2, 0, 0) are the same rotation.
    let written = UnitQuaternion::from_euler_angles(link.roll, link.pitch, link.yaw);
    let nominal = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), layout.rotation_x);
    let deviation = angle_between(&nominal, &written);
    if deviation > CALIBRATION_ROTATION_LIMIT {
        return Err(ModelFileError::NotUrType {
            link: layout.name,
            component: "rotation (roll, pitch, yaw)",
            value: format!("({}, {}, {}) rad", link.roll, link.pitch, link.yaw),
            expected: layout.rotation_label.to_owned(),
            deviation,
            tolerance: CALIBRATION_ROTATION_LIMIT,
        });
    }
    if deviation > LAYOUT_ROTATION_TOLERANCE {
        fit = Fit::Calibrated;
    }
    Ok(fit)
}

/// The joint origin as a URDF places it: `Trans(x, y, z) Rz(yaw) Ry(pitch) Rx(roll)`.
fn origin(link: &UrYamlLink) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(link.x, link.y, link.z),
        UnitQuaternion::from_euler_angles(link.roll, link.pitch, link.yaw),
    )
}

/// The link, present and checked against its layout.
fn require(
    layout: &LinkLayout,
    link: Option<UrYamlLink>,
) -> Result<(UrYamlLink, Fit), ModelFileError> {
    let link = link.ok_or_else(|| {
        ModelFileError::schema(
            FORMAT,
            None,
            format!(
                "link `{}` is missing from `kinematics` (a UR default_kinematics.yaml has \
                 shoulder, upper_arm, forearm, wrist_1, wrist_2 and wrist_3)",
                layout.name
            ),
        )
    })?;
    let fit = check_link(layout, &link)?;
    Ok((link, fit))
}

/// serde_norway writes " at line L column C" into its messages; the location is reported apart.
fn yaml_message(error: &serde_norway::Error) -> String {
    let message = error.to_string();
    match error.location() {
        Some(location) => {
            let at = format!(" at line {} column {}", location.line(), location.column());
            message.replacen(&at, "", 1).trim().to_owned()
        }
        None => message.trim().to_owned(),
    }
}

fn yaml_location(error: &serde_norway::Error) -> Option<TextLocation> {
    error.location().map(|location| TextLocation {
        line: location.line(),
        column: location.column(),
    })
}

/// Parses Universal Robots' `default_kinematics.yaml` into a model called `name`.
///
/// The file must hold a top-level `kinematics` mapping with the six links `shoulder`,
/// `upper_arm`, `forearm`, `wrist_1`, `wrist_2`, `wrist_3` (each with `x, y, z, roll, pitch, yaw`)
/// and optionally `hash`; any other key is refused. Within [`LAYOUT_TRANSLATION_TOLERANCE`] and
/// [`LAYOUT_ROTATION_TOLERANCE`] of the nominal UR layout (see the [module documentation](self))
/// the model is the exact UR-type table; within [`CALIBRATION_TRANSLATION_LIMIT`] and
/// [`CALIBRATION_ROTATION_LIMIT`] it is a calibrated model whose exact kinematics is the chain of
/// the file's joint origins ([`RobotModel::with_calibration`], which also refuses a chain whose
/// seeds do not converge); beyond, the file is refused with [`ModelFileError::NotUrType`],
/// naming the link and component.
///
/// The model gets `+-2 pi` joint limits, the speeds [`CONSERVATIVE_MAX_VELOCITY_DEG`]
/// (the file carries none) and Universal Robots' joint names.
pub fn parse_ur_kinematics_yaml(text: &str, name: &str) -> Result<RobotModel, ModelFileError> {
    // Syntax first, so that a broken file is told apart from a file with wrong keys.
    let value: serde_norway::Value =
        serde_norway::from_str(text).map_err(|error| ModelFileError::Syntax {
            format: FORMAT,
            location: yaml_location(&error),
            message: yaml_message(&error),
        })?;
    if value.is_null() {
        return Err(ModelFileError::schema(
            FORMAT,
            None,
            "the document is empty; expected a top-level `kinematics` mapping",
        ));
    }
    let file: UrYamlFile = serde_norway::from_str(text).map_err(|error| {
        ModelFileError::schema(FORMAT, yaml_location(&error), yaml_message(&error))
    })?;
    let k = &file.kinematics;
    let given = [
        k.shoulder,
        k.upper_arm,
        k.forearm,
        k.wrist_1,
        k.wrist_2,
        k.wrist_3,
    ];
    let mut links = Vec::with_capacity(6);
    let mut fits = Vec::with_capacity(6);
    for (layout, link) in LAYOUT.iter().zip(given) {
        let (link, fit) = require(layout, link)?;
        links.push(link);
        fits.push(fit);
    }
    let [shoulder, _upper_arm, forearm, wrist_1, wrist_2, wrist_3] =
        <[UrYamlLink; 6]>::try_from(links).expect("six links");
    let dh = DhParameters {
        d1: shoulder.z,
        a2: forearm.x,
        a3: wrist_1.x,
        d4: wrist_1.z,
        d5: -wrist_2.y,
        d6: wrist_3.y,
    };
    let model = RobotModel::new(
        name,
        dh,
        JointLimits::full_turns_with_speeds_deg(CONSERVATIVE_MAX_VELOCITY_DEG),
    )
    .map_err(ModelFileError::invalid("geometry of the kinematics file"))?;
    if fits.iter().all(|fit| *fit == Fit::Nominal) {
        return Ok(model);
    }
    let hash = match &file.kinematics.hash {
        None => None,
        Some(serde_norway::Value::String(s)) => Some(s.clone()),
        Some(serde_norway::Value::Number(n)) => Some(n.to_string()),
        Some(_) => {
            return Err(ModelFileError::schema(
                FORMAT,
                None,
                "kinematics.hash must be a string such as calib_12788084448423163542",
            ));
        }
    };
    let origins = [shoulder, _upper_arm, forearm, wrist_1, wrist_2, wrist_3].map(|l| origin(&l));
    // tool0 has wrist_3_link's frame (ur_description), so the chain ends at joint 6.
    let chain = JointChain::new(origins, Isometry3::identity(), [1.0; 6])
        .map_err(ModelFileError::invalid("calibrated joint origins"))?;
    model
        .with_calibration(chain, hash)
        .map_err(ModelFileError::invalid("calibrated kinematics file"))
}
