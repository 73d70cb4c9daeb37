//! Every column of urkin's result files, named once: the sweep files' ([`SweepColumn`]) and the
//! path statistics' ([`PathColumn`]). The writers build their frames from these and the readers
//! (the summary, merge, the report) look columns up by them, so renaming a column is one change
//! here, and a column that no longer exists fails to compile where it is read.

use polars::prelude::{DataType, Field, Schema};
use urkin_kinematics::SLOT_COUNT;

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
    SweepColumn::all()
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
pub enum Alg {
    /// Algorithm 1 (`alg1_...`).
    One,
    /// Algorithm 2 (`alg2_...`).
    Two,
}

impl Alg {
    /// The columns' prefix.
    pub fn tag(self) -> &'static str {
        match self {
            Alg::One => "alg1",
            Alg::Two => "alg2",
        }
    }
}

/// One column of a sweep file ([`sweep_columns`] lists them in order with their meaning). The
/// writer reads each off a row by one match over these variants ([`crate::sample`]), which also
/// gives its [`kind`](SweepColumn::kind); readers look columns up by [`name`](SweepColumn::name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepColumn {
    /// `sample`.
    Sample,
    /// `position_id`.
    PositionId,
    /// `orientation_id`.
    OrientationId,
    /// `grid_i`, `grid_j`, `grid_k` (axis 0, 1, 2).
    Grid(usize),
    /// `coord_u`, `coord_v`, `coord_w`.
    Coordinate(usize),
    /// `x`, `y`, `z`.
    Position(usize),
    /// `qw`, `qx`, `qy`, `qz`.
    Quaternion(usize),
    /// `reachable`.
    Reachable,
    /// `valid_count`.
    ValidCount,
    /// `status_<slot>`.
    Status(usize),
    /// `det_j_<slot>`.
    Det(usize),
    /// `margin_<family>_<slot>`, the family as in [`FAMILY_NAMES`].
    Margin(usize, usize),
    /// `min_margin`.
    MinMargin,
    /// `min_margin_family`.
    MinMarginFamily,
    /// `min_margin_<family>`.
    MinFamilyMargin(usize),
    /// `alg1_slot`, `alg2_slot`.
    Slot(Alg),
    /// `alg1_q1` .. `alg2_q6` (joint 0 to 5).
    Joint(Alg, usize),
    /// `alg1_diff`, `alg2_diff`.
    Diff(Alg),
    /// `alg2_trace`.
    Trace,
    /// `alg2_trace_len`.
    TraceLen,
    /// `alg1_angles_computed`, `alg2_angles_computed`.
    AnglesComputed(Alg),
    /// `agree`.
    Agree,
}

/// The singularity families as column names spell them, in margin order.
pub const FAMILY_NAMES: [&str; 3] = ["wrist", "elbow", "shoulder"];

impl SweepColumn {
    /// Every column, in file order.
    pub fn all() -> Vec<SweepColumn> {
        use SweepColumn::*;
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

    /// The column's name in the file.
    pub fn name(self) -> String {
        use SweepColumn::*;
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

    /// The kind of the column's values.
    pub fn kind(self) -> ColumnKind {
        self.kind_of_values()
    }
}

/// One column of the path statistics (`paths.parquet`, [`crate::paths::path_stats_frame`]), in
/// the order of [`PathColumn::all`].
///
/// | column | dtype | meaning |
/// |---|---|---|
/// | `path` | UInt32 | path id |
/// | `strategy` | String | `alg1`, `alg2` or `optimal` |
/// | `planned` | Boolean | whether the planner produced a plan |
/// | `error` | String (null when planned) | why the planner refused |
/// | `jumps` | UInt32 | unresolved jumps (0 when not planned) |
/// | `branch_changes` | UInt32 | changes of IK slot (0 when not planned) |
/// | `largest_joint_step_rad` | Float64 | largest single-joint step (NaN when not planned) |
/// | `largest_jump_rad` | Float64 | largest joint change across a jump, 0 without jumps (NaN when not planned) |
/// | `travel_rad` | Float64 | joint travel, refinement included (NaN when not planned) |
/// | `selection_travel_rad` | Float64 | joint travel before refinement (NaN when not planned) |
/// | `min_margin` | Float64 | smallest singularity margin (NaN when not planned) |
/// | `min_margin_family` | String | its family (empty when not planned) |
/// | `duration_s` | Float64 | trajectory duration (NaN when not planned) |
/// | `path_samples` | UInt32 | path samples after refinement (0 when not planned) |
/// | `length_m` | Float64 | TCP translation start to end |
/// | `rotation_rad` | Float64 | TCP rotation start to end |
/// | `start_q1` .. `start_q6` | Float64 | start joints (rad) |
/// | `start_x`, `start_y`, `start_z` | Float64 | start TCP position (m) |
/// | `end_x`, `end_y`, `end_z` | Float64 | end TCP position (m) |
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathColumn {
    /// `path`.
    Path,
    /// `strategy`.
    Strategy,
    /// `planned`.
    Planned,
    /// `error`.
    Error,
    /// `jumps`.
    Jumps,
    /// `branch_changes`.
    BranchChanges,
    /// `largest_joint_step_rad`.
    LargestJointStep,
    /// `largest_jump_rad`.
    LargestJump,
    /// `travel_rad`.
    Travel,
    /// `selection_travel_rad`.
    SelectionTravel,
    /// `min_margin`.
    MinMargin,
    /// `min_margin_family`.
    MinMarginFamily,
    /// `duration_s`.
    Duration,
    /// `path_samples`.
    PathSamples,
    /// `length_m`.
    Length,
    /// `rotation_rad`.
    Rotation,
    /// `start_q1` .. `start_q6` (joint 0 to 5).
    StartJoint(usize),
    /// `start_x`, `start_y`, `start_z`.
    StartPosition(usize),
    /// `end_x`, `end_y`, `end_z`.
    EndPosition(usize),
}

impl PathColumn {
    /// Every column, in file order.
    pub fn all() -> Vec<PathColumn> {
        use PathColumn::*;
        let mut c = vec![
            Path,
            Strategy,
            Planned,
            Error,
            Jumps,
            BranchChanges,
            LargestJointStep,
            LargestJump,
            Travel,
            SelectionTravel,
            MinMargin,
            MinMarginFamily,
            Duration,
            PathSamples,
            Length,
            Rotation,
        ];
        c.extend((0..6).map(StartJoint));
        c.extend((0..3).map(StartPosition));
        c.extend((0..3).map(EndPosition));
        c
    }

    /// The column's name in the file.
    pub fn name(self) -> String {
        use PathColumn::*;
        const AXES: [&str; 3] = ["x", "y", "z"];
        match self {
            Path => "path".into(),
            Strategy => "strategy".into(),
            Planned => "planned".into(),
            Error => "error".into(),
            Jumps => "jumps".into(),
            BranchChanges => "branch_changes".into(),
            LargestJointStep => "largest_joint_step_rad".into(),
            LargestJump => "largest_jump_rad".into(),
            Travel => "travel_rad".into(),
            SelectionTravel => "selection_travel_rad".into(),
            MinMargin => "min_margin".into(),
            MinMarginFamily => "min_margin_family".into(),
            Duration => "duration_s".into(),
            PathSamples => "path_samples".into(),
            Length => "length_m".into(),
            Rotation => "rotation_rad".into(),
            StartJoint(j) => format!("start_q{}", j + 1),
            StartPosition(k) => format!("start_{}", AXES[k]),
            EndPosition(k) => format!("end_{}", AXES[k]),
        }
    }

    /// The kind of the column's values (the frame's types are checked against these in the
    /// tests).
    pub fn kind(self) -> ColumnKind {
        use PathColumn::*;
        match self {
            Path | Jumps | BranchChanges | PathSamples => ColumnKind::U32,
            Strategy | Error | MinMarginFamily => ColumnKind::Str,
            Planned => ColumnKind::Bool,
            LargestJointStep | LargestJump | Travel | SelectionTravel | MinMargin | Duration
            | Length | Rotation | StartJoint(_) | StartPosition(_) | EndPosition(_) => {
                ColumnKind::F64
            }
        }
    }
}
