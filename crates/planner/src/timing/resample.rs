//! Step 5: evaluating the timed path at arbitrary times and at the controller rate.
//!
//! On grid interval `i` the path acceleration `u` is constant, so after a time `tau` into the
//! interval `s = s_i + sdot_i tau + u tau^2 / 2` and `sdot = sdot_i + u tau` exactly; joint
//! states follow from the same spline the profile was computed on:
//! `qd = q'(s) sdot`, `qdd = q'(s) u + q''(s) sdot^2`. The continuous trajectory is therefore
//! C1 in time with bounded, piecewise continuous `qdd`, which is what makes finite differences of
//! the samples obey the limits: a first difference is the mean of `qd` over the tick interval
//! and a central second difference is a (triangle-)weighted mean of `qdd` over two tick
//! intervals, and the verification step bounds both continuous quantities everywhere.

use super::{Motion, ResampledState, TimingError};

/// Largest number of ticks a single resampling may produce (about 2.8 h at 2 ms), so a bad
/// period cannot exhaust memory.
pub(crate) const MAX_TICKS: usize = 5_000_000;

/// Ticks within this fraction of a period of the end time count as the end tick, so rounding
/// in `duration / period` does not add a spurious extra hold tick.
const END_SNAP: f64 = 1e-9;

impl Motion {
    /// The state `tau` seconds into grid interval `i`.
    pub(crate) fn state_in(&self, i: usize, t: f64) -> ResampledState {
        let piece = self.grid.pieces[i];
        let d = self.grid.delta(i);
        let tau = (t - self.t[i]).clamp(0.0, self.t[i + 1] - self.t[i]);
        let sdot0 = self.profile.x[i].sqrt();
        let u = self.profile.u[i];
        let w = (sdot0 * tau + 0.5 * u * tau * tau).clamp(0.0, d);
        let sdot = (sdot0 + u * tau).max(0.0);
        let p = self.spline.eval(piece.seg, piece.ta + w);
        ResampledState {
            t,
            s: self.spline.knot(piece.seg) + piece.ta + w,
            q: p.q,
            qd: std::array::from_fn(|j| p.d1[j] * sdot),
            qdd: std::array::from_fn(|j| p.d1[j] * u + p.d2[j] * sdot * sdot),
            interval: self.segment_interval[piece.seg],
        }
    }

    /// The final state, at rest on the last sample exactly, reported at time `t`.
    pub(crate) fn end_state(&self, t: f64) -> ResampledState {
        ResampledState {
            t,
            s: self.spline.length(),
            q: self.q_last,
            qd: [0.0; 6],
            qdd: [0.0; 6],
            interval: self.last_interval,
        }
    }

    /// Duration of the acceleration-limited motion.
    pub(crate) fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// Duration of the exported motion: with a jerk limit, longer by the averaging window.
    pub(crate) fn total_duration(&self) -> f64 {
        self.duration() + self.smooth.as_ref().map_or(0.0, |s| s.window)
    }

    /// The exported state at `t`: the averaged one with a jerk limit.
    pub(crate) fn exported_at(&self, t: f64) -> ResampledState {
        match &self.smooth {
            Some(smooth) => self.smoothed_at(smooth, t),
            None => self.state_at(t),
        }
    }

    /// The state at time `t` (clamped to `[0, duration]` for the motion; after the end the
    /// arm rests on the last sample).
    pub(crate) fn state_at(&self, t: f64) -> ResampledState {
        if t >= self.duration() {
            return self.end_state(t);
        }
        let t = t.max(0.0);
        let n = self.grid.intervals();
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n) - 1;
        self.state_in(i, t)
    }

    /// Samples at `k * period` for `k = 0 ..= K`, `K = ceil(duration / period)`; the last one is
    /// the end state (a hold of less than one period if the duration is not a whole number of
    /// periods).
    pub(crate) fn resample<T, E: From<TimingError>>(
        &self,
        period: f64,
        mut each: impl FnMut(ResampledState) -> Result<T, E>,
    ) -> Result<Vec<T>, E> {
        let ticks = (self.total_duration() / period - END_SNAP).ceil().max(1.0);
        if ticks.is_nan() || ticks >= MAX_TICKS as f64 {
            return Err(TimingError::TooManySamples {
                ticks: ticks + 1.0,
                limit: MAX_TICKS,
            }
            .into());
        }
        let last = ticks as usize;
        let n = self.grid.intervals();
        let mut out = Vec::with_capacity(last + 1);
        if let Some(smooth) = &self.smooth {
            for k in 0..last {
                out.push(each(self.smoothed_at(smooth, k as f64 * period))?);
            }
        } else {
            let mut i = 0;
            for k in 0..last {
                let t = k as f64 * period;
                while i + 1 < n && t >= self.t[i + 1] {
                    i += 1;
                }
                out.push(each(self.state_in(i, t))?);
            }
        }
        out.push(each(self.end_state(last as f64 * period))?);
        Ok(out)
    }
}
