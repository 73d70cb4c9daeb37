//! Staging and committing files: what is on disk at each step, and after each kind of failure.

use std::io::Write;
use std::path::Path;

use urkin_atomic_files::{stage_with, write_atomic_with};

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn message(p: &Path, e: std::io::Error) -> String {
    format!("{}: {e}", p.display())
}

#[test]
fn a_staged_file_is_hidden_until_committed_and_gone_if_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.csv");
    std::fs::write(&target, b"old\n").unwrap();

    let staged = stage_with(&target, message, |file| {
        file.write_all(b"new\n").map_err(|e| e.to_string())
    })
    .unwrap();
    let names = entries(dir.path());
    assert_eq!(names.len(), 2, "{names:?}");
    let hidden = names.iter().find(|n| *n != "out.csv").unwrap();
    assert!(
        hidden.starts_with(".out.csv.") && hidden.ends_with(".tmp"),
        "{hidden}"
    );
    assert_eq!(std::fs::read(&target).unwrap(), b"old\n");
    drop(staged);
    assert_eq!(entries(dir.path()), ["out.csv"]);
    assert_eq!(std::fs::read(&target).unwrap(), b"old\n");

    stage_with(&target, message, |file| {
        file.write_all(b"new\n").map_err(|e| e.to_string())
    })
    .unwrap()
    .commit(message)
    .unwrap();
    assert_eq!(entries(dir.path()), ["out.csv"]);
    assert_eq!(std::fs::read(&target).unwrap(), b"new\n");
}

#[test]
fn a_failed_write_keeps_the_old_file_and_leaves_no_temporary_one() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.csv");
    std::fs::write(&target, b"old\n").unwrap();
    let err = write_atomic_with(&target, message, |file| {
        file.write_all(b"half").unwrap();
        Err("encoder failed".to_owned())
    })
    .unwrap_err();
    assert_eq!(err, "encoder failed");
    assert_eq!(entries(dir.path()), ["out.csv"]);
    assert_eq!(std::fs::read(&target).unwrap(), b"old\n");
}

#[test]
fn failed_rename_removes_the_temporary_file() {
    // The file is written and synced, but by the time it is renamed a directory has taken its
    // name (a directory as the target from the start is refused before writing, below).
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.csv");
    let staged = stage_with(&target, message, |file| {
        file.write_all(b"t,q1\n").map_err(|e| e.to_string())?;
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep"), b"x").unwrap();
        Ok(())
    })
    .unwrap();
    assert_eq!(
        entries(dir.path()).len(),
        2,
        "the temporary file and the directory"
    );
    let err = staged.commit(message).unwrap_err();
    assert!(err.contains("out.csv"), "{err}");
    assert_eq!(entries(dir.path()), ["out.csv"]);
    assert_eq!(entries(&target), ["keep"]);
}

#[test]
fn a_directory_or_a_missing_parent_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let refuse = |target: &Path| {
        write_atomic_with(target, message, |_| -> Result<(), String> {
            panic!("nothing may be written for {}", target.display())
        })
        .unwrap_err()
    };
    assert!(refuse(&sub).contains("a directory, not a regular file"));
    assert!(refuse(&dir.path().join("no/such/out.csv")).contains("out.csv"));
    assert_eq!(entries(dir.path()), ["sub"]);
}
