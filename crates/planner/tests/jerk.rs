//! The jerk limit, checked the way an independent checker would: finite differences of the
//! exported positions at the controller period, on the example paths and on seeded random LIN
//! and CIRC paths, at 500 Hz (e-Series) and 125 Hz (CB3).

use std::f64::consts::PI;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_formats::parse_path_file;
use urkin_kinematics::{Joints, Margins, RobotModel};
use urkin_planner::{
    PathDefinition, Plan, PlanError, PlanSettings, Segment, SegmentKind, Strategy, plan,
};

/// The most the jerk limit may lengthen a motion, against the acceleration-limited optimum.
const DURATION_RATIO: f64 = 1.15;

fn experiment(name: &str) -> (PathDefinition, PlanSettings) {
    let path = format!("{}/../../experiments/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("example exists");
    let (def, file) = parse_path_file(&text, |robot| {
        RobotModel::preset(robot).map_err(|e| e.to_string())
    })
    .expect("example parses");
    let settings = PlanSettings::from_file(&def.model, &file);
    (def, settings)
}

/// The largest |jerk| of each joint by finite differences of the exported positions: the third
/// difference of every four consecutive samples over the period cubed, the arm at rest on the
/// first sample before the trajectory and on the last after it. Written out here, apart from
/// the planner's own measure.
fn measured_jerk(plan: &Plan) -> Joints {
    let s = &plan.trajectory.samples;
    let dt = plan.trajectory.period;
    let n = s.len() as isize;
    let q = |i: isize| s[i.clamp(0, n - 1) as usize].q;
    let mut peak = [0.0_f64; 6];
    for k in -1..=n + 1 {
        let (a, b, c, d) = (q(k - 2), q(k - 1), q(k), q(k + 1));
        for j in 0..6 {
            let jerk = (d[j] - 3.0 * c[j] + 3.0 * b[j] - a[j]) / (dt * dt * dt);
            peak[j] = peak[j].max(jerk.abs());
        }
    }
    peak
}

/// Checks everything the exported samples promise by finite differences: uniform ticks, joint
/// positions within limits, speeds, accelerations and jerks within theirs, rest at both ends.
fn assert_limits_by_finite_differences(plan: &Plan, what: &str) {
    let s = &plan.trajectory.samples;
    let dt = plan.trajectory.period;
    let limits = plan.model.limits();
    let amax = plan.settings.max_acceleration;
    for (k, sample) in s.iter().enumerate() {
        assert!(
            (sample.t - k as f64 * dt).abs() < 1e-9,
            "{what}: tick {k} at {}",
            sample.t
        );
        for j in 0..6 {
            assert!(
                limits.contains(j, sample.q[j]),
                "{what}: joint limit at {k}"
            );
        }
    }
    for w in s.windows(3) {
        for (j, amax) in amax.iter().enumerate() {
            let v = (w[2].q[j] - w[1].q[j]) / dt;
            let a = (w[2].q[j] - 2.0 * w[1].q[j] + w[0].q[j]) / (dt * dt);
            assert!(
                v.abs() <= limits.max_velocity[j] * (1.0 + 1e-9),
                "{what}: speed {v}"
            );
            assert!(a.abs() <= amax * (1.0 + 1e-6), "{what}: acceleration {a}");
        }
    }
    let jerk = measured_jerk(plan);
    let limit = plan.settings.max_jerk.expect("a jerk limit");
    for j in 0..6 {
        assert!(
            jerk[j] <= limit[j] * (1.0 + 1e-6),
            "{what}: joint {} jerk {} rad/s^3 over its limit {}",
            j + 1,
            jerk[j],
            limit[j]
        );
    }
    let fraction = plan.report.peak_jerk_fraction.expect("reported");
    for j in 0..6 {
        assert!(
            (fraction[j] - jerk[j] / limit[j]).abs() < 1e-9,
            "{what}: reported jerk fraction {fraction:?}, measured {jerk:?}"
        );
    }
    let (first, last) = (&s[0], &s[s.len() - 1]);
    assert!(first.qd.iter().chain(&last.qd).all(|v| *v == 0.0));
    assert!(first.qdd.iter().chain(&last.qdd).all(|v| *v == 0.0));
}

/// The same plan without a jerk limit.
fn acceleration_limited(def: &PathDefinition, settings: &PlanSettings) -> Plan {
    let none = PlanSettings {
        max_jerk: None,
        ..settings.clone()
    };
    plan(def, &none).expect("plannable without a jerk limit")
}

#[test]
fn the_examples_keep_the_jerk_limit_at_both_controller_rates() {
    for name in [
        "plan-clean.toml",
        "plan-wrist-singularity.toml",
        "plan-wrist3-winding.toml",
    ] {
        let (def, settings) = experiment(name);
        for rate in [500.0, 125.0] {
            for strategy in [Strategy::Alg1, Strategy::Optimal] {
                let what = format!("{name} at {rate} Hz, {}", strategy.name());
                let settings = PlanSettings {
                    controller_period: 1.0 / rate,
                    strategy,
                    // The winding example needs its one jump played (it is about the jump).
                    allow_jumps: name == "plan-wrist3-winding.toml",
                    ..settings.clone()
                };
                let limit = settings.max_jerk.expect("on by default");
                let jerky = acceleration_limited(&def, &settings);
                let smooth = plan(&def, &settings).expect("plannable");
                assert_limits_by_finite_differences(&smooth, &what);
                // Not a test that cannot fail: the acceleration-limited motion breaks the limit.
                let before = measured_jerk(&jerky);
                assert!(
                    (0..6).any(|j| before[j] > 1.2 * limit[j]),
                    "{what}: {before:?} without the limit"
                );
                let ratio = smooth.report.duration_s / jerky.report.duration_s;
                assert!(ratio > 1.0 && ratio <= DURATION_RATIO, "{what}: {ratio}");
                assert!(smooth.report.max_path_deviation_m <= settings.midpoint_tolerance);
                assert!(
                    smooth.report.max_orientation_deviation_rad <= settings.orientation_tolerance
                );
                // The averaging ends exactly where the path does.
                let last = smooth.trajectory.samples.last().unwrap();
                assert_eq!(last.q, jerky.trajectory.samples.last().unwrap().q, "{what}");
                println!(
                    "{what}: {:.3} s against {:.3} s ({ratio:.4}), peak jerk / limit {:?}",
                    smooth.report.duration_s,
                    jerky.report.duration_s,
                    smooth
                        .report
                        .peak_jerk_fraction
                        .unwrap()
                        .map(|f| (f * 1e3).round() / 1e3)
                );
            }
        }
    }
}

/// A start inside the limits and away from the singular sets, then two or three LIN and CIRC
/// moves to FK of random joint offsets, some with a linear cap.
fn random_path(rng: &mut ChaCha8Rng, model: &RobotModel) -> Option<PathDefinition> {
    let limits = model.limits();
    let start: Joints = std::array::from_fn(|j| {
        rng.random_range(limits.lower[j].max(-PI)..limits.upper[j].min(PI))
    });
    if Margins::of(model, &start).nearest().1 < 0.1 {
        return None;
    }
    let mut q = start;
    let mut segments = Vec::new();
    for _ in 0..rng.random_range(1..4) {
        let next: Joints = std::array::from_fn(|j| q[j] + rng.random_range(-0.5..0.5));
        let end = model.forward(&next).ok()?;
        let kind = if rng.random_bool(0.4) {
            let bulge: Joints =
                std::array::from_fn(|j| 0.5 * (q[j] + next[j]) + rng.random_range(-0.08..0.08));
            SegmentKind::Circ {
                via: model.forward(&bulge).ok()?,
                end,
            }
        } else {
            SegmentKind::Lin(end)
        };
        let cap = rng.random_bool(0.6).then(|| rng.random_range(0.1..1.0));
        segments.push(Segment {
            kind,
            max_linear_speed: cap,
            max_angular_speed: None,
        });
        q = next;
    }
    Some(PathDefinition {
        model: model.clone(),
        start,
        segments,
    })
}

#[test]
fn random_lin_and_circ_paths_keep_the_jerk_limit_near_the_optimal_duration() {
    for (robot, rate, seed) in [("ur5e", 500.0, 24), ("ur10", 125.0, 25)] {
        let model = RobotModel::preset(robot).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut ratios, mut attempts) = (Vec::new(), 0);
        while ratios.len() < 20 && attempts < 400 {
            attempts += 1;
            let Some(def) = random_path(&mut rng, &model) else {
                continue;
            };
            let settings = PlanSettings::defaults_for(&model);
            assert_eq!(settings.controller_period, 1.0 / rate);
            let Ok(jerky) = plan(
                &def,
                &PlanSettings {
                    max_jerk: None,
                    ..settings.clone()
                },
            ) else {
                // No solution or a jump: not a path this test is about.
                continue;
            };
            let what = format!("{robot} attempt {attempts}");
            let smooth = match plan(&def, &settings) {
                Ok(plan) => plan,
                Err(e) => panic!("{what}: planned without the jerk limit, not with it: {e}"),
            };
            assert_limits_by_finite_differences(&smooth, &what);
            assert!(smooth.report.max_path_deviation_m <= settings.midpoint_tolerance);
            let ratio = smooth.report.duration_s / jerky.report.duration_s;
            assert!(ratio <= DURATION_RATIO, "{what}: {ratio}");
            ratios.push(ratio);
        }
        assert!(ratios.len() >= 20, "{robot}: only {} planned", ratios.len());
        ratios.sort_by(f64::total_cmp);
        println!(
            "{robot} at {rate} Hz: {} paths, duration ratio median {:.4}, largest {:.4}",
            ratios.len(),
            ratios[ratios.len() / 2],
            ratios[ratios.len() - 1]
        );
    }
}

fn parse(text: &str) -> Result<(PathDefinition, PlanSettings), String> {
    let (def, file) = parse_path_file(text, |robot| {
        RobotModel::preset(robot).map_err(|e| e.to_string())
    })
    .map_err(|e| e.to_string())?;
    let settings = PlanSettings::from_file(&def.model, &file);
    Ok((def, settings))
}

const PATH: &str = "robot = \"ur5e\"\nstart = [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0]\n\
    [[segments]]\ntype = \"ptp\"\njoints = [0.5, -1.6, 1.6, -1.5708, -1.5708, 0.3]\n";

fn with_limits(limits: &str) -> String {
    format!("{PATH}[limits]\n{limits}\n")
}

#[test]
fn max_jerk_is_read_from_path_files_and_bad_values_are_refused() {
    let (_, settings) = parse(&with_limits("max_jerk = [100, 100, 100, 200, 200, 200]")).unwrap();
    assert_eq!(
        settings.max_jerk,
        Some([100.0, 100.0, 100.0, 200.0, 200.0, 200.0])
    );
    let (_, settings) = parse(&with_limits("max_jerk = \"none\"")).unwrap();
    assert_eq!(settings.max_jerk, None);
    let (def, settings) = parse(PATH).unwrap();
    assert_eq!(
        settings.max_jerk,
        Some(def.model.limits().max_velocity.map(|v| 100.0 * v)),
        "the documented default"
    );
    for (limits, needle) in [
        ("max_jerk = [100, 100, -5, 100, 100, 100]", "joint 3"),
        ("max_jerk = [100, 0, 100, 100, 100, 100]", "joint 2"),
        ("max_jerk = [100, 100, 100, 100, nan, 100]", "not finite"),
        ("max_jerk = [100, 100, 100]", "3 values"),
        ("max_jerk = \"off\"", "\"none\""),
        ("max_jerk = 100", "max_jerk"),
    ] {
        let error = parse(&with_limits(limits)).unwrap_err();
        assert!(
            error.contains(needle) && error.contains("max_jerk"),
            "{limits}: {error}"
        );
    }
}

#[test]
fn bad_jerk_settings_are_refused_by_the_planner() {
    let (def, settings) = parse(PATH).unwrap();
    for (value, needle) in [
        (-1.0, "positive"),
        (0.0, "positive"),
        (f64::NAN, "positive"),
        (f64::INFINITY, "positive"),
        // Ramping 6.28 rad/s^2 up and down at this jerk takes 1.26e6 s.
        (1e-5, "too small"),
    ] {
        let mut limit = settings.max_jerk.unwrap();
        limit[4] = value;
        let bad = PlanSettings {
            max_jerk: Some(limit),
            ..settings.clone()
        };
        let error = plan(&def, &bad).unwrap_err();
        assert!(matches!(error, PlanError::Definition(_)), "{error:?}");
        let message = error.to_string();
        assert!(
            message.contains("max_jerk of joint 5") && message.contains(needle),
            "{value}: {message}"
        );
    }
    // The smallest accepted limit: a window of exactly 100000 periods plans (slowly, so on a
    // path of one tick's length it is only validated).
    let mut limit = settings.max_jerk.unwrap();
    limit[0] = 2.0 * settings.max_acceleration[0] / (100_000.0 * settings.controller_period);
    limit[0] *= 0.99;
    let error = plan(
        &def,
        &PlanSettings {
            max_jerk: Some(limit),
            ..settings.clone()
        },
    )
    .unwrap_err();
    assert!(error.to_string().contains("101010 samples"), "{error}");
}

fn fnv(hash: &mut u64, v: f64) {
    for b in v.to_bits().to_le_bytes() {
        *hash = (*hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// FNV-1a of every bit of every exported sample: t, q, qd, qdd, the TCP pose and the slot.
fn trajectory_hash(plan: &Plan) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for x in &plan.trajectory.samples {
        fnv(&mut h, x.t);
        for j in 0..6 {
            fnv(&mut h, x.q[j]);
            fnv(&mut h, x.qd[j]);
            fnv(&mut h, x.qdd[j]);
        }
        let p = x.tcp.translation.vector;
        for v in [p.x, p.y, p.z] {
            fnv(&mut h, v);
        }
        for v in x.tcp.rotation.coords.iter() {
            fnv(&mut h, *v);
        }
        fnv(&mut h, x.slot as f64);
    }
    h
}

/// The trajectories of the examples before the jerk limit existed (commit f87c3ad, the same
/// hash computed there), which `max_jerk = "none"` reproduces bit for bit: (file, strategy,
/// rate, samples, hash). The examples are planned with jumps allowed.
const BEFORE_THE_JERK_LIMIT: [(&str, &str, f64, usize, u64); 18] = [
    ("plan-clean.toml", "alg1", 500.0, 2034, 0x56c791a339fedac1),
    ("plan-clean.toml", "alg1", 125.0, 511, 0x08171433b17a967f),
    ("plan-clean.toml", "alg2", 500.0, 2034, 0x56c791a339fedac1),
    ("plan-clean.toml", "alg2", 125.0, 511, 0x08171433b17a967f),
    (
        "plan-clean.toml",
        "optimal",
        500.0,
        2034,
        0x56c791a339fedac1,
    ),
    ("plan-clean.toml", "optimal", 125.0, 511, 0x08171433b17a967f),
    (
        "plan-wrist-singularity.toml",
        "alg1",
        500.0,
        914,
        0x7e6ef50c18f5a351,
    ),
    (
        "plan-wrist-singularity.toml",
        "alg1",
        125.0,
        230,
        0xc5b1e6a3fa703d37,
    ),
    (
        "plan-wrist-singularity.toml",
        "alg2",
        500.0,
        914,
        0x7e6ef50c18f5a351,
    ),
    (
        "plan-wrist-singularity.toml",
        "alg2",
        125.0,
        230,
        0xc5b1e6a3fa703d37,
    ),
    (
        "plan-wrist-singularity.toml",
        "optimal",
        500.0,
        914,
        0x7e6ef50c18f5a351,
    ),
    (
        "plan-wrist-singularity.toml",
        "optimal",
        125.0,
        230,
        0xc5b1e6a3fa703d37,
    ),
    (
        "plan-wrist3-winding.toml",
        "alg1",
        500.0,
        1310,
        0xe7abff7c018530f7,
    ),
    (
        "plan-wrist3-winding.toml",
        "alg1",
        125.0,
        329,
        0xc044f75b790c13e8,
    ),
    (
        "plan-wrist3-winding.toml",
        "alg2",
        500.0,
        6974,
        0x06af248361085256,
    ),
    (
        "plan-wrist3-winding.toml",
        "alg2",
        125.0,
        1745,
        0x32a069fa77d3baad,
    ),
    (
        "plan-wrist3-winding.toml",
        "optimal",
        500.0,
        6929,
        0xd5a4941f17ba72d8,
    ),
    (
        "plan-wrist3-winding.toml",
        "optimal",
        125.0,
        1733,
        0xe04bddbe41789fd8,
    ),
];

#[test]
fn max_jerk_none_gives_the_acceleration_limited_trajectories_bit_for_bit() {
    for (name, strategy, rate, samples, hash) in BEFORE_THE_JERK_LIMIT {
        let (def, settings) = experiment(name);
        let settings = PlanSettings {
            strategy: Strategy::from_name(strategy).unwrap(),
            allow_jumps: true,
            controller_period: 1.0 / rate,
            max_jerk: None,
            ..settings
        };
        let before = plan(&def, &settings).unwrap();
        assert_eq!(
            before.trajectory.samples.len(),
            samples,
            "{name} {strategy} {rate}"
        );
        assert_eq!(trajectory_hash(&before), hash, "{name} {strategy} {rate}");
        // And the jerk limit changes them.
        let limited = plan(
            &def,
            &PlanSettings {
                max_jerk: Some(def.model.limits().max_velocity.map(|v| 100.0 * v)),
                ..settings
            },
        )
        .unwrap();
        assert_ne!(trajectory_hash(&limited), hash);
    }
}
