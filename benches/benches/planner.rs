//! Criterion benchmark of the planner on a 1000-sample LIN path, per strategy, with the default
//! jerk limit and without one.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use urkin_benches::diagonal_lin;
use urkin_kinematics::RobotModel;
use urkin_planner::{PlanSettings, Strategy, plan};

fn benches(c: &mut Criterion) {
    let model = RobotModel::preset("ur5e").expect("preset");
    // Sampled every 0.335 mm: 1000 samples.
    let (definition, length) = diagonal_lin(&model, 0.25);
    let mut group = c.benchmark_group("planner");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for strategy in [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal] {
        let settings = PlanSettings {
            strategy,
            max_linear_step: length / 1000.0,
            ..PlanSettings::defaults_for(&model)
        };
        let samples = plan(&definition, &settings)
            .expect("plannable")
            .report
            .path_samples;
        assert!((1000..1100).contains(&samples), "{samples} path samples");
        group.bench_function(format!("lin_1000_samples_{}", strategy.name()), |b| {
            b.iter(|| plan(black_box(&definition), &settings).expect("plannable"))
        });
        // The acceleration-limited timing (`max_jerk = "none"`), the timing before the jerk
        // limit existed, so both are measured in one run.
        let none = PlanSettings {
            max_jerk: None,
            ..settings.clone()
        };
        group.bench_function(
            format!("lin_1000_samples_{}_no_jerk_limit", strategy.name()),
            |b| b.iter(|| plan(black_box(&definition), &none).expect("plannable")),
        );
    }
    group.finish();
}

criterion_group!(planner, benches);
criterion_main!(planner);
