//! Batched IK for sweeps: many flange poses at once, stored as a structure of arrays.
//!
//! [`solve_flange_batch`] solves several poses side by side on SIMD lanes (8 with AVX-512, 4
//! with AVX2, 2 otherwise) with the same per-lane arithmetic as [`crate::solve_flange`], so
//! every result is bit-identical to the scalar solver's (statuses, duplicates, branches and
//! angles). On x86-64 it picks AVX-512 or AVX2 (each with FMA) at run time when the CPU has them; elsewhere
//! LLVM's auto-vectorisation of the baseline target applies. Everything is stable Rust: the
//! kernel is plain lane-by-lane arithmetic on fixed-size arrays, which LLVM vectorises.

use crate::fastmath::Lanes;
use crate::fk::FlangeFrame;
use crate::ik::IkSolutions;
use crate::ik::kernel::{LaneView, assemble_into, map_to_controller_angles, solve_lanes};
use crate::ik::steps::{Consts, Target};
use crate::model::RobotModel;
use crate::settings::SolverSettings;

/// Flange poses in the robot base frame as a structure of arrays: each rotation entry `r_ij` and
/// each position coordinate is its own contiguous column.
///
/// ```
/// use urkin_kinematics::{FlangeBatch, RobotModel};
/// let robot = RobotModel::preset("ur5e").unwrap();
/// let frame = robot.flange_pose(&[0.1, -1.0, 1.2, 0.3, 0.9, 0.2]).unwrap();
/// let mut batch = FlangeBatch::new();
/// batch.push(&frame);
/// assert_eq!(batch.len(), 1);
/// assert_eq!(batch.position(2)[0], frame.position.z);
/// assert_eq!(batch.frame(0), frame);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FlangeBatch {
    /// Columns `r11, r12, r13, r21, ..., r33` (row-major order of the entries).
    rotation: [Vec<f64>; 9],
    /// Columns `px, py, pz` (m).
    position: [Vec<f64>; 3],
}

impl FlangeBatch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty batch with room for `capacity` poses.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            rotation: std::array::from_fn(|_| Vec::with_capacity(capacity)),
            position: std::array::from_fn(|_| Vec::with_capacity(capacity)),
        }
    }

    /// The poses of `frames`, in order.
    pub fn from_frames(frames: &[FlangeFrame]) -> Self {
        let mut batch = Self::with_capacity(frames.len());
        for frame in frames {
            batch.push(frame);
        }
        batch
    }

    /// Appends one pose.
    pub fn push(&mut self, frame: &FlangeFrame) {
        for i in 0..3 {
            for j in 0..3 {
                self.rotation[3 * i + j].push(frame.rotation[(i, j)]);
            }
            self.position[i].push(frame.position[i]);
        }
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.position[0].len()
    }

    /// Whether there are no poses.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Removes every pose, keeping the allocations.
    pub fn clear(&mut self) {
        self.rotation.iter_mut().for_each(Vec::clear);
        self.position.iter_mut().for_each(Vec::clear);
    }

    /// The column of rotation entry `r[row][col]` (0-based), one value per pose.
    ///
    /// # Panics
    /// If `row` or `col` is not 0, 1 or 2.
    pub fn rotation(&self, row: usize, col: usize) -> &[f64] {
        assert!(
            row < 3 && col < 3,
            "rotation entry ({row}, {col}) of a 3x3 matrix"
        );
        &self.rotation[3 * row + col]
    }

    /// The column of position coordinate `axis` (0 = x, 1 = y, 2 = z; m), one value per pose.
    pub fn position(&self, axis: usize) -> &[f64] {
        &self.position[axis]
    }

    /// Pose `index` as a [`FlangeFrame`]. Panics when `index >= len()`.
    pub fn frame(&self, index: usize) -> FlangeFrame {
        let r = |i: usize, j: usize| self.rotation[3 * i + j][index];
        FlangeFrame {
            rotation: nalgebra::Matrix3::new(
                r(0, 0),
                r(0, 1),
                r(0, 2),
                r(1, 0),
                r(1, 1),
                r(1, 2),
                r(2, 0),
                r(2, 1),
                r(2, 2),
            ),
            position: nalgebra::Vector3::new(
                self.position[0][index],
                self.position[1][index],
                self.position[2][index],
            ),
        }
    }

    /// Poses `start .. start + W` on lanes; lanes past the end repeat the last pose.
    #[inline(always)]
    fn lanes<const W: usize>(&self, start: usize) -> Target<Lanes<W>> {
        #[inline(always)]
        fn column<const W: usize>(c: &[f64], start: usize) -> Lanes<W> {
            let mut v = [0.0; W];
            if start + W <= c.len() {
                v.copy_from_slice(&c[start..start + W]);
            } else {
                let last = c.len() - 1;
                for (l, x) in v.iter_mut().enumerate() {
                    *x = c[(start + l).min(last)];
                }
            }
            Lanes(v)
        }
        let mut t = Target {
            r: [[Lanes([0.0; W]); 3]; 3],
            p: [Lanes([0.0; W]); 3],
        };
        for i in 0..3 {
            for j in 0..3 {
                t.r[i][j] = column(&self.rotation[3 * i + j], start);
            }
            t.p[i] = column(&self.position[i], start);
        }
        t
    }
}

impl From<&[FlangeFrame]> for FlangeBatch {
    fn from(frames: &[FlangeFrame]) -> Self {
        Self::from_frames(frames)
    }
}

impl Extend<FlangeFrame> for FlangeBatch {
    fn extend<I: IntoIterator<Item = FlangeFrame>>(&mut self, frames: I) {
        for frame in frames {
            self.push(&frame);
        }
    }
}

impl FromIterator<FlangeFrame> for FlangeBatch {
    fn from_iter<I: IntoIterator<Item = FlangeFrame>>(frames: I) -> Self {
        let mut batch = Self::new();
        batch.extend(frames);
        batch
    }
}

/// Solves every pose of `targets`: replaces the contents of `out` with one [`IkSolutions`] per
/// pose, in order, identical to what [`crate::solve_flange`] returns for that pose (bit for
/// bit).
///
/// Like `solve_flange`, the poses must hold finite numbers and rotation matrices (as
/// [`RobotModel::flange_target`] gives them) and `settings` should be valid
/// ([`SolverSettings::validate`]); no check is made here. No allocation beyond growing `out`.
///
/// ```
/// use urkin_kinematics::{FlangeBatch, IkSolutions, RobotModel, SolverSettings, solve_flange_batch};
/// use urkin_kinematics::solve_flange;
///
/// let robot = RobotModel::preset("ur10e")?;
/// let settings = SolverSettings::DEFAULT;
/// let mut targets = FlangeBatch::new();
/// for k in 0..20 {
///     let t = f64::from(k) * 0.05;
///     let pose = robot.forward(&[t, -1.2 + t, 1.4, -0.9, 1.1, 0.2])?;
///     targets.push(&robot.flange_target(&pose)?);
/// }
/// let mut out: Vec<IkSolutions> = Vec::new();
/// solve_flange_batch(&robot, &targets, &settings, &mut out);
/// assert_eq!(out.len(), 20);
/// for (i, solutions) in out.iter().enumerate() {
///     assert_eq!(*solutions, solve_flange(&robot, &targets.frame(i), &settings));
///     assert_eq!(solutions.valid_count(), 8);
/// }
/// # Ok::<(), urkin_kinematics::KinematicsError>(())
/// ```
pub fn solve_flange_batch(
    model: &RobotModel,
    targets: &FlangeBatch,
    settings: &SolverSettings,
    out: &mut Vec<IkSolutions>,
) {
    if model.calibration().is_some() {
        // Each slot of a calibrated arm iterates on its own seed target; nothing is shared
        // across poses for lanes to hold.
        out.resize(targets.len(), IkSolutions::unreachable());
        for (i, solutions) in out.iter_mut().enumerate() {
            crate::ik::solve_flange_into(model, &targets.frame(i), settings, solutions);
        }
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if crate::fastmath::has_avx512_fma() {
            // SAFETY: the CPU supports AVX-512F and FMA, checked just above.
            return unsafe { batch_avx512(model, targets, settings, out) };
        }
        if crate::fastmath::has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            return unsafe { batch_avx2(model, targets, settings, out) };
        }
    }
    batch_generic::<2>(model, targets, settings, out);
}

/// Eight lanes fill a 512-bit register (measured fastest here; 16 spill).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn batch_avx512(
    model: &RobotModel,
    targets: &FlangeBatch,
    settings: &SolverSettings,
    out: &mut Vec<IkSolutions>,
) {
    batch_generic::<8>(model, targets, settings, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn batch_avx2(
    model: &RobotModel,
    targets: &FlangeBatch,
    settings: &SolverSettings,
    out: &mut Vec<IkSolutions>,
) {
    batch_generic::<4>(model, targets, settings, out);
}

/// `W` poses at a time; lanes past the end of the batch repeat its last pose and are dropped.
#[inline(always)]
fn batch_generic<const W: usize>(
    model: &RobotModel,
    targets: &FlangeBatch,
    settings: &SolverSettings,
    out: &mut Vec<IkSolutions>,
) {
    let k = Consts::new(model, settings);
    let n = targets.len();
    // Every field of every result is overwritten, so results left from an earlier call are
    // reused as they are: only a batch longer than before initialises new ones.
    out.resize(n, IkSolutions::unreachable());
    let mut start = 0;
    while start < n {
        let core = solve_lanes::<W>(&k, &targets.lanes(start));
        let results = &mut out[start..(start + W).min(n)];
        for (l, solutions) in results.iter_mut().enumerate() {
            let view = LaneView { core: &core, l };
            assemble_into(&view, &settings.angles, model.limits(), solutions);
            map_to_controller_angles(&settings.angles, model, solutions);
        }
        start += W;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Every instruction-set path gives the same bits as the scalar solver.
    #[test]
    fn every_instruction_set_path_matches_the_scalar_solver() {
        let model = RobotModel::preset("ur5e").unwrap();
        let mut batch = FlangeBatch::new();
        let mut frames = Vec::new();
        for k in 0..37 {
            let t = f64::from(k) * 0.37;
            let q = [
                t,
                -1.0 + t,
                (3.0 * t).sin() * 3.0,
                0.3 - t,
                (t * 1.7).cos() * 3.1,
                t,
            ];
            let frame = crate::fk::flange_closed_form(model.dh(), &crate::DhAngles(q));
            batch.push(&frame);
            frames.push(frame);
        }
        // Exactly wrist-singular, elbow-singular and doubly singular (arm straight up, q5 = 0)
        // targets, and each moved out of reach.
        let specials = [
            [0.3, -1.0, 1.2, 0.4, 0.0, 0.2],
            [0.3, -1.0, 0.0, 0.4, 1.1, 0.2],
            [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0],
        ];
        for q in specials {
            let frame = crate::fk::flange_closed_form(model.dh(), &crate::DhAngles(q));
            let mut far = frame;
            far.position *= 10.0;
            for f in [frame, far] {
                batch.push(&f);
                frames.push(f);
            }
        }
        for settings in [SolverSettings::DEFAULT, SolverSettings::PAPER] {
            let scalar: Vec<IkSolutions> = frames
                .iter()
                .map(|f| crate::ik::solve_flange(&model, f, &settings))
                .collect();
            // Each path starts from stale results of other poses, which it must overwrite.
            let stale: Vec<IkSolutions> = scalar.iter().rev().cloned().collect();
            let mut out = Vec::new();
            batch_generic::<2>(&model, &batch, &settings, &mut out);
            assert_eq!(out, scalar, "baseline path");
            out.clone_from(&stale);
            batch_generic::<2>(&model, &batch, &settings, &mut out);
            assert_eq!(out, scalar, "baseline path over stale results");
            #[cfg(target_arch = "x86_64")]
            {
                if crate::fastmath::has_avx2_fma() {
                    out.clone_from(&stale);
                    // SAFETY: AVX2 and FMA are available, checked just above.
                    unsafe { batch_avx2(&model, &batch, &settings, &mut out) };
                    assert_eq!(out, scalar, "AVX2 path");
                } else {
                    eprintln!("AVX2 path not tested: this CPU lacks AVX2 or FMA");
                }
                if crate::fastmath::has_avx512_fma() {
                    out.clone_from(&stale);
                    // SAFETY: AVX-512F and FMA are available, checked just above.
                    unsafe { batch_avx512(&model, &batch, &settings, &mut out) };
                    assert_eq!(out, scalar, "AVX-512 path");
                } else {
                    eprintln!("AVX-512 path not tested: this CPU lacks AVX-512F or FMA");
                }
            }
        }
    }
}
