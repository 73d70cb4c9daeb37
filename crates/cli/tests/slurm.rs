//! `experiments/slurm-sweep.sh` run the way a Slurm job array runs it: one process per array
//! index with the variables Slurm sets, then `urkin merge`. The merged sweep must be the
//! unsharded one byte for byte, so the script cannot drift from the CLI.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EXPERIMENT: &str = r#"
name = "slurm-check"
robot = "ur5e"
previous = "ur-home"

[[sweep]]
name = "joints"
region = { type = "joint-random", count = 3000, seed = 9 }
"#;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("urkin-slurm-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One array task: the script with the variables Slurm sets for `--array` index `id` of an
/// array of `count` tasks, and `extra` on top.
fn task(experiment: &Path, out: &Path, id: u32, count: u32, extra: &[(&str, &str)]) -> Output {
    let mut command = Command::new("bash");
    command
        .arg(repo().join("experiments/slurm-sweep.sh"))
        .env("URKIN", env!("CARGO_BIN_EXE_urkin"))
        .env("EXPERIMENT", experiment)
        .env("OUT", out)
        .env("SLURM_ARRAY_TASK_ID", id.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", count.to_string())
        .env("SLURM_CPUS_PER_TASK", "1")
        .env_remove("SHARDS");
    for (k, v) in extra {
        command.env(k, v);
    }
    command.output().expect("bash runs")
}

fn succeeded(out: &Output) -> bool {
    if !out.status.success() {
        eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    }
    out.status.success()
}

fn merge(dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .arg("merge")
        .arg(dir)
        .output()
        .unwrap();
    assert!(succeeded(&out));
}

/// The unsharded sweep's file, computed directly.
fn unsharded(experiment: &Path, tag: &str) -> Vec<u8> {
    let dir = temp_dir(tag);
    let out = Command::new(env!("CARGO_BIN_EXE_urkin"))
        .args(["sweep", experiment.to_str().unwrap(), "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(succeeded(&out));
    let bytes = std::fs::read(dir.join("joints.parquet")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

fn hidden_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

#[test]
fn every_array_task_then_merge_gives_the_unsharded_sweep() {
    let dir = temp_dir("array");
    let experiment = dir.join("experiment.toml");
    std::fs::write(&experiment, EXPERIMENT).unwrap();
    let out = dir.join("results");
    for id in 1..=3 {
        assert!(succeeded(&task(&experiment, &out, id, 3, &[])), "task {id}");
        let report = std::fs::read(out.join(format!("shard-{id}.json"))).unwrap();
        let report: serde_json::Value = serde_json::from_slice(&report).unwrap();
        assert_eq!(report["manifest"]["shard"]["index"], id);
        assert_eq!(report["manifest"]["shard"]["count"], 3);
    }
    assert!(hidden_files(&out).is_empty(), "{:?}", hidden_files(&out));
    merge(&out);
    let merged = std::fs::read(out.join("joints.parquet")).unwrap();
    assert!(merged == unsharded(&experiment, "array-whole"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_task_leaves_no_report_and_reruns_alone_with_shards_set() {
    let dir = temp_dir("rerun");
    let experiment = dir.join("experiment.toml");
    std::fs::write(&experiment, EXPERIMENT).unwrap();
    let out = dir.join("results");
    for id in [1, 3] {
        assert!(succeeded(&task(&experiment, &out, id, 3, &[])), "task {id}");
    }
    // Task 2 fails (its experiment file is missing): no report, no hidden temporary file.
    let failed = task(&dir.join("missing.toml"), &out, 2, 3, &[]);
    assert!(!failed.status.success());
    assert!(!out.join("shard-2.json").exists());
    assert!(hidden_files(&out).is_empty(), "{:?}", hidden_files(&out));

    // `sbatch --array=2` alone: Slurm says the array has one task. Without SHARDS the script
    // would ask for shard 2 of 1, which the CLI refuses, leaving no report either.
    let wrong = task(&experiment, &out, 2, 1, &[]);
    assert!(!wrong.status.success());
    assert!(!out.join("shard-2.json").exists());
    // With the first run's count it computes the missing shard.
    assert!(succeeded(&task(
        &experiment,
        &out,
        2,
        1,
        &[("SHARDS", "3")]
    )));
    assert!(out.join("shard-2.json").exists());
    merge(&out);
    let merged = std::fs::read(out.join("joints.parquet")).unwrap();
    assert!(merged == unsharded(&experiment, "rerun-whole"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_script_outside_a_job_array_says_so() {
    let dir = temp_dir("no-array");
    let out = Command::new("bash")
        .arg(repo().join("experiments/slurm-sweep.sh"))
        .env("URKIN", env!("CARGO_BIN_EXE_urkin"))
        .env("OUT", dir.join("results"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SHARDS")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("run as a job array"), "{stderr}");
    assert!(!dir.join("results").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
