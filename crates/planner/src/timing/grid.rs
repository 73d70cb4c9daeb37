//! Step 2: the discretisation grid in `s` on which the time-optimal profile is computed.
//!
//! The grid contains every spline knot and subdivides each segment further, so that constraint
//! coefficients do not change much within a grid interval. Each grid interval lies inside one
//! spline segment; the path derivatives at both of its ends are cached from that segment, which
//! is also the segment the resampler evaluates for ticks in the interval.

use super::spline::{JointSpline, PathPoint};

/// Grid intervals the initial grid aims for over the whole path (on top of the minimum per
/// segment). Enough that the interior excess of the constraints between grid points is of
/// order 1e-6 for smooth paths, and few enough that the passes stay far below a millisecond
/// per thousand samples.
const TARGET_INTERVALS: f64 = 2000.0;

/// Every spline segment is split at least this often, so that the third-derivative jumps at the
/// knots are resolved on both sides.
const MIN_PIECES_PER_SEGMENT: usize = 2;

/// One grid interval: local coordinates `[ta, tb]` inside spline segment `seg`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub seg: usize,
    pub ta: f64,
    pub tb: f64,
}

/// Cartesian chord rates and caps of one spline segment.
///
/// The TCP is modelled as moving along the chord between the poses of the two knots of the
/// segment at a constant rate per unit `s` (`lin_rate` m/rad, `ang_rate` rad/rad), so its speed
/// is `rate * sdot` and, `sdot` being monotone within a grid interval, its largest value on an
/// interval is at one of the ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct SegmentCaps {
    pub lin_rate: f64,
    pub ang_rate: f64,
    pub lin_cap: Option<f64>,
    pub ang_cap: Option<f64>,
}

impl SegmentCaps {
    /// Largest `sdot^2` the linear and the angular cap allow on this segment (infinite where
    /// there is no cap or no motion), with each cap scaled by `scale`.
    fn x_bounds(&self, scale: f64) -> [f64; 2] {
        let bound = |cap: Option<f64>, rate: f64| match cap {
            Some(c) if rate > 0.0 => (scale * c / rate).powi(2),
            _ => f64::INFINITY,
        };
        [
            bound(self.lin_cap, self.lin_rate),
            bound(self.ang_cap, self.ang_rate),
        ]
    }
}

/// The Cartesian caps as bounds on `x = sdot^2` at every grid point, `[linear, angular]`.
///
/// The chord model gives each segment a constant bound, a staircase in `s`. Enforcing the
/// staircase literally makes the optimal profile brake at full joint deceleration before every
/// knot where the bound steps down, and the chord rates of a sampled Cartesian move step a
/// little at every knot, so the motion would chatter between full deceleration and cruise. The
/// bound used instead is continuous: at a knot the smaller of the two adjacent segments' bounds,
/// and linear in `s` in between. It never exceeds the segment's own bound (both of its knot
/// values are at most that), so the chord speed cap holds everywhere; and because `x` is also
/// linear on every grid interval, holding it at the grid points holds it in between. Next to an
/// uncapped segment the bound is the capped neighbour's at the shared knot and infinite inside.
pub(crate) fn cap_bounds(
    spline: &JointSpline,
    grid: &Grid,
    caps: &[SegmentCaps],
    scale: f64,
) -> Vec<[f64; 2]> {
    let own: Vec<[f64; 2]> = caps.iter().map(|c| c.x_bounds(scale)).collect();
    let mut knot = vec![[f64::INFINITY; 2]; own.len() + 1];
    for (k, b) in own.iter().enumerate() {
        for c in 0..2 {
            knot[k][c] = knot[k][c].min(b[c]);
            knot[k + 1][c] = knot[k + 1][c].min(b[c]);
        }
    }
    let at = |seg: usize, tau: f64| -> [f64; 2] {
        let h = spline.segment_length(seg);
        if tau <= 0.0 {
            return knot[seg];
        }
        if tau >= h {
            return knot[seg + 1];
        }
        let f = tau / h;
        std::array::from_fn(|c| {
            if own[seg][c].is_finite() {
                knot[seg][c] + f * (knot[seg + 1][c] - knot[seg][c])
            } else {
                f64::INFINITY
            }
        })
    };
    let mut out = Vec::with_capacity(grid.intervals() + 1);
    for p in &grid.pieces {
        out.push(at(p.seg, p.ta));
    }
    if let Some(p) = grid.pieces.last() {
        out.push(at(p.seg, p.tb));
    }
    out
}

/// The grid with the path derivatives cached at both ends of every interval.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    pub pieces: Vec<Piece>,
    /// Global `s` of each grid point (`pieces.len() + 1` of them).
    pub s: Vec<f64>,
    /// Derivatives at the start of each interval.
    pub a: Vec<PathPoint>,
    /// Derivatives at the end of each interval.
    pub b: Vec<PathPoint>,
}

impl Grid {
    pub(crate) fn new(spline: &JointSpline, pieces: Vec<Piece>) -> Self {
        let mut s = Vec::with_capacity(pieces.len() + 1);
        s.push(0.0);
        let mut a = Vec::with_capacity(pieces.len());
        let mut b = Vec::with_capacity(pieces.len());
        for p in &pieces {
            // The segment's own end is the next knot exactly, so knot times are not perturbed by
            // accumulated rounding.
            let end = if p.tb == spline.segment_length(p.seg) {
                spline.knot(p.seg + 1)
            } else {
                spline.knot(p.seg) + p.tb
            };
            s.push(end);
            a.push(spline.eval(p.seg, p.ta));
            b.push(spline.eval(p.seg, p.tb));
        }
        Self { pieces, s, a, b }
    }

    /// Number of intervals.
    pub(crate) fn intervals(&self) -> usize {
        self.pieces.len()
    }

    /// Length of interval `i` in `s`.
    pub(crate) fn delta(&self, i: usize) -> f64 {
        self.pieces[i].tb - self.pieces[i].ta
    }

    /// Derivatives at grid point `i` (from the interval leaving it, or the last one arriving).
    pub(crate) fn point(&self, i: usize) -> &PathPoint {
        if i < self.a.len() {
            &self.a[i]
        } else {
            &self.b[i - 1]
        }
    }
}

/// The initial grid: each segment cut into equal pieces, roughly uniform in `s` over the path.
pub(crate) fn initial_pieces(spline: &JointSpline) -> Vec<Piece> {
    let total = spline.length();
    let mut pieces = Vec::new();
    for seg in 0..spline.segments() {
        let h = spline.segment_length(seg);
        let wanted = (h / total * TARGET_INTERVALS).ceil();
        let m = if wanted.is_finite() {
            (wanted as usize).max(MIN_PIECES_PER_SEGMENT)
        } else {
            MIN_PIECES_PER_SEGMENT
        };
        for j in 0..m {
            let ta = h * j as f64 / m as f64;
            let tb = if j + 1 == m {
                h
            } else {
                h * (j + 1) as f64 / m as f64
            };
            pieces.push(Piece { seg, ta, tb });
        }
    }
    pieces
}

/// Splits interval `i` into `parts[i]` equal pieces (1 keeps it). Returns the new pieces and,
/// for each new interval, the index of the old interval it came from.
pub(crate) fn split(pieces: &[Piece], parts: &[usize]) -> (Vec<Piece>, Vec<usize>) {
    let total: usize = parts.iter().sum();
    let mut out = Vec::with_capacity(total);
    let mut origin = Vec::with_capacity(total);
    for (i, (p, &m)) in pieces.iter().zip(parts).enumerate() {
        let mut ta = p.ta;
        for k in 1..=m {
            let tb = if k == m {
                p.tb
            } else {
                p.ta + (p.tb - p.ta) * k as f64 / m as f64
            };
            if tb > ta {
                out.push(Piece { seg: p.seg, ta, tb });
                origin.push(i);
                ta = tb;
            }
        }
    }
    (out, origin)
}
