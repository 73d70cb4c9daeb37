//! How sample number `n` of a sweep's region maps to a pose, independently of every other
//! sample (so any thread or shard can compute any sample, and the result does not depend on who
//! computed it). The regions themselves are defined with the experiment file format
//! (`urkin_formats::region`).

use std::f64::consts::PI;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{Joints, RobotModel};

pub use urkin_formats::region::{CartesianGrid, MAX_POINTS_PER_AXIS, Orientations, Region};

use crate::error::Result;

/// All orientations of `orientations`, in id order (random ones drawn by [`uniform_rotation`]).
pub fn resolve_orientations(orientations: &Orientations) -> Vec<UnitQuaternion<f64>> {
    match orientations {
        Orientations::List(l) => l.clone(),
        Orientations::Random { count, seed } => {
            (0..*count).map(|i| uniform_rotation(*seed, i)).collect()
        }
    }
}

/// A world pose from a position and an orientation.
fn pose_at(position: &Vector3<f64>, rotation: &UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(*position), *rotation)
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
            Region::Cartesian { orientations, .. } => resolve_orientations(orientations),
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
