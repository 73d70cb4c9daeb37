//! The paper's reference experiment (docs/kinematics.md, section 8, the paper's Table 2).

use std::f64::consts::PI;

use crate::fk::Joints;

/// The ten joint vectors (rad) whose FK gives the target poses; `q_prev = 0` for every test and
/// the robot is the `ur5-paper` preset. Only tests 7 and 9 are non-singular as given.
pub const PAPER_TABLE2: [Joints; 10] = [
    [PI, PI / 4.0, PI / 2.0, PI / 2.0, 0.0, PI / 5.0],
    [PI, -PI / 2.0, 0.0, PI, PI / 3.0, 0.0],
    [PI, 0.0, PI / 2.0, PI, PI, 0.0],
    [PI / 2.0, PI / 2.0, 0.0, -PI / 2.0, PI / 3.0, PI],
    [PI / 2.0, 0.0, PI / 4.0, PI, -PI, 0.0],
    [-PI / 3.0, 3.0 * PI / 4.0, 0.0, PI, -PI, 0.0],
    [PI / 3.0, PI / 3.0, PI / 2.0, PI / 4.0, PI / 3.0, 0.0],
    [PI / 5.0, PI / 2.0, PI / 2.0, PI / 2.0, PI, PI / 2.0],
    [-PI, PI / 3.0, -PI / 2.0, PI / 2.0, PI / 6.0, PI / 2.0],
    [-PI / 2.0, PI / 2.0, 0.0, PI, -PI, PI / 2.0],
];

/// The preset the experiment uses.
pub const PAPER_ROBOT: &str = "ur5-paper";
