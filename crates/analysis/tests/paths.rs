//! Path statistics: random LIN paths, planned with each strategy, tabulated and summarised.

use std::f64::consts::PI;

use polars::prelude::*;
use urkin_analysis::PathColumn;
use urkin_analysis::paths::{
    MIN_START_MARGIN, PathStatRow, PathStatsSpec, path_statistics, path_stats_frame, path_summary,
    plan_path, random_path,
};
use urkin_formats::ExperimentError;
use urkin_kinematics::pose_distance;
use urkin_kinematics::{Margins, RobotModel, SolverSettings};

fn ur5e() -> RobotModel {
    RobotModel::preset("ur5e").unwrap()
}

fn spec(count: usize, seed: u64) -> PathStatsSpec {
    PathStatsSpec {
        count,
        seed,
        length_m: [0.1, 0.3],
        rotation_rad: [0.0, 0.8],
        strategies: vec!["alg1".into(), "alg2".into(), "optimal".into()],
        max_linear_step: Some(0.01),
        max_angular_step: Some(0.04),
    }
}

/// Rows compared bit for bit (NaN included), via their exact Debug text.
fn fingerprint(rows: &[PathStatRow]) -> Vec<String> {
    rows.iter().map(|r| format!("{r:?}")).collect()
}

fn run_with_threads(threads: usize, model: &RobotModel, spec: &PathStatsSpec) -> Vec<PathStatRow> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| path_statistics(model, spec)).unwrap()
}

#[test]
fn the_rows_do_not_depend_on_the_thread_count_and_are_sorted() {
    let model = ur5e();
    let spec = spec(6, 11);
    let one = run_with_threads(1, &model, &spec);
    let two = run_with_threads(2, &model, &spec);
    assert_eq!(fingerprint(&one), fingerprint(&two));
    assert_eq!(one.len(), 6 * 3);
    for (k, row) in one.iter().enumerate() {
        assert_eq!(row.path as usize, k / 3);
        assert_eq!(row.strategy, ["alg1", "alg2", "optimal"][k % 3]);
        assert_eq!(row.planned, row.error.is_none(), "{row:?}");
    }
    // The strategy order of the spec does not change the rows' order.
    let reordered = PathStatsSpec {
        strategies: vec!["optimal".into(), "alg1".into(), "alg2".into()],
        ..spec.clone()
    };
    let three = run_with_threads(2, &model, &reordered);
    assert_eq!(fingerprint(&one), fingerprint(&three));
    // A path depends on its id only, not on how many paths there are.
    let fewer = run_with_threads(2, &model, &PathStatsSpec { count: 2, ..spec });
    assert_eq!(fingerprint(&fewer), fingerprint(&one[..6]));
}

#[test]
fn random_paths_are_reachable_and_of_the_requested_size() {
    let model = ur5e();
    let settings = SolverSettings::DEFAULT;
    for (length_m, rotation_rad) in [([0.1, 0.4], [0.0, 1.0]), ([0.25, 0.25], [PI, PI])] {
        let spec = PathStatsSpec {
            length_m,
            rotation_rad,
            ..spec(40, 3)
        };
        let mut lengths = Vec::new();
        for id in 0..40 {
            let (q, start, end) = random_path(&model, &spec, id).unwrap();
            // Same draw again: deterministic per (seed, id).
            let again = random_path(&model, &spec, id).unwrap();
            assert_eq!((q, start, end), again);
            for (j, v) in q.iter().enumerate() {
                assert!(*v >= -PI && *v <= PI && model.limits().contains(j, *v));
            }
            let margins = Margins::of(&model, &q);
            assert!(margins.nearest().1 > MIN_START_MARGIN, "{margins:?}");
            let fk = model.forward(&q).unwrap();
            assert!((fk.to_homogeneous() - start.to_homogeneous()).abs().max() < 1e-12);
            for pose in [&start, &end] {
                let solutions = model.inverse(pose, &settings).unwrap();
                assert!(solutions.valid_count() > 0, "path {id} end unreachable");
                for (_, s) in solutions.valid() {
                    let back = model.forward(&s).unwrap();
                    assert!(
                        (back.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-9,
                        "path {id}"
                    );
                }
            }
            let (dt, dr) = pose_distance(&start, &end);
            assert!(
                dt >= length_m[0] - 1e-9 && dt <= length_m[1] + 1e-9,
                "path {id}: {dt}"
            );
            assert!(
                dr >= rotation_rad[0] - 1e-9 && dr <= rotation_rad[1] + 1e-9,
                "path {id}: {dr}"
            );
            lengths.push(dt);
        }
        // The ranges are really sampled, not pinned to one end.
        if length_m[0] < length_m[1] {
            let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
            assert!(mean > 0.17 && mean < 0.33, "mean length {mean}");
        }
    }
    // Different seeds give different paths.
    let a = random_path(&model, &spec(1, 1), 0).unwrap();
    let b = random_path(&model, &spec(1, 2), 0).unwrap();
    assert_ne!(a.0, b.0);
}

#[test]
fn rows_match_their_paths_and_the_frame_has_the_documented_schema() {
    let model = ur5e();
    let spec = spec(4, 5);
    let rows = path_statistics(&model, &spec).unwrap();
    for row in &rows {
        let (q, start, end) = random_path(&model, &spec, row.path).unwrap();
        assert_eq!(row.start_q, q);
        let (dt, dr) = pose_distance(&start, &end);
        assert!((row.length_m - dt).abs() < 1e-9 && (row.rotation_rad - dr).abs() < 1e-9);
        let p = end.translation.vector;
        assert_eq!(row.end_position_m, [p.x, p.y, p.z]);
        if row.planned {
            assert!(
                row.travel_rad.is_finite() && row.travel_rad > 0.0,
                "{row:?}"
            );
            assert!(row.duration_s > 0.0 && row.path_samples > 1, "{row:?}");
            assert!(row.largest_joint_step_rad > 0.0);
            assert!(row.travel_rad >= row.largest_joint_step_rad);
            assert!(row.min_margin >= 0.0 && !row.min_margin_family.is_empty());
            assert_eq!(row.jumps > 0, row.largest_jump_rad > 0.0, "{row:?}");
        } else {
            assert!(row.travel_rad.is_nan() && row.duration_s.is_nan());
        }
    }
    let frame = path_stats_frame(&rows).unwrap();
    assert_eq!(frame.height(), rows.len());
    let names: Vec<&str> = frame
        .get_column_names()
        .iter()
        .map(|n| n.as_str())
        .collect();
    let expected: Vec<String> = PathColumn::all().iter().map(|c| c.name()).collect();
    assert_eq!(names, expected);
    for column in PathColumn::all() {
        let name = column.name();
        assert_eq!(
            frame.column(&name).unwrap().dtype(),
            &column.kind().dtype(),
            "{name}"
        );
    }
    for (name, dtype) in [
        ("path", DataType::UInt32),
        ("strategy", DataType::String),
        ("planned", DataType::Boolean),
        ("error", DataType::String),
        ("jumps", DataType::UInt32),
        ("travel_rad", DataType::Float64),
        ("min_margin_family", DataType::String),
        ("start_q6", DataType::Float64),
        ("end_z", DataType::Float64),
    ] {
        assert_eq!(frame.column(name).unwrap().dtype(), &dtype, "{name}");
    }
    let travel = frame.column("travel_rad").unwrap().f64().unwrap();
    for (row, value) in rows.iter().zip(travel.iter()) {
        assert_eq!(row.travel_rad.to_bits(), value.unwrap().to_bits());
    }
    let errors = frame.column("error").unwrap();
    assert_eq!(
        errors.null_count(),
        rows.iter().filter(|r| r.planned).count()
    );

    // Parquet round trip.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("paths.parquet");
    urkin_analysis::run::write_parquet(dir.path(), "paths.parquet", &mut frame.clone()).unwrap();
    let back = ParquetReader::new(std::fs::File::open(&file).unwrap())
        .finish()
        .unwrap();
    assert!(back.equals_missing(&frame));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // The summary agrees with the rows.
    let summary = path_summary(&frame).unwrap();
    assert_eq!(summary.strategies.len(), 3);
    for s in &summary.strategies {
        let mine: Vec<&PathStatRow> = rows
            .iter()
            .filter(|r| r.strategy == s.strategy && r.planned)
            .collect();
        assert_eq!(s.paths, 4);
        assert_eq!(s.planned as usize, mine.len());
        let jumps: u64 = mine.iter().map(|r| u64::from(r.jumps)).sum();
        assert_eq!(s.total_jumps, jumps);
        if !mine.is_empty() {
            let largest = mine.iter().map(|r| r.largest_jump_rad).fold(0.0, f64::max);
            assert_eq!(s.max_jump_rad, Some(largest));
        }
        assert_eq!(
            s.paths_with_jumps as usize,
            mine.iter().filter(|r| r.jumps > 0).count()
        );
        if !mine.is_empty() {
            let mean = mine.iter().map(|r| r.travel_rad).sum::<f64>() / mine.len() as f64;
            assert!((s.mean_travel_rad.unwrap() - mean).abs() < 1e-12);
            let largest = mine
                .iter()
                .map(|r| r.largest_joint_step_rad)
                .fold(0.0, f64::max);
            assert_eq!(s.max_largest_step_rad, Some(largest));
            let margin = mine
                .iter()
                .map(|r| r.min_margin)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(s.min_margin, Some(margin));
        }
    }
    let markdown = summary.to_markdown();
    assert!(markdown.contains("| strategy | paths | planned | paths with jumps | jumps |"));
    assert!(markdown.contains("| optimal |"), "{markdown}");
    assert_eq!(summary.tables[0].rows.len(), 3);
    for table in &summary.tables {
        for row in &table.rows {
            assert_eq!(row.len(), table.headers.len());
        }
    }
}

#[test]
fn a_wrist_crossing_shows_up_and_optimal_travels_least() {
    let model = ur5e();
    // q5 goes from +0.3 to -0.3 between the ends, but the straight line only passes close to the
    // wrist singularity (margin 0.012), and the start's branch continues along it: every
    // strategy keeps it. (Before the sampling followed the start's branch, Algorithm 1 switched
    // to the other wrist branch here.)
    let start = [0.4, -1.7, 1.5, -1.2, 0.3, 0.1];
    let end = model.forward(&[0.4, -1.7, 1.5, -1.2, -0.3, 0.4]).unwrap();
    let spec = spec(1, 0);
    let rows = plan_path(&model, &spec, 0, &start, &end).unwrap();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert!(r.planned, "{r:?}");
        assert_eq!((r.jumps, r.branch_changes), (0, 0), "{r:?}");
        assert_eq!(r.min_margin_family, "wrist", "{r:?}");
        assert!(r.min_margin < 0.05, "{r:?}");
    }
    assert_optimal_travels_least(&rows);

    // A line through the singular pose itself: from the start through FK of the start with
    // q5 = 0, on to the mirror image (position 2 p_s - p_a, orientation R_s R_a^T R_s, so that
    // the interpolated pose halfway is the singular one). Every strategy crosses or jumps there.
    let singular = model.forward(&[0.4, -1.7, 1.5, -1.2, 0.0, 0.1]).unwrap();
    let from = model.forward(&start).unwrap();
    let mirror = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::from(2.0 * singular.translation.vector - from.translation.vector),
        singular.rotation * from.rotation.inverse() * singular.rotation,
    );
    let rows = plan_path(&model, &spec, 0, &start, &mirror).unwrap();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert!(r.planned, "{r:?}");
        assert!(r.jumps > 0, "{r:?}");
        assert_eq!(r.min_margin_family, "wrist", "{r:?}");
        assert!(r.min_margin < 1e-3, "{r:?}");
        assert_eq!(r.jumps > 0, r.largest_jump_rad > 0.0, "{r:?}");
    }
    assert_optimal_travels_least(&rows);

    // And over random paths, where most of Algorithm 1's paths are jump-free.
    let rows = path_statistics(&model, &self::spec(8, 21)).unwrap();
    let compared = assert_optimal_travels_least(&rows);
    assert!(compared >= 4, "only {compared} paths compared");
}

/// `optimal` minimises, over the sampling all strategies share, first the number of defects
/// (crossings, steps beyond the jump limit) and then the joint travel (`selection_travel_rad`).
/// Where Algorithm 1's path has no jump, it is one of the candidates, so optimal travels no more. (The refined
/// `travel_rad` carries no such guarantee.)
/// Returns how many paths were compared.
fn assert_optimal_travels_least(rows: &[PathStatRow]) -> usize {
    let mut compared = 0;
    for path in rows.iter().map(|r| r.path) {
        let find = |s: &str| rows.iter().find(|r| r.path == path && r.strategy == s);
        let (Some(alg1), Some(optimal)) = (find("alg1"), find("optimal")) else {
            continue;
        };
        if alg1.planned && optimal.planned && alg1.jumps == 0 {
            assert!(
                optimal.selection_travel_rad <= alg1.selection_travel_rad + 1e-9,
                "path {path}: optimal {optimal:?} vs alg1 {alg1:?}"
            );
            assert_eq!(optimal.jumps, 0, "path {path}");
            compared += 1;
        }
    }
    compared
}

fn message(spec: &PathStatsSpec) -> String {
    match spec.validate() {
        Err(ExperimentError::Invalid(m)) => m,
        other => panic!("expected an experiment error, got {other:?}"),
    }
}

#[test]
fn bad_specs_are_rejected_with_the_field_named() {
    let good = spec(10, 1);
    good.validate().unwrap();
    let cases: Vec<(PathStatsSpec, &str)> = vec![
        (
            PathStatsSpec {
                count: 0,
                ..good.clone()
            },
            "count",
        ),
        (
            PathStatsSpec {
                count: 10_000_000,
                ..good.clone()
            },
            "count",
        ),
        (
            PathStatsSpec {
                length_m: [0.0, 0.2],
                ..good.clone()
            },
            "length_m",
        ),
        (
            PathStatsSpec {
                length_m: [0.3, 0.2],
                ..good.clone()
            },
            "length_m",
        ),
        (
            PathStatsSpec {
                length_m: [0.1, f64::NAN],
                ..good.clone()
            },
            "length_m",
        ),
        (
            PathStatsSpec {
                length_m: [0.1, f64::INFINITY],
                ..good.clone()
            },
            "length_m",
        ),
        (
            PathStatsSpec {
                length_m: [0.1, 50.0],
                ..good.clone()
            },
            "length_m",
        ),
        (
            PathStatsSpec {
                rotation_rad: [-0.1, 0.2],
                ..good.clone()
            },
            "rotation_rad",
        ),
        (
            PathStatsSpec {
                rotation_rad: [0.0, 3.5],
                ..good.clone()
            },
            "rotation_rad",
        ),
        (
            PathStatsSpec {
                rotation_rad: [0.5, 0.2],
                ..good.clone()
            },
            "rotation_rad",
        ),
        (
            PathStatsSpec {
                strategies: vec![],
                ..good.clone()
            },
            "strategies",
        ),
        (
            PathStatsSpec {
                strategies: vec!["alg3".into()],
                ..good.clone()
            },
            "strategies",
        ),
        (
            PathStatsSpec {
                strategies: vec!["alg1".into(), "alg1".into()],
                ..good.clone()
            },
            "strategies",
        ),
        (
            PathStatsSpec {
                max_linear_step: Some(0.0),
                ..good.clone()
            },
            "max_linear_step",
        ),
        (
            PathStatsSpec {
                max_linear_step: Some(1e-9),
                ..good.clone()
            },
            "max_linear_step",
        ),
        (
            PathStatsSpec {
                max_angular_step: Some(f64::NAN),
                ..good.clone()
            },
            "max_angular_step",
        ),
    ];
    for (bad, field) in cases {
        let m = message(&bad);
        assert!(m.contains(field), "{field}: {m}");
        // Every public entry point checks the spec.
        assert!(path_statistics(&ur5e(), &bad).is_err());
    }
    assert!(
        message(&PathStatsSpec {
            strategies: vec!["alg3".into()],
            ..good.clone()
        })
        .contains("alg3")
    );
}

#[test]
fn specs_parse_with_defaults_and_reject_unknown_fields() {
    let spec: PathStatsSpec = serde_json::from_str(
        r#"{"count": 5, "seed": 9, "length_m": [0.1, 0.4], "rotation_rad": [0.0, 1.0]}"#,
    )
    .unwrap();
    assert_eq!(spec.strategies, ["alg1", "alg2", "optimal"]);
    assert_eq!(spec.max_linear_step, None);
    spec.validate().unwrap();
    let unknown = serde_json::from_str::<PathStatsSpec>(
        r#"{"count": 5, "seed": 9, "length_m": [0.1, 0.4], "rotation_rad": [0.0, 1.0], "lenght": 1}"#,
    );
    assert!(unknown.unwrap_err().to_string().contains("lenght"));
}
