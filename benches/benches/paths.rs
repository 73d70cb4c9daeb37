//! Criterion benchmark of the analysis crate's path statistics: 100 random LIN paths of the
//! reference experiment's kind (0.1 to 0.4 m, up to 1 rad of rotation), planned with all three
//! strategies, at the default sampling and at a finer one, on the global rayon pool.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use urkin_analysis::paths::{PathStatsSpec, path_statistics};
use urkin_kinematics::RobotModel;

fn benches(c: &mut Criterion) {
    let model = RobotModel::preset("ur5e").expect("preset");
    let mut group = c.benchmark_group("path_statistics");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for (label, linear, angular) in [
        ("default_sampling", None, None),
        ("10mm_0.04rad", Some(0.01), Some(0.04)),
    ] {
        let spec = PathStatsSpec {
            count: 100,
            seed: 1,
            length_m: [0.1, 0.4],
            rotation_rad: [0.0, 1.0],
            strategies: vec!["alg1".into(), "alg2".into(), "optimal".into()],
            max_linear_step: linear,
            max_angular_step: angular,
        };
        let rows = path_statistics(&model, &spec).expect("valid experiment");
        assert_eq!(rows.len(), 300, "one row per path and strategy");
        group.bench_function(format!("100_paths_3_strategies_{label}"), |b| {
            b.iter(|| path_statistics(&model, black_box(&spec)).expect("valid experiment"))
        });
    }
    group.finish();
}

criterion_group!(paths, benches);
criterion_main!(paths);
