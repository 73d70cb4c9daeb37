//! The Python package's tests, run by `cargo test`: so that the README's one test command runs
//! the Rust and the Python tests alike.
//!
//! In a virtual environment under the target directory (made once, remade when
//! `tests/requirements.txt` changes) it installs the pinned maturin, pytest and NumPy, then the
//! package itself with `pip install` of this crate's folder, as a user would, and runs pytest on
//! `tests/python`. Whatever is missing (Python, the network for the first install, a build
//! failure) fails this test with what went wrong; nothing is skipped.
//!
//! The interpreter is `python3` on the PATH, or `URKIN_PYTHON`; it must be CPython 3.11 or newer
//! for the pinned NumPy (the package itself supports 3.9 and newer).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(what: &str, command: &mut Command) -> Output {
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start {command:?}: {e}"));
    if !output.status.success() {
        panic!(
            "{what} failed ({}):\n{command:?}\n--- stdout\n{}\n--- stderr\n{}",
            output.status,
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    output
}

/// The venv's `bin` directory first on the PATH, so that pip's build finds the venv's maturin.
fn path_with(bin: &Path) -> std::ffi::OsString {
    let mut paths = vec![bin.to_owned()];
    if let Some(path) = std::env::var_os("PATH") {
        paths.extend(std::env::split_paths(&path));
    }
    std::env::join_paths(paths).expect("PATH entries without separators")
}

/// The venv with the pinned tools: reused while its record of the requirements matches the file.
fn environment(root: &Path) -> PathBuf {
    let venv = root.join("venv");
    let requirements = crate_dir().join("tests/requirements.txt");
    let wanted = std::fs::read_to_string(&requirements).expect("tests/requirements.txt");
    let record = venv.join("urkin-requirements.txt");
    if std::fs::read_to_string(&record).ok().as_deref() == Some(wanted.as_str()) {
        return venv;
    }
    let python = std::env::var("URKIN_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let version = run(
        "checking the Python version",
        Command::new(&python).args([
            "-c",
            "import sys; assert sys.version_info >= (3, 11), sys.version; print(sys.version)",
        ]),
    );
    eprintln!("Python {}", String::from_utf8_lossy(&version.stdout).trim());
    if venv.exists() {
        std::fs::remove_dir_all(&venv).expect("old venv removed");
    }
    run(
        "creating the virtual environment",
        Command::new(&python).args(["-m", "venv"]).arg(&venv),
    );
    run(
        "installing maturin, pytest and NumPy",
        Command::new(venv.join("bin/python"))
            .args(["-m", "pip", "install", "--quiet", "-r"])
            .arg(&requirements),
    );
    std::fs::write(&record, wanted).expect("requirements recorded");
    venv
}

#[test]
fn the_python_package_passes_its_tests() {
    // Under the target directory, and with a target directory of its own for the package's
    // release build: this test runs while `cargo test` holds the workspace's.
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("python");
    let venv = environment(&root);
    let python = venv.join("bin/python");
    run(
        "pip install crates/python",
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--no-build-isolation",
                "--no-deps",
                "--force-reinstall",
            ])
            .arg(crate_dir())
            .env("PATH", path_with(&venv.join("bin")))
            .env("CARGO_TARGET_DIR", root.join("cargo")),
    );
    let output = run(
        "pytest",
        Command::new(&python)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(crate_dir().join("tests/python"))
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .current_dir(crate_dir()),
    );
    let text = String::from_utf8_lossy(&output.stdout);
    println!("{text}");
    // pytest exits 0 with no test collected only under -k/-m, never here; check anyway that tests ran.
    assert!(
        text.lines().any(|l| l.contains(" passed")),
        "pytest ran no test:\n{text}"
    );
}
