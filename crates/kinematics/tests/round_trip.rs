//! Round-trip properties over seeded random joint vectors, for every preset:
//! closed-form FK = DH product; every valid IK solution reproduces the pose; the original vector is
//! found whenever it is not within 1e-6 of a singularity; eq 46 = numeric det; Algorithm 2 agrees
//! with Algorithm 1 on whether a solution exists and picks one of its valid solutions.

mod common;

use common::*;
use urkin_kinematics::{DhAngles, flange_closed_form, flange_dh_product};
use urkin_kinematics::{RobotModel, SolverSettings, WeightedDistance, algorithm2, least_motion};
use urkin_kinematics::{det_closed_form, geometric_jacobian};

const SAMPLES: usize = 10_000;
const POSITION_TOL: f64 = 1e-12; // m
const ROTATION_TOL: f64 = 1e-12; // rad (rotation-matrix elements)
const SINGULAR_MARGIN: f64 = 1e-6;
const RECOVERY_TOL: f64 = 1e-7; // rad, per joint, modulo 2 pi

#[derive(Default, Debug)]
struct Stats {
    fk_max_dp: f64,
    fk_max_dr: f64,
    ik_max_dp: f64,
    ik_max_dr: f64,
    valid_solutions: usize,
    eligible: usize,
    recovered: usize,
    det_max_rel: f64,
    alg2_found: usize,
}

fn check_preset(model: &RobotModel, seed: u64, settings: &SolverSettings) -> Stats {
    let mut rng = rng(seed);
    let mut stats = Stats::default();
    let dh = model.dh();
    let det_scale = (dh.a2 * dh.a3).abs() * dh.characteristic_length();
    for _ in 0..SAMPLES {
        let q = random_joints_within(&mut rng, model);
        let previous = random_joints_within(&mut rng, model);

        // Two functions of the same DH table compared on one angle vector.
        let dh_q = DhAngles(q);
        let closed = flange_closed_form(dh, &dh_q).to_matrix();
        let product = flange_dh_product(dh, &dh_q);
        let (dp, dr) = pose_errors(&closed, &product);
        stats.fk_max_dp = stats.fk_max_dp.max(dp);
        stats.fk_max_dr = stats.fk_max_dr.max(dr);

        let pose = model.forward(&q).unwrap();
        let solutions = model.inverse(&pose, settings).unwrap();
        let mut recovered = false;
        for (slot, s) in solutions.valid() {
            assert_eq!(
                model.branch_of(&s).slot(),
                slot,
                "{}: the branch of slot {slot}'s joints is not slot {slot}",
                model.name()
            );
            let back = model.forward(&s).unwrap();
            let (dp, dr) = iso_errors(&pose, &back);
            stats.ik_max_dp = stats.ik_max_dp.max(dp);
            stats.ik_max_dr = stats.ik_max_dr.max(dr);
            stats.valid_solutions += 1;
            recovered |= same_mod_2pi(&s, &q, RECOVERY_TOL);
        }
        if !near_singular(model, &q, SINGULAR_MARGIN) {
            stats.eligible += 1;
            stats.recovered += usize::from(recovered);
            assert!(
                recovered,
                "{}: q = {q:?} not among the valid solutions {:?}",
                model.name(),
                solutions.slots
            );
        }

        let closed_det = det_closed_form(dh, &dh_q);
        let numeric_det = geometric_jacobian(dh, &dh_q).determinant();
        // LU's rounding is relative to the matrix norm, so the floor is eps-sized in those units.
        let rel = (closed_det - numeric_det).abs() / (closed_det.abs() + 1e-14 * det_scale);
        stats.det_max_rel = stats.det_max_rel.max(rel);

        let alg1 = least_motion(
            model,
            &solutions,
            &previous,
            settings,
            &WeightedDistance::UNIT,
        );
        let target = model.flange_target(&pose).unwrap();
        let alg2 = algorithm2(model, &target, &previous, settings);
        assert_eq!(
            alg1.is_some(),
            alg2.selected.is_some(),
            "{}: Algorithm 1 and 2 disagree on existence for q = {q:?}",
            model.name()
        );
        if let Some(chosen) = alg2.selected {
            stats.alg2_found += 1;
            let slot = &solutions.slots[chosen.slot];
            assert!(
                slot.is_valid(),
                "Algorithm 2 chose a slot Algorithm 1 rejects"
            );
            let placed = settings
                .angles
                .place_all(&slot.joints.unwrap(), &previous, model.limits())
                .unwrap();
            assert_eq!(
                placed, chosen.joints,
                "Algorithm 2's angles differ from the slot's"
            );
        }
    }
    stats
}

fn assert_stats(model: &RobotModel, profile: &str, stats: &Stats) {
    eprintln!(
        "{:>9} ({}): FK closed vs DH max {:.2e} m {:.2e}; IK round trip max {:.2e} m {:.2e} over {} \
         solutions; recovered {}/{}; det rel max {:.2e}; alg2 found {}",
        model.name(),
        profile,
        stats.fk_max_dp,
        stats.fk_max_dr,
        stats.ik_max_dp,
        stats.ik_max_dr,
        stats.valid_solutions,
        stats.recovered,
        stats.eligible,
        stats.det_max_rel,
        stats.alg2_found,
    );
    assert!(
        stats.fk_max_dp <= POSITION_TOL,
        "FK position mismatch {}",
        stats.fk_max_dp
    );
    assert!(
        stats.fk_max_dr <= ROTATION_TOL,
        "FK rotation mismatch {}",
        stats.fk_max_dr
    );
    assert!(
        stats.ik_max_dp <= POSITION_TOL,
        "IK position error {}",
        stats.ik_max_dp
    );
    assert!(
        stats.ik_max_dr <= ROTATION_TOL,
        "IK rotation error {}",
        stats.ik_max_dr
    );
    assert!(
        stats.det_max_rel <= 1e-9,
        "eq 46 differs from numeric det: {}",
        stats.det_max_rel
    );
    assert!(
        stats.eligible > SAMPLES * 9 / 10,
        "too few non-singular samples"
    );
    assert_eq!(stats.recovered, stats.eligible);
}

#[test]
fn every_preset_round_trips_in_the_default_profile() {
    for (i, model) in all_presets().iter().enumerate() {
        let stats = check_preset(model, 0x5eed_0000 + i as u64, &SolverSettings::DEFAULT);
        assert_stats(model, "default", &stats);
    }
}

#[test]
fn every_preset_round_trips_in_the_paper_profile() {
    for (i, model) in all_presets().iter().enumerate() {
        let stats = check_preset(model, 0xfeed_0000 + i as u64, &SolverSettings::PAPER);
        assert_stats(model, "paper", &stats);
    }
}
