//! Named robot presets.
//!
//! `ur5-paper` is the paper's Table 1 (given there in millimetres, stored here in metres, positive
//! `a2`, `a3`). The others are Universal Robots' published DH tables (negative `a2`, `a3`, so joint
//! angles mean what the teach pendant shows). The two UR5 models differ in where `q = 0` points
//! the arm; see [`crate::ZeroConvention`].

use crate::error::{KinematicsError, Result};
use crate::model::{DhParameters, JointLimits, RobotModel};

/// One preset's table row.
#[derive(Debug, Clone, Copy)]
pub struct PresetSpec {
    /// Preset name, as accepted by [`preset`].
    pub name: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// DH lengths (m).
    pub dh: DhParameters,
    /// Joint speed limits (deg/s), joints 1 to 6.
    pub max_velocity_deg: [f64; 6],
}

const fn dh(d1: f64, a2: f64, a3: f64, d4: f64, d5: f64, d6: f64) -> DhParameters {
    DhParameters {
        d1,
        a2,
        a3,
        d4,
        d5,
        d6,
    }
}

const SPEEDS_UR3: [f64; 6] = [180.0, 180.0, 180.0, 360.0, 360.0, 360.0];
const SPEEDS_UR5: [f64; 6] = [180.0; 6];
const SPEEDS_UR10: [f64; 6] = [120.0, 120.0, 180.0, 180.0, 180.0, 180.0];
const SPEEDS_UR20: [f64; 6] = [120.0, 120.0, 150.0, 210.0, 210.0, 210.0];

/// Millimetres per metre, for the paper's table.
const MM: f64 = 1e-3;

/// Every preset, in the order `urkin robots` lists them.
pub const PRESETS: [PresetSpec; 10] = [
    PresetSpec {
        name: "ur5-paper",
        description: "UR5 as in Villalobos et al. 2022, Table 1 (positive a2, a3)",
        dh: dh(
            89.2 * MM,
            425.0 * MM,
            392.0 * MM,
            109.3 * MM,
            94.75 * MM,
            82.5 * MM,
        ),
        max_velocity_deg: SPEEDS_UR5,
    },
    PresetSpec {
        name: "ur3",
        description: "Universal Robots UR3 (CB3)",
        dh: dh(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
        max_velocity_deg: SPEEDS_UR3,
    },
    PresetSpec {
        name: "ur5",
        description: "Universal Robots UR5 (CB3)",
        dh: dh(0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
        max_velocity_deg: SPEEDS_UR5,
    },
    PresetSpec {
        name: "ur10",
        description: "Universal Robots UR10 (CB3)",
        dh: dh(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
        max_velocity_deg: SPEEDS_UR10,
    },
    PresetSpec {
        name: "ur3e",
        description: "Universal Robots UR3e (e-Series)",
        dh: dh(0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
        max_velocity_deg: SPEEDS_UR3,
    },
    PresetSpec {
        name: "ur5e",
        description: "Universal Robots UR5e (e-Series)",
        dh: dh(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
        max_velocity_deg: SPEEDS_UR5,
    },
    PresetSpec {
        name: "ur10e",
        description: "Universal Robots UR10e (e-Series)",
        dh: dh(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
        max_velocity_deg: SPEEDS_UR10,
    },
    PresetSpec {
        name: "ur16e",
        description: "Universal Robots UR16e (e-Series)",
        dh: dh(0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655),
        max_velocity_deg: SPEEDS_UR10,
    },
    PresetSpec {
        name: "ur20",
        description: "Universal Robots UR20",
        dh: dh(0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
        max_velocity_deg: SPEEDS_UR20,
    },
    PresetSpec {
        name: "ur30",
        description: "Universal Robots UR30",
        dh: dh(0.2363, -0.637, -0.5037, 0.201, 0.1593, 0.1543),
        max_velocity_deg: SPEEDS_UR20,
    },
];

/// The preset names, in listing order.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|p| p.name)
}

/// Builds the named preset (names are matched exactly, lower case).
pub fn preset(name: &str) -> Result<RobotModel> {
    let spec =
        PRESETS
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| KinematicsError::UnknownPreset {
                name: name.to_owned(),
                known: preset_names().collect::<Vec<_>>().join(", "),
            })?;
    RobotModel::new(
        spec.name,
        spec.dh,
        JointLimits::full_turns_with_speeds_deg(spec.max_velocity_deg),
    )
}
