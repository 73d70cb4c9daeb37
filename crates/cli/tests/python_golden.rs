//! The values the Python package's tests compare against (`crates/python/tests/golden/cli.json`)
//! are what this binary prints today: the test runs every case through `urkin ... --json` and
//! compares with the file. After a deliberate change of output, rewrite the file with
//! `URKIN_BLESS=1 cargo test -p urkin --test python_golden`.
//!
//! The binary's output goes into the file as the text it printed, never parsed and written
//! again: serde_json's default float parsing may be one unit in the last place off, and the
//! Python tests compare bit for bit.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{Value, json};

/// A JSON object from keys and values already written as JSON text.
fn object(entries: &[(&str, String)]) -> String {
    let fields: Vec<String> = entries
        .iter()
        .map(|(key, value)| format!("{}: {value}", json!(key)))
        .collect();
    format!("{{\n{}\n}}", fields.join(",\n"))
}

fn array(items: &[String]) -> String {
    format!("[\n{}\n]", items.join(",\n"))
}
use urkin_kinematics::RobotModel;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden_path() -> PathBuf {
    workspace().join("crates/python/tests/golden/cli.json")
}

/// Runs the binary from the workspace root (model files are named relative to it); its JSON as
/// printed.
fn urkin_json(args: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    serde_json::from_str::<Value>(&text).expect("valid JSON");
    text.trim_end().to_owned()
}

/// SplitMix64: a fixed, dependency-free sequence, so the cases never change by themselves.
struct Seq(u64);

impl Seq {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn joints(&mut self) -> [f64; 6] {
        std::array::from_fn(|_| (2.0 * self.next() - 1.0) * std::f64::consts::PI)
    }
}

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The robots of the cases: presets of each maker and profile, a model file with a tool, and a
/// factory-calibrated arm.
const ROBOTS: [(&str, &str); 6] = [
    ("ur5e", "default"),
    ("ur5-paper", "paper"),
    ("tm5-900", "default"),
    ("aubo-i5", "default"),
    ("experiments/models/ur5e-with-gripper.toml", "default"),
    (
        "experiments/models/ur5e-calibrated_kinematics.yaml",
        "default",
    ),
];

fn model(name: &str) -> RobotModel {
    if name.contains('/') {
        urkin_formats::load_model(&workspace().join(name)).expect("example model loads")
    } else {
        RobotModel::preset(name).expect("preset")
    }
}

fn expected() -> String {
    let mut seq = Seq(25);
    let mut ik = Vec::new();
    let mut fk = Vec::new();
    for (robot, profile) in ROBOTS {
        let model = model(robot);
        for k in 0..8 {
            let q = seq.joints();
            let mut m = model.forward(&q).expect("finite").to_homogeneous();
            // Every fourth pose moved beyond the arm's reach: unreachable and out-of-reach slots.
            if k % 4 == 3 {
                for i in 0..3 {
                    m[(i, 3)] *= 2.5;
                }
            }
            let matrix: Vec<f64> = (0..16).map(|i| m[(i / 4, i % 4)]).collect();
            let prev = seq.joints();
            let args = vec![
                "ik".to_owned(),
                "--json".to_owned(),
                format!("--robot={robot}"),
                format!("--profile={profile}"),
                format!("--matrix={}", list(&matrix)),
                format!("--prev={}", list(&prev)),
            ];
            ik.push(object(&[
                ("robot", json!(robot).to_string()),
                ("profile", json!(profile).to_string()),
                ("matrix", json!(matrix).to_string()),
                ("prev", json!(prev).to_string()),
                ("output", urkin_json(&args)),
            ]));
        }
        for _ in 0..3 {
            let q = seq.joints();
            let args = vec![
                "fk".to_owned(),
                "--json".to_owned(),
                format!("--robot={robot}"),
                format!("--joints={}", list(&q)),
            ];
            fk.push(object(&[
                ("robot", json!(robot).to_string()),
                ("joints", json!(q).to_string()),
                ("output", urkin_json(&args)),
            ]));
        }
    }
    let plan_args = |extra: &[&str]| -> Vec<String> {
        ["plan", "experiments/plan-clean.toml", "--json"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let plan = |strategy: Value, rate: Value, extra: &[&str]| {
        object(&[
            ("path", json!("experiments/plan-clean.toml").to_string()),
            ("strategy", strategy.to_string()),
            ("rate", rate.to_string()),
            ("report", urkin_json(&plan_args(extra))),
        ])
    };
    object(&[
        (
            "about",
            json!(
                "What `urkin` prints for these inputs; written by \
                 crates/cli/tests/python_golden.rs (URKIN_BLESS=1), read by the Python \
                 package's tests."
            )
            .to_string(),
        ),
        ("ik", array(&ik)),
        ("fk", array(&fk)),
        (
            "paper",
            urkin_json(&["paper".to_owned(), "--json".to_owned()]),
        ),
        (
            "plan",
            array(&[
                plan(Value::Null, Value::Null, &[]),
                plan(
                    json!("alg2"),
                    json!(125.0),
                    &["--strategy", "alg2", "--rate", "125"],
                ),
            ]),
        ),
    ]) + "\n"
}

#[test]
fn the_python_golden_file_is_what_the_binary_prints() {
    let expected = expected();
    let path = golden_path();
    if std::env::var_os("URKIN_BLESS").is_some() {
        std::fs::write(&path, &expected).expect("golden file written");
        return;
    }
    serde_json::from_str::<Value>(&expected).expect("the golden document is JSON");
    let found = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; write it with URKIN_BLESS=1", path.display()));
    assert!(
        found == expected,
        "{} differs from what the binary prints; if the change is meant, rewrite it with \
         URKIN_BLESS=1 cargo test -p urkin --test python_golden",
        path.display()
    );
}
