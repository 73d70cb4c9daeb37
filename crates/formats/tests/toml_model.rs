//! urkin's TOML model format.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use urkin_formats::{CONSERVATIVE_MAX_VELOCITY_DEG, ModelFileError, ModelFormat, parse_toml_model};
use urkin_kinematics::UR_JOINT_NAMES;
use urkin_kinematics::pose_distance;
use urkin_kinematics::{KinematicsError, RobotModel};

const UR5E_DH: &str = "\
[dh]
d1 = 0.1625
a2 = -0.425
a3 = -0.3922
d4 = 0.1333
d5 = 0.0997
d6 = 0.0996
";

const JOINT_VECTORS: [[f64; 6]; 4] = [
    [0.0; 6],
    [0.5, -1.0, 1.2, -1.7, -1.5, 0.3],
    [-2.1, -0.4, -1.9, 0.8, 2.6, -3.0],
    [3.0, -2.5, 0.1, -0.2, 0.05, 1.1],
];

fn refused(text: &str) -> ModelFileError {
    match parse_toml_model(text, "fallback") {
        Ok(model) => panic!("accepted: {model:?}"),
        Err(error) => error,
    }
}

fn assert_schema(text: &str, needle: &str) {
    let error = refused(text);
    assert!(
        matches!(
            error,
            ModelFileError::Schema {
                format: ModelFormat::Toml,
                ..
            }
        ),
        "{text}: {error:?}"
    );
    assert!(error.to_string().contains(needle), "{text}: {error}");
}

fn assert_same_fk(a: &RobotModel, b: impl Fn(&[f64; 6]) -> Isometry3<f64>) {
    for q in JOINT_VECTORS {
        let (dt, dr) = pose_distance(&a.forward(&q).unwrap(), &b(&q));
        assert!(dt < 1e-12 && dr < 1e-12, "q = {q:?}: {dt:e} m, {dr:e} rad");
    }
}

#[test]
fn preset_alone_is_the_preset_under_the_fallback_name() {
    let model = parse_toml_model("preset = \"ur5e\"\n", "my-file").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(model.name(), "my-file");
    assert_eq!(model.dh(), preset.dh());
    assert_eq!(model.limits(), preset.limits());
    assert_eq!(model.joint_names(), preset.joint_names());
    assert_eq!(model.tool(), preset.tool());
    assert_eq!(model.base(), preset.base());
}

#[test]
fn name_key_overrides_the_fallback() {
    let model = parse_toml_model("name = \"cell-3\"\npreset = \"ur10e\"\n", "x").unwrap();
    assert_eq!(model.name(), "cell-3");
    assert_eq!(model.dh(), RobotModel::preset("ur10e").unwrap().dh());
    assert_schema("name = \" \"\npreset = \"ur5e\"\n", "`name` is empty");
}

#[test]
fn dh_table_gives_default_limits_and_names() {
    let model = parse_toml_model(UR5E_DH, "custom").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(model.dh(), preset.dh());
    assert_eq!(model.limits().lower, [-TAU; 6]);
    assert_eq!(model.limits().upper, [TAU; 6]);
    assert_eq!(
        model.limits().max_velocity,
        [120.0, 120.0, 150.0, 180.0, 180.0, 180.0].map(f64::to_radians)
    );
    assert_eq!(
        CONSERVATIVE_MAX_VELOCITY_DEG,
        [120.0, 120.0, 150.0, 180.0, 180.0, 180.0]
    );
    assert_eq!(
        model.joint_names().clone(),
        UR_JOINT_NAMES.map(String::from)
    );
    assert_same_fk(&model, |q| preset.forward(q).unwrap());
}

#[test]
fn integers_are_accepted_as_numbers() {
    let text = UR5E_DH.replace("d1 = 0.1625", "d1 = 1");
    assert_eq!(parse_toml_model(&text, "x").unwrap().dh().d1, 1.0);
}

#[test]
fn tool_with_rotation_vector() {
    let text = "preset = \"ur5e\"\n[tool]\ntranslation = [0.01, -0.02, 0.15]\nrotation_vector = [0.0, 0.0, 1.5707963267948966]\n";
    let model = parse_toml_model(text, "x").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    let tool = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.15),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2),
    );
    let (dt, dr) = pose_distance(model.tool(), &tool);
    assert!(dt < 1e-15 && dr < 1e-15);
    assert_same_fk(&model, |q| preset.forward(q).unwrap() * tool);
}

#[test]
fn tool_with_quaternion() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let text = format!(
        "{UR5E_DH}[tool]\ntranslation = [0.0, 0.0, 0.2]\nquaternion = [{h}, {h}, 0.0, 0.0]\n"
    );
    let model = parse_toml_model(&text, "x").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    let tool = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    );
    assert_same_fk(&model, |q| preset.forward(q).unwrap() * tool);
}

#[test]
fn tool_with_translation_only_and_base() {
    let text = "preset = \"ur5e\"\n[tool]\ntranslation = [0.0, 0.0, 0.15]\n[base]\ntranslation = [1.0, 2.0, 0.5]\nrotation_vector = [0.0, 0.0, 3.141592653589793]\n";
    let model = parse_toml_model(text, "x").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    let tool = Isometry3::translation(0.0, 0.0, 0.15);
    let base = Isometry3::from_parts(
        Translation3::new(1.0, 2.0, 0.5),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    assert_same_fk(&model, |q| base * preset.forward(q).unwrap() * tool);
}

#[test]
fn both_rotation_forms_are_refused() {
    assert_schema(
        "preset = \"ur5e\"\n[tool]\nrotation_vector = [0.0, 0.0, 0.0]\nquaternion = [1.0, 0.0, 0.0, 0.0]\n",
        "both `rotation_vector` and `quaternion`",
    );
}

#[test]
fn non_unit_quaternion_is_refused() {
    let error = refused("preset = \"ur5e\"\n[tool]\nquaternion = [0.7071, 0.7071, 0.0, 0.0]\n");
    assert!(
        matches!(
            &error,
            ModelFileError::Invalid {
                source: KinematicsError::NotUnitQuaternion { .. },
                ..
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("[tool]"), "{error}");
}

#[test]
fn unknown_keys_are_refused() {
    assert_schema("preset = \"ur5e\"\nrobot = \"x\"\n", "robot");
    assert_schema(&UR5E_DH.replace("d6", "d7"), "d7");
    assert_schema(
        "preset = \"ur5e\"\n[tool]\nrotation_vec = [0.0, 0.0, 0.0]\n",
        "rotation_vec",
    );
    assert_schema(
        "preset = \"ur5e\"\n[limits]\nmax_speed = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n",
        "max_speed",
    );
    assert_schema("preset = \"ur5e\"\n[gripper]\nmass = 1.0\n", "gripper");
}

#[test]
fn schema_errors_carry_a_line() {
    let error = refused("preset = \"ur5e\"\n\n[tool]\ntranslaton = [0.0, 0.0, 0.1]\n");
    match &error {
        ModelFileError::Schema {
            location: Some(location),
            ..
        } => assert_eq!(location.line, 4, "{error}"),
        other => panic!("{other:?}"),
    }
    assert!(
        error.to_string().starts_with("TOML model error at line 4"),
        "{error}"
    );
}

#[test]
fn missing_dh_key_is_refused() {
    assert_schema(&UR5E_DH.replace("d5 = 0.0997\n", ""), "d5");
}

#[test]
fn exactly_one_of_preset_and_dh() {
    assert_schema(
        &format!("preset = \"ur5e\"\n{UR5E_DH}"),
        "both `preset` and a [dh] table",
    );
    assert_schema("name = \"x\"\n", "no robot geometry");
    assert_schema("", "no robot geometry");
}

#[test]
fn unknown_preset_is_refused() {
    let error = refused("preset = \"ur6\"\n");
    assert!(
        matches!(
            error,
            ModelFileError::Invalid {
                source: KinematicsError::UnknownPreset { .. },
                ..
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("ur5e"), "{error}");
}

#[test]
fn zero_link_length_is_refused() {
    let error = refused(&UR5E_DH.replace("a2 = -0.425", "a2 = 0"));
    assert!(
        matches!(
            &error,
            ModelFileError::Invalid {
                source: KinematicsError::DegenerateGeometry(_),
                ..
            }
        ),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("[dh]") && message.contains("a2 = 0 m"),
        "{message}"
    );
}

#[test]
fn infinite_and_nan_lengths_are_refused() {
    for (value, shown) in [("inf", "inf"), ("-inf", "-inf"), ("nan", "NaN")] {
        let error = refused(&UR5E_DH.replace("a2 = -0.425", &format!("a2 = {value}")));
        assert!(
            matches!(
                &error,
                ModelFileError::Invalid {
                    source: KinematicsError::NonFinite { .. },
                    ..
                }
            ),
            "{error:?}"
        );
        let message = error.to_string();
        assert!(
            message.contains(&format!("DH parameter a2 is not finite ({shown})")),
            "{message}"
        );
    }
    let error = refused("preset = \"ur5e\"\n[tool]\ntranslation = [0.0, inf, 0.0]\n");
    assert!(error.to_string().contains("not finite"), "{error}");
}

#[test]
fn wrong_array_lengths_are_refused() {
    assert_schema(
        "preset = \"ur5e\"\n[limits]\nlower = [-1.0, -1.0, -1.0, -1.0, -1.0]\n",
        "`limits.lower` has 5 values, expected 6",
    );
    assert_schema(
        "preset = \"ur5e\"\n[limits]\nmax_velocity = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n",
        "`limits.max_velocity` has 7 values, expected 6",
    );
    assert_schema(
        "preset = \"ur5e\"\n[tool]\ntranslation = [0.0, 0.15]\n",
        "`tool.translation` has 2 values, expected 3",
    );
    assert_schema(
        "preset = \"ur5e\"\n[base]\nquaternion = [1.0, 0.0, 0.0]\n",
        "`base.quaternion` has 3 values, expected 4",
    );
    assert_schema(
        "preset = \"ur5e\"\njoint_names = [\"a\", \"b\"]\n",
        "`joint_names` has 2 values, expected 6",
    );
}

#[test]
fn limits_override_the_preset_key_by_key() {
    let text = "preset = \"ur5e\"\n[limits]\nupper = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]\n";
    let model = parse_toml_model(text, "x").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(model.limits().upper, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(model.limits().lower, preset.limits().lower);
    assert_eq!(model.limits().max_velocity, preset.limits().max_velocity);
}

#[test]
fn contradicting_limits_are_refused() {
    let error = refused("preset = \"ur5e\"\n[limits]\nupper = [1.0, 2.0, -7.0, 4.0, 5.0, 6.0]\n");
    assert!(
        matches!(
            error,
            ModelFileError::Invalid {
                source: KinematicsError::InvalidLimits(_),
                ..
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("joint 3"), "{error}");
    let error =
        refused("preset = \"ur5e\"\n[limits]\nmax_velocity = [1.0, 1.0, 1.0, 0.0, 1.0, 1.0]\n");
    assert!(error.to_string().contains("joint 4"), "{error}");
}

#[test]
fn joint_names_are_replaced_and_checked() {
    let text =
        "preset = \"ur5e\"\njoint_names = [\"j1\", \"j2\", \"j3\", \"j4\", \"j5\", \"j6\"]\n";
    let model = parse_toml_model(text, "x").unwrap();
    assert_eq!(model.joint_names()[5], "j6");
    assert_schema(
        "preset = \"ur5e\"\njoint_names = [\"j1\", \"j2\", \"j3\", \"j1\", \"j5\", \"j6\"]\n",
        "joints 1 and 4 are both named \"j1\"",
    );
    assert_schema(
        "preset = \"ur5e\"\njoint_names = [\"j1\", \"\", \"j3\", \"j4\", \"j5\", \"j6\"]\n",
        "joint 2 is empty",
    );
}

#[test]
fn wrong_types_are_schema_errors() {
    assert_schema(&UR5E_DH.replace("a2 = -0.425", "a2 = \"-0.425\""), "");
    assert_schema("preset = 5\n", "");
    assert_schema("preset = \"ur5e\"\ntool = [0.0, 0.0, 0.15]\n", "");
}

#[test]
fn malformed_toml_is_a_syntax_error_with_a_line() {
    let error = refused("preset = \"ur5e\"\n[tool\ntranslation = [0.0, 0.0, 0.15]\n");
    match &error {
        ModelFileError::Syntax {
            format: ModelFormat::Toml,
            location: Some(location),
            message,
        } => {
            assert_eq!(location.line, 2, "{error}");
            assert!(!message.is_empty());
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
    assert!(
        error.to_string().starts_with("TOML syntax error at line 2"),
        "{error}"
    );
    assert!(!error.to_string().contains('\n'), "{error}");
    // A duplicate key is a TOML error too.
    let error = refused("preset = \"ur5e\"\npreset = \"ur3\"\n");
    assert!(matches!(error, ModelFileError::Syntax { .. }), "{error:?}");
}

/// A Techman preset read from a file keeps its joint map, so the file's model turns the same
/// joint angles into the same poses as the preset; a `[dh]` table with Techman's lengths and a
/// `[joint_map]` table gives that arm too.
#[test]
fn a_techman_preset_or_its_tables_keep_the_joint_map() {
    let preset = RobotModel::preset("tm5-700").unwrap();
    let from_preset = parse_toml_model("preset = \"tm5-700\"\n", "cell").unwrap();
    assert_eq!(from_preset.joint_map(), preset.joint_map());
    let tables = "\
[dh]
d1 = 0.1452
a2 = 0.329
a3 = 0.3115
d4 = 0.1223
d5 = 0.106
d6 = 0.11315
[joint_map]
signs = [1.0, -1.0, -1.0, -1.0, 1.0, 1.0]
offsets = [0.0, 1.5707963267948966, 0.0, 1.5707963267948966, 0.0, 3.141592653589793]
";
    let from_tables = parse_toml_model(tables, "custom").unwrap();
    for q in JOINT_VECTORS {
        let expected = preset.forward(&q).unwrap();
        for model in [&from_preset, &from_tables] {
            let distance = pose_distance(&model.forward(&q).unwrap(), &expected);
            assert!(
                distance.0 < 1e-15 && distance.1 < 1e-15,
                "{q:?}: {distance:?}"
            );
        }
    }
    // Only the offsets given: the signs stay the identity's.
    let offsets_only =
        UR5E_DH.to_owned() + "[joint_map]\noffsets = [0.0, 0.1, 0.0, 0.0, 0.0, 0.0]\n";
    let model = parse_toml_model(&offsets_only, "x").unwrap();
    assert_eq!(model.joint_map().signs, [1.0; 6]);
    assert_eq!(model.joint_map().offsets[1], 0.1);
}

#[test]
fn a_bad_joint_map_is_refused_naming_the_table() {
    for (table, expected) in [
        ("signs = [1.0, 1.0, 0.0, 1.0, 1.0, 1.0]", "joint 3"),
        ("offsets = [0.0, 0.0, 0.0, 0.0, 9.0, 0.0]", "joint 5"),
        ("signs = [1.0, 1.0]", "joint_map.signs"),
        ("sign = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]", "sign"),
    ] {
        let text = format!("{UR5E_DH}[joint_map]\n{table}\n");
        let message = refused(&text).to_string();
        assert!(message.contains(expected), "{table}: {message}");
    }
}

/// The calibrated DH table, written out here: `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)` per joint.
fn calibrated_dh_product(table: &[[f64; 6]; 4], q: &[f64; 6]) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for j in 0..6 {
        let [theta, a, d, alpha] = [table[0][j], table[1][j], table[2][j], table[3][j]];
        pose = pose
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta + q[j])
            * Translation3::new(a, 0.0, d)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    }
    pose
}

const CALIBRATED_DELTAS: &str = "\
preset = \"ur5e\"
[calibration]
hash = \"calib_1\"
delta_theta = [1e-5, 3e-4, -7e-4, 4e-4, -4e-5, 2e-5]
delta_a = [3e-5, 4e-4, -2e-4, 1e-5, 4e-5, 0.0]
delta_d = [2e-4, 0.0, 0.0, 4e-4, -2e-4, 7e-5]
delta_alpha = [-1e-4, 5e-4, 1e-3, -6e-4, 2e-4, 0.0]
";

/// UR5e's nominal table plus [`CALIBRATED_DELTAS`].
fn calibrated_table() -> [[f64; 6]; 4] {
    let nominal = [
        [0.0; 6],
        [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0],
        [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996],
        [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0],
    ];
    let deltas = [
        [1e-5, 3e-4, -7e-4, 4e-4, -4e-5, 2e-5],
        [3e-5, 4e-4, -2e-4, 1e-5, 4e-5, 0.0],
        [2e-4, 0.0, 0.0, 4e-4, -2e-4, 7e-5],
        [-1e-4, 5e-4, 1e-3, -6e-4, 2e-4, 0.0],
    ];
    std::array::from_fn(|k| std::array::from_fn(|j| nominal[k][j] + deltas[k][j]))
}

#[test]
fn calibration_deltas_give_the_calibrated_dh_product() {
    let model = parse_toml_model(CALIBRATED_DELTAS, "arm").unwrap();
    assert_eq!(model.geometry().name(), "calibrated-chain");
    assert_eq!(model.calibration().unwrap().hash(), Some("calib_1"));
    let table = calibrated_table();
    assert_same_fk(&model, |q| calibrated_dh_product(&table, q));
}

#[test]
fn full_calibrated_values_equal_the_deltas() {
    let table = calibrated_table();
    let row = |r: &[f64; 6]| format!("[{}]", r.map(|v| format!("{v:e}")).join(", "));
    let text = format!(
        "preset = \"ur5e\"\n[calibration]\ntheta = {}\na = {}\nd = {}\nalpha = {}\n",
        row(&table[0]),
        row(&table[1]),
        row(&table[2]),
        row(&table[3])
    );
    let full = parse_toml_model(&text, "arm").unwrap();
    let deltas = parse_toml_model(CALIBRATED_DELTAS, "arm").unwrap();
    assert_same_fk(&full, |q| deltas.forward(q).unwrap());
}

#[test]
fn the_calibrated_example_file_loads_as_a_calibrated_chain() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/models/ur5e-calibrated.toml"
    );
    let model = urkin_formats::load_model(std::path::Path::new(path)).unwrap();
    assert_eq!(model.geometry().name(), "calibrated-chain");
    assert_eq!(
        model.calibration().unwrap().hash(),
        Some("calib_5093416402618331042")
    );
}

#[test]
fn zero_deltas_keep_the_analytic_model() {
    let text = "preset = \"ur5e\"\n[calibration]\ndelta_d = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let model = parse_toml_model(text, "arm").unwrap();
    assert_eq!(model.geometry().name(), "ur-type-dh");
}

#[test]
fn malformed_calibrations_are_refused_with_what_is_wrong() {
    let both = format!("{CALIBRATED_DELTAS}theta = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n");
    assert!(refused(&both).to_string().contains("give one of the two"));
    let neither = "preset = \"ur5e\"\n[calibration]\nhash = \"calib_1\"\n";
    assert!(
        refused(neither)
            .to_string()
            .contains("needs the calibrated table")
    );
    let partial = "preset = \"ur5e\"\n[calibration]\ntheta = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    assert!(
        refused(partial).to_string().contains("no `a`"),
        "{}",
        refused(partial)
    );
    let mapped = CALIBRATED_DELTAS.replace("ur5e", "tm5-700");
    assert!(
        refused(&mapped)
            .to_string()
            .contains("Universal Robots controller"),
        "{}",
        refused(&mapped)
    );
    let nan = CALIBRATED_DELTAS.replace("delta_a = [3e-5", "delta_a = [nan");
    let message = refused(&nan).to_string();
    assert!(
        message.contains("[calibration]") && message.contains("a of joint 1 is not finite"),
        "{message}"
    );
    let short = CALIBRATED_DELTAS.replace("delta_d = [2e-4, 0.0, ", "delta_d = [");
    refused(&short);
    let far = CALIBRATED_DELTAS.replace("delta_alpha = [-1e-4, 5e-4", "delta_alpha = [-1e-4, 0.6");
    assert!(
        refused(&far)
            .to_string()
            .contains("too far from the UR-type table"),
        "{}",
        refused(&far)
    );
}
