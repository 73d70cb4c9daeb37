//! What a sweep samples, and how sample number `n` maps to a pose, independently of every other
//! sample (so any thread or shard can compute any sample, and the result does not depend on who
//! computed it).

use std::f64::consts::PI;

use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{Joints, RobotModel};

use crate::error::{AnalysisError, Result};
use crate::experiment::pose_at;

/// Most points along one axis of a Cartesian grid.
pub const MAX_POINTS_PER_AXIS: u64 = 1_000_000;

/// Points `origin + sum_a axes[a] * (ranges[a][0] + i_a * step)` for `i_a` in `0..counts[a]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianGrid {
    /// Grid origin (m, world frame).
    pub origin: Vector3<f64>,
    /// Three orthonormal axes (for a slice the third is the normal and its range is `[0, 0]`).
    pub axes: [Vector3<f64>; 3],
    /// Coordinate ranges along the axes (m).
    pub ranges: [[f64; 2]; 3],
    /// Grid spacing (m).
    pub step: f64,
    /// Points per axis.
    pub counts: [u64; 3],
}

impl CartesianGrid {
    /// A grid with `floor((hi - lo) / step) + 1` points per axis (both ends included when the
    /// range is a whole number of steps).
    pub fn new(
        origin: Vector3<f64>,
        axes: [Vector3<f64>; 3],
        ranges: [[f64; 2]; 3],
        step: f64,
    ) -> Result<CartesianGrid> {
        let mut counts = [1u64; 3];
        for a in 0..3 {
            let span = (ranges[a][1] - ranges[a][0]) / step;
            // The small slack keeps `[0, 1]` in steps of 0.1 at 11 points despite rounding.
            let n = (span + 1e-9).floor() + 1.0;
            if !(1.0..=MAX_POINTS_PER_AXIS as f64).contains(&n) {
                return Err(AnalysisError::Experiment(format!(
                    "a grid axis would have {n} points (range {:?}, resolution {step}); at most \
                     {MAX_POINTS_PER_AXIS}",
                    ranges[a]
                )));
            }
            counts[a] = n as u64;
        }
        Ok(CartesianGrid {
            origin,
            axes,
            ranges,
            step,
            counts,
        })
    }

    /// Number of points.
    pub fn len(&self) -> u64 {
        self.counts.iter().product()
    }

    /// Whether the grid is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Grid indices of point `id` (the first axis varies fastest).
    pub fn indices(&self, id: u64) -> [u64; 3] {
        let i = id % self.counts[0];
        let j = (id / self.counts[0]) % self.counts[1];
        let k = id / (self.counts[0] * self.counts[1]);
        [i, j, k]
    }

    /// Coordinates of a point along the three axes (m).
    pub fn coordinates(&self, idx: [u64; 3]) -> [f64; 3] {
        std::array::from_fn(|a| self.ranges[a][0] + idx[a] as f64 * self.step)
    }

    /// World position of a point.
    pub fn position(&self, idx: [u64; 3]) -> Vector3<f64> {
        let c = self.coordinates(idx);
        self.origin + self.axes[0] * c[0] + self.axes[1] * c[1] + self.axes[2] * c[2]
    }
}

/// The orientations every point of a Cartesian region is tried with.
#[derive(Debug, Clone, PartialEq)]
pub enum Orientations {
    /// Given orientations.
    List(Vec<UnitQuaternion<f64>>),
    /// `count` uniform samples of SO(3); orientation `i` depends only on `(seed, i)`.
    Random {
        /// How many.
        count: u32,
        /// Seed.
        seed: u64,
    },
}

impl Orientations {
    /// Number of orientations.
    pub fn len(&self) -> u32 {
        match self {
            Orientations::List(l) => l.len() as u32,
            Orientations::Random { count, .. } => *count,
        }
    }

    /// Whether there are none (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// All orientations, in id order.
    pub fn resolve(&self) -> Vec<UnitQuaternion<f64>> {
        match self {
            Orientations::List(l) => l.clone(),
            Orientations::Random { count, seed } => {
                (0..*count).map(|i| uniform_rotation(*seed, i)).collect()
            }
        }
    }
}

/// A random generator for item `index` of a seeded sequence: its own ChaCha stream, so items can
/// be drawn in any order, on any thread, and still come out the same.
pub fn item_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// A uniformly distributed rotation (Shoemake's method: a uniform point on the unit 3-sphere).
pub fn uniform_rotation(seed: u64, index: u32) -> UnitQuaternion<f64> {
    let mut rng = item_rng(seed, u64::from(index));
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = Quaternion::new(
        b * (2.0 * PI * u3).cos(),
        a * (2.0 * PI * u2).sin(),
        a * (2.0 * PI * u2).cos(),
        b * (2.0 * PI * u3).sin(),
    );
    UnitQuaternion::from_quaternion(q)
}

/// A sweep region.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// Grid points times orientations.
    Cartesian {
        /// The points.
        grid: CartesianGrid,
        /// The orientations tried at each point.
        orientations: Orientations,
    },
    /// A grid over joint space (`counts[i]` values from `lower[i]` to `upper[i]`).
    JointGrid {
        /// Lower ends (rad).
        lower: Joints,
        /// Upper ends (rad).
        upper: Joints,
        /// Values per joint.
        counts: [u64; 6],
    },
    /// Seeded uniform joint vectors in a box.
    JointRandom {
        /// How many.
        count: u64,
        /// Seed.
        seed: u64,
        /// Lower ends (rad).
        lower: Joints,
        /// Upper ends (rad).
        upper: Joints,
    },
    /// Given joint vectors.
    Joints(Vec<Joints>),
}

impl Region {
    /// Number of samples (saturating: validation rejects anything near `u64::MAX`).
    pub fn len(&self) -> u64 {
        match self {
            Region::Cartesian { grid, orientations } => grid
                .counts
                .iter()
                .try_fold(u64::from(orientations.len()), |acc, &c| acc.checked_mul(c))
                .unwrap_or(u64::MAX),
            Region::JointGrid { counts, .. } => counts
                .iter()
                .try_fold(1u64, |acc, &c| acc.checked_mul(c))
                .unwrap_or(u64::MAX),
            Region::JointRandom { count, .. } => *count,
            Region::Joints(list) => list.len() as u64,
        }
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The region's kind as written in experiment files.
    pub fn kind(&self) -> &'static str {
        match self {
            Region::Cartesian { grid, .. }
                if grid.counts[2] == 1 && grid.ranges[2] == [0.0, 0.0] =>
            {
                "slice"
            }
            Region::Cartesian { .. } => "box",
            Region::JointGrid { .. } => "joint-grid",
            Region::JointRandom { .. } => "joint-random",
            Region::Joints(_) => "joints",
        }
    }
}

/// Where one sample is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplePoint {
    /// Global sample number within the sweep.
    pub sample: u64,
    /// Grid point (Cartesian) or joint vector (joint regions) number.
    pub position_id: u64,
    /// Orientation number (0 for joint regions).
    pub orientation_id: u32,
    /// Grid indices along the three axes (joint regions: the position id and zeros).
    pub grid: [u64; 3],
    /// Coordinates along the grid axes (m); joint regions: the TCP position.
    pub coordinates: [f64; 3],
    /// The TCP pose in the world frame.
    pub pose: Isometry3<f64>,
    /// The joint vector the pose came from (joint regions).
    pub joints: Option<Joints>,
}

/// Maps sample numbers to poses for one region; built once per sweep and shared by all workers.
#[derive(Debug, Clone)]
pub struct Sampler<'a> {
    model: &'a RobotModel,
    region: &'a Region,
    orientations: Vec<UnitQuaternion<f64>>,
}

impl<'a> Sampler<'a> {
    /// A sampler for `region` on `model`.
    pub fn new(model: &'a RobotModel, region: &'a Region) -> Sampler<'a> {
        let orientations = match region {
            Region::Cartesian { orientations, .. } => orientations.resolve(),
            _ => Vec::new(),
        };
        Sampler {
            model,
            region,
            orientations,
        }
    }

    fn joint_sample(&self, sample: u64, q: Joints) -> Result<SamplePoint> {
        let pose = self.model.forward(&q)?;
        let t = pose.translation.vector;
        Ok(SamplePoint {
            sample,
            position_id: sample,
            orientation_id: 0,
            grid: [sample, 0, 0],
            coordinates: [t.x, t.y, t.z],
            pose,
            joints: Some(q),
        })
    }

    /// Sample number `sample` (< the region's length).
    pub fn at(&self, sample: u64) -> Result<SamplePoint> {
        match self.region {
            Region::Cartesian { grid, .. } => {
                let n_orient = self.orientations.len() as u64;
                let position_id = sample / n_orient;
                let orientation_id = (sample % n_orient) as u32;
                let idx = grid.indices(position_id);
                Ok(SamplePoint {
                    sample,
                    position_id,
                    orientation_id,
                    grid: idx,
                    coordinates: grid.coordinates(idx),
                    pose: pose_at(
                        &grid.position(idx),
                        &self.orientations[orientation_id as usize],
                    ),
                    joints: None,
                })
            }
            Region::JointGrid {
                lower,
                upper,
                counts,
            } => {
                let mut rest = sample;
                let mut q = [0.0; 6];
                for i in 0..6 {
                    let k = rest % counts[i];
                    rest /= counts[i];
                    q[i] = if counts[i] == 1 {
                        lower[i]
                    } else {
                        lower[i] + (upper[i] - lower[i]) * k as f64 / (counts[i] - 1) as f64
                    };
                }
                self.joint_sample(sample, q)
            }
            Region::JointRandom {
                seed, lower, upper, ..
            } => {
                let mut rng = item_rng(*seed, sample);
                let q = std::array::from_fn(|i| {
                    let u: f64 = rng.random();
                    lower[i] + (upper[i] - lower[i]) * u
                });
                self.joint_sample(sample, q)
            }
            Region::Joints(list) => self.joint_sample(sample, list[sample as usize]),
        }
    }
}
