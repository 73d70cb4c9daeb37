//! urkin's own TOML model format. SI units only: metres, radians, radians per second.
//!
//! ```toml
//! name = "my-ur5e"          # optional; default: the fallback name (the CLI passes the file stem)
//! # preset = "ur5e"         # either a preset ...
//! joint_names = ["j1", "j2", "j3", "j4", "j5", "j6"]   # optional, six non-empty distinct names
//!
//! [dh]                      # ... or this table, exactly one of the two; metres, all six required
//! d1 = 0.1625
//! a2 = -0.425
//! a3 = -0.3922
//! d4 = 0.1333
//! d5 = 0.0997
//! d6 = 0.0996
//!
//! [limits]                  # optional; every key optional, six values each
//! lower = [-6.283185307179586, -6.283185307179586, -6.283185307179586,
//!          -6.283185307179586, -6.283185307179586, -6.283185307179586]   # rad
//! upper = [6.283185307179586, 6.283185307179586, 6.283185307179586,
//!          6.283185307179586, 6.283185307179586, 6.283185307179586]      # rad
//! max_velocity = [3.14, 3.14, 3.14, 3.14, 3.14, 3.14]                   # rad/s
//!
//! [joint_map]               # optional: DH angle = sign * controller angle + offset
//! signs = [1.0, -1.0, -1.0, -1.0, 1.0, 1.0]                            # +1 or -1 each
//! offsets = [0.0, 1.5707963267948966, 0.0, 1.5707963267948966, 0.0, 3.141592653589793]  # rad
//!
//! [tool]                    # optional flange -> TCP
//! translation = [0.0, 0.0, 0.15]        # m, default [0, 0, 0]
//! rotation_vector = [0.0, 0.0, 0.0]     # rad, axis * angle (UR style) ...
//! # quaternion = [1.0, 0.0, 0.0, 0.0]   # ... or [w, x, y, z]; at most one of the two
//!
//! [base]                    # optional world -> base, same keys as [tool]
//! translation = [0.0, 0.0, 0.0]
//!
//! [calibration]             # optional: the controller's calibrated DH table (one arm's
//! hash = "calib_1234"       # factory calibration); the identifier is optional
//! theta = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]                               # rad, zero offsets
//! a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]                            # m
//! d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]                       # m
//! alpha = [1.5707963267948966, 0.0, 0.0, 1.5707963267948966, -1.5707963267948966, 0.0]  # rad
//! # ... or deltas added to the preset's (or [dh]'s) table, each optional (zeros):
//! # delta_theta = [...]  delta_a = [...]  delta_d = [...]  delta_alpha = [...]
//! ```
//!
//! With a `[calibration]` table the model is a calibrated arm
//! ([`RobotModel::with_calibration`]): its kinematics is the calibrated DH product,
//! `Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)` per joint as Universal Robots' controllers
//! report it, and the preset or `[dh]` table is the nearby UR-type table that seeds its IK. A
//! calibrated table within 1e-6 m and 1e-6 rad of that table loads as the exact UR-type model.
//! `experiments/models/ur5e-calibrated.toml` is an example.
//!
//! Every table refuses unknown keys, so a misspelt key is an error, not a silently ignored line.

use nalgebra::Isometry3;
use serde::Deserialize;
use toml::Spanned;
use urkin_kinematics::DH_ALPHA;
use urkin_kinematics::UR_JOINT_NAMES;
use urkin_kinematics::{DhParameters, JointChain, JointLimits, JointMap, RobotModel};

use crate::CONSERVATIVE_MAX_VELOCITY_DEG;
use crate::error::{ModelFileError, ModelFormat};
use crate::frame::{FrameError, FrameTable, NonFinite, parse_frame};
use crate::toml_text::{location_of, toml_error_location};

const FORMAT: ModelFormat = ModelFormat::Toml;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlModel {
    name: Option<Spanned<String>>,
    preset: Option<Spanned<String>>,
    joint_names: Option<Spanned<Vec<String>>>,
    dh: Option<Spanned<TomlDh>>,
    limits: Option<TomlLimits>,
    joint_map: Option<TomlJointMap>,
    tool: Option<FrameTable>,
    base: Option<FrameTable>,
    calibration: Option<Spanned<TomlCalibration>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlCalibration {
    hash: Option<String>,
    theta: Option<Spanned<Vec<f64>>>,
    a: Option<Spanned<Vec<f64>>>,
    d: Option<Spanned<Vec<f64>>>,
    alpha: Option<Spanned<Vec<f64>>>,
    delta_theta: Option<Spanned<Vec<f64>>>,
    delta_a: Option<Spanned<Vec<f64>>>,
    delta_d: Option<Spanned<Vec<f64>>>,
    delta_alpha: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlDh {
    d1: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    d5: f64,
    d6: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlLimits {
    lower: Option<Spanned<Vec<f64>>>,
    upper: Option<Spanned<Vec<f64>>>,
    max_velocity: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlJointMap {
    signs: Option<Spanned<Vec<f64>>>,
    offsets: Option<Spanned<Vec<f64>>>,
}

/// Takes exactly `N` values out of an array, naming the key in the error.
fn fixed<T: Clone, const N: usize>(
    text: &str,
    key: &str,
    what: &str,
    values: &Spanned<Vec<T>>,
) -> Result<[T; N], ModelFileError> {
    let items = values.get_ref();
    <[T; N]>::try_from(items.clone()).map_err(|_| {
        ModelFileError::schema(
            FORMAT,
            location_of(text, values.span().start),
            format!("`{key}` has {} values, expected {N} ({what})", items.len()),
        )
    })
}

/// A `[tool]` or `[base]` table, with errors that name the key and its place in the text.
fn frame(text: &str, table: &str, frame: &FrameTable) -> Result<Isometry3<f64>, ModelFileError> {
    parse_frame(frame, NonFinite::ToCore).map_err(|e| match e {
        FrameError::Length { key, found, span } => ModelFileError::schema(
            FORMAT,
            location_of(text, span.start),
            format!(
                "`{table}.{}` has {found} values, expected {} ({})",
                key.name(),
                key.count(),
                key.meaning()
            ),
        ),
        FrameError::BothRotations { quaternion } => ModelFileError::schema(
            FORMAT,
            location_of(text, quaternion.start),
            format!(
                "[{table}] has both `rotation_vector` and `quaternion`; give at most one of the two"
            ),
        ),
        // Not raised with `NonFinite::ToCore`; worded like the other schema errors all the same.
        FrameError::NotFinite { key, value } => ModelFileError::schema(
            FORMAT,
            None,
            format!(
                "`{table}.{}` contains {value}, which is not finite",
                key.name()
            ),
        ),
        FrameError::Invalid(source) => ModelFileError::invalid(format!("[{table}]"))(source),
    })
}

fn joint_array(
    text: &str,
    key: &str,
    what: &str,
    values: &Option<Spanned<Vec<f64>>>,
    current: [f64; 6],
) -> Result<[f64; 6], ModelFileError> {
    match values {
        Some(v) => fixed::<f64, 6>(text, key, what, v),
        None => Ok(current),
    }
}

fn joint_names(text: &str, list: &Spanned<Vec<String>>) -> Result<[String; 6], ModelFileError> {
    let names: [String; 6] = fixed(text, "joint_names", "one name per joint", list)?;
    let at = location_of(text, list.span().start);
    for (i, name) in names.iter().enumerate() {
        if name.trim().is_empty() {
            return Err(ModelFileError::schema(
                FORMAT,
                at,
                format!("joint_names: the name of joint {} is empty", i + 1),
            ));
        }
        if let Some(j) = names[..i].iter().position(|other| other == name) {
            return Err(ModelFileError::schema(
                FORMAT,
                at,
                format!(
                    "joint_names: joints {} and {} are both named {name:?}",
                    j + 1,
                    i + 1
                ),
            ));
        }
    }
    Ok(names)
}

/// Parses a model in urkin's TOML format (see the [module documentation](self) and the crate
/// documentation for the keys).
///
/// - Exactly one of `preset = "<name>"` and a `[dh]` table must be present.
/// - With a preset, the model starts from that preset's DH lengths, limits, joint names and joint
///   map; any of `[limits]`, `joint_names`, `[joint_map]`, `[tool]`, `[base]` then overrides the
///   corresponding part.
/// - Without a preset the joint map is the identity (the DH angles are the controller's, as on
///   Universal Robots' arms); `[joint_map]` sets `signs` (+1 or -1) and `offsets` (rad) per joint,
///   DH angle = sign * controller angle + offset.
/// - Without a preset, limits default to `+-2 pi` rad and, for speeds, to
///   [`CONSERVATIVE_MAX_VELOCITY_DEG`] (120, 120, 150, 180, 180, 180 deg/s, the lowest value of
///   each joint over Universal Robots' arms), converted to rad/s.
/// - `name` defaults to `fallback_name`, also with a preset.
///
/// Values are SI only: metres, radians, radians per second. Infinite or NaN numbers, degenerate
/// DH lengths (`|a2|` or `|a3|` below 1e-6 m) and contradicting limits are refused.
///
/// ```
/// let model = urkin_formats::parse_toml_model(
///     "preset = \"ur5e\"\n[tool]\ntranslation = [0.0, 0.0, 0.15]\n",
///     "gripper",
/// )?;
/// assert_eq!(model.name(), "gripper");
/// assert_eq!(model.dh().a2, -0.425);
/// assert_eq!(model.tool().translation.vector.z, 0.15);
/// # Ok::<(), urkin_formats::ModelFileError>(())
/// ```
pub fn parse_toml_model(text: &str, fallback_name: &str) -> Result<RobotModel, ModelFileError> {
    // Syntax first, so that a broken file is told apart from a file with wrong keys.
    if let Err(error) = text.parse::<toml::Table>() {
        return Err(ModelFileError::Syntax {
            format: FORMAT,
            location: toml_error_location(text, &error),
            message: error.message().trim().to_owned(),
        });
    }
    let file: TomlModel = toml::from_str(text).map_err(|error| {
        ModelFileError::schema(
            FORMAT,
            toml_error_location(text, &error),
            error.message().trim().to_owned(),
        )
    })?;

    let name = match &file.name {
        Some(name) if name.get_ref().trim().is_empty() => {
            return Err(ModelFileError::schema(
                FORMAT,
                location_of(text, name.span().start),
                "`name` is empty",
            ));
        }
        Some(name) => name.get_ref().clone(),
        None => fallback_name.to_owned(),
    };

    let (dh, limits, names, joint_map) = match (&file.preset, &file.dh) {
        (Some(preset), None) => {
            let model = RobotModel::preset(preset.get_ref())
                .map_err(ModelFileError::invalid("`preset`"))?;
            (
                *model.dh(),
                *model.limits(),
                model.joint_names().clone(),
                *model.joint_map(),
            )
        }
        (None, Some(dh)) => {
            let t = dh.get_ref();
            let dh = DhParameters {
                d1: t.d1,
                a2: t.a2,
                a3: t.a3,
                d4: t.d4,
                d5: t.d5,
                d6: t.d6,
            };
            dh.validate().map_err(ModelFileError::invalid("[dh]"))?;
            let limits = JointLimits::full_turns_with_speeds_deg(CONSERVATIVE_MAX_VELOCITY_DEG);
            (
                dh,
                limits,
                UR_JOINT_NAMES.map(String::from),
                JointMap::IDENTITY,
            )
        }
        (Some(preset), Some(_)) => {
            return Err(ModelFileError::schema(
                FORMAT,
                location_of(text, preset.span().start),
                "both `preset` and a [dh] table are given; use exactly one of the two",
            ));
        }
        (None, None) => {
            return Err(ModelFileError::schema(
                FORMAT,
                None,
                "no robot geometry: give either `preset = \"<name>\"` (e.g. \"ur5e\") or a [dh] \
                 table with d1, a2, a3, d4, d5, d6 in metres",
            ));
        }
    };

    let limits = match &file.limits {
        Some(table) => {
            let limits = JointLimits {
                lower: joint_array(
                    text,
                    "limits.lower",
                    "one angle per joint, rad",
                    &table.lower,
                    limits.lower,
                )?,
                upper: joint_array(
                    text,
                    "limits.upper",
                    "one angle per joint, rad",
                    &table.upper,
                    limits.upper,
                )?,
                max_velocity: joint_array(
                    text,
                    "limits.max_velocity",
                    "one speed per joint, rad/s",
                    &table.max_velocity,
                    limits.max_velocity,
                )?,
            };
            limits
                .validate()
                .map_err(ModelFileError::invalid("[limits]"))?;
            limits
        }
        None => limits,
    };

    let names = match &file.joint_names {
        Some(list) => joint_names(text, list)?,
        None => names,
    };

    let joint_map = match &file.joint_map {
        Some(table) => JointMap {
            signs: joint_array(
                text,
                "joint_map.signs",
                "+1 or -1 per joint",
                &table.signs,
                joint_map.signs,
            )?,
            offsets: joint_array(
                text,
                "joint_map.offsets",
                "one angle per joint, rad",
                &table.offsets,
                joint_map.offsets,
            )?,
        },
        None => joint_map,
    };

    let mut model = RobotModel::new(name, dh, limits)
        .map_err(ModelFileError::invalid("model"))?
        .with_joint_names(names)
        .with_joint_map(joint_map)
        .map_err(ModelFileError::invalid("[joint_map]"))?;
    if let Some(tool) = &file.tool {
        model = model
            .with_tool(frame(text, "tool", tool)?)
            .map_err(ModelFileError::invalid("[tool]"))?;
    }
    if let Some(base) = &file.base {
        model = model
            .with_base(frame(text, "base", base)?)
            .map_err(ModelFileError::invalid("[base]"))?;
    }
    if let Some(calibration) = &file.calibration {
        model = calibrate(text, model, calibration)?;
    }
    Ok(model)
}

/// Largest difference (m, rad) between a calibrated table and its nearby UR-type table that
/// still loads as the exact UR-type model, as for Universal Robots' YAML files.
const SAME_TABLE_TOLERANCE: f64 = 1e-6;

/// The model with its `[calibration]` table applied (see the [module documentation](self)).
fn calibrate(
    text: &str,
    model: RobotModel,
    table: &Spanned<TomlCalibration>,
) -> Result<RobotModel, ModelFileError> {
    let at = location_of(text, table.span().start);
    let c = table.get_ref();
    if !model.joint_map().is_identity() {
        return Err(ModelFileError::schema(
            FORMAT,
            at,
            "[calibration] is the calibrated DH table of a Universal Robots controller, whose \
             joint angles are the DH angles; this model has a joint map",
        ));
    }
    let nominal = full_table(model.dh());
    let full = [&c.theta, &c.a, &c.d, &c.alpha];
    let deltas = [&c.delta_theta, &c.delta_a, &c.delta_d, &c.delta_alpha];
    let names = ["theta", "a", "d", "alpha"];
    let units = ["rad", "m", "m", "rad"];
    let any_full = full.iter().any(|v| v.is_some());
    let any_delta = deltas.iter().any(|v| v.is_some());
    let mut values = [[0.0; 6]; 4];
    match (any_full, any_delta) {
        (true, true) => {
            return Err(ModelFileError::schema(
                FORMAT,
                at,
                "[calibration] has both calibrated values (theta, a, d, alpha) and deltas \
                 (delta_*); give one of the two",
            ));
        }
        (false, false) => {
            return Err(ModelFileError::schema(
                FORMAT,
                at,
                "[calibration] needs the calibrated table (theta, a, d, alpha) or deltas to the \
                 nominal one (delta_theta, delta_a, delta_d, delta_alpha)",
            ));
        }
        (true, false) => {
            for k in 0..4 {
                let Some(v) = full[k] else {
                    return Err(ModelFileError::schema(
                        FORMAT,
                        at,
                        format!(
                            "[calibration] gives calibrated values but no `{}`; give all of \
                             theta, a, d and alpha",
                            names[k]
                        ),
                    ));
                };
                values[k] = fixed(text, &format!("calibration.{}", names[k]), units[k], v)?;
            }
        }
        (false, true) => {
            for k in 0..4 {
                let delta = match deltas[k] {
                    Some(v) => fixed(
                        text,
                        &format!("calibration.delta_{}", names[k]),
                        units[k],
                        v,
                    )?,
                    None => [0.0; 6],
                };
                values[k] = std::array::from_fn(|j| nominal[k][j] + delta[j]);
            }
        }
    }
    let same = (0..4)
        .all(|k| (0..6).all(|j| (values[k][j] - nominal[k][j]).abs() <= SAME_TABLE_TOLERANCE));
    if same {
        return Ok(model);
    }
    let [theta, a, d, alpha] = values;
    let chain = JointChain::from_dh_table(theta, a, d, alpha)
        .map_err(ModelFileError::invalid("[calibration]"))?;
    model
        .with_calibration(chain, c.hash.clone())
        .map_err(ModelFileError::invalid("[calibration]"))
}

/// A UR-type table as a full DH table: theta, a, d, alpha per joint.
fn full_table(dh: &DhParameters) -> [[f64; 6]; 4] {
    [
        [0.0; 6],
        [0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0],
        [dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6],
        DH_ALPHA,
    ]
}
