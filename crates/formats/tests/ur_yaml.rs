//! Universal Robots' `default_kinematics.yaml`: the nominal UR5e file, and files that must be
//! refused.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Isometry3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use urkin_formats::{
    CONSERVATIVE_MAX_VELOCITY_DEG, ModelFileError, ModelFormat, parse_ur_kinematics_yaml,
};
use urkin_kinematics::UR_JOINT_NAMES;
use urkin_kinematics::flange_dh_product;
use urkin_kinematics::pose_distance;
use urkin_kinematics::{Geometry, KinematicsError, RobotModel};

/// Universal Robots' nominal UR5e `default_kinematics.yaml`, verbatim.
const UR5E_YAML: &str = "\
kinematics:
  shoulder:
    x: 0
    y: 0
    z: 0.1625
    roll: -0
    pitch: 0
    yaw: -0
  upper_arm:
    x: 0
    y: 0
    z: 0
    roll: 1.570796327
    pitch: 0
    yaw: -0
  forearm:
    x: -0.425
    y: 0
    z: 0
    roll: -0
    pitch: 0
    yaw: -0
  wrist_1:
    x: -0.3922
    y: 0
    z: 0.1333
    roll: -0
    pitch: 0
    yaw: -0
  wrist_2:
    x: 0
    y: -0.0997
    z: -2.044881182297852e-11
    roll: 1.570796327
    pitch: 0
    yaw: -0
  wrist_3:
    x: 0
    y: 0.09959999999999999
    z: -2.042830148012698e-11
    roll: 1.570796326589793
    pitch: 3.141592653589793
    yaw: 3.141592653589793
  hash: calib_12788084448423163542
";

const JOINT_VECTORS: [[f64; 6]; 5] = [
    [0.0; 6],
    [0.5, -1.0, 1.2, -1.7, -1.5, 0.3],
    [-2.1, -0.4, -1.9, 0.8, 2.6, -3.0],
    [3.0, -2.5, 0.1, -0.2, 0.05, 1.1],
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
];

/// The UR5e file with one line replaced (`from` must occur exactly once).
fn edited(from: &str, to: &str) -> String {
    assert_eq!(
        UR5E_YAML.matches(from).count(),
        1,
        "{from:?} must be unique"
    );
    UR5E_YAML.replace(from, to)
}

/// The UR5e file with the value of `component` in `link` replaced.
fn with_value(link: &str, component: &str, value: &str) -> String {
    let start = UR5E_YAML
        .find(&format!("  {link}:\n"))
        .expect("link present");
    let offset = UR5E_YAML[start..]
        .find(&format!("    {component}: "))
        .expect("component present")
        + start;
    let line_end = UR5E_YAML[offset..].find('\n').unwrap() + offset;
    format!(
        "{}    {component}: {value}{}",
        &UR5E_YAML[..offset],
        &UR5E_YAML[line_end..]
    )
}

fn refused(text: &str) -> ModelFileError {
    match parse_ur_kinematics_yaml(text, "test") {
        Ok(model) => panic!("accepted: {model:?}"),
        Err(error) => error,
    }
}

#[test]
fn nominal_ur5e_file_gives_the_ur5e_preset_dh() {
    let parsed = parse_ur_kinematics_yaml(UR5E_YAML, "ur5e-yaml").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(parsed.name(), "ur5e-yaml");
    for ((name, got), (_, want)) in parsed.dh().named().iter().zip(preset.dh().named()) {
        assert!((got - want).abs() < 1e-12, "{name}: {got} vs {want}");
    }
}

#[test]
fn nominal_ur5e_file_has_the_preset_forward_kinematics() {
    let parsed = parse_ur_kinematics_yaml(UR5E_YAML, "ur5e-yaml").unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    for q in JOINT_VECTORS {
        let (dt, dr) = pose_distance(&parsed.forward(&q).unwrap(), &preset.forward(&q).unwrap());
        assert!(dt < 1e-12 && dr < 1e-12, "q = {q:?}: {dt:e} m, {dr:e} rad");
    }
}

#[test]
fn yaml_models_get_full_turns_conservative_speeds_and_ur_joint_names() {
    let parsed = parse_ur_kinematics_yaml(UR5E_YAML, "x").unwrap();
    let limits = parsed.limits();
    assert_eq!(limits.lower, [-TAU; 6]);
    assert_eq!(limits.upper, [TAU; 6]);
    assert_eq!(
        limits.max_velocity,
        CONSERVATIVE_MAX_VELOCITY_DEG.map(f64::to_radians)
    );
    assert_eq!(
        parsed.joint_names().clone(),
        UR_JOINT_NAMES.map(String::from)
    );
    assert_eq!(*parsed.tool(), Isometry3::identity());
    assert_eq!(*parsed.base(), Isometry3::identity());
}

/// The joint origins as a URDF chain, each followed by its joint's rotation about z.
fn urdf_chain(origins: &[[f64; 6]; 6], q: &[f64; 6]) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (o, &angle) in origins.iter().zip(q) {
        let origin = Isometry3::from_parts(
            Translation3::new(o[0], o[1], o[2]),
            UnitQuaternion::from_euler_angles(o[3], o[4], o[5]),
        );
        pose = pose * origin * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
    }
    pose
}

fn isometry_of(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned());
    Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// The joint origins exactly as written in a file, read with a generic YAML parser.
fn file_origins(text: &str) -> [[f64; 6]; 6] {
    let file: serde_norway::Value = serde_norway::from_str(text).unwrap();
    let links = [
        "shoulder",
        "upper_arm",
        "forearm",
        "wrist_1",
        "wrist_2",
        "wrist_3",
    ];
    let components = ["x", "y", "z", "roll", "pitch", "yaw"];
    links.map(|link| components.map(|c| file["kinematics"][link][c].as_f64().unwrap()))
}

/// An independent check of the mapping: the URDF chain the file describes and the DH chain of
/// the parsed lengths start at the same frame and differ only by a constant flange rotation.
#[test]
fn mapping_agrees_with_the_urdf_chain_of_the_file() {
    let origins = file_origins(UR5E_YAML);
    assert_eq!((origins[0][2], origins[5][4]), (0.1625, PI));
    let parsed = parse_ur_kinematics_yaml(UR5E_YAML, "x").unwrap();
    let offset_at = |q: &[f64; 6]| {
        urdf_chain(&origins, q).inverse()
            * isometry_of(&flange_dh_product(parsed.dh(), &parsed.dh_angles(q)))
    };
    let reference = offset_at(&[0.0; 6]);
    assert!(reference.translation.vector.norm() < 1e-9, "{reference:?}");
    for q in JOINT_VECTORS {
        let (dt, dr) = pose_distance(&offset_at(&q), &reference);
        assert!(dt < 1e-9 && dr < 1e-8, "q = {q:?}: {dt:e} m, {dr:e} rad");
    }
}

fn calibrated(text: &str) -> RobotModel {
    let model = parse_ur_kinematics_yaml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.geometry(), Geometry::CalibratedChain);
    model
}

#[test]
fn calibrated_rotation_loads_as_a_calibrated_chain_and_a_far_one_is_refused() {
    let model = calibrated(&with_value("forearm", "roll", "0.0003"));
    assert_eq!(model.dh(), RobotModel::preset("ur5e").unwrap().dh());
    let error = refused(&with_value("forearm", "roll", "0.3"));
    let message = error.to_string();
    assert!(message.contains("not UR-type"), "{message}");
    assert!(message.contains("`forearm`"), "{message}");
    assert!(message.contains("roll, pitch, yaw"), "{message}");
    assert!(
        matches!(error, ModelFileError::NotUrType { link: "forearm", deviation, .. }
            if (deviation - 0.3).abs() < 1e-9),
        "{error:?}"
    );
}

#[test]
fn calibrated_translation_loads_and_a_far_one_is_refused_naming_link_and_component() {
    calibrated(&with_value("shoulder", "x", "0.0001"));
    let error = refused(&with_value("shoulder", "x", "0.2"));
    let message = error.to_string();
    assert!(message.contains("not UR-type"), "{message}");
    assert!(message.contains("`shoulder`: x = 0.2 m"), "{message}");
    assert!(
        matches!(
            error,
            ModelFileError::NotUrType {
                link: "shoulder",
                component: "x",
                ..
            }
        ),
        "{error:?}"
    );
}

#[test]
fn every_fixed_component_is_checked() {
    let fixed = [
        ("shoulder", ["x", "y"].as_slice()),
        ("upper_arm", &["x", "y", "z"]),
        ("forearm", &["y", "z"]),
        ("wrist_1", &["y"]),
        ("wrist_2", &["x", "z"]),
        ("wrist_3", &["x", "z"]),
    ];
    for (link, components) in fixed {
        for component in components {
            // A calibration's size loads as a calibrated chain; beyond the limit, refused.
            calibrated(&with_value(link, component, "-2e-6"));
            let error = refused(&with_value(link, component, "-0.2"));
            assert!(
                matches!(&error, ModelFileError::NotUrType { link: l, component: c, .. }
                    if l == &link && c == component),
                "{link}.{component}: {error}"
            );
        }
        for component in ["roll", "pitch", "yaw"] {
            let original = UR5E_YAML[UR5E_YAML.find(&format!("  {link}:")).unwrap()..]
                .lines()
                .find_map(|l| l.trim().strip_prefix(&format!("{component}: ")))
                .unwrap()
                .parse::<f64>()
                .unwrap();
            calibrated(&with_value(link, component, &(original + 2e-6).to_string()));
            let error = refused(&with_value(link, component, &(original + 0.3).to_string()));
            assert!(
                matches!(&error, ModelFileError::NotUrType { link: l, .. } if l == &link),
                "{link}.{component}: {error}"
            );
        }
    }
}

/// The calibrated example file: its FK is the URDF chain the file describes (an independent
/// product written here), its IK recovers joints exactly, and its hash is kept.
#[test]
fn the_calibrated_example_file_is_its_urdf_chain() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/models/ur5e-calibrated_kinematics.yaml"
    ))
    .unwrap();
    let model = calibrated(&text);
    assert_eq!(
        model.calibration().unwrap().hash(),
        Some("calib_5093416402618331042")
    );
    let origins = file_origins(&text);
    let nominal = RobotModel::preset("ur5e").unwrap();
    let settings = urkin_kinematics::SolverSettings::DEFAULT;
    let mut largest_offset: f64 = 0.0;
    for q in JOINT_VECTORS {
        let (dt, dr) = pose_distance(&urdf_chain(&origins, &q), &model.forward(&q).unwrap());
        assert!(dt < 1e-12 && dr < 1e-12, "q = {q:?}: {dt:e} m, {dr:e} rad");
        largest_offset = largest_offset
            .max(pose_distance(&model.forward(&q).unwrap(), &nominal.forward(&q).unwrap()).0);
        let pose = model.forward(&q).unwrap();
        let solutions = model.inverse(&pose, &settings).unwrap();
        assert!(solutions.slots.iter().filter_map(|s| s.joints).any(|s| {
            s.iter()
                .zip(q)
                .all(|(a, b)| urkin_kinematics::wrap_to_pi(a - b).abs() < 1e-9)
        }));
    }
    // The calibration moves the TCP by millimetres, as a real one does.
    assert!((2e-4..2e-2).contains(&largest_offset), "{largest_offset}");
}

#[test]
fn noise_within_tolerance_is_accepted() {
    let text = with_value("upper_arm", "y", "9e-7");
    let text = text.replacen("roll: 1.570796327", "roll: 1.5707970", 1);
    assert!(parse_ur_kinematics_yaml(&text, "x").is_ok());
}

#[test]
fn rotations_are_compared_as_matrices() {
    // Rx(-pi/2) written plainly is the same rotation as (pi/2, pi, pi).
    let plain = with_value("wrist_3", "roll", &(-FRAC_PI_2).to_string()).replace(
        "pitch: 3.141592653589793\n    yaw: 3.141592653589793",
        "pitch: 0\n    yaw: 0",
    );
    let model = parse_ur_kinematics_yaml(&plain, "x").unwrap();
    assert!((model.dh().d6 - 0.0996).abs() < 1e-12);
    // Same numbers with pitch and yaw dropped is Rx(+pi/2): a different rotation.
    let wrong = edited(
        "pitch: 3.141592653589793\n    yaw: 3.141592653589793",
        "pitch: 0\n    yaw: 0",
    );
    let error = refused(&wrong);
    assert!(
        matches!(error, ModelFileError::NotUrType { link: "wrist_3", deviation, .. }
            if (deviation - PI).abs() < 1e-6),
        "{error}"
    );
}

#[test]
fn missing_link_is_refused_naming_it() {
    let start = UR5E_YAML.find("  wrist_2:\n").unwrap();
    let end = UR5E_YAML.find("  wrist_3:\n").unwrap();
    let text = format!("{}{}", &UR5E_YAML[..start], &UR5E_YAML[end..]);
    let error = refused(&text);
    assert!(matches!(error, ModelFileError::Schema { .. }), "{error:?}");
    assert!(
        error.to_string().contains("`wrist_2` is missing"),
        "{error}"
    );
}

#[test]
fn missing_component_is_refused() {
    let error = refused(&edited(
        "    pitch: 0\n    yaw: -0\n  forearm:",
        "    pitch: 0\n  forearm:",
    ));
    assert!(matches!(error, ModelFileError::Schema { .. }), "{error:?}");
    assert!(error.to_string().contains("yaw"), "{error}");
}

#[test]
fn unknown_keys_are_refused() {
    for (text, word) in [
        (
            UR5E_YAML.replace("  hash:", "  elbow:\n    x: 0\n  hash:"),
            "elbow",
        ),
        (UR5E_YAML.replace("  hash:", "  toolx: 1\n  hash:"), "toolx"),
        (edited("    z: 0.1625\n", "    z: 0.1625\n    w: 0\n"), "w"),
        (format!("{UR5E_YAML}extra: 1\n"), "extra"),
    ] {
        let error = refused(&text);
        assert!(matches!(error, ModelFileError::Schema { .. }), "{error:?}");
        assert!(error.to_string().contains(word), "{error}");
    }
}

#[test]
fn hash_is_optional() {
    let text = edited("  hash: calib_12788084448423163542\n", "");
    assert!(parse_ur_kinematics_yaml(&text, "x").is_ok());
}

#[test]
fn malformed_yaml_is_a_syntax_error_with_a_line() {
    let text = edited("    z: 0.1333\n", "    z: [0.1333\n");
    let error = refused(&text);
    match &error {
        ModelFileError::Syntax {
            format: ModelFormat::UrKinematicsYaml,
            location: Some(location),
            message,
        } => {
            assert!(location.line > 1, "{location}");
            assert!(!message.is_empty());
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
    assert!(
        error.to_string().starts_with("YAML syntax error at line "),
        "{error}"
    );
}

#[test]
fn wrong_type_and_empty_document_are_schema_errors() {
    for text in [
        with_value("forearm", "x", "\"-0.425\""),
        String::new(),
        "kinematics: 3\n".to_owned(),
    ] {
        let error = refused(&text);
        assert!(
            matches!(error, ModelFileError::Schema { .. }),
            "{text:?}: {error:?}"
        );
    }
}

#[test]
fn non_finite_values_are_refused() {
    for (link, component) in [("forearm", "x"), ("shoulder", "y"), ("wrist_1", "yaw")] {
        let error = refused(&with_value(link, component, ".inf"));
        let message = error.to_string();
        assert!(
            message.contains(&format!(
                "kinematics.{link}.{component} = inf is not finite"
            )),
            "{message}"
        );
    }
    let error = refused(&with_value("forearm", "x", ".nan"));
    assert!(error.to_string().contains("not finite"), "{error}");
}

#[test]
fn degenerate_lengths_are_refused_by_the_core() {
    let error = refused(&with_value("forearm", "x", "0"));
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
    assert!(error.to_string().contains("a2 = 0 m"), "{error}");
}
