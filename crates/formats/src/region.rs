//! What a sweep samples, as an experiment file defines it: a Cartesian grid with orientations or
//! a set of joint vectors. Plain data; `urkin-analysis` maps sample numbers to poses.

use nalgebra::{UnitQuaternion, Vector3};
use urkin_kinematics::Joints;

use crate::experiment::ExperimentError;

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
    ) -> Result<CartesianGrid, ExperimentError> {
        let mut counts = [1u64; 3];
        for a in 0..3 {
            let span = (ranges[a][1] - ranges[a][0]) / step;
            // The small slack keeps `[0, 1]` in steps of 0.1 at 11 points despite rounding.
            let n = (span + 1e-9).floor() + 1.0;
            if !(1.0..=MAX_POINTS_PER_AXIS as f64).contains(&n) {
                return Err(ExperimentError::Invalid(format!(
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
