//! Inputs shared by the benchmarks: seeded random joint vectors and their poses.

use std::f64::consts::PI;

use nalgebra::Isometry3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{Joints, RobotModel, pose_from_rotation_vector};
use urkin_planner::{PathDefinition, Segment, SegmentKind};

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

/// The planner benchmarks' move: a diagonal LIN of about 0.335 m in front of `model` (a UR5e)
/// from its home-like start, at most `max_linear_speed` (m/s); with its exact length (m).
pub fn diagonal_lin(model: &RobotModel, max_linear_speed: f64) -> (PathDefinition, f64) {
    let start = [
        0.0,
        -1.9,
        1.9,
        -std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let p = model.forward(&start).expect("finite").translation.vector;
    let end = pose_from_rotation_vector(&[p.x - 0.2, p.y + 0.25, p.z - 0.1, 2.2214, 2.2214, 0.0])
        .expect("pose");
    let length = (0.2f64 * 0.2 + 0.25 * 0.25 + 0.1 * 0.1).sqrt();
    let definition = PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind: SegmentKind::Lin(end),
            max_linear_speed: Some(max_linear_speed),
            max_angular_speed: None,
        }],
    };
    (definition, length)
}

/// The peak-memory measurements (`sweep_memory`, `plan_memory`): each size runs in a child
/// process of the benchmark itself (peak resident memory is a property of a whole process), which
/// prints its figures on one line.
pub mod memory {
    use std::process::Command;

    /// Set in a child process to the size it measures.
    pub const CHILD: &str = "URKIN_MEMORY_CHILD";

    /// This process's peak resident memory (`VmHWM`, KiB); Linux only.
    pub fn peak_rss_kib() -> Option<u64> {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    }

    /// The sizes to measure: `URKIN_MEMORY_SIZES` (comma-separated) or `default`.
    pub fn sizes(default: &str) -> Vec<u64> {
        std::env::var("URKIN_MEMORY_SIZES")
            .unwrap_or_else(|_| default.into())
            .split(',')
            .map(|s| s.trim().parse().expect("sizes: comma-separated integers"))
            .collect()
    }

    /// Runs this benchmark again as the child for size `n` (with the further environment
    /// `extra`) and returns the `count` numbers it printed; exits with the child's error output
    /// when it fails.
    pub fn child_figures(n: u64, extra: &[(&str, &str)], count: usize) -> Vec<f64> {
        let me = std::env::current_exe().expect("own path");
        let out = Command::new(me)
            .env(CHILD, n.to_string())
            .envs(extra.iter().copied())
            .output()
            .expect("child runs");
        let text = String::from_utf8_lossy(&out.stdout);
        let figures: Vec<f64> = text
            .split_whitespace()
            .filter_map(|f| f.parse().ok())
            .collect();
        if !out.status.success() || figures.len() != count {
            eprintln!(
                "the run of size {n} failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            std::process::exit(1);
        }
        figures
    }
}
