//! One sample's row: IK slots, singularity margins, both algorithms' choices; and the fixed
//! Parquet schema those rows are written with.

use polars::prelude::*;
use urkin_kinematics::fk::FlangeFrame;
use urkin_kinematics::jacobian::det_closed_form;
use urkin_kinematics::{
    Family, IkSolutions, Joints, Margins, RobotModel, SLOT_COUNT, Selected, SlotStatus,
    SolverSettings, WeightedDistance, algorithm1, algorithm2, joint_distance,
};

use crate::error::{AnalysisError, Result};
use crate::region::SamplePoint;

/// Everything computed for one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    /// Where the sample is.
    pub point: SamplePoint,
    /// Whether q1 has a real solution.
    pub reachable: bool,
    /// Number of valid slots.
    pub valid_count: u32,
    /// Status of each slot.
    pub statuses: [SlotStatus; SLOT_COUNT],
    /// det J (eq 46, m^3) of each valid slot.
    pub det: [Option<f64>; SLOT_COUNT],
    /// Margins of each valid slot.
    pub margins: [Option<Margins>; SLOT_COUNT],
    /// Smallest margin over the valid slots and its family.
    pub min_margin: Option<(Family, f64)>,
    /// Smallest wrist, elbow and shoulder margin over the valid slots.
    pub min_family_margin: [Option<f64>; 3],
    /// Algorithm 1's choice.
    pub alg1: Option<Selected>,
    /// Eq 48 distance of Algorithm 1's choice from the previous configuration (rad).
    pub alg1_diff: Option<f64>,
    /// Angle values the eight-slot solution computed.
    pub alg1_angles_computed: u32,
    /// Algorithm 2's choice.
    pub alg2: Option<Selected>,
    /// Eq 48 distance of Algorithm 2's choice (rad).
    pub alg2_diff: Option<f64>,
    /// States Algorithm 2 visited, as the paper numbers them (`"1 5 6 3 24"`).
    pub alg2_trace: String,
    /// Number of states visited.
    pub alg2_trace_len: u32,
    /// Angle values Algorithm 2 computed.
    pub alg2_angles_computed: u32,
    /// Both chose the same slot with the same angles, or both found nothing (as `urkin paper`).
    pub agree: bool,
}

/// Evaluates one sample from its IK solutions (solved for `target`, the flange pose of
/// `point.pose` in the base frame).
pub fn evaluate(
    model: &RobotModel,
    settings: &SolverSettings,
    previous: &Joints,
    point: &SamplePoint,
    target: &FlangeFrame,
    solutions: &IkSolutions,
) -> SampleRow {
    let mut det = [None; SLOT_COUNT];
    let mut margins = [None; SLOT_COUNT];
    let mut min_margin: Option<(Family, f64)> = None;
    let mut min_family_margin: [Option<f64>; 3] = [None; 3];
    for (slot, q) in solutions.valid() {
        let m = Margins::of(model, &q);
        det[slot] = Some(det_closed_form(model.dh(), &q));
        margins[slot] = Some(m);
        let nearest = m.nearest();
        if min_margin.is_none_or(|(_, v)| nearest.1 < v) {
            min_margin = Some(nearest);
        }
        for (acc, v) in min_family_margin
            .iter_mut()
            .zip([m.wrist, m.elbow, m.shoulder])
        {
            *acc = Some(acc.map_or(v, |a| a.min(v)));
        }
    }
    let alg1 = algorithm1(
        model,
        solutions,
        previous,
        settings,
        &WeightedDistance::UNIT,
    );
    let outcome = algorithm2(model, target, previous, settings);
    let agree = match (&alg1, &outcome.selected) {
        (Some(a), Some(b)) => a.slot == b.slot && a.joints == b.joints,
        (None, None) => true,
        _ => false,
    };
    let trace = outcome
        .trace
        .iter()
        .map(|s| s.number().to_string())
        .collect::<Vec<_>>()
        .join(" ");
    SampleRow {
        point: *point,
        reachable: solutions.reachable(),
        valid_count: solutions.valid_count() as u32,
        statuses: std::array::from_fn(|i| solutions.slots[i].status),
        det,
        margins,
        min_margin,
        min_family_margin,
        alg1_diff: alg1.map(|s| joint_distance(previous, &s.joints)),
        alg1,
        alg1_angles_computed: solutions.angles_computed() as u32,
        alg2_diff: outcome
            .selected
            .map(|s| joint_distance(previous, &s.joints)),
        alg2: outcome.selected,
        alg2_trace_len: outcome.trace.len() as u32,
        alg2_trace: trace,
        alg2_angles_computed: outcome.angles_computed as u32,
        agree,
    }
}

/// Kind of a column's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// UInt64.
    U64,
    /// UInt32 (null where absent, for slots).
    U32,
    /// Float64 (null where absent).
    F64,
    /// Boolean.
    Bool,
    /// UTF-8 string (null where absent).
    Str,
}

impl ColumnKind {
    /// The polars dtype.
    pub fn dtype(self) -> DataType {
        match self {
            ColumnKind::U64 => DataType::UInt64,
            ColumnKind::U32 => DataType::UInt32,
            ColumnKind::F64 => DataType::Float64,
            ColumnKind::Bool => DataType::Boolean,
            ColumnKind::Str => DataType::String,
        }
    }
}

/// The sweep files' columns in order, with their kinds. Per-slot columns end in `_0` .. `_7`
/// (the slot number); joint columns in `_q1` .. `_q6`. Lengths in metres, angles in radians,
/// det J in m^3, margins dimensionless.
///
/// | column | meaning |
/// |---|---|
/// | `sample`, `position_id`, `orientation_id` | sample number; grid point / joint vector; orientation |
/// | `grid_i`, `grid_j`, `grid_k` | grid indices along the region's axes |
/// | `coord_u`, `coord_v`, `coord_w` | coordinates along the region's axes (m) |
/// | `x`, `y`, `z`, `qw`, `qx`, `qy`, `qz` | TCP pose in the world frame |
/// | `reachable`, `valid_count` | q1 real; number of valid slots |
/// | `status_0..7` | slot status (`valid`, `wrist-singular`, ...) |
/// | `det_j_0..7`, `margin_wrist_0..7`, `margin_elbow_0..7`, `margin_shoulder_0..7` | per valid slot |
/// | `min_margin`, `min_margin_family` | smallest margin over valid slots and its family |
/// | `min_margin_wrist`, `min_margin_elbow`, `min_margin_shoulder` | smallest per family |
/// | `alg1_slot`, `alg1_q1..q6`, `alg1_diff`, `alg1_angles_computed` | Algorithm 1 |
/// | `alg2_slot`, `alg2_q1..q6`, `alg2_diff`, `alg2_trace`, `alg2_trace_len`, `alg2_angles_computed` | Algorithm 2 |
/// | `agree` | same slot and angles, or both none |
pub fn sweep_columns() -> Vec<(String, ColumnKind)> {
    use ColumnKind::*;
    let mut c: Vec<(String, ColumnKind)> = Vec::with_capacity(80);
    let mut add = |name: &str, kind| c.push((name.to_string(), kind));
    for n in ["sample", "position_id"] {
        add(n, U64);
    }
    for n in ["orientation_id", "grid_i", "grid_j", "grid_k"] {
        add(n, U32);
    }
    for n in [
        "coord_u", "coord_v", "coord_w", "x", "y", "z", "qw", "qx", "qy", "qz",
    ] {
        add(n, F64);
    }
    add("reachable", Bool);
    add("valid_count", U32);
    for s in 0..SLOT_COUNT {
        add(&format!("status_{s}"), Str);
    }
    for prefix in ["det_j", "margin_wrist", "margin_elbow", "margin_shoulder"] {
        for s in 0..SLOT_COUNT {
            add(&format!("{prefix}_{s}"), F64);
        }
    }
    add("min_margin", F64);
    add("min_margin_family", Str);
    for n in [
        "min_margin_wrist",
        "min_margin_elbow",
        "min_margin_shoulder",
    ] {
        add(n, F64);
    }
    for alg in ["alg1", "alg2"] {
        add(&format!("{alg}_slot"), U32);
        for j in 1..=6 {
            add(&format!("{alg}_q{j}"), F64);
        }
        add(&format!("{alg}_diff"), F64);
        if alg == "alg2" {
            add("alg2_trace", Str);
            add("alg2_trace_len", U32);
        }
        add(&format!("{alg}_angles_computed"), U32);
    }
    add("agree", Bool);
    c
}

/// The schema of [`sweep_columns`].
pub fn sweep_schema() -> Schema {
    sweep_columns()
        .into_iter()
        .map(|(n, k)| Field::new(n.into(), k.dtype()))
        .collect()
}

fn col<T, F>(name: &str, rows: &[SampleRow], f: F) -> Column
where
    F: Fn(&SampleRow) -> T,
    Series: NamedFrom<Vec<T>, [T]>,
{
    Column::new(name.into(), rows.iter().map(f).collect::<Vec<T>>())
}

/// The rows as a data frame with exactly the [`sweep_columns`] schema.
pub fn rows_frame(rows: &[SampleRow]) -> Result<DataFrame> {
    let mut c: Vec<Column> = Vec::with_capacity(80);
    c.push(col("sample", rows, |r| r.point.sample));
    c.push(col("position_id", rows, |r| r.point.position_id));
    c.push(col("orientation_id", rows, |r| r.point.orientation_id));
    for (a, name) in ["grid_i", "grid_j", "grid_k"].iter().enumerate() {
        c.push(col(name, rows, |r| r.point.grid[a] as u32));
    }
    for (a, name) in ["coord_u", "coord_v", "coord_w"].iter().enumerate() {
        c.push(col(name, rows, |r| r.point.coordinates[a]));
    }
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        c.push(col(name, rows, |r| r.point.pose.translation.vector[a]));
    }
    c.push(col("qw", rows, |r| r.point.pose.rotation.w));
    c.push(col("qx", rows, |r| r.point.pose.rotation.i));
    c.push(col("qy", rows, |r| r.point.pose.rotation.j));
    c.push(col("qz", rows, |r| r.point.pose.rotation.k));
    c.push(col("reachable", rows, |r| r.reachable));
    c.push(col("valid_count", rows, |r| r.valid_count));
    for s in 0..SLOT_COUNT {
        c.push(col(&format!("status_{s}"), rows, |r| r.statuses[s].name()));
    }
    for s in 0..SLOT_COUNT {
        c.push(col(&format!("det_j_{s}"), rows, |r| r.det[s]));
    }
    for (f, prefix) in ["margin_wrist", "margin_elbow", "margin_shoulder"]
        .iter()
        .enumerate()
    {
        for s in 0..SLOT_COUNT {
            c.push(col(&format!("{prefix}_{s}"), rows, |r| {
                r.margins[s].map(|m| [m.wrist, m.elbow, m.shoulder][f])
            }));
        }
    }
    c.push(col("min_margin", rows, |r| r.min_margin.map(|m| m.1)));
    c.push(col("min_margin_family", rows, |r| {
        r.min_margin.map(|m| m.0.name())
    }));
    for (f, name) in [
        "min_margin_wrist",
        "min_margin_elbow",
        "min_margin_shoulder",
    ]
    .iter()
    .enumerate()
    {
        c.push(col(name, rows, |r| r.min_family_margin[f]));
    }
    for alg in [1, 2] {
        let pick = |r: &SampleRow| if alg == 1 { r.alg1 } else { r.alg2 };
        c.push(col(&format!("alg{alg}_slot"), rows, |r| {
            pick(r).map(|s| s.slot as u32)
        }));
        for j in 0..6 {
            c.push(col(&format!("alg{alg}_q{}", j + 1), rows, |r| {
                pick(r).map(|s| s.joints[j])
            }));
        }
        c.push(col(&format!("alg{alg}_diff"), rows, |r| {
            if alg == 1 { r.alg1_diff } else { r.alg2_diff }
        }));
        if alg == 2 {
            let traces: Vec<&str> = rows.iter().map(|r| r.alg2_trace.as_str()).collect();
            c.push(Column::new("alg2_trace".into(), traces));
            c.push(col("alg2_trace_len", rows, |r| r.alg2_trace_len));
        }
        c.push(col(&format!("alg{alg}_angles_computed"), rows, |r| {
            if alg == 1 {
                r.alg1_angles_computed
            } else {
                r.alg2_angles_computed
            }
        }));
    }
    c.push(col("agree", rows, |r| r.agree));
    DataFrame::new(rows.len(), c).map_err(|e| AnalysisError::polars("building sweep rows", e))
}
