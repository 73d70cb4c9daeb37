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
    column_specs()
        .iter()
        .map(|c| (c.name(), c.kind()))
        .collect()
}

/// The schema of [`sweep_columns`].
pub fn sweep_schema() -> Schema {
    sweep_columns()
        .into_iter()
        .map(|(n, k)| Field::new(n.into(), k.dtype()))
        .collect()
}

/// Which algorithm a column describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Alg {
    One,
    Two,
}

impl Alg {
    fn tag(self) -> &'static str {
        match self {
            Alg::One => "alg1",
            Alg::Two => "alg2",
        }
    }

    fn pick(self, r: &SampleRow) -> Option<Selected> {
        match self {
            Alg::One => r.alg1,
            Alg::Two => r.alg2,
        }
    }
}

/// One column: its name, kind and how it is read off a row. The schema and the frame are both
/// built from this one list, so they cannot disagree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ColumnSpec {
    Sample,
    PositionId,
    OrientationId,
    Grid(usize),
    Coordinate(usize),
    Position(usize),
    Quaternion(usize),
    Reachable,
    ValidCount,
    Status(usize),
    Det(usize),
    Margin(usize, usize),
    MinMargin,
    MinMarginFamily,
    MinFamilyMargin(usize),
    Slot(Alg),
    Joint(Alg, usize),
    Diff(Alg),
    Trace,
    TraceLen,
    AnglesComputed(Alg),
    Agree,
}

const FAMILY_NAMES: [&str; 3] = ["wrist", "elbow", "shoulder"];

fn column_specs() -> Vec<ColumnSpec> {
    use ColumnSpec::*;
    let mut c = vec![Sample, PositionId, OrientationId];
    c.extend((0..3).map(Grid));
    c.extend((0..3).map(Coordinate));
    c.extend((0..3).map(Position));
    c.extend((0..4).map(Quaternion));
    c.extend([Reachable, ValidCount]);
    c.extend((0..SLOT_COUNT).map(Status));
    c.extend((0..SLOT_COUNT).map(Det));
    for f in 0..3 {
        c.extend((0..SLOT_COUNT).map(|s| Margin(f, s)));
    }
    c.extend([MinMargin, MinMarginFamily]);
    c.extend((0..3).map(MinFamilyMargin));
    for alg in [Alg::One, Alg::Two] {
        c.push(Slot(alg));
        c.extend((0..6).map(|j| Joint(alg, j)));
        c.push(Diff(alg));
        if alg == Alg::Two {
            c.extend([Trace, TraceLen]);
        }
        c.push(AnglesComputed(alg));
    }
    c.push(Agree);
    c
}

impl ColumnSpec {
    fn name(self) -> String {
        use ColumnSpec::*;
        match self {
            Sample => "sample".into(),
            PositionId => "position_id".into(),
            OrientationId => "orientation_id".into(),
            Grid(a) => format!("grid_{}", ["i", "j", "k"][a]),
            Coordinate(a) => format!("coord_{}", ["u", "v", "w"][a]),
            Position(a) => ["x", "y", "z"][a].into(),
            Quaternion(a) => ["qw", "qx", "qy", "qz"][a].into(),
            Reachable => "reachable".into(),
            ValidCount => "valid_count".into(),
            Status(s) => format!("status_{s}"),
            Det(s) => format!("det_j_{s}"),
            Margin(f, s) => format!("margin_{}_{s}", FAMILY_NAMES[f]),
            MinMargin => "min_margin".into(),
            MinMarginFamily => "min_margin_family".into(),
            MinFamilyMargin(f) => format!("min_margin_{}", FAMILY_NAMES[f]),
            Slot(alg) => format!("{}_slot", alg.tag()),
            Joint(alg, j) => format!("{}_q{}", alg.tag(), j + 1),
            Diff(alg) => format!("{}_diff", alg.tag()),
            Trace => "alg2_trace".into(),
            TraceLen => "alg2_trace_len".into(),
            AnglesComputed(alg) => format!("{}_angles_computed", alg.tag()),
            Agree => "agree".into(),
        }
    }

    fn kind(self) -> ColumnKind {
        use ColumnSpec::*;
        match self {
            Sample | PositionId => ColumnKind::U64,
            OrientationId | Grid(_) | ValidCount | Slot(_) | TraceLen | AnglesComputed(_) => {
                ColumnKind::U32
            }
            Coordinate(_) | Position(_) | Quaternion(_) | Det(_) | Margin(..) | MinMargin
            | MinFamilyMargin(_) | Joint(..) | Diff(_) => ColumnKind::F64,
            Reachable | Agree => ColumnKind::Bool,
            Status(_) | MinMarginFamily | Trace => ColumnKind::Str,
        }
    }

    fn build(self, rows: &[Vec<SampleRow>]) -> Column {
        use ColumnSpec::*;
        let name = self.name();
        match self {
            Sample => col(&name, rows, |r| r.point.sample),
            PositionId => col(&name, rows, |r| r.point.position_id),
            OrientationId => col(&name, rows, |r| r.point.orientation_id),
            Grid(a) => col(&name, rows, |r| r.point.grid[a] as u32),
            Coordinate(a) => col(&name, rows, |r| r.point.coordinates[a]),
            Position(a) => col(&name, rows, |r| r.point.pose.translation.vector[a]),
            Quaternion(a) => col(&name, rows, |r| {
                let q = r.point.pose.rotation;
                [q.w, q.i, q.j, q.k][a]
            }),
            Reachable => col(&name, rows, |r| r.reachable),
            ValidCount => col(&name, rows, |r| r.valid_count),
            Status(s) => col(&name, rows, |r| r.statuses[s].name()),
            Det(s) => col(&name, rows, |r| r.det[s]),
            Margin(f, s) => col(&name, rows, |r| {
                r.margins[s].map(|m| [m.wrist, m.elbow, m.shoulder][f])
            }),
            MinMargin => col(&name, rows, |r| r.min_margin.map(|m| m.1)),
            MinMarginFamily => col(&name, rows, |r| r.min_margin.map(|m| m.0.name())),
            MinFamilyMargin(f) => col(&name, rows, |r| r.min_family_margin[f]),
            Slot(alg) => col(&name, rows, |r| alg.pick(r).map(|s| s.slot as u32)),
            Joint(alg, j) => col(&name, rows, |r| alg.pick(r).map(|s| s.joints[j])),
            Diff(alg) => col(&name, rows, |r| match alg {
                Alg::One => r.alg1_diff,
                Alg::Two => r.alg2_diff,
            }),
            Trace => {
                let traces: Vec<&str> = gather(rows, |r| r.alg2_trace.as_str());
                Column::new(name.into(), traces)
            }
            TraceLen => col(&name, rows, |r| r.alg2_trace_len),
            AnglesComputed(alg) => col(&name, rows, |r| match alg {
                Alg::One => r.alg1_angles_computed,
                Alg::Two => r.alg2_angles_computed,
            }),
            Agree => col(&name, rows, |r| r.agree),
        }
    }
}

fn col<T, F>(name: &str, rows: &[Vec<SampleRow>], f: F) -> Column
where
    F: Fn(&SampleRow) -> T,
    Series: NamedFrom<Vec<T>, [T]>,
{
    Column::new(name.into(), gather(rows, f))
}

/// `f` of every row of the blocks, in order, into one exactly sized vector.
fn gather<'a, T, F>(rows: &'a [Vec<SampleRow>], f: F) -> Vec<T>
where
    F: Fn(&'a SampleRow) -> T,
{
    let mut out = Vec::with_capacity(rows.iter().map(Vec::len).sum());
    for block in rows {
        out.extend(block.iter().map(&f));
    }
    out
}

/// The rows, given as consecutive blocks, as a data frame with exactly the [`sweep_columns`]
/// schema. Columns are built in parallel on the current rayon pool, each straight from the
/// blocks (joining the blocks first would copy every row on one thread).
pub fn rows_frame(blocks: &[Vec<SampleRow>]) -> Result<DataFrame> {
    use rayon::prelude::*;
    let height = blocks.iter().map(Vec::len).sum();
    let columns: Vec<Column> = column_specs()
        .par_iter()
        // One task per column: their sizes differ a lot (see `crate::sweep::compute_range`).
        .with_max_len(1)
        .map(|spec| spec.build(blocks))
        .collect();
    DataFrame::new(height, columns).map_err(|e| AnalysisError::polars("building sweep rows", e))
}
