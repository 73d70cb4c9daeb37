//! The rows of the calibration tables, shared by `urkin calibration` and the report's
//! calibration section, so both print the same figures the same way.

use urkin_kinematics::{CalibrationComparison, Spread};

/// Metres as millimetres, three decimals.
pub fn mm(m: f64) -> String {
    format!("{:.3}", m * 1e3)
}

/// Radians as milliradians, three decimals.
pub fn mrad(rad: f64) -> String {
    format!("{:.3}", rad * 1e3)
}

/// Per joint: its number, its axis's tilt (mrad) and shift (mm) at zero angles against the
/// nominal axis.
pub fn axis_rows(c: &CalibrationComparison) -> Vec<Vec<String>> {
    c.axes
        .iter()
        .enumerate()
        .map(|(j, a)| vec![format!("{}", j + 1), mrad(a.tilt_rad), mm(a.shift_m)])
        .collect()
}

/// The three error spreads (same joints; the nominal IK's joints on the calibrated arm; the
/// calibrated IK's joints), each as what, position median and max (mm), rotation median and
/// max (mrad).
pub fn spread_rows(c: &CalibrationComparison) -> Vec<Vec<String>> {
    let row = |what: &str, p: &Spread, r: &Spread| {
        vec![
            what.to_owned(),
            mm(p.median),
            mm(p.max),
            mrad(r.median),
            mrad(r.max),
        ]
    };
    vec![
        row(
            "nominal TCP vs calibrated TCP, same joints",
            &c.same_joints_position_m,
            &c.same_joints_rotation_rad,
        ),
        row(
            "nominal IK's joints sent to the calibrated arm: miss",
            &c.nominal_ik_miss_position_m,
            &c.nominal_ik_miss_rotation_rad,
        ),
        row(
            "calibrated IK's joints: miss",
            &c.calibrated_ik_miss_position_m,
            &c.calibrated_ik_miss_rotation_rad,
        ),
    ]
}
