//! Replays the fuzz corpus (`fuzz/corpus/TARGET/*`) through the fuzz targets' own bodies, so an
//! input that once broke a parser or an entry point fails the normal suite if it breaks again.
//! How to fuzz: docs/testing.md.

#[path = "../../../fuzz/targets.rs"]
mod targets;

use std::path::Path;

fn replay(target: &str, body: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut inputs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    inputs.sort();
    assert!(!inputs.is_empty(), "{}: no corpus", dir.display());
    for input in &inputs {
        let data = std::fs::read(input).unwrap();
        let outcome = std::panic::catch_unwind(|| body(&data));
        assert!(outcome.is_ok(), "{} fails on {}", target, input.display());
    }
}

#[test]
fn model_toml_corpus() {
    replay("model_toml", targets::model_toml);
}

#[test]
fn model_yaml_corpus() {
    replay("model_yaml", targets::model_yaml);
}

#[test]
fn path_file_corpus() {
    replay("path_file", targets::path_file);
}

#[test]
fn experiment_corpus() {
    replay("experiment", targets::experiment);
}

#[test]
fn report_set_corpus() {
    replay("report_set", targets::report_set);
}

#[test]
fn manifest_corpus() {
    replay("manifest", targets::manifest);
}

#[test]
fn ik_corpus() {
    replay("ik", targets::ik);
}

#[test]
fn calibrated_ik_corpus() {
    replay("calibrated_ik", targets::calibrated_ik);
}

#[test]
fn plan_corpus() {
    replay("plan", targets::plan);
}
