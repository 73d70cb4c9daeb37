//! The bodies of the fuzz targets, shared by `fuzz_targets/*.rs` (libFuzzer) and the corpus
//! replay test of the normal suite (`crates/cli/tests/fuzz_corpus.rs`), so both run the same
//! checks. Each returns normally for any input; a panic is the finding.

#![allow(dead_code)]

use std::f64::consts::PI;

use nalgebra::{Isometry3, Vector3};
use urkin_kinematics::{JointChain, RobotModel, SLOT_COUNT, SolverSettings, pose_distance};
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
        self.bounded(scale)
    }

    /// A value in about [-scale, scale], never a special one.
    fn bounded(&mut self, scale: f64) -> f64 {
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

    /// An IK target: a reachable pose (FK of arbitrary joints; `None` where those are refused)
    /// or a pose with no checks.
    fn target(&mut self, robot: &RobotModel) -> Option<Isometry3<f64>> {
        if self.byte().is_multiple_of(2) {
            robot.forward(&self.joints()).ok()
        } else {
            Some(self.pose())
        }
    }
}

/// IK on a pose near or beyond the workspace: no panic, and every valid slot's FK lands on the
/// target within 1e-12 m and 1e-12 rad.
pub fn ik(data: &[u8]) {
    let mut n = Numbers(data);
    let robot = RobotModel::preset(ROBOTS[n.byte() as usize % ROBOTS.len()]).expect("preset");
    let Some(target) = n.target(&robot) else {
        return;
    };
    let Ok(solutions) = robot.inverse(&target, &SolverSettings::DEFAULT) else {
        return;
    };
    assert_eq!(solutions.slots.len(), SLOT_COUNT);
    for (slot, q) in solutions.valid() {
        assert_reaches(&robot, &q, &target, &format!("slot {slot}"));
    }
}

/// Asserts that `q` reaches `target` on `robot` within 1e-12 m and 1e-12 rad.
fn assert_reaches(robot: &RobotModel, q: &[f64; 6], target: &Isometry3<f64>, what: &str) {
    let reached = robot
        .forward(q)
        .expect("a valid answer's joints are finite");
    let (dp, dr) = pose_distance(&reached, target);
    assert!(dp <= 1e-12 && dr <= 1e-12, "{what}: {dp:e} m, {dr:e} rad");
}

/// `nominal` calibrated: its exact chain with every joint origin and the flange moved and turned
/// by amounts the bytes choose, from a tenth of a millimetre to beyond what the seeds converge
/// from; `None` where the chain is refused (too far from UR-type), as it must be with an error.
fn calibrated(n: &mut Numbers, nominal: RobotModel) -> Option<RobotModel> {
    // Up to 0.1 mm and 0.2 mrad per origin, 1 mm and 2 mrad, 5 mm and 10 mrad (the size the
    // tests promise completeness for), 20 mm and 40 mrad (often refused).
    let (metres, radians) =
        [(1e-4, 2e-4), (1e-3, 2e-3), (5e-3, 1e-2), (2e-2, 4e-2)][n.byte() as usize % 4];
    let moved = |n: &mut Numbers, origin: &Isometry3<f64>| {
        let shift = Vector3::new(n.bounded(metres), n.bounded(metres), n.bounded(metres));
        let turn = Vector3::new(n.bounded(radians), n.bounded(radians), n.bounded(radians));
        origin * Isometry3::new(shift, turn)
    };
    let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let mut origins = *exact.origins();
    for origin in &mut origins {
        *origin = moved(n, origin);
    }
    let flange = moved(n, exact.flange_offset());
    let chain = JointChain::new(origins, flange, *exact.signs()).ok()?;
    nominal.with_calibration(chain, None).ok()
}

/// A calibrated arm ([`calibrated`]), then IK, Algorithm 1 and Algorithm 2 on poses near or
/// beyond its workspace: no panic; every valid slot and every pick lands on the target within
/// 1e-12 m and 1e-12 rad; the singularity report of arbitrary joints has ordered, finite
/// singular values.
pub fn calibrated_ik(data: &[u8]) {
    let mut n = Numbers(data);
    let nominal = RobotModel::preset(ROBOTS[n.byte() as usize % ROBOTS.len()]).expect("preset");
    let Some(robot) = calibrated(&mut n, nominal) else {
        return;
    };
    let settings = SolverSettings::DEFAULT;
    // Several poses per arm: building one runs its IK check on 256 configurations.
    for _ in 0..4 {
        let Some(target) = n.target(&robot) else {
            continue;
        };
        let previous = n.joints();
        if let Ok(report) = robot.singularity_report(&previous) {
            // The chain's Jacobian, numerically: its singular values are ordered and finite.
            let (low, high) = (report.sigma_min, report.sigma_max);
            assert!(
                0.0 <= low && low <= high && high.is_finite(),
                "sigma {low} .. {high}"
            );
        }
        if let Ok(solutions) = robot.inverse(&target, &settings) {
            for (slot, q) in solutions.valid() {
                assert_reaches(&robot, &q, &target, &format!("slot {slot}"));
            }
        }
        let picks = [
            (
                "Algorithm 1",
                robot.select_algorithm1(&target, &previous, &settings),
            ),
            (
                "Algorithm 2",
                robot.select_algorithm2(&target, &previous, &settings),
            ),
        ];
        for (what, pick) in picks {
            if let Ok(Some(selected)) = pick.map(|s| s.selected) {
                assert_reaches(&robot, &selected.joints, &target, what);
            }
        }
    }
}

/// Planning one to three segments of any kind from arbitrary numbers, on a preset or a
/// calibrated arm ([`calibrated`]): no panic; a plan that succeeds holds finite joints within
/// the limits.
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
    // The bytes left, if any, may calibrate the arm (short inputs plan on the preset itself).
    let model = if n.byte() % 2 == 1 {
        let Some(calibrated) = calibrated(&mut n, model) else {
            return;
        };
        calibrated
    } else {
        model
    };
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
