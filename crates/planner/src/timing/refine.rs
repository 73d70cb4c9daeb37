//! Step 4b: the repair loop around steps 3 and 4, until the profile holds the limits in
//! continuous time and has an active constraint at every grid point.
//!
//! Each round solves the profile on the current grid, checks it exactly between grid points and
//! then, per grid interval:
//! - splits it where the grid is too coarse for the constraints: the interior excess over the
//!   end values is large, or a grid point next to it has no constraint within
//!   [`CERTIFICATE_TARGET`] (the profile switches inside the interval, or the constraint
//!   active at its far end is not yet active at its near end);
//! - otherwise, where the interior exceeds [`ACCEPTED_RATIO`] by a small factor, lowers the
//!   interval's limit scale by (the cube of) that factor, which costs a fraction of a percent
//!   of that limit there at most (the excess is below [`SPLIT_EXCESS`]).
//!
//! The excess between grid points shrinks with the square of the interval length, so a few
//! rounds suffice for smooth paths. When rounds or grid growth run out, a uniform time scaling
//! (`x` by `c^2` scales every velocity by `c` and acceleration by `c^2` exactly) brings the
//! profile within the limits regardless; only the certificate can then fall short.

use super::ACCEPTED_RATIO;
use super::grid::{self, Grid, SegmentCaps};
use super::profile::{self, Profile, Scales};
use super::spline::JointSpline;
use super::verify::{self, Check};

/// Scale on every limit used to build the profile: leaves room for the interior excess between
/// grid points that the check accepts without another round.
pub(crate) const ROW_SCALE: f64 = 1.0 - 1e-6;

/// Where the interior excess is small, the limits of the interval are scaled to this ratio
/// times the end values over the interior maximum: a little below [`ACCEPTED_RATIO`] so the
/// repair converges instead of approaching the accepted ratio from above.
const TIGHTEN_TARGET: f64 = ACCEPTED_RATIO - 1e-8;

/// An interval whose interior exceeds its end values by more than this fraction is split rather
/// than having its limits scaled down, so that scaling never costs more than about 0.1 %.
const SPLIT_EXCESS: f64 = 1e-3;

/// Limit scales are never lowered below this; an excess that would need more (only when the
/// grid can no longer be refined) is left to the final uniform time scaling.
const MIN_SCALE: f64 = 0.9;

/// Grid points whose tightest constraint is below this ratio get their intervals split.
const CERTIFICATE_TARGET: f64 = 0.995;

/// Rounds of check-and-repair before the uniform time scaling backstop.
const MAX_ROUNDS: usize = 10;

/// The grid may grow by splitting to at most this multiple of its initial size, and beyond its
/// initial size to at most [`MAX_GRID_INTERVALS`] intervals, which bounds the work of a
/// parameterisation to a few rounds over that many intervals however rough the input.
const MAX_GRID_GROWTH: usize = 16;

/// See [`MAX_GRID_GROWTH`].
const MAX_GRID_INTERVALS: usize = 40_000;

/// Most pieces one interval is split into in one round.
const MAX_PARTS: usize = 32;

/// The accepted profile with its grid and check.
pub(crate) struct Solution {
    pub grid: Grid,
    pub profile: Profile,
    pub check: Check,
}

/// Pieces needed to bring an excess, which shrinks with the square of the interval length, from
/// `have` to `want`.
fn parts_for(have: f64, want: f64) -> usize {
    let f = (have / want).sqrt().ceil();
    if f.is_finite() {
        (f as usize).clamp(2, MAX_PARTS)
    } else {
        MAX_PARTS
    }
}

/// Runs the rounds on the path and returns the accepted profile.
pub(crate) fn solve(
    spline: &JointSpline,
    caps: &[SegmentCaps],
    vmax: &[f64; 6],
    amax: &[f64; 6],
) -> Solution {
    let mut pieces = grid::initial_pieces(spline);
    let max_grid = (pieces.len() * MAX_GRID_GROWTH).min(MAX_GRID_INTERVALS.max(pieces.len()));
    let mut scales = Scales {
        velocity: vec![ROW_SCALE; pieces.len() + 1],
        acceleration: vec![ROW_SCALE; pieces.len()],
    };
    let mut round = 0;
    let (grid, mut profile, mut check) = loop {
        let grid = Grid::new(spline, pieces);
        let cap_x: Vec<f64> = grid::cap_bounds(spline, &grid, caps, ROW_SCALE)
            .iter()
            .map(|b| b[0].min(b[1]))
            .collect();
        let profile = profile::solve(&grid, vmax, amax, &cap_x, &scales);
        let check = verify::check(spline, &grid, &profile, vmax, amax, caps);
        round += 1;
        let parts = split_parts(&check, grid.intervals(), max_grid);
        let changed = tighten(&check, &parts, &mut scales);
        if !changed || round >= MAX_ROUNDS {
            break (grid, profile, check);
        }

        pieces = grid.pieces;
        if parts.iter().any(|&p| p > 1) {
            let (new_pieces, origin) = grid::split(&pieces, &parts);
            scales = split_scales(&scales, pieces.len(), &origin);
            pieces = new_pieces;
        }
    };

    let (v, a, c) = check.worst();
    let factor = 1.0_f64
        .min(ACCEPTED_RATIO / v)
        .min((ACCEPTED_RATIO / a).sqrt())
        .min(ACCEPTED_RATIO / c);
    if factor < 1.0 {
        let f2 = factor * factor;
        profile.x.iter_mut().for_each(|x| *x *= f2);
        profile.u.iter_mut().for_each(|u| *u *= f2);
        check = verify::check(spline, &grid, &profile, vmax, amax, caps);
    }
    Solution {
        grid,
        profile,
        check,
    }
}

/// How many parts each of the `n` grid intervals of a checked profile is split into: 4 next to a grid point
/// without a constraint within [`CERTIFICATE_TARGET`], enough for a large interior excess, and
/// at most `max_grid` intervals in all (else 2 each, else none split).
fn split_parts(check: &Check, n: usize, max_grid: usize) -> Vec<usize> {
    let mut parts = vec![1usize; n];
    for (i, &(_, ratio)) in check.points.iter().enumerate() {
        if ratio < CERTIFICATE_TARGET {
            for p in &mut parts[i.saturating_sub(1)..(i + 1).min(n)] {
                *p = (*p).max(4);
            }
        }
    }
    for (p, r) in parts.iter_mut().zip(&check.intervals) {
        let excess = |all: f64, ends: f64| {
            if all > ACCEPTED_RATIO && all > ends * (1.0 + SPLIT_EXCESS) {
                parts_for(all / ends - 1.0, 0.25 * SPLIT_EXCESS)
            } else {
                1
            }
        };
        *p = (*p)
            .max(excess(r.acc, r.acc_ends))
            .max(excess(r.vel, r.vel_ends));
    }
    if parts.iter().sum::<usize>() > max_grid {
        parts.iter_mut().for_each(|p| *p = (*p).min(2));
        if parts.iter().sum::<usize>() > max_grid {
            parts.fill(1);
        }
    }
    parts
}

/// Lowers the limit scales of the intervals that are not split (`parts[i] == 1`) and exceed
/// [`ACCEPTED_RATIO`] by a small factor. Whether anything changes (a split or a scale).
fn tighten(check: &Check, parts: &[usize], scales: &mut Scales) -> bool {
    let mut changed = false;
    for (i, r) in check.intervals.iter().enumerate() {
        if parts[i] > 1 {
            changed = true;
            continue;
        }
        // The new cap on the end values is below the current ones, so the profile must
        // change. The interior does not follow the ends exactly (other constraints move
        // too), so the correction is cubed to settle in one or two rounds.
        if r.acc > ACCEPTED_RATIO {
            let cap = r.acc_ends * (TIGHTEN_TARGET / r.acc).powi(3);
            if cap >= MIN_SCALE {
                let s = &mut scales.acceleration[i];
                *s = s.min(cap);
                changed = true;
            }
        }
        if r.vel > ACCEPTED_RATIO {
            let cap = r.vel_ends * (TIGHTEN_TARGET / r.vel).powi(3);
            if cap >= MIN_SCALE {
                for s in &mut scales.velocity[i..=i + 1] {
                    *s = s.min(cap);
                }
                changed = true;
            }
        }
    }
    changed
}

/// The limit scales after splitting `pieces` grid intervals (`origin[m]`: the interval new
/// interval `m` comes from): a grid point inside an old interval takes the lower of its ends.
fn split_scales(scales: &Scales, pieces: usize, origin: &[usize]) -> Scales {
    let mut velocity = Vec::with_capacity(origin.len() + 1);
    for (m, &o) in origin.iter().enumerate() {
        let inner = m > 0 && origin[m - 1] == o;
        velocity.push(if inner {
            scales.velocity[o].min(scales.velocity[o + 1])
        } else {
            scales.velocity[o]
        });
    }
    velocity.push(scales.velocity[pieces]);
    Scales {
        velocity,
        acceleration: origin.iter().map(|&o| scales.acceleration[o]).collect(),
    }
}
