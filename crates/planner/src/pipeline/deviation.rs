//! How far the timed trajectory's TCP leaves the commanded path of the Cartesian segments, in
//! position and in orientation.

use super::PathSamples;
use super::caps::Ticks;
use crate::trajectory::TimedSample;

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
    /// Measures the exported samples of `ticks` against the steps of `path` that follow a
    /// Cartesian path. Orientations are compared with the commanded poses within `tolerance` (m)
    /// of each sample ([`crate::geometry::CartesianPath::deviation_over`]).
    pub fn of(path: &PathSamples, ticks: &Ticks, tolerance: f64) -> PathDeviation {
        let points = &path.points;
        let last_step = points.len().saturating_sub(2);
        let steps: Vec<usize> = ticks.intervals.iter().map(|&i| i.min(last_step)).collect();
        let deviations: Vec<(f64, f64)> = steps
            .iter()
            .zip(&ticks.samples)
            .map(|(&i, sample)| {
                let pose = &sample.tcp;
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

    /// Per jump of `path` played as a joint move: the largest distance and angle of the exported
    /// samples inside it (`samples`, in the steps `self.steps`) from the path between the jump's
    /// two ends. A singular crossing follows the path and is measured with it, not here.
    pub fn inside_jumps(
        &self,
        path: &PathSamples,
        samples: &[TimedSample],
        tolerance: f64,
    ) -> Vec<(f64, f64)> {
        path.jumps
            .iter()
            .map(|jump| {
                let (a, b) = (&path.points[jump.sample], &path.points[jump.end_sample]);
                let Some(geometry) = &path.segments[b.segment].geometry else {
                    return (0.0, 0.0);
                };
                if path.steps[jump.sample].follows_path() {
                    return (0.0, 0.0);
                }
                let (u0, u1) = (a.u_before(b), b.u);
                self.steps
                    .iter()
                    .zip(samples)
                    .filter(|(i, _)| (jump.sample..jump.end_sample).contains(i))
                    .map(|(_, sample)| geometry.deviation_over(u0, u1, &sample.tcp, tolerance))
                    .fold((0.0, 0.0), |m, d| (f64::max(m.0, d.0), f64::max(m.1, d.1)))
            })
            .collect()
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
