//! `urkin report` as a binary: a tiny set into a directory; bad sets fail with one line, exit 2,
//! and no report.

use std::fs;
use std::path::Path;
use std::process::Command;

fn urkin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_urkin"))
}

/// A tiny set in `dir`: the paper's poses, one coarse slice with two random paths, the clean
/// example path.
fn write_set(dir: &Path) {
    fs::write(
        dir.join("poses.toml"),
        include_str!("../../../experiments/paper-poses.toml"),
    )
    .unwrap();
    fs::write(
        dir.join("path.toml"),
        include_str!("../../../experiments/plan-clean.toml"),
    )
    .unwrap();
    fs::write(
        dir.join("tiny.toml"),
        r#"name = "tiny"
robot = "ur5e"
[[sweep]]
name = "z0.4"
region = { type = "slice", origin = [0.0, 0.0, 0.4], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = [-1.0, 1.0], v_range = [-1.0, 1.0], resolution = 0.2 }
orientations = { type = "fixed", rotation_vector = [0.0, 3.141592653589793, 0.0] }
[paths]
count = 2
seed = 5
length_m = [0.1, 0.2]
rotation_rad = [0.0, 0.2]
"#,
    )
    .unwrap();
    fs::write(
        dir.join("set.toml"),
        "name = \"tiny-set\"\ntitle = \"Tiny\"\nexperiments = [\"poses.toml\", \"tiny.toml\"]\n\
         trajectory = \"path.toml\"\n",
    )
    .unwrap();
}

#[test]
fn report_writes_a_tiny_set() {
    let tmp = tempfile::tempdir().unwrap();
    write_set(tmp.path());
    let out = tmp.path().join("r");
    let o = urkin()
        .arg("report")
        .arg(tmp.path().join("set.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("index.html") && text.contains("| stage |"),
        "{text}"
    );
    for f in [
        "index.md",
        "index.html",
        "manifest.json",
        "tiny-z0.4-margin.png",
        "tiny-z0.4-margin.svg",
        "tiny-paths-travel.png",
        "path-qd.png",
        "path-tcp.svg",
        "data/tiny/z0.4.parquet",
        "data/paper-poses/run.json",
        "trajectory/path.mcap",
        "trajectory/path.script",
        "trajectory/path.csv",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }

    // --json, default output directory reports/<name> under the working directory, --from.
    let o = urkin()
        .current_dir(tmp.path())
        .args(["report", "set.toml", "--json", "--from"])
        .arg(out.join("data"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["manifest"]["files"].as_array().unwrap().len() > 20);
    assert!(tmp.path().join("reports/tiny-set/index.html").is_file());
}

#[test]
fn bad_sets_fail_with_one_line_and_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    write_set(tmp.path());
    let bad = tmp.path().join("tiny.toml");
    let text = fs::read_to_string(&bad).unwrap();
    fs::write(&bad, text.replace("robot = \"ur5e\"", "robot = \"ur99\"")).unwrap();
    let out = tmp.path().join("r");
    let o = urkin()
        .arg("report")
        .arg(tmp.path().join("set.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("tiny.toml") && err.contains("ur99"), "{err}");
    assert!(!out.exists());

    let o = urkin()
        .args(["report", "/nonexistent/set.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("/nonexistent/set.toml"), "{err}");
}

/// A set with only a `[calibration]` table: the example calibrated UR5e against the ur5e.
fn write_calibration_set(dir: &Path, slice: &str) {
    fs::write(
        dir.join("arm.yaml"),
        include_str!("../../../experiments/models/ur5e-calibrated_kinematics.yaml"),
    )
    .unwrap();
    fs::write(
        dir.join("nominal.yaml"),
        include_str!("../../../experiments/models/ur5e-default_kinematics.yaml"),
    )
    .unwrap();
    fs::write(
        dir.join("cal.toml"),
        format!(
            "name = \"cal\"\ntitle = \"Calibrated\"\nexperiments = []\n[calibration]\n\
             robot = \"arm.yaml\"\nagainst = \"ur5e\"\nsamples = 200\n[calibration.slice]\n{slice}"
        ),
    )
    .unwrap();
}

const SLICE: &str = "joints = [2, 3]\nx_range = [-3.0, 3.0]\ny_range = [-2.5, 2.5]\n\
                     cells = [12, 10]\nat = [0.3, 0.0, 0.0, -1.2, -1.4, 0.2]\n";

/// The TCP position `urkin fk --json` prints for `robot` at `q`.
fn fk_position(robot: &Path, q: &[f64; 6]) -> [f64; 3] {
    let joints = q.map(|v| v.to_string()).join(",");
    let o = urkin()
        .arg("fk")
        .arg("--robot")
        .arg(robot)
        .args(["--joints", &joints, "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    std::array::from_fn(|i| v["matrix"][i][3].as_f64().unwrap())
}

#[test]
fn a_calibration_set_maps_the_nominal_models_error_over_its_slice() {
    let tmp = tempfile::tempdir().unwrap();
    write_calibration_set(tmp.path(), SLICE);
    let out = tmp.path().join("r");
    let o = urkin()
        .arg("report")
        .arg(tmp.path().join("cal.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "calibration-same-joints.png",
        "calibration-same-joints.svg",
        "calibration-nominal-ik.png",
        "calibration-nominal-ik.svg",
        "calibration-slice.csv",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let index = fs::read_to_string(out.join("index.md")).unwrap();
    assert!(index.contains("## Calibration"), "{index}");
    assert!(index.contains("calibration hash calib_"), "{index}");

    let csv = fs::read_to_string(out.join("calibration-slice.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("q2_rad,q3_rad,same_joints_tcp_error_mm,nominal_ik_tcp_miss_mm")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 120);
    // Cell centres: 12 along q2 over [-3, 3], 10 along q3 over [-2.5, 2.5], x fastest.
    assert!((rows[0][0] + 2.75).abs() < 1e-12 && (rows[0][1] + 2.25).abs() < 1e-12);
    assert!((rows[13][0] + 2.25).abs() < 1e-12 && (rows[13][1] + 1.75).abs() < 1e-12);
    // The same-joints error against the two models' FK as `urkin fk` prints them.
    for row in [&rows[0], &rows[57], &rows[119]] {
        let q = [0.3, row[0], row[1], -1.2, -1.4, 0.2];
        let a = fk_position(&tmp.path().join("arm.yaml"), &q);
        let b = fk_position(&tmp.path().join("nominal.yaml"), &q);
        let distance = (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt() * 1e3;
        assert!((distance - row[2]).abs() < 1e-9, "{distance} mm vs {row:?}");
    }
    // A real calibration: the nominal model is off by about a millimetre everywhere, and its
    // IK's joints miss on the calibrated arm by about as much.
    for row in &rows {
        assert!(row[2] > 0.05 && row[2] < 10.0, "{row:?}");
        assert!(
            row[3].is_nan() || (row[3] > 0.01 && row[3] < 10.0),
            "{row:?}"
        );
    }
    assert!(rows.iter().filter(|r| r[3].is_finite()).count() > 100);
}

#[test]
fn bad_calibration_tables_fail_with_one_line_naming_the_field() {
    for (slice, robot, expected) in [
        (
            SLICE.replace("[2, 3]", "[2, 2]"),
            "arm.yaml",
            "calibration.slice.joints",
        ),
        (
            SLICE.replace("[12, 10]", "[12, 1]"),
            "arm.yaml",
            "calibration.slice.cells",
        ),
        (
            SLICE.replace("[-3.0, 3.0]", "[3.0, -3.0]"),
            "arm.yaml",
            "calibration.slice.x_range",
        ),
        (
            SLICE.replace("0.3, 0.0", "nan, 0.0"),
            "arm.yaml",
            "calibration.slice.at",
        ),
        (SLICE.to_string(), "nominal.yaml", "not a calibrated model"),
        (SLICE.to_string(), "missing.yaml", "calibration.robot"),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        write_calibration_set(tmp.path(), &slice);
        let set = tmp.path().join("cal.toml");
        let text = fs::read_to_string(&set).unwrap();
        fs::write(&set, text.replace("\"arm.yaml\"", &format!("{robot:?}"))).unwrap();
        let out = tmp.path().join("r");
        let o = urkin()
            .arg("report")
            .arg(&set)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{expected}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("cal.toml") && err.contains(expected), "{err}");
        assert!(!out.exists());
    }
}
