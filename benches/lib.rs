//! Inputs shared by the benchmarks: seeded random joint vectors and their poses.

use std::f64::consts::PI;

use nalgebra::Isometry3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{Joints, RobotModel};

/// `n` seeded random joint vectors in `[-pi, pi)^6`.
pub fn random_joints(n: usize, seed: u64) -> Vec<Joints> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-PI..PI)))
        .collect()
}

/// The TCP poses of `random_joints(n, seed)`.
pub fn random_poses(robot: &RobotModel, n: usize, seed: u64) -> Vec<Isometry3<f64>> {
    random_joints(n, seed)
        .iter()
        .map(|q| robot.forward(q).expect("finite joints"))
        .collect()
}

/// Inputs for the yardstick: 20 `atan2` pairs and 10 angles per iteration.
pub fn yardstick_inputs(n: usize, seed: u64) -> Vec<([f64; 40], [f64; 10])> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            (
                std::array::from_fn(|_| rng.random_range(-1.0..1.0)),
                std::array::from_fn(|_| rng.random_range(-PI..PI)),
            )
        })
        .collect()
}

/// The yardstick: 20 `f64::atan2` and 10 `f64::sin_cos` on varied inputs, summed so that nothing
/// is optimised away. Every figure in `benches/README.md` is also given as a ratio to it.
pub fn yardstick(input: &([f64; 40], [f64; 10])) -> f64 {
    let (pairs, angles) = input;
    let mut sum = 0.0;
    for k in 0..20 {
        sum += pairs[2 * k].atan2(pairs[2 * k + 1]);
    }
    for a in angles {
        let (s, c) = a.sin_cos();
        sum += s + c;
    }
    sum
}
