//! Tests of the time parameterisation. The limit checks use only the exported samples (finite
//! differences at the controller period), never the planner's own numbers.

use super::*;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const PERIOD: f64 = 0.002;
/// The finite-difference checks allow floating-point noise only.
const FD_TOLERANCE: f64 = 1e-9;

/// An owned problem, so tests can build the borrowed one.
#[derive(Debug, Clone)]
struct Case {
    q: Vec<Joints>,
    tcp: Vec<Isometry3<f64>>,
    caps: Vec<CartesianCaps>,
    v: [f64; 6],
    a: [f64; 6],
}

impl Case {
    fn new(q: Vec<Joints>, v: [f64; 6], a: [f64; 6]) -> Self {
        let n = q.len();
        Self {
            q,
            tcp: vec![Isometry3::identity(); n],
            caps: vec![CartesianCaps::default(); n.saturating_sub(1)],
            v,
            a,
        }
    }

    fn problem(&self) -> TimingProblem<'_> {
        TimingProblem {
            q: &self.q,
            tcp: &self.tcp,
            caps: &self.caps,
            max_velocity: self.v,
            max_acceleration: self.a,
            max_jerk: None,
        }
    }

    fn solve(&self) -> TimedPath {
        parameterize(&self.problem()).expect("parameterize")
    }
}

fn lerp(a: &Joints, b: &Joints, f: f64) -> Joints {
    std::array::from_fn(|j| a[j] + f * (b[j] - a[j]))
}

/// Checks the exported samples by finite differences and the basic invariants: uniform ticks,
/// rest and exact positions at both ends, analytic derivatives consistent with the positions.
/// Returns the largest finite-difference velocity and acceleration ratios.
fn check_samples(case: &Case, samples: &[ResampledState], period: f64) -> (f64, f64) {
    check_samples_with(case, samples, period, true)
}

/// As [`check_samples`]; `match_qdd` also requires the analytic accelerations to agree with the
/// positions at most ticks, which holds for densely sampled paths (on coarsely sampled curved
/// paths the jumps of `q''` at the samples are too large).
fn check_samples_with(
    case: &Case,
    samples: &[ResampledState],
    period: f64,
    match_qdd: bool,
) -> (f64, f64) {
    let n = samples.len();
    assert!(n >= 2);
    let first = &samples[0];
    let last = &samples[n - 1];
    assert_eq!(first.t, 0.0);
    assert_eq!(first.q, case.q[0]);
    assert_eq!(first.qd, [0.0; 6]);
    assert_eq!(last.q, case.q[case.q.len() - 1]);
    assert_eq!(last.qd, [0.0; 6]);
    for (k, w) in samples.windows(2).enumerate() {
        assert!(w[1].t > w[0].t, "time not increasing at {k}");
        assert!(
            ((w[1].t - w[0].t) - period).abs() < 1e-9,
            "tick spacing at {k}"
        );
        assert!(w[1].s >= w[0].s, "s not monotone at {k}");
        assert!(w[1].interval >= w[0].interval);
    }
    let (mut worst_v, mut worst_a) = (0.0_f64, 0.0_f64);
    for k in 0..n - 1 {
        for j in 0..6 {
            let fd = (samples[k + 1].q[j] - samples[k].q[j]) / period;
            worst_v = worst_v.max(fd.abs() / case.v[j]);
            let mean = 0.5 * (samples[k].qd[j] + samples[k + 1].qd[j]);
            assert!(
                (fd - mean).abs() <= 0.5 * period * case.a[j] + 1e-9,
                "analytic qd disagrees with positions at tick {k} joint {j}: {fd} vs {mean}"
            );
        }
    }
    // qdd jumps where the profile switches and, a little, at the samples (q'' of the path is
    // only piecewise continuous), so it is compared with the positions at most ticks only.
    let mut matched = 0usize;
    for k in 1..n - 1 {
        let mut ok = true;
        for j in 0..6 {
            let fd = (samples[k + 1].q[j] - 2.0 * samples[k].q[j] + samples[k - 1].q[j])
                / (period * period);
            worst_a = worst_a.max(fd.abs() / case.a[j]);
            ok &= (fd - samples[k].qdd[j]).abs() <= 0.01 * case.a[j];
            // The analytic velocities change by at most the acceleration limit over a tick.
            let dv = samples[k + 1].qd[j] - samples[k].qd[j];
            assert!(dv.abs() <= case.a[j] * period * (1.0 + 1e-9) + 1e-12);
        }
        matched += usize::from(ok);
    }
    if match_qdd && n > 20 {
        assert!(
            matched as f64 >= 0.95 * (n - 2) as f64,
            "analytic qdd agrees with positions at only {matched} of {} ticks",
            n - 2
        );
    }
    assert!(
        worst_v <= 1.0 + FD_TOLERANCE,
        "finite-difference velocity at {worst_v} of the limit"
    );
    assert!(
        worst_a <= 1.0 + FD_TOLERANCE,
        "finite-difference acceleration at {worst_a} of the limit"
    );
    (worst_v, worst_a)
}

fn check_certificate(path: &TimedPath) {
    let cert = path.active_constraints();
    assert_eq!(cert.len(), path.profile().len());
    for (i, c) in cert.iter().enumerate() {
        assert!(
            c.ratio >= 0.99,
            "grid point {i} of {} (s = {}, t = {}) has no active constraint: tightest {:?} at {}",
            cert.len(),
            c.s,
            c.t,
            c.kind,
            c.ratio
        );
        assert!(c.ratio <= 1.0 + FD_TOLERANCE);
    }
    let peak = path.peak_usage();
    for j in 0..6 {
        assert!(peak.velocity[j] <= ACCEPTED_RATIO + 1e-12);
        assert!(peak.acceleration[j] <= ACCEPTED_RATIO + 1e-12);
    }
}

/// Time-optimal rest-to-rest time over distance `l` with speed `v` and acceleration `a`.
fn trapezoid_time(l: f64, v: f64, a: f64) -> f64 {
    if l >= v * v / a {
        l / v + v / a
    } else {
        2.0 * (l / a).sqrt()
    }
}

/// Path speed and acceleration limits along a joint-space line with direction `d`.
fn line_limits(d: &Joints, v: &[f64; 6], a: &[f64; 6]) -> (f64, f64) {
    let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut vs = f64::INFINITY;
    let mut as_ = f64::INFINITY;
    for j in 0..6 {
        if d[j] != 0.0 {
            vs = vs.min(v[j] * l / d[j].abs());
            as_ = as_.min(a[j] * l / d[j].abs());
        }
    }
    (vs, as_)
}

#[test]
fn straight_line_trapezoid_matches_closed_form() {
    let q0 = [0.1, -1.2, 1.0, -1.5, -1.5, 0.3];
    let q1 = [1.6, -0.2, 0.4, -0.5, -1.0, 2.3];
    let v = [2.0, 2.0, 3.0, 3.0, 3.0, 3.0];
    let a = [4.0, 4.0, 6.0, 8.0, 8.0, 8.0];
    let d: Joints = std::array::from_fn(|j| q1[j] - q0[j]);
    let (vs, as_) = line_limits(&d, &v, &a);
    let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(l > vs * vs / as_, "test case should reach cruise");
    for n in [2, 7, 50] {
        let q: Vec<Joints> = (0..n)
            .map(|i| lerp(&q0, &q1, (i as f64 / (n - 1) as f64).powf(1.3)))
            .collect();
        let case = Case::new(q, v, a);
        let path = case.solve();
        let expected = trapezoid_time(l, vs, as_);
        let rel = (path.duration() - expected).abs() / expected;
        assert!(
            rel < 1e-3,
            "{n} samples: duration {} vs closed form {expected} (rel {rel:e})",
            path.duration()
        );
        assert!(
            path.duration() >= expected * (1.0 - 1e-9),
            "faster than optimal"
        );
        let samples = path.resample(PERIOD).unwrap();
        check_samples(&case, &samples, PERIOD);
        check_certificate(&path);
    }
}

#[test]
fn short_straight_line_is_bang_bang() {
    let q0 = [0.0; 6];
    let q1 = [0.05, 0.02, -0.03, 0.0, 0.0, 0.01];
    let v = [3.0; 6];
    let a = [5.0; 6];
    let d: Joints = std::array::from_fn(|j| q1[j] - q0[j]);
    let (vs, as_) = line_limits(&d, &v, &a);
    let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(l < vs * vs / as_);
    let case = Case::new(vec![q0, q1], v, a);
    let path = case.solve();
    let expected = trapezoid_time(l, vs, as_);
    let rel = (path.duration() - expected).abs() / expected;
    assert!(rel < 1e-3, "duration {} vs {expected}", path.duration());
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    check_certificate(&path);
    // Bang-bang: the peak path speed is reached at the middle.
    let prof = path.profile();
    let peak = prof
        .iter()
        .max_by(|x, y| x.sdot.total_cmp(&y.sdot))
        .unwrap();
    assert!((peak.s - 0.5 * l).abs() < 2e-3 * l);
}

fn sinusoid_case(n: usize) -> Case {
    let q: Vec<Joints> = (0..n)
        .map(|i| {
            let lam = i as f64 / (n - 1) as f64;
            std::array::from_fn(|j| {
                let jf = j as f64;
                0.2 * jf + 0.8 * (lam * (2.0 + jf) * 1.7 + 0.3 * jf).sin() + 0.5 * lam
            })
        })
        .collect();
    Case::new(
        q,
        [0.8, 0.7, 1.0, 1.2, 1.2, 1.5],
        [3.0, 2.0, 4.0, 6.0, 6.0, 8.0],
    )
}

#[test]
fn curved_path_respects_limits_by_finite_differences() {
    let case = sinusoid_case(200);
    let path = case.solve();
    let samples = path.resample(PERIOD).unwrap();
    let (v, a) = check_samples(&case, &samples, PERIOD);
    // Both kinds of limits bind somewhere on this path.
    assert!(v > 0.99, "velocity never binds ({v})");
    assert!(a > 0.99, "acceleration never binds ({a})");
    check_certificate(&path);
    let cert = path.active_constraints();
    assert!(
        cert.iter()
            .any(|c| matches!(c.kind, ConstraintKind::JointVelocity(_)))
    );
    assert!(
        cert.iter()
            .any(|c| matches!(c.kind, ConstraintKind::JointAcceleration(_)))
    );
}

#[test]
fn coarse_and_fine_sampling_of_the_same_curve_agree() {
    let coarse = sinusoid_case(40).solve().duration();
    let fine = sinusoid_case(400).solve().duration();
    assert!((coarse - fine).abs() / fine < 0.05, "{coarse} vs {fine}");
}

#[test]
fn resampling_at_other_periods_respects_limits() {
    let case = sinusoid_case(120);
    let path = case.solve();
    for period in [0.001, 0.004, 0.008, 0.0137] {
        let samples = path.resample(period).unwrap();
        check_samples_with(&case, &samples, period, period <= PERIOD);
        let last = samples.last().unwrap();
        assert!(last.t >= path.duration() - 1e-12);
        assert!(last.t < path.duration() + period);
    }
}

#[test]
fn resample_with_maps_each_state_in_order_and_stops_at_the_first_error() {
    #[derive(Debug, PartialEq)]
    enum Stop {
        At(usize),
        Timing,
    }
    impl From<TimingError> for Stop {
        fn from(_: TimingError) -> Self {
            Stop::Timing
        }
    }
    let path = sinusoid_case(120).solve();
    let states = path.resample(PERIOD).unwrap();
    assert!(states.len() > 20);
    let mapped = path
        .resample_with(PERIOD, |s| Ok::<_, Stop>((s.t, s.q)))
        .unwrap();
    let expected: Vec<_> = states.iter().map(|s| (s.t, s.q)).collect();
    assert_eq!(mapped, expected);
    let mut calls = 0;
    let stopped = path.resample_with(PERIOD, |_| {
        calls += 1;
        if calls == 10 {
            Err(Stop::At(calls))
        } else {
            Ok(())
        }
    });
    assert_eq!(stopped, Err(Stop::At(10)));
    assert_eq!(calls, 10);
    let refused = path.resample_with(0.0, |s| Ok::<_, Stop>(s.t));
    assert_eq!(refused, Err(Stop::Timing));
}

/// TCP position and rotation at path parameter `s`, along the chords between the sample poses
/// (the model the caps are defined on).
fn tcp_at(tcp: &[Isometry3<f64>], knots: &[f64], s: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let i = knots.partition_point(|&k| k <= s).clamp(1, knots.len() - 1) - 1;
    let h = knots[i + 1] - knots[i];
    let f = if h > 0.0 {
        ((s - knots[i]) / h).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (a, b) = (&tcp[i], &tcp[i + 1]);
    let p = a.translation.vector + f * (b.translation.vector - a.translation.vector);
    (p, a.rotation.slerp(&b.rotation, f))
}

/// A path on which the joints move 0.1 rad while the TCP moves 1 m along x and turns 1 rad.
fn cap_case(linear: Option<f64>, angular: Option<f64>, capped: std::ops::Range<usize>) -> Case {
    let n = 41;
    let q0 = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0];
    let q1 = [0.1, -1.0, 1.0, 0.0, 0.5, 0.0];
    let q: Vec<Joints> = (0..n)
        .map(|i| lerp(&q0, &q1, i as f64 / (n - 1) as f64))
        .collect();
    let tcp = (0..n)
        .map(|i| {
            let f = i as f64 / (n - 1) as f64;
            Isometry3::from_parts(
                Translation3::new(0.4 + f, 0.1, 0.3),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), f),
            )
        })
        .collect();
    let mut caps = vec![CartesianCaps::default(); n - 1];
    for c in &mut caps[capped] {
        *c = CartesianCaps { linear, angular };
    }
    Case {
        q,
        tcp,
        caps,
        v: [3.0; 6],
        a: [10.0; 6],
    }
}

/// Largest TCP speed ratios by finite differences over tick pairs whose path parameters both lie
/// in `[s_lo, s_hi]`.
fn tcp_fd_ratios(
    case: &Case,
    path: &TimedPath,
    samples: &[ResampledState],
    (s_lo, s_hi): (f64, f64),
    (lin, ang): (f64, f64),
) -> (f64, f64) {
    let knots = path.path_parameter_at_samples();
    let (mut worst_lin, mut worst_ang) = (0.0_f64, 0.0_f64);
    for w in samples.windows(2) {
        if w[0].s < s_lo || w[1].s > s_hi {
            continue;
        }
        let (pa, ra) = tcp_at(&case.tcp, &knots, w[0].s);
        let (pb, rb) = tcp_at(&case.tcp, &knots, w[1].s);
        let dt = w[1].t - w[0].t;
        worst_lin = worst_lin.max((pb - pa).norm() / dt / lin);
        worst_ang = worst_ang.max(ra.angle_to(&rb) / dt / ang);
    }
    (worst_lin, worst_ang)
}

#[test]
fn linear_cap_binds() {
    let cap = 0.25;
    let case = cap_case(Some(cap), None, 0..40);
    let path = case.solve();
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    let (lin, _) = tcp_fd_ratios(&case, &path, &samples, (0.0, 1.0), (cap, 1.0));
    assert!(lin <= 1.0 + FD_TOLERANCE, "TCP speed at {lin} of the cap");
    assert!(lin > 0.99, "cap does not bind ({lin})");
    // Cruise at the cap for nearly all of the 1 m.
    let cruise = 1.0 / cap;
    assert!(path.duration() > cruise && path.duration() < cruise + 0.1);
    check_certificate(&path);
    let peak = path.peak_usage();
    assert!(peak.tcp_linear.unwrap() > 0.99 && peak.tcp_angular.is_none());
    assert!(peak.velocity.iter().all(|&r| r < 0.1));
}

#[test]
fn angular_cap_binds() {
    let cap = 0.5;
    let case = cap_case(None, Some(cap), 0..40);
    let path = case.solve();
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    let (_, ang) = tcp_fd_ratios(&case, &path, &samples, (0.0, 1.0), (1.0, cap));
    assert!(
        ang <= 1.0 + FD_TOLERANCE,
        "TCP angular speed at {ang} of the cap"
    );
    assert!(ang > 0.99);
    check_certificate(&path);
    assert!(
        path.active_constraints()
            .iter()
            .any(|c| c.kind == ConstraintKind::TcpAngularSpeed)
    );
}

#[test]
fn cap_on_part_of_the_path_slows_only_that_part() {
    let cap = 0.2;
    let case = cap_case(Some(cap), None, 15..25);
    let path = case.solve();
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    let knots = path.path_parameter_at_samples();
    let range = (knots[15], knots[25]);
    let (lin, _) = tcp_fd_ratios(&case, &path, &samples, range, (cap, 1.0));
    assert!(lin <= 1.0 + FD_TOLERANCE && lin > 0.99, "{lin}");
    // Outside the capped part the TCP is faster than the cap.
    let (outside, _) = tcp_fd_ratios(&case, &path, &samples, (0.0, knots[14]), (cap, 1.0));
    assert!(outside > 1.5);
    check_certificate(&path);
    let times = path.time_at_samples();
    assert!((times[25] - times[15] - 0.25 / cap).abs() < 0.01);
}

#[test]
fn zero_length_path_is_a_single_rest_sample() {
    let q = vec![[0.3, -1.0, 1.2, 0.0, 0.4, -0.2]; 5];
    let case = Case::new(q.clone(), [1.0; 6], [1.0; 6]);
    let path = case.solve();
    assert_eq!(path.duration(), 0.0);
    let samples = path.resample(PERIOD).unwrap();
    assert_eq!(samples.len(), 1);
    assert_eq!(samples[0].q, q[0]);
    assert_eq!(samples[0].qd, [0.0; 6]);
    assert_eq!(samples[0].qdd, [0.0; 6]);
    assert_eq!(path.time_at_samples(), vec![0.0; 5]);
    assert!(path.active_constraints().is_empty());
    assert_eq!(path.state_at(1.0).q, q[0]);
}

#[test]
fn repeated_samples_inside_the_path() {
    let base = sinusoid_case(30);
    let mut q = Vec::new();
    let mut tcp = Vec::new();
    let mut labels = Vec::new();
    for (i, qi) in base.q.iter().enumerate() {
        let repeats = if i % 7 == 3 { 3 } else { 1 };
        for _ in 0..repeats {
            q.push(*qi);
            tcp.push(Isometry3::identity());
            labels.push(i);
        }
    }
    let mut case = Case::new(q, base.v, base.a);
    case.tcp = tcp;
    let path = case.solve();
    let reference = base.solve();
    assert!((path.duration() - reference.duration()).abs() < 1e-12);
    let times = path.time_at_samples();
    assert_eq!(times.len(), case.q.len());
    for w in times.windows(2) {
        assert!(w[1] >= w[0]);
    }
    for (k, w) in labels.windows(2).enumerate() {
        if w[0] == w[1] {
            assert_eq!(times[k], times[k + 1]);
        } else {
            assert!(times[k + 1] > times[k]);
        }
    }
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    check_certificate(&path);
    // Ticks name intervals that actually move (never a zero-length one).
    for s in &samples[..samples.len() - 1] {
        assert_ne!(case.q[s.interval], case.q[s.interval + 1]);
    }
}

#[test]
fn state_at_passes_through_the_samples() {
    let case = sinusoid_case(25);
    let path = case.solve();
    for (i, &t) in path.time_at_samples().iter().enumerate() {
        let st = path.state_at(t);
        for j in 0..6 {
            assert!(
                (st.q[j] - case.q[i][j]).abs() < 1e-9,
                "sample {i} joint {j}"
            );
        }
    }
    let end = path.state_at(path.duration() + 1.0);
    assert_eq!(end.q, case.q[24]);
    assert_eq!(path.state_at(-1.0).q, case.q[0]);
}

#[test]
fn degenerate_inputs_are_typed_errors() {
    let good = sinusoid_case(5);
    let run = |c: &Case| parameterize(&c.problem()).map(|_| ());

    let mut c = good.clone();
    c.q.truncate(1);
    c.tcp.truncate(1);
    c.caps.clear();
    assert_eq!(run(&c), Err(TimingError::TooFewSamples { got: 1 }));
    let empty = Case::new(vec![], [1.0; 6], [1.0; 6]);
    assert_eq!(run(&empty), Err(TimingError::TooFewSamples { got: 0 }));

    let mut c = good.clone();
    c.tcp.pop();
    assert!(matches!(
        run(&c),
        Err(TimingError::LengthMismatch { what: "tcp", .. })
    ));
    let mut c = good.clone();
    c.caps.push(CartesianCaps::default());
    assert!(matches!(
        run(&c),
        Err(TimingError::LengthMismatch { what: "caps", .. })
    ));

    let mut c = good.clone();
    c.q[2][4] = f64::NAN;
    assert_eq!(
        run(&c),
        Err(TimingError::NonFinite {
            what: "joint sample",
            index: 2
        })
    );
    let mut c = good.clone();
    c.tcp[3].translation.vector.x = f64::INFINITY;
    assert_eq!(
        run(&c),
        Err(TimingError::NonFinite {
            what: "tcp pose",
            index: 3
        })
    );
    let mut c = good.clone();
    c.v[1] = 0.0;
    assert!(matches!(
        run(&c),
        Err(TimingError::NonPositive {
            what: "max_velocity",
            index: 1,
            ..
        })
    ));
    let mut c = good.clone();
    c.a[5] = -2.0;
    assert!(matches!(
        run(&c),
        Err(TimingError::NonPositive {
            what: "max_acceleration",
            index: 5,
            ..
        })
    ));
    let mut c = good.clone();
    c.a[0] = f64::NAN;
    assert!(matches!(run(&c), Err(TimingError::NonFinite { .. })));
    let mut c = good.clone();
    c.caps[1].linear = Some(0.0);
    assert!(matches!(
        run(&c),
        Err(TimingError::NonPositive {
            what: "linear cap",
            index: 1,
            ..
        })
    ));
    let mut c = good.clone();
    c.caps[0].angular = Some(f64::NAN);
    assert!(matches!(
        run(&c),
        Err(TimingError::NonFinite {
            what: "angular cap",
            ..
        })
    ));

    let path = good.solve();
    for period in [0.0, -0.002, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            path.resample(period),
            Err(TimingError::InvalidPeriod { .. })
        ));
    }
    assert!(matches!(
        path.resample(1e-12),
        Err(TimingError::TooManySamples { .. })
    ));
}

#[test]
fn near_duplicate_samples_do_not_force_a_stop() {
    let mut case = sinusoid_case(20);
    let mut q = case.q.clone();
    let noisy: Joints = std::array::from_fn(|j| q[10][j] + 1e-13 * (j as f64 - 2.5));
    q.insert(11, noisy);
    case.q = q;
    case.tcp.push(Isometry3::identity());
    case.caps.push(CartesianCaps::default());
    let path = case.solve();
    let reference = sinusoid_case(20).solve();
    assert!((path.duration() - reference.duration()).abs() < 1e-9);
}

/// A random smooth path: a few sinusoids per joint plus a drift, sampled at jittered `lambda`,
/// with random limits, occasional repeated samples and occasional caps.
fn random_case(seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..70usize);
    let mut lam: Vec<f64> = (0..n)
        .map(|i| (i as f64 + rng.random_range(-0.3..0.3)) / (n - 1).max(1) as f64)
        .collect();
    lam[0] = 0.0;
    lam[n - 1] = 1.0;
    lam.sort_by(f64::total_cmp);
    let terms: Vec<[(f64, f64, f64); 3]> = (0..6)
        .map(|_| {
            std::array::from_fn(|_| {
                (
                    rng.random_range(-0.6..0.6),
                    rng.random_range(0.2..6.0),
                    rng.random_range(0.0..6.3),
                )
            })
        })
        .collect();
    let drift: Joints = std::array::from_fn(|_| rng.random_range(-1.5..1.5));
    let mut q: Vec<Joints> = lam
        .iter()
        .map(|&l| {
            std::array::from_fn(|j| {
                drift[j] * l
                    + terms[j]
                        .iter()
                        .map(|(amp, w, ph)| amp * (w * l + ph).sin())
                        .sum::<f64>()
            })
        })
        .collect();
    let mut tcp: Vec<Isometry3<f64>> = lam
        .iter()
        .map(|&f| {
            Isometry3::from_parts(
                Translation3::new(0.3 + 0.8 * f, 0.2 * (3.0 * f).sin(), 0.4),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 1.2 * f),
            )
        })
        .collect();
    if rng.random_bool(0.3) && n > 3 {
        let i = rng.random_range(1..n - 1);
        let (qi, ti) = (q[i], tcp[i]);
        q.insert(i, qi);
        tcp.insert(i, ti);
    }
    let n = q.len();
    let v = std::array::from_fn(|_| rng.random_range(0.3..3.0));
    let a = std::array::from_fn(|_| rng.random_range(0.5..12.0));
    let mut case = Case::new(q, v, a);
    case.tcp = tcp;
    if rng.random_bool(0.4) {
        let lo = rng.random_range(0..n - 1);
        let hi = rng.random_range(lo + 1..n);
        let linear = rng.random_range(0.05..1.0);
        let angular = rng.random_bool(0.5).then(|| rng.random_range(0.1..2.0));
        for c in &mut case.caps[lo..hi] {
            *c = CartesianCaps {
                linear: Some(linear),
                angular,
            };
        }
    }
    case
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x7157_0000_0000_0001),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_smooth_paths(seed in any::<u64>()) {
        let case = random_case(seed);
        let path = case.solve();
        let samples = path.resample(PERIOD).unwrap();
        check_samples_with(&case, &samples, PERIOD, false);
        check_certificate(&path);
        let times = path.time_at_samples();
        for w in times.windows(2) {
            prop_assert!(w[1] >= w[0]);
        }
        let prof = path.profile();
        for w in prof.windows(2) {
            prop_assert!(w[1].t > w[0].t && w[1].s > w[0].s);
        }
        prop_assert_eq!(prof[0].sdot, 0.0);
        prop_assert_eq!(prof[prof.len() - 1].sdot, 0.0);
        // Caps by finite differences along the chords, on the capped stretch.
        if case.caps.iter().any(|c| c.linear.is_some()) {
            let lo = case.caps.iter().position(|c| c.linear.is_some()).unwrap();
            let hi = case.caps.iter().rposition(|c| c.linear.is_some()).unwrap() + 1;
            let cap = case.caps[lo];
            let knots = path.path_parameter_at_samples();
            let (lin, ang) = tcp_fd_ratios(
                &case,
                &path,
                &samples,
                (knots[lo], knots[hi]),
                (cap.linear.unwrap(), cap.angular.unwrap_or(f64::INFINITY)),
            );
            prop_assert!(lin <= 1.0 + FD_TOLERANCE, "linear {}", lin);
            prop_assert!(ang <= 1.0 + FD_TOLERANCE, "angular {}", ang);
        }
    }
}

/// A 1000-sample curve and a 1000-sample polyline with five corners. Prints the times; run with
/// `cargo test --release -p urkin-planner thousand -- --nocapture` for the optimised figures.
#[test]
fn thousand_samples_is_fast() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let corners: Vec<Joints> = (0..6)
        .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
        .collect();
    let mut polyline = vec![corners[0]];
    for w in corners.windows(2) {
        polyline.extend((1..=200).map(|k| lerp(&w[0], &w[1], f64::from(k) / 200.0)));
    }
    let cases = [
        ("curve", sinusoid_case(1000)),
        ("polyline", Case::new(polyline, [2.0; 6], [5.0; 6])),
    ];
    for (name, case) in &cases {
        let start = std::time::Instant::now();
        let path = case.solve();
        let elapsed = start.elapsed();
        eprintln!(
            "{name}, {} samples: parameterize {elapsed:?} ({} grid points), duration {:.3} s",
            case.q.len(),
            path.profile().len(),
            path.duration()
        );
        // Generous: tests run unoptimised; the release figure is far lower.
        assert!(elapsed.as_secs_f64() < 2.0);
        check_certificate(&path);
    }
}

/// A random-walk path with corners (not smooth), for stress.
fn rough_case(seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..400usize);
    let step = rng.random_range(0.001..0.2);
    let mut q = vec![[0.0; 6]];
    for _ in 1..n {
        let last = *q.last().unwrap();
        q.push(std::array::from_fn(|j| {
            last[j] + step * rng.random_range(-1.0..1.0)
        }));
    }
    let v = std::array::from_fn(|_| rng.random_range(0.1..4.0));
    let a = std::array::from_fn(|_| rng.random_range(0.2..30.0));
    Case::new(q, v, a)
}

/// A joint-space polyline through a few random corners, densely sampled (as IK of a Cartesian
/// polyline would be).
fn corner_case(seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let corners = rng.random_range(2..6usize);
    let per_leg = rng.random_range(2..80usize);
    let pts: Vec<Joints> = (0..corners)
        .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
        .collect();
    let mut q = vec![pts[0]];
    for w in pts.windows(2) {
        for k in 1..=per_leg {
            q.push(lerp(&w[0], &w[1], k as f64 / per_leg as f64));
        }
    }
    let v = std::array::from_fn(|_| rng.random_range(0.3..3.0));
    let a = std::array::from_fn(|_| rng.random_range(0.5..12.0));
    Case::new(q, v, a)
}

#[test]
fn joint_space_polylines_with_corners() {
    for seed in 0..12 {
        let case = corner_case(seed);
        let path = case.solve();
        let samples = path.resample(PERIOD).unwrap();
        check_samples_with(&case, &samples, PERIOD, false);
        check_certificate(&path);
    }
}

#[test]
fn random_walks_hold_limits_and_certificate() {
    for seed in 0..8 {
        let case = rough_case(seed);
        let path = case.solve();
        let samples = path.resample(PERIOD).unwrap();
        check_samples_with(&case, &samples, PERIOD, false);
        check_certificate(&path);
    }
}

#[test]
fn tiny_motion_shorter_than_a_period() {
    let q0 = [0.2, -1.0, 1.0, 0.0, 0.5, 0.0];
    let q1 = [0.2 + 1e-8, -1.0, 1.0, 0.0, 0.5, 0.0];
    let case = Case::new(vec![q0, q1], [1.0; 6], [2.0; 6]);
    let path = case.solve();
    let expected = trapezoid_time(1e-8, 1.0, 2.0);
    assert!((path.duration() - expected).abs() < 1e-3 * expected);
    let samples = path.resample(PERIOD).unwrap();
    assert_eq!(samples.len(), 2);
    assert_eq!(samples[1].t, PERIOD);
    check_samples(&case, &samples, PERIOD);
}

#[test]
fn single_joint_motion_with_others_still() {
    let n = 30;
    let q: Vec<Joints> = (0..n)
        .map(|i| {
            let l = i as f64 / (n - 1) as f64;
            [0.0, -1.0, 1.0, 0.0, 0.5, 1.5 * (2.0 * l).sin()]
        })
        .collect();
    let case = Case::new(q, [1.0; 6], [3.0; 6]);
    let path = case.solve();
    let samples = path.resample(PERIOD).unwrap();
    check_samples(&case, &samples, PERIOD);
    check_certificate(&path);
    for s in &samples {
        assert_eq!(s.q[..5], case.q[0][..5]);
        assert!(s.qd[..5].iter().all(|&v| v == 0.0));
    }
}

/// The largest finite-difference jerk ratio of `samples` (the third difference of four
/// consecutive positions over `period^3`, at rest before and after) against `limit`.
fn jerk_ratio(samples: &[ResampledState], period: f64, limit: &Joints) -> f64 {
    let n = samples.len() as isize;
    let q = |i: isize| samples[i.clamp(0, n - 1) as usize].q;
    let mut worst = 0.0_f64;
    for k in -1..=n + 1 {
        let (a, b, c, d) = (q(k - 2), q(k - 1), q(k), q(k + 1));
        for j in 0..6 {
            let jerk = (d[j] - 3.0 * c[j] + 3.0 * b[j] - a[j]) / period.powi(3);
            worst = worst.max(jerk.abs() / limit[j]);
        }
    }
    worst
}

/// The jerk-limited timing of `case` with jerk limits `factor` times its accelerations per
/// second, and the acceleration-limited one.
fn jerk_limited(case: &Case, factor: f64) -> (TimedPath, TimedPath, Joints) {
    let jerk = case.a.map(|a| factor * a);
    let limited = parameterize(&TimingProblem {
        max_jerk: Some(jerk),
        ..case.problem()
    })
    .expect("parameterize");
    (limited, case.solve(), jerk)
}

#[test]
fn the_jerk_limit_holds_by_finite_differences_at_any_period() {
    for case in [sinusoid_case(200), corner_case(3), random_case(11)] {
        for factor in [10.0, 50.0] {
            let (limited, free, jerk) = jerk_limited(&case, factor);
            let window = limited.jerk_window();
            assert_eq!(window, jerk_window(&case.a, &jerk));
            assert!((window - 2.0 / factor).abs() < 1e-12);
            // Exactly one window longer than the acceleration-limited optimum.
            assert!((limited.duration() - free.duration() - window).abs() < 1e-12);
            for period in [0.0005, PERIOD, 0.008] {
                let samples = limited.resample(period).unwrap();
                check_samples_with(&case, &samples, period, false);
                let ratio = jerk_ratio(&samples, period, &jerk);
                assert!(ratio <= 1.0 + 1e-6, "{factor} at {period}: {ratio}");
                // The jerk reaches the limit where an acceleration swings by its full range
                // within a window, half of it where by one limit; and the acceleration-limited
                // samples break it.
                assert!(ratio > 0.3, "{factor} at {period}: {ratio}");
                let before = jerk_ratio(&free.resample(period).unwrap(), period, &jerk);
                assert!(before > 1.2, "{factor} at {period}: {before}");
            }
        }
    }
}

#[test]
fn the_averaged_motion_has_the_derivatives_it_reports() {
    let case = sinusoid_case(120);
    let (limited, _, _) = jerk_limited(&case, 50.0);
    let h = 1e-5;
    for k in 1..40 {
        let t = limited.duration() * k as f64 / 40.0;
        let (a, b, c) = (
            limited.state_at(t - h),
            limited.state_at(t),
            limited.state_at(t + h),
        );
        for j in 0..6 {
            let qd = (c.q[j] - a.q[j]) / (2.0 * h);
            let qdd = (c.qd[j] - a.qd[j]) / (2.0 * h);
            assert!(
                (qd - b.qd[j]).abs() < 1e-6,
                "qd at {t}: {qd} vs {}",
                b.qd[j]
            );
            assert!(
                (qdd - b.qdd[j]).abs() < 1e-4 * case.a[j],
                "qdd at {t}: {qdd} vs {}",
                b.qdd[j]
            );
        }
    }
    let times = limited.time_at_samples();
    assert!(times.windows(2).all(|w| w[1] >= w[0]));
    assert_eq!(limited.state_at(-1.0).q, case.q[0]);
    assert_eq!(
        limited.state_at(limited.duration() + 1e-9).q,
        case.q[case.q.len() - 1]
    );
}

#[test]
fn bad_jerk_limits_are_typed_errors() {
    let case = sinusoid_case(20);
    for (value, nonpositive) in [
        (0.0, true),
        (-3.0, true),
        (f64::NAN, false),
        (f64::INFINITY, false),
    ] {
        let mut jerk = [100.0; 6];
        jerk[2] = value;
        let error = parameterize(&TimingProblem {
            max_jerk: Some(jerk),
            ..case.problem()
        })
        .unwrap_err();
        match error {
            TimingError::NonPositive {
                what: "max_jerk",
                index: 2,
                ..
            } if nonpositive => {}
            TimingError::NonFinite {
                what: "max_jerk",
                index: 2,
            } if !nonpositive => {}
            other => panic!("{value}: {other:?}"),
        }
    }
}
