//! A synthetic trajectory: a smooth rest-to-rest joint motion on a UR5e with non-trivial base and
//! tool frames, sampled at the e-Series period, with the TCP from FK.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use urkin_export::ExportInput;
use urkin_kinematics::RobotModel;
use urkin_planner::trajectory::{TimedSample, Trajectory};

pub const PERIOD: f64 = 0.002;
pub const SAMPLES: usize = 301;
pub const ACCEL: [f64; 6] = [3.0, 3.0, 4.0, 6.0, 6.0, 6.5];

pub fn model() -> RobotModel {
    let base = Isometry3::from_parts(
        Translation3::new(0.4, -0.2, 0.75),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
    );
    let tool = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.15),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
    );
    RobotModel::preset("ur5e")
        .unwrap()
        .with_base(base)
        .unwrap()
        .with_tool(tool)
        .unwrap()
}

/// `q(t) = q0 + dq (1 - cos(pi t / T)) / 2`: at rest at both ends, analytic derivatives.
pub fn trajectory(model: &RobotModel) -> Trajectory {
    trajectory_of(model, SAMPLES)
}

/// [`trajectory`] with `n` samples.
pub fn trajectory_of(model: &RobotModel, n: usize) -> Trajectory {
    let q0 = [0.3, -1.4, 1.6, -1.7, -1.5, 0.2];
    let dq = [0.8, 0.5, -0.6, 0.9, 0.4, -1.3];
    let duration = (n - 1) as f64 * PERIOD;
    let w = PI / duration;
    let samples = (0..n)
        .map(|k| {
            let t = k as f64 * PERIOD;
            let (s, c) = (w * t).sin_cos();
            let q = std::array::from_fn(|j| q0[j] + dq[j] * (1.0 - c) / 2.0);
            let qd = std::array::from_fn(|j| dq[j] * w * s / 2.0);
            let qdd = std::array::from_fn(|j| dq[j] * w * w * c / 2.0);
            TimedSample {
                t,
                q,
                qd,
                qdd,
                tcp: model.forward(&q).unwrap(),
                slot: (k / 100) % 8,
            }
        })
        .collect();
    Trajectory {
        period: PERIOD,
        samples,
    }
}

pub fn report() -> serde_json::Value {
    serde_json::json!({
        "status": "ok",
        "strategy": "alg2",
        "path_samples": 42,
        "duration": 0.6,
        "branch_switches": [],
        "limits": { "velocity_scale": 1.0 },
    })
}

pub fn input<'a>(
    model: &'a RobotModel,
    trajectory: &'a Trajectory,
    report: &'a serde_json::Value,
) -> ExportInput<'a> {
    ExportInput {
        model,
        trajectory,
        strategy: "alg2",
        acceleration_limits: ACCEL,
        report,
    }
}

/// `trajectory` of `model` written as `format` to a file `name` in a new temporary directory
/// (kept alive by the returned handle), with [`report`].
pub fn write_in_temp_dir(
    model: &RobotModel,
    trajectory: &Trajectory,
    format: urkin_export::Format,
    name: &str,
) -> (tempfile::TempDir, std::path::PathBuf) {
    let report = report();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    urkin_export::write_trajectory(&path, format, &input(model, trajectory, &report)).unwrap();
    (dir, path)
}

/// Names of the entries in `dir`, sorted.
pub fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
