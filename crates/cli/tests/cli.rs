//! The `urkin` binary as a user runs it: output shapes, exit codes, one-line errors.

use std::process::{Command, Output};

use serde_json::Value;

/// Presets `urkin robots` lists.
const PRESET_COUNT: usize = 18;

fn urkin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = urkin(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Bad input: exit code 2, exactly one line on stderr naming the problem, nothing on stdout.
fn assert_refused(args: &[&str], needle: &str) {
    let out = urkin(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: {stderr:?} lacks {needle:?}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn robots_lists_every_preset_with_parameters_and_limits() {
    let v = json(&["robots", "--json"]);
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), PRESET_COUNT);
    let ur10 = robots.iter().find(|r| r["name"] == "ur10").unwrap();
    assert_eq!(ur10["dh_m"]["d4"], 0.163941);
    assert_eq!(
        numbers(&ur10["max_velocity_deg_s"]),
        [120.0, 120.0, 180.0, 180.0, 180.0, 180.0]
    );
    assert_eq!(ur10["zero_convention"], "universal-robots");
    let paper = robots.iter().find(|r| r["name"] == "ur5-paper").unwrap();
    assert_eq!(paper["zero_convention"], "positive-lengths");
    assert_eq!(numbers(&ur10["joint_map"]["signs"]), [1.0; 6]);
    let tm12 = robots.iter().find(|r| r["name"] == "tm12").unwrap();
    assert_eq!(tm12["joint_names"][0], "joint_1");
    assert_eq!(tm12["zero_convention"], "joint-map");
    assert_eq!(
        numbers(&tm12["joint_map"]["signs"]),
        [1.0, -1.0, -1.0, -1.0, 1.0, 1.0]
    );
    assert_eq!(
        numbers(&tm12["upper_limits_rad"])[2],
        166.0_f64.to_radians()
    );
    let aubo = robots.iter().find(|r| r["name"] == "aubo-i5").unwrap();
    assert_eq!(aubo["joint_names"][1], "upperArm_joint");
    assert_eq!(aubo["zero_convention"], "joint-map");
    assert_eq!(
        numbers(&aubo["joint_map"]["signs"]),
        [1.0, 1.0, -1.0, 1.0, 1.0, 1.0]
    );
    assert_eq!(aubo["dh_m"]["d4"], 0.1215);
    let md = String::from_utf8(urkin(&["robots"]).stdout).unwrap();
    assert!(md.contains("| ur30 |"));
    assert!(
        md.contains("signs +---++, offsets [0, 90, 0, 90, 0, 180] deg"),
        "{md}"
    );
    assert!(
        md.contains("| aubo-i10 |")
            && md.contains("signs ++-+++, offsets [0, 90, 0, 90, 0, 180] deg"),
        "{md}"
    );
}

#[test]
fn fk_reports_pose_rotation_vector_det_and_singularity() {
    let v = json(&["fk", "--robot", "ur5e", "--joints", "0,0,0,0,0,0", "--json"]);
    let p = numbers(&v["position_m"]);
    assert!((p[0] - (-0.8172)).abs() < 1e-12 && (p[1] - (-0.2329)).abs() < 1e-12);
    assert!((p[2] - 0.0628).abs() < 1e-12);
    // q3 = q5 = 0: elbow and wrist singular at once.
    assert_eq!(v["det_j_m3"], 0.0);
    assert_eq!(v["singularity"]["margins"]["wrist"], 0.0);
    assert_eq!(v["matrix"].as_array().unwrap().len(), 4);
}

#[test]
fn ik_round_trips_through_fk_and_shows_all_eight_slots() {
    let q = "0.5,-1.2,1.4,-1.7,-1.5,0.3";
    let fk = json(&["fk", "--robot", "ur10e", "--joints", q, "--json"]);
    let p: Vec<String> = numbers(&fk["position_m"])
        .into_iter()
        .chain(numbers(&fk["rotation_vector_rad"]))
        .map(|x| format!("{x:.17}"))
        .collect();
    let v = json(&[
        "ik",
        "--robot",
        "ur10e",
        "--pose",
        &p.join(","),
        "--prev",
        q,
        "--json",
    ]);
    assert_eq!(v["slots"].as_array().unwrap().len(), 8);
    assert_eq!(v["valid_count"], 8);
    let chosen = numbers(&v["alg1"]["q"]);
    let expected = [0.5, -1.2, 1.4, -1.7, -1.5, 0.3];
    for (a, b) in chosen.iter().zip(expected) {
        assert!((a - b).abs() < 1e-9, "{chosen:?}");
    }
    assert_eq!(v["alg2"]["trace"], serde_json::json!([1, 5, 6, 3, 24]));
    // The matrix form gives the same slots.
    let m: Vec<String> = fk["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(numbers)
        .map(|x| format!("{x:.17}"))
        .collect();
    let vm = json(&[
        "ik",
        "--robot",
        "ur10e",
        "--matrix",
        &m.join(","),
        "--select",
        "alg1",
        "--json",
    ]);
    assert!(vm.get("alg2").is_none());
    for (a, b) in v["slots"]
        .as_array()
        .unwrap()
        .iter()
        .zip(vm["slots"].as_array().unwrap())
    {
        assert_eq!(a["status"], b["status"]);
        for (x, y) in numbers(&a["q"]).iter().zip(numbers(&b["q"])) {
            assert!((x - y).abs() < 1e-9);
        }
    }
}

#[test]
fn ik_reports_an_unreachable_pose_without_failing() {
    let v = json(&["ik", "--robot", "ur3", "--pose", "2,0,0,0,0,0", "--json"]);
    assert_eq!(v["valid_count"], 0);
    assert!(v["alg1"].is_null());
    assert_eq!(v["alg2"]["found"], false);
}

#[test]
fn paper_json_has_the_documented_shape() {
    let v = json(&["paper", "--json"]);
    let tests = v["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 10);
    for (i, t) in tests.iter().enumerate() {
        assert_eq!(t["test"], i + 1);
        assert_eq!(t["target"].as_array().unwrap().len(), 6);
        for alg in ["alg1", "alg2"] {
            let a = &t[alg];
            if a.is_null() {
                continue;
            }
            assert_eq!(a["q"].as_array().unwrap().len(), 6);
            assert!(a["det_mm3"].is_f64() && a["diff"].is_f64());
        }
        if !t["alg2"].is_null() {
            let trace = t["alg2"]["trace"].as_array().unwrap();
            assert_eq!(trace[0], 1);
        }
    }
    // Test 7 is regular and its own joint vector is the least-motion choice from zero.
    let t7 = numbers(&tests[6]["alg1"]["q"]);
    let pi = std::f64::consts::PI;
    for (a, b) in t7
        .iter()
        .zip([pi / 3.0, pi / 3.0, pi / 2.0, pi / 4.0, pi / 3.0, 0.0])
    {
        assert!((a - b).abs() < 1e-9, "{t7:?}");
    }
    // det J in mm^3 of that set, eq 46 with the paper's millimetre table.
    let (q2, q3, q4, q5) = (pi / 3.0, pi / 2.0, pi / 4.0, pi / 3.0);
    let det = q3.sin()
        * q5.sin()
        * 425.0
        * 392.0
        * (q2.cos() * 425.0 + (q2 + q3).cos() * 392.0 + (q2 + q3 + q4).sin() * 94.75);
    let got = tests[6]["alg1"]["det_mm3"].as_f64().unwrap();
    assert!((got - det).abs() < 1e-6 * det.abs(), "{got} vs {det}");
    let md = String::from_utf8(urkin(&["paper"]).stdout).unwrap();
    assert!(md.contains("The algorithms disagree on tests:"));
}

#[test]
fn a_model_file_can_stand_for_a_preset() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments/models/");
    let yaml = format!("{root}ur5e-default_kinematics.yaml");
    let a = json(&[
        "fk",
        "--robot",
        &yaml,
        "--joints",
        "0.1,0.2,0.3,0.4,0.5,0.6",
        "--json",
    ]);
    let b = json(&[
        "fk",
        "--robot",
        "ur5e",
        "--joints",
        "0.1,0.2,0.3,0.4,0.5,0.6",
        "--json",
    ]);
    for (x, y) in numbers(&a["position_m"])
        .iter()
        .zip(numbers(&b["position_m"]))
    {
        assert!((x - y).abs() < 1e-9);
    }
    let toml = format!("{root}ur5e-with-gripper.toml");
    let c = json(&["fk", "--robot", &toml, "--joints", "0,0,0,0,0,0", "--json"]);
    // A 0.15 m tool along the flange z axis, which points along -y of the base at q = 0.
    assert!((numbers(&c["position_m"])[1] - (-0.2329 - 0.15)).abs() < 1e-12);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    assert_refused(&["fk", "--joints", "1,2,3"], "needs 6");
    assert_refused(&["fk", "--joints", "1,2,3,4,5,x"], "not a number");
    assert_refused(&["fk", "--joints", "1,2,3,4,5,inf"], "not finite");
    assert_refused(&["ik", "--pose", "nan,0,0,0,0,0"], "not finite");
    assert_refused(
        &["ik", "--pose", "1,0,0,0,0,0", "--prev", "0,0,0"],
        "--prev",
    );
    assert_refused(
        &["ik", "--robot", "ur7", "--pose", "1,0,0,0,0,0"],
        "neither a preset",
    );
    assert_refused(
        &["ik", "--matrix", "1,0.1,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1"],
        "not orthonormal",
    );
    assert_refused(
        &["ik", "--matrix", "1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1"],
        "last row",
    );
    assert_refused(&["ik"], "required");
    assert_refused(
        &[
            "ik",
            "--pose",
            "0.4,-0.2,0.3,0,3.1416,0",
            "--prev",
            "1e308,0,0,0,0,0",
        ],
        "--prev: item 1 = 1e308 rad is beyond",
    );
    assert_refused(
        &["fk", "--joints", "0,0,0,0,0,0", "--tool", "0,0,nan,0,0,0"],
        "not finite",
    );
    assert_refused(
        &["fk", "--joints", "0,0,0,0,0,0", "--profile", "fast"],
        "fast",
    );
    assert_refused(&["launch"], "launch");
    let dir = std::env::temp_dir().join(format!("urkin-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("calibrated.yaml");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments/models/");
    let text = std::fs::read_to_string(format!("{root}ur5e-default_kinematics.yaml")).unwrap();
    // A forearm 0.2 m off the nominal layout: no calibration, another arm.
    let calibrated = "  forearm:\n    x: -0.425\n    y: 0.2\n";
    let edited = text.replacen("  forearm:\n    x: -0.425\n    y: 0\n", calibrated, 1);
    assert_ne!(edited, text);
    std::fs::write(&bad, edited).unwrap();
    assert_refused(
        &[
            "fk",
            "--robot",
            bad.to_str().unwrap(),
            "--joints",
            "0,0,0,0,0,0",
        ],
        "not UR-type",
    );
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[dh\n").unwrap();
    assert_refused(
        &[
            "fk",
            "--robot",
            broken.to_str().unwrap(),
            "--joints",
            "0,0,0,0,0,0",
        ],
        "syntax",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn experiment(name: &str) -> String {
    format!("{}/../../experiments/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn plan_reports_and_exports_every_format() {
    let dir = std::env::temp_dir().join(format!("urkin-plan-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let clean = experiment("plan-clean.toml");
    let report = json(&["plan", &clean, "--json"]);
    assert_eq!(report["jumps"].as_array().unwrap().len(), 0);
    let samples = report["trajectory_samples"].as_u64().unwrap() as usize;
    for (file, strategy) in [
        ("t.csv", "alg1"),
        ("t.parquet", "alg2"),
        ("t.mcap", "optimal"),
        ("t.script", "optimal"),
    ] {
        let out = dir.join(file);
        let r = json(&[
            "plan",
            &clean,
            "--out",
            out.to_str().unwrap(),
            "--strategy",
            strategy,
            "--json",
        ]);
        assert_eq!(r["strategy"], strategy);
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.len() > 1000, "{file} is {} bytes", bytes.len());
        if file.ends_with(".csv") {
            let text = String::from_utf8(bytes.clone()).unwrap();
            assert_eq!(
                text.lines().count(),
                r["trajectory_samples"].as_u64().unwrap() as usize + 1
            );
            assert!(text.starts_with("t,q1,q2,q3,q4,q5,q6,qd1"));
        }
        if file.ends_with(".script") {
            let text = String::from_utf8(bytes).unwrap();
            assert_eq!(text.matches("servoj(").count(), samples);
            assert!(text.contains("t=0.002"));
        }
    }
    // servoj faster than the controller's cycle cannot keep the timing: written, with a warning.
    let script = dir.join("fast.script");
    for (rate, warned) in [("1000", true), ("500", false), ("250", false)] {
        let out = urkin(&[
            "plan",
            &clean,
            "--out",
            script.to_str().unwrap(),
            "--rate",
            rate,
        ]);
        assert!(out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            stderr.contains("shorter than the 0.002 s cycle of the e-Series controller"),
            warned,
            "--rate {rate}: {stderr}"
        );
    }
    // A path that needs a jump: refused, one line, nothing written.
    let winding = experiment("plan-wrist3-winding.toml");
    let out = dir.join("refused.csv");
    assert_refused(
        &["plan", &winding, "--out", out.to_str().unwrap()],
        "--allow-jumps",
    );
    assert!(!out.exists());
    let allowed = urkin(&[
        "plan",
        &winding,
        "--allow-jumps",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(allowed.status.success());
    assert!(out.exists());
    assert!(String::from_utf8_lossy(&allowed.stderr).contains("warning"));
    // A bad output name fails before any work and writes nothing.
    let bad = dir.join("t.xlsx");
    assert_refused(
        &["plan", &clean, "--out", bad.to_str().unwrap()],
        "unknown extension",
    );
    assert!(!bad.exists());
    let missing_dir = dir.join("no/such/dir/t.csv");
    assert_refused(
        &["plan", &clean, "--out", missing_dir.to_str().unwrap()],
        "no/such/dir",
    );
    assert_refused(&["plan", "no-such-path.toml"], "cannot read");
    assert_refused(&["plan", &clean, "--rate", "0"], "--rate");
    let cb3 = json(&["plan", &clean, "--rate", "125", "--json"]);
    assert_eq!(cb3["controller_period_s"], 0.008);
    let broken = dir.join("broken.toml");
    std::fs::write(
        &broken,
        "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\nsegments = []\n",
    )
    .unwrap();
    assert_refused(&["plan", broken.to_str().unwrap()], "no segments");
    // The jerk limit: reported per joint, off with "none", bad values refused with exit 2.
    let limit = report["max_jerk"].as_array().unwrap();
    let fraction = numbers(&report["peak_jerk_fraction"]);
    assert_eq!((limit.len(), fraction.len()), (6, 6));
    assert!(fraction.iter().all(|f| *f <= 1.0 + 1e-6) && fraction.iter().any(|f| *f > 0.9));
    let markdown = String::from_utf8(urkin(&["plan", &clean]).stdout).unwrap();
    assert!(markdown.contains("peak jerk / limit"), "{markdown}");
    let text = std::fs::read_to_string(&clean).unwrap();
    let with_jerk = |value: &str| {
        let file = dir.join("jerk.toml");
        std::fs::write(&file, format!("{text}\n[limits]\nmax_jerk = {value}\n")).unwrap();
        file
    };
    let none = json(&["plan", with_jerk("\"none\"").to_str().unwrap(), "--json"]);
    assert!(none["max_jerk"].is_null() && none["peak_jerk_fraction"].is_null());
    assert!(numbers(&none["peak_jerk"]).iter().any(|j| *j > 1000.0));
    assert!(none["duration_s"].as_f64() < report["duration_s"].as_f64());
    for (value, needle) in [
        ("[300, 300, -1, 300, 300, 300]", "max_jerk of joint 3"),
        ("[300, 300, 0, 300, 300, 300]", "max_jerk of joint 3"),
        ("[300, 300, 300, nan, 300, 300]", "not finite"),
        ("\"off\"", "max_jerk"),
        ("[1e-6, 300, 300, 300, 300, 300]", "too small"),
    ] {
        let out = dir.join("jerk.csv");
        assert_refused(
            &[
                "plan",
                with_jerk(value).to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            needle,
        );
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("urkin-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn sweep_of_the_paper_poses_agrees_with_paper() {
    let paper = json(&["paper", "--json"]);
    let expected: Vec<u64> = paper["disagreements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(expected, [7, 8, 9]);
    let dir = temp_dir("sweep-paper");
    let out = dir.to_str().unwrap();
    let run = json(&[
        "sweep",
        &experiment("paper-poses.toml"),
        "--out",
        out,
        "--json",
    ]);
    assert_eq!(run["manifest"]["sweeps"][0]["total_samples"], 10);
    let file = std::fs::File::open(dir.join("table2.parquet")).unwrap();
    use polars::prelude::*;
    let frame = ParquetReader::new(file).finish().unwrap();
    let agree: Vec<bool> = frame
        .column("agree")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|b| b.unwrap())
        .collect();
    let disagree: Vec<u64> = (0..10)
        .filter(|&i| !agree[i])
        .map(|i| i as u64 + 1)
        .collect();
    assert_eq!(disagree, expected);
    // The chosen slots are the paper command's too.
    let slots = frame.column("alg1_slot").unwrap().u32().unwrap().clone();
    for (i, test) in paper["tests"].as_array().unwrap().iter().enumerate() {
        let slot = test["alg1"]["slot"].as_u64().map(|s| s as u32);
        assert_eq!(slots.get(i), slot, "test {}", i + 1);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_shards_merge_and_bad_experiments_write_nothing() {
    let dir = temp_dir("sweep-shards");
    let out = dir.to_str().unwrap();
    let exp = experiment("paper-poses.toml");
    for shard in ["1/2", "2/2"] {
        json(&["sweep", &exp, "--out", out, "--shard", shard, "--json"]);
    }
    let merged = json(&["merge", out, "--json"]);
    assert_eq!(merged["manifest"]["shard"]["count"], 1);
    assert!(dir.join("table2.parquet").exists());
    std::fs::remove_dir_all(&dir).unwrap();

    let bad = temp_dir("sweep-bad");
    std::fs::create_dir_all(&bad).unwrap();
    let file = bad.join("bad.toml");
    std::fs::write(
        &file,
        "name = \"b\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"s\"\nregion = { type = \"box\", \
         min = [0, 0, 0], max = [1, 1, 1], resolution = 0 }\norientations = { type = \"fixed\", \
         rotation_vector = [0, 0, 0] }\n",
    )
    .unwrap();
    let target = bad.join("out");
    let target_str = target.to_str().unwrap().to_string();
    assert_refused(
        &["sweep", file.to_str().unwrap(), "--out", &target_str],
        "resolution = 0",
    );
    assert!(
        !target.exists(),
        "a refused experiment created its output directory"
    );
    assert_refused(
        &["sweep", &exp, "--out", &target_str, "--shard", "3/2"],
        "--shard",
    );
    assert_refused(
        &["sweep", &exp, "--out", &target_str, "--threads", "0"],
        "--threads",
    );
    assert!(!target.exists());
    assert_refused(&["merge", bad.to_str().unwrap()], "no shard manifests");
    std::fs::remove_dir_all(&bad).unwrap();
}

#[test]
fn a_closed_pipe_ends_the_output_quietly_and_a_full_device_is_an_error() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args(["paper"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the first byte, as `urkin paper | true` does.
    drop(child.stdout.take());
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");

    let full = std::fs::File::options()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .arg("robots")
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("writing to standard output"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_missing_argument_is_named_on_the_error_line() {
    assert_refused(
        &["fk"],
        "required arguments were not provided: --joints <Q1,..,Q6>",
    );
}

#[test]
fn outputs_never_replace_their_inputs() {
    let dir = temp_dir("over-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("path.toml");
    let model = dir.join("arm.toml");
    std::fs::write(&model, "preset = \"ur5e\"\n").unwrap();
    let clean = std::fs::read_to_string(experiment("plan-clean.toml")).unwrap();
    let text = clean.replacen("robot = \"ur5e\"", "robot = \"arm.toml\"", 1);
    assert_ne!(text, clean);
    std::fs::write(&path, &text).unwrap();
    for target in [&path, &model] {
        let target = target.to_str().unwrap();
        assert_refused(
            &[
                "plan",
                path.to_str().unwrap(),
                "--out",
                target,
                "--format",
                "csv",
            ],
            "would replace the input",
        );
    }
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    assert_eq!(
        std::fs::read_to_string(&model).unwrap(),
        "preset = \"ur5e\"\n"
    );

    // An experiment kept in the output directory as summary.md would be replaced by the summary.
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let sweep = "name = \"t\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"s\"\n\
                 region = { type = \"joint-random\", count = 10, seed = 1 }\n";
    let kept = out.join("summary.md");
    std::fs::write(&kept, sweep).unwrap();
    let (kept_arg, out_arg) = (kept.to_str().unwrap(), out.to_str().unwrap());
    assert_refused(&["sweep", kept_arg, "--out", out_arg], "would be replaced");
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), sweep);
    // The stored experiment.toml of an earlier run may be run again into its own directory.
    let stored = out.join("experiment.toml");
    std::fs::write(&stored, sweep).unwrap();
    let rerun = urkin(&[
        "sweep",
        stored.to_str().unwrap(),
        "--out",
        out_arg,
        "--json",
    ]);
    assert!(
        rerun.status.success(),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    assert_eq!(std::fs::read_to_string(&stored).unwrap(), sweep);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn limits_beyond_two_turns_are_refused_before_any_work() {
    let dir = temp_dir("wide-limits");
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("wide.toml");
    std::fs::write(
        &model,
        "preset = \"ur5e\"\n[limits]\nlower = [-1e300, -6, -6, -6, -6, -6]\n\
         upper = [1e300, 6, 6, 6, 6, 6]\n",
    )
    .unwrap();
    assert_refused(
        &[
            "ik",
            "--robot",
            model.to_str().unwrap(),
            "--pose",
            "0.4,-0.2,0.3,0,3.1416,0",
        ],
        "two turns",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_sweep_removes_its_unfinished_files_and_keeps_earlier_outputs() {
    use std::process::Stdio;
    let dir = temp_dir("interrupted");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let earlier = out.join("notes.txt");
    std::fs::write(&earlier, "kept").unwrap();
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        "name = \"long\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"r\"\n\
         region = { type = \"joint-random\", count = 5000000, seed = 3 }\n",
    )
    .unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let hidden = || {
        std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .count()
    };
    let started = std::time::Instant::now();
    while hidden() == 0 {
        assert!(started.elapsed().as_secs() < 60, "no part file was started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let signalled = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(signalled.success());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted; removed 1 unfinished file"),
        "{stderr}"
    );
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["notes.txt"]);
    assert_eq!(std::fs::read_to_string(&earlier).unwrap(), "kept");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// SIGKILL runs no handler, so the killed sweep's hidden part file stays; the next run into the
/// same directory removes it (its writer is gone) and leaves every other file alone.
#[test]
fn a_run_after_a_killed_one_removes_its_abandoned_files() {
    use std::process::Stdio;
    let dir = temp_dir("killed");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "kept").unwrap();
    let long = dir.join("long.toml");
    std::fs::write(
        &long,
        "name = \"long\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"r\"\n\
         region = { type = \"joint-random\", count = 5000000, seed = 3 }\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args([
            "sweep",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let hidden = || -> Vec<String> {
        std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    };
    let started = std::time::Instant::now();
    while hidden().is_empty() {
        assert!(started.elapsed().as_secs() < 60, "no part file was started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let abandoned = hidden();
    assert!(!abandoned.is_empty(), "SIGKILL left nothing to clean up");
    let pid = format!("-{}.", child.id());
    assert!(abandoned.iter().all(|n| n.contains(&pid)), "{abandoned:?}");

    let short = dir.join("short.toml");
    std::fs::write(
        &short,
        "name = \"short\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"r\"\n\
         region = { type = \"joint-random\", count = 100, seed = 3 }\n",
    )
    .unwrap();
    let rerun = urkin(&[
        "sweep",
        short.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        rerun.status.success(),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    assert_eq!(hidden(), Vec::<String>::new());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "kept"
    );
    assert!(out.join("r.parquet").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A Techman path plans and exports as a table in Techman's joint angles; URScript is refused
/// before planning (here on a path whose second move is out of reach, which planning would
/// report instead), in one line, and nothing is written.
#[test]
fn plan_on_a_techman_arm_exports_tables_and_refuses_urscript_first() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tm.toml");
    let start = "[0.3, 0.4, 1.6, -0.4, 1.55, 0.0]";
    let text = format!(
        "robot = \"tm5-900\"\nstart = {start}\n[[segments]]\ntype = \"lin\"\n\
         pose = [0.55, 0.073444, 0.252894, -1.854113, -2.51434, 0.036713]\n\
         max_linear_speed = 0.25\n[[segments]]\ntype = \"ptp\"\njoints = {start}\n"
    );
    std::fs::write(&path, &text).unwrap();
    let csv = dir.path().join("tm.csv");
    let out = urkin(&[
        "plan",
        path.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(&csv).unwrap();
    let first: Vec<f64> = table
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(&first[1..7], &[0.3, 0.4, 1.6, -0.4, 1.55, 0.0]);
    let far = text.replace("pose = [0.55,", "pose = [5.55,");
    std::fs::write(&path, far).unwrap();
    let script = dir.path().join("tm.script");
    assert_refused(
        &[
            "plan",
            path.to_str().unwrap(),
            "--out",
            script.to_str().unwrap(),
        ],
        "URScript runs on Universal Robots controllers, but model \"tm5-900\"",
    );
    assert!(!script.exists());
}

fn calibrated_yaml() -> String {
    experiment("models/ur5e-calibrated_kinematics.yaml")
}

#[test]
fn calibration_compares_a_calibrated_file_with_its_nominal_preset() {
    let v = json(&[
        "calibration",
        &calibrated_yaml(),
        "--samples",
        "300",
        "--json",
    ]);
    assert_eq!(v["against"], "ur5e");
    assert_eq!(v["calibration_hash"], "calib_5093416402618331042");
    assert_eq!(v["samples"], 300);
    let same = v["same_joints_position_m"]["median"].as_f64().unwrap();
    // A factory calibration's size: the nominal TCP about a millimetre off.
    assert!((2e-4..5e-3).contains(&same), "{same}");
    let miss = v["nominal_ik_miss_position_m"]["max"].as_f64().unwrap();
    assert!(miss > 2e-4, "{miss}");
    let exact = v["calibrated_ik_miss_position_m"]["max"].as_f64().unwrap();
    assert!(exact < 1e-12, "{exact}");
    let out = urkin(&[
        "calibration",
        &experiment("models/ur5e-calibrated.toml"),
        "--against",
        "ur5e",
        "--samples",
        "50",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("| joint | tilt (mrad) | shift (mm) |"),
        "{text}"
    );
    assert!(
        text.contains("nominal IK's joints sent to the calibrated arm"),
        "{text}"
    );
    assert_refused(&["calibration", "ur5e"], "is not a calibrated model");
    assert_refused(
        &["calibration", &calibrated_yaml(), "--against", "ur7"],
        "--against \"ur7\" is not a preset",
    );
    assert_refused(
        &["calibration", &calibrated_yaml(), "--samples", "0"],
        "at least one configuration",
    );
}

#[test]
fn robots_and_fk_name_the_geometry_and_the_calibration() {
    let v = json(&["robots", &calibrated_yaml(), "--json"]);
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), PRESET_COUNT + 1);
    assert!(
        robots[..PRESET_COUNT]
            .iter()
            .all(|r| r["geometry"] == "ur-type-dh")
    );
    assert_eq!(robots[PRESET_COUNT]["geometry"], "calibrated-chain");
    assert_eq!(
        robots[PRESET_COUNT]["calibration_hash"],
        "calib_5093416402618331042"
    );
    let q = "0.3,-1.2,1.4,-0.9,1.1,0.2";
    let calibrated = json(&["fk", "--robot", &calibrated_yaml(), "--joints", q, "--json"]);
    assert_eq!(calibrated["geometry"], "calibrated-chain");
    assert_eq!(calibrated["calibration_hash"], "calib_5093416402618331042");
    let nominal = json(&["fk", "--robot", "ur5e", "--joints", q, "--json"]);
    assert_eq!(nominal["geometry"], "ur-type-dh");
    assert!(nominal["calibration_hash"].is_null());
    let offset: f64 = numbers(&calibrated["position_m"])
        .iter()
        .zip(numbers(&nominal["position_m"]))
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((2e-4..5e-3).contains(&offset), "{offset}");
    // IK of the calibrated FK gives back q among its slots, exactly.
    let pose: Vec<String> = numbers(
        &calibrated["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().clone())
            .collect(),
    )
    .iter()
    .map(|x| format!("{x:e}"))
    .collect();
    let ik = json(&[
        "ik",
        "--robot",
        &calibrated_yaml(),
        "--matrix",
        &pose.join(","),
        "--prev",
        q,
        "--json",
    ]);
    assert_eq!(ik["geometry"], "calibrated-chain");
    let alg1 = numbers(&ik["alg1"]["q"]);
    let wanted: Vec<f64> = q.split(',').map(|x| x.parse().unwrap()).collect();
    assert!(
        alg1.iter().zip(&wanted).all(|(a, b)| (a - b).abs() < 1e-9),
        "{alg1:?}"
    );
    let alg2 = numbers(&ik["alg2"]["q"]);
    assert!(
        alg2.iter().zip(&wanted).all(|(a, b)| (a - b).abs() < 1e-9),
        "{alg2:?}"
    );
    let broken = tempfile::tempdir().unwrap();
    let path = broken.path().join("far_kinematics.yaml");
    let text = std::fs::read_to_string(calibrated_yaml())
        .unwrap()
        .replacen("roll: 0.000912", "roll: 0.3", 1);
    std::fs::write(&path, text).unwrap();
    assert_refused(
        &["fk", "--robot", path.to_str().unwrap(), "--joints", q],
        "forearm",
    );
}

/// A path planned on a calibrated arm: the exported joints keep that arm's TCP within the
/// reported deviation of the path, and the nominal arm's several times further off.
#[test]
fn a_path_planned_on_a_calibrated_arm_is_exact_for_that_arm() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(experiment("plan-clean.toml"))
        .unwrap()
        .replacen(
            "robot = \"ur5e\"",
            &format!("robot = {:?}", calibrated_yaml()),
            1,
        );
    let path = dir.path().join("p.toml");
    std::fs::write(&path, &text).unwrap();
    let csv = dir.path().join("t.csv");
    let report = json(&[
        "plan",
        path.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert!(report["max_path_deviation_m"].as_f64().unwrap() < 2e-4);
    let tool = nalgebra::Isometry3::translation(0.0, 0.0, 0.1);
    let calibrated = urkin_formats::load_model(std::path::Path::new(&calibrated_yaml()))
        .unwrap()
        .with_tool(tool)
        .unwrap();
    let nominal = urkin_kinematics::RobotModel::preset("ur5e")
        .unwrap()
        .with_tool(tool)
        .unwrap();
    // Near the first corner the path is two straight legs; the jerk limit's averaging cuts the
    // corner by at most the deviation the report states, measured on the calibrated arm.
    let start_line = text.lines().find(|l| l.starts_with("start = ")).unwrap();
    let start: [f64; 6] = serde_json::from_str(&start_line["start = ".len()..]).unwrap();
    let legs = [
        calibrated.forward(&start).unwrap().translation.vector,
        nalgebra::Vector3::new(-0.45, -0.133, 0.30),
        nalgebra::Vector3::new(-0.45, 0.05, 0.30),
    ];
    let off_path = |p: nalgebra::Vector3<f64>| {
        legs.windows(2)
            .map(|leg| {
                let along = leg[1] - leg[0];
                let u = ((p - leg[0]).dot(&along) / along.norm_squared()).clamp(0.0, 1.0);
                (p - leg[0] - u * along).norm()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (mut worst_calibrated, mut worst_nominal) = (0.0_f64, 0.0_f64);
    for line in std::fs::read_to_string(&csv).unwrap().lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let q: [f64; 6] = std::array::from_fn(|j| v[1 + j]);
        let exported = nalgebra::Vector3::new(v[19], v[20], v[21]);
        let tcp = calibrated.forward(&q).unwrap().translation.vector;
        assert!((tcp - exported).norm() < 1e-9, "{tcp} vs {exported}");
        if (tcp - legs[1]).norm() < 0.05 {
            worst_calibrated = worst_calibrated.max(off_path(tcp));
            let off = nominal.forward(&q).unwrap().translation.vector;
            worst_nominal = worst_nominal.max(off_path(off));
        }
    }
    let deviation = report["max_path_deviation_m"].as_f64().unwrap();
    assert!(
        worst_calibrated <= deviation + 1e-9,
        "{worst_calibrated} > {deviation}"
    );
    assert!(worst_nominal > worst_calibrated + 2e-4, "{worst_nominal}");
}

#[test]
fn an_experiment_may_name_a_calibrated_file_as_its_robot() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "name = \"cal\"\nrobot = {:?}\nprevious = \"ur-home\"\n[[sweep]]\nname = \"floor\"\n\
         region = {{ type = \"slice\", origin = [0.0, 0.0, 0.05], u_axis = [1.0, 0.0, 0.0], \
         v_axis = [0.0, 1.0, 0.0], u_range = [-1.0, 1.0], v_range = [-1.0, 1.0], resolution = 0.1 }}\n\
         orientations = {{ type = \"fixed\", rotation_vector = [0.0, 3.141592653589793, 0.0] }}\n",
        calibrated_yaml()
    );
    let path = dir.path().join("cal.toml");
    std::fs::write(&path, text).unwrap();
    let out_dir = dir.path().join("out");
    let out = urkin(&[
        "sweep",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = std::fs::read_to_string(out_dir.join("summary.md")).unwrap();
    assert!(summary.contains("ur5e-calibrated_kinematics"), "{summary}");
}
