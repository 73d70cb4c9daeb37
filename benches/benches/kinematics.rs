//! Criterion benchmarks of the kinematics core. Every group cycles through 1024 seeded inputs so
//! branch prediction cannot learn one case; `yardstick` runs in the same process for ratios.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use urkin_benches::{random_joints, random_poses, yardstick, yardstick_inputs};
use urkin_kinematics::solve_flange;
use urkin_kinematics::{DhAngles, det_closed_form, geometric_jacobian};
use urkin_kinematics::{
    FlangeBatch, RobotModel, SolverSettings, WeightedDistance, algorithm2, least_motion,
    solve_flange_batch,
};

const INPUTS: usize = 1024;

fn cycling<'a, T>(items: &'a [T]) -> impl FnMut() -> &'a T {
    let mut i = 0;
    move || {
        i = (i + 1) % items.len();
        &items[i]
    }
}

fn benches(c: &mut Criterion) {
    let robot = RobotModel::preset("ur5e").expect("preset");
    let settings = SolverSettings::DEFAULT;
    let joints = random_joints(INPUTS, 1);
    let poses = random_poses(&robot, INPUTS, 1);
    let previous = random_joints(INPUTS, 2);
    let targets: Vec<_> = poses
        .iter()
        .map(|p| robot.flange_target(p).expect("valid pose"))
        .collect();
    let yard = yardstick_inputs(INPUTS, 3);

    let mut group = c.benchmark_group("kinematics");
    let mut next = cycling(&yard);
    group.bench_function("yardstick_20_atan2_10_sin_cos", |b| {
        b.iter(|| yardstick(black_box(next())))
    });
    let mut next = cycling(&joints);
    group.bench_function("fk_tcp_pose", |b| {
        b.iter(|| robot.forward(black_box(next())))
    });
    let mut next = cycling(&poses);
    group.bench_function("ik_all_slots", |b| {
        b.iter(|| robot.inverse(black_box(next()), &settings))
    });
    let mut next = cycling(&poses);
    let mut reused = robot.inverse(&poses[0], &settings).expect("valid pose");
    group.bench_function("ik_all_slots_into", |b| {
        b.iter(|| robot.inverse_into(black_box(next()), &settings, &mut reused))
    });
    let mut next = cycling(&targets);
    group.bench_function("ik_all_slots_flange", |b| {
        b.iter(|| solve_flange(&robot, black_box(next()), &settings))
    });
    // All 1024 poses per iteration: divide the time by 1024 for the time per pose.
    let batch = FlangeBatch::from_frames(&targets);
    let mut out = Vec::with_capacity(INPUTS);
    group.bench_function("ik_batch_1024_poses", |b| {
        b.iter(|| {
            solve_flange_batch(&robot, black_box(&batch), &settings, &mut out);
            out.len()
        })
    });
    // The calibrated example arm (experiments/models), on its own poses of the same joints.
    let calibrated = urkin_formats::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../experiments/models/ur5e-calibrated_kinematics.yaml"
    )))
    .expect("the calibrated example file loads");
    let calibrated_poses: Vec<_> = joints
        .iter()
        .map(|q| calibrated.forward(q).expect("finite joints"))
        .collect();
    let mut next = cycling(&calibrated_poses);
    group.bench_function("ik_all_slots_calibrated", |b| {
        b.iter(|| calibrated.inverse(black_box(next()), &settings))
    });
    let calibrated_pairs: Vec<_> = calibrated_poses
        .iter()
        .map(|p| calibrated.flange_target(p).expect("valid pose"))
        .zip(&previous)
        .collect();
    let mut next = cycling(&calibrated_pairs);
    group.bench_function("algorithm2_calibrated", |b| {
        b.iter(|| {
            let (target, prev) = next();
            algorithm2(&calibrated, black_box(target), prev, &settings)
        })
    });
    let pairs: Vec<_> = poses.iter().zip(&previous).collect();
    let mut next = cycling(&pairs);
    group.bench_function("algorithm1", |b| {
        b.iter(|| {
            let (pose, prev) = next();
            let solutions = robot
                .inverse(black_box(pose), &settings)
                .expect("valid pose");
            least_motion(&robot, &solutions, prev, &settings, &WeightedDistance::UNIT)
        })
    });
    let pairs: Vec<_> = targets.iter().zip(&previous).collect();
    let mut next = cycling(&pairs);
    group.bench_function("algorithm2", |b| {
        b.iter(|| {
            let (target, prev) = next();
            algorithm2(&robot, black_box(target), prev, &settings)
        })
    });
    let dh_joints: Vec<DhAngles> = joints.iter().map(|q| robot.dh_angles(q)).collect();
    let mut next = cycling(&dh_joints);
    group.bench_function("det_closed_form", |b| {
        b.iter(|| det_closed_form(robot.dh(), black_box(next())))
    });
    let mut next = cycling(&dh_joints);
    group.bench_function("det_numeric_jacobian_lu", |b| {
        b.iter(|| geometric_jacobian(robot.dh(), black_box(next())).determinant())
    });
    let mut next = cycling(&joints);
    group.bench_function("singularity_report", |b| {
        b.iter(|| robot.singularity_report(black_box(next())))
    });
    group.finish();
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
