//! Step 4: exact continuous-time check of a profile, and the optimality certificate.
//!
//! The grid constraints hold at the grid points only. Between them, on interval `i` of segment
//! `k`, with `w` the distance from the interval start, the joint acceleration
//! `qdd_j(w) = q_j'(w) u + q_j''(w) (x_i + 2 u w)` is a quadratic in `w` (the spline is cubic,
//! `x` linear), with second derivative `5 u q_j'''`. So its largest magnitude is at an end or at
//! the vertex. The joint velocity `qd_j = q_j' sdot` has its extrema in time where `qdd_j = 0`,
//! i.e. at a root of that quadratic, or at an end. Both maxima are therefore computed exactly,
//! not sampled. The Cartesian chord speeds are `rate * sdot` with `sdot` monotone on an
//! interval, so their maxima are at the ends.

use super::grid::{self, Grid, SegmentCaps};
use super::profile::Profile;
use super::spline::JointSpline;
use super::{ConstraintKind, PeakUsage};

/// The check of one grid interval, as ratios to the (unscaled) limits.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct IntervalCheck {
    /// Largest joint acceleration ratio anywhere on the interval.
    pub acc: f64,
    /// Largest joint acceleration ratio at the interval ends.
    pub acc_ends: f64,
    /// Largest joint velocity ratio anywhere on the interval.
    pub vel: f64,
    /// Largest joint velocity ratio at the interval ends.
    pub vel_ends: f64,
    /// Largest Cartesian cap ratio on the interval (at an end).
    pub cap: f64,
}

/// The whole check.
#[derive(Debug, Clone)]
pub(crate) struct Check {
    pub intervals: Vec<IntervalCheck>,
    pub peak: PeakUsage,
    /// Tightest constraint at every grid point (velocity there, acceleration on either side,
    /// the enforced cap bound there).
    pub points: Vec<(ConstraintKind, f64)>,
}

impl Check {
    /// Largest velocity, acceleration and cap ratios over the path.
    pub(crate) fn worst(&self) -> (f64, f64, f64) {
        self.intervals.iter().fold((0.0, 0.0, 0.0), |(v, a, c), r| {
            (v.max(r.vel), a.max(r.acc), c.max(r.cap))
        })
    }
}

/// Real roots of `c0 + c1 w + c2 w^2` strictly inside `(0, d)`.
fn roots_inside(c0: f64, c1: f64, c2: f64, d: f64) -> [Option<f64>; 2] {
    let inside = |w: f64| (w.is_finite() && w > 0.0 && w < d).then_some(w);
    if c2 == 0.0 {
        return [if c1 != 0.0 { inside(-c0 / c1) } else { None }, None];
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return [None, None];
    }
    // The cancellation-free pair of formulas.
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    [inside(q / c2), if q != 0.0 { inside(c0 / q) } else { None }]
}

fn bump(slot: &mut (ConstraintKind, f64), kind: ConstraintKind, ratio: f64) {
    if ratio > slot.1 {
        *slot = (kind, ratio);
    }
}

/// Checks `profile` on `grid` against the unscaled limits and caps.
pub(crate) fn check(
    spline: &JointSpline,
    grid: &Grid,
    profile: &Profile,
    vmax: &[f64; 6],
    amax: &[f64; 6],
    caps: &[SegmentCaps],
) -> Check {
    let n = grid.intervals();
    let mut intervals = Vec::with_capacity(n);
    let mut peak = PeakUsage::default();
    let mut points = vec![(ConstraintKind::JointAcceleration(0), 0.0); n + 1];
    let mut third_seg = usize::MAX;
    let mut d3 = [0.0; 6];
    for i in 0..n {
        let piece = grid.pieces[i];
        if piece.seg != third_seg {
            third_seg = piece.seg;
            d3 = spline.third(piece.seg);
        }
        let d = grid.delta(i);
        let (xa, xb, u) = (profile.x[i], profile.x[i + 1], profile.u[i]);
        let (sa, sb) = (xa.sqrt(), xb.sqrt());
        let (pa, pb) = (&grid.a[i], &grid.b[i]);
        let mut r = IntervalCheck::default();
        for j in 0..6 {
            let fa = pa.d1[j] * u + pa.d2[j] * xa;
            let fb = pb.d1[j] * u + pb.d2[j] * xb;
            let va = pa.d1[j].abs() * sa;
            let vb = pb.d1[j].abs() * sb;
            bump(
                &mut points[i],
                ConstraintKind::JointAcceleration(j),
                fa.abs() / amax[j],
            );
            bump(
                &mut points[i + 1],
                ConstraintKind::JointAcceleration(j),
                fb.abs() / amax[j],
            );
            bump(
                &mut points[i],
                ConstraintKind::JointVelocity(j),
                va / vmax[j],
            );
            bump(
                &mut points[i + 1],
                ConstraintKind::JointVelocity(j),
                vb / vmax[j],
            );

            let mut acc = fa.abs().max(fb.abs());
            let mut vel = va.max(vb);
            let acc_ends = acc;
            let vel_ends = vel;
            let c1 = 3.0 * u * pa.d2[j] + d3[j] * xa;
            let c2 = 2.5 * u * d3[j];
            let at = |w: f64| {
                let (d1, d2) = spline.derivatives(piece.seg, piece.ta + w, j);
                let x = (xa + 2.0 * u * w).max(0.0);
                (d1 * u + d2 * x, d1.abs() * x.sqrt())
            };
            if c2 != 0.0 {
                let w = -c1 / (2.0 * c2);
                if w > 0.0 && w < d {
                    acc = acc.max(at(w).0.abs());
                }
            }
            for w in roots_inside(fa, c1, c2, d).into_iter().flatten() {
                vel = vel.max(at(w).1);
            }
            r.acc = r.acc.max(acc / amax[j]);
            r.acc_ends = r.acc_ends.max(acc_ends / amax[j]);
            r.vel = r.vel.max(vel / vmax[j]);
            r.vel_ends = r.vel_ends.max(vel_ends / vmax[j]);
            peak.velocity[j] = peak.velocity[j].max(vel / vmax[j]);
            peak.acceleration[j] = peak.acceleration[j].max(acc / amax[j]);
        }
        let c = &caps[piece.seg];
        let smax = sa.max(sb);
        if let Some(cap) = c.lin_cap {
            let ratio = c.lin_rate * smax / cap;
            r.cap = r.cap.max(ratio);
            peak.tcp_linear = Some(peak.tcp_linear.unwrap_or(0.0).max(ratio));
        }
        if let Some(cap) = c.ang_cap {
            let ratio = c.ang_rate * smax / cap;
            r.cap = r.cap.max(ratio);
            peak.tcp_angular = Some(peak.tcp_angular.unwrap_or(0.0).max(ratio));
        }
        intervals.push(r);
    }
    // The certificate measures the caps against the bound actually enforced (see
    // `grid::cap_bounds`), which coincides with the chord cap wherever neighbouring samples have
    // the same chord rate.
    for (i, b) in grid::cap_bounds(spline, grid, caps, 1.0).iter().enumerate() {
        let x = profile.x[i];
        for (kind, bound) in [
            (ConstraintKind::TcpLinearSpeed, b[0]),
            (ConstraintKind::TcpAngularSpeed, b[1]),
        ] {
            if bound.is_finite() && bound > 0.0 {
                bump(&mut points[i], kind, (x / bound).sqrt());
            }
        }
    }
    Check {
        intervals,
        peak,
        points,
    }
}
