//! The bodies of the fuzz targets, shared by `fuzz_targets/*.rs` (libFuzzer) and the corpus
//! replay test of the normal suite (`crates/cli/tests/fuzz_corpus.rs`), so both run the same
//! checks. Each returns normally for any input; a panic is the finding.

#![allow(dead_code)]

use std::f64::consts::PI;

use nalgebra::{Isometry3, Vector3};
use urkin_kinematics::{RobotModel, SLOT_COUNT, SolverSettings, pose_distance};
use urkin_planner::{PathDefinition, PlanSettings, PtpTarget, Segment, SegmentKind, Strategy};

/// Presets the numeric targets pick from: a UR, a Techman and an AUBO arm (three joint maps).
const ROBOTS: [&str; 3] = ["ur5e", "tm5-900", "aubo-i5"];

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

fn preset(name: &str) -> Result<RobotModel, String> {
    RobotModel::preset(name).map_err(|e| e.to_string())
}

pub fn model_toml(data: &[u8]) {
    if let Some(text) = text(data) {
        let _ = urkin_formats::parse_toml_model(text, "fuzz");
    }
}

pub fn model_yaml(data: &[u8]) {
    if let Some(text) = text(data) {
        let _ = urkin_formats::parse_ur_kinematics_yaml(text, "fuzz");
    }
}

pub fn path_file(data: &[u8]) {
    if let Some(text) = text(data) {
        let _ = urkin_formats::parse_path_file(text, preset);
    }
}

pub fn experiment(data: &[u8]) {
    if let Some(text) = text(data) {
        let _ = urkin_formats::parse_experiment(text, preset);
    }
}

pub fn report_set(data: &[u8]) {
    if let Some(text) = text(data) {
        let _ = urkin_formats::parse_report_set(text, &preset);
    }
}

/// A shard manifest as `urkin merge` reads it, from a directory holding only that file.
pub fn manifest(data: &[u8]) {
    let dir = std::env::temp_dir().join(format!("urkin-fuzz-manifest-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    std::fs::write(dir.join("run.shard-1-of-1.json"), data).expect("manifest file");
    let _ = urkin_analysis::merge::shard_manifests(&dir);
}

/// Numbers decoded from fuzz bytes: mostly moderate values, with IEEE special values and
/// extremes on purpose, so that every validation path is reached.
struct Numbers<'a>(&'a [u8]);

impl Numbers<'_> {
    fn byte(&mut self) -> u8 {
        let (first, rest) = self.0.split_first().unwrap_or((&0, &[]));
        self.0 = rest;
        *first
    }

    /// A value in about [-scale, scale], or one of the special values.
    fn next(&mut self, scale: f64) -> f64 {
        const SPECIAL: [f64; 8] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1e300,
            -1e300,
            1e-300,
        ];
        let code = self.byte();
        if code < SPECIAL.len() as u8 {
            return SPECIAL[code as usize];
        }
        let raw = i16::from_le_bytes([self.byte(), self.byte()]);
        f64::from(raw) / 32768.0 * scale
    }

    fn joints(&mut self) -> [f64; 6] {
        std::array::from_fn(|_| self.next(2.0 * PI))
    }

    /// A pose with no checks: NaN and non-unit rotations are the callee's to refuse.
    fn pose(&mut self) -> Isometry3<f64> {
        let t = Vector3::new(self.next(1.5), self.next(1.5), self.next(1.5));
        let r = Vector3::new(self.next(PI), self.next(PI), self.next(PI));
        Isometry3::new(t, r)
    }
}

/// IK on a pose near or beyond the workspace: no panic, and every valid slot's FK lands on the
/// target within 1e-12 m and 1e-12 rad.
pub fn ik(data: &[u8]) {
    let mut n = Numbers(data);
    let robot = RobotModel::preset(ROBOTS[n.byte() as usize % ROBOTS.len()]).expect("preset");
    let target = if n.byte().is_multiple_of(2) {
        // A reachable pose: FK of arbitrary joints.
        match robot.forward(&n.joints()) {
            Ok(pose) => pose,
            Err(_) => return,
        }
    } else {
        n.pose()
    };
    let Ok(solutions) = robot.inverse(&target, &SolverSettings::DEFAULT) else {
        return;
    };
    assert_eq!(solutions.slots.len(), SLOT_COUNT);
    for (slot, q) in solutions.valid() {
        let reached = robot.forward(&q).expect("a valid slot's joints are finite");
        let (dp, dr) = pose_distance(&reached, &target);
        assert!(
            dp <= 1e-12 && dr <= 1e-12,
            "slot {slot}: {dp:e} m, {dr:e} rad"
        );
    }
}

/// Planning one to three segments of any kind from arbitrary numbers: no panic; a plan that
/// succeeds holds finite joints within the limits.
pub fn plan(data: &[u8]) {
    let mut n = Numbers(data);
    let model = RobotModel::preset(ROBOTS[n.byte() as usize % ROBOTS.len()]).expect("preset");
    let strategy = [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal][n.byte() as usize % 3];
    let start = n.joints();
    let count = 1 + n.byte() as usize % 3;
    let segments = (0..count)
        .map(|_| {
            let kind = match n.byte() % 4 {
                0 => SegmentKind::Ptp(PtpTarget::Joints(n.joints())),
                1 => SegmentKind::Ptp(PtpTarget::Pose(n.pose())),
                2 => SegmentKind::Lin(n.pose()),
                _ => SegmentKind::Circ {
                    via: n.pose(),
                    end: n.pose(),
                },
            };
            let cap =
                |n: &mut Numbers, scale: f64| (n.byte().is_multiple_of(2)).then(|| n.next(scale));
            Segment {
                kind,
                max_linear_speed: cap(&mut n, 2.0),
                max_angular_speed: cap(&mut n, 6.0),
            }
        })
        .collect();
    let def = PathDefinition {
        model,
        start,
        segments,
    };
    let mut settings = PlanSettings::defaults_for(&def.model);
    settings.strategy = strategy;
    if let Ok(plan) = urkin_planner::plan(&def, &settings) {
        let limits = def.model.limits();
        for s in &plan.trajectory.samples {
            for (j, q) in s.q.iter().enumerate() {
                assert!(
                    q.is_finite() && limits.contains(j, *q),
                    "joint {} = {q}",
                    j + 1
                );
            }
        }
    }
}
