//! The batched solver against the scalar one: identical statuses, duplicates, branches and
//! shoulder terms, joints within 1e-12 rad (in fact bit-identical, signs of zeros included), for random, near-singular,
//! exactly singular and unreachable poses, several presets, both profiles and every batch length.

mod common;

use std::f64::consts::PI;

use common::*;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use urkin_kinematics::{
    FlangeBatch, FlangeFrame, IkSolutions, JointLimits, RobotModel, SolverSettings,
    solve_flange_batch,
};
use urkin_kinematics::{solve_flange, solve_flange_into};

const JOINT_TOL: f64 = 1e-12;

fn assert_same(model: &RobotModel, batch: &IkSolutions, scalar: &IkSolutions, what: &str) {
    for (i, (b, s)) in batch.slots.iter().zip(&scalar.slots).enumerate() {
        let context = format!(
            "{} {what}, slot {i}: batch {b:?}, scalar {s:?}",
            model.name()
        );
        assert_eq!(b.branch, s.branch, "{context}");
        assert_eq!(b.status, s.status, "{context}");
        assert_eq!(b.duplicate_of, s.duplicate_of, "{context}");
        assert_eq!(
            b.shoulder_term.map(f64::to_bits),
            s.shoulder_term.map(f64::to_bits),
            "{context}"
        );
        match (b.joints, s.joints) {
            (Some(qb), Some(qs)) => {
                for (x, y) in qb.iter().zip(&qs) {
                    assert!((x - y).abs() <= JOINT_TOL, "{context}");
                    // Stronger than the requirement: the same arithmetic, lane by lane.
                    assert_eq!(x.to_bits(), y.to_bits(), "{context}");
                }
            }
            (None, None) => {}
            _ => panic!("joints determined in one only: {context}"),
        }
    }
    assert_eq!(batch, scalar, "{} {what}", model.name());
}

fn compare(model: &RobotModel, settings: &SolverSettings, frames: &[FlangeFrame], what: &str) {
    let batch = FlangeBatch::from_frames(frames);
    // Stale results in `out` (of other poses), which the solver must overwrite, and fewer of
    // them than poses, so that it also grows the vector.
    let mut out: Vec<_> = frames
        .iter()
        .rev()
        .take(frames.len() / 2 + 1)
        .map(|f| solve_flange(model, f, settings))
        .collect();
    solve_flange_batch(model, &batch, settings, &mut out);
    assert_eq!(out.len(), frames.len());
    // The in-place scalar solver, over a value left from another pose, agrees too.
    let mut reused = solve_flange(model, &frames[frames.len() - 1], settings);
    for (k, (b, frame)) in out.iter().zip(frames).enumerate() {
        assert_same(
            model,
            b,
            &solve_flange(model, frame, settings),
            &format!("{what} #{k}"),
        );
        solve_flange_into(model, frame, settings, &mut reused);
        assert_eq!(
            &reused,
            b,
            "{} {what} #{k}: solve_flange_into",
            model.name()
        );
    }
}

/// Joint vectors on or next to each singularity family, and ordinary ones.
fn special_joints(model: &RobotModel, rng: &mut rand_chacha::ChaCha8Rng, k: usize) -> [f64; 6] {
    let dh = *model.dh();
    let mut q = random_joints(rng, PI);
    let tiny = [0.0, 1e-13, 1e-9, 1e-7, 1e-6, 1e-3][k % 6];
    match (k / 6) % 5 {
        0 => {}
        1 => q[4] = if k.is_multiple_of(2) { tiny } else { PI - tiny },
        2 => q[2] = if k.is_multiple_of(2) { tiny } else { PI - tiny },
        3 => {
            let s234 = -(dh.a2 * q[1].cos() + dh.a3 * (q[1] + q[2]).cos()) / dh.d5;
            if s234.abs() <= 1.0 {
                q[3] = s234.asin() - q[1] - q[2] + tiny;
            }
        }
        _ => {
            // UR's ready-like pose family: c5 = 0, s6 = 0.
            q[4] = -PI / 2.0;
            q[5] = 0.0;
        }
    }
    q
}

fn frames_for(model: &RobotModel, seed: u64, n: usize) -> Vec<FlangeFrame> {
    let mut rng = rng(seed);
    let mut frames = Vec::with_capacity(n);
    for k in 0..n {
        let pose = if k % 7 == 6 {
            // Random poses, many of them unreachable or partly out of reach.
            random_pose(&mut rng, 1.5)
        } else {
            model.forward(&special_joints(model, &mut rng, k)).unwrap()
        };
        frames.push(model.flange_target(&pose).unwrap());
    }
    frames
}

#[test]
fn batch_equals_scalar_on_special_and_random_poses_for_every_preset_and_profile() {
    for (i, model) in all_presets().iter().enumerate() {
        let frames = frames_for(model, 0xba7c_0000 + i as u64, 3_000);
        for (name, settings) in [
            ("default", SolverSettings::DEFAULT),
            ("paper", SolverSettings::PAPER),
        ] {
            compare(model, &settings, &frames, name);
        }
    }
}

#[test]
fn every_batch_length_gives_one_result_per_pose() {
    let model = RobotModel::preset("ur5e").unwrap();
    let frames = frames_for(&model, 7, 40);
    for n in [1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 40] {
        compare(
            &model,
            &SolverSettings::DEFAULT,
            &frames[..n],
            &format!("n = {n}"),
        );
    }
    let mut out = vec![solve_flange(&model, &frames[0], &SolverSettings::DEFAULT)];
    solve_flange_batch(
        &model,
        &FlangeBatch::new(),
        &SolverSettings::DEFAULT,
        &mut out,
    );
    assert!(out.is_empty(), "the output is cleared");
    // More stale results than poses: the rest are dropped.
    let settings = SolverSettings::DEFAULT;
    let mut out: Vec<_> = frames
        .iter()
        .rev()
        .map(|f| solve_flange(&model, f, &settings))
        .collect();
    for n in [17, 5, 1] {
        solve_flange_batch(
            &model,
            &FlangeBatch::from_frames(&frames[..n]),
            &settings,
            &mut out,
        );
        let scalar: Vec<_> = frames[..n]
            .iter()
            .map(|f| solve_flange(&model, f, &settings))
            .collect();
        assert_eq!(out, scalar, "n = {n} over longer stale output");
    }
}

#[test]
fn narrow_limits_and_unreachable_targets_agree() {
    let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    limits.lower = [-0.5, -3.0, -2.0, -6.0, -1.0, -0.2];
    limits.upper = [0.5, 0.0, 2.5, 6.0, 1.5, 4.0];
    let ur5e = RobotModel::preset("ur5e").unwrap();
    let narrow = RobotModel::new("narrow", *ur5e.dh(), limits).unwrap();
    let frames = frames_for(&narrow, 99, 2_000);
    compare(
        &narrow,
        &SolverSettings::DEFAULT,
        &frames,
        "narrow, default",
    );
    compare(&narrow, &SolverSettings::PAPER, &frames, "narrow, paper");
    let far: Vec<FlangeFrame> = (0..20)
        .map(|k| {
            let p = Vector3::new(3.0, f64::from(k) * 0.1, 0.0);
            FlangeFrame::from_isometry(&Isometry3::from_parts(
                Translation3::from(p),
                UnitQuaternion::identity(),
            ))
        })
        .collect();
    compare(&ur5e, &SolverSettings::DEFAULT, &far, "far");
}

#[test]
fn batch_builders_agree() {
    let model = RobotModel::preset("ur10").unwrap();
    let frames = frames_for(&model, 3, 10);
    let a = FlangeBatch::from_frames(&frames);
    let b: FlangeBatch = frames.iter().copied().collect();
    let c = FlangeBatch::from(frames.as_slice());
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(a.len(), 10);
    for (i, f) in frames.iter().enumerate() {
        assert_eq!(a.frame(i), *f);
        assert_eq!(a.rotation(1, 2)[i], f.rotation[(1, 2)]);
    }
    let mut d = a.clone();
    d.clear();
    assert!(d.is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn batch_equals_scalar_for_arbitrary_joint_batches(
        joints in prop::collection::vec(prop::array::uniform6(-PI..PI), 1..40),
        preset in 0usize..10,
        paper in any::<bool>(),
    ) {
        let model = &all_presets()[preset];
        let settings = if paper { SolverSettings::PAPER } else { SolverSettings::DEFAULT };
        let frames: Vec<FlangeFrame> = joints
            .iter()
            .map(|q| model.flange_target(&model.forward(q).unwrap()).unwrap())
            .collect();
        compare(model, &settings, &frames, "proptest");
    }
}
