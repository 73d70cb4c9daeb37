//! Choosing one IK solution per path sample: greedy Algorithm 1, greedy Algorithm 2, or the
//! least-travel sequence over the layered candidate graph.

use nalgebra::Isometry3;
use urkin_kinematics::angles::windings;
use urkin_kinematics::{
    IkSolutions, Joints, RobotModel, SolverSettings, WeightedDistance, algorithm1, algorithm2,
};

use crate::path::Strategy;

/// One chosen configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Joint angles (continuous windings).
    pub q: Joints,
    /// IK slot (branch).
    pub slot: usize,
}

/// The solver settings every strategy uses: default thresholds, continuous windings.
pub const SETTINGS: SolverSettings = SolverSettings::DEFAULT;

/// Weighted joint travel `sum_j w_j |b_j - a_j|` of one step.
pub fn travel(weights: &Joints, a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| weights[j] * (b[j] - a[j]).abs()).sum()
}

/// Whether a step exceeds the per-joint limit on some joint.
pub fn is_jump(limit: &Joints, a: &Joints, b: &Joints) -> bool {
    (0..6).any(|j| (b[j] - a[j]).abs() > limit[j])
}

/// The greedy choice for one pose from the previous configuration (`None`: no valid solution).
pub fn greedy(
    model: &RobotModel,
    strategy: Strategy,
    pose: &Isometry3<f64>,
    previous: &Joints,
) -> Result<(Option<Choice>, IkSolutions), urkin_kinematics::KinematicsError> {
    let solutions = model.inverse(pose, &SETTINGS)?;
    let choice = match strategy {
        Strategy::Alg2 => {
            let target = model.flange_target(pose)?;
            algorithm2(model, &target, previous, &SETTINGS).selected
        }
        Strategy::Alg1 | Strategy::Optimal => algorithm1(
            model,
            &solutions,
            previous,
            &SETTINGS,
            &WeightedDistance::UNIT,
        ),
    };
    Ok((
        choice.map(|c| Choice {
            q: c.joints,
            slot: c.slot,
        }),
        solutions,
    ))
}

/// The candidates of one valid slot: each joint's admissible windings.
struct SlotCandidates {
    windings: [Vec<f64>; 6],
    /// Index of this slot's first node in the layer.
    first: usize,
}

impl SlotCandidates {
    fn count(&self) -> usize {
        self.windings.iter().map(Vec::len).product()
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
}

/// Lexicographic cost: first the number of jumps, then the travel.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost {
    jumps: usize,
    travel: f64,
}

impl Cost {
    fn better_than(&self, other: &Cost) -> bool {
        self.jumps < other.jumps || (self.jumps == other.jumps && self.travel < other.travel)
    }
}

/// The least-travel sequence through `poses` from `start`: a shortest path over the layered graph
/// of every valid slot and every winding inside the joint limits, minimising first the number of
/// steps beyond `jump_limit` and then the total weighted travel.
///
/// The jump limit must be below pi, so that at most one winding of each joint lies within it of a
/// given angle: the jump-free predecessors of a node are then at most one per slot (the nearest
/// winding), and a layer costs O(K x slots) instead of O(K^2). Steps with jumps are only taken from
/// the best node of the previous layer; that keeps the jump count minimal, and the travel exact
/// whenever a jump-free path exists. Returns the index of the first pose with no valid solution
/// as the error.
pub fn optimal(
    model: &RobotModel,
    poses: &[Isometry3<f64>],
    start: &Choice,
    weights: &Joints,
    jump_limits: &[Joints],
) -> Result<Vec<Choice>, usize> {
    if poses.is_empty() {
        return Ok(Vec::new());
    }
    let mut layers: Vec<Layer> = Vec::with_capacity(poses.len());
    for (i, pose) in poses.iter().enumerate() {
        let solutions = model.inverse(pose, &SETTINGS).map_err(|_| i)?;
        let layer = Layer::new(model, &solutions);
        if layer.nodes.is_empty() {
            return Err(i);
        }
        layers.push(layer);
    }
    // cost and predecessor of every node; the start is layer "-1" with one node.
    let mut costs: Vec<Vec<Cost>> = Vec::with_capacity(layers.len());
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(layers.len());
    for (k, layer) in layers.iter().enumerate() {
        let limit = &jump_limits[k];
        // The previous layer's best node, the one source of steps with jumps (found once per
        // layer: scanning it per node would make a layer O(K^2)).
        let previous_best = (k > 0).then(|| {
            let previous_costs = &costs[k - 1];
            (0..previous_costs.len())
                .reduce(|a, b| {
                    if previous_costs[b].better_than(&previous_costs[a]) {
                        b
                    } else {
                        a
                    }
                })
                .expect("layers are non-empty")
        });
        let mut layer_costs = Vec::with_capacity(layer.nodes.len());
        let mut layer_back = Vec::with_capacity(layer.nodes.len());
        for node in &layer.nodes {
            let edge = |from: &Choice, base: Cost| Cost {
                jumps: base.jumps + usize::from(is_jump(limit, &from.q, &node.q)),
                travel: base.travel + travel(weights, &from.q, &node.q),
            };
            let (cost, pred) = if k == 0 {
                (
                    edge(
                        start,
                        Cost {
                            jumps: 0,
                            travel: 0.0,
                        },
                    ),
                    0,
                )
            } else {
                let previous = &layers[k - 1];
                let previous_costs = &costs[k - 1];
                let mut best: Option<(Cost, usize)> = None;
                let mut consider = |index: usize| {
                    let c = edge(&previous.nodes[index], previous_costs[index]);
                    if best.is_none_or(|(b, _)| c.better_than(&b)) {
                        best = Some((c, index));
                    }
                };
                for slot in &previous.slots {
                    consider(slot.node(&slot.nearest(&node.q)));
                }
                if let Some(best) = previous_best {
                    consider(best);
                }
                best.expect("at least one predecessor was considered")
            };
            layer_costs.push(cost);
            layer_back.push(pred);
        }
        costs.push(layer_costs);
        back.push(layer_back);
    }
    let last = costs.len() - 1;
    let mut index = (0..costs[last].len())
        .reduce(|a, b| {
            if costs[last][b].better_than(&costs[last][a]) {
                b
            } else {
                a
            }
        })
        .expect("layers are non-empty");
    let mut path = vec![layers[last].nodes[index]; layers.len()];
    for k in (0..layers.len()).rev() {
        path[k] = layers[k].nodes[index];
        index = back[k][index];
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slot_candidates_index_round_trips() {
        let c = SlotCandidates {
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
