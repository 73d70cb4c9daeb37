//! Accuracy of the fast IK over many random poses, for every preset and both profiles: the FK
//! round trip of every valid solution within 1e-13 m (and 1e-13 in every rotation-matrix element),
//! and completeness: the original joint vector is among the valid solutions whenever no
//! singularity margin is below 1e-6 (as in `round_trip.rs`).
//!
//! `URKIN_ACCURACY_POSES` sets the number of poses per preset and profile (default 20,000, which
//! keeps the test to a few seconds); `URKIN_ACCURACY_POSES=1000000 cargo test --release -p
//! urkin-kinematics --test accuracy -- --nocapture` is the full run.

mod common;

use common::*;
use urkin_kinematics::{RobotModel, SolverSettings};

const POSITION_TOL: f64 = 1e-13; // m
const ROTATION_TOL: f64 = 1e-13; // rotation-matrix elements
const SINGULAR_MARGIN: f64 = 1e-6;
const RECOVERY_TOL: f64 = 1e-7; // rad, per joint, modulo 2 pi

fn poses_per_preset() -> usize {
    std::env::var("URKIN_ACCURACY_POSES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000)
}

#[derive(Debug, Default)]
struct Accuracy {
    max_dp: f64,
    max_dr: f64,
    solutions: usize,
    eligible: usize,
    recovered: usize,
}

fn measure(model: &RobotModel, settings: &SolverSettings, seed: u64, n: usize) -> Accuracy {
    let mut rng = rng(seed);
    let mut acc = Accuracy::default();
    for _ in 0..n {
        let q = random_joints_within(&mut rng, model);
        let pose = model.forward(&q).unwrap();
        let solutions = model.inverse(&pose, settings).unwrap();
        let mut recovered = false;
        for (_, s) in solutions.valid() {
            let (dp, dr) = iso_errors(&pose, &model.forward(&s).unwrap());
            acc.max_dp = acc.max_dp.max(dp);
            acc.max_dr = acc.max_dr.max(dr);
            acc.solutions += 1;
            recovered |= same_mod_2pi(&s, &q, RECOVERY_TOL);
        }
        if !near_singular(model, &q, SINGULAR_MARGIN) {
            acc.eligible += 1;
            acc.recovered += usize::from(recovered);
            assert!(
                recovered,
                "{}: q = {q:?} not among the valid solutions {:?}",
                model.name(),
                solutions.slots
            );
        }
    }
    acc
}

fn check(profile: &str, settings: &SolverSettings, seed: u64) {
    let n = poses_per_preset();
    for (i, model) in all_presets().iter().enumerate() {
        let acc = measure(model, settings, seed + i as u64, n);
        eprintln!(
            "{:>9} ({profile}): {n} poses, {} valid solutions, FK round trip max {:.2e} m, \
             rotation {:.2e}; recovered {}/{}",
            model.name(),
            acc.solutions,
            acc.max_dp,
            acc.max_dr,
            acc.recovered,
            acc.eligible
        );
        assert!(
            acc.max_dp <= POSITION_TOL,
            "{}: {:e} m",
            model.name(),
            acc.max_dp
        );
        assert!(
            acc.max_dr <= ROTATION_TOL,
            "{}: {:e}",
            model.name(),
            acc.max_dr
        );
        assert!(acc.eligible > n * 9 / 10, "too few non-singular samples");
        assert_eq!(acc.recovered, acc.eligible);
    }
}

#[test]
fn every_preset_round_trips_within_1e_13_m_in_the_default_profile() {
    check("default", &SolverSettings::DEFAULT, 0xacc0_0000);
}

#[test]
fn every_preset_round_trips_within_1e_13_m_in_the_paper_profile() {
    check("paper", &SolverSettings::PAPER, 0xacc1_0000);
}
