//! `load_model` and the example model files in `experiments/models/`.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use urkin_formats::{ModelFileError, load_model};
use urkin_kinematics::RobotModel;
use urkin_kinematics::pose_distance;

fn example(name: &str) -> PathBuf {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/models"
    ))
    .join(name)
}

#[test]
fn example_toml_is_ur5e_with_a_gripper() {
    let model = load_model(&example("ur5e-with-gripper.toml")).unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(model.name(), "ur5e-with-gripper");
    assert_eq!(model.dh(), preset.dh());
    assert_eq!(*model.tool(), Isometry3::translation(0.0, 0.0, 0.15));
    let q = [0.5, -1.0, 1.2, -1.7, -1.5, 0.3];
    let expected = preset.forward(&q).unwrap() * Isometry3::translation(0.0, 0.0, 0.15);
    let (dt, dr) = pose_distance(&model.forward(&q).unwrap(), &expected);
    assert!(dt < 1e-12 && dr < 1e-12);
}

#[test]
fn example_yaml_is_ur5e() {
    let model = load_model(&example("ur5e-default_kinematics.yaml")).unwrap();
    let preset = RobotModel::preset("ur5e").unwrap();
    assert_eq!(model.name(), "ur5e-default_kinematics");
    for ((name, got), (_, want)) in model.dh().named().iter().zip(preset.dh().named()) {
        assert!((got - want).abs() < 1e-12, "{name}: {got} vs {want}");
    }
}

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("urkin-formats-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn yml_extension_and_errors_name_the_file() {
    let dir = scratch_dir();
    let yml = dir.join("copy.YML");
    std::fs::copy(example("ur5e-default_kinematics.yaml"), &yml).unwrap();
    assert_eq!(load_model(&yml).unwrap().name(), "copy");

    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "preset = \"ur5e\"\nspeed = 1\n").unwrap();
    let error = load_model(&bad).unwrap_err();
    assert!(
        matches!(error.content_error(), ModelFileError::Schema { .. }),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(message.starts_with(&bad.display().to_string()), "{message}");
    assert!(message.contains("speed"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_file_is_a_read_error_naming_the_path() {
    let path = example("no-such-model.toml");
    let error = load_model(&path).unwrap_err();
    assert!(matches!(error, ModelFileError::Read { .. }), "{error:?}");
    assert!(error.to_string().contains("no-such-model.toml"), "{error}");
}

#[test]
fn unknown_extension_is_refused() {
    for name in ["model.json", "model", "model.urdf"] {
        let error = load_model(Path::new(name)).unwrap_err();
        assert!(
            matches!(error, ModelFileError::UnknownExtension { .. }),
            "{name}: {error:?}"
        );
        assert!(error.to_string().contains(name), "{error}");
    }
}
