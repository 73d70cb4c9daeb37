//! The defaults a model file gives the planner: `urkin_planner::PlanSettings` read from models
//! parsed here (the planner itself parses no files).

use urkin_formats::parse_toml_model;
use urkin_kinematics::RobotModel;
use urkin_planner::PlanSettings;

/// The controller period a model gets by default (s).
fn period(model: &RobotModel) -> f64 {
    PlanSettings::defaults_for(model).controller_period
}

#[test]
fn a_model_file_gets_the_period_of_its_preset_not_of_its_name() {
    // preset = "ur5" (CB3) under another name, with its own limits and tool: 125 Hz.
    let cb3 = parse_toml_model(
        "name = \"cell-3\"\npreset = \"ur5\"\n[limits]\nlower = [-3.0, -3.0, -3.0, -3.0, \
         -3.0, -3.0]\nupper = [3.0, 3.0, 3.0, 3.0, 3.0, 3.0]\n[tool]\ntranslation = [0.0, \
         0.0, 0.1]\n",
        "fallback",
    )
    .unwrap();
    assert_eq!(cb3.name(), "cell-3");
    assert_eq!(period(&cb3), 0.008);
    // A file named after a CB3 preset that holds e-Series geometry: 500 Hz.
    let e_series = parse_toml_model("preset = \"ur5e\"\n", "ur5").unwrap();
    assert_eq!(e_series.name(), "ur5");
    assert_eq!(period(&e_series), 0.002);
    let ur10 = parse_toml_model("name = \"ur10\"\npreset = \"ur10e\"\n", "x").unwrap();
    assert_eq!(period(&ur10), 0.002);
    // The CB3 table written out as [dh] is the same arm.
    let written = parse_toml_model(
        "[dh]\nd1 = 0.1519\na2 = -0.24365\na3 = -0.21325\nd4 = 0.11235\nd5 = 0.08535\n\
         d6 = 0.0819\n",
        "my-ur3",
    )
    .unwrap();
    assert_eq!(period(&written), 0.008);
}
