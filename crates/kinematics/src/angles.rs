//! Angle conventions: wrapping, the paper's snapping, and choosing a joint's +-2 pi winding.

use std::f64::consts::{PI, TAU};

use crate::fastmath::ROUNDING_SHIFT;
use crate::model::JointLimits;

/// Wraps an angle into `(-pi, pi]`. Angles already there are returned unchanged (bit for bit).
#[inline]
pub fn wrap_to_pi(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// How joint angles are represented and compared with the previous configuration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum AnglePolicy {
    /// The paper's convention (section 2.4): every angle wrapped into `[-pi, pi]`; an angle within
    /// `snap_tolerance` of 0 becomes 0 and one within it of `+-pi` becomes `+pi`. Joint motion is the
    /// plain difference of these wrapped angles (eq 47).
    Paper {
        /// Snap tolerance (rad).
        snap_tolerance: f64,
    },
    /// Each joint takes the `+-2 pi` winding of its angle nearest the previous value that lies inside
    /// the joint limits, so motion is measured the way the joint really turns.
    Continuous,
}

impl AnglePolicy {
    /// The paper's policy with its snap tolerance, 1e-12 rad (the paper says only "small"; this is
    /// its validity threshold, so snapping moves the TCP by at most about a picometre).
    pub const PAPER: AnglePolicy = AnglePolicy::Paper {
        snap_tolerance: 1e-12,
    };

    /// The canonical representative in `(-pi, pi]` (snapped, for the paper's policy).
    #[inline]
    pub fn canonical(&self, angle: f64) -> f64 {
        let wrapped = wrap_to_pi(angle);
        match *self {
            AnglePolicy::Paper { snap_tolerance } => {
                if wrapped.abs() <= snap_tolerance {
                    0.0
                } else if PI - wrapped.abs() <= snap_tolerance {
                    PI
                } else {
                    wrapped
                }
            }
            AnglePolicy::Continuous => wrapped,
        }
    }

    /// The value joint `joint` takes for angle `angle` given its previous value, or `None` when no
    /// admissible value lies inside the joint's position limits.
    #[inline]
    pub fn place(
        &self,
        joint: usize,
        angle: f64,
        previous: f64,
        limits: &JointLimits,
    ) -> Option<f64> {
        let canonical = self.canonical(angle);
        match self {
            AnglePolicy::Paper { .. } => limits.contains(joint, canonical).then_some(canonical),
            AnglePolicy::Continuous => nearest_winding(
                canonical,
                previous,
                limits.lower[joint],
                limits.upper[joint],
            ),
        }
    }

    /// Places every joint of `q` (see [`AnglePolicy::place`]).
    #[inline]
    pub fn place_all(
        &self,
        q: &[f64; 6],
        previous: &[f64; 6],
        limits: &JointLimits,
    ) -> Option<[f64; 6]> {
        let mut placed = [0.0; 6];
        for j in 0..6 {
            placed[j] = self.place(j, q[j], previous[j], limits)?;
        }
        Some(placed)
    }
}

/// `x.ceil() as i64`, without the `ceil` call that x86-64 code without SSE4.1 makes (a few
/// nanoseconds, twice per placed joint).
fn ceil_to_i64(x: f64) -> i64 {
    let truncated = x as i64;
    truncated.saturating_add(i64::from(x > truncated as f64))
}

/// `x.floor() as i64`; see [`ceil_to_i64`].
fn floor_to_i64(x: f64) -> i64 {
    let truncated = x as i64;
    truncated.saturating_sub(i64::from(x < truncated as f64))
}

/// The turns `k` for which `angle + 2 pi k` may lie inside `[lower, upper]`, lowest and highest.
/// Rounding in the division can admit a `k` whose value lands just outside, so callers check
/// each value against the limits.
fn winding_turns(angle: f64, lower: f64, upper: f64) -> (i64, i64) {
    (
        ceil_to_i64((lower - angle) / TAU),
        floor_to_i64((upper - angle) / TAU),
    )
}

/// Every value `angle + 2 pi k` inside `[lower, upper]`, lowest first.
pub fn windings(angle: f64, lower: f64, upper: f64) -> impl Iterator<Item = f64> {
    let (k_low, k_high) = winding_turns(angle, lower, upper);
    (k_low..=k_high)
        .map(move |k| angle + TAU * k as f64)
        .filter(move |v| *v >= lower && *v <= upper)
}

/// How far inside the limits, and how much nearer than half a turn, the unconstrained nearest
/// winding must be for [`nearest_winding`] to take it without the scan: the candidates'
/// rounding is about 1e-15 rad.
const WINDING_MARGIN: f64 = 1e-9;

/// The value `angle + 2 pi k` inside `[lower, upper]` nearest `previous` (the lower one on a tie):
/// the nearest of [`windings`]. The common case is decided inline; the scan of the windings, for
/// an angle near a limit or half a turn from `previous`, is a call of its own, so that the
/// placement of a joint stays small enough to inline into Algorithm 1's loop over the slots.
#[inline]
pub fn nearest_winding(angle: f64, previous: f64, lower: f64, upper: f64) -> Option<f64> {
    // The winding nearest `previous` with no limits, `angle + 2 pi k` for the k the scan would
    // compute it with (so -0 comes out as +0, as there): inside the limits and within half a
    // turn of `previous`, each by a margin far above the rounding of the candidates and of the
    // scan's divisions, it is strictly the nearest the scan finds. A k estimated wrongly (at a
    // half turn, or from huge or non-finite input) fails the test and goes to the scan.
    let turns = ((previous - angle) * (1.0 / TAU) + ROUNDING_SHIFT) - ROUNDING_SHIFT;
    let nearest = angle + TAU * turns;
    if nearest >= lower + WINDING_MARGIN
        && nearest <= upper - WINDING_MARGIN
        && (nearest - previous).abs() <= PI - WINDING_MARGIN
    {
        return Some(nearest);
    }
    nearest_winding_scan(angle, previous, lower, upper)
}

/// [`nearest_winding`] by scanning every winding inside the limits, in a plain loop.
#[inline(never)]
fn nearest_winding_scan(angle: f64, previous: f64, lower: f64, upper: f64) -> Option<f64> {
    let (k_low, k_high) = winding_turns(angle, lower, upper);
    let mut best: Option<(f64, f64)> = None;
    let mut k = k_low;
    while k <= k_high {
        let candidate = angle + TAU * k as f64;
        if candidate >= lower && candidate <= upper {
            let distance = (candidate - previous).abs();
            if best.is_none_or(|(_, d)| distance < d) {
                best = Some((candidate, distance));
            }
        }
        match k.checked_add(1) {
            Some(next) => k = next,
            None => break,
        }
    }
    best.map(|(value, _)| value)
}

/// Whether two configurations are the same modulo full turns, every joint within `tolerance`
/// (rad).
pub(crate) fn same_configuration(a: &[f64; 6], b: &[f64; 6], tolerance: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| wrap_to_pi(x - y).abs() <= tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wrap_keeps_values_in_range_unchanged_and_maps_minus_pi_to_pi() {
        assert_eq!(wrap_to_pi(1.0), 1.0);
        assert_eq!(wrap_to_pi(PI), PI);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert!((wrap_to_pi(3.0 * PI) - PI).abs() < 1e-15);
        assert!((wrap_to_pi(-0.5 - TAU) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn paper_policy_snaps_near_zero_and_near_pi() {
        let p = AnglePolicy::PAPER;
        assert_eq!(p.canonical(5e-13), 0.0);
        assert_eq!(p.canonical(-PI + 1e-13), PI);
        assert_eq!(p.canonical(1e-6), 1e-6);
    }

    #[test]
    fn windings_cover_the_limits_and_nothing_outside() {
        let w: Vec<f64> = windings(1.0, -TAU, TAU).collect();
        assert_eq!(w.len(), 2);
        assert!((w[0] - (1.0 - TAU)).abs() < 1e-15 && (w[1] - 1.0).abs() < 1e-15);
        assert_eq!(windings(1.0, -0.5, 0.5).count(), 0);
        assert_eq!(windings(PI, -TAU, TAU).count(), 2);
    }

    #[test]
    fn nearest_winding_of_minus_zero_is_the_scans_plus_zero() {
        let scanned = windings(-0.0, -TAU, TAU).find(|v| *v == 0.0).unwrap();
        let placed = nearest_winding(-0.0, 0.1, -TAU, TAU).unwrap();
        assert_eq!(placed.to_bits(), scanned.to_bits());
        assert_eq!(placed.to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn continuous_policy_refuses_an_angle_with_no_winding_inside_the_limits() {
        let limits = JointLimits {
            lower: [-1.0; 6],
            upper: [1.0; 6],
            max_velocity: [1.0; 6],
        };
        assert_eq!(AnglePolicy::Continuous.place(0, 2.0, 0.0, &limits), None);
        assert_eq!(
            AnglePolicy::Continuous.place(0, 0.5, 0.0, &limits),
            Some(0.5)
        );
    }

    fn assert_rounds_as_std(x: f64) {
        assert_eq!(ceil_to_i64(x), x.ceil() as i64, "ceil of {x:e}");
        assert_eq!(floor_to_i64(x), x.floor() as i64, "floor of {x:e}");
    }

    #[test]
    fn integer_rounding_matches_std_at_the_edges() {
        let edges = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            9.223_372_036_854_775e18,
            -9.223_372_036_854_775e18,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for x in edges {
            assert_rounds_as_std(x);
        }
    }

    proptest! {
        #[test]
        fn integer_rounding_matches_std(x in -1e6f64..1e6, bits in any::<u64>()) {
            assert_rounds_as_std(x);
            assert_rounds_as_std(x.round());
            assert_rounds_as_std(f64::from_bits(bits));
        }

        #[test]
        fn wrap_result_is_in_range_and_congruent(a in -100.0f64..100.0) {
            let w = wrap_to_pi(a);
            prop_assert!(w > -PI && w <= PI);
            let turns = (a - w) / TAU;
            prop_assert!((turns - turns.round()).abs() < 1e-12);
        }

        /// The loop picks exactly what a scan of `windings` picks (the first of the nearest),
        /// for any limits, also empty or narrower than a turn.
        #[test]
        fn nearest_winding_is_the_first_nearest_of_the_windings(
            a in -20.0f64..20.0, prev in -20.0f64..20.0, lower in -15.0f64..5.0,
            width in -1.0f64..25.0, snap in 0u8..4
        ) {
            // A quarter of the previous values halfway between two windings, where the tie rule
            // decides, and a quarter at the edge of the shortcut for the angle itself.
            let prev = match snap {
                0 => a + PI,
                1 => a - (PI - WINDING_MARGIN),
                _ => prev,
            };
            // And a quarter of the limits at the edge of the shortcut's margin around the
            // unconstrained nearest winding.
            let k = ((prev - a) / TAU).round();
            let lower = if snap == 2 { a + TAU * k - WINDING_MARGIN } else { lower };
            let upper = lower + width;
            let mut scan: Option<(f64, f64)> = None;
            for v in windings(a, lower, upper) {
                let d = (v - prev).abs();
                if scan.is_none_or(|(_, best)| d < best) {
                    scan = Some((v, d));
                }
            }
            let expected = scan.map(|(v, _)| v.to_bits());
            prop_assert_eq!(nearest_winding(a, prev, lower, upper).map(f64::to_bits), expected);
        }

        #[test]
        fn nearest_winding_is_inside_limits_and_no_other_winding_is_closer(
            a in -PI..PI, prev in -12.0f64..12.0
        ) {
            let v = nearest_winding(a, prev, -TAU, TAU).expect("a full turn always fits in +-2pi");
            prop_assert!((-TAU..=TAU).contains(&v));
            for k in -3i32..=3 {
                let other = a + TAU * f64::from(k);
                if (-TAU..=TAU).contains(&other) {
                    prop_assert!((v - prev).abs() <= (other - prev).abs() + 1e-12);
                }
            }
        }
    }
}
