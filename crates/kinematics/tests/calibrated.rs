//! Calibrated arms on synthetic calibrations: every preset's chain with each joint origin and the
//! flange moved by up to 5 mm and turned by up to 0.01 rad (seeded), the size of a real factory
//! calibration and several times larger.
//!
//! The FK of every valid IK slot must reach the target within 1e-12 m and 1e-12 rad, the original
//! configuration must be among the valid slots for at least 99.9 % of random poses, and an
//! unperturbed chain must give the analytic model's answers. `URKIN_CALIBRATED_POSES` sets the
//! poses per model (default 2,000).

mod common;

use common::*;
use nalgebra::{Isometry3, Vector3};
use proptest::prelude::*;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{
    FlangeBatch, Geometry, IkSolutions, JointChain, RobotModel, SlotStatus, SolverSettings,
    WeightedDistance, algorithm2, least_motion, pose_distance, solve_flange_batch,
};

const TOLERANCE: f64 = 1e-12;
const MAX_OFFSET_M: f64 = 5e-3;
const MAX_TURN_RAD: f64 = 0.01;

fn poses_per_model() -> usize {
    std::env::var("URKIN_CALIBRATED_POSES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000)
}

/// A vector with uniformly random direction and length up to `max`.
fn random_vector(rng: &mut ChaCha8Rng, max: f64) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() <= 1.0 {
            return v * max;
        }
    }
}

fn perturbation(rng: &mut ChaCha8Rng, offset_scale: f64, turn_scale: f64) -> Isometry3<f64> {
    Isometry3::new(
        random_vector(rng, MAX_OFFSET_M * offset_scale),
        random_vector(rng, MAX_TURN_RAD * turn_scale),
    )
}

/// `nominal`'s chain with every origin and the flange perturbed (`scale` 1: up to 5 mm and 0.01
/// rad each).
fn perturbed_chain(nominal: &RobotModel, rng: &mut ChaCha8Rng, scale: f64) -> JointChain {
    let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let origins = exact.origins().map(|o| o * perturbation(rng, scale, scale));
    let flange = exact.flange_offset() * perturbation(rng, scale, scale);
    JointChain::new(origins, flange, *exact.signs()).unwrap()
}

fn with_chain(nominal: &RobotModel, chain: JointChain, seed: u64) -> RobotModel {
    nominal
        .clone()
        .with_calibration(chain, Some(format!("calib_{seed}")))
        .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", nominal.name()))
}

fn calibrated_at(nominal: &RobotModel, seed: u64, scale: f64) -> RobotModel {
    with_chain(
        nominal,
        perturbed_chain(nominal, &mut rng(seed), scale),
        seed,
    )
}

/// A calibration like a real CB3 UR5's (1.4 to 2.9 mm at the TCP, wrist axes 7 to 8.5 mrad
/// off): every origin moved by up to 1 mm and turned by up to 2 mrad, the origins of joints 5
/// and 6 and the flange turned by up to 10 mrad. The wrist's turns move the TCP little, so the
/// calibration's reach (and the fall-backs') is short while the table's q6 near the wrist
/// singularity is far off.
fn calibrated_at_the_wrist(nominal: &RobotModel, seed: u64) -> RobotModel {
    let mut rng = rng(seed);
    let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let mut origins = *exact.origins();
    for (j, o) in origins.iter_mut().enumerate() {
        *o *= perturbation(&mut rng, 0.2, if j >= 4 { 1.0 } else { 0.2 });
    }
    let flange = exact.flange_offset() * perturbation(&mut rng, 0.2, 1.0);
    with_chain(
        nominal,
        JointChain::new(origins, flange, *exact.signs()).unwrap(),
        seed,
    )
}

fn calibrated(nominal: &RobotModel, seed: u64) -> RobotModel {
    calibrated_at(nominal, seed, 1.0)
}

#[derive(Debug, Default)]
struct Tally {
    poses: usize,
    recovered: usize,
    max_position: f64,
    max_rotation: f64,
    not_converged: usize,
    relabelled: usize,
}

fn round_trips(model: &RobotModel, seed: u64, n: usize, tally: &mut Tally) {
    let mut rng = rng(seed);
    let settings = SolverSettings::DEFAULT;
    for _ in 0..n {
        let q = random_joints_within(&mut rng, model);
        let pose = model.forward(&q).unwrap();
        let solutions = model.inverse(&pose, &settings).unwrap();
        let mut recovered = false;
        for (slot, s) in solutions.valid() {
            let (dp, dr) = pose_distance(&pose, &model.forward(&s).unwrap());
            assert!(
                dp <= TOLERANCE && dr <= TOLERANCE,
                "{} slot {slot}: FK(IK) off by {dp:e} m, {dr:e} rad at q = {q:?}",
                model.name()
            );
            tally.max_position = tally.max_position.max(dp);
            tally.max_rotation = tally.max_rotation.max(dr);
            // A refined slot stays on its branch of the chain's own factors, but where two
            // solutions meet the factor's approximate surface on one side, the one nearer it is
            // put across (counted, and only that near).
            if model.branch_of(&s).slot() != slot {
                let (s3, s5, shoulder) = model.singular_factors(&s);
                let nearest = s3
                    .abs()
                    .min(s5.abs())
                    .min(shoulder.abs() / model.dh().characteristic_length());
                assert!(nearest < 0.1, "{} slot {slot} holds {s:?}", model.name());
                tally.relabelled += 1;
            }
            recovered |= same_mod_2pi(&s, &q, 1e-9);
        }
        tally.not_converged += solutions
            .slots
            .iter()
            .filter(|s| s.status == SlotStatus::NotConverged)
            .count();
        tally.poses += 1;
        tally.recovered += usize::from(recovered);
    }
}

/// Every preset, three calibrations each at `scale`; the tally over all of them.
fn round_trips_of_every_preset(scale: f64, seed_base: u64) -> Tally {
    let mut tally = Tally::default();
    for (i, nominal) in all_presets().iter().enumerate() {
        for k in 0..3 {
            let seed = seed_base + 1000 * i as u64 + k;
            let model = calibrated_at(nominal, seed, scale);
            assert_eq!(model.geometry(), Geometry::CalibratedChain);
            round_trips(&model, seed + 17, poses_per_model(), &mut tally);
        }
    }
    eprintln!(
        "calibrated round trips at scale {scale}: {} poses, original recovered {:.3} %, FK(IK) \
         at most {:e} m, {:e} rad, {} slots not converged, {} relabelled",
        tally.poses,
        100.0 * tally.recovered as f64 / tally.poses as f64,
        tally.max_position,
        tally.max_rotation,
        tally.not_converged,
        tally.relabelled
    );
    tally
}

/// The size of a real factory calibration (the nominal TCP about 1 to 3 mm off): up to 1 mm and
/// 2 mrad per joint origin.
#[test]
fn every_preset_with_a_factory_sized_calibration_solves_exactly_and_completely() {
    let tally = round_trips_of_every_preset(0.2, 0);
    assert!(
        tally.recovered as f64 >= 0.999 * tally.poses as f64,
        "{tally:?}"
    );
}

/// Five times that (up to 5 mm and 0.01 rad per joint origin). Most of the poses missed lie at
/// a near-wrist-singular pose where the chain has more than eight solutions
/// (docs/calibrated-arms.md).
#[test]
fn every_preset_with_a_large_calibration_solves_exactly_and_completely() {
    let tally = round_trips_of_every_preset(1.0, 500);
    assert!(
        tally.recovered as f64 >= 0.999 * tally.poses as f64,
        "{tally:?}"
    );
}

/// Near the wrist singularity the nearby table's q6 follows the calibration's error, and with it
/// the reach of a group: poses whose own branch the table finds out of reach, but the chain
/// reaches (docs/calibrated-arms.md, step 7), must still be solved.
#[test]
fn near_the_wrist_slots_out_of_the_tables_reach_are_found_on_the_chain() {
    let settings = SolverSettings::DEFAULT;
    let (mut poses, mut recovered) = (0, 0);
    for (i, nominal) in all_presets().iter().enumerate() {
        let model = calibrated_at_the_wrist(nominal, 700 + i as u64);
        let table = model.nominal();
        let mut rng = rng(900 + i as u64);
        for _ in 0..400 {
            let mut q = random_joints_within(&mut rng, &model);
            // q5 within 0.02 rad of the wrist singularity, on either side of 0 or pi.
            let dh_q5 = if rng.random_bool(0.5) {
                0.0
            } else {
                std::f64::consts::PI
            };
            let controller_zero = nominal.joint_map().from_dh(4, dh_q5);
            q[4] = urkin_kinematics::wrap_to_pi(controller_zero + rng.random_range(-0.02..0.02));
            let pose = model.forward(&q).unwrap();
            let own = model.branch_of(&q).slot();
            let table_slots = table.inverse(&pose, &settings).unwrap();
            if table_slots.slots[own].status != SlotStatus::OutOfReach {
                continue;
            }
            let solutions = model.inverse(&pose, &settings).unwrap();
            poses += 1;
            recovered += usize::from(solutions.valid().any(|(_, s)| same_mod_2pi(&s, &q, 1e-9)));
        }
    }
    eprintln!(
        "near the wrist, own branch out of the table's reach: {recovered} of {poses} recovered"
    );
    assert!(poses >= 50, "only {poses} such poses");
    // Measured: 13 of 848 lost, 29 without the search of step 7.
    assert!(
        (poses - recovered) as f64 <= 0.02 * poses as f64,
        "{recovered} of {poses}"
    );
}

#[test]
fn an_unperturbed_chain_gives_the_analytic_answers() {
    let settings = SolverSettings::DEFAULT;
    for nominal in all_presets() {
        let chain = JointChain::of_dh(nominal.dh(), nominal.joint_map());
        let model = nominal.clone().with_calibration(chain, None).unwrap();
        let mut rng = rng(7);
        for _ in 0..300 {
            let q = random_joints_within(&mut rng, &nominal);
            let pose = nominal.forward(&q).unwrap();
            let (dp, dr) = pose_distance(&pose, &model.forward(&q).unwrap());
            assert!(
                dp < 1e-14 && dr < 1e-14,
                "{}: FK {dp:e} m {dr:e} rad",
                nominal.name()
            );
            let analytic = nominal.inverse(&pose, &settings).unwrap();
            let refined = model.inverse(&pose, &settings).unwrap();
            for (a, r) in analytic.slots.iter().zip(&refined.slots) {
                assert_eq!(a.status, r.status, "{}", nominal.name());
                assert_eq!(a.duplicate_of, r.duplicate_of);
                match (a.joints, r.joints) {
                    (Some(x), Some(y)) => {
                        // Within 0.01 of a fold the calibrated IK takes one more Newton step
                        // (docs/calibrated-arms.md, step 8), and the angles are determined only
                        // to about the rounding over the factor: the two solvers round apart
                        // (measured: within 1e-11).
                        let (s3, _, shoulder) = nominal.singular_factors(&x);
                        let fold = s3
                            .abs()
                            .min(shoulder.abs() / nominal.dh().characteristic_length());
                        let tolerance = if fold < 0.01 { 1e-11 } else { 1e-12 };
                        assert!(same_mod_2pi(&x, &y, tolerance), "{x:?} {y:?}")
                    }
                    (None, None) => {}
                    other => panic!("{}: {other:?}", nominal.name()),
                }
            }
            let previous = random_joints_within(&mut rng, &nominal);
            let a1 = least_motion(
                &nominal,
                &analytic,
                &previous,
                &settings,
                &WeightedDistance::UNIT,
            );
            let r1 = least_motion(
                &model,
                &refined,
                &previous,
                &settings,
                &WeightedDistance::UNIT,
            );
            assert_eq!(a1.map(|s| s.slot), r1.map(|s| s.slot));
        }
    }
}

/// From the answer itself as the previous configuration, Algorithm 2 picks the answer and
/// Algorithm 1 agrees, except (rarely) near a singular surface, where the machine's decisions on
/// the nearby table may pick another solution; that is counted and bounded.
#[test]
fn algorithm_2_refines_its_pick_and_agrees_with_algorithm_1_from_the_answer() {
    let settings = SolverSettings::DEFAULT;
    let model = calibrated_at(&RobotModel::preset("ur5e").unwrap(), 42, 0.2);
    let mut rng = rng(43);
    let (mut found_answer, mut agreed) = (0, 0);
    let n = 1000;
    for _ in 0..n {
        let q = random_joints_within(&mut rng, &model);
        let target = model.flange_pose(&q).unwrap();
        let outcome = algorithm2(&model, &target, &q, &settings);
        assert!(!outcome.trace().is_empty());
        let Some(pick) = outcome.selected else {
            continue;
        };
        let (dp, dr) = pose_distance(
            &target.to_isometry(),
            &model.flange_pose(&pick.joints).unwrap().to_isometry(),
        );
        assert!(dp <= TOLERANCE && dr <= TOLERANCE, "{dp:e} m {dr:e} rad");
        found_answer += usize::from(same_mod_2pi(&pick.joints, &q, 1e-9));
        let solutions = model
            .inverse(&model.forward(&q).unwrap(), &settings)
            .unwrap();
        if let Some(a1) = least_motion(&model, &solutions, &q, &settings, &WeightedDistance::UNIT) {
            agreed += usize::from(a1.slot == pick.slot);
        }
    }
    eprintln!(
        "algorithm 2 on a calibrated ur5e: answer picked {found_answer} of {n}, agreed with algorithm 1 {agreed}"
    );
    assert!(found_answer >= n * 98 / 100, "{found_answer} of {n}");
    assert!(agreed >= n * 98 / 100, "{agreed} of {n}");
}

#[test]
fn batched_ik_of_a_calibrated_arm_equals_the_scalar_ik() {
    let settings = SolverSettings::DEFAULT;
    let model = calibrated(&RobotModel::preset("ur10e").unwrap(), 5);
    let mut rng = rng(6);
    let mut batch = FlangeBatch::new();
    for _ in 0..37 {
        let q = random_joints_within(&mut rng, &model);
        batch.push(&model.flange_pose(&q).unwrap());
    }
    let mut out: Vec<IkSolutions> = Vec::new();
    solve_flange_batch(&model, &batch, &settings, &mut out);
    for (i, solutions) in out.iter().enumerate() {
        let scalar = urkin_kinematics::solve_flange(&model, &batch.frame(i), &settings);
        assert_eq!(*solutions, scalar, "pose {i}");
    }
}

#[test]
fn the_jacobian_of_a_calibrated_arm_is_the_derivative_of_its_chain() {
    let model = calibrated(&RobotModel::preset("ur5e").unwrap(), 9);
    let nominal = model.nominal();
    let mut rng = rng(10);
    for _ in 0..50 {
        let q = random_joints(&mut rng, 3.0);
        let jacobian = model.jacobian(&q).unwrap();
        let h = 1e-7;
        for j in 0..6 {
            let (mut plus, mut minus) = (q, q);
            plus[j] += h;
            minus[j] -= h;
            let (a, b) = (
                model.forward(&plus).unwrap(),
                model.forward(&minus).unwrap(),
            );
            let velocity = (a.translation.vector - b.translation.vector) / (2.0 * h);
            let turn = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!((velocity - jacobian.fixed_view::<3, 1>(0, j)).norm() < 1e-6);
            assert!((turn - jacobian.fixed_view::<3, 1>(3, j)).norm() < 1e-6);
        }
        // It is not the nominal Jacobian: the calibration moves it by about its own size.
        let nominal_jacobian = nominal.jacobian(&q).unwrap();
        assert!((jacobian - nominal_jacobian).abs().max() > 1e-5);
        let report = model.singularity_report(&q).unwrap();
        assert!((report.det_numeric_m3 - jacobian.determinant()).abs() < 1e-15);
    }
}

#[test]
fn a_chain_far_from_its_table_is_refused_with_what_was_measured() {
    let nominal = RobotModel::preset("ur5e").unwrap();
    let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let mut origins = *exact.origins();
    // Joint 3's axis turned by 0.6 rad: no longer parallel to joint 2's.
    origins[2] *= Isometry3::new(Vector3::zeros(), Vector3::new(0.6, 0.0, 0.0));
    let chain = JointChain::new(origins, *exact.flange_offset(), *exact.signs()).unwrap();
    let error = nominal
        .with_calibration(chain, None)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("too far from the UR-type table ur5e"),
        "{error}"
    );
    assert!(error.contains("sampled configurations"), "{error}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Poses built from random joints of a randomly perturbed arm, calibrations up to the bound.
    #[test]
    fn random_calibrations_round_trip(seed in any::<u64>(), preset in 0usize..14, scale in 0.0f64..1.0) {
        let nominal = all_presets().swap_remove(preset % all_presets().len());
        let chain = perturbed_chain(&nominal, &mut rng(seed), scale);
        let model = nominal.with_calibration(chain, None).unwrap();
        let mut tally = Tally::default();
        round_trips(&model, seed ^ 0xabc, 50, &mut tally);
        prop_assert!(tally.recovered >= 47, "{tally:?}");
    }
}
