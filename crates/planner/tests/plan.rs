//! The planner end to end on the example paths and on seeded random LIN paths.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Isometry3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_formats::parse_path_file;
use urkin_kinematics::{Family, Joints, Margins, RobotModel, SolverSettings};
use urkin_planner::geometry::CartesianPath;
use urkin_planner::timing::{CartesianCaps, TimingProblem, parameterize};
use urkin_planner::{
    JumpCause, PathDefinition, Plan, PlanError, PlanSettings, Segment, SegmentKind, Strategy, plan,
};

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

/// Checks the exported samples by finite differences, independently of the planner's numbers.
fn assert_limits_by_finite_differences(plan: &Plan) {
    let s = &plan.trajectory.samples;
    let vmax = plan.model.limits().max_velocity;
    let amax = plan.settings.max_acceleration;
    for k in 0..s.len() {
        for j in 0..6 {
            assert!(
                plan.model.limits().contains(j, s[k].q[j]),
                "joint limit at sample {k}"
            );
        }
        if k + 1 < s.len() {
            let dt = s[k + 1].t - s[k].t;
            assert!(dt > 0.0);
            for (j, limit) in vmax.iter().enumerate() {
                let v = (s[k + 1].q[j] - s[k].q[j]) / dt;
                assert!(
                    v.abs() <= limit * (1.0 + 1e-9),
                    "joint {} speed {v} at {k}",
                    j + 1
                );
            }
        }
        if k > 0 && k + 1 < s.len() {
            let (h0, h1) = (s[k].t - s[k - 1].t, s[k + 1].t - s[k].t);
            for (j, limit) in amax.iter().enumerate() {
                let a = 2.0 * ((s[k + 1].q[j] - s[k].q[j]) / h1 - (s[k].q[j] - s[k - 1].q[j]) / h0)
                    / (h0 + h1);
                assert!(
                    a.abs() <= limit * (1.0 + 1e-6),
                    "joint {} accel {a} at {k}",
                    j + 1
                );
            }
        }
    }
    let first = &s[0];
    let last = s.last().unwrap();
    assert!(
        first.qd.iter().chain(&last.qd).all(|v| *v == 0.0),
        "starts and ends at rest"
    );
}

/// Distance from `p` to a segment's geometry, computed in closed form.
fn distance_to(geometry: &CartesianPath, p: &nalgebra::Vector3<f64>) -> f64 {
    match geometry {
        CartesianPath::Line { .. } => {
            (geometry.position(nearest_parameter(geometry, p)) - p).norm()
        }
        CartesianPath::Arc {
            centre,
            e1,
            e2,
            radius,
            ..
        } => {
            let r = p - centre;
            let axis = e1.cross(e2);
            let height = r.dot(&axis);
            let in_plane = (r - axis * height).norm();
            (height * height + (in_plane - radius).powi(2)).sqrt()
        }
    }
}

/// The geometry of each Cartesian segment of `def` (PTP segments have none), each from where the
/// plan's previous segment ended.
fn cartesian_geometries(plan: &Plan, def: &PathDefinition) -> Vec<CartesianPath> {
    let mut geometries = Vec::new();
    for (index, segment) in def.segments.iter().enumerate() {
        let start_q = if index == 0 {
            def.start
        } else {
            plan.path
                .iter()
                .rfind(|p| p.segment == index - 1)
                .unwrap()
                .q
        };
        let start = plan.model.forward(&start_q).unwrap();
        geometries.push(match segment.kind {
            SegmentKind::Lin(end) => CartesianPath::line(start, end).unwrap(),
            SegmentKind::Circ { via, end } => CartesianPath::arc(start, &via, end).unwrap(),
            SegmentKind::Ptp(_) => continue,
        });
    }
    geometries
}

/// Distance from `p` to the nearest of `geometries`.
fn distance_from_path(geometries: &[CartesianPath], p: &nalgebra::Vector3<f64>) -> f64 {
    geometries
        .iter()
        .map(|g| distance_to(g, p))
        .fold(f64::INFINITY, f64::min)
}

/// Every trajectory sample on a Cartesian segment lies on that segment's geometry (checked in
/// closed form against the geometry, independently of the planner's own samples).
fn assert_on_path(plan: &Plan, def: &PathDefinition, tolerance: f64) {
    let geometries = cartesian_geometries(plan, def);
    let has_ptp = def
        .segments
        .iter()
        .any(|s| matches!(s.kind, SegmentKind::Ptp(_)));
    let mut checked = 0;
    for sample in &plan.trajectory.samples {
        let p = sample.tcp.translation.vector;
        let nearest = distance_from_path(&geometries, &p);
        if nearest > tolerance && has_ptp {
            continue; // on the joint-space segment, which follows no Cartesian geometry
        }
        assert!(
            nearest <= tolerance,
            "TCP {p:?} is {nearest} m off the path"
        );
        checked += 1;
    }
    assert!(checked > plan.trajectory.samples.len() / 2);
}

#[test]
fn the_clean_example_plans_without_jumps_on_the_path_and_within_limits() {
    let (def, settings) = experiment("plan-clean.toml");
    for strategy in [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal] {
        let settings = PlanSettings {
            strategy,
            ..settings.clone()
        };
        let plan = plan(&def, &settings).unwrap();
        let r = &plan.report;
        assert!(r.jumps.is_empty(), "{strategy:?}: {:?}", r.jumps);
        assert!(
            r.branch_changes.is_empty(),
            "{strategy:?}: {:?}",
            r.branch_changes
        );
        assert!(r.minimum_margin.margin > 0.05, "{:?}", r.minimum_margin);
        assert!(r.duration_s > 1.0);
        assert_eq!(plan.trajectory.period, 0.002, "e-Series: 500 Hz");
        assert!(r.peak_velocity_fraction.iter().all(|f| *f <= 1.0 + 1e-9));
        assert!(
            r.peak_acceleration_fraction
                .iter()
                .all(|f| *f <= 1.0 + 1e-6)
        );
        assert_limits_by_finite_differences(&plan);
        assert_on_path(&plan, &def, 1e-3);
        // Every Cartesian segment keeps the gripper pointing straight down: so must every sample
        // that lies on them.
        let down = def.model.forward(&def.start).unwrap().rotation;
        for sample in &plan.trajectory.samples {
            if (sample.tcp.translation.vector.z - 0.30).abs() < 1e-4 {
                let angle = sample.tcp.rotation.angle_to(&down);
                assert!(angle < 1e-3, "orientation {angle} rad off the path");
            }
        }
        let last = plan.trajectory.samples.last().unwrap();
        assert_eq!(last.q, def.start, "the last PTP ends exactly at its target");
    }
}

#[test]
fn the_cartesian_caps_hold_on_the_clean_example() {
    let (def, settings) = experiment("plan-clean.toml");
    let plan = plan(&def, &settings).unwrap();
    let s = &plan.trajectory.samples;
    // The capped segments all run at z = 0.30 m (caps 0.25 and 0.1 m/s); the PTP move home has none.
    let mut checked = 0;
    for k in 0..s.len() - 1 {
        let (a, b) = (s[k].tcp.translation.vector, s[k + 1].tcp.translation.vector);
        if (a.z - 0.30).abs() > 1e-4 || (b.z - 0.30).abs() > 1e-4 {
            continue;
        }
        let v = (b - a).norm() / (s[k + 1].t - s[k].t);
        assert!(
            v <= 0.25 * (1.0 + 1e-3),
            "TCP speed {v} m/s at sample {k} exceeds its cap"
        );
        checked += 1;
    }
    assert!(checked > 100);
}

#[test]
fn a_wrist_crossing_is_reported_as_such() {
    let (def, settings) = experiment("plan-wrist-singularity.toml");
    let settings = PlanSettings {
        allow_jumps: true,
        ..settings
    };
    for strategy in [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal] {
        let plan = plan(
            &def,
            &PlanSettings {
                strategy,
                ..settings.clone()
            },
        )
        .unwrap();
        let r = &plan.report;
        assert_eq!(
            r.minimum_margin.family,
            Family::Wrist,
            "{strategy:?}: {:?}",
            r.minimum_margin
        );
        assert!(
            r.minimum_margin.margin < 0.02,
            "{strategy:?}: {:?}",
            r.minimum_margin
        );
        // Near the crossing the arm either flips the wrist branch, or jumps across, or stays on
        // its branch and turns joints 4 and 6 by about half a turn each to get round.
        let flipped = r
            .branch_changes
            .iter()
            .any(|b| b.from / 2 % 2 != b.to / 2 % 2);
        let crossed = r.jumps.iter().any(|j| {
            matches!(
                j.cause,
                JumpCause::SingularCrossing {
                    family: Family::Wrist,
                    ..
                }
            )
        });
        let turn = |j: usize| {
            plan.path
                .windows(2)
                .map(|w| (w[1].q[j] - w[0].q[j]).abs())
                .sum::<f64>()
        };
        let around = turn(3) > 2.5 && turn(5) > 2.5;
        assert!(flipped || crossed || around, "{strategy:?}: {r:?}");
        // The closest approach is in the middle of the move, where the wrist lines up.
        let middle = plan.path.len() as f64 / 2.0;
        assert!((r.minimum_margin.sample as f64 - middle).abs() < 0.25 * plan.path.len() as f64);
    }
}

#[test]
fn a_path_that_needs_a_branch_change_or_unwinding_is_refused_with_where_and_why() {
    let (def, settings) = experiment("plan-wrist3-winding.toml");
    for (strategy, expected) in [(Strategy::Alg1, "branch"), (Strategy::Optimal, "winding")] {
        let s = PlanSettings {
            strategy,
            ..settings.clone()
        };
        match plan(&def, &s) {
            Err(PlanError::Jumps(report)) => {
                assert!(!report.jumps.is_empty());
                let message = PlanError::Jumps(report.clone()).to_string();
                assert!(
                    message.contains("jump") && message.contains("--allow-jumps"),
                    "{message}"
                );
                let jump = &report.jumps[0];
                assert!(jump.joints.contains(&6) && jump.size_rad > 1.0, "{jump:?}");
                let cause = jump.cause.describe();
                assert!(cause.contains(expected), "{strategy:?}: {cause}");
            }
            Err(other) => panic!("{strategy:?}: expected a jump error, got {other}"),
            Ok(p) => panic!("{strategy:?}: planned without jumps: {:?}", p.report),
        }
        let allowed = plan(
            &def,
            &PlanSettings {
                allow_jumps: true,
                ..s
            },
        )
        .unwrap();
        assert!(!allowed.report.jumps.is_empty());
        assert_limits_by_finite_differences(&allowed);
    }
}

/// A jump played as a joint move is reported once, with its own excursion off the path: no
/// branch change is counted inside it, a branch-change jump's change is listed once where it
/// lands, and the exported TCP's distance from the LIN (measured here, independently) is the
/// jump's `path_deviation_m`, while the plan's largest path deviation leaves the jump out.
#[test]
fn a_played_jump_reports_its_branch_change_once_and_its_own_deviation() {
    let (def, settings) = experiment("plan-wrist3-winding.toml");
    let SegmentKind::Lin(end) = def.segments[0].kind else {
        panic!("the example is one LIN");
    };
    let start = def.model.forward(&def.start).unwrap().translation.vector;
    let axis = (end.translation.vector - start).normalize();
    let off_line = |p: &nalgebra::Vector3<f64>| {
        let d = p - start;
        (d - axis * d.dot(&axis)).norm()
    };
    for strategy in [Strategy::Alg1, Strategy::Optimal] {
        let allowed = PlanSettings {
            allow_jumps: true,
            ..settings.clone()
        };
        let plan = plan_with(&def, &allowed, strategy).unwrap();
        let r = &plan.report;
        assert!(!r.jumps.is_empty(), "{strategy:?}");
        for b in &r.branch_changes {
            for j in &r.jumps {
                assert!(
                    !(j.sample < b.sample && b.sample < j.end_sample),
                    "{strategy:?}: branch change at {} inside jump {}..{}",
                    b.sample,
                    j.sample,
                    j.end_sample
                );
            }
        }
        for j in &r.jumps {
            assert!(
                j.end_sample > j.sample + 1,
                "{strategy:?}: played over samples"
            );
            if let JumpCause::BranchChange { from, to } = j.cause {
                let at_landing: Vec<_> = r
                    .branch_changes
                    .iter()
                    .filter(|b| b.sample == j.end_sample)
                    .collect();
                assert_eq!(at_landing.len(), 1, "{strategy:?}: {:?}", r.branch_changes);
                let b = at_landing[0];
                assert_eq!((b.from, b.to, b.continuous), (from, to, false));
            }
        }
        let farthest = plan
            .trajectory
            .samples
            .iter()
            .map(|s| off_line(&s.tcp.translation.vector))
            .fold(0.0, f64::max);
        let inside = r
            .jumps
            .iter()
            .map(|j| j.path_deviation_m)
            .fold(0.0, f64::max);
        let turned = r
            .jumps
            .iter()
            .map(|j| j.orientation_deviation_rad)
            .fold(0.0, f64::max);
        assert!(r.max_path_deviation_m < 1e-3, "{strategy:?}");
        // The exported samples' excursion is the jump's: off the line by at most that (the
        // jump's path piece is a point of the line).
        let outside = r.max_path_deviation_m + 1e-9;
        assert!(
            farthest <= inside.max(outside),
            "{strategy:?}: {farthest} > {inside}"
        );
        if strategy == Strategy::Alg1 {
            // A branch change moves the arm and the TCP with it, and the file shows it.
            assert!(
                inside > 0.1 && farthest > 0.5 * inside,
                "{farthest} vs {inside}"
            );
        } else {
            // Unwinding joint 6 leaves the TCP on the path but turns the tool a full turn.
            assert!(inside < 1e-6 && turned > 1.0, "{inside} m, {turned} rad");
        }
    }
}

/// `def` planned with `settings` under `strategy`.
fn plan_with(
    def: &PathDefinition,
    settings: &PlanSettings,
    strategy: Strategy,
) -> Result<Plan, PlanError> {
    plan(
        def,
        &PlanSettings {
            strategy,
            ..settings.clone()
        },
    )
}

/// A LIN of up to 0.4 rad per joint from a random start inside the model's limits and +-pi that
/// keeps a margin of 0.1 from every singular set.
fn random_lin(rng: &mut ChaCha8Rng, model: &RobotModel) -> Option<PathDefinition> {
    let limits = model.limits();
    let start: Joints = std::array::from_fn(|j| {
        rng.random_range(limits.lower[j].max(-PI)..limits.upper[j].min(PI))
    });
    let (_, margin) = Margins::of(model, &start).nearest();
    if margin < 0.1 {
        return None;
    }
    let end_q: Joints = std::array::from_fn(|j| start[j] + rng.random_range(-0.4..0.4));
    let end = model.forward(&end_q).ok()?;
    Some(PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind: SegmentKind::Lin(end),
            max_linear_speed: Some(0.25),
            max_angular_speed: None,
        }],
    })
}

#[test]
fn optimal_never_travels_more_than_the_greedy_strategies_on_random_lin_paths() {
    let model = RobotModel::preset("ur10e").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut compared = 0;
    let mut attempts = 0;
    while compared < 12 && attempts < 200 {
        attempts += 1;
        let Some(def) = random_lin(&mut rng, &model) else {
            continue;
        };
        let settings = PlanSettings::defaults_for(&model);
        let run = |strategy| plan_with(&def, &settings, strategy);
        let (Ok(a1), Ok(a2), Ok(opt)) = (
            run(Strategy::Alg1),
            run(Strategy::Alg2),
            run(Strategy::Optimal),
        ) else {
            continue;
        };
        let o = opt.report.selection_travel_rad;
        assert!(
            o <= a1.report.selection_travel_rad + 1e-12,
            "{o} > alg1 {}",
            a1.report.selection_travel_rad
        );
        assert!(
            o <= a2.report.selection_travel_rad + 1e-12,
            "{o} > alg2 {}",
            a2.report.selection_travel_rad
        );
        assert_limits_by_finite_differences(&opt);
        compared += 1;
    }
    assert!(
        compared >= 12,
        "only {compared} random paths were plannable by all strategies"
    );
}

/// On the acceleration-limited timing (`max_jerk = "none"`): the jerk limit's averaging
/// lengthens the motion by its window, and the certificate is the profile's before it.
#[test]
fn the_timing_is_time_optimal_at_every_sample_of_a_plan() {
    let (def, mut settings) = experiment("plan-clean.toml");
    settings.max_jerk = None;
    let plan = plan(&def, &settings).unwrap();
    let q: Vec<Joints> = plan.path.iter().map(|p| p.q).collect();
    let tcp: Vec<Isometry3<f64>> = q.iter().map(|q| plan.model.forward(q).unwrap()).collect();
    let caps: Vec<CartesianCaps> = plan.path[1..]
        .iter()
        .zip(&plan.cap_scales)
        .map(|(p, &scale)| CartesianCaps {
            linear: def.segments[p.segment].max_linear_speed.map(|v| v * scale),
            angular: def.segments[p.segment].max_angular_speed.map(|w| w * scale),
        })
        .collect();
    let timed = parameterize(&TimingProblem {
        q: &q,
        tcp: &tcp,
        caps: &caps,
        max_velocity: plan.model.limits().max_velocity,
        max_acceleration: settings.max_acceleration,
        max_jerk: None,
    })
    .unwrap();
    // The caps were tightened a little so that they hold between grid points too.
    assert!(plan.report.cap_scale > 0.95 && plan.report.cap_scale < 1.0);
    let active = timed.active_constraints();
    assert_eq!(active.len(), timed.profile().len());
    for c in active {
        assert!(c.ratio >= 0.99, "{c:?}");
    }
    assert!((timed.duration() - plan.report.duration_s).abs() < settings.controller_period + 1e-9);
}

#[test]
fn bad_path_files_are_refused_with_a_reason() {
    let resolve = |robot: &str| RobotModel::preset(robot).map_err(|e| e.to_string());
    let cases = [
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\nsegments = []\n",
            "no segments",
        ),
        (
            "robot = \"ur7\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "ur7",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0]\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "start has 3 values",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\ncolour = 1\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "colour",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"jump\"\n",
            "unknown type",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"lin\"\n",
            "pose is missing",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"circ\"\npose = [0.4,0,0.3,0,3.14,0]\n",
            "via",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"lin\"\npose = [0.4,0,0.3,0,3.14,0]\nmax_linear_speed = -1\n",
            "positive",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[limits]\njump_limit = [4,4,4,4,4,4]\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "(0, pi)",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"lin\"\npose = [0.4,0,inf,0,3.14,0]\n",
            "not finite",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[[segments]]\ntype = \"lin\"\npose = { position = [0.4,0,0.3], quaternion = [2,0,0,0] }\n",
            "norm",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[limits]\norientation_tolerance = 0\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "orientation_tolerance = 0 must be a positive finite number",
        ),
        (
            "robot = \"ur5e\"\nstart = [0,0,0,0,0,0]\n[limits]\norientation_tolerance = nan\n[[segments]]\ntype = \"ptp\"\njoints = [0,0,0,0,0,0]\n",
            "orientation_tolerance = NaN must be a positive finite number",
        ),
        ("not toml at all", "path file"),
    ];
    for (text, needle) in cases {
        let e = parse_path_file(text, resolve).unwrap_err();
        assert!(e.to_string().contains(needle), "{text:?}: {e}");
    }
    // Errors found while planning.
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [0.0, -1.9, 1.9, -FRAC_PI_2, -FRAC_PI_2, 0.0];
    let p0 = model.forward(&start).unwrap();
    let def = |kind| PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind,
            max_linear_speed: None,
            max_angular_speed: None,
        }],
    };
    let settings = PlanSettings::defaults_for(&model);
    let collinear = def(SegmentKind::Circ { via: p0, end: p0 });
    assert!(
        plan(&collinear, &settings)
            .unwrap_err()
            .to_string()
            .contains("collinear")
    );
    let far = urkin_kinematics::pose_from_rotation_vector(&[3.0, 0.0, 0.3, 0.0, PI, 0.0]).unwrap();
    let e = plan(&def(SegmentKind::Lin(far)), &settings).unwrap_err();
    assert!(matches!(e, PlanError::NoSolution { .. }), "{e}");
    // Definitions built in code are checked as path files are: non-finite numbers and speed
    // caps that are not positive are refused up front, naming the segment.
    let mut nan_pose = p0;
    nan_pose.translation.vector.z = f64::NAN;
    let mut nan_joints = start;
    nan_joints[2] = f64::INFINITY;
    let capped = |linear, angular| PathDefinition {
        segments: vec![Segment {
            kind: SegmentKind::Lin(p0),
            max_linear_speed: linear,
            max_angular_speed: angular,
        }],
        ..def(SegmentKind::Lin(p0))
    };
    for (bad, needle) in [
        (
            def(SegmentKind::Lin(nan_pose)),
            "segment 1: LIN target pose translation z is not finite (NaN)",
        ),
        (
            def(SegmentKind::Circ {
                via: p0,
                end: nan_pose,
            }),
            "segment 1: CIRC end pose translation z is not finite (NaN)",
        ),
        (
            def(SegmentKind::Ptp(urkin_planner::PtpTarget::Pose(nan_pose))),
            "segment 1: PTP target pose translation z is not finite (NaN)",
        ),
        (
            def(SegmentKind::Ptp(urkin_planner::PtpTarget::Joints(
                nan_joints,
            ))),
            "segment 1: PTP target joint 3 = inf is not finite",
        ),
        (
            capped(Some(-1.5), None),
            "segment 1: max_linear_speed = -1.5 must be a positive finite number",
        ),
        (
            capped(None, Some(0.0)),
            "segment 1: max_angular_speed = 0 must be a positive finite number",
        ),
        (
            capped(Some(f64::NAN), None),
            "segment 1: max_linear_speed = NaN must be",
        ),
    ] {
        let e = plan(&bad, &settings).unwrap_err();
        assert!(matches!(e, PlanError::Definition(_)), "{e:?}");
        assert!(e.to_string().contains(needle), "{e}");
    }
    assert!(plan(&capped(Some(0.2), Some(1.0)), &settings).is_ok());
    let empty = PathDefinition {
        segments: Vec::new(),
        ..def(SegmentKind::Lin(p0))
    };
    assert!(
        plan(&empty, &settings)
            .unwrap_err()
            .to_string()
            .contains("no segments")
    );
    let mut unbounded = settings.clone();
    unbounded.orientation_tolerance = f64::INFINITY;
    assert!(
        plan(&def(SegmentKind::Lin(p0)), &unbounded)
            .unwrap_err()
            .to_string()
            .contains("orientation_tolerance = inf must be a positive finite number")
    );
    let mut outside = settings.clone();
    outside.max_acceleration[2] = 0.0;
    assert!(
        plan(&def(SegmentKind::Lin(p0)), &outside)
            .unwrap_err()
            .to_string()
            .contains("max_acceleration")
    );
    for (period, rate) in [(1e300, "1e-300 Hz"), (1e-7, "1e7 Hz")] {
        let mut odd_rate = settings.clone();
        odd_rate.controller_period = period;
        let e = plan(&def(SegmentKind::Lin(p0)), &odd_rate).unwrap_err();
        assert!(
            e.to_string().contains(rate) && e.to_string().contains("1 Hz to 100 kHz"),
            "{e}"
        );
    }
    let mut fine = settings.clone();
    fine.max_linear_step = 1e-9;
    let away =
        urkin_kinematics::pose_from_rotation_vector(&[-0.45, -0.133, 0.3, 2.2214, 2.2214, 0.0])
            .unwrap();
    let e = plan(&def(SegmentKind::Lin(away)), &fine).unwrap_err();
    assert!(e.to_string().contains("at most 100000"), "{e}");
    let mut bad_start = def(SegmentKind::Lin(p0));
    bad_start.start[0] = 7.0;
    assert!(
        plan(&bad_start, &settings)
            .unwrap_err()
            .to_string()
            .contains("outside its limits")
    );
}

fn parse(text: &str) -> (PathDefinition, PlanSettings) {
    let (def, file) = parse_path_file(text, |robot| {
        RobotModel::preset(robot).map_err(|e| e.to_string())
    })
    .expect("the path parses");
    let settings = PlanSettings::from_file(&def.model, &file);
    (def, settings)
}

/// Highest and lowest value of each joint over the exported trajectory.
fn joint_range(plan: &Plan) -> ([f64; 6], [f64; 6]) {
    let mut lo = [f64::INFINITY; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    for s in &plan.trajectory.samples {
        for j in 0..6 {
            lo[j] = lo[j].min(s.q[j]);
            hi[j] = hi[j].max(s.q[j]);
        }
    }
    (lo, hi)
}

/// The reviewer's lim3.toml: joint 6 runs up to its limit 2 pi in one joint move and back down
/// in the next. The old spline's tangent at the corner took it to 6.284327 (1.1e-3 rad above
/// the limit) in the export.
#[test]
fn a_joint_turning_at_its_limit_stays_within_it() {
    let tau = std::f64::consts::TAU;
    let text = format!(
        "robot = \"ur5e\"\nstart = [0.0, -1.9, 1.9, -1.5708, -1.5708, 5.8]\n\
         [[segments]]\ntype = \"ptp\"\njoints = [0.0, -1.9, 1.9, -1.5708, -1.5708, {tau:?}]\n\
         [[segments]]\ntype = \"ptp\"\njoints = [1.0, -1.9, 1.9, -1.5708, -1.5708, 6.2]\n"
    );
    let (def, settings) = parse(&text);
    for allow_jumps in [false, true] {
        let plan = plan(
            &def,
            &PlanSettings {
                allow_jumps,
                ..settings.clone()
            },
        )
        .unwrap();
        let (lo, hi) = joint_range(&plan);
        // Exactly within: the limit is the turning sample, and the curve never passes it.
        assert!(hi[5] <= tau, "joint 6 peaks at {}", hi[5]);
        assert!(
            lo[5] >= 5.8 && hi[0] <= 1.0 && lo[0] >= 0.0,
            "{lo:?} {hi:?}"
        );
        assert_limits_by_finite_differences(&plan);
    }
}

/// The reviewer's lim2.toml: the same with joint 6 limited to [-3, 3] by the model (it reached
/// 3.00125).
#[test]
fn a_joint_turning_at_a_model_limit_stays_within_it() {
    let ur5e = RobotModel::preset("ur5e").unwrap();
    let mut limits = *ur5e.limits();
    limits.lower[5] = -3.0;
    limits.upper[5] = 3.0;
    limits.lower[2] = -3.0;
    limits.upper[2] = 3.0;
    let model = RobotModel::new("ur5e-lim", *ur5e.dh(), limits).unwrap();
    let ptp = |q: Joints| Segment {
        kind: SegmentKind::Ptp(urkin_planner::PtpTarget::Joints(q)),
        max_linear_speed: None,
        max_angular_speed: None,
    };
    let def = PathDefinition {
        model: model.clone(),
        start: [0.0, -1.9, 1.9, -FRAC_PI_2, -FRAC_PI_2, 2.5],
        segments: vec![
            ptp([0.0, -1.9, 1.9, -FRAC_PI_2, -FRAC_PI_2, 3.0]),
            ptp([1.0, -1.9, 1.9, -FRAC_PI_2, -FRAC_PI_2, 2.95]),
        ],
    };
    for allow_jumps in [false, true] {
        let settings = PlanSettings {
            allow_jumps,
            ..PlanSettings::defaults_for(&model)
        };
        let plan = plan(&def, &settings).unwrap();
        let (_, hi) = joint_range(&plan);
        assert!(hi[5] <= 3.0, "joint 6 peaks at {}", hi[5]);
        assert_limits_by_finite_differences(&plan);
    }
}

/// The reviewer's wccirc.toml: a CIRC that is exactly the q5 rotation 0.25 -> 0 -> -0.25 of
/// [0.3, -1.6, 1.6, -1.4, q5, 0.2] on a UR5e. It goes through s5 = 0, so it is a wrist crossing
/// whatever the sampling: before, 0.02 and 0.0249 rad steps accepted it as a "continuous"
/// branch change with a reported margin of 1e-2, 0.025 and 0.05 refused it.
#[test]
fn a_wrist_crossing_between_samples_is_a_crossing_at_any_sampling() {
    let base = "robot=\"ur5e\"\nstart=[0.3,-1.6,1.6,-1.4,0.25,0.2]\n[[segments]]\ntype=\"circ\"\n\
        via=[-0.38786196072798507,-0.36376821229605,0.5703730571454857,1.1816624865705017,\
        1.1008325893377895,-0.7024603987777466]\n\
        pose=[-0.384775813732377,-0.35957247431139716,0.5460901623268792,1.3357303491710937,\
        1.2926307857745354,-0.5984227263663637]\n";
    let wrist_crossing = |j: &urkin_planner::Jump| {
        matches!(
            j.cause,
            JumpCause::SingularCrossing {
                family: Family::Wrist,
                ..
            }
        )
    };
    for step in [0.02, 0.0249, 0.025, 0.05] {
        let (def, settings) = parse(base);
        for strategy in [Strategy::Optimal, Strategy::Alg1, Strategy::Alg2] {
            let s = PlanSettings {
                strategy,
                max_angular_step: step,
                ..settings.clone()
            };
            match plan(&def, &s) {
                Err(PlanError::Jumps(report)) => {
                    assert!(
                        report.jumps.iter().any(wrist_crossing),
                        "{strategy:?} at {step}: {:?}",
                        report.jumps
                    );
                    // At the finer samplings optimal and alg1 pass through s5 = 0 on their
                    // branch (margin 0: the old code accepted that); otherwise the choice jumps
                    // next to it (margin at the finest subdivision).
                    let m = &report.minimum_margin;
                    assert!(m.margin < 1e-3 && m.family == Family::Wrist, "{m:?}");
                    if strategy != Strategy::Alg2 && step < 0.025 {
                        assert_eq!(m.margin, 0.0, "{strategy:?} at {step}: {m:?}");
                    }
                }
                Err(other) => panic!("{strategy:?} at {step}: {other}"),
                Ok(p) => panic!("{strategy:?} at {step}: accepted: {:?}", p.report),
            }
            let allowed = plan(
                &def,
                &PlanSettings {
                    allow_jumps: true,
                    ..s
                },
            )
            .unwrap();
            let r = &allowed.report;
            assert!(r.jumps.iter().any(wrist_crossing), "{:?}", r.jumps);
            assert!(r.minimum_margin.margin < 1e-3, "{:?}", r.minimum_margin);
            if strategy != Strategy::Alg2 && step < 0.025 {
                assert_eq!(r.minimum_margin.margin, 0.0, "{:?}", r.minimum_margin);
                // The wrist flip at the crossing is no longer a "continuous" branch change.
                assert!(
                    r.branch_changes.iter().all(|b| !b.continuous),
                    "{:?}",
                    r.branch_changes
                );
            }
        }
    }
}

/// Signed singular factors `(s5, s3, shoulder term)` of a configuration.
fn factors(model: &RobotModel, q: &Joints) -> [f64; 3] {
    let (s3, s5, shoulder) = model.singular_factors(q);
    [s5, s3, shoulder]
}

/// What every accepted plan of Cartesian segments must show: no singular factor changes sign (or
/// vanishes) between consecutive path samples or exported samples, and the reported minimum
/// margin is no larger than the margin at any of them.
fn assert_no_crossing_and_honest_margin(plan: &Plan) {
    let m = plan.report.minimum_margin.margin;
    let qs = plan
        .path
        .iter()
        .map(|p| p.q)
        .chain(plan.trajectory.samples.iter().map(|s| s.q));
    for q in qs {
        assert!(m <= Margins::of(&plan.model, &q).nearest().1);
    }
    for seq in [
        plan.path.iter().map(|p| p.q).collect::<Vec<_>>(),
        plan.trajectory.samples.iter().map(|s| s.q).collect(),
    ] {
        for w in seq.windows(2) {
            let (a, b) = (factors(&plan.model, &w[0]), factors(&plan.model, &w[1]));
            for f in 0..3 {
                assert!(
                    a[f] * b[f] > 0.0,
                    "factor {f} changes sign: {:?}",
                    plan.report
                );
            }
        }
    }
}

/// The reviewer's shoulder case: a tool-down LIN along y = d4 + 1e-9 on a UR5e, passing within
/// a nanometre of the shoulder singular set. It was accepted with a reported minimum margin
/// (over the path samples) of 4e-4 while the exported trajectory went to 5.8e-6 and changed the
/// shoulder term's sign twice between path samples.
#[test]
fn a_shoulder_near_miss_is_refused_or_reported_honestly() {
    let text = "robot=\"ur5e\"\nstart=[-0.6433531052661219,-1.7691382091419319,\
        1.9734316891329515,-1.7750898067859162,-1.5707963267948966,0.9274432215287747]\n\
        [sampling]\nmax_linear_step=0.0050001\n[[segments]]\ntype=\"lin\"\n\
        pose=[0.4,0.133300001,0.4,3.141592653589793,0.0,0.0]\nmax_linear_speed=0.25\n";
    let (def, settings) = parse(text);
    match plan(&def, &settings) {
        Err(PlanError::Jumps(report)) => {
            assert!(
                report.jumps.iter().any(|j| matches!(
                    j.cause,
                    JumpCause::SingularCrossing {
                        family: Family::Shoulder,
                        ..
                    }
                )),
                "{:?}",
                report.jumps
            );
            assert!(report.minimum_margin.margin < 1e-5, "{report:?}");
        }
        Err(other) => panic!("{other}"),
        Ok(p) => assert_no_crossing_and_honest_margin(&p),
    }
    let allowed = plan(
        &def,
        &PlanSettings {
            allow_jumps: true,
            ..settings
        },
    )
    .unwrap();
    let m = allowed.report.minimum_margin.margin;
    for s in &allowed.trajectory.samples {
        assert!(m <= Margins::of(&allowed.model, &s.q).nearest().1);
    }
}

#[test]
fn accepted_random_lin_plans_never_cross_a_singularity() {
    let model = RobotModel::preset("ur5e").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut accepted, mut attempts) = (0, 0);
    while accepted < 8 && attempts < 100 {
        attempts += 1;
        let Some(def) = random_lin(&mut rng, &model) else {
            continue;
        };
        let settings = PlanSettings::defaults_for(&model);
        if let Ok(p) = plan(&def, &settings) {
            assert_no_crossing_and_honest_margin(&p);
            accepted += 1;
        }
    }
    assert!(accepted >= 8, "only {accepted} of {attempts} accepted");
}

/// A Techman arm plans in Techman's joint angles: random LINs on a TM5-900 and a TM14 from
/// starts inside Techman's limits (elbow +-155 and +-163 degrees), under every strategy, stay
/// inside those limits, on the path, within the speed and acceleration limits and clear of every
/// singular set, and each sample's TCP is the model's FK of its joints.
#[test]
fn techman_lin_paths_plan_in_techmans_joint_angles_and_limits() {
    for name in ["tm5-900", "tm14"] {
        let model = RobotModel::preset(name).unwrap();
        let limits = *model.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(55);
        let (mut accepted, mut attempts) = (0, 0);
        while accepted < 4 && attempts < 100 {
            attempts += 1;
            let Some(def) = random_lin(&mut rng, &model) else {
                continue;
            };
            let settings = PlanSettings::defaults_for(&model);
            let plans: Vec<Plan> = [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal]
                .into_iter()
                .filter_map(|strategy| plan_with(&def, &settings, strategy).ok())
                .collect();
            if plans.is_empty() {
                continue;
            }
            accepted += 1;
            for plan in &plans {
                assert_no_crossing_and_honest_margin(plan);
                assert_limits_by_finite_differences(plan);
                assert_on_path(plan, &def, 1e-3);
                for sample in &plan.trajectory.samples {
                    for j in 0..6 {
                        assert!(
                            (limits.lower[j]..=limits.upper[j]).contains(&sample.q[j]),
                            "{name}: joint {} at {} rad",
                            j + 1,
                            sample.q[j]
                        );
                    }
                    let (dp, dr) = urkin_kinematics::pose_distance(
                        &model.forward(&sample.q).unwrap(),
                        &sample.tcp,
                    );
                    assert!(dp < 1e-12 && dr < 1e-12, "{name}: TCP {dp} m, {dr} rad");
                }
            }
        }
        assert!(
            accepted >= 4,
            "{name}: only {accepted} of {attempts} planned"
        );
    }
}

/// A LIN from a configuration with `q5 = 0.1` to one near `q5 = -0.1` (the other joints moved
/// by up to 0.3 rad): the line passes close to the wrist singular set, where one branch's q4
/// and q6 turn fast and the other wrist branch comes within a small joint step.
fn near_wrist_singularity_lin(rng: &mut ChaCha8Rng, model: &RobotModel) -> Option<PathDefinition> {
    let base: Joints = std::array::from_fn(|_| rng.random_range(-2.5..2.5));
    if base[2].sin().abs() < 0.3 {
        return None;
    }
    let mut start = base;
    start[4] = 0.1;
    let mut end: Joints = std::array::from_fn(|j| base[j] + rng.random_range(-0.3..0.3));
    end[4] = -0.1 + rng.random_range(-0.05..0.05);
    Some(PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind: SegmentKind::Lin(model.forward(&end).ok()?),
            max_linear_speed: Some(0.25),
            max_angular_speed: None,
        }],
    })
}

/// Whether the start's branch continues smoothly along the whole of `def`'s one LIN: 20,000 equal
/// steps of IK in the start's slot, each joint at the winding nearest the step before, no joint
/// step above 0.01 rad and `s5` keeping its sign. Independent of the planner's sampling.
fn start_branch_continues(def: &PathDefinition) -> bool {
    let model = &def.model;
    let SegmentKind::Lin(end) = def.segments[0].kind else {
        panic!("one LIN");
    };
    let line = CartesianPath::line(model.forward(&def.start).unwrap(), end).unwrap();
    let slot = model.branch_of(&def.start).slot();
    let mut previous = def.start;
    let n = 20_000;
    for i in 1..=n {
        let solutions = model
            .inverse(&line.pose(i as f64 / n as f64), &SolverSettings::DEFAULT)
            .unwrap();
        let Some((_, q)) = solutions.valid().find(|(s, _)| *s == slot) else {
            return false;
        };
        let q: Joints = std::array::from_fn(|j| {
            previous[j] + (q[j] - previous[j] + PI).rem_euclid(2.0 * PI) - PI
        });
        if (0..6).any(|j| (q[j] - previous[j]).abs() > 0.01)
            || (q[4].sin() > 0.0) != (def.start[4].sin() > 0.0)
        {
            return false;
        }
        previous = q;
    }
    true
}

/// Next to a wrist singularity the least-motion choice at a coarse sampling is often the other
/// wrist branch: a small joint step across `s5 = 0` (a crossing), or a step that looks like a
/// jump on the branch while the branch itself moves continuously, fast. Of the 120 lines drawn
/// here the start's branch continues on 90; Algorithm 1 and `optimal` used to refuse 14 of them
/// and Algorithm 2 4 (one of those at the wrong winding of a joint that turned more than pi
/// between two samples). Now the sampling follows the start's branch too, and `optimal` counts
/// crossings as defects and asks the continuity check about steps within a branch: wherever the
/// branch continues, every strategy plans the line on it, without a crossing; wherever a greedy
/// strategy plans a line, `optimal` does too.
#[test]
fn every_strategy_stays_on_a_branch_that_continues_past_a_near_wrist_singularity() {
    let model = RobotModel::preset("ur5e").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let settings = PlanSettings::defaults_for(&model);
    let (mut lines, mut continuing) = (0, 0);
    while lines < 120 {
        let Some(def) = near_wrist_singularity_lin(&mut rng, &model) else {
            continue;
        };
        lines += 1;
        let run = |strategy| plan_with(&def, &settings, strategy);
        let plans = [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal].map(|s| (s, run(s)));
        for (strategy, result) in &plans {
            if let Ok(p) = result {
                assert_no_crossing_and_honest_margin(p);
            } else if start_branch_continues(&def) {
                panic!(
                    "line {lines} (start {:?}): the start's branch continues, {strategy:?}: {}",
                    def.start,
                    result.as_ref().unwrap_err()
                );
            }
        }
        if start_branch_continues(&def) {
            continuing += 1;
            for (strategy, result) in &plans {
                let report = &result.as_ref().unwrap().report;
                assert!(
                    report.branch_changes.is_empty(),
                    "line {lines}, {strategy:?}: {:?}",
                    report.branch_changes
                );
            }
        }
        let greedy_planned = plans[..2].iter().any(|(_, r)| r.is_ok());
        assert!(
            !greedy_planned || plans[2].1.is_ok(),
            "line {lines} (start {:?}): a greedy strategy plans it, optimal: {}",
            def.start,
            plans[2].1.as_ref().unwrap_err()
        );
    }
    assert!(
        continuing >= 60,
        "the start's branch continues on only {continuing} of {lines} lines"
    );
}

/// A line of that generator on which `optimal` used to switch to the other wrist branch across
/// `s5 = 0` (refused as a wrist crossing) while its own branch continues smoothly.
#[test]
fn optimal_keeps_its_wrist_branch_past_a_near_wrist_singularity() {
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [
        -1.3271899234095108,
        -0.18033712893879006,
        1.533492958372503,
        -0.7797663181251646,
        0.1,
        1.2053739638002803,
    ];
    let end = [
        -1.6248729359592735,
        -0.0012096836156809676,
        1.289722251738429,
        -0.6284073925897747,
        -0.05740233661568171,
        1.174732746885242,
    ];
    let def = PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind: SegmentKind::Lin(model.forward(&end).unwrap()),
            max_linear_speed: Some(0.25),
            max_angular_speed: None,
        }],
    };
    let settings = PlanSettings {
        strategy: Strategy::Optimal,
        ..PlanSettings::defaults_for(&model)
    };
    let p = plan(&def, &settings).unwrap();
    assert_no_crossing_and_honest_margin(&p);
    assert!(
        p.report.branch_changes.is_empty(),
        "{:?}",
        p.report.branch_changes
    );
    // It passes within 1e-3 of s5 = 0 on its branch: the wrist joints turn fast there.
    let closest = p
        .path
        .iter()
        .map(|s| s.q[4].sin())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 0.0 && closest < 2e-3, "closest s5 {closest}");
    assert_on_path(&p, &def, 1e-3);
    assert_limits_by_finite_differences(&p);
}

/// `strategy::optimal` on its own, on a line through a wrist-singular pose (from the start,
/// through FK of the start with q5 = 0, to the mirror image: position 2 p_s - p_a, orientation
/// R_s R_a^T R_s). Continuing through s5 = 0 onto the other wrist branch is a smooth crossing;
/// staying on the start's branch takes a flip of q4 and q6, more travel. Told (by `resolves`)
/// that the flip is continuous, `optimal` must stay, since the crossing is a defect; told that it
/// is not, both are one defect and the crossing travels less.
#[test]
fn optimal_counts_a_crossing_and_a_resolvable_step_as_it_is_told() {
    use urkin_planner::strategy::{Choice, Solver, optimal};
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [0.4, -1.7, 1.5, -1.2, 0.3, 0.1];
    let from_pose = model.forward(&start).unwrap();
    let singular = model.forward(&[0.4, -1.7, 1.5, -1.2, 0.0, 0.1]).unwrap();
    let mirror = Isometry3::from_parts(
        nalgebra::Translation3::from(
            2.0 * singular.translation.vector - from_pose.translation.vector,
        ),
        singular.rotation * from_pose.rotation.inverse() * singular.rotation,
    );
    let line = CartesianPath::line(from_pose, mirror).unwrap();
    let n = 41; // an even count of steps puts no sample on the singular pose itself
    let poses: Vec<_> = (1..=n).map(|i| line.pose(i as f64 / n as f64)).collect();
    let slot = model.branch_of(&start).slot();
    let from = Choice { q: start, slot };
    let limits = vec![[0.5; 6]; n];
    let sign_changes = |chosen: &[Choice]| {
        let mut previous = factors(&model, &start);
        let mut changes = 0;
        for c in chosen {
            let now = factors(&model, &c.q);
            changes += (0..3).filter(|&f| previous[f] * now[f] < 0.0).count();
            previous = now;
        }
        changes
    };
    for continuous in [true, false] {
        let mut asked = 0;
        let mut resolves = |_: usize, _: &Choice, _: &Choice| {
            asked += 1;
            continuous
        };
        let solver = Solver::new(&model, SolverSettings::DEFAULT, [1.0; 6]);
        let chosen = optimal(&solver, &poses, &from, &limits, &mut resolves).unwrap();
        assert!(
            asked > 0,
            "no step within a slot went beyond the jump limit"
        );
        let stays = chosen.iter().all(|c| c.slot == slot);
        if continuous {
            assert!(stays && sign_changes(&chosen) == 0, "{chosen:?}");
        } else {
            assert!(!stays && sign_changes(&chosen) == 1, "{chosen:?}");
        }
    }
}

/// [`cartesian_geometries`] of a path whose every segment is Cartesian.
fn only_cartesian_geometries(plan: &Plan, def: &PathDefinition) -> Vec<CartesianPath> {
    let geometries = cartesian_geometries(plan, def);
    assert_eq!(
        geometries.len(),
        def.segments.len(),
        "Cartesian segments only"
    );
    geometries
}

/// The largest distance of an exported sample's TCP from the nearest of the path's Cartesian
/// segments (closed form, [`distance_to`]); every segment of `def` is Cartesian.
fn largest_distance_from_path(plan: &Plan, def: &PathDefinition) -> f64 {
    let geometries = only_cartesian_geometries(plan, def);
    plan.trajectory
        .samples
        .iter()
        .map(|s| distance_from_path(&geometries, &s.tcp.translation.vector))
        .fold(0.0, f64::max)
}

/// The parameter in [0, 1] of the point of `geometry` nearest to `p`, in closed form.
fn nearest_parameter(geometry: &CartesianPath, p: &nalgebra::Vector3<f64>) -> f64 {
    match geometry {
        CartesianPath::Line { start, end } => {
            let (a, b) = (start.translation.vector, end.translation.vector);
            let d = b - a;
            if d.norm_squared() > 0.0 {
                ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            }
        }
        CartesianPath::Arc {
            centre,
            e1,
            e2,
            sweep,
            ..
        } => {
            let r = p - centre;
            let angle = r.dot(e2).atan2(r.dot(e1)).rem_euclid(TAU);
            if angle <= *sweep {
                angle / sweep
            } else if angle - sweep < TAU - angle {
                1.0
            } else {
                0.0
            }
        }
    }
}

/// The smallest angle (rad) between `rotation` and the orientations of `geometry` between the
/// parameters `u0 <= u1`: a scan, then a golden-section search around its best point (near the
/// path, the angle to the points of one geodesic has a single minimum; far from it, the scan
/// finds the nearer end).
fn smallest_angle_between(
    geometry: &CartesianPath,
    u0: f64,
    u1: f64,
    rotation: &nalgebra::UnitQuaternion<f64>,
) -> f64 {
    let angle = |u: f64| geometry.pose(u).rotation.angle_to(rotation);
    const SCAN: usize = 64;
    let at = |i: usize| u0 + (u1 - u0) * i as f64 / SCAN as f64;
    let best = (0..=SCAN)
        .min_by(|&i, &j| angle(at(i)).total_cmp(&angle(at(j))))
        .unwrap();
    let (mut lo, mut hi) = (at(best.saturating_sub(1)), at((best + 1).min(SCAN)));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (a, b) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
        if angle(a) <= angle(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    angle(0.5 * (lo + hi)).min(angle(at(best)))
}

/// The largest angle (rad) between an exported sample's TCP orientation and the commanded
/// orientations of the nearest of the Cartesian segments at the points within the plan's
/// `midpoint_tolerance` of the sample (along-track on a line; over the whole segment where it
/// does not move the TCP; at the nearest point where none is that close).
fn largest_orientation_error(plan: &Plan, def: &PathDefinition) -> f64 {
    let geometries = only_cartesian_geometries(plan, def);
    let tolerance = plan.settings.midpoint_tolerance;
    plan.trajectory
        .samples
        .iter()
        .map(|sample| {
            let p = sample.tcp.translation.vector;
            // The nearest point of each segment itself: an arc's circle goes on past its ends.
            let distance = |g: &CartesianPath| (g.position(nearest_parameter(g, &p)) - p).norm();
            let nearest = geometries
                .iter()
                .min_by(|a, b| distance(a).total_cmp(&distance(b)))
                .unwrap();
            let (length, _) = nearest.extent();
            let (u, d) = (nearest_parameter(nearest, &p), distance(nearest));
            let (u0, u1) = if length < 1e-9 {
                (0.0, 1.0)
            } else if d > tolerance {
                (u, u)
            } else {
                let half = (tolerance * tolerance - d * d).sqrt() / length;
                ((u - half).max(0.0), (u + half).min(1.0))
            };
            smallest_angle_between(nearest, u0, u1, &sample.tcp.rotation)
        })
        .fold(0.0, f64::max)
}

proptest::proptest! {
    /// [`CartesianPath::angle_over`] (closed form on the quaternions' great circle) against a
    /// search along the slerp, for rotations near and far from a piece of a LIN that turns the
    /// tool by up to 3 rad or by 1e-10 to 1e-6 rad (where rounding decides the sign of terms).
    #[test]
    fn the_angle_to_a_piece_of_a_turning_move_is_the_smallest_along_it(
        start_axis in proptest::array::uniform3(-3.0..3.0f64),
        turn_axis in proptest::array::uniform3(-1.0..1.0f64),
        turn in proptest::prop_oneof![1e-10..1e-6f64, 0.0..3.0f64],
        u0 in 0.0..1.0f64,
        length in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0..1.0f64],
        along in 0.0..1.0f64,
        off_axis in proptest::array::uniform3(-1.0..1.0f64),
        off in proptest::prop_oneof![0.0..1e-6f64, 0.0..1.0f64],
    ) {
        let turn_axis = nalgebra::Vector3::from(turn_axis);
        let off_axis = nalgebra::Vector3::from(off_axis);
        proptest::prop_assume!(turn_axis.norm() > 0.1 && off_axis.norm() > 0.1);
        let line = turning_line(start_axis, turn_axis.normalize() * turn, 0.3);
        let u1 = (u0 + length).min(1.0);
        let query = line.pose(along).rotation
            * nalgebra::UnitQuaternion::from_scaled_axis(off_axis.normalize() * off);
        let closed_form = line.angle_over(u0, u1, &query);
        let searched = smallest_angle_between(&line, u0, u1, &query);
        proptest::prop_assert!(
            (closed_form - searched).abs() < 1e-9,
            "closed form {closed_form} rad, searched {searched} rad"
        );
    }

    /// [`CartesianPath::deviation_over`] against a brute force over a fine grid of the piece:
    /// the smallest angle to the orientations of the grid's poses within the tolerance of the
    /// sample, for samples beside, before and past the piece, on LINs that move or only turn.
    #[test]
    fn the_orientation_deviation_is_the_smallest_over_the_poses_within_the_tolerance(
        start_axis in proptest::array::uniform3(-3.0..3.0f64),
        turn_axis in proptest::array::uniform3(-1.0..1.0f64),
        turn in proptest::prop_oneof![1e-10..1e-6f64, 0.0..3.0f64],
        travel in proptest::prop_oneof![proptest::strategy::Just(0.0), 1e-3..0.5f64],
        u0 in 0.0..1.0f64,
        piece in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0..0.2f64],
        along in -0.2..1.2f64,
        aside in proptest::array::uniform3(-1.0..1.0f64),
        aside_m in 0.0..1e-3f64,
        off_axis in proptest::array::uniform3(-1.0..1.0f64),
        off in 0.0..0.01f64,
    ) {
        let (turn_axis, aside, off_axis) = (
            nalgebra::Vector3::from(turn_axis),
            nalgebra::Vector3::from(aside),
            nalgebra::Vector3::from(off_axis),
        );
        proptest::prop_assume!(
            turn_axis.norm() > 0.1 && aside.norm() > 0.1 && off_axis.norm() > 0.1
        );
        let line = turning_line(start_axis, turn_axis.normalize() * turn, travel);
        let u1 = (u0 + piece).min(1.0);
        let at = (u0 + along * (u1 - u0)).clamp(0.0, 1.0);
        let sample = Isometry3::from_parts(
            nalgebra::Translation3::from(line.position(at) + aside.normalize() * aside_m),
            line.pose(at).rotation
                * nalgebra::UnitQuaternion::from_scaled_axis(off_axis.normalize() * off),
        );
        let tolerance = 5e-4;
        let (distance, angle) = line.deviation_over(u0, u1, &sample, tolerance);
        const GRID: usize = 2000;
        let within: Vec<f64> = (0..=GRID)
            .map(|i| u0 + (u1 - u0) * i as f64 / GRID as f64)
            .filter(|&u| (line.position(u) - sample.translation.vector).norm() <= tolerance)
            .map(|u| line.pose(u).rotation.angle_to(&sample.rotation))
            .collect();
        if distance > tolerance {
            proptest::prop_assert!(within.is_empty(), "{} grid poses within", within.len());
        } else if !within.is_empty() {
            let brute = within.iter().copied().fold(f64::INFINITY, f64::min);
            // Between grid points the orientation turns by this much at most.
            let spacing = turn * (u1 - u0) / GRID as f64;
            proptest::prop_assert!(
                angle <= brute + 1e-9 && angle >= brute - spacing - 1e-9,
                "closed form {angle} rad, grid {brute} rad"
            );
        }
    }
}

/// A LIN from a pose (rotation vector `start_axis`) turning the tool by the rotation vector
/// `turn` while moving it `travel` metres along x.
fn turning_line(start_axis: [f64; 3], turn: nalgebra::Vector3<f64>, travel: f64) -> CartesianPath {
    let first = Isometry3::from_parts(
        nalgebra::Translation3::new(0.3, -0.1, 0.4),
        nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::from(start_axis)),
    );
    let last = Isometry3::from_parts(
        nalgebra::Translation3::new(0.3 - travel, -0.1, 0.4),
        first.rotation * nalgebra::UnitQuaternion::from_scaled_axis(turn),
    );
    CartesianPath::line(first, last).unwrap()
}

/// A 50 mm LIN whose end orientation is the start's rotation vector scaled by 1 + 1e-9 (a rounded
/// copy): its pieces turn by a few 1e-10 rad, where rounding made the great circle's sweep
/// negative and the orientation check panicked.
#[test]
fn a_lin_that_turns_by_rounding_noise_plans() {
    let (def, settings) = parse(
        "robot = \"ur5e\"\nstart = [0.3, -1.9, 1.9, -1.2, -1.4, 0.4]\n[[segments]]\n\
         type = \"lin\"\npose = [-0.20382272016162283, -0.23576872935788823, \
         0.43707009365155935, 2.1125456197488566, 1.850395104898352, 0.37612244428499786]\n",
    );
    let plan = plan(&def, &settings).unwrap();
    assert!(plan.report.max_orientation_deviation_rad < 1e-5);
    assert!(
        largest_orientation_error(&plan, &def) <= plan.report.max_orientation_deviation_rad + 1e-12
    );
}

/// A half turn of the tool goes either way round, and which way the slerp took was decided by the
/// sign of a quaternion dot product of rounding size. Within `HALF_TURN_MARGIN` of it a LIN or a
/// CIRC is refused; just outside, a LIN turns the tool the short way the poses give, in both
/// senses.
#[test]
fn a_half_turn_is_refused_and_a_near_half_turn_goes_the_way_the_poses_give() {
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [0.0, -1.9, 1.9, -FRAC_PI_2, -FRAC_PI_2, 0.0];
    let here = model.forward(&start).unwrap();
    let turned = |angle: f64, dx: f64, dy: f64| {
        Isometry3::from_parts(
            nalgebra::Translation3::from(
                here.translation.vector + nalgebra::Vector3::new(dx, dy, 0.0),
            ),
            here.rotation
                * nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), angle),
        )
    };
    let def = |kind| PathDefinition {
        model: model.clone(),
        start,
        segments: vec![
            Segment {
                kind: SegmentKind::Lin(turned(0.0, 0.02, 0.0)),
                max_linear_speed: None,
                max_angular_speed: None,
            },
            Segment {
                kind,
                max_linear_speed: None,
                max_angular_speed: None,
            },
        ],
    };
    let settings = PlanSettings::defaults_for(&model);
    let margin = urkin_planner::geometry::HALF_TURN_MARGIN;
    for angle in [PI, -PI, PI - 0.5 * margin] {
        for kind in [
            SegmentKind::Lin(turned(angle, 0.02, 0.0)),
            SegmentKind::Circ {
                via: turned(0.0, 0.05, 0.03),
                end: turned(angle, 0.08, 0.0),
            },
        ] {
            let e = plan(&def(kind), &settings).unwrap_err();
            assert!(
                matches!(e, PlanError::Definition(_))
                    && e.to_string().starts_with("segment 2: ")
                    && e.to_string().contains("half turn"),
                "{angle}: {e}"
            );
        }
    }
    // The flange turns about its own z axis, which q6 alone does here.
    for angle in [
        PI - 2.0 * margin,
        -(PI - 2.0 * margin),
        PI - 1e-3,
        -(PI - 1e-3),
    ] {
        let plan = plan(&def(SegmentKind::Lin(turned(angle, 0.02, 0.0))), &settings).unwrap();
        let last = plan.trajectory.samples.last().unwrap().q;
        assert!(
            (last[5] - start[5] - angle).abs() < 1e-9,
            "{angle}: q6 ends at {}",
            last[5]
        );
    }
}

/// A LIN that only turns the tool. The orientation was measured at the parameter where a
/// sample's position projects onto its step's chord, which is rounding noise when the TCP does
/// not move: a turn about the tool's own axis, which follows its path exactly (only q6 moves),
/// had 111 samples inserted and 5.0 mrad reported.
#[test]
fn a_move_that_only_turns_the_tool_is_measured_along_the_turn() {
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [0.3, -1.9, 1.9, -1.2, -1.4, 0.4];
    let here = model.forward(&start).unwrap();
    let mut wrist_turned = start;
    wrist_turned[5] += 0.8;
    let about_x = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), 0.5);
    let ends = [
        (model.forward(&wrist_turned).unwrap(), 1e-9),
        (
            Isometry3::from_parts(here.translation, here.rotation * about_x),
            1e-4,
        ),
    ];
    for (end, bound) in ends {
        let def = PathDefinition {
            model: model.clone(),
            start,
            segments: vec![Segment {
                kind: SegmentKind::Lin(end),
                max_linear_speed: None,
                max_angular_speed: None,
            }],
        };
        let plan = plan(&def, &PlanSettings::defaults_for(&model)).unwrap();
        assert_eq!(plan.report.refined_samples, 0);
        let reported = plan.report.max_orientation_deviation_rad;
        let turned = largest_orientation_error(&plan, &def);
        assert!(
            reported <= bound && turned <= reported + 1e-12,
            "{reported} {turned}"
        );
    }
}

/// Two LINs of an audit's UR5 path: a 13 mm move turning the tool by 1.26 rad, then a longer one
/// turning it again.
const TURNING_CORNER: &str = "robot = \"ur5\"\nstart = [-2.93682719, -1.58616542, -1.47392502, \
    0.852224747, -0.481110374, -2.68047576]\n[[segments]]\ntype = \"lin\"\npose = [-0.322648264, \
    0.113948603, 0.560753867, -0.952405751, -0.40309953, -1.03013521]\n\
    max_linear_speed = 0.232\n[[segments]]\ntype = \"lin\"\npose = [-0.411720813, \
    0.0907554963, 0.382275602, -1.44146607, -1.83647208, -0.126209389]\n\
    max_linear_speed = 0.457\n";

/// Three LINs of an audit's UR5e path with a tool, 125 Hz: next to its corners the exported TCP
/// turns 4.7 mrad from the commanded orientations.
const TURNING_CORNERS: &str = "robot = \"ur5e\"\nstart = [-0.62222323, -2.46709452, 1.41228172, \
    1.09581267, 2.71338772, 2.7170742]\n[tool]\ntranslation = [-0.033142924, 0.00146059633, \
    0.0238588026]\nquaternion = [0.954291067, -0.241573527, 0.175707292, -0.00988630069]\n\
    [sampling]\nmax_linear_step = 0.006152\nmax_angular_step = 0.01514\ncontroller_rate = 125.0\n\
    [[segments]]\ntype = \"lin\"\npose = [0.0191512767, -0.04445087, 0.591550105, -1.79314408, \
    -0.499692224, -1.63829615]\nmax_linear_speed = 1.464\nmax_angular_speed = 0.2963\n\
    [[segments]]\ntype = \"lin\"\npose = [0.135719573, -0.239909307, 0.526282711, -1.97755952, \
    -0.237267078, -2.17775501]\n[[segments]]\ntype = \"lin\"\npose = [0.169715338, -0.329942142, \
    0.54296058, 1.90778355, 1.28786893, 1.99092278]\n";

/// With a 1 mrad tolerance, the steps next to the corners of [`TURNING_CORNERS`] are halved until
/// every exported orientation is within it of the commanded ones. On the acceleration-limited
/// timing, where the spline's bowing alone exceeds the tolerance (with the jerk limit the
/// averaging adds to it, and the slowdowns that mend that are checked by the random corners).
#[test]
fn corners_stay_within_the_orientation_tolerance() {
    let (def, mut settings) = parse(TURNING_CORNERS);
    settings.max_jerk = None;
    assert_eq!(settings.orientation_tolerance, 5e-3);
    let within = |tolerance: f64| {
        let settings = PlanSettings {
            orientation_tolerance: tolerance,
            ..settings.clone()
        };
        let plan = plan(&def, &settings).unwrap();
        let turned = largest_orientation_error(&plan, &def);
        (plan, turned)
    };
    let (unbounded, before) = within(1.0);
    let (bounded, after) = within(1e-3);
    assert!(before > 4.5e-3, "{before} rad without the bound");
    assert!(after <= 1e-3, "{after} rad");
    let reported = bounded.report.max_orientation_deviation_rad;
    assert!(reported <= 1e-3 && reported >= after - 1e-12, "{reported}");
    assert!(bounded.report.refined_samples > unbounded.report.refined_samples);
    assert!(bounded.report.max_path_deviation_m <= settings.midpoint_tolerance);
    assert_limits_by_finite_differences(&bounded);
}

/// At the corner of [`TURNING_CORNER`] the tool turns about 0.1 rad per mm of travel. The
/// orientation was compared with the commanded one where the sample's position projects onto
/// the path, so an along-track offset of 0.12 mm, which the position tolerance allows, showed as
/// 0.0121 rad and had steps halved; against the commanded poses within the position tolerance
/// the samples turn at most 0.39 mrad.
#[test]
fn an_along_track_offset_is_not_an_orientation_error() {
    let (def, settings) = parse(TURNING_CORNER);
    let plan = plan(&def, &settings).unwrap();
    assert_eq!(plan.report.refined_samples, 0);
    let reported = plan.report.max_orientation_deviation_rad;
    let turned = largest_orientation_error(&plan, &def);
    assert!(
        reported < 5e-4 && turned <= reported + 1e-12,
        "{reported} {turned}"
    );
}

/// Halving the steps next to the corner of [`TURNING_CORNER`] eight times brings its orientation
/// to within about 6e-7 rad of the commanded ones; a tolerance below that is refused, naming the
/// setting.
#[test]
fn an_orientation_tolerance_that_halving_cannot_reach_is_refused() {
    let (def, settings) = parse(&format!(
        "{TURNING_CORNER}[limits]\norientation_tolerance = 1e-7\n"
    ));
    assert_eq!(settings.orientation_tolerance, 1e-7);
    let error = plan(&def, &settings).unwrap_err();
    let PlanError::OrientationDeviation {
        deviation_rad,
        tolerance_rad,
        rounds,
        segment,
        ..
    } = error
    else {
        panic!("{error}")
    };
    assert_eq!((tolerance_rad, rounds), (1e-7, 8));
    assert!(deviation_rad > 1e-7, "{deviation_rad}");
    assert!(segment == 1 || segment == 2, "{segment}");
    let message = error.to_string();
    assert!(message.contains("orientation_tolerance"), "{message}");
}

/// Two LINs meeting at 60 degrees, sampled every 20 mm.
const SIXTY_DEGREE_CORNER: &str = "robot = \"ur5e\"\nstart = [0.0, -1.9, 1.9, -1.5708, -1.5708, \
    0.0]\n[sampling]\nmax_linear_step = 0.02\n[tool]\ntranslation = [0.0, 0.0, 0.1]\n\
    [[segments]]\ntype = \"lin\"\npose = [-0.45, -0.1333, 0.3650779, 2.2214, 2.2214, 0.0]\n\
    max_linear_speed = 0.25\n[[segments]]\ntype = \"lin\"\n\
    pose = [-0.525, -0.003396189432334218, 0.3650779, 2.2214, 2.2214, 0.0]\n\
    max_linear_speed = 0.25\n";

/// At the corner of [`SIXTY_DEGREE_CORNER`] the timing's spline used to bow 1.35 mm off the
/// second line, while every path sample lay on it.
#[test]
fn a_corner_between_two_lines_stays_within_the_midpoint_tolerance() {
    let (def, settings) = parse(SIXTY_DEGREE_CORNER);
    assert_eq!(settings.midpoint_tolerance, 5e-4);
    let plan = plan(&def, &settings).unwrap();
    let largest = largest_distance_from_path(&plan, &def);
    assert!(largest <= 5e-4, "{largest} m off the path");
    assert!(plan.report.max_path_deviation_m <= 5e-4);
    assert!(
        plan.report.refined_samples > 0,
        "the corner's steps were halved"
    );
    assert_limits_by_finite_differences(&plan);
}

/// The corner of [`SIXTY_DEGREE_CORNER`] with position tolerances of a few nanometres, where
/// halving its steps eight times sometimes cannot bring the spline back (which ones depends on
/// where the continuity pass put its samples): each is either planned within the tolerance,
/// measured here, or refused naming the setting, never exported off the path, and at least one
/// is refused.
#[test]
fn a_midpoint_tolerance_that_halving_cannot_reach_is_refused() {
    let (def, settings) = parse(SIXTY_DEGREE_CORNER);
    let mut refused = 0;
    for tolerance in [2e-9, 1e-9, 7e-10] {
        let tight = PlanSettings {
            midpoint_tolerance: tolerance,
            ..settings.clone()
        };
        let error = match plan(&def, &tight) {
            Ok(planned) => {
                let largest = largest_distance_from_path(&planned, &def);
                assert!(
                    largest <= tolerance,
                    "{tolerance}: {largest} m off the path"
                );
                continue;
            }
            Err(error) => error,
        };
        let PlanError::PathDeviation {
            deviation_m,
            tolerance_m,
            rounds,
            segment,
            ..
        } = error
        else {
            panic!("{tolerance}: {error}")
        };
        assert_eq!((tolerance_m, rounds), (tolerance, 8));
        assert!(deviation_m > tolerance, "{deviation_m}");
        assert!(segment == 1 || segment == 2, "{segment}");
        let message = error.to_string();
        assert!(
            message.contains("midpoint_tolerance")
                && message.contains(&format!("{:.3e} m", tolerance)),
            "{message}"
        );
        refused += 1;
    }
    assert!(refused > 0, "every tolerance was met");
}

/// A start, and chained LIN and CIRC moves to FK of random joint offsets from it: corners at
/// random angles.
fn random_corners(rng: &mut ChaCha8Rng, model: &RobotModel) -> Option<PathDefinition> {
    let start: Joints = std::array::from_fn(|_| rng.random_range(-PI..PI));
    if Margins::of(model, &start).nearest().1 < 0.1 {
        return None;
    }
    let mut q = start;
    let mut segments = Vec::new();
    for _ in 0..rng.random_range(2..4) {
        let next: Joints = std::array::from_fn(|j| q[j] + rng.random_range(-0.3..0.3));
        let end = model.forward(&next).ok()?;
        let kind = if rng.random_bool(0.3) {
            let mid: Joints =
                std::array::from_fn(|j| 0.5 * (q[j] + next[j]) + rng.random_range(-0.05..0.05));
            SegmentKind::Circ {
                via: model.forward(&mid).ok()?,
                end,
            }
        } else {
            SegmentKind::Lin(end)
        };
        segments.push(Segment {
            kind,
            max_linear_speed: Some(rng.random_range(0.05..0.5)),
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
fn every_exported_sample_of_random_corner_paths_lies_within_the_tolerance_of_the_path() {
    let model = RobotModel::preset("ur5e").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(60);
    // Its own stream, so that the paths and position tolerances stay those of the position test.
    let mut orientation_rng = ChaCha8Rng::seed_from_u64(61);
    let (mut planned, mut halved, mut attempts) = (0, 0, 0);
    while planned < 24 && attempts < 300 {
        attempts += 1;
        let Some(def) = random_corners(&mut rng, &model) else {
            continue;
        };
        let settings = PlanSettings {
            max_linear_step: [0.005, 0.01, 0.02][rng.random_range(0..3)],
            midpoint_tolerance: [5e-4, 1e-4][rng.random_range(0..2)],
            orientation_tolerance: [5e-3, 1e-3][orientation_rng.random_range(0..2)],
            ..PlanSettings::defaults_for(&model)
        };
        let plan = match plan(&def, &settings) {
            Ok(plan) => plan,
            Err(e @ (PlanError::PathDeviation { .. } | PlanError::OrientationDeviation { .. })) => {
                panic!("attempt {attempts}: halving did not reach the tolerances: {e}")
            }
            // No solution or a jump: not a path this test is about.
            Err(_) => continue,
        };
        planned += 1;
        halved += usize::from(plan.report.refined_samples > 0);
        let largest = largest_distance_from_path(&plan, &def);
        let tolerance = settings.midpoint_tolerance;
        assert!(
            largest <= tolerance,
            "attempt {attempts}: {largest} m off the path (tolerance {tolerance} m)"
        );
        // The report measures each sample against its own piece of the path, the nearest
        // segment here: never less.
        let reported = plan.report.max_path_deviation_m;
        assert!(
            reported <= tolerance && reported >= largest - 1e-12,
            "{reported} {largest}"
        );
        let turned = largest_orientation_error(&plan, &def);
        let reported = plan.report.max_orientation_deviation_rad;
        assert!(
            turned <= settings.orientation_tolerance && reported <= settings.orientation_tolerance,
            "attempt {attempts}: turned {turned} rad from the path's orientation, {reported} \
             reported (tolerance {} rad)",
            settings.orientation_tolerance
        );
    }
    assert!(planned >= 24, "only {planned} of {attempts} planned");
    assert!(halved > 0, "no plan needed finer steps");
}

/// Two LINs past a near miss of the wrist singular set on a UR3e, planned with `--allow-jumps`:
/// every strategy needs one jump. `optimal` counted a step that is both a crossing and a jump as
/// two defects, so it took a path of one winding jump and 17.08 rad of travel over Algorithm 1's
/// 10.27 rad with its one crossing jump.
#[test]
fn optimal_counts_a_crossing_jump_once() {
    let (def, settings) = parse(
        "robot = \"ur3e\"\nstart = [2.88169994, -1.97566899, -1.5976205, 2.49100053, \
         -0.135019826, 1.50765694]\n[[segments]]\ntype = \"lin\"\npose = [-0.115106643, \
         0.274110456, 0.307550895, -1.28019531, -1.10418338, -1.78237975]\n\
         max_linear_speed = 0.258\n[[segments]]\ntype = \"lin\"\npose = [-0.115914703, \
         0.276982754, 0.276566347, -1.25046566, -1.62723127, -1.72088285]\n\
         max_linear_speed = 0.148\n",
    );
    let settings = PlanSettings {
        allow_jumps: true,
        ..settings
    };
    let alg1 = plan_with(&def, &settings, Strategy::Alg1).unwrap().report;
    let optimal = plan_with(&def, &settings, Strategy::Optimal)
        .unwrap()
        .report;
    assert_eq!((alg1.jumps.len(), optimal.jumps.len()), (1, 1));
    assert!(
        optimal.selection_travel_rad <= alg1.selection_travel_rad + 1e-9,
        "optimal {} rad, alg1 {} rad",
        optimal.selection_travel_rad,
        alg1.selection_travel_rad
    );
}

/// LIN moves of micrometres (joints 1e-4 rad apart at most): the orientation interpolated
/// between two nearly equal orientations came back about 1e-9 off unit length, and the solvers
/// refused the pose ("quaternion has norm 0.9999999989"), for 17 of 60 such moves in an audit.
#[test]
fn moves_of_micrometres_plan() {
    let model = RobotModel::preset("ur5e").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut planned = 0;
    while planned < 40 {
        let start: Joints = std::array::from_fn(|_| rng.random_range(-PI..PI));
        if Margins::of(&model, &start).nearest().1 < 0.1 {
            continue;
        }
        let end_q: Joints = std::array::from_fn(|j| start[j] + rng.random_range(-1e-4..1e-4));
        let def = PathDefinition {
            model: model.clone(),
            start,
            segments: vec![Segment {
                kind: SegmentKind::Lin(model.forward(&end_q).unwrap()),
                max_linear_speed: None,
                max_angular_speed: None,
            }],
        };
        let settings = PlanSettings::defaults_for(&model);
        for strategy in [Strategy::Alg1, Strategy::Alg2, Strategy::Optimal] {
            let plan = plan_with(&def, &settings, strategy)
                .unwrap_or_else(|e| panic!("{strategy:?} from {start:?}: {e}"));
            assert!(plan.report.jumps.is_empty());
        }
        planned += 1;
    }
}

/// A joint move through q5 = 0 changes the wrist branch between two path samples; each exported
/// sample's slot is its own joints' branch (it used to be the slot of the path sample before it,
/// wrong for up to one path step of ticks).
#[test]
fn the_slot_of_every_sample_of_a_joint_move_is_the_branch_of_its_joints() {
    let model = RobotModel::preset("ur5e").unwrap();
    let start = [0.3, -1.6, 1.4, -1.2, 0.31, 0.2];
    let def = PathDefinition {
        model: model.clone(),
        start,
        segments: vec![Segment {
            kind: SegmentKind::Ptp(urkin_planner::PtpTarget::Joints([
                0.5, -1.5, 1.3, -1.0, -0.29, 0.4,
            ])),
            max_linear_speed: None,
            max_angular_speed: None,
        }],
    };
    let plan = plan(&def, &PlanSettings::defaults_for(&model)).unwrap();
    let slots: Vec<usize> = plan.trajectory.samples.iter().map(|s| s.slot).collect();
    for s in &plan.trajectory.samples {
        let own = model.branch_of(&s.q).slot();
        assert_eq!(s.slot, own, "t = {}", s.t);
    }
    assert_ne!(
        slots.first(),
        slots.last(),
        "the move changes the wrist branch"
    );
}

/// An audit's UR20 path (250 Hz): a CIRC, a LIN, a LIN capped at [`SLOW_LIN_CAP`] m/s and an
/// uncapped PTP.
const SLOW_LIN_INTO_PTP: &str = "robot = \"ur20\"\nstart = [0.266399792, -2.02938757, -2.0428464, \
    0.308360383, 1.41099951, 2.47049841]\n[sampling]\ncontroller_rate = 250.0\n[[segments]]\n\
    type = \"circ\"\nvia = { position = [1.4530822, 0.0339563513, 0.997158451], \
    quaternion = [0.684005154, 0.249110193, 0.62944197, 0.271815871] }\n\
    pose = [1.41472698, -0.0702365327, 1.28266018, 0.44171039, 0.950913034, 0.67699643]\n\
    [[segments]]\ntype = \"lin\"\npose = [0.967251713, 1.05028755, 1.14026384, \
    0.977113552, 0.977256348, 1.26619595]\nmax_linear_speed = 1.071\n[[segments]]\n\
    type = \"lin\"\npose = [0.363941374, 0.227446033, 1.6956078, 1.25940276, \
    -0.84641937, 2.44490568]\nmax_linear_speed = 0.06426\nmax_angular_speed = 1.99\n\
    [[segments]]\ntype = \"ptp\"\njoints = [0.826544545, -0.671574855, 0.517024708, \
    2.26295118, 0.473117111, 1.18833814]\n";

/// The linear cap of the third segment of [`SLOW_LIN_INTO_PTP`] (m/s).
const SLOW_LIN_CAP: f64 = 0.06426;

/// The TCP speed of every tick step of `plan` that starts on the third segment of
/// [`SLOW_LIN_INTO_PTP`] (m/s), with the time it starts.
fn slow_lin_tick_speeds(plan: &Plan, def: &PathDefinition) -> Vec<(f64, f64)> {
    let line = cartesian_geometries(plan, def)[2];
    let CartesianPath::Line { start, end } = line else {
        unreachable!("segment 3 is a LIN")
    };
    let (a, b) = (start.translation.vector, end.translation.vector);
    let on_lin = |p: &nalgebra::Vector3<f64>| {
        let f = (p - a).dot(&(b - a)) / (b - a).norm_squared();
        (0.0..1.0).contains(&f) && distance_to(&line, p) <= 5e-4
    };
    plan.trajectory
        .samples
        .windows(2)
        .filter(|s| on_lin(&s[0].tcp.translation.vector))
        .map(|s| {
            let step = s[1].tcp.translation.vector - s[0].tcp.translation.vector;
            (step.norm() / (s[1].t - s[0].t), s[0].t)
        })
        .collect()
}

/// The tick step that leaves the slow LIN for the PTP was not held to the LIN's cap and ran at
/// 1.022 times it.
#[test]
fn the_cap_of_a_lin_holds_up_to_its_end_before_a_ptp() {
    let (def, settings) = parse(SLOW_LIN_INTO_PTP);
    let plan = plan(&def, &settings).unwrap();
    let speeds = slow_lin_tick_speeds(&plan, &def);
    for &(v, t) in &speeds {
        assert!(v <= SLOW_LIN_CAP * (1.0 + 1e-9), "{v} m/s at t = {t}");
    }
    assert!(speeds.len() > 1000, "{}", speeds.len());
}

/// Only the path steps where the output ran faster than a cap have their caps tightened. With one
/// scale for the whole path, the one fast tick at the slow LIN's end (the test above) slowed the
/// whole LIN to at most 0.88 of its cap, and the plan took 42.3 s instead of 22.3 s.
/// On the acceleration-limited timing; with the jerk limit the fast tick is mended by capping
/// the PTP steps the averaging window reaches instead (the test above holds the cap).
#[test]
fn caps_are_tightened_only_on_the_steps_that_ran_too_fast() {
    let (def, mut settings) = parse(SLOW_LIN_INTO_PTP);
    settings.max_jerk = None;
    let plan = plan(&def, &settings).unwrap();
    assert_eq!(plan.cap_scales.len(), plan.path.len() - 1);
    assert!(plan.report.cap_scale < 0.9, "{}", plan.report.cap_scale);
    assert_eq!(
        plan.report.cap_scale,
        plan.cap_scales.iter().copied().fold(1.0, f64::min)
    );
    let lin_steps: Vec<f64> = plan.path[1..]
        .iter()
        .zip(&plan.cap_scales)
        .filter(|(p, _)| p.segment == 2)
        .map(|(_, &scale)| scale)
        .collect();
    let tightened = lin_steps.iter().filter(|&&scale| scale < 1.0).count();
    assert!(
        tightened >= 1 && tightened * 10 < lin_steps.len(),
        "{tightened} of the LIN's {} steps tightened",
        lin_steps.len()
    );
    let fastest = slow_lin_tick_speeds(&plan, &def)
        .iter()
        .map(|&(v, _)| v)
        .fold(0.0, f64::max);
    assert!(fastest > 0.97 * SLOW_LIN_CAP, "{fastest} m/s");
    assert!(
        plan.report.duration_s < 30.0,
        "{} s",
        plan.report.duration_s
    );
}
