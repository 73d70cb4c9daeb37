//! Sweep runs end to end: determinism across threads and shards, the schema read back, the
//! singular surfaces against an independent geometric derivation, and bad experiments.

use std::fs::File;
use std::path::Path;

use polars::prelude::*;
use urkin_analysis::merge_shards;
use urkin_analysis::{Experiment, Shard, SweepOptions, run_experiment, sweep_schema};
use urkin_formats::parse_experiment;
use urkin_kinematics::RobotModel;

const SMALL: &str = r#"
name = "small"
robot = "ur5e"
previous = "ur-home"

[[sweep]]
name = "slice"
region = { type = "slice", origin = [0.0, 0.0, 0.3], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = [-0.9, 0.9], v_range = [-0.9, 0.9], resolution = 0.1 }
orientations = { type = "random", count = 4, seed = 11 }

[[sweep]]
name = "joints"
region = { type = "joint-random", count = 1500, seed = 5 }
"#;

fn experiment(text: &str) -> Experiment {
    parse_experiment(text, |name| {
        RobotModel::preset(name).map_err(|e| e.to_string())
    })
    .expect("experiment parses")
}

fn options(threads: usize, shard: Shard) -> SweepOptions {
    SweepOptions {
        threads: Some(threads),
        shard,
        progress: false,
        // Small chunks: several row groups and a chunk boundary inside every shard.
        chunk_rows: 500,
        // One file per sweep (parts are tested with `parted`).
        part_row_groups: 1_000,
    }
}

/// Options that cut every sweep of [`SMALL`] into part files of two 500-row groups.
fn parted(threads: usize, shard: Shard) -> SweepOptions {
    SweepOptions {
        part_row_groups: 2,
        ..options(threads, shard)
    }
}

fn read_all(dir: &Path, files: &[std::path::PathBuf]) -> DataFrame {
    let mut frame = read(&dir.join(&files[0]));
    for f in &files[1..] {
        frame.vstack_mut(&read(&dir.join(f))).unwrap();
    }
    frame
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn large_sweeps_are_cut_into_parts_that_read_back_as_the_whole() {
    let exp = experiment(SMALL);
    let single = tempfile::tempdir().unwrap();
    let whole = run_experiment(&exp, SMALL, single.path(), &options(2, Shard::WHOLE)).unwrap();
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    let cut = run_experiment(&exp, SMALL, one.path(), &parted(1, Shard::WHOLE)).unwrap();
    run_experiment(&exp, SMALL, two.path(), &parted(2, Shard::WHOLE)).unwrap();
    // 1444 slice samples and 1500 joint samples in parts of 1000 rows.
    let slice = &cut.manifest.sweeps[0];
    assert_eq!(
        slice.files,
        ["slice.part-1-of-2.parquet", "slice.part-2-of-2.parquet"].map(std::path::PathBuf::from)
    );
    for (record, single_record) in cut.manifest.sweeps.iter().zip(&whole.manifest.sweeps) {
        assert_eq!(record.files.len(), 2, "{}", record.sweep);
        assert_eq!(record.part_rows, 1000);
        assert_eq!(read(&one.path().join(&record.files[0])).height(), 1000);
        let joined = read_all(one.path(), &record.files);
        let reference = read_all(single.path(), &single_record.files);
        assert!(
            joined.equals_missing(&reference),
            "{}: parts differ from the single file",
            record.sweep
        );
        assert_eq!(record.summary, single_record.summary);
        for f in &record.files {
            let a = std::fs::read(one.path().join(f)).unwrap();
            let b = std::fs::read(two.path().join(f)).unwrap();
            assert!(a == b, "{} differs between 1 and 2 threads", f.display());
        }
    }
    assert!(!names_in(one.path()).iter().any(|n| n == "slice.parquet"));
}

#[test]
fn parted_shards_merge_into_the_unsharded_parts() {
    // Parts of 400 rows: every shard (about 500 rows) is cut into two parts, and no shard
    // boundary falls on a part boundary of the whole. Parts of 481 rows (13 groups of 37): the
    // slice's shards (481, 481, 482 rows) have one, one and two parts.
    for (chunk_rows, part_row_groups) in [(200, 2), (37, 13)] {
        let small_parts = |threads, shard| SweepOptions {
            chunk_rows,
            part_row_groups,
            ..options(threads, shard)
        };
        let exp = experiment(SMALL);
        let whole = tempfile::tempdir().unwrap();
        let reference =
            run_experiment(&exp, SMALL, whole.path(), &small_parts(2, Shard::WHOLE)).unwrap();
        let shards = tempfile::tempdir().unwrap();
        let mut part_counts = Vec::new();
        for k in 1..=3 {
            let shard = Shard { index: k, count: 3 };
            let out = run_experiment(&exp, SMALL, shards.path(), &small_parts(1, shard)).unwrap();
            part_counts.push(out.manifest.sweeps[0].files.len());
        }
        let expected_counts = if chunk_rows == 200 {
            [2, 2, 2]
        } else {
            [1, 1, 2]
        };
        assert_eq!(part_counts, expected_counts);
        let merged = merge_shards(shards.path()).unwrap();
        for (a, b) in merged
            .manifest
            .sweeps
            .iter()
            .zip(&reference.manifest.sweeps)
        {
            assert_eq!(a.files, b.files);
            assert!(a.files.len() >= 3, "{}: {:?}", a.sweep, a.files);
            for f in &a.files {
                let x = std::fs::read(shards.path().join(f)).unwrap();
                let y = std::fs::read(whole.path().join(f)).unwrap();
                assert!(
                    x == y,
                    "merged {} differs from the unsharded part",
                    f.display()
                );
            }
        }
        let a: serde_json::Value =
            serde_json::from_slice(&std::fs::read(whole.path().join("run.json")).unwrap()).unwrap();
        let b: serde_json::Value =
            serde_json::from_slice(&std::fs::read(shards.path().join("run.json")).unwrap())
                .unwrap();
        assert_eq!(a, b, "merged manifest differs");
    }
}

#[test]
fn merge_refuses_shards_with_other_chunk_sizes() {
    let exp = experiment(SMALL);
    let shards = tempfile::tempdir().unwrap();
    for (k, chunk_rows) in [(1, 500), (2, 250)] {
        let options = SweepOptions {
            chunk_rows,
            ..options(1, Shard { index: k, count: 2 })
        };
        run_experiment(&exp, SMALL, shards.path(), &options).unwrap();
    }
    let error = merge_shards(shards.path()).unwrap_err().to_string();
    assert!(
        error.contains("run.shard-2-of-2.json") && error.contains("differ"),
        "{error}"
    );
    assert!(!shards.path().join("slice.parquet").exists());
}

#[test]
fn a_rerun_of_another_size_leaves_no_stale_parts() {
    let exp = experiment(SMALL);
    let dir = tempfile::tempdir().unwrap();
    run_experiment(&exp, SMALL, dir.path(), &parted(2, Shard::WHOLE)).unwrap();
    assert!(
        names_in(dir.path())
            .iter()
            .any(|n| n == "joints.part-2-of-2.parquet")
    );
    run_experiment(&exp, SMALL, dir.path(), &options(2, Shard::WHOLE)).unwrap();
    let names = names_in(dir.path());
    assert!(!names.iter().any(|n| n.contains(".part-")), "{names:?}");
    assert!(names.iter().any(|n| n == "joints.parquet"));
    run_experiment(&exp, SMALL, dir.path(), &parted(2, Shard::WHOLE)).unwrap();
    let names = names_in(dir.path());
    assert!(!names.iter().any(|n| n == "joints.parquet"), "{names:?}");
}

#[test]
fn a_rerun_without_path_statistics_removes_the_earlier_paths_file() {
    let with_paths = format!(
        "{SMALL}\n[paths]\ncount = 2\nseed = 3\nlength_m = [0.1, 0.2]\nrotation_rad = [0.0, 0.5]\n\
         strategies = [\"alg1\"]\n"
    );
    let dir = tempfile::tempdir().unwrap();
    run_experiment(
        &experiment(&with_paths),
        &with_paths,
        dir.path(),
        &options(2, Shard::WHOLE),
    )
    .unwrap();
    assert!(dir.path().join("paths.parquet").exists());
    // A shard other than the first does not decide for the path statistics.
    let second = Shard { index: 2, count: 2 };
    run_experiment(&experiment(SMALL), SMALL, dir.path(), &options(1, second)).unwrap();
    assert!(dir.path().join("paths.parquet").exists());
    run_experiment(
        &experiment(SMALL),
        SMALL,
        dir.path(),
        &options(2, Shard::WHOLE),
    )
    .unwrap();
    let names = names_in(dir.path());
    assert!(!names.iter().any(|n| n == "paths.parquet"), "{names:?}");
}

fn read(path: &Path) -> DataFrame {
    ParquetReader::new(File::open(path).expect("open parquet"))
        .finish()
        .expect("read parquet")
}

#[test]
fn output_is_byte_identical_for_one_and_two_threads() {
    let exp = experiment(SMALL);
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    run_experiment(&exp, SMALL, one.path(), &options(1, Shard::WHOLE)).unwrap();
    run_experiment(&exp, SMALL, two.path(), &options(2, Shard::WHOLE)).unwrap();
    for name in ["slice.parquet", "joints.parquet", "summary.md", "run.json"] {
        let a = std::fs::read(one.path().join(name)).unwrap();
        let b = std::fs::read(two.path().join(name)).unwrap();
        assert!(!a.is_empty(), "{name} is empty");
        assert!(a == b, "{name} differs between 1 and 2 threads");
    }
}

#[test]
fn shards_merge_into_the_unsharded_files() {
    let exp = experiment(SMALL);
    let whole = tempfile::tempdir().unwrap();
    run_experiment(&exp, SMALL, whole.path(), &options(2, Shard::WHOLE)).unwrap();
    let parts = tempfile::tempdir().unwrap();
    for k in 1..=3 {
        let shard = Shard { index: k, count: 3 };
        run_experiment(&exp, SMALL, parts.path(), &options(1, shard)).unwrap();
    }
    // The shards alone hold every sample exactly once.
    let mut rows = 0;
    for k in 1..=3 {
        rows += read(&parts.path().join(format!("slice.shard-{k}-of-3.parquet"))).height();
    }
    assert_eq!(rows, read(&whole.path().join("slice.parquet")).height());
    let merged = merge_shards(parts.path()).unwrap();
    assert_eq!(merged.manifest.shard, Shard::WHOLE);
    for name in ["slice.parquet", "joints.parquet", "summary.md"] {
        let a = std::fs::read(whole.path().join(name)).unwrap();
        let b = std::fs::read(parts.path().join(name)).unwrap();
        assert!(a == b, "merged {name} differs from the unsharded one");
    }
    let a: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.path().join("run.json")).unwrap()).unwrap();
    let b: serde_json::Value =
        serde_json::from_slice(&std::fs::read(parts.path().join("run.json")).unwrap()).unwrap();
    assert_eq!(a, b, "merged manifest differs");
}

#[test]
fn merge_refuses_incomplete_shards() {
    let exp = experiment(SMALL);
    let parts = tempfile::tempdir().unwrap();
    for k in [1, 3] {
        let shard = Shard { index: k, count: 3 };
        run_experiment(&exp, SMALL, parts.path(), &options(2, shard)).unwrap();
    }
    let error = merge_shards(parts.path()).unwrap_err().to_string();
    assert!(error.contains("missing: 2"), "{error}");
    assert!(!parts.path().join("slice.parquet").exists());
}

#[test]
fn files_read_back_with_the_declared_schema() {
    let exp = experiment(SMALL);
    let dir = tempfile::tempdir().unwrap();
    let out = run_experiment(&exp, SMALL, dir.path(), &options(2, Shard::WHOLE)).unwrap();
    let expected = sweep_schema();
    for record in &out.manifest.sweeps {
        assert_eq!(record.files.len(), 1);
        let frame = read(&dir.path().join(&record.files[0]));
        assert_eq!(frame.height() as u64, record.total_samples);
        assert_eq!(frame.schema().as_ref(), &expected, "{}", record.sweep);
        // Sample numbers are 0..n in order.
        let samples: Vec<u64> = frame
            .column("sample")
            .unwrap()
            .u64()
            .unwrap()
            .iter()
            .map(|s| s.unwrap())
            .collect();
        assert!(samples.iter().enumerate().all(|(i, s)| *s == i as u64));
        // The summary counts what the file holds.
        let reachable = frame.column("reachable").unwrap().bool().unwrap().sum();
        assert_eq!(u64::from(reachable.unwrap_or(0)), record.summary.reachable);
    }
    assert_eq!(out.manifest.sweeps[0].total_samples, 19 * 19 * 4);
}

fn f64s(frame: &DataFrame, name: &str) -> Vec<Option<f64>> {
    frame.column(name).unwrap().f64().unwrap().iter().collect()
}

fn strs(frame: &DataFrame, name: &str) -> Vec<String> {
    frame
        .column(name)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|s| s.unwrap_or("").to_string())
        .collect()
}

/// The shoulder and wrist surfaces from the geometry alone: the wrist centre `c = p - d6 z6`
/// lies at `d4` from the arm plane along axis 2's direction `z1 = (s1, -c1, 0)`, so q1 is real
/// only where `r^2 = c_x^2 + c_y^2 >= d4^2`, the shoulder term is `+-sqrt(r^2 - d4^2)` and
/// `|s5| = sqrt(1 - (z6 . z1)^2)` for each of the two roots of `z1 . c = d4`.
#[test]
fn singular_surfaces_match_the_geometry() {
    let text = r#"
name = "surfaces"
robot = "ur10e"
[[sweep]]
name = "horizontal"
region = { type = "slice", origin = [0.0, 0.0, 0.2], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = [-1.0, 1.0], v_range = [-1.0, 1.0], resolution = 0.02 }
orientations = { type = "list", rotation_vectors = [[0.0, 1.5707963267948966, 0.0], [0.3, 2.8, -0.4], [1.0, 0.2, 0.1]] }
"#;
    let exp = experiment(text);
    let dh = *exp.model.dh();
    let length = dh.characteristic_length();
    let dir = tempfile::tempdir().unwrap();
    run_experiment(&exp, text, dir.path(), &options(2, Shard::WHOLE)).unwrap();
    let frame = read(&dir.path().join("horizontal.parquet"));
    let [x, y, z, qw, qx, qy, qz] =
        ["x", "y", "z", "qw", "qx", "qy", "qz"].map(|n| f64s(&frame, n));
    let reachable: Vec<bool> = frame
        .column("reachable")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|b| b.unwrap())
        .collect();
    let wrist: Vec<Vec<Option<f64>>> = (0..8)
        .map(|s| f64s(&frame, &format!("margin_wrist_{s}")))
        .collect();
    let shoulder: Vec<Vec<Option<f64>>> = (0..8)
        .map(|s| f64s(&frame, &format!("margin_shoulder_{s}")))
        .collect();
    let status: Vec<Vec<String>> = (0..8)
        .map(|s| strs(&frame, &format!("status_{s}")))
        .collect();
    let (mut checked_valid, mut unreachable, mut near_wrist) = (0, 0, 0);
    for i in 0..frame.height() {
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            qw[i].unwrap(),
            qx[i].unwrap(),
            qy[i].unwrap(),
            qz[i].unwrap(),
        ));
        let z6 = q * nalgebra::Vector3::z();
        let p = nalgebra::Vector3::new(x[i].unwrap(), y[i].unwrap(), z[i].unwrap());
        let c = p - dh.d6 * z6;
        let r2 = c.x * c.x + c.y * c.y;
        let slack = r2 - dh.d4 * dh.d4;
        if slack.abs() > 1e-9 {
            assert_eq!(reachable[i], slack > 0.0, "row {i}: r^2 - d4^2 = {slack}");
        }
        if !reachable[i] {
            unreachable += 1;
            assert!((0..8).all(|s| status[s][i] == "unreachable"));
            continue;
        }
        let h = slack.max(0.0).sqrt();
        // The two unit vectors z1 in the horizontal plane with z1 . c = d4.
        let roots = [1.0, -1.0].map(|sign| {
            let z1x = (dh.d4 * c.x - sign * h * c.y) / r2;
            let z1y = (dh.d4 * c.y + sign * h * c.x) / r2;
            let dot = z6.x * z1x + z6.y * z1y;
            (1.0 - dot * dot).max(0.0).sqrt()
        });
        for s in 0..8 {
            if status[s][i] != "valid" {
                continue;
            }
            checked_valid += 1;
            let m_shoulder = shoulder[s][i].unwrap() * length;
            assert!(
                (m_shoulder - h).abs() < 1e-9,
                "row {i} slot {s}: shoulder term {m_shoulder} vs sqrt(r^2 - d4^2) = {h}"
            );
            let m_wrist = wrist[s][i].unwrap();
            assert!(
                roots.iter().any(|w| (w - m_wrist).abs() < 1e-9),
                "row {i} slot {s}: |s5| = {m_wrist}, geometry gives {roots:?}"
            );
            // Slots 0..4 share one q1 root and 4..8 the other: their |s5| are equal.
            let partner = s ^ 2;
            if let Some(w) = wrist[partner][i] {
                assert!(
                    (w - m_wrist).abs() < 1e-12,
                    "row {i}: q5 branches differ in |s5|"
                );
            }
        }
        let wrist_singular_here = (0..8).any(|s| status[s][i] == "wrist-singular");
        if roots.iter().all(|w| *w > 1e-6) {
            assert!(
                !wrist_singular_here,
                "row {i}: wrist-singular with |s5| {roots:?}"
            );
        }
        if roots.iter().any(|w| *w < 0.05) {
            near_wrist += 1;
        }
    }
    // The slice really crosses both surfaces.
    assert!(unreachable > 0 && checked_valid > 10_000 && near_wrist > 10);
}

#[test]
fn wrist_singular_samples_have_small_sin_q5() {
    let mut list = Vec::new();
    for (i, s5) in [0.0, 1e-12, 1e-9, 3e-8, 1e-6, 1e-3, 0.3, 1.2]
        .iter()
        .enumerate()
    {
        let q1 = 0.4 + 0.3 * i as f64;
        list.push(format!("[{q1}, -1.1, 1.3, -0.7, {s5}, 0.4]"));
        list.push(format!("[{q1}, -1.1, -1.3, 2.1, {}, -0.9]", -s5));
    }
    let text = format!(
        "name = \"wrist\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"q5\"\nregion = {{ type = \
         \"joints\", list = [{}] }}\n",
        list.join(", ")
    );
    let exp = experiment(&text);
    let dir = tempfile::tempdir().unwrap();
    run_experiment(&exp, &text, dir.path(), &options(1, Shard::WHOLE)).unwrap();
    let frame = read(&dir.path().join("q5.parquet"));
    let status: Vec<Vec<String>> = (0..8)
        .map(|s| strs(&frame, &format!("status_{s}")))
        .collect();
    let sources: [f64; 8] = [0.0, 1e-12, 1e-9, 3e-8, 1e-6, 1e-3, 0.3, 1.2];
    let threshold = urkin_kinematics::SolverSettings::DEFAULT
        .thresholds
        .wrist_sin;
    for i in 0..frame.height() {
        let s5 = sources[i / 2].sin().abs();
        let singular = (0..8).filter(|&s| status[s][i] == "wrist-singular").count();
        if s5 <= threshold / 2.0 {
            assert!(
                singular >= 2,
                "row {i}: |s5| = {s5:e} but {singular} wrist-singular slots"
            );
        }
        if s5 > 2.0 * threshold {
            assert_eq!(
                singular, 0,
                "row {i}: |s5| = {s5:e} reported wrist-singular"
            );
        }
    }
}

#[test]
fn bad_experiments_give_clear_errors() {
    let cases = [
        (
            "name = \"x\"\nrobot = \"ur99\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "ur99",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"box\", min = [0, 0, 0], max = [1, 1, 1], resolution = -0.1 }\norientations = { type = \"fixed\", rotation_vector = [0, 0, 0] }\n",
            "resolution",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"slice\", origin = [0, 0, 0], u_axis = [1, 0, 0], v_axis = [1, 1, 0], u_range = [0, 1], v_range = [0, 1], resolution = 0.1 }\norientations = { type = \"fixed\", rotation_vector = [0, 0, 0] }\n",
            "orthogonal",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"box\", min = [0, 0, 0], max = [1, 1, 1], resolution = 0.1 }\n",
            "orientations",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\nprevious = [0, 0, 0]\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "previous",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1, colour = 2 }\n",
            "colour",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"box\", min = [0, 0, 0], max = [100, 100, 100], resolution = 0.0001 }\norientations = { type = \"fixed\", rotation_vector = [0, 0, 0] }\n",
            "points",
        ),
        (
            "name = \"../x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "name",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a.part-1-of-2\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "must not contain \".part-\"",
        ),
        (
            "name = \"x.shard-1-of-2\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "\".shard-\"",
        ),
        ("name = \"x\"\nrobot = \"ur5e\"\n", "neither"),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1, lower = [-1e308, 0, 0, 0, 0, 0], upper = [1e308, 1, 1, 1, 1, 1] }\n",
            "joint 1 bound -1e308 rad is beyond",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\n[[sweep]]\nname = \"a\"\nregion = { type = \"box\", min = [0, 0, 0], max = [1, 1, 1], resolution = 0.5 }\norientations = { type = \"fixed\", rotation_vector = [1e300, 0, 0] }\n",
            "rotation vector [1e300, 0e0, 0e0] rad is longer than 1000 rad",
        ),
        (
            "name = \"x\"\nrobot = \"ur5e\"\nprevious = [0, 0, 0, 0, 0, 20]\n[[sweep]]\nname = \"a\"\nregion = { type = \"joint-random\", count = 3, seed = 1 }\n",
            "previous[5] = 2e1 rad is beyond",
        ),
    ];
    for (text, needle) in cases {
        let error = parse_experiment(text, |name| {
            RobotModel::preset(name).map_err(|e| e.to_string())
        })
        .expect_err(needle)
        .to_string();
        assert!(error.contains(needle), "expected {needle:?} in: {error}");
    }
}

#[test]
fn shard_ranges_cover_every_sample_once() {
    for total in [0u64, 1, 7, 1000, 1 << 40] {
        for count in [1u32, 2, 3, 7, 64] {
            let mut next = 0;
            for index in 1..=count {
                let (a, b) = Shard { index, count }.range(total);
                assert_eq!(a, next);
                assert!(b >= a);
                next = b;
            }
            assert_eq!(next, total);
        }
    }
    for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
}

/// Every file of `dir` with its bytes, sorted by name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names_in(dir)
        .into_iter()
        .filter(|n| dir.join(n).is_file())
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect()
}

#[test]
fn a_run_that_fails_in_a_later_sweep_leaves_the_earlier_run_as_it_was() {
    let exp = experiment(SMALL);
    let dir = tempfile::tempdir().unwrap();
    run_experiment(&exp, SMALL, dir.path(), &options(2, Shard::WHOLE)).unwrap();
    // The second sweep cannot be written: a directory has taken its file's name.
    std::fs::remove_file(dir.path().join("joints.parquet")).unwrap();
    std::fs::create_dir(dir.path().join("joints.parquet")).unwrap();
    let before = contents(dir.path());
    let other = SMALL.replace("count = 4, seed = 11", "count = 2, seed = 12");
    let error = run_experiment(
        &experiment(&other),
        &other,
        dir.path(),
        &options(2, Shard::WHOLE),
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("joints.parquet"), "{error}");
    assert!(error.contains("not a regular file"), "{error}");
    // slice.parquet (already computed and staged when the second sweep failed), run.json and
    // summary.md are the first run's; no temporary file is left.
    assert_eq!(contents(dir.path()), before);
    assert_eq!(
        names_in(dir.path()),
        [
            "experiment.toml",
            "joints.parquet",
            "run.json",
            "slice.parquet",
            "summary.md"
        ]
    );
}

#[test]
fn a_merge_with_a_replaced_shard_file_fails_and_keeps_the_merged_files() {
    let exp = experiment(SMALL);
    let parts = tempfile::tempdir().unwrap();
    for k in 1..=3 {
        let shard = Shard { index: k, count: 3 };
        run_experiment(&exp, SMALL, parts.path(), &options(1, shard)).unwrap();
    }
    merge_shards(parts.path()).unwrap();
    let merged = contents(parts.path());
    // Shard 3 of the joint sweep replaced by shard 2's file: 500 rows each, other samples.
    let shard = |k: u32| parts.path().join(format!("joints.shard-{k}-of-3.parquet"));
    assert_eq!(read(&shard(2)).height(), read(&shard(3)).height());
    std::fs::copy(shard(2), shard(3)).unwrap();
    let error = merge_shards(parts.path()).unwrap_err().to_string();
    assert!(
        error.contains("sweep joints") && error.contains("holds sample 500, not 1000"),
        "{error}"
    );
    let after: Vec<_> = contents(parts.path())
        .into_iter()
        .filter(|(n, _)| n != "joints.shard-3-of-3.parquet")
        .collect();
    let before: Vec<_> = merged
        .into_iter()
        .filter(|(n, _)| n != "joints.shard-3-of-3.parquet")
        .collect();
    assert!(after == before, "a merged file changed");
}

#[test]
fn merge_refuses_shards_that_record_other_sweeps() {
    let exp = experiment(SMALL);
    let parts = tempfile::tempdir().unwrap();
    for k in 1..=2 {
        let shard = Shard { index: k, count: 2 };
        run_experiment(&exp, SMALL, parts.path(), &options(1, shard)).unwrap();
    }
    let manifest = parts.path().join("run.shard-1-of-2.json");
    let mut run: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&manifest).unwrap()).unwrap();
    run["sweeps"] = serde_json::json!([]);
    std::fs::write(&manifest, serde_json::to_vec(&run).unwrap()).unwrap();
    let error = merge_shards(parts.path()).unwrap_err().to_string();
    assert!(
        error.contains("shard 2 records the sweeps [slice, joints], shard 1 the sweeps []"),
        "{error}"
    );
    assert!(!parts.path().join("run.json").exists());
    assert!(!parts.path().join("slice.parquet").exists());
}

#[test]
fn merge_reads_only_files_inside_the_run_directory() {
    let exp = experiment(SMALL);
    let parts = tempfile::tempdir().unwrap();
    for k in 1..=2 {
        let shard = Shard { index: k, count: 2 };
        run_experiment(&exp, SMALL, parts.path(), &options(1, shard)).unwrap();
    }
    let manifest = parts.path().join("run.shard-2-of-2.json");
    let original = std::fs::read(&manifest).unwrap();
    for outside in ["../slice.shard-2-of-2.parquet", "/etc/passwd"] {
        let mut run: serde_json::Value = serde_json::from_slice(&original).unwrap();
        run["sweeps"][0]["files"] = serde_json::json!([outside]);
        std::fs::write(&manifest, serde_json::to_vec(&run).unwrap()).unwrap();
        let error = merge_shards(parts.path()).unwrap_err().to_string();
        assert!(
            error.contains(&format!("lists {outside}, which is not a file name")),
            "{error}"
        );
    }
    assert!(!parts.path().join("run.json").exists());
}

#[test]
fn an_output_directory_that_is_a_file_is_refused() {
    let exp = experiment(SMALL);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("out");
    std::fs::write(&file, "kept").unwrap();
    let error = run_experiment(&exp, SMALL, &file, &options(1, Shard::WHOLE))
        .unwrap_err()
        .to_string();
    assert!(error.contains("is a file, not a directory"), "{error}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
}
