//! Step 1: the geometric path `q(s)`, a piecewise cubic per joint through the samples: C1
//! everywhere, C2 where the samples are smooth and every joint moves monotonically, and never
//! outside the range of the two samples a segment joins, per joint.
//!
//! The parameter `s` is the cumulative joint-space chord length (Euclidean norm of the joint
//! differences, in rad). Chordal knots keep `|q'(s)|` close to 1 everywhere, so the speed along
//! the path `sdot` stays of the same size as the joint speeds and no segment is squeezed into a
//! tiny parameter range.
//!
//! Between kinks the curve is the C2 cubic spline (natural at the ends of the path), so `q''`
//! and with it the joint accelerations are continuous along smooth stretches. A knot where the
//! chords turn by more than [`KINK_ANGLE`] (a corner between two Cartesian moves, say) is a kink:
//! a C2 spline through it would ring for several samples, bulging the path between the samples,
//! which moves the TCP off the Cartesian path and faster than the chord speed the caps are
//! defined on. At a kink the tangent is that of the parabola through it and its neighbours, and
//! the neighbours get one-sided parabola tangents from their smooth side; the C2 pieces are
//! clamped to those, so a corner bends only the two segments next to it. `q''` jumps at kinks
//! and at the knots next to them; the profile and the verification take `q'` and `q''` of each
//! grid interval from that interval's own segment, and `qd` only needs `q'` continuous to be
//! continuous in time, so the jumps are handled exactly. Straight lines are reproduced exactly
//! (so the straight-line case stays analytic).
//!
//! Last, every tangent is limited per joint so that each segment's cubic is monotone between its
//! two knot values (Fritsch and Carlson's condition, in its square form): at a knot where a
//! joint's samples turn back or stand still, that joint's tangent is zero, and elsewhere it has
//! the sign of both adjacent chords and at most three times the smaller of them. A monotone cubic
//! stays between its end values, so the path never leaves the range of the samples it joins: a
//! joint whose samples lie within its position limits stays within them at every instant, also
//! where it reverses (a C2 or a Bessel tangent there would overshoot the turning sample). On
//! smooth monotone data the spline tangents are close to the chords and are left alone, so the
//! curve stays C2 there; where a tangent is limited, `q''` jumps at that knot and its neighbours,
//! which the profile and the verification handle like the jumps at kinks.
//!
//! The curve is stored as knot values and tangents and evaluated in the Hermite basis, which
//! returns the knot values bit-exactly at both ends of every segment. Every later step evaluates
//! the path through [`JointSpline::eval`] only, so the derivatives the time-optimal profile is
//! built from are exactly the ones the resampler uses.

use urkin_kinematics::Joints;

/// Position, first and second derivative with respect to `s` at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathPoint {
    pub q: Joints,
    pub d1: Joints,
    pub d2: Joints,
}

/// Piecewise cubic Hermite interpolation through `(s_k, q_k)` with tangents `m_k`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointSpline {
    s: Vec<f64>,
    q: Vec<Joints>,
    m: Vec<Joints>,
}

impl JointSpline {
    /// Fits the curve. `s` must be strictly increasing and as long as `q` (at least 2); the
    /// caller guarantees both (repeated samples are merged before this).
    pub(crate) fn new(s: Vec<f64>, q: Vec<Joints>) -> Self {
        debug_assert!(s.len() == q.len() && s.len() >= 2);
        let n = s.len() - 1;
        let h: Vec<f64> = (0..n).map(|k| s[k + 1] - s[k]).collect();
        let d: Vec<Joints> = (0..n)
            .map(|k| std::array::from_fn(|j| (q[k + 1][j] - q[k][j]) / h[k]))
            .collect();
        let mut m = vec![[0.0; 6]; n + 1];
        if n == 1 {
            // A straight segment: monotone per joint already.
            m[0] = d[0];
            m[1] = d[0];
            return Self { s, q, m };
        }
        // Kinks get the Bessel tangent; their neighbours the tangent of the parabola through the
        // next two knots away from the kink, which is consistent with the smooth data on that
        // side, so the C2 pieces clamped to them do not ring. Knots between two kinks are kinks.
        let cos_kink = KINK_ANGLE.cos();
        let mut kink = vec![false; n + 1];
        for k in 1..n {
            let dot: f64 = (0..6).map(|j| d[k - 1][j] * d[k][j]).sum();
            kink[k] = dot < cos_kink * norm(&d[k - 1]) * norm(&d[k]);
        }
        for k in 1..n {
            if kink[k - 1] && kink[k + 1] {
                kink[k] = true;
            }
        }
        let bessel = |k: usize| -> Joints {
            let (ha, hb) = (h[k - 1], h[k]);
            std::array::from_fn(|j| (hb * d[k - 1][j] + ha * d[k][j]) / (ha + hb))
        };
        // Derivative, at the knot that segment `near` touches and segment `far` (adjacent to
        // `near`) does not, of the parabola through the three knots of the two segments.
        let one_sided = |near: usize, far: Option<usize>| -> Joints {
            match far {
                Some(f) => {
                    let w = h[near] / (h[near] + h[f]);
                    std::array::from_fn(|j| d[near][j] + w * (d[near][j] - d[f][j]))
                }
                None => d[near],
            }
        };
        let mut fixed = vec![false; n + 1];
        for k in 0..=n {
            if kink[k] {
                m[k] = bessel(k);
                fixed[k] = true;
            } else if k < n && kink[k + 1] {
                // Left neighbour of a kink: use the segments to its left.
                m[k] = if k == 0 {
                    d[0]
                } else {
                    one_sided(k - 1, (k >= 2).then(|| k - 2))
                };
                fixed[k] = true;
            } else if k > 0 && kink[k - 1] {
                m[k] = if k == n {
                    d[n - 1]
                } else {
                    one_sided(k, (k + 1 < n).then_some(k + 1))
                };
                fixed[k] = true;
            }
        }
        let mut bounds = vec![0];
        bounds.extend((1..n).filter(|&k| fixed[k]));
        bounds.push(n);
        for w in bounds.windows(2) {
            let (a, b) = (w[0], w[1]);
            solve_piece(
                &h,
                &d,
                &mut m,
                a,
                b,
                a == 0 && !fixed[0],
                b == n && !fixed[n],
            );
        }
        limit_tangents(&d, &mut m);
        Self { s, q, m }
    }

    /// Number of segments (knots - 1).
    pub(crate) fn segments(&self) -> usize {
        self.s.len() - 1
    }

    /// Parameter of knot `k`.
    pub(crate) fn knot(&self, k: usize) -> f64 {
        self.s[k]
    }

    /// Length of segment `k` in `s`.
    pub(crate) fn segment_length(&self, k: usize) -> f64 {
        self.s[k + 1] - self.s[k]
    }

    /// Total path length.
    pub(crate) fn length(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// Evaluates segment `k` at local coordinate `tau` in `[0, segment_length(k)]`.
    pub(crate) fn eval(&self, k: usize, tau: f64) -> PathPoint {
        let h = self.segment_length(k);
        let t = tau / h;
        let (qa, qb, ma, mb) = (&self.q[k], &self.q[k + 1], &self.m[k], &self.m[k + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        // Hermite basis and its derivatives with respect to t.
        let (b00, b10, b01, b11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            3.0 * t2 - 2.0 * t3,
            t3 - t2,
        );
        let (g00, g10, g11) = (
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            3.0 * t2 - 2.0 * t,
        );
        let (c00, c10, c11) = (12.0 * t - 6.0, 6.0 * t - 4.0, 6.0 * t - 2.0);
        let mut p = PathPoint {
            q: [0.0; 6],
            d1: [0.0; 6],
            d2: [0.0; 6],
        };
        for j in 0..6 {
            let dq = qa[j] - qb[j];
            let q = b00 * qa[j] + b10 * h * ma[j] + b01 * qb[j] + b11 * h * mb[j];
            // The limited tangents make the exact cubic monotone, so it lies between the knot
            // values; the clamp only removes rounding (an ulp beyond a sample that sits exactly
            // on a joint limit would otherwise leave the limit).
            p.q[j] = q.clamp(qa[j].min(qb[j]), qa[j].max(qb[j]));
            p.d1[j] = g00 * dq / h + g10 * ma[j] + g11 * mb[j];
            p.d2[j] = (c00 * dq / h + c10 * ma[j] + c11 * mb[j]) / h;
        }
        p
    }

    /// First and second derivative of joint `j` only, as [`Self::eval`] computes them.
    pub(crate) fn derivatives(&self, k: usize, tau: f64, j: usize) -> (f64, f64) {
        let h = self.segment_length(k);
        let t = tau / h;
        let t2 = t * t;
        let (qa, qb, ma, mb) = (
            self.q[k][j],
            self.q[k + 1][j],
            self.m[k][j],
            self.m[k + 1][j],
        );
        let dq = qa - qb;
        let d1 = (6.0 * t2 - 6.0 * t) * dq / h
            + (3.0 * t2 - 4.0 * t + 1.0) * ma
            + (3.0 * t2 - 2.0 * t) * mb;
        let d2 = ((12.0 * t - 6.0) * dq / h + (6.0 * t - 4.0) * ma + (6.0 * t - 2.0) * mb) / h;
        (d1, d2)
    }

    /// The segment holding path parameter `s` (the first at a knot it shares with the next).
    pub(crate) fn segment_at(&self, s: f64) -> usize {
        self.s.partition_point(|&k| k < s).clamp(1, self.segments()) - 1
    }

    /// The smallest and the largest knot value of each joint: the curve stays between them.
    pub(crate) fn range(&self) -> (Joints, Joints) {
        let mut lower = self.q[0];
        let mut upper = self.q[0];
        for q in &self.q {
            for j in 0..6 {
                lower[j] = lower[j].min(q[j]);
                upper[j] = upper[j].max(q[j]);
            }
        }
        (lower, upper)
    }

    /// Third derivative on segment `k` (constant there).
    pub(crate) fn third(&self, k: usize) -> Joints {
        let h = self.segment_length(k);
        std::array::from_fn(|j| {
            (12.0 * (self.q[k][j] - self.q[k + 1][j]) / h + 6.0 * (self.m[k][j] + self.m[k + 1][j]))
                / (h * h)
        })
    }
}

/// Turning angle between consecutive chords (rad) above which a knot is a kink: the curve is
/// only C1 there, with the tangent of the parabola through the kink and its neighbours. Smoothly
/// sampled paths turn by far less per sample (curvature times spacing), while a corner between
/// two Cartesian moves turns by much more; a C2 spline through such a corner would ring for
/// several samples after it, bulging the path between the samples.
const KINK_ANGLE: f64 = 0.25;

/// Limits the tangents `m` (per knot, per joint) so that every segment's cubic is monotone, given
/// the chord slopes `d` of the segments (`d.len() + 1` knots).
///
/// With `alpha = m_k / d_k` and `beta = m_{k+1} / d_k` on segment `k`, the Hermite cubic is
/// monotone when both lie in `[0, 3]` (a square inside Fritsch and Carlson's monotonicity region,
/// SIAM J. Numer. Anal. 17, 1980), so each tangent is given the sign of both adjacent chords (zero
/// where they differ or one is zero: a turning or standing joint) and at most three times the
/// smaller of their magnitudes. Checking each knot against both of its chords makes the limit
/// local, one pass, and it leaves tangents already in the square unchanged.
fn limit_tangents(d: &[Joints], m: &mut [Joints]) {
    let n = d.len();
    for (k, mk) in m.iter_mut().enumerate() {
        for (j, v) in mk.iter_mut().enumerate() {
            let chords = [(k > 0).then(|| d[k - 1][j]), (k < n).then(|| d[k][j])];
            for c in chords.into_iter().flatten() {
                *v = if c == 0.0 || *v * c <= 0.0 {
                    0.0
                } else if v.abs() > 3.0 * c.abs() {
                    3.0 * c
                } else {
                    *v
                };
            }
        }
    }
}

fn norm(v: &Joints) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Tangents of the C2 cubic spline on knots `a..=b`: clamped to the already set `m[a]` / `m[b]`
/// at a kink, natural (`q'' = 0`) at an end of the path. Tridiagonal, strictly diagonally
/// dominant, solved by the Thomas algorithm.
fn solve_piece(
    h: &[f64],
    d: &[Joints],
    m: &mut [Joints],
    a: usize,
    b: usize,
    natural_start: bool,
    natural_end: bool,
) {
    // Unknowns are the tangents at knots lo..=hi.
    let lo = if natural_start { a } else { a + 1 };
    let hi = if natural_end { b } else { b - 1 };
    if lo > hi {
        return;
    }
    let len = hi - lo + 1;
    let mut sub = vec![0.0; len];
    let mut diag = vec![0.0; len];
    let mut sup = vec![0.0; len];
    let mut rhs = vec![[0.0; 6]; len];
    for (r, k) in (lo..=hi).enumerate() {
        if k == 0 {
            // 2 m_0 + m_1 = 3 d_0
            diag[r] = 2.0;
            sup[r] = 1.0;
            rhs[r] = std::array::from_fn(|j| 3.0 * d[0][j]);
        } else if k == b && natural_end {
            // m_{n-1} + 2 m_n = 3 d_{n-1}
            sub[r] = 1.0;
            diag[r] = 2.0;
            rhs[r] = std::array::from_fn(|j| 3.0 * d[k - 1][j]);
        } else {
            let (ha, hb) = (h[k - 1], h[k]);
            sub[r] = hb;
            diag[r] = 2.0 * (ha + hb);
            sup[r] = ha;
            rhs[r] = std::array::from_fn(|j| 3.0 * (hb * d[k - 1][j] + ha * d[k][j]));
        }
    }
    // Clamped ends move to the right-hand side.
    if !natural_start {
        let ma = m[a];
        for (x, v) in rhs[0].iter_mut().zip(ma) {
            *x -= sub[0] * v;
        }
    }
    if !natural_end {
        let mb = m[b];
        for (x, v) in rhs[len - 1].iter_mut().zip(mb) {
            *x -= sup[len - 1] * v;
        }
    }
    for r in 1..len {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        let prev = rhs[r - 1];
        for (x, p) in rhs[r].iter_mut().zip(prev) {
            *x -= w * p;
        }
    }
    m[hi] = std::array::from_fn(|j| rhs[len - 1][j] / diag[len - 1]);
    for r in (0..len - 1).rev() {
        let next = m[lo + r + 1];
        m[lo + r] = std::array::from_fn(|j| (rhs[r][j] - sup[r] * next[j]) / diag[r]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_is_reproduced_exactly() {
        let q: Vec<Joints> = (0..5)
            .map(|i| {
                let f = [0.0, 0.1, 0.35, 0.6, 1.0][i];
                std::array::from_fn(|j| 0.2 * j as f64 + f * (1.0 + j as f64))
            })
            .collect();
        let len = |a: &Joints, b: &Joints| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y) * (x - y))
                .sum::<f64>()
                .sqrt()
        };
        let mut s = vec![0.0];
        for k in 1..q.len() {
            s.push(s[k - 1] + len(&q[k - 1], &q[k]));
        }
        let sp = JointSpline::new(s, q.clone());
        for k in 0..sp.segments() {
            let p = sp.eval(k, 0.5 * sp.segment_length(k));
            for j in 0..6 {
                assert!(p.d2[j].abs() < 1e-10);
            }
            assert_eq!(sp.eval(k, 0.0).q, q[k]);
            assert_eq!(sp.eval(k, sp.segment_length(k)).q, q[k + 1]);
        }
    }

    /// Chordal knots for samples, as the caller builds them.
    fn chordal(q: &[Joints]) -> Vec<f64> {
        let mut s = vec![0.0];
        for k in 1..q.len() {
            let step: f64 = (0..6).map(|j| (q[k][j] - q[k - 1][j]).powi(2)).sum();
            s.push(s[k - 1] + step.sqrt());
        }
        s
    }

    #[test]
    fn smooth_samples_give_a_c2_curve() {
        // Every joint monotone over the samples (the largest phase is 2.5 x 0.575 < pi / 2): a
        // joint's turning point gets a zero tangent, and with it a jump in q'', by design (see
        // `turning_joints_stay_within_their_samples`).
        let q: Vec<Joints> = (0..24)
            .map(|i| {
                let x = i as f64 * 0.025;
                std::array::from_fn(|j| (x * (1.0 + 0.3 * j as f64)).sin())
            })
            .collect();
        let sp = JointSpline::new(chordal(&q), q);
        for k in 0..sp.segments() - 1 {
            let left = sp.eval(k, sp.segment_length(k));
            let right = sp.eval(k + 1, 0.0);
            for j in 0..6 {
                assert!(
                    (left.d1[j] - right.d1[j]).abs() < 1e-12,
                    "q' at knot {}",
                    k + 1
                );
                assert!(
                    (left.d2[j] - right.d2[j]).abs() < 1e-9,
                    "q'' at knot {}",
                    k + 1
                );
            }
        }
        let n = sp.segments();
        let end = sp.eval(n - 1, sp.segment_length(n - 1));
        for j in 0..6 {
            assert!(sp.eval(0, 0.0).d2[j].abs() < 1e-9);
            assert!(end.d2[j].abs() < 1e-9);
        }
    }

    #[test]
    fn a_zigzag_is_c1_and_passes_through_its_samples() {
        let q: Vec<Joints> = (0..12)
            .map(|i| {
                let z = if i % 2 == 0 { 0.0 } else { 0.2 };
                [i as f64 * 0.1, z, 0.3, 0.0, 0.0, -0.1]
            })
            .collect();
        let sp = JointSpline::new(chordal(&q), q.clone());
        for k in 0..sp.segments() {
            assert_eq!(sp.eval(k, 0.0).q, q[k]);
            assert_eq!(sp.eval(k, sp.segment_length(k)).q, q[k + 1]);
        }
        for k in 0..sp.segments() - 1 {
            let left = sp.eval(k, sp.segment_length(k));
            let right = sp.eval(k + 1, 0.0);
            for j in 0..6 {
                assert!((left.d1[j] - right.d1[j]).abs() < 1e-12);
            }
        }
    }

    /// Checks that every segment is monotone per joint (its `q'` never has the sign opposite to
    /// the segment's chord, within `1e-12` of the tangent scale) and stays between its two knot
    /// values (exactly), at `steps` points per segment; and that `q'` is continuous at the knots.
    fn assert_monotone_segments(sp: &JointSpline, q: &[Joints], steps: usize) {
        for k in 0..sp.segments() {
            let h = sp.segment_length(k);
            for i in 0..=steps {
                let p = sp.eval(k, h * i as f64 / steps as f64);
                for (j, (&a, &b)) in q[k].iter().zip(&q[k + 1]).enumerate() {
                    assert!(
                        p.q[j] >= a.min(b) && p.q[j] <= a.max(b),
                        "segment {k} joint {j}: {} outside [{a}, {b}]",
                        p.q[j]
                    );
                    let scale = 1e-12 * (1.0 + ((b - a) / h).abs());
                    assert!(
                        p.d1[j] * (b - a).signum() >= -scale || a == b && p.d1[j].abs() <= scale,
                        "segment {k} joint {j}: q' = {} against the chord {a} -> {b}",
                        p.d1[j]
                    );
                }
            }
        }
        for k in 1..sp.segments() {
            let left = sp.eval(k - 1, sp.segment_length(k - 1)).d1;
            let right = sp.eval(k, 0.0).d1;
            for j in 0..6 {
                assert!((left[j] - right[j]).abs() <= 1e-12 * (1.0 + left[j].abs()));
            }
        }
    }

    #[test]
    fn turning_joints_stay_within_their_samples() {
        // The reviewer's case: joint 6 runs up to its limit 2 pi and back down at a corner
        // between two joint moves (joint 1 only moves in the second). The Bessel tangent at the
        // corner took joint 6 1.1e-3 rad above 2 pi.
        let tau = std::f64::consts::TAU;
        let mut q: Vec<Joints> = (0..=25)
            .map(|i| {
                [
                    0.0,
                    -1.9,
                    1.9,
                    -1.5,
                    -1.5,
                    5.8 + (tau - 5.8) * i as f64 / 25.0,
                ]
            })
            .collect();
        q.extend((1..=50).map(|i| {
            let f = i as f64 / 50.0;
            [f, -1.9, 1.9, -1.5, -1.5, tau + f * (6.2 - tau)]
        }));
        let sp = JointSpline::new(chordal(&q), q.clone());
        assert_monotone_segments(&sp, &q, 200);
        let top = (0..sp.segments())
            .flat_map(|k| (0..=200).map(move |i| (k, i)))
            .map(|(k, i)| sp.eval(k, sp.segment_length(k) * i as f64 / 200.0).q[5])
            .fold(f64::MIN, f64::max);
        assert!(top <= tau, "joint 6 peaks at {top}");
        // A smooth turning point (a sampled sine through its maximum) is bounded too.
        let q: Vec<Joints> = (0..40)
            .map(|i| std::array::from_fn(|j| (0.07 * i as f64 * (1.0 + 0.2 * j as f64)).sin()))
            .collect();
        let sp = JointSpline::new(chordal(&q), q.clone());
        assert_monotone_segments(&sp, &q, 100);
    }

    proptest::proptest! {
        /// Random knots and samples with turns, plateaus and jumps in every joint: the curve
        /// never leaves the range of the two samples a segment joins, and stays C1.
        #[test]
        fn segments_are_monotone_per_joint(
            steps in proptest::collection::vec(
                (0.001f64..1.0, proptest::array::uniform6(-1.0f64..1.0), 0u8..4),
                1..40,
            ),
        ) {
            let mut q: Vec<Joints> = vec![[0.0; 6]];
            let mut s = vec![0.0];
            for (h, dq, kind) in steps {
                let last = *q.last().unwrap();
                // Some joints stand still, some move a lot, some a little.
                let next: Joints = std::array::from_fn(|j| match (kind as usize + j) % 4 {
                    0 => last[j],
                    1 => last[j] + 3.0 * dq[j],
                    _ => last[j] + 0.01 * dq[j],
                });
                q.push(next);
                s.push(s.last().unwrap() + h);
            }
            let sp = JointSpline::new(s, q.clone());
            assert_monotone_segments(&sp, &q, 40);
        }
    }

    #[test]
    fn third_derivative_matches_the_second() {
        let s: Vec<f64> = vec![0.0, 0.3, 0.5, 1.1, 1.2, 2.0];
        let q: Vec<Joints> = s
            .iter()
            .map(|&x| std::array::from_fn(|j| (x * (1.0 + j as f64)).sin()))
            .collect();
        let sp = JointSpline::new(s, q);
        let (k, tau, e) = (2, 0.2, 1e-6);
        let a = sp.eval(k, tau - e);
        let b = sp.eval(k, tau + e);
        let mid = sp.eval(k, tau);
        for (j, d3) in sp.third(k).iter().enumerate() {
            assert!(((b.d2[j] - a.d2[j]) / (2.0 * e) - d3).abs() < 1e-5);
            assert!(((b.q[j] - a.q[j]) / (2.0 * e) - mid.d1[j]).abs() < 1e-8);
            assert_eq!(sp.derivatives(k, tau, j), (mid.d1[j], mid.d2[j]));
        }
    }

    #[test]
    fn a_corner_bends_only_its_neighbouring_segments() {
        // Two straight legs meeting at a right angle in joints 0 and 1.
        let mut q: Vec<Joints> = (0..6)
            .map(|i| [i as f64 * 0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
            .collect();
        q.extend((1..6).map(|i| [0.5, i as f64 * 0.1, 0.0, 0.0, 0.0, 0.0]));
        let s: Vec<f64> = (0..q.len()).map(|i| i as f64 * 0.1).collect();
        let sp = JointSpline::new(s, q);
        for k in (0..4).chain(6..10) {
            let p = sp.eval(k, 0.05);
            assert!(p.d2.iter().all(|v| v.abs() < 1e-12), "segment {k} is bent");
        }
    }
}
