//! Algorithm 2 (docs/kinematics.md, section 7): a finite state machine that computes one solution.
//!
//! Each state computes one or two angles and keeps the candidate nearer the previous value of that
//! joint (`+` on a tie). A failed check switches the deepest choice not yet switched and goes back;
//! choices below a switched one start afresh. The machine therefore tries at most all eight
//! branches, in an order led by the previous configuration, and finds a solution exactly when one
//! of the eight slots is valid.

use nalgebra::Isometry3;

use crate::error::Result;
use crate::fastmath::atan2;
use crate::fk::{FlangeFrame, Joints};
use crate::ik::Branch;
use crate::ik::steps::{
    Consts, ElbowTerms, Sign, Target, WristAngles, WristTerms, canonical, elbow_terms, q2_args,
    q234_direction, shoulder_terms, signed, slot_angles, wrist_angles, wrist_terms,
};
use crate::model::RobotModel;
use crate::select::{Selected, Selection, SelectionWork, WeightedDistance, validate_previous};
use crate::settings::SolverSettings;

/// The states of the machine, named by the joints they compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum FsmState {
    /// Both q1, keep the nearer.
    State1,
    /// Both q5, keep the nearer; wrist check.
    State5,
    /// q6 and q234 for the chosen q5.
    State6,
    /// Both q3, keep the nearer; reach and elbow check.
    State3,
    /// q2 and q4; shoulder and joint-limit check.
    State24,
}

impl FsmState {
    /// The paper's state number: 1, 5, 6, 3 or 24.
    pub fn number(self) -> u8 {
        match self {
            FsmState::State1 => 1,
            FsmState::State5 => 5,
            FsmState::State6 => 6,
            FsmState::State3 => 3,
            FsmState::State24 => 24,
        }
    }
}

/// One branch choice: which sign is taken and whether it has already been switched.
#[derive(Debug, Clone, Copy)]
struct Choice {
    sign: Sign,
    switched: bool,
}

impl Choice {
    fn fresh(sign: Sign) -> Choice {
        Choice {
            sign,
            switched: false,
        }
    }

    /// Switches to the other branch, unless that was done already.
    fn switch(&mut self) -> bool {
        if self.switched {
            return false;
        }
        self.sign = self.sign.flipped();
        self.switched = true;
        true
    }
}

enum Step {
    Go(FsmState),
    End(Option<Selected>),
}

struct Machine<'a> {
    model: &'a RobotModel,
    consts: Consts,
    target: Target<f64>,
    settings: &'a SolverSettings,
    previous: &'a Joints,
    q1_roots: [f64; 2],
    /// `(s1, c1)` of each q1 root.
    q1_directions: [(f64, f64); 2],
    q1: Option<Choice>,
    wrist: Option<WristTerms<f64>>,
    q5_plus: f64,
    q5: Choice,
    wrist_angles: Option<WristAngles<f64>>,
    q6_plus: f64,
    q234_plus: f64,
    elbow: Option<ElbowTerms<f64>>,
    q3_plus: f64,
    q3: Choice,
    trace: Vec<FsmState>,
    angles_computed: usize,
}

impl Machine<'_> {
    /// The candidate nearer the previous value of `joint`, as the angle policy measures it.
    fn nearer(&self, joint: usize, candidates: [f64; 2]) -> Sign {
        let distance = |angle: f64| {
            self.settings
                .angles
                .place(
                    joint,
                    self.model.controller_angle(joint, angle),
                    self.previous[joint],
                    self.model.limits(),
                )
                .map_or(f64::INFINITY, |v| (v - self.previous[joint]).abs())
        };
        if distance(candidates[0]) <= distance(candidates[1]) {
            Sign::Plus
        } else {
            Sign::Minus
        }
    }

    /// Backtracking after a failed check: switch the deepest choice that may still be switched.
    fn backtrack(&mut self, include_q3: bool) -> Step {
        if include_q3 && self.q3.switch() {
            return Step::Go(FsmState::State24);
        }
        if self.q5.switch() {
            return Step::Go(FsmState::State6);
        }
        self.switch_q1()
    }

    fn switch_q1(&mut self) -> Step {
        if self.q1.as_mut().is_some_and(Choice::switch) {
            Step::Go(FsmState::State1)
        } else {
            Step::End(None)
        }
    }

    #[inline(always)]
    fn state1(&mut self) -> Step {
        let shoulder = shoulder_terms(&self.consts, &self.target);
        if !shoulder.reachable {
            return Step::End(None);
        }
        self.q1_directions = Sign::BOTH.map(|sign| shoulder.root(sign.factor()));
        // Written out rather than through `map`, whose closure would not be inlined into the
        // FMA-enabled caller.
        let [(s_plus, c_plus), (s_minus, c_minus)] = self.q1_directions;
        let roots = [atan2(s_plus, c_plus), atan2(s_minus, c_minus)];
        self.angles_computed += 2;
        self.q1_roots = roots;
        if self.q1.is_none() {
            self.q1 = Some(Choice::fresh(self.nearer(0, roots)));
        }
        Step::Go(FsmState::State5)
    }

    fn q1_sign(&self) -> Sign {
        self.q1.expect("State 1 runs before any other state").sign
    }

    #[inline(always)]
    fn state5(&mut self) -> Step {
        let (s1, c1) = self.q1_directions[self.q1_sign().index()];
        let wrist = wrist_terms(&self.consts, &self.target, s1, c1);
        self.angles_computed += 2;
        self.wrist = Some(wrist);
        if wrist.singular {
            // Both q5 candidates differ only in sign: switching q5 cannot help.
            return self.switch_q1();
        }
        let (y, x) = wrist.q5_args();
        self.q5_plus = atan2(y, x);
        let candidates = Sign::BOTH.map(|sign| signed(self.q5_plus, sign.factor()));
        self.q5 = Choice::fresh(self.nearer(4, candidates));
        self.wrist_angles = None;
        Step::Go(FsmState::State6)
    }

    fn wrist(&self) -> WristTerms<f64> {
        self.wrist.expect("State 5 runs before States 6, 3 and 24")
    }

    #[inline(always)]
    fn state6(&mut self) -> Step {
        // The q5 `-` branch turns the `+` branch's q6 and q234 by pi, so only the `+` angles
        // are computed; their atan2 arguments are cached per q1.
        let wrist = self.wrist();
        let angles = *self
            .wrist_angles
            .get_or_insert_with(|| wrist_angles(&self.target, &wrist));
        let (y6, x6) = angles.q6_args;
        let (y234, x234) = angles.q234_args;
        self.angles_computed += 2;
        self.q6_plus = atan2(y6, x6);
        self.q234_plus = atan2(y234, x234);
        Step::Go(FsmState::State3)
    }

    #[inline(always)]
    fn state3(&mut self) -> Step {
        let angles = self.wrist_angles.expect("State 6 runs before State 3");
        let wrist = self.wrist();
        let sign5 = self.q5.sign.factor();
        let elbow = elbow_terms(
            &self.consts,
            &self.target,
            (wrist.s1, wrist.c1, wrist.s5_abs),
            sign5,
            q234_direction(angles.q234_direction, sign5),
        );
        self.elbow = Some(elbow);
        if elbow.out_of_reach {
            return self.backtrack(false);
        }
        self.angles_computed += 2;
        if elbow.singular {
            // Both q3 candidates differ only in sign: switching q3 cannot help.
            return self.backtrack(false);
        }
        let (y, x) = elbow.q3_args();
        self.q3_plus = atan2(y, x);
        let candidates = Sign::BOTH.map(|sign| signed(self.q3_plus, sign.factor()));
        self.q3 = Choice::fresh(self.nearer(2, candidates));
        Step::Go(FsmState::State24)
    }

    #[inline(always)]
    fn state24(&mut self) -> Step {
        let elbow = self.elbow.expect("State 3 runs before State 24");
        let (y, x) = q2_args(&self.consts, elbow.planar(), self.q3.sign.factor());
        let q2 = atan2(y, x);
        let shoulder_term = elbow.shoulder_term;
        self.angles_computed += 2;
        let q1 = self.q1_roots[self.q1_sign().index()];
        let raw = slot_angles(
            [
                q1,
                self.q5_plus,
                self.q6_plus,
                self.q234_plus,
                self.q3_plus,
                q2,
            ],
            self.q5.sign.factor(),
            self.q3.sign.factor(),
        );
        let policy = &self.settings.angles;
        let mut q = raw.map(|a| canonical(&self.consts, a));
        if self.model.mapped_joints().is_some() {
            for (j, v) in q.iter_mut().enumerate() {
                *v = self.model.controller_angle(j, *v);
            }
        }
        let placed = policy.place_all(&q, self.previous, self.model.limits());
        match placed {
            Some(joints) if shoulder_term.abs() > self.settings.thresholds.shoulder_m => {
                let branch = Branch {
                    shoulder: self.q1.expect("State 1 ran").sign,
                    wrist: self.q5.sign,
                    elbow: self.q3.sign,
                };
                Step::End(Some(Selected {
                    slot: branch.slot(),
                    joints,
                }))
            }
            _ => self.backtrack(true),
        }
    }
}

/// A calibrated model's pick: the machine's answer (for the corrected target) polished by
/// Newton's method on the chain, placed again against `previous`, in the slot of its branch on
/// the chain's factors; `None` when Newton's method does not converge or the result has no
/// admissible angle within the limits.
fn refine_pick(
    model: &RobotModel,
    chain: &crate::JointChain,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
    pick: Selected,
) -> Option<Selected> {
    let root = crate::calibrated::refine::newton(chain, target, pick.joints)?;
    let joints = settings
        .angles
        .place_all(&root.q, previous, model.limits())?;
    Some(Selected {
        slot: root.slot(),
        joints,
    })
}

/// Runs Algorithm 2 on a flange pose in the robot base frame.
///
/// On a calibrated model the machine runs on the nearby UR-type table, for a target corrected
/// by the chain's error, and its pick is refined on the calibrated chain
/// (docs/calibrated-arms.md); the trace and the counts are the last machine run's.
pub fn algorithm2(
    model: &RobotModel,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
) -> Selection {
    #[cfg(target_arch = "x86_64")]
    if crate::fastmath::has_avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA, checked just above.
        return unsafe { algorithm2_fma(model, target, previous, settings) };
    }
    run(model, target, previous, settings)
}

/// The FSM compiled with hardware fused multiply-adds for urkin's atan2 (the same values as
/// libm's exactly rounded `fma` gives without them).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn algorithm2_fma(
    model: &RobotModel,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
) -> Selection {
    run(model, target, previous, settings)
}

#[inline(always)]
fn run_machine(
    model: &RobotModel,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
) -> Selection {
    let mut machine = Machine {
        model,
        consts: Consts::new(model, settings),
        target: Target::of(target),
        settings,
        previous,
        q1_roots: [0.0; 2],
        q1_directions: [(0.0, 1.0); 2],
        q1: None,
        wrist: None,
        q5_plus: 0.0,
        q5: Choice::fresh(Sign::Plus),
        wrist_angles: None,
        q6_plus: 0.0,
        q234_plus: 0.0,
        elbow: None,
        q3_plus: 0.0,
        q3: Choice::fresh(Sign::Plus),
        trace: Vec::with_capacity(8),
        angles_computed: 0,
    };
    let mut state = FsmState::State1;
    let selected = loop {
        machine.trace.push(state);
        let step = match state {
            FsmState::State1 => machine.state1(),
            FsmState::State5 => machine.state5(),
            FsmState::State6 => machine.state6(),
            FsmState::State3 => machine.state3(),
            FsmState::State24 => machine.state24(),
        };
        match step {
            Step::Go(next) => state = next,
            Step::End(selected) => break selected,
        }
    };
    Selection {
        selected,
        work: SelectionWork::StateMachine {
            trace: machine.trace,
            angles_computed: machine.angles_computed,
        },
    }
}

#[inline(always)]
fn run(
    model: &RobotModel,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
) -> Selection {
    match model.calibration() {
        None => run_machine(model, target, previous, settings),
        Some(calibration) => run_calibrated(model, calibration.chain(), target, previous, settings),
    }
}

/// Seed-target corrections of a calibrated model's machine run (see [`run_calibrated`]).
const CALIBRATED_ROUNDS: usize = 4;

/// Algorithm 2 on a calibrated model: the machine runs on the nearby UR-type table for a seed
/// target corrected by the chain's error at its last pick (as the IK's seeds are,
/// docs/calibrated-arms.md), so that its choices are those the calibrated arm's solutions call
/// for; Newton's method on the chain then polishes the pick. The trace and the counts are the
/// last run's.
#[inline(always)]
fn run_calibrated(
    model: &RobotModel,
    chain: &crate::JointChain,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
) -> Selection {
    let target_pose = target.to_isometry();
    let mut outcome = run_machine(model, target, previous, settings);
    if outcome.selected.is_none() {
        // The nearby table cannot reach the target itself (the calibrated arm may): start the
        // corrections from Algorithm 1's pick among the calibrated solutions.
        let mut solutions = crate::ik::IkSolutions::unreachable();
        crate::ik::solve_flange_into(model, target, settings, &mut solutions);
        outcome.selected = super::least_motion(
            model,
            &solutions,
            previous,
            settings,
            &WeightedDistance::UNIT,
        );
    }
    for _ in 0..CALIBRATED_ROUNDS {
        let Some(pick) = outcome.selected else { break };
        let exact = chain.flange(&pick.joints);
        let (dp, dr) = crate::pose::pose_distance(&exact.to_isometry(), &target_pose);
        if dp.max(dr) <= 1e-7 {
            break;
        }
        let nominal = crate::fk::flange_closed_form(model.dh(), &model.dh_angles(&pick.joints));
        let corrected = target_pose * exact.to_isometry().inverse() * nominal.to_isometry();
        outcome = run_machine(
            model,
            &FlangeFrame::from_isometry(&corrected),
            previous,
            settings,
        );
    }
    outcome.selected = outcome
        .selected
        .and_then(|pick| refine_pick(model, chain, target, previous, settings, pick));
    outcome
}

impl RobotModel {
    /// Runs Algorithm 2 on a TCP pose in the world frame.
    ///
    /// ```
    /// use urkin_kinematics::{RobotModel, SolverSettings};
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    /// let pose = robot.forward(&q).unwrap();
    /// let outcome = robot.select_algorithm2(&pose, &q, &SolverSettings::DEFAULT).unwrap();
    /// let found = outcome.selected.as_ref().unwrap().joints;
    /// assert!(found.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9));
    /// // Starting from the answer, the machine goes straight through: 1, 5, 6, 3, 24.
    /// assert_eq!(outcome.trace().iter().map(|s| s.number()).collect::<Vec<_>>(), [1, 5, 6, 3, 24]);
    /// ```
    pub fn select_algorithm2(
        &self,
        tcp_in_world: &Isometry3<f64>,
        previous: &Joints,
        settings: &SolverSettings,
    ) -> Result<Selection> {
        settings.validate()?;
        validate_previous(previous)?;
        let target = self.flange_target(tcp_in_world)?;
        Ok(algorithm2(self, &target, previous, settings))
    }
}
