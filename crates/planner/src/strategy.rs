//! Choosing one IK solution per path sample: greedy Algorithm 1, greedy Algorithm 2, or the
//! least-travel sequence over the layered candidate graph.

use nalgebra::Isometry3;
use urkin_kinematics::windings;
use urkin_kinematics::{
    IkSolutions, Joints, KinematicsError, RobotModel, SLOT_COUNT, Selected, SolverSettings,
    WeightedDistance, algorithm2,
};

use crate::path::Strategy;
use crate::singular::FactorSigns;

/// One chosen configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Joint angles (continuous windings).
    pub q: Joints,
    /// IK slot (branch).
    pub slot: usize,
}

impl From<Selected> for Choice {
    fn from(selected: Selected) -> Choice {
        Choice {
            q: selected.joints,
            slot: selected.slot,
        }
    }
}

/// Weighted joint travel `sum_j w_j |b_j - a_j|` of one step.
pub fn travel(weights: &Joints, a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| weights[j] * (b[j] - a[j]).abs()).sum()
}

/// Whether a step exceeds the per-joint limit on some joint.
pub fn is_jump(limit: &Joints, a: &Joints, b: &Joints) -> bool {
    (0..6).any(|j| (b[j] - a[j]).abs() > limit[j])
}

/// What every IK choice is made with: the robot, the solver's thresholds and angle policy, and
/// the joint weights of the travel Algorithm 1 and the optimal search minimise.
#[derive(Debug, Clone, Copy)]
pub struct Solver<'a> {
    /// The robot (with the path's tool).
    pub model: &'a RobotModel,
    /// Validity thresholds and angle policy of every IK solve.
    pub settings: SolverSettings,
    /// Joint weights of the travel.
    pub weights: Joints,
}

impl<'a> Solver<'a> {
    /// A solver for `model` with `settings` and travel `weights`.
    pub fn new(model: &'a RobotModel, settings: SolverSettings, weights: Joints) -> Solver<'a> {
        Solver {
            model,
            settings,
            weights,
        }
    }

    /// Every IK solution of `pose`.
    pub fn inverse(&self, pose: &Isometry3<f64>) -> Result<IkSolutions, KinematicsError> {
        self.model.inverse(pose, &self.settings)
    }

    /// The greedy choice for one pose from the previous configuration (`None`: no valid
    /// solution). Algorithm 2 computes its one solution without solving for the other seven.
    pub fn greedy(
        &self,
        strategy: Strategy,
        pose: &Isometry3<f64>,
        previous: &Joints,
    ) -> Result<Option<Choice>, KinematicsError> {
        Ok(match strategy {
            Strategy::Alg2 => {
                let target = self.model.flange_target(pose)?;
                algorithm2(self.model, &target, previous, &self.settings)
                    .selected
                    .map(Choice::from)
            }
            Strategy::Alg1 | Strategy::Optimal => self.least_motion(&self.inverse(pose)?, previous),
        })
    }

    /// Algorithm 1's choice among `solutions` of one pose, from `previous` (`None`: no valid
    /// solution).
    pub fn least_motion(&self, solutions: &IkSolutions, previous: &Joints) -> Option<Choice> {
        let distance = WeightedDistance {
            weights: self.weights,
        };
        urkin_kinematics::least_motion(self.model, solutions, previous, &self.settings, &distance)
            .map(Choice::from)
    }

    /// The solution in `slot` for `pose`, at the windings nearest `previous` (`None`: the slot
    /// has no valid solution there, or none within the joint limits): one step of following a
    /// branch.
    pub fn in_slot(
        &self,
        pose: &Isometry3<f64>,
        previous: &Joints,
        slot: usize,
    ) -> Result<Option<Choice>, KinematicsError> {
        let solutions = self.inverse(pose)?;
        Ok(self.slot_solution(&solutions, previous, slot))
    }

    /// [`Solver::in_slot`] among `solutions` already solved for the pose.
    pub fn slot_solution(
        &self,
        solutions: &IkSolutions,
        previous: &Joints,
        slot: usize,
    ) -> Option<Choice> {
        solutions
            .valid()
            .find(|(s, _)| *s == slot)
            .and_then(|(_, q)| {
                self.settings
                    .angles
                    .place_all(&q, previous, self.model.limits())
            })
            .map(|q| Choice { q, slot })
    }
}

/// The candidates of one valid slot: each joint's admissible windings.
struct SlotCandidates {
    windings: [Vec<f64>; 6],
    /// The singular factors of the slot's solution; windings do not change their signs.
    signs: FactorSigns,
    /// Index of this slot's first node in the layer.
    first: usize,
}

impl SlotCandidates {
    fn count(&self) -> usize {
        self.windings.iter().map(Vec::len).product()
    }

    /// The indices of this slot's nodes in the layer.
    fn range(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.count()
    }

    /// Node index (within the layer) of a winding choice per joint.
    fn node(&self, choice: &[usize; 6]) -> usize {
        let index = self
            .windings
            .iter()
            .zip(choice)
            .fold(0, |index, (w, c)| index * w.len() + c);
        self.first + index
    }

    fn joints(&self, mut local: usize) -> Joints {
        let mut q = [0.0; 6];
        for j in (0..6).rev() {
            let n = self.windings[j].len();
            q[j] = self.windings[j][local % n];
            local /= n;
        }
        q
    }

    /// The winding per joint nearest to `q`.
    fn nearest(&self, q: &Joints) -> [usize; 6] {
        std::array::from_fn(|j| {
            let w = &self.windings[j];
            let mut best = 0;
            for (i, v) in w.iter().enumerate() {
                if (v - q[j]).abs() < (w[best] - q[j]).abs() {
                    best = i;
                }
            }
            best
        })
    }
}

struct Layer {
    slots: Vec<SlotCandidates>,
    nodes: Vec<Choice>,
}

impl Layer {
    fn new(model: &RobotModel, solutions: &IkSolutions) -> Layer {
        let limits = model.limits();
        let mut slots = Vec::new();
        let mut nodes = Vec::new();
        for (slot, q) in solutions.valid() {
            let windings: [Vec<f64>; 6] =
                std::array::from_fn(|j| windings(q[j], limits.lower[j], limits.upper[j]).collect());
            if windings.iter().any(Vec::is_empty) {
                continue;
            }
            let candidates = SlotCandidates {
                windings,
                signs: FactorSigns::of(model, &q),
                first: nodes.len(),
            };
            for local in 0..candidates.count() {
                nodes.push(Choice {
                    q: candidates.joints(local),
                    slot,
                });
            }
            slots.push(candidates);
        }
        Layer { slots, nodes }
    }

    /// The index of the node with the lowest cost among `range`.
    fn best_of(costs: &[Cost], range: std::ops::Range<usize>) -> usize {
        range
            .reduce(|a, b| {
                if costs[b].better_than(&costs[a]) {
                    b
                } else {
                    a
                }
            })
            .expect("a slot or layer has at least one node")
    }
}

/// Lexicographic cost: first the number of defects (steps that stay jumps after subdivision,
/// steps across which a singular factor changes sign), then the travel.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost {
    defects: usize,
    travel: f64,
}

impl Cost {
    fn better_than(&self, other: &Cost) -> bool {
        self.defects < other.defects
            || (self.defects == other.defects && self.travel < other.travel)
    }
}

/// One step's candidate source in the previous layer (or the start).
struct Source<'a> {
    choice: &'a Choice,
    signs: &'a FactorSigns,
    cost: Cost,
    /// Whether this is the winding of its slot nearest to the node: the one source of its slot
    /// that can be a continuous motion to the node (see [`optimal`]).
    nearest: bool,
}

/// The least-travel sequence through `poses` from `start`: a shortest path over the layered graph
/// of every valid slot and every winding inside the joint limits, minimising first the number of
/// defects and then the total weighted travel. A defect is a step across which a singular factor
/// changes sign (a singular crossing, refused by the planner whatever the joints do), or a step
/// beyond `jump_limits[k]` on some joint that `resolves(k, from, to)` does not turn into a
/// continuous motion; a step that is both is one defect, as it is one jump in the plan report.
/// `resolves` is asked only about steps within one slot, at most once per layer and slot: near a
/// singularity the joints of a branch legitimately move fast, and a coarse sampling must not make
/// the search prefer a crossing (a branch change through the singular set, small in joint travel)
/// to staying on the branch.
///
/// The jump limit must be below pi, so that at most one winding of each joint lies within it of a
/// given angle: the defect-free predecessors of a node are then at most one per slot (the nearest
/// winding), and a layer costs O(K x slots) instead of O(K^2). A predecessor with a defect costs at
/// least its slot's best node plus one (a crossing depends on the slots alone, as windings do not
/// change the factors' signs), so the nearest winding and the best node of every previous slot
/// are all that need to be considered: the defect count is minimal, and the travel exact whenever
/// a defect-free path exists. Returns the index of the first pose with no valid solution as the
/// error.
pub fn optimal(
    solver: &Solver,
    poses: &[Isometry3<f64>],
    start: &Choice,
    jump_limits: &[Joints],
    resolves: &mut dyn FnMut(usize, &Choice, &Choice) -> bool,
) -> Result<Vec<Choice>, usize> {
    if poses.is_empty() {
        return Ok(Vec::new());
    }
    let mut layers: Vec<Layer> = Vec::with_capacity(poses.len());
    for (i, pose) in poses.iter().enumerate() {
        let solutions = solver.inverse(pose).map_err(|_| i)?;
        let layer = Layer::new(solver.model, &solutions);
        if layer.nodes.is_empty() {
            return Err(i);
        }
        layers.push(layer);
    }
    let start_signs = FactorSigns::of(solver.model, &start.q);
    let mut search = Search {
        weights: &solver.weights,
        jump_limits,
        resolves,
        k: 0,
        resolved: [None; SLOT_COUNT],
    };
    // cost and predecessor of every node; the start is layer "-1" with one node.
    let mut costs: Vec<Vec<Cost>> = Vec::with_capacity(layers.len());
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(layers.len());
    for (k, layer) in layers.iter().enumerate() {
        search.k = k;
        search.resolved = [None; SLOT_COUNT];
        let (layer_costs, layer_back) = match k {
            0 => search.first_layer(layer, start, &start_signs),
            _ => search.next_layer(layer, &layers[k - 1], &costs[k - 1]),
        };
        costs.push(layer_costs);
        back.push(layer_back);
    }
    Ok(backtrack(&layers, &costs, &back))
}

/// The cheapest path through the layers, from the predecessors `back` of every node.
fn backtrack(layers: &[Layer], costs: &[Vec<Cost>], back: &[Vec<usize>]) -> Vec<Choice> {
    let last = costs.len() - 1;
    let mut index = Layer::best_of(&costs[last], 0..costs[last].len());
    let mut path = vec![layers[last].nodes[index]; layers.len()];
    for k in (0..layers.len()).rev() {
        path[k] = layers[k].nodes[index];
        index = back[k][index];
    }
    path
}

/// The costs of one layer `k` of [`optimal`]'s search from the previous one.
struct Search<'a> {
    weights: &'a Joints,
    jump_limits: &'a [Joints],
    resolves: &'a mut dyn FnMut(usize, &Choice, &Choice) -> bool,
    /// The layer being costed.
    k: usize,
    /// Per slot of this layer: whether the nearest step from the same slot resolves.
    resolved: [Option<bool>; SLOT_COUNT],
}

impl Search<'_> {
    /// The cost of reaching `node` (its slot's factors `signs`) from `source`.
    fn edge(&mut self, source: &Source, node: &Choice, signs: &FactorSigns) -> Cost {
        let from = source.choice;
        let crossing = source.signs.first_change(signs).is_some();
        let k = self.k;
        let jump = is_jump(&self.jump_limits[k], &from.q, &node.q)
            && !(source.nearest
                && from.slot == node.slot
                && *self.resolved[node.slot].get_or_insert_with(|| (self.resolves)(k, from, node)));
        Cost {
            // One per step, as the planner reports it: a crossing that is also a jump is one.
            defects: source.cost.defects + usize::from(crossing || jump),
            travel: source.cost.travel + travel(self.weights, &from.q, &node.q),
        }
    }

    /// The first layer's costs, each node reached from the start.
    fn first_layer(
        &mut self,
        layer: &Layer,
        start: &Choice,
        start_signs: &FactorSigns,
    ) -> (Vec<Cost>, Vec<usize>) {
        let mut costs = Vec::with_capacity(layer.nodes.len());
        for candidates in &layer.slots {
            let start_nearest = candidates.node(&candidates.nearest(&start.q));
            for index in candidates.range() {
                let source = Source {
                    choice: start,
                    signs: start_signs,
                    cost: Cost {
                        defects: 0,
                        travel: 0.0,
                    },
                    nearest: index == start_nearest,
                };
                costs.push(self.edge(&source, &layer.nodes[index], &candidates.signs));
            }
        }
        let back = vec![0; costs.len()];
        (costs, back)
    }

    /// A later layer's costs and predecessors, from the `previous` layer's nodes and costs.
    fn next_layer(
        &mut self,
        layer: &Layer,
        previous: &Layer,
        previous_costs: &[Cost],
    ) -> (Vec<Cost>, Vec<usize>) {
        // The previous layer's best node per slot (found once per layer: scanning per node
        // would make a layer O(K^2)).
        let previous_best: Vec<usize> = previous
            .slots
            .iter()
            .map(|slot| Layer::best_of(previous_costs, slot.range()))
            .collect();
        let mut costs = Vec::with_capacity(layer.nodes.len());
        let mut back = Vec::with_capacity(layer.nodes.len());
        for candidates in &layer.slots {
            for index in candidates.range() {
                let node = &layer.nodes[index];
                let from = Predecessors {
                    layer: previous,
                    costs: previous_costs,
                    best: &previous_best,
                };
                let (cost, pred) = self.best_source(&from, node, &candidates.signs);
                costs.push(cost);
                back.push(pred);
            }
        }
        (costs, back)
    }

    /// The cheapest source of `node` (its slot's factors `signs`) in the previous layer `from`.
    fn best_source(
        &mut self,
        from: &Predecessors,
        node: &Choice,
        signs: &FactorSigns,
    ) -> (Cost, usize) {
        let mut best: Option<(Cost, usize)> = None;
        let consider = |search: &mut Self,
                        best: &mut Option<(Cost, usize)>,
                        index: usize,
                        slot_signs: &FactorSigns,
                        nearest: bool| {
            let source = Source {
                choice: &from.layer.nodes[index],
                signs: slot_signs,
                cost: from.costs[index],
                nearest,
            };
            let c = search.edge(&source, node, signs);
            if best.is_none_or(|(b, _)| c.better_than(&b)) {
                *best = Some((c, index));
            }
        };
        // Each slot's nearest winding first: usually one of them is defect-free, and then no
        // other winding can compete.
        let mut nearest = [0; SLOT_COUNT];
        for (slot, n) in from.layer.slots.iter().zip(&mut nearest) {
            *n = slot.node(&slot.nearest(&node.q));
            consider(self, &mut best, *n, &slot.signs, true);
        }
        for ((slot, &slot_best), &n) in from.layer.slots.iter().zip(from.best).zip(&nearest) {
            // Another winding than the nearest is a jump (some joint is pi or more away): a
            // defect, so it cannot beat a source with fewer defects than its own plus one.
            let floor = from.costs[slot_best].defects + 1;
            if slot_best != n && best.is_none_or(|(b, _)| b.defects >= floor) {
                consider(self, &mut best, slot_best, &slot.signs, false);
            }
        }
        best.expect("the previous layer has at least one slot")
    }
}

/// The previous layer as [`Search::best_source`] reads it: its nodes, their costs, and the best
/// node of each of its slots.
struct Predecessors<'a> {
    layer: &'a Layer,
    costs: &'a [Cost],
    best: &'a [usize],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slot_candidates_index_round_trips() {
        let c = SlotCandidates {
            signs: FactorSigns::of(&RobotModel::preset("ur5e").unwrap(), &[0.3; 6]),
            windings: [
                vec![0.0, 1.0],
                vec![2.0],
                vec![3.0, 4.0, 5.0],
                vec![6.0],
                vec![7.0, 8.0],
                vec![9.0],
            ],
            first: 10,
        };
        for local in 0..c.count() {
            let q = c.joints(local);
            assert_eq!(c.node(&c.nearest(&q)), 10 + local);
        }
    }
}
