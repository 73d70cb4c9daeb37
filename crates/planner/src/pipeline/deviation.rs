//! How far the timed trajectory's TCP leaves the commanded path of the Cartesian segments, in
//! position and in orientation.

use nalgebra::Isometry3;

use super::PathSamples;
use crate::timing::ResampledState;

/// The distance and the angle of every exported sample's TCP from the path it is meant to follow.
pub(crate) struct PathDeviation {
    /// Per exported sample: the path step it lies in (between path samples `i` and `i + 1`).
    pub steps: Vec<usize>,
    /// Per exported sample: its TCP's distance from that step's piece of the path (m) and the
    /// angle between its orientation and the nearest commanded one there (rad); 0 on steps that
    /// follow no Cartesian path (PTP segments, jumps played as joint moves).
    pub deviations: Vec<(f64, f64)>,
    /// The exported sample farthest from the path, and its distance (m).
    pub largest: (usize, f64),
    /// The exported sample turned farthest from the path's orientation, and its angle (rad).
    pub largest_angle: (usize, f64),
}

impl PathDeviation {
    /// Measures the exported samples `states` (TCP poses `poses`) against the steps of `path`
    /// that follow a Cartesian path. Orientations are compared with the commanded poses within
    /// `tolerance` (m) of each sample ([`crate::geometry::CartesianPath::deviation_over`]).
    pub fn of(
        path: &PathSamples,
        states: &[ResampledState],
        poses: &[Isometry3<f64>],
        tolerance: f64,
    ) -> PathDeviation {
        let points = &path.points;
        let last_step = points.len().saturating_sub(2);
        let steps: Vec<usize> = states.iter().map(|s| s.interval.min(last_step)).collect();
        let deviations: Vec<(f64, f64)> = steps
            .iter()
            .zip(poses)
            .map(|(&i, pose)| {
                let (Some(a), Some(b)) = (points.get(i), points.get(i + 1)) else {
                    return (0.0, 0.0);
                };
                match &path.segments[b.segment].geometry {
                    Some(geometry) if path.steps[i].follows_path() => {
                        geometry.deviation_over(a.u_before(b), b.u, pose, tolerance)
                    }
                    _ => (0.0, 0.0),
                }
            })
            .collect();
        let largest_by = |part: fn(&(f64, f64)) -> f64| {
            deviations
                .iter()
                .map(part)
                .enumerate()
                .fold(
                    (0, 0.0),
                    |best, (k, d)| if d > best.1 { (k, d) } else { best },
                )
        };
        PathDeviation {
            largest: largest_by(|d| d.0),
            largest_angle: largest_by(|d| d.1),
            steps,
            deviations,
        }
    }

    /// The path steps holding an exported sample farther than `tolerance` (m) from the path or
    /// turned more than `angular_tolerance` (rad) from its orientation, in increasing order, each
    /// once.
    pub fn steps_beyond(&self, tolerance: f64, angular_tolerance: f64) -> Vec<usize> {
        let mut over: Vec<usize> = self
            .steps
            .iter()
            .zip(&self.deviations)
            .filter(|(_, (d, a))| *d > tolerance || *a > angular_tolerance)
            .map(|(i, _)| *i)
            .collect();
        over.dedup();
        over
    }
}
