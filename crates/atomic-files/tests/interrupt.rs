//! `remove_staged` in a process of its own: it keeps the registry locked once it has run.

use std::io::Write;

use urkin_atomic_files::{StagedPath, remove_staged, stage_with};

#[test]
fn remove_staged_removes_every_listed_file_and_directory_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.parquet");
    let kept = dir.path().join("earlier.csv");
    std::fs::write(&kept, b"earlier\n").unwrap();
    let staged = stage_with(
        &target,
        |p, e| format!("{}: {e}", p.display()),
        |file| file.write_all(b"partial").map_err(|e| e.to_string()),
    )
    .unwrap();
    let staging_dir = dir.path().join(".report.staging");
    std::fs::create_dir(&staging_dir).unwrap();
    std::fs::write(staging_dir.join("index.html"), b"<html>").unwrap();
    let listed = StagedPath::register(&staging_dir);
    let finished = StagedPath::register(dir.path().join("finished"));
    drop(finished);

    assert_eq!(remove_staged(), 2);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["earlier.csv"]);
    assert_eq!(std::fs::read(&kept).unwrap(), b"earlier\n");
    // The registry stays locked: the guards would wait for it forever on drop, as a thread of an
    // interrupted process does until it ends.
    std::mem::forget(staged);
    std::mem::forget(listed);
}
