//! Step 6 (jerk limit): the time-optimal trajectory averaged over a sliding time window.
//!
//! With `q(t)` the acceleration-limited motion (at rest on the first sample before 0 and on the
//! last after its duration `D`), the jerk-limited motion is its moving average over the last `T`
//! seconds, `qf(t) = (1 / T) * integral of q over [t - T, t]`. Then exactly
//!
//! - `qf' = (q(t) - q(t - T)) / T`, the mean of `q'` over the window,
//! - `qf'' = (q'(t) - q'(t - T)) / T`, the mean of `q''`,
//! - `qf''' = (q''(t) - q''(t - T)) / T`,
//!
//! so every bound on the joint positions, speeds and accelerations of `q` holds for `qf` (a mean
//! stays within the bounds of what it averages), and `|qf'''| <= 2 a / T` wherever `|q''| <= a`,
//! steps of `q''` at the spline's kinks and at the profile's switches included. With
//! `T = max_j 2 a_j / J_j` every joint's jerk is within its limit `J_j` at every instant, so
//! also every finite difference of the samples is: a third difference of samples `dt` apart,
//! over `dt^3`, is a weighted mean of `qf'''` over three periods. `qf` is at rest before 0 and
//! from `D + T` on, so the motion takes `T` longer.
//!
//! On each grid interval `q` is a polynomial of degree 6 in time (a cubic in `s`, `s`
//! quadratic in `t`), so four-point Gauss-Legendre quadrature integrates it exactly; the
//! integral from 0 is kept at every grid point, relative to the first sample for precision.
//!
//! The averaging leaves the geometric path where it bends (by about the joint acceleration
//! normal to the path times `T^2 / 24`); the planner measures that on the exported samples.

use super::{Motion, ResampledState};
use urkin_kinematics::Joints;

/// Nodes and weights of four-point Gauss-Legendre quadrature on `[0, 1]`.
const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// Joint positions relative to the first sample, and the path parameter: what is averaged.
type Averaged = [f64; 7];

/// The averaging window and the running integral of the motion.
#[derive(Debug, Clone)]
pub(crate) struct Smoothing {
    /// Window length `T` (s).
    pub window: f64,
    /// `integral of (q - q_first, s)` from 0 to each grid point's time.
    integral: Vec<Averaged>,
    /// Smallest and largest value of each joint over the path's samples.
    lower: Joints,
    upper: Joints,
}

/// The averaging window `T = max_j 2 a_j / J_j` (s) that keeps every joint's jerk within
/// `max_jerk` (rad/s^3) when its acceleration is within `max_acceleration` (rad/s^2): the time a
/// jerk limit adds to a motion.
pub fn jerk_window(max_acceleration: &Joints, max_jerk: &Joints) -> f64 {
    max_acceleration
        .iter()
        .zip(max_jerk)
        .map(|(a, j)| 2.0 * a / j)
        .fold(0.0, f64::max)
}

impl Smoothing {
    /// The running integral of `motion` for a window of `window` seconds.
    pub(crate) fn new(motion: &Motion, window: f64) -> Self {
        let mut integral = Vec::with_capacity(motion.t.len());
        let mut sum = [0.0; 7];
        integral.push(sum);
        for i in 0..motion.grid.intervals() {
            let part = motion.integral_in(i, motion.t[i + 1]);
            for (s, p) in sum.iter_mut().zip(part) {
                *s += p;
            }
            integral.push(sum);
        }
        let (lower, upper) = motion.spline.range();
        Self {
            window,
            integral,
            lower,
            upper,
        }
    }
}

impl Motion {
    /// `integral of (q - q_first, s)` over `[t_i, t]` inside grid interval `i`.
    fn integral_in(&self, i: usize, t: f64) -> Averaged {
        let (t0, q0) = (self.t[i], self.q_first());
        let h = t - t0;
        let mut out = [0.0; 7];
        if h <= 0.0 {
            return out;
        }
        for (node, weight) in GAUSS {
            let state = self.state_in(i, t0 + node * h);
            for j in 0..6 {
                out[j] += weight * h * (state.q[j] - q0[j]);
            }
            out[6] += weight * h * state.s;
        }
        out
    }

    fn q_first(&self) -> Joints {
        self.spline.eval(0, 0.0).q
    }

    /// `integral of (q - q_first, s)` from 0 to `t`: 0 before the start, growing by the last
    /// sample's values per second after the end.
    fn integral_to(&self, smooth: &Smoothing, t: f64) -> Averaged {
        if t <= 0.0 {
            return [0.0; 7];
        }
        let d = self.duration();
        if t >= d {
            let (last, q0) = (smooth.integral[smooth.integral.len() - 1], self.q_first());
            let end = self.spline.length();
            return std::array::from_fn(|j| {
                last[j] + (t - d) * if j < 6 { self.q_last[j] - q0[j] } else { end }
            });
        }
        let n = self.grid.intervals();
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n) - 1;
        let part = self.integral_in(i, t);
        std::array::from_fn(|j| smooth.integral[i][j] + part[j])
    }

    /// The acceleration-limited state at `t`, at rest before 0 and after the end.
    fn raw_at(&self, t: f64) -> ResampledState {
        if t <= 0.0 {
            return ResampledState {
                t,
                s: 0.0,
                q: self.q_first(),
                qd: [0.0; 6],
                qdd: [0.0; 6],
                interval: self.segment_interval[0],
            };
        }
        self.state_at(t)
    }

    /// The averaged state at `t`. Its path parameter is the mean of the window's, and its
    /// interval the one at that parameter: the averaged joints lie next to the path there (the
    /// mean of the joints and of the parameter differ by the path's curvature), whereas the
    /// middle of the window lags behind where the motion speeds up.
    pub(crate) fn smoothed_at(&self, smooth: &Smoothing, t: f64) -> ResampledState {
        let w = smooth.window;
        if t >= self.duration() + w {
            return self.end_state(t);
        }
        let (a, b) = (self.raw_at(t - w), self.raw_at(t));
        let (ia, ib) = (self.integral_to(smooth, t - w), self.integral_to(smooth, t));
        let q0 = self.q_first();
        let s = ((ib[6] - ia[6]) / w).clamp(0.0, self.spline.length());
        // A mean lies within the range of what it averages; the clamp only removes rounding
        // (an ulp beyond a sample that sits exactly on a joint limit would leave the limit).
        let (lo, hi) = (&smooth.lower, &smooth.upper);
        ResampledState {
            t,
            s,
            q: std::array::from_fn(|j| (q0[j] + (ib[j] - ia[j]) / w).clamp(lo[j], hi[j])),
            qd: std::array::from_fn(|j| (b.q[j] - a.q[j]) / w),
            qdd: std::array::from_fn(|j| (b.qd[j] - a.qd[j]) / w),
            interval: self.segment_interval[self.spline.segment_at(s)],
        }
    }
}
