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
