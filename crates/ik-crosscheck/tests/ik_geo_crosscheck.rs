//! Cross-check of urkin's analytic IK against the independent `ik-geo` crate (0.1.2), an
//! implementation of IK-Geo (Elias and Wen): product-of-exponentials kinematics solved by
//! geometric subproblems (`three_parallel_two_intersecting` for UR-type arms).
//!
//! The two libraries describe the arm differently (standard DH frames versus POE axes and
//! points, each with its own base frame, flange frame and zero pose), so nothing is compared slot
//! by slot: poses are compared through a constant change of frames, and IK results as *sets* of
//! joint vectors modulo 2 pi.
//!
//! # The mapping for ik-geo's own UR5 (test A)
//!
//! `ik_geo::robot::ur5()` has, at q = 0 (POE, `h` the axes, `p` the link vectors):
//!
//! | joint | axis  | point on the axis (sum of p)          |
//! |-------|-------|---------------------------------------|
//! | 1     | +z    | (0, 0, 0.089159)                      |
//! | 2     | +y    | (0, 0.1358, 0.089159)                 |
//! | 3     | +y    | (0.425, 0.0161, 0.089159)             |
//! | 4     | +y    | (0.8172, 0.0161, 0.089159)            |
//! | 5     | -z    | (0.8172, 0.1091, 0.089159)            |
//! | 6     | +y    | (0.8172, 0.1091, -0.005441)           |
//! | tool  |       | (0.8172, 0.1914, -0.005441), R = I    |
//!
//! urkin's DH chain at q = 0 with UR's signs (`a2, a3 < 0`) puts the frame origins at
//! `(0,0,d1)`, `(a2,0,d1)`, `(a2+a3,0,d1)`, `(a2+a3,-d4,d1)`, `(a2+a3,-d4,d1-d5)` and the flange at
//! `(a2+a3, -d4-d6, d1-d5)`, with axis 1 = +z, axes 2-4 = -y, axis 5 = -z, axis 6 = -y and flange
//! rotation `R6(0) = Rx(pi/2)`. Rotating ik-geo's picture by `B = Rz(pi)` (x -> -x, y -> -y)
//! reproduces this exactly with
//!
//! `d1 = 0.089159, a2 = -0.425, a3 = -0.3922, d4 = 0.1358 - 0.1197 + 0.093 = 0.1091,
//!  d5 = 0.0946, d6 = 0.0823`,
//!
//! every axis pointing the same way (so `q_urkin = q_ikgeo`, signs all +1, no offsets), and
//! `R_urkin(q) = B R_ikgeo(q) T`, `p_urkin(q) = B p_ikgeo(q)` with the constant tool rotation
//! `T = B^T R6(0)`.
//!
//! A second, equally valid description keeps ik-geo's base (B = I) and uses the paper's positive
//! `a2, a3` with *negative* `d4 = -0.1091`, `d6 = -0.0823`: then axes 2, 3, 4 and 6 point the other
//! way, so `q_urkin = (q1, -q2, -q3, -q4, q5, -q6)`, and `T = R6(0)`. Test A runs both, the second
//! one exercising urkin with negative offsets.
//!
//! Both mappings are verified numerically (FK agreement to 1e-12 on random joint vectors) before
//! any IK is compared.
//!
//! # urkin presets through ik-geo's generic solver (test B)
//!
//! From urkin's DH frames at q = 0: axis i = z column of frame i-1, point on axis i = origin of
//! frame i-1, so `p_0 = o_0`, `p_i = o_i - o_{i-1}` and the tool vector `p_6 = o_6 - o_5`. Joint i
//! of the POE chain then turns exactly like DH joint i (same axis, same sign, same zero), so
//! `q_ikgeo = q_urkin`, B = I and `T = R6(0)` (ik-geo's end-effector rotation is the identity at
//! q = 0). The solver's structural assumptions (axes 2-4 parallel, axes 5 and 6 intersecting at
//! the end of `p_5`, so `p_5` is along axis 5) are checked before use.

use std::f64::consts::{PI, TAU};

use ik_geo::inverse_kinematics::auxiliary::Kinematics;
use ik_geo::nalgebra as na32;
use ik_geo::robot::IKSolver;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::fk::dh_frames;
use urkin_kinematics::{DhParameters, JointLimits, Joints, Margins, RobotModel, SolverSettings};

// ---------------------------------------------------------------------------------------------
// Tolerances
// ---------------------------------------------------------------------------------------------

/// FK of the two descriptions, mapped through the constant frames (m, and rotation-matrix
/// entries). Both are a handful of well-conditioned products of metre-sized numbers, so they agree
/// to a few ulps (~1e-16); 1e-12 leaves four orders of margin and still catches any wrong length,
/// sign or frame (those show up at the 1e-3 level or more).
const FK_MAP_TOL: f64 = 1e-12;

/// An IK solution must reproduce its target through its own library's FK to this (m, and
/// rotation-matrix entries). Away from singularities (margins >= `SINGULAR_MARGIN`) an exact
/// analytic solution is backward stable: the residual is rounding, ~1e-15. 1e-10 is five orders
/// above that and far below anything a wrong branch would give.
const POSE_TOL: f64 = 1e-10;

/// Two joint vectors are "the same solution" when every joint agrees to this, modulo 2 pi (rad).
/// Forward error of an exact solution is about eps / (margin to the nearest singularity); with
/// margins >= 1e-6 that is <= ~1e-10, and typical random samples give ~1e-14. Distinct solutions
/// of a regular pose differ by O(1) rad, so 1e-9 cannot pair the wrong ones.
const MATCH_TOL: f64 = 1e-9;

/// Samples whose joint vector (or any solution found, by either library) lies within this
/// dimensionless margin (`Margins::of`: |s5|, |s3|, |shoulder term| / L) of a singularity are not
/// set-compared: there solutions merge, accuracy degrades like eps / margin and the two libraries'
/// different rejection rules (urkin's 1e-12 thresholds, ik-geo's least-squares tests) legitimately
/// disagree on whether a nearly double root is one solution or two.
const SINGULAR_MARGIN: f64 = 1e-6;

// ---------------------------------------------------------------------------------------------
// Frames and conversions (ik-geo uses nalgebra 0.32, urkin 0.35: convert through plain numbers)
// ---------------------------------------------------------------------------------------------

/// A rigid pose as a rotation matrix and a translation, in nalgebra 0.35 types.
#[derive(Debug, Clone, Copy)]
struct Frame {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

impl Frame {
    fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        Frame {
            r: iso.rotation.to_rotation_matrix().into_inner(),
            p: iso.translation.vector,
        }
    }

    fn to_isometry(self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.p),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r)),
        )
    }

    fn from_geo(r: &na32::Matrix3<f64>, p: &na32::Vector3<f64>) -> Frame {
        Frame {
            r: Matrix3::from_fn(|i, j| r[(i, j)]),
            p: Vector3::new(p[0], p[1], p[2]),
        }
    }

    fn geo_rotation(&self) -> na32::Matrix3<f64> {
        na32::Matrix3::from_fn(|i, j| self.r[(i, j)])
    }

    fn geo_translation(&self) -> na32::Vector3<f64> {
        na32::Vector3::new(self.p[0], self.p[1], self.p[2])
    }

    /// (max |dp| in m, max |dR_ij|) between two poses.
    fn error(&self, other: &Frame) -> (f64, f64) {
        (
            (self.p - other.p).abs().max(),
            (self.r - other.r).abs().max(),
        )
    }
}

/// Rotation matrix from rows.
fn rows(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

/// Difference of two angles modulo 2 pi, in [0, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Largest per-joint difference modulo 2 pi.
fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| angle_diff(*x, *y))
        .fold(0.0, f64::max)
}

fn smallest_margin(model: &RobotModel, q: &Joints) -> f64 {
    let m = Margins::of(model, q);
    m.wrist.min(m.elbow).min(m.shoulder)
}

fn random_joints(rng: &mut ChaCha8Rng) -> Joints {
    std::array::from_fn(|_| rng.random_range(-PI..PI))
}

// ---------------------------------------------------------------------------------------------
// The ik-geo side
// ---------------------------------------------------------------------------------------------

/// What the cross-check needs from an ik-geo arm, in its own frames and joint convention.
trait GeoArm {
    fn geo_fk(&self, q: &Joints) -> Frame;
    /// Every candidate ik-geo returns, with its least-squares flag.
    fn geo_ik(&self, target: &Frame) -> Vec<(Joints, bool)>;
}

fn joints_from_geo(q: &na32::Vector6<f64>) -> Joints {
    std::array::from_fn(|i| q[i])
}

/// `ik_geo::robot::Robot` (test A: the crate's own `ur5()`).
impl GeoArm for ik_geo::robot::Robot {
    fn geo_fk(&self, q: &Joints) -> Frame {
        let (r, p) = self.fk(q);
        Frame::from_geo(&r, &p)
    }

    fn geo_ik(&self, target: &Frame) -> Vec<(Joints, bool)> {
        self.ik(target.geo_rotation(), target.geo_translation())
            .iter()
            .map(|(q, ls)| (joints_from_geo(q), *ls))
            .collect()
    }
}

/// A POE description fed straight to `ik_geo::inverse_kinematics::three_parallel_two_intersecting`
/// (test B).
struct GeoKinematics(Kinematics<6, 7>);

impl GeoArm for GeoKinematics {
    fn geo_fk(&self, q: &Joints) -> Frame {
        let (r, p) = self.0.forward_kinematics(&na32::Vector6::from_row_slice(q));
        Frame::from_geo(&r, &p)
    }

    fn geo_ik(&self, target: &Frame) -> Vec<(Joints, bool)> {
        let (qs, ls) = ik_geo::inverse_kinematics::three_parallel_two_intersecting(
            &target.geo_rotation(),
            &target.geo_translation(),
            &self.0,
        );
        assert_eq!(qs.len(), ls.len());
        qs.iter().zip(ls).map(|(q, l)| (joints_from_geo(q), l)).collect()
    }
}

/// ik-geo's POE description of a urkin model, from its DH frames at q = 0 (see the module docs).
fn geo_kinematics_of(model: &RobotModel) -> GeoKinematics {
    let frames = dh_frames(model.dh(), &[0.0; 6]);
    let origin = |i: usize| -> Vector3<f64> { frames[i].fixed_view::<3, 1>(0, 3).into_owned() };
    let z_axis = |i: usize| -> Vector3<f64> { frames[i].fixed_view::<3, 1>(0, 2).into_owned() };

    let h: [Vector3<f64>; 6] = std::array::from_fn(z_axis);
    let mut p = [Vector3::zeros(); 7];
    p[0] = origin(0);
    for (i, pi) in p.iter_mut().enumerate().skip(1) {
        *pi = origin(i) - origin(i - 1);
    }

    // The decomposition's assumptions, checked rather than trusted.
    for i in [2, 3] {
        assert!(
            (h[i] - h[1]).norm() < 1e-15,
            "{}: axes 2-4 not parallel",
            model.name()
        );
    }
    assert!(
        p[5].cross(&h[4]).norm() < 1e-15,
        "{}: p5 must lie along axis 5 (axes 5 and 6 meet at its end)",
        model.name()
    );
    assert!(
        h[4].dot(&h[5]).abs() < 1e-15 && h[1].dot(&h[4]).abs() < 1e-15,
        "{}: expected axis 5 perpendicular to axes 2 and 6",
        model.name()
    );

    let mut kin = Kinematics::<6, 7>::new();
    kin.h = na32::Matrix3x6::from_fn(|r, c| h[c][r]);
    kin.p = na32::SMatrix::<f64, 3, 7>::from_fn(|r, c| p[c][r]);
    GeoKinematics(kin)
}

// ---------------------------------------------------------------------------------------------
// The mapping between the two descriptions
// ---------------------------------------------------------------------------------------------

/// `R_urkin = base * R_geo * tool`, `p_urkin = base * p_geo`, `q_urkin_i = sign_i * q_geo_i`.
#[derive(Debug, Clone, Copy)]
struct Mapping {
    base: Matrix3<f64>,
    tool: Matrix3<f64>,
    sign: [f64; 6],
}

impl Mapping {
    fn to_urkin_joints(&self, q_geo: &Joints) -> Joints {
        std::array::from_fn(|i| self.sign[i] * q_geo[i])
    }

    fn to_geo_joints(&self, q_urkin: &Joints) -> Joints {
        // Signs are +-1, so the map is its own inverse.
        self.to_urkin_joints(q_urkin)
    }

    fn to_urkin_frame(&self, f: &Frame) -> Frame {
        Frame {
            r: self.base * f.r * self.tool,
            p: self.base * f.p,
        }
    }

    fn to_geo_frame(&self, f: &Frame) -> Frame {
        Frame {
            r: self.base.transpose() * f.r * self.tool.transpose(),
            p: self.base.transpose() * f.p,
        }
    }
}

/// urkin's flange rotation at q = 0.
fn flange_rotation_at_zero(model: &RobotModel) -> Matrix3<f64> {
    dh_frames(model.dh(), &[0.0; 6])[6]
        .fixed_view::<3, 3>(0, 0)
        .into_owned()
}

// ---------------------------------------------------------------------------------------------
// The comparison
// ---------------------------------------------------------------------------------------------

/// Which library's FK produces the IK target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PoseSource {
    IkGeo,
    Urkin,
}

#[derive(Debug, Default)]
struct Stats {
    samples: usize,
    skipped_sampled_near_singular: usize,
    skipped_branch_near_singular: usize,
    compared: usize,
    urkin_valid: usize,
    geo_exact: usize,
    geo_least_squares: usize,
    /// ik-geo candidates flagged least-squares that nevertheless reproduce the target pose.
    geo_ls_but_exact: usize,
    matched: usize,
    /// Histogram of the number of urkin's valid solutions per compared sample.
    count_histogram: [usize; 9],
    max_fk_map: f64,
    max_geo_pose_err: f64,
    max_urkin_pose_err: f64,
    max_match_diff: f64,
    /// Smallest joint distance between two distinct solutions of the same pose (either side).
    min_separation: f64,
    failures: Vec<String>,
}

impl Stats {
    fn fail(&mut self, message: String) {
        if self.failures.len() < 20 {
            self.failures.push(message);
        } else if self.failures.len() == 20 {
            self.failures.push("... (further failures not recorded)".into());
        }
    }

    fn print(&self, label: &str) {
        eprintln!(
            "[{label}] samples {}, skipped near-singular: {} (sampled q) + {} (another branch), \
             set-compared {}",
            self.samples,
            self.skipped_sampled_near_singular,
            self.skipped_branch_near_singular,
            self.compared
        );
        eprintln!(
            "[{label}] urkin valid {}, ik-geo exact {}, matched {}; ik-geo least-squares {} \
             (of which reproduce the pose anyway: {})",
            self.urkin_valid,
            self.geo_exact,
            self.matched,
            self.geo_least_squares,
            self.geo_ls_but_exact
        );
        eprintln!(
            "[{label}] solutions per pose (urkin valid count 0..=8): {:?}",
            self.count_histogram
        );
        eprintln!(
            "[{label}] max FK mapping error {:.2e}; max pose residual ik-geo {:.2e}, urkin {:.2e}; \
             max matched joint difference {:.2e} rad; min separation of distinct solutions {:.2e} rad",
            self.max_fk_map,
            self.max_geo_pose_err,
            self.max_urkin_pose_err,
            self.max_match_diff,
            self.min_separation
        );
        for f in &self.failures {
            eprintln!("[{label}] FAILURE: {f}");
        }
    }

    fn assert_clean(&self, label: &str) {
        assert!(
            self.failures.is_empty(),
            "{label}: {} failure(s), first: {}",
            self.failures.len(),
            self.failures[0]
        );
        assert_eq!(self.matched, self.geo_exact, "{label}");
        assert_eq!(self.matched, self.urkin_valid, "{label}");
        assert!(self.max_fk_map <= FK_MAP_TOL, "{label}");
        assert!(self.max_geo_pose_err <= POSE_TOL, "{label}");
        assert!(self.max_urkin_pose_err <= POSE_TOL, "{label}");
        assert!(self.max_match_diff <= MATCH_TOL, "{label}");
    }
}

struct Case<'a> {
    label: &'a str,
    model: &'a RobotModel,
    geo: &'a dyn GeoArm,
    mapping: Mapping,
    source: PoseSource,
    seed: u64,
    samples: usize,
    sampler: fn(&mut ChaCha8Rng) -> Joints,
}

fn fmt_q(q: &Joints) -> String {
    let parts: Vec<String> = q.iter().map(|a| format!("{a:.17}")).collect();
    format!("[{}]", parts.join(", "))
}

fn run(case: &Case) -> Stats {
    let Case {
        label,
        model,
        geo,
        mapping,
        source,
        seed,
        samples,
        sampler,
    } = *case;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = Stats {
        min_separation: f64::INFINITY,
        ..Stats::default()
    };

    for sample in 0..samples {
        stats.samples += 1;
        let (q_geo, q_urkin) = match source {
            PoseSource::IkGeo => {
                let q = sampler(&mut rng);
                (q, mapping.to_urkin_joints(&q))
            }
            PoseSource::Urkin => {
                let q = sampler(&mut rng);
                (mapping.to_geo_joints(&q), q)
            }
        };

        // 1. The mapping: both FKs must describe the same pose.
        let geo_pose = geo.geo_fk(&q_geo);
        let urkin_pose = Frame::from_isometry(&model.forward(&q_urkin).expect("finite joints"));
        let (dp, dr) = mapping.to_urkin_frame(&geo_pose).error(&urkin_pose);
        stats.max_fk_map = stats.max_fk_map.max(dp).max(dr);
        if dp.max(dr) > FK_MAP_TOL {
            stats.fail(format!(
                "sample {sample}: FK mapping off by {dp:.2e} m / {dr:.2e} at q_urkin = {}",
                fmt_q(&q_urkin)
            ));
        }

        // 2. Both solvers on the same target, each in its own frames.
        let (geo_target, urkin_target) = match source {
            PoseSource::IkGeo => (geo_pose, mapping.to_urkin_frame(&geo_pose)),
            PoseSource::Urkin => (mapping.to_geo_frame(&urkin_pose), urkin_pose),
        };
        if smallest_margin(model, &q_urkin) < SINGULAR_MARGIN {
            stats.skipped_sampled_near_singular += 1;
            continue;
        }
        let geo_all = geo.geo_ik(&geo_target);
        let solutions = model
            .inverse(&urkin_target.to_isometry(), &SolverSettings::DEFAULT)
            .expect("a pose from FK is well formed");
        let urkin_sols: Vec<Joints> = solutions.valid().map(|(_, q)| q).collect();

        // 3. Every solution reproduces the target through its own FK.
        let mut geo_exact = Vec::new();
        let mut geo_ls_exact = Vec::new();
        for (q, ls) in &geo_all {
            let (dp, dr) = geo.geo_fk(q).error(&geo_target);
            let err = dp.max(dr);
            if *ls {
                stats.geo_least_squares += 1;
                if err <= POSE_TOL {
                    stats.geo_ls_but_exact += 1;
                    geo_ls_exact.push(mapping.to_urkin_joints(q));
                }
            } else {
                stats.max_geo_pose_err = stats.max_geo_pose_err.max(err);
                if err > POSE_TOL {
                    stats.fail(format!(
                        "sample {sample}: ik-geo exact solution {} misses its pose by {err:.2e}",
                        fmt_q(q)
                    ));
                }
                geo_exact.push(mapping.to_urkin_joints(q));
            }
        }
        for q in &urkin_sols {
            let back = Frame::from_isometry(&model.forward(q).expect("finite joints"));
            let (dp, dr) = back.error(&urkin_target);
            let err = dp.max(dr);
            stats.max_urkin_pose_err = stats.max_urkin_pose_err.max(err);
            if err > POSE_TOL {
                stats.fail(format!(
                    "sample {sample}: urkin solution {} misses its pose by {err:.2e}",
                    fmt_q(q)
                ));
            }
        }

        // The sampled q must be among both sets (it is a solution by construction).
        // 4. Set comparison, unless some branch is nearly singular.
        if geo_exact
            .iter()
            .chain(&urkin_sols)
            .chain(&geo_ls_exact)
            .any(|q| smallest_margin(model, q) < SINGULAR_MARGIN)
        {
            stats.skipped_branch_near_singular += 1;
            continue;
        }
        stats.compared += 1;
        stats.urkin_valid += urkin_sols.len();
        stats.geo_exact += geo_exact.len();
        stats.count_histogram[urkin_sols.len()] += 1;
        for set in [&geo_exact, &urkin_sols] {
            for (i, a) in set.iter().enumerate() {
                for b in &set[i + 1..] {
                    stats.min_separation = stats.min_separation.min(joint_distance(a, b));
                }
            }
        }
        let nearest = |q: &Joints, set: &[Joints]| -> f64 {
            set.iter()
                .map(|s| joint_distance(q, s))
                .fold(f64::INFINITY, f64::min)
        };
        for (name, set) in [("ik-geo exact", &geo_exact), ("urkin valid", &urkin_sols)] {
            let d = nearest(&q_urkin, set);
            if d > MATCH_TOL {
                stats.fail(format!(
                    "sample {sample}: the sampled q_urkin = {} is not among the {name} \
                     solutions (nearest {d:.2e} rad)",
                    fmt_q(&q_urkin)
                ));
            }
        }
        for g in &geo_exact {
            let d = nearest(g, &urkin_sols);
            if d <= MATCH_TOL {
                stats.matched += 1;
                stats.max_match_diff = stats.max_match_diff.max(d);
            } else {
                stats.fail(format!(
                    "sample {sample} (q_urkin = {}): ik-geo solution {} (urkin convention) \
                     missing from urkin's {} valid solutions (nearest {d:.2e} rad), margins {:?}; \
                     urkin slots: {:?}",
                    fmt_q(&q_urkin),
                    fmt_q(g),
                    urkin_sols.len(),
                    Margins::of(model, g),
                    solutions
                        .slots
                        .iter()
                        .map(|s| (s.status.name(), s.joints))
                        .collect::<Vec<_>>()
                ));
            }
        }
        for u in &urkin_sols {
            let d = nearest(u, &geo_exact);
            if d > MATCH_TOL {
                let flagged_ls = nearest(u, &geo_ls_exact) <= MATCH_TOL;
                stats.fail(format!(
                    "sample {sample} (q_urkin = {}): urkin solution {} not among ik-geo's {} exact \
                     solutions (nearest {d:.2e} rad){}",
                    fmt_q(&q_urkin),
                    fmt_q(u),
                    geo_exact.len(),
                    if flagged_ls {
                        "; ik-geo returned it but flagged it least-squares"
                    } else {
                        ""
                    }
                ));
            }
        }
        if geo_exact.len() != urkin_sols.len() {
            stats.fail(format!(
                "sample {sample} (q_urkin = {}): {} ik-geo exact vs {} urkin valid solutions",
                fmt_q(&q_urkin),
                geo_exact.len(),
                urkin_sols.len()
            ));
        }
    }
    stats.print(label);
    stats
}

// ---------------------------------------------------------------------------------------------
// Test A: ik-geo's own UR5
// ---------------------------------------------------------------------------------------------

/// ik-geo's UR5 lengths in urkin's DH form with UR's signs (`a2, a3 < 0`), see the module docs.
fn ikgeo_ur5_dh() -> DhParameters {
    DhParameters {
        d1: 0.089159,
        a2: -0.425,
        a3: -0.3922,
        // The three y offsets of ik-geo's p2, p3 and p5.
        d4: 0.1358 - 0.1197 + 0.093,
        d5: 0.0946,
        d6: 0.0823,
    }
}

fn limits() -> JointLimits {
    JointLimits::full_turns_with_speeds_deg([180.0; 6])
}

#[test]
fn ikgeo_ur5_matches_urkin() {
    let geo = ik_geo::robot::ur5();

    // Mapping 1: UR signs, base Rz(pi), all joints +1.
    let ur_signs = RobotModel::new("ik-geo-ur5", ikgeo_ur5_dh(), limits()).unwrap();
    let b = rows([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    let r6_zero = flange_rotation_at_zero(&ur_signs);
    let expected_r6_zero = rows([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]);
    assert_eq!(r6_zero, expected_r6_zero, "urkin's flange rotation at q = 0 is Rx(pi/2)");
    let ur_mapping = Mapping {
        base: b,
        tool: b.transpose() * r6_zero,
        sign: [1.0; 6],
    };

    // Mapping 2: the same arm with positive a2, a3 and negative d4, d6 in ik-geo's own base.
    let dh = ikgeo_ur5_dh();
    let mirrored_dh = DhParameters {
        a2: -dh.a2,
        a3: -dh.a3,
        d4: -dh.d4,
        d6: -dh.d6,
        ..dh
    };
    let mirrored = RobotModel::new("ik-geo-ur5-positive-a", mirrored_dh, limits()).unwrap();
    let mirrored_mapping = Mapping {
        base: Matrix3::identity(),
        tool: flange_rotation_at_zero(&mirrored),
        sign: [1.0, -1.0, -1.0, -1.0, 1.0, -1.0],
    };

    // The mapping at q = 0, by hand: ik-geo's tool point (0.8172, 0.1914, -0.005441), R = I.
    let zero = geo.geo_fk(&[0.0; 6]);
    assert!((zero.r - Matrix3::identity()).abs().max() < 1e-15);
    let expected_tool = Vector3::new(0.425 + 0.3922, dh.d4 + dh.d6, dh.d1 - dh.d5);
    assert!((zero.p - expected_tool).abs().max() < 1e-15, "{:?}", zero.p);

    let mut all = Vec::new();
    for (label, model, mapping, seed) in [
        ("A ik-geo ur5 / urkin UR signs", &ur_signs, ur_mapping, 0xA1),
        ("A ik-geo ur5 / urkin a>0, d4,d6<0", &mirrored, mirrored_mapping, 0xA2),
    ] {
        let stats = run(&Case {
            label,
            model,
            geo: &geo,
            mapping,
            source: PoseSource::IkGeo,
            seed,
            samples: 5_000,
            sampler: random_joints,
        });
        all.push((label, stats));
    }
    for (label, stats) in &all {
        stats.assert_clean(label);
        assert!(stats.compared >= 2_000, "{label}: too few samples compared");
    }
}

// ---------------------------------------------------------------------------------------------
// Test B: urkin presets through ik-geo's generic solver
// ---------------------------------------------------------------------------------------------

#[test]
fn urkin_presets_match_ikgeo_generic_solver() {
    let mut all = Vec::new();
    for (preset, seed) in [("ur5", 0xB1), ("ur10e", 0xB2), ("ur5-paper", 0xB3)] {
        let model = RobotModel::preset(preset).unwrap();
        let geo = geo_kinematics_of(&model);
        let mapping = Mapping {
            base: Matrix3::identity(),
            tool: flange_rotation_at_zero(&model),
            sign: [1.0; 6],
        };
        let label = format!("B {preset}");
        let stats = run(&Case {
            label: &label,
            model: &model,
            geo: &geo,
            mapping,
            source: PoseSource::Urkin,
            seed,
            samples: 2_000,
            sampler: random_joints,
        });
        all.push((label, stats));
    }
    for (label, stats) in &all {
        stats.assert_clean(label);
        assert!(stats.compared >= 1_000, "{label}: too few samples compared");
    }
}

fn grid_joints(rng: &mut ChaCha8Rng) -> Joints {
    const GRID: [f64; 9] = [0.0, PI / 4.0, PI / 2.0, 3.0 * PI / 4.0, PI, -PI / 4.0, -PI / 2.0, -3.0 * PI / 4.0, -PI];
    std::array::from_fn(|_| GRID[rng.random_range(0..GRID.len())])
}

#[test]
fn explore_grid() {
    let geo = ik_geo::robot::ur5();
    let ur_signs = RobotModel::new("ik-geo-ur5", ikgeo_ur5_dh(), limits()).unwrap();
    let b = rows([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    let r6_zero = flange_rotation_at_zero(&ur_signs);
    let mapping = Mapping { base: b, tool: b.transpose() * r6_zero, sign: [1.0; 6] };
    let s = run(&Case { label: "grid A", model: &ur_signs, geo: &geo, mapping, source: PoseSource::IkGeo, seed: 7, samples: 5000, sampler: grid_joints });
    for preset in ["ur5", "ur10e", "ur5-paper"] {
        let model = RobotModel::preset(preset).unwrap();
        let g = geo_kinematics_of(&model);
        let mapping = Mapping { base: Matrix3::identity(), tool: flange_rotation_at_zero(&model), sign: [1.0; 6] };
        run(&Case { label: preset, model: &model, geo: &g, mapping, source: PoseSource::Urkin, seed: 8, samples: 5000, sampler: grid_joints });
    }
    let _ = s;
}

#[derive(Clone, Copy, Debug)]
enum Fam { Wrist, Elbow, ElbowFolded, Shoulder }

fn near_singular(model: &RobotModel, rng: &mut ChaCha8Rng, fam: Fam, m: f64) -> Joints {
    let mut q = random_joints(rng);
    let sgn = if rng.random_range(0..2) == 0 { 1.0 } else { -1.0 };
    let flip = rng.random_range(0..2) == 0;
    match fam {
        Fam::Wrist => q[4] = if flip { sgn * m } else { sgn * (PI - m) },
        Fam::Elbow => q[2] = sgn * m,
        Fam::ElbowFolded => q[2] = sgn * (PI - m),
        Fam::Shoulder => {
            let dh = model.dh();
            let y = q[2] + q[3];
            let c = dh.a2 + dh.a3 * q[2].cos() + dh.d5 * y.sin();
            let s = -dh.a3 * q[2].sin() + dh.d5 * y.cos();
            let r = c.hypot(s);
            let phi = s.atan2(c);
            let target = sgn * m * dh.characteristic_length();
            q[1] = phi + if flip { 1.0 } else { -1.0 } * (target / r).acos();
            q[1] = urkin_kinematics::angles::wrap_to_pi(q[1]);
        }
    }
    q
}

fn explore_one(label: &str, model: &RobotModel, geo: &dyn GeoArm, mapping: Mapping, source: PoseSource) {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for fam in [Fam::Wrist, Fam::Elbow, Fam::ElbowFolded, Fam::Shoulder] {
        for k in [2, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16] {
            let m = if k == 16 { 0.0 } else { 10f64.powi(-k) };
            let n = 300;
            let (mut same_count, mut match9, mut match6, mut sampled_in_u, mut sampled_in_g) = (0, 0, 0, 0, 0);
            let (mut u_tot, mut g_tot, mut g_ls, mut g_bad, mut u_bad) = (0, 0, 0, 0, 0);
            let mut maxd: f64 = 0.0;
            let mut max_geo_res: f64 = 0.0;
            let mut max_u_res: f64 = 0.0;
            let mut statuses = std::collections::BTreeMap::new();
            let mut example = None;
            for _ in 0..n {
                let q_u = near_singular(model, &mut rng, fam, m);
                let q_g = mapping.to_geo_joints(&q_u);
                let geo_pose = geo.geo_fk(&q_g);
                let urkin_pose = Frame::from_isometry(&model.forward(&q_u).unwrap());
                let (gt, ut) = match source {
                    PoseSource::IkGeo => (geo_pose, mapping.to_urkin_frame(&geo_pose)),
                    PoseSource::Urkin => (mapping.to_geo_frame(&urkin_pose), urkin_pose),
                };
                let all = geo.geo_ik(&gt);
                let sol = model.inverse(&ut.to_isometry(), &SolverSettings::DEFAULT).unwrap();
                for s in &sol.slots { *statuses.entry(s.status.name()).or_insert(0) += 1; }
                let us: Vec<Joints> = sol.valid().map(|(_, q)| q).collect();
                let mut ge = Vec::new();
                for (q, ls) in &all {
                    let (dp, dr) = geo.geo_fk(q).error(&gt);
                    if *ls { g_ls += 1; } else {
                        max_geo_res = max_geo_res.max(dp.max(dr));
                        if dp.max(dr) > 1e-9 { g_bad += 1; }
                        ge.push(mapping.to_urkin_joints(q));
                    }
                }
                for q in &us {
                    let (dp, dr) = Frame::from_isometry(&model.forward(q).unwrap()).error(&ut);
                    max_u_res = max_u_res.max(dp.max(dr));
                    if dp.max(dr) > 1e-9 { u_bad += 1; }
                }
                u_tot += us.len(); g_tot += ge.len();
                if us.len() == ge.len() { same_count += 1; }
                let nearest = |q: &Joints, set: &[Joints]| set.iter().map(|s| joint_distance(q, s)).fold(f64::INFINITY, f64::min);
                let d = ge.iter().map(|g| nearest(g, &us)).chain(us.iter().map(|u| nearest(u, &ge))).fold(0.0, f64::max);
                if us.len() == ge.len() && d <= 1e-9 { match9 += 1; }
                if us.len() == ge.len() && d <= 1e-6 { match6 += 1; }
                if d.is_finite() { maxd = maxd.max(d); }
                if nearest(&q_u, &us) <= 1e-6 { sampled_in_u += 1; }
                if nearest(&q_u, &ge) <= 1e-6 { sampled_in_g += 1; }
                if example.is_none() && (us.len() != ge.len() || d > 1e-6) {
                    example = Some(format!("q={} u={} g={} ls={} d={d:.1e}", fmt_q(&q_u), us.len(), ge.len(), all.iter().filter(|x| x.1).count()));
                }
            }
            eprintln!("[{label}] {fam:?} m=1e-{k}: n={n} urkin {u_tot} geo-exact {g_tot} geo-ls {g_ls} samecount {same_count} match1e-9 {match9} match1e-6 {match6} maxd {maxd:.1e} q∈urkin {sampled_in_u} q∈geo {sampled_in_g} geo_res {max_geo_res:.1e} (bad {g_bad}) urkin_res {max_u_res:.1e} (bad {u_bad}) {statuses:?}");
            if let Some(e) = example { eprintln!("      e.g. {e}"); }
        }
    }
}

#[test]
fn explore_singular() {
    let geo = ik_geo::robot::ur5();
    let ur_signs = RobotModel::new("ik-geo-ur5", ikgeo_ur5_dh(), limits()).unwrap();
    let b = rows([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    let r6_zero = flange_rotation_at_zero(&ur_signs);
    let mapping = Mapping { base: b, tool: b.transpose() * r6_zero, sign: [1.0; 6] };
    explore_one("A", &ur_signs, &geo, mapping, PoseSource::IkGeo);
    let model = RobotModel::preset("ur10e").unwrap();
    let g = geo_kinematics_of(&model);
    let mapping = Mapping { base: Matrix3::identity(), tool: flange_rotation_at_zero(&model), sign: [1.0; 6] };
    explore_one("B ur10e", &model, &g, mapping, PoseSource::Urkin);
}
