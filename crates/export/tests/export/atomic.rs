use urkin_export::{ExportError, Format, write_trajectory};
use urkin_planner::trajectory::Trajectory;

use crate::common::{self, entries};

/// Whether an error is the one a case expects.
type ErrorCheck = fn(&ExportError) -> bool;

fn file_name(format: Format) -> String {
    format!("out.{}", format.extension())
}

fn try_write(
    dir: &std::path::Path,
    format: Format,
    trajectory: &Trajectory,
) -> Result<(), ExportError> {
    let model = common::model();
    let report = common::report();
    write_trajectory(
        &dir.join(file_name(format)),
        format,
        &common::input(&model, trajectory, &report),
    )
}

#[test]
fn missing_directory_fails_and_creates_nothing() {
    let model = common::model();
    let trajectory = common::trajectory(&model);
    let root = tempfile::tempdir().unwrap();
    let missing = root.path().join("no").join("such");
    for format in Format::ALL {
        let err = try_write(&missing, format, &trajectory).unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }), "{format}: {err}");
        assert!(err.to_string().contains("out."), "{err}");
    }
    assert!(entries(root.path()).is_empty());
}

#[test]
fn invalid_trajectories_fail_and_leave_no_file() {
    let model = common::model();
    let good = common::trajectory(&model);

    let mut nan = good.clone();
    nan.samples[7].q[2] = f64::NAN;
    let mut infinite_tcp = good.clone();
    infinite_tcp.samples[3].tcp.translation.vector.y = f64::INFINITY;
    let empty = Trajectory {
        period: common::PERIOD,
        samples: vec![],
    };
    let mut backwards = good.clone();
    backwards.samples[5].t = backwards.samples[4].t;
    let mut negative = good.clone();
    negative.samples[0].t = -0.002;
    let bad_period = Trajectory {
        period: 0.0,
        ..good.clone()
    };

    for format in Format::ALL {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(&Trajectory, ErrorCheck); 6] = [
            (
                &nan,
                |e| matches!(e, ExportError::NonFinite { sample: 7, field, .. } if field == "q3"),
            ),
            (
                &infinite_tcp,
                |e| matches!(e, ExportError::NonFinite { sample: 3, field, .. } if field == "tcp.y"),
            ),
            (&empty, |e| matches!(e, ExportError::EmptyTrajectory)),
            (&backwards, |e| {
                matches!(e, ExportError::TimeNotIncreasing { sample: 5, .. })
            }),
            (&negative, |e| {
                matches!(e, ExportError::NegativeTime { sample: 0, .. })
            }),
            (&bad_period, |e| {
                matches!(e, ExportError::InvalidPeriod { .. })
            }),
        ];
        for (trajectory, expected) in cases {
            let err = try_write(dir.path(), format, trajectory).unwrap_err();
            assert!(expected(&err), "{format}: unexpected error {err:?}");
            assert!(
                entries(dir.path()).is_empty(),
                "{format}: left {:?}",
                entries(dir.path())
            );
        }
    }
}

#[test]
fn invalid_acceleration_limits_are_rejected() {
    let model = common::model();
    let trajectory = common::trajectory(&model);
    let report = common::report();
    let dir = tempfile::tempdir().unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut input = common::input(&model, &trajectory, &report);
        input.acceleration_limits[4] = bad;
        let err = write_trajectory(&dir.path().join("a.mcap"), Format::Mcap, &input).unwrap_err();
        assert!(
            matches!(err, ExportError::InvalidAccelerationLimit { joint: 5, .. }),
            "{err}"
        );
    }
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn failed_overwrite_keeps_the_old_file() {
    let model = common::model();
    let good = common::trajectory(&model);
    let mut nan = good.clone();
    nan.samples.last_mut().unwrap().qdd[5] = f64::NAN;
    for format in Format::ALL {
        let dir = tempfile::tempdir().unwrap();
        try_write(dir.path(), format, &good).unwrap();
        let path = dir.path().join(file_name(format));
        let before = std::fs::read(&path).unwrap();
        assert!(!before.is_empty());

        assert!(try_write(dir.path(), format, &nan).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before, "{format}");
        assert_eq!(entries(dir.path()), [file_name(format)], "{format}");

        // A valid rewrite replaces it in place, leaving no temporary file either.
        let mut shorter = good.clone();
        shorter.samples.truncate(50);
        try_write(dir.path(), format, &shorter).unwrap();
        assert_ne!(std::fs::read(&path).unwrap(), before, "{format}");
        assert_eq!(entries(dir.path()), [file_name(format)], "{format}");
    }
}

#[cfg(unix)]
#[test]
fn new_files_get_ordinary_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let model = common::model();
    let trajectory = common::trajectory(&model);
    let dir = tempfile::tempdir().unwrap();
    // What File::create gives under the current umask.
    let reference = dir.path().join("reference");
    std::fs::File::create(&reference).unwrap();
    let want = std::fs::metadata(&reference).unwrap().permissions().mode() & 0o777;
    try_write(dir.path(), Format::Csv, &trajectory).unwrap();
    let got = std::fs::metadata(dir.path().join("out.csv"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    assert_eq!(got, want);

    // An existing file keeps its mode when replaced.
    let path = dir.path().join("out.csv");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    try_write(dir.path(), Format::Csv, &trajectory).unwrap();
    let kept = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(kept, 0o640);
}

#[test]
fn targets_that_are_not_regular_files_are_refused_and_left_alone() {
    let model = common::model();
    let trajectory = common::trajectory(&model);
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.csv");
    std::fs::write(&real, "kept").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let pipe = dir.path().join("pipe.csv");
    let made = std::process::Command::new("mkfifo")
        .arg(&pipe)
        .status()
        .unwrap();
    assert!(made.success());
    let directory = dir.path().join("directory.csv");
    std::fs::create_dir(&directory).unwrap();
    let report = common::report();
    let input = common::input(&model, &trajectory, &report);
    for (target, kind) in [
        (&link, "symbolic link"),
        (&pipe, "device, pipe or socket"),
        (&directory, "directory"),
    ] {
        let err = write_trajectory(target, Format::Csv, &input).unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }), "{err}");
        let text = err.to_string();
        assert!(
            text.contains(kind) && text.contains("not a regular file"),
            "{text}"
        );
    }
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&pipe)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert!(directory.is_dir());
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "kept");
    assert_eq!(
        entries(dir.path()),
        ["directory.csv", "link.csv", "pipe.csv", "real.csv"]
    );
}
