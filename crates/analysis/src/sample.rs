//! One sample's row: IK slots, singularity margins, both algorithms' choices; and how each
//! column of the sweep files ([`crate::schema::SweepColumn`]) is read off the rows.

use polars::prelude::*;
use polars_arrow::bitmap::Bitmap;
use urkin_kinematics::FlangeFrame;
use urkin_kinematics::{
    Family, IkSolutions, Joints, Margins, RobotModel, SLOT_COUNT, Selected, SlotStatus,
    SolverSettings, WeightedDistance, algorithm2, joint_distance, least_motion,
};

use crate::error::{AnalysisError, Result};
use crate::region::SamplePoint;
use crate::schema::{Alg, ColumnKind, SweepColumn};

// Where the reports' data notes have always pointed readers.
pub use crate::schema::{sweep_columns, sweep_schema};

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
        let (m, det_j) = Margins::with_det(model, &q);
        det[slot] = Some(det_j);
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
    let alg1 = least_motion(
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
    let mut trace = String::with_capacity(3 * outcome.trace().len());
    for state in outcome.trace() {
        if !trace.is_empty() {
            trace.push(' ');
        }
        push_decimal(&mut trace, state.number());
    }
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
        alg2_trace_len: outcome.trace().len() as u32,
        alg2_trace: trace,
        alg2_angles_computed: outcome.angles_computed() as u32,
        agree,
    }
}

/// Appends `n` in decimal (`format!` costs more than the rest of a sample's trace).
fn push_decimal(text: &mut String, n: u8) {
    if n >= 100 {
        text.push(char::from(b'0' + n / 100));
    }
    if n >= 10 {
        text.push(char::from(b'0' + n / 10 % 10));
    }
    text.push(char::from(b'0' + n % 10));
}

/// The choice of the algorithm a column describes.
fn pick(alg: Alg, r: &SampleRow) -> Option<Selected> {
    match alg {
        Alg::One => r.alg1,
        Alg::Two => r.alg2,
    }
}

impl SweepColumn {
    /// The kind of the values [`SweepColumn::visit`] hands out for this column.
    pub(crate) fn kind_of_values(self) -> ColumnKind {
        let mut kind = KindOf(ColumnKind::U64);
        self.visit(&mut kind);
        kind.0
    }

    /// Hands `visitor` this column's reader of a row, by the kind of its values. The schema, the
    /// storage and the values of a column all come from this one match.
    fn visit<V: ColumnVisitor>(self, visitor: &mut V) {
        use SweepColumn::*;
        match self {
            Sample => visitor.unsigned(|r| r.point.sample),
            PositionId => visitor.unsigned(|r| r.point.position_id),
            OrientationId => visitor.count(|r| Some(r.point.orientation_id)),
            Grid(a) => visitor.count(move |r| Some(r.point.grid[a] as u32)),
            Coordinate(a) => visitor.real(move |r| Some(r.point.coordinates[a])),
            Position(a) => visitor.real(move |r| Some(r.point.pose.translation.vector[a])),
            Quaternion(a) => visitor.real(move |r| {
                let q = r.point.pose.rotation;
                Some([q.w, q.i, q.j, q.k][a])
            }),
            Reachable => visitor.flag(|r| r.reachable),
            ValidCount => visitor.count(|r| Some(r.valid_count)),
            Status(s) => visitor.label(move |r| Some(r.statuses[s].name())),
            Det(s) => visitor.real(move |r| r.det[s]),
            Margin(f, s) => {
                visitor.real(move |r| r.margins[s].map(|m| [m.wrist, m.elbow, m.shoulder][f]))
            }
            MinMargin => visitor.real(|r| r.min_margin.map(|m| m.1)),
            MinMarginFamily => visitor.label(|r| r.min_margin.map(|m| m.0.name())),
            MinFamilyMargin(f) => visitor.real(move |r| r.min_family_margin[f]),
            Slot(alg) => visitor.count(move |r| pick(alg, r).map(|s| s.slot as u32)),
            Joint(alg, j) => visitor.real(move |r| pick(alg, r).map(|s| s.joints[j])),
            Diff(alg) => visitor.real(move |r| match alg {
                Alg::One => r.alg1_diff,
                Alg::Two => r.alg2_diff,
            }),
            Trace => visitor.text(|r| r.alg2_trace.as_str()),
            TraceLen => visitor.count(|r| Some(r.alg2_trace_len)),
            AnglesComputed(alg) => visitor.count(move |r| {
                Some(match alg {
                    Alg::One => r.alg1_angles_computed,
                    Alg::Two => r.alg2_angles_computed,
                })
            }),
            Agree => visitor.flag(|r| r.agree),
        }
    }
}

/// Receives a column's reader of a row ([`SweepColumn::visit`]); one method per stored kind.
trait ColumnVisitor {
    /// UInt64, never null.
    fn unsigned(&mut self, value: impl Fn(&SampleRow) -> u64);
    /// UInt32, null where `None`.
    fn count(&mut self, value: impl Fn(&SampleRow) -> Option<u32>);
    /// Float64, null where `None`.
    fn real(&mut self, value: impl Fn(&SampleRow) -> Option<f64>);
    /// Boolean, never null.
    fn flag(&mut self, value: impl Fn(&SampleRow) -> bool);
    /// A name from a fixed set, null where `None`.
    fn label(&mut self, value: impl Fn(&SampleRow) -> Option<&'static str>);
    /// Free text, never null.
    fn text(&mut self, value: impl Fn(&SampleRow) -> &str);
}

/// Finds a column's [`ColumnKind`].
struct KindOf(ColumnKind);

impl ColumnVisitor for KindOf {
    fn unsigned(&mut self, _: impl Fn(&SampleRow) -> u64) {
        self.0 = ColumnKind::U64;
    }
    fn count(&mut self, _: impl Fn(&SampleRow) -> Option<u32>) {
        self.0 = ColumnKind::U32;
    }
    fn real(&mut self, _: impl Fn(&SampleRow) -> Option<f64>) {
        self.0 = ColumnKind::F64;
    }
    fn flag(&mut self, _: impl Fn(&SampleRow) -> bool) {
        self.0 = ColumnKind::Bool;
    }
    fn label(&mut self, _: impl Fn(&SampleRow) -> Option<&'static str>) {
        self.0 = ColumnKind::Str;
    }
    fn text(&mut self, _: impl Fn(&SampleRow) -> &str) {
        self.0 = ColumnKind::Str;
    }
}

/// One column of a run of rows: the values, and for nullable kinds which are present (a null's
/// value is the type's zero, as polars stores it).
enum ColumnValues {
    Unsigned(Vec<u64>),
    Count(Vec<u32>, Vec<bool>),
    Real(Vec<f64>, Vec<bool>),
    Flag(Vec<bool>),
    Label(Vec<Option<&'static str>>),
    Text(Vec<String>),
}

/// The rows of one block within a [`ColumnValues`].
enum BlockValues<'a> {
    Unsigned(&'a mut [u64]),
    Count(&'a mut [u32], &'a mut [bool]),
    Real(&'a mut [f64], &'a mut [bool]),
    Flag(&'a mut [bool]),
    Label(&'a mut [Option<&'static str>]),
    Text(&'a mut [String]),
}

/// Allocates each column's storage for `rows` rows.
struct Allocate {
    rows: usize,
    columns: Vec<ColumnValues>,
}

impl ColumnVisitor for Allocate {
    fn unsigned(&mut self, _: impl Fn(&SampleRow) -> u64) {
        self.columns
            .push(ColumnValues::Unsigned(vec![0; self.rows]));
    }
    fn count(&mut self, _: impl Fn(&SampleRow) -> Option<u32>) {
        let n = self.rows;
        self.columns
            .push(ColumnValues::Count(vec![0; n], vec![false; n]));
    }
    fn real(&mut self, _: impl Fn(&SampleRow) -> Option<f64>) {
        let n = self.rows;
        self.columns
            .push(ColumnValues::Real(vec![0.0; n], vec![false; n]));
    }
    fn flag(&mut self, _: impl Fn(&SampleRow) -> bool) {
        self.columns
            .push(ColumnValues::Flag(vec![false; self.rows]));
    }
    fn label(&mut self, _: impl Fn(&SampleRow) -> Option<&'static str>) {
        self.columns
            .push(ColumnValues::Label(vec![None; self.rows]));
    }
    fn text(&mut self, _: impl Fn(&SampleRow) -> &str) {
        self.columns
            .push(ColumnValues::Text(vec![String::new(); self.rows]));
    }
}

/// Writes one block's rows into its share of every column, in column order.
struct Fill<'r, 'a> {
    rows: &'r [SampleRow],
    columns: std::vec::IntoIter<BlockValues<'a>>,
    /// Set if a column's storage is not of its reader's kind (cannot happen: both come from
    /// [`SweepColumn::visit`]); reported instead of writing a wrong column.
    mismatch: bool,
}

impl Fill<'_, '_> {
    fn nullable<T: Default>(
        &self,
        values: &mut [T],
        present: &mut [bool],
        value: impl Fn(&SampleRow) -> Option<T>,
    ) {
        for ((out, ok), row) in values.iter_mut().zip(present.iter_mut()).zip(self.rows) {
            let v = value(row);
            *ok = v.is_some();
            *out = v.unwrap_or_default();
        }
    }
}

fn put<T>(out: &mut [T], rows: &[SampleRow], value: impl Fn(&SampleRow) -> T) {
    for (out, row) in out.iter_mut().zip(rows) {
        *out = value(row);
    }
}

impl ColumnVisitor for Fill<'_, '_> {
    fn unsigned(&mut self, value: impl Fn(&SampleRow) -> u64) {
        match self.columns.next() {
            Some(BlockValues::Unsigned(out)) => put(out, self.rows, value),
            _ => self.mismatch = true,
        }
    }
    fn count(&mut self, value: impl Fn(&SampleRow) -> Option<u32>) {
        match self.columns.next() {
            Some(BlockValues::Count(out, present)) => self.nullable(out, present, value),
            _ => self.mismatch = true,
        }
    }
    fn real(&mut self, value: impl Fn(&SampleRow) -> Option<f64>) {
        match self.columns.next() {
            Some(BlockValues::Real(out, present)) => self.nullable(out, present, value),
            _ => self.mismatch = true,
        }
    }
    fn flag(&mut self, value: impl Fn(&SampleRow) -> bool) {
        match self.columns.next() {
            Some(BlockValues::Flag(out)) => put(out, self.rows, value),
            _ => self.mismatch = true,
        }
    }
    fn label(&mut self, value: impl Fn(&SampleRow) -> Option<&'static str>) {
        match self.columns.next() {
            Some(BlockValues::Label(out)) => put(out, self.rows, value),
            _ => self.mismatch = true,
        }
    }
    fn text(&mut self, value: impl Fn(&SampleRow) -> &str) {
        match self.columns.next() {
            Some(BlockValues::Text(out)) => {
                for (out, row) in out.iter_mut().zip(self.rows) {
                    out.push_str(value(row));
                }
            }
            _ => self.mismatch = true,
        }
    }
}

impl ColumnValues {
    /// Cuts the storage into consecutive blocks of `block` rows.
    fn blocks(&mut self, block: usize) -> Vec<BlockValues<'_>> {
        match self {
            ColumnValues::Unsigned(v) => v.chunks_mut(block).map(BlockValues::Unsigned).collect(),
            ColumnValues::Count(v, p) => (v.chunks_mut(block).zip(p.chunks_mut(block)))
                .map(|(v, p)| BlockValues::Count(v, p))
                .collect(),
            ColumnValues::Real(v, p) => (v.chunks_mut(block).zip(p.chunks_mut(block)))
                .map(|(v, p)| BlockValues::Real(v, p))
                .collect(),
            ColumnValues::Flag(v) => v.chunks_mut(block).map(BlockValues::Flag).collect(),
            ColumnValues::Label(v) => v.chunks_mut(block).map(BlockValues::Label).collect(),
            ColumnValues::Text(v) => v.chunks_mut(block).map(BlockValues::Text).collect(),
        }
    }

    /// The polars column, taking the values without a copy where polars allows it.
    fn into_column(self, name: &str) -> Column {
        let name = PlSmallStr::from(name);
        match self {
            ColumnValues::Unsigned(v) => UInt64Chunked::from_vec(name, v).into_column(),
            ColumnValues::Count(v, p) => {
                UInt32Chunked::from_vec_validity(name, v, validity(&p)).into_column()
            }
            ColumnValues::Real(v, p) => {
                Float64Chunked::from_vec_validity(name, v, validity(&p)).into_column()
            }
            ColumnValues::Flag(v) => Column::new(name, v),
            ColumnValues::Label(v) => Column::new(name, v),
            ColumnValues::Text(v) => {
                StringChunked::from_iter_values(name, v.iter().map(String::as_str)).into_column()
            }
        }
    }
}

/// The validity mask of `present`, or none if every value is present.
fn validity(present: &[bool]) -> Option<Bitmap> {
    if present.iter().all(|&p| p) {
        None
    } else {
        Some(present.iter().copied().collect())
    }
}

/// A run of rows stored column by column in [`SweepColumn::all`] order, filled block by block
/// (each block's rows are written while they are still in the worker's cache, instead of
/// every column reading through all rows of a chunk afterwards).
pub struct ColumnChunk {
    rows: usize,
    columns: Vec<ColumnValues>,
}

/// The share of a [`ColumnChunk`] that one block of rows fills ([`ColumnChunk::blocks`]).
pub struct ColumnBlock<'a> {
    rows: usize,
    columns: Vec<BlockValues<'a>>,
}

impl ColumnChunk {
    /// Storage for `rows` rows.
    pub fn new(rows: usize) -> Self {
        let mut allocate = Allocate {
            rows,
            columns: Vec::new(),
        };
        for spec in SweepColumn::all() {
            spec.visit(&mut allocate);
        }
        ColumnChunk {
            rows,
            columns: allocate.columns,
        }
    }

    /// The chunk cut into consecutive blocks of `block` rows (the last may be shorter), each to
    /// be filled by [`ColumnBlock::fill`], in any order and on any thread (a `block` of 0 is
    /// taken as 1).
    pub fn blocks(&mut self, block: usize) -> Vec<ColumnBlock<'_>> {
        let block = block.max(1);
        let count = self.rows.div_ceil(block);
        let mut blocks: Vec<ColumnBlock<'_>> = (0..count)
            .map(|b| ColumnBlock {
                rows: block.min(self.rows - b * block),
                columns: Vec::with_capacity(self.columns.len()),
            })
            .collect();
        for column in &mut self.columns {
            for (share, values) in blocks.iter_mut().zip(column.blocks(block)) {
                share.columns.push(values);
            }
        }
        blocks
    }

    /// The data frame with exactly the [`sweep_columns`] schema; columns are made in parallel
    /// on the current rayon pool.
    pub fn into_frame(self) -> Result<DataFrame> {
        use rayon::prelude::*;
        let columns: Vec<Column> = self
            .columns
            .into_par_iter()
            .zip(SweepColumn::all())
            // One task per column: their sizes differ a lot (see `crate::sweep::compute_range`).
            .with_max_len(1)
            .map(|(values, spec)| values.into_column(&spec.name()))
            .collect();
        DataFrame::new(self.rows, columns)
            .map_err(|e| AnalysisError::polars("building sweep rows", e))
    }
}

impl ColumnBlock<'_> {
    /// Rows in this block.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes `rows` (exactly [`Self::rows`] of them) into the block's share of every column.
    pub fn fill(self, rows: &[SampleRow]) -> Result<()> {
        if rows.len() != self.rows {
            return Err(AnalysisError::Experiment(format!(
                "a block of {} rows was given {} rows",
                self.rows,
                rows.len()
            )));
        }
        let mut fill = Fill {
            rows,
            columns: self.columns.into_iter(),
            mismatch: false,
        };
        for spec in SweepColumn::all() {
            spec.visit(&mut fill);
        }
        if fill.mismatch || fill.columns.next().is_some() {
            return Err(AnalysisError::Experiment(
                "internal error: the sweep's column storage does not match its schema".into(),
            ));
        }
        Ok(())
    }
}

/// The rows as a data frame with exactly the [`sweep_columns`] schema.
pub fn rows_frame(rows: &[SampleRow]) -> Result<DataFrame> {
    let mut chunk = ColumnChunk::new(rows.len());
    for block in chunk.blocks(rows.len()) {
        block.fill(rows)?;
    }
    chunk.into_frame()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Experiment;
    use crate::region::Sampler;
    use crate::sweep::{BLOCK, SweepContext, compute_range};
    use urkin_formats::parse_experiment;
    use urkin_kinematics::solve_flange;

    #[test]
    fn decimal_digits_are_those_of_display() {
        for n in 0..=u8::MAX {
            let mut text = String::from("x");
            push_decimal(&mut text, n);
            assert_eq!(text, format!("x{n}"));
        }
    }

    /// A small box sweep reaching beyond the arm, so that every nullable kind has nulls.
    fn blocks_experiment() -> Experiment {
        parse_experiment(
            r#"
name = "blocks"
robot = "ur5e"
previous = "ur-home"
[[sweep]]
name = "box"
region = { type = "box", min = [-0.9, -0.9, -0.1], max = [0.9, 0.9, 0.7], resolution = 0.15 }
orientations = { type = "random", count = 3, seed = 2 }
"#,
            |n| RobotModel::preset(n).map_err(|e| e.to_string()),
        )
        .unwrap()
    }

    /// The rows of the first sweep's `samples`, one by one with the scalar solver.
    fn scalar_rows(experiment: &Experiment, samples: std::ops::Range<u64>) -> Vec<SampleRow> {
        let model = &experiment.model;
        let sampler = Sampler::new(model, &experiment.sweeps[0].region);
        samples
            .map(|s| {
                let point = sampler.at(s).unwrap();
                let target = model.flange_target(&point.pose).unwrap();
                let solutions = solve_flange(model, &target, &experiment.settings);
                evaluate(
                    model,
                    &experiment.settings,
                    &experiment.previous,
                    &point,
                    &target,
                    &solutions,
                )
            })
            .collect()
    }

    /// The sweep's frame (blocks computed in parallel with the batched solver, each written
    /// into its share of the columns) holds, row for row, what the scalar solver and
    /// [`evaluate`] give sample by sample; every stored kind is checked against the rows
    /// themselves, nulls included.
    #[test]
    fn parallel_blocks_give_the_rows_of_the_scalar_solver_in_order() {
        let experiment = blocks_experiment();
        let ctx = SweepContext {
            model: &experiment.model,
            settings: &experiment.settings,
            previous: &experiment.previous,
        };
        let sweep = &experiment.sweeps[0];
        let sampler = Sampler::new(ctx.model, &sweep.region);
        // Several full blocks and a short one, starting off a block boundary.
        let (start, end) = (17, 17 + 3 * BLOCK as u64 + 101);
        assert!(end <= sweep.len());
        let rows = scalar_rows(&experiment, start..end);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let frame = pool
            .install(|| compute_range(&ctx, &sampler, start, end))
            .unwrap();
        assert!(frame.equals_missing(&rows_frame(&rows).unwrap()));
        assert_eq!(frame.schema().as_ref(), &sweep_schema());

        let column = |name: &str| frame.column(name).unwrap().as_materialized_series().clone();
        let samples: Vec<Option<u64>> = column("sample").u64().unwrap().iter().collect();
        let slots: Vec<Option<u32>> = column("alg1_slot").u32().unwrap().iter().collect();
        let dets: Vec<Option<f64>> = column("det_j_5").f64().unwrap().iter().collect();
        let agree: Vec<Option<bool>> = column("agree").bool().unwrap().iter().collect();
        let status = column("status_2");
        let family = column("min_margin_family");
        let trace = column("alg2_trace");
        let text = |s: &Series, i: usize| s.str().unwrap().get(i).map(str::to_owned);
        let mut nulls = [0usize; 3];
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(samples[i], Some(start + i as u64));
            assert_eq!(samples[i], Some(row.point.sample));
            assert_eq!(slots[i], row.alg1.map(|s| s.slot as u32), "row {i}");
            assert_eq!(
                dets[i].map(f64::to_bits),
                row.det[5].map(f64::to_bits),
                "row {i}"
            );
            assert_eq!(agree[i], Some(row.agree));
            assert_eq!(text(&status, i).as_deref(), Some(row.statuses[2].name()));
            let nearest = row.min_margin.map(|m| m.0.name());
            assert_eq!(text(&family, i).as_deref(), nearest, "row {i}");
            assert_eq!(text(&trace, i).as_deref(), Some(row.alg2_trace.as_str()));
            nulls[0] += usize::from(slots[i].is_none());
            nulls[1] += usize::from(dets[i].is_none());
            nulls[2] += usize::from(nearest.is_none());
        }
        // The region reaches outside the arm's reach, so every nullable kind has nulls here.
        assert!(nulls.iter().all(|&n| n > 0), "nulls per kind: {nulls:?}");
        assert!(rows.iter().any(|r| r.alg1.is_some() && r.det[5].is_some()));
    }

    #[test]
    fn a_block_given_the_wrong_number_of_rows_is_refused() {
        let mut chunk = ColumnChunk::new(10);
        let mut blocks = chunk.blocks(4);
        assert_eq!(
            blocks.iter().map(ColumnBlock::rows).collect::<Vec<_>>(),
            [4, 4, 2]
        );
        let last = blocks.pop().unwrap();
        let error = last.fill(&[]).unwrap_err().to_string();
        assert!(
            error.contains("a block of 2 rows was given 0 rows"),
            "{error}"
        );
    }

    #[test]
    fn blocks_of_zero_rows_are_taken_as_one_row() {
        let rows = scalar_rows(&blocks_experiment(), 0..3);
        let mut chunk = ColumnChunk::new(rows.len());
        let blocks = chunk.blocks(0);
        assert_eq!(
            blocks.iter().map(ColumnBlock::rows).collect::<Vec<_>>(),
            [1, 1, 1]
        );
        for (block, row) in blocks.into_iter().zip(rows.chunks(1)) {
            block.fill(row).unwrap();
        }
        let frame = chunk.into_frame().unwrap();
        assert!(frame.equals_missing(&rows_frame(&rows).unwrap()));
        assert_eq!(rows_frame(&[]).unwrap().height(), 0);
    }
}
