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
//!
//! # Near and at the singularities (test C)
//!
//! Joint vectors at a chosen margin (1e-4, 1e-6, 1e-8, 1e-10, 0) from one family (wrist, elbow
//! stretched or folded, shoulder), for ik-geo's UR5 and urkin's ur10e. Asserted: whatever urkin
//! returns joints for reproduces the pose, in every regime; down to margin 1e-6 the two solution
//! sets agree (to 1e-6 rad) and urkin has the sampled q as a valid solution. Below 1e-6 the table
//! is printed, not asserted. What it shows:
//! - urkin's |s5| comes straight from `hypot(E, D)` and is resolved to rounding, so the wrist
//!   family behaves as documented. |s3| comes from c3 and the shoulder term from the q1
//!   discriminant, so they are resolved only to `2^-26 ~ 1.5e-8` and to `sqrt(ulp(d4^2))`
//!   (`2^-29 m ~ 1.9e-9 m` for the UR5 and ur10e): the 1e-12 elbow and shoulder thresholds never
//!   decide anything. A target nearer than that comes back, by rounding, either as exactly singular
//!   (no valid slot for that pair, although the true |s3| or shoulder term is far above 1e-12) or as
//!   two valid slots about 1e-8 rad apart that are not marked duplicates (exact singular targets
//!   included).
//! - ik-geo gets q5 from its cosine, so close to the wrist singularity its exact-flagged
//!   solutions miss the pose by up to ~2e-8 and often drop a pair to a single least-squares one;
//!   at double roots its least-squares flags follow rounding (exact solutions flagged
//!   least-squares at the shoulder singularity), and at the folded elbow it returns the same
//!   solution twice, both flagged exact.

use std::f64::consts::{PI, TAU};

use ik_geo::inverse_kinematics::auxiliary::Kinematics;
use ik_geo::nalgebra as na32;
use ik_geo::robot::IKSolver;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{DhAngles, dh_frames};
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
/// rotation-matrix entries). urkin's residuals are rounding, ~2e-15, in every regime (test C
/// included). ik-geo's grow near the wrist singularity, because it gets q5 from its cosine
/// (subproblem 4): ~4e-12 at |s5| = 1e-4, ~5e-10 at 1e-6, ~2e-8 at 0 (test C); the seeded random
/// samples of tests A and B reach ~2e-12. 1e-10 sits well above both there, and far below what a
/// wrong branch or a wrong mapping gives (>= 1e-3).
const POSE_TOL: f64 = 1e-10;

/// Two joint vectors are "the same solution" when every joint agrees to this, modulo 2 pi (rad).
/// Distinct solutions of a regular pose differ by O(0.01..1) rad, so 1e-9 cannot pair the wrong
/// ones. The agreement of two correct solvers degrades near singularities roughly like
/// 1e-14 / margin (test C: ~1e-10 at margin 1e-4, up to ~1e-7 at 1e-6), so 1e-9 holds for the
/// samples compared here, whose smallest margin is printed (2e-6 to 4e-4 with these seeds), not for every
/// pose above `SINGULAR_MARGIN`; test C covers the range down to it with a 1e-6 tolerance.
const MATCH_TOL: f64 = 1e-9;

/// Samples whose joint vector (or any solution found, by either library) lies within this
/// dimensionless margin (`Margins::of`: |s5|, |s3|, |shoulder term| / L) of a singularity are not
/// set-compared: there solutions merge, accuracy degrades like ~1e-14 / margin, and the two
/// libraries' different rejection rules (urkin's thresholds, ik-geo's least-squares tests)
/// legitimately disagree on whether a nearly double root is one solution or two (test C).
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
        qs.iter()
            .zip(ls)
            .map(|(q, l)| (joints_from_geo(q), l))
            .collect()
    }
}

/// ik-geo's POE description of a urkin model, from its DH frames at q = 0 (see the module docs).
fn geo_kinematics_of(model: &RobotModel) -> GeoKinematics {
    let frames = dh_frames(model.dh(), &DhAngles([0.0; 6]));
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
    fn joints_to_urkin(&self, q_geo: &Joints) -> Joints {
        std::array::from_fn(|i| self.sign[i] * q_geo[i])
    }

    fn joints_to_geo(&self, q_urkin: &Joints) -> Joints {
        // Signs are +-1, so the map is its own inverse.
        self.joints_to_urkin(q_urkin)
    }

    fn frame_to_urkin(&self, f: &Frame) -> Frame {
        Frame {
            r: self.base * f.r * self.tool,
            p: self.base * f.p,
        }
    }

    fn frame_to_geo(&self, f: &Frame) -> Frame {
        Frame {
            r: self.base.transpose() * f.r * self.tool.transpose(),
            p: self.base.transpose() * f.p,
        }
    }
}

/// urkin's flange rotation at q = 0.
fn flange_rotation_at_zero(model: &RobotModel) -> Matrix3<f64> {
    dh_frames(model.dh(), &DhAngles([0.0; 6]))[6]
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
    /// Smallest singularity margin among the solutions of the set-compared samples.
    min_margin: f64,
    failures: Vec<String>,
}

impl Stats {
    fn fail(&mut self, message: String) {
        if self.failures.len() < 20 {
            self.failures.push(message);
        } else if self.failures.len() == 20 {
            self.failures
                .push("... (further failures not recorded)".into());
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
             max matched joint difference {:.2e} rad; min separation of distinct solutions {:.2e} rad; \
             min singularity margin compared {:.2e}",
            self.max_fk_map,
            self.max_geo_pose_err,
            self.max_urkin_pose_err,
            self.max_match_diff,
            self.min_separation,
            self.min_margin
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
    } = *case;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = Stats {
        min_separation: f64::INFINITY,
        min_margin: f64::INFINITY,
        ..Stats::default()
    };

    for sample in 0..samples {
        stats.samples += 1;
        let (q_geo, q_urkin) = match source {
            PoseSource::IkGeo => {
                let q = random_joints(&mut rng);
                (q, mapping.joints_to_urkin(&q))
            }
            PoseSource::Urkin => {
                let q = random_joints(&mut rng);
                (mapping.joints_to_geo(&q), q)
            }
        };

        // 1. The mapping: both FKs must describe the same pose.
        let geo_pose = geo.geo_fk(&q_geo);
        let urkin_pose = Frame::from_isometry(&model.forward(&q_urkin).expect("finite joints"));
        let (dp, dr) = mapping.frame_to_urkin(&geo_pose).error(&urkin_pose);
        stats.max_fk_map = stats.max_fk_map.max(dp).max(dr);
        if dp.max(dr) > FK_MAP_TOL {
            stats.fail(format!(
                "sample {sample}: FK mapping off by {dp:.2e} m / {dr:.2e} at q_urkin = {}",
                fmt_q(&q_urkin)
            ));
        }

        // 2. Both solvers on the same target, each in its own frames.
        let (geo_target, urkin_target) = match source {
            PoseSource::IkGeo => (geo_pose, mapping.frame_to_urkin(&geo_pose)),
            PoseSource::Urkin => (mapping.frame_to_geo(&urkin_pose), urkin_pose),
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
                    geo_ls_exact.push(mapping.joints_to_urkin(q));
                }
            } else {
                stats.max_geo_pose_err = stats.max_geo_pose_err.max(err);
                if err > POSE_TOL {
                    stats.fail(format!(
                        "sample {sample}: ik-geo exact solution {} misses its pose by {err:.2e}",
                        fmt_q(q)
                    ));
                }
                geo_exact.push(mapping.joints_to_urkin(q));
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

        // 4. Set comparison, unless some branch is nearly singular. The sampled q is a solution
        //    by construction, so it must be in both sets.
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
        for q in geo_exact.iter().chain(&urkin_sols) {
            stats.min_margin = stats.min_margin.min(smallest_margin(model, q));
        }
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

/// The urkin model of ik-geo's UR5 with UR's signs and mapping 1 (base `Rz(pi)`, joints +1).
fn ikgeo_ur5_with_ur_signs() -> (RobotModel, Mapping) {
    let model = RobotModel::new("ik-geo-ur5", ikgeo_ur5_dh(), limits()).unwrap();
    let b = rows([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    let mapping = Mapping {
        base: b,
        tool: b.transpose() * flange_rotation_at_zero(&model),
        sign: [1.0; 6],
    };
    (model, mapping)
}

/// A urkin preset, ik-geo's POE description of it and the mapping (identity but for the tool).
fn preset_through_ikgeo(name: &str) -> (RobotModel, GeoKinematics, Mapping) {
    let model = RobotModel::preset(name).unwrap();
    let geo = geo_kinematics_of(&model);
    let mapping = Mapping {
        base: Matrix3::identity(),
        tool: flange_rotation_at_zero(&model),
        sign: [1.0; 6],
    };
    (model, geo, mapping)
}

#[test]
fn ikgeo_ur5_matches_urkin() {
    let geo = ik_geo::robot::ur5();

    // Mapping 1: UR signs, base Rz(pi), all joints +1.
    let (ur_signs, ur_mapping) = ikgeo_ur5_with_ur_signs();
    let expected_r6_zero = rows([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]);
    assert_eq!(
        flange_rotation_at_zero(&ur_signs),
        expected_r6_zero,
        "urkin's flange rotation at q = 0 is Rx(pi/2)"
    );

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
        (
            "A ik-geo ur5 / urkin a>0, d4,d6<0",
            &mirrored,
            mirrored_mapping,
            0xA2,
        ),
    ] {
        let stats = run(&Case {
            label,
            model,
            geo: &geo,
            mapping,
            source: PoseSource::IkGeo,
            seed,
            samples: 5_000,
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
        let (model, geo, mapping) = preset_through_ikgeo(preset);
        let label = format!("B {preset}");
        let stats = run(&Case {
            label: &label,
            model: &model,
            geo: &geo,
            mapping,
            source: PoseSource::Urkin,
            seed,
            samples: 2_000,
        });
        all.push((label, stats));
    }
    for (label, stats) in &all {
        stats.assert_clean(label);
        assert!(stats.compared >= 1_000, "{label}: too few samples compared");
    }
}

// ---------------------------------------------------------------------------------------------
// Test C: what happens close to and at the singularities (reported; the robust part asserted)
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy)]
enum Approach {
    /// q5 = +-m or pi -+ m: |s5| = m.
    Wrist,
    /// q3 = +-m: |s3| = m, arm stretched.
    ElbowStretched,
    /// q3 = +-(pi - m): |s3| = m, arm folded.
    ElbowFolded,
    /// q2 solved so that the shoulder term is +-m L.
    Shoulder,
}

/// A random joint vector whose margin to one singularity family is `margin` (the others random).
fn near_singular_joints(
    model: &RobotModel,
    rng: &mut ChaCha8Rng,
    approach: Approach,
    margin: f64,
) -> Joints {
    let mut q = random_joints(rng);
    let sign = if rng.random_range(0..2) == 0 {
        1.0
    } else {
        -1.0
    };
    let near_zero = rng.random_range(0..2) == 0;
    match approach {
        Approach::Wrist => q[4] = sign * if near_zero { margin } else { PI - margin },
        Approach::ElbowStretched => q[2] = sign * margin,
        Approach::ElbowFolded => q[2] = sign * (PI - margin),
        Approach::Shoulder => {
            // a2 c2 + a3 c23 + d5 s234 = C c2 + S s2 = R cos(q2 - phi).
            let dh = model.dh();
            let q34 = q[2] + q[3];
            let c = dh.a2 + dh.a3 * q[2].cos() + dh.d5 * q34.sin();
            let s = -dh.a3 * q[2].sin() + dh.d5 * q34.cos();
            let target = sign * margin * dh.characteristic_length();
            let branch = if near_zero { 1.0 } else { -1.0 };
            q[1] = (s.atan2(c) + branch * (target / c.hypot(s)).acos() + PI).rem_euclid(TAU) - PI;
        }
    }
    q
}

#[derive(Debug, Default)]
struct RegimeRow {
    samples: usize,
    /// Status of the urkin slot whose joints are nearest the sampled q (within 1e-6 rad).
    own_slot_valid: usize,
    own_slot_singular: usize,
    own_slot_missing: usize,
    /// Largest distance from the sampled q to the nearest urkin slot / ik-geo exact solution.
    urkin_recovery: f64,
    geo_recovery: f64,
    geo_recovers_q: usize,
    geo_exact_off_pose: usize,
    geo_ls_on_pose: usize,
    sets_equal: usize,
    urkin_valid_residual: f64,
    urkin_singular_residual: f64,
    geo_exact_residual: f64,
    /// Smallest margin to the approached family among urkin's valid slots / ik-geo's exact
    /// solutions: how close to the singularity each still reports two distinct solutions.
    urkin_valid_min_margin: f64,
    geo_exact_min_margin: f64,
    example: Option<String>,
}

fn regime_row(
    model: &RobotModel,
    geo: &dyn GeoArm,
    mapping: Mapping,
    source: PoseSource,
    approach: Approach,
    margin: f64,
    rng: &mut ChaCha8Rng,
) -> RegimeRow {
    const SAME: f64 = 1e-6;
    let mut row = RegimeRow {
        urkin_valid_min_margin: f64::INFINITY,
        geo_exact_min_margin: f64::INFINITY,
        ..RegimeRow::default()
    };
    let family_margin = |j: &Joints| {
        let m = Margins::of(model, j);
        match approach {
            Approach::Wrist => m.wrist,
            Approach::ElbowStretched | Approach::ElbowFolded => m.elbow,
            Approach::Shoulder => m.shoulder,
        }
    };
    for _ in 0..200 {
        row.samples += 1;
        let q = near_singular_joints(model, rng, approach, margin);
        let urkin_pose = Frame::from_isometry(&model.forward(&q).unwrap());
        let geo_pose = geo.geo_fk(&mapping.joints_to_geo(&q));
        let (geo_target, urkin_target) = match source {
            PoseSource::IkGeo => (geo_pose, mapping.frame_to_urkin(&geo_pose)),
            PoseSource::Urkin => (mapping.frame_to_geo(&urkin_pose), urkin_pose),
        };
        let solutions = model
            .inverse(&urkin_target.to_isometry(), &SolverSettings::DEFAULT)
            .unwrap();
        let residual = |j: &Joints| {
            let (dp, dr) = Frame::from_isometry(&model.forward(j).unwrap()).error(&urkin_target);
            dp.max(dr)
        };
        let mut own: Option<(f64, bool)> = None;
        for slot in &solutions.slots {
            let Some(j) = slot.joints else { continue };
            if slot.is_valid() {
                row.urkin_valid_residual = row.urkin_valid_residual.max(residual(&j));
                row.urkin_valid_min_margin = row.urkin_valid_min_margin.min(family_margin(&j));
            } else {
                row.urkin_singular_residual = row.urkin_singular_residual.max(residual(&j));
            }
            let d = joint_distance(&j, &q);
            if own.is_none_or(|(best, _)| d < best) {
                own = Some((d, slot.is_valid()));
            }
        }
        match own {
            Some((d, valid)) if d <= SAME => {
                row.urkin_recovery = row.urkin_recovery.max(d);
                if valid {
                    row.own_slot_valid += 1;
                } else {
                    row.own_slot_singular += 1;
                }
            }
            _ => row.own_slot_missing += 1,
        }
        let urkin_valid: Vec<Joints> = solutions.valid().map(|(_, j)| j).collect();

        let mut geo_exact = Vec::new();
        for (j, ls) in geo.geo_ik(&geo_target) {
            let (dp, dr) = geo.geo_fk(&j).error(&geo_target);
            let err = dp.max(dr);
            if ls {
                row.geo_ls_on_pose += usize::from(err <= POSE_TOL);
            } else {
                row.geo_exact_residual = row.geo_exact_residual.max(err);
                row.geo_exact_off_pose += usize::from(err > POSE_TOL);
                row.geo_exact_min_margin = row.geo_exact_min_margin.min(family_margin(&j));
                geo_exact.push(mapping.joints_to_urkin(&j));
            }
        }
        let nearest = |j: &Joints, set: &[Joints]| {
            set.iter()
                .map(|s| joint_distance(j, s))
                .fold(f64::INFINITY, f64::min)
        };
        let d = nearest(&q, &geo_exact);
        if d <= SAME {
            row.geo_recovers_q += 1;
            row.geo_recovery = row.geo_recovery.max(d);
        }
        let equal = geo_exact.len() == urkin_valid.len()
            && geo_exact.iter().all(|g| nearest(g, &urkin_valid) <= SAME)
            && urkin_valid.iter().all(|u| nearest(u, &geo_exact) <= SAME);
        row.sets_equal += usize::from(equal);
        if !equal && row.example.is_none() {
            row.example = Some(format!(
                "q = {}: urkin valid {}, ik-geo exact {} (statuses {:?})",
                fmt_q(&q),
                urkin_valid.len(),
                geo_exact.len(),
                solutions.slots.map(|s| s.status.name())
            ));
        }
    }
    row
}

fn regimes(
    label: &str,
    model: &RobotModel,
    geo: &dyn GeoArm,
    mapping: Mapping,
    source: PoseSource,
    seed: u64,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for approach in [
        Approach::Wrist,
        Approach::ElbowStretched,
        Approach::ElbowFolded,
        Approach::Shoulder,
    ] {
        for margin in [1e-4, 1e-6, 1e-8, 1e-10, 0.0] {
            let r = regime_row(model, geo, mapping, source, approach, margin, &mut rng);
            eprintln!(
                "[C {label}] {approach:?} margin {margin:.0e}: urkin slot of q valid {} / singular {} / missing {}, \
                 recovery {:.1e}; ik-geo exact recovers q {} (recovery {:.1e}); ik-geo exact off pose {}, \
                 LS on pose {}; sets equal {}/{}; residual urkin valid {:.1e} singular {:.1e} ik-geo exact {:.1e}; \
                 smallest family margin reported: urkin valid {:.1e}, ik-geo exact {:.1e}",
                r.own_slot_valid,
                r.own_slot_singular,
                r.own_slot_missing,
                r.urkin_recovery,
                r.geo_recovers_q,
                r.geo_recovery,
                r.geo_exact_off_pose,
                r.geo_ls_on_pose,
                r.sets_equal,
                r.samples,
                r.urkin_valid_residual,
                r.urkin_singular_residual,
                r.geo_exact_residual,
                r.urkin_valid_min_margin,
                r.geo_exact_min_margin
            );
            if let Some(e) = &r.example {
                eprintln!("    first disagreement: {e}");
            }

            // What must hold in every regime, exactly singular targets included: whatever urkin
            // returns joints for reproduces the pose (its status aside).
            assert!(
                r.urkin_valid_residual <= POSE_TOL,
                "{label} {approach:?} {margin:e}"
            );
            assert!(
                r.urkin_singular_residual <= POSE_TOL,
                "{label} {approach:?} {margin:e}"
            );
            // Down to the margin the set comparison of tests A and B stops at, the two libraries
            // still agree on the solution set (to 1e-6 rad: errors grow like ~1e-14 / margin,
            // measured <= 1e-7 at 1e-6) and urkin reports the sampled q as a valid solution.
            if margin >= SINGULAR_MARGIN {
                assert_eq!(
                    r.own_slot_valid, r.samples,
                    "{label} {approach:?} {margin:e}"
                );
                assert_eq!(r.sets_equal, r.samples, "{label} {approach:?} {margin:e}");
            }
        }
    }
}

#[test]
fn near_singular_regimes() {
    let (model, mapping) = ikgeo_ur5_with_ur_signs();
    let geo = ik_geo::robot::ur5();
    regimes("ik-geo ur5", &model, &geo, mapping, PoseSource::IkGeo, 0xC1);
    let (model, geo, mapping) = preset_through_ikgeo("ur10e");
    regimes("ur10e", &model, &geo, mapping, PoseSource::Urkin, 0xC2);
}
