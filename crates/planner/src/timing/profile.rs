//! Step 3: the time-optimal speed profile on the grid, by a backward (controllability) pass and
//! a forward (greedy maximum acceleration) pass on `x = sdot^2`, TOPP-RA style.
//!
//! On grid interval `i` (length `D`) the path acceleration `u = sddot` is constant, so `x` is
//! linear in `s`: `x_{i+1} = x_i + 2 D u_i`. Joint `j`'s acceleration is
//! `qdd_j = q_j'(s) u + q_j''(s) x`, linear in `(x, u)`. It is constrained at *both* ends of the
//! interval: at the start with `x_i`, and at the end with `x_{i+1} = x_i + 2 D u`, which is again
//! linear in `(x_i, u)`. Each of the twelve constraints `|A u + B x_i| <= a` reads, for fixed
//! `x_i`, `u` in `[-alpha - beta x_i, alpha - beta x_i]`, so the feasible `u` for a state is an
//! intersection of intervals and the controllable set of every grid point is an interval
//! `[0, K_i]` that can be computed exactly in closed form (no LP solver needed). Joint
//! velocities and Cartesian caps bound `x_i` directly (the maximum velocity curve).
//!
//! The backward pass computes `K_i`, the largest `x_i` from which the end can still be reached at
//! rest; the forward pass starts at rest and at every interval takes the largest `u` that keeps
//! the next state controllable. For this discretised problem that is the time-optimal profile:
//! every `x_i` is the largest value any feasible profile can have there, and time is decreasing
//! in every `x_i`.

use super::grid::Grid;

/// Below this `|A|`, a constraint row does not meaningfully involve `u` and is treated as a
/// bound on `x` alone (path derivatives are of order 1 with chordal parameterisation).
const TINY_COEFFICIENT: f64 = 1e-12;

/// `u` in `[-alpha - beta x, alpha - beta x]`.
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    alpha: f64,
    beta: f64,
}

/// The acceleration constraints of one grid interval as bounds on `u` for a given `x_i`.
#[derive(Debug, Clone, Copy)]
struct IntervalRows {
    rows: [Row; 12],
    n: usize,
    /// Bound on `x_i` from the rows that involve `x` only.
    x_max: f64,
}

impl IntervalRows {
    fn new(grid: &Grid, i: usize, amax: &[f64; 6], scale: f64) -> Self {
        let d = grid.delta(i);
        let (pa, pb) = (&grid.a[i], &grid.b[i]);
        let mut out = Self {
            rows: [Row::default(); 12],
            n: 0,
            x_max: f64::INFINITY,
        };
        for (j, &a) in amax.iter().enumerate() {
            let lim = scale * a;
            for (coef_a, coef_b) in [
                (pa.d1[j], pa.d2[j]),
                (pb.d1[j] + 2.0 * d * pb.d2[j], pb.d2[j]),
            ] {
                if coef_a.abs() > TINY_COEFFICIENT {
                    out.rows[out.n] = Row {
                        alpha: lim / coef_a.abs(),
                        beta: coef_b / coef_a,
                    };
                    out.n += 1;
                } else if coef_b != 0.0 {
                    out.x_max = out.x_max.min(lim / coef_b.abs());
                }
            }
        }
        out
    }

    /// Largest `x` (at most `limit`) for which the rows leave some `u`.
    ///
    /// The gap `g(x) = u_max(x) - u_min(x)` is the minimum of one line per pair of rows, so it is
    /// concave with `g(0) > 0`, and the feasible set is `[0, X]`. When `limit` is feasible (the
    /// common case: velocity limits bind first) one O(rows) test suffices. Otherwise the root
    /// `X` is approached from the right by the roots of the pair lines active at the current
    /// point: each such line lies above `g`, so its root is still at or right of `X`, and each
    /// step moves to a different piece of `g`, so a few steps of O(rows) reach it exactly.
    fn x_max(&self, limit: f64) -> f64 {
        let limit = limit.min(self.x_max);
        let rows = &self.rows[..self.n];
        if rows.is_empty() {
            return limit;
        }
        if !limit.is_finite() {
            return self.pair_bound();
        }
        let mut x = limit;
        for _ in 0..64 {
            let (mut hi, mut kh) = (f64::INFINITY, 0);
            let (mut lo, mut kl) = (f64::NEG_INFINITY, 0);
            for (r, row) in rows.iter().enumerate() {
                let h = row.alpha - row.beta * x;
                if h < hi {
                    (hi, kh) = (h, r);
                }
                let l = -row.alpha - row.beta * x;
                if l > lo {
                    (lo, kl) = (l, r);
                }
            }
            if hi >= lo {
                return x;
            }
            let slope = rows[kh].beta - rows[kl].beta;
            if slope.is_nan() || slope <= 0.0 {
                break;
            }
            let next = (rows[kh].alpha + rows[kl].alpha) / slope;
            if next >= x {
                return x.min(next);
            }
            x = next;
        }
        // Not expected; the exhaustive pair scan is exact.
        limit.min(self.pair_bound())
    }

    /// The smallest root over all pairs of rows: exactly `X` (O(rows^2)).
    fn pair_bound(&self) -> f64 {
        let rows = &self.rows[..self.n];
        let mut x = f64::INFINITY;
        for (r, p) in rows.iter().enumerate() {
            for q in &rows[r + 1..] {
                let gap = (p.beta - q.beta).abs();
                if gap > 0.0 {
                    x = x.min((p.alpha + q.alpha) / gap);
                }
            }
        }
        x
    }

    /// `[u_min, u_max]` at state `x` (may be empty only through rounding).
    fn u_range(&self, x: f64) -> (f64, f64) {
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for r in &self.rows[..self.n] {
            lo = lo.max(-r.alpha - r.beta * x);
            hi = hi.min(r.alpha - r.beta * x);
        }
        (lo, hi)
    }
}

/// Per-point and per-interval scale factors on the limits (1 = the limit itself); the
/// verification step lowers them where the continuous-time check finds an excess.
#[derive(Debug, Clone)]
pub(crate) struct Scales {
    /// Velocity scale at each grid point.
    pub velocity: Vec<f64>,
    /// Acceleration scale on each grid interval.
    pub acceleration: Vec<f64>,
}

/// `x = sdot^2` at the grid points and `u = sddot` on the intervals.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Profile {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
}

/// Computes the time-optimal profile for the grid. `cap_x[i]` is the bound on `x` at grid point
/// `i` from the Cartesian caps (already including any margin).
pub(crate) fn solve(
    grid: &Grid,
    vmax: &[f64; 6],
    amax: &[f64; 6],
    cap_x: &[f64],
    scales: &Scales,
) -> Profile {
    let n = grid.intervals();
    let rows: Vec<IntervalRows> = (0..n)
        .map(|i| IntervalRows::new(grid, i, amax, scales.acceleration[i]))
        .collect();

    // Maximum velocity curve (the end point is pinned at rest).
    let mut k = vec![0.0; n + 1];
    for i in 0..n {
        let p = grid.point(i);
        let mut bound = cap_x[i];
        for (d1, v) in p.d1.iter().zip(vmax) {
            let d1 = d1.abs();
            if d1 > 0.0 {
                bound = bound.min((scales.velocity[i] * v / d1).powi(2));
            }
        }
        k[i] = rows[i].x_max(bound);
    }

    // Backward pass: K_i = max x with some feasible u taking x to [0, K_{i+1}].
    for i in (0..n).rev() {
        let two_d = 2.0 * grid.delta(i);
        let next = k[i + 1];
        let mut bound = k[i];
        for r in &rows[i].rows[..rows[i].n] {
            let c = 1.0 - two_d * r.beta;
            if c > 0.0 {
                // Braking as hard as allowed must get down to K_{i+1}.
                bound = bound.min((next + two_d * r.alpha) / c);
            } else if c < 0.0 {
                // Accelerating as hard as allowed must not drive x negative.
                bound = bound.min(two_d * r.alpha / -c);
            }
        }
        k[i] = bound.max(0.0);
    }

    // Forward pass: from rest, the largest u that keeps the next state controllable.
    let mut x = vec![0.0; n + 1];
    let mut u = vec![0.0; n];
    for i in 0..n {
        let two_d = 2.0 * grid.delta(i);
        let (_, hi) = rows[i].u_range(x[i]);
        let target = (x[i] + two_d * hi).min(k[i + 1]);
        x[i + 1] = if target.is_nan() {
            k[i + 1]
        } else {
            target.max(0.0)
        };
        u[i] = (x[i + 1] - x[i]) / two_d;
    }
    Profile { x, u }
}

/// Time at each grid point: on an interval with constant `u`, `dt = 2 D / (sdot_a + sdot_b)`.
/// Fails with the offending grid point if the profile rests strictly inside the path.
pub(crate) fn times(grid: &Grid, x: &[f64]) -> Result<Vec<f64>, usize> {
    let mut t = Vec::with_capacity(x.len());
    t.push(0.0);
    for i in 0..grid.intervals() {
        let speed = x[i].sqrt() + x[i + 1].sqrt();
        if speed.is_nan() || speed <= 0.0 {
            return Err(i);
        }
        t.push(t[i] + 2.0 * grid.delta(i) / speed);
    }
    Ok(t)
}
