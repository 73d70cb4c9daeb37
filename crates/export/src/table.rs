//! CSV and Parquet tables through polars: one row per sample.

use std::fs::File;
use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use polars::prelude::*;
use urkin_kinematics::Joints;
use urkin_planner::trajectory::{TimedSample, Trajectory};

use crate::Format;
use crate::error::ExportError;

/// The table's columns, in order: time (s); joint positions (rad), velocities (rad/s) and
/// accelerations (rad/s^2); TCP position in the world frame (m); TCP orientation as a unit
/// quaternion, scalar first; the IK slot (u32).
///
/// Every column is Float64 except `slot`, which Parquet stores as UInt32 (CSV has no types; a
/// reader inferring them sees an integer column).
pub const COLUMNS: [&str; 27] = [
    "t", "q1", "q2", "q3", "q4", "q5", "q6", "qd1", "qd2", "qd3", "qd4", "qd5", "qd6", "qdd1",
    "qdd2", "qdd3", "qdd4", "qdd5", "qdd6", "x", "y", "z", "qw", "qx", "qy", "qz", "slot",
];

const SLOT_COLUMN: usize = 26;

/// One table row: the numbers of a [`TimedSample`] as the table stores them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableRow {
    /// Time since the start (s).
    pub t: f64,
    /// Joint positions (rad).
    pub q: Joints,
    /// Joint velocities (rad/s).
    pub qd: Joints,
    /// Joint accelerations (rad/s^2).
    pub qdd: Joints,
    /// TCP position in the world frame `[x, y, z]` (m).
    pub position: [f64; 3],
    /// TCP orientation `[w, x, y, z]`, the quaternion stored in the sample (sign included).
    pub orientation: [f64; 4],
    /// The IK slot (branch).
    pub slot: u32,
}

impl TableRow {
    /// The row a sample is written as. Slots beyond u32 saturate; exports reject them earlier.
    pub fn from_sample(sample: &TimedSample) -> Self {
        let p = sample.tcp.translation.vector;
        let r = sample.tcp.rotation;
        TableRow {
            t: sample.t,
            q: sample.q,
            qd: sample.qd,
            qdd: sample.qdd,
            position: [p.x, p.y, p.z],
            orientation: [r.w, r.i, r.j, r.k],
            slot: u32::try_from(sample.slot).unwrap_or(u32::MAX),
        }
    }

    /// The TCP pose. The stored quaternion is used as is (not renormalised), so a row read back
    /// reproduces the exported pose bit for bit.
    pub fn tcp(&self) -> Isometry3<f64> {
        let [w, x, y, z] = self.orientation;
        Isometry3::from_parts(
            Translation3::new(self.position[0], self.position[1], self.position[2]),
            UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z)),
        )
    }

    /// The row's float values in [`COLUMNS`] order (all but `slot`).
    fn floats(&self) -> [f64; 26] {
        let mut v = [0.0; 26];
        v[0] = self.t;
        v[1..7].copy_from_slice(&self.q);
        v[7..13].copy_from_slice(&self.qd);
        v[13..19].copy_from_slice(&self.qdd);
        v[19..22].copy_from_slice(&self.position);
        v[22..26].copy_from_slice(&self.orientation);
        v
    }

    fn from_floats(v: &[f64; 26], slot: u32) -> Self {
        let six = |start: usize| -> Joints { std::array::from_fn(|j| v[start + j]) };
        TableRow {
            t: v[0],
            q: six(1),
            qd: six(7),
            qdd: six(13),
            position: [v[19], v[20], v[21]],
            orientation: [v[22], v[23], v[24], v[25]],
            slot,
        }
    }
}

/// Rows per batch of a CSV export: the table is built and written a batch at a time, so that a
/// long trajectory is not held a second time as a whole table.
const CSV_BATCH_ROWS: usize = 65_536;

/// The table of `samples`, filled column by column in one pass.
fn frame(samples: &[TimedSample]) -> Result<DataFrame, ExportError> {
    let n = samples.len();
    let mut floats: [Vec<f64>; SLOT_COLUMN] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut slots: Vec<u32> = Vec::with_capacity(n);
    for sample in samples {
        let row = TableRow::from_sample(sample);
        for (column, value) in floats.iter_mut().zip(row.floats()) {
            column.push(value);
        }
        slots.push(row.slot);
    }
    let mut columns: Vec<Column> = Vec::with_capacity(COLUMNS.len());
    for (name, values) in COLUMNS[..SLOT_COLUMN].iter().zip(floats) {
        columns.push(Column::new((*name).into(), values));
    }
    columns.push(Column::new(COLUMNS[SLOT_COLUMN].into(), slots));
    Ok(DataFrame::new(n, columns)?)
}

pub(crate) fn write_csv(file: &mut File, trajectory: &Trajectory) -> Result<(), ExportError> {
    let schema = frame(&[])?.schema().clone();
    // The default float format is the shortest string that parses back to the same f64, so the
    // table round-trips exactly; a fixed precision would lose bits.
    let mut writer = CsvWriter::new(file).include_header(true).batched(&schema)?;
    for batch in trajectory.samples.chunks(CSV_BATCH_ROWS) {
        writer.write_batch(&frame(batch)?)?;
    }
    writer.finish()?;
    Ok(())
}

pub(crate) fn write_parquet(file: &mut File, trajectory: &Trajectory) -> Result<(), ExportError> {
    // One table: polars splits it into row groups by its whole height, so batches would give
    // other row groups (and other bytes).
    let mut df = frame(&trajectory.samples)?;
    ParquetWriter::new(file)
        .with_compression(ParquetCompression::Zstd(None))
        .finish(&mut df)?;
    Ok(())
}

/// Reads a CSV or Parquet table (told by the extension) written by this crate, or any table
/// with the [`COLUMNS`] in that order.
///
/// Integer-valued float columns and an integer `slot` of any width are accepted (a CSV reader
/// infers types from the text); nulls, missing, extra or reordered columns are errors.
pub fn read_table(path: &Path) -> Result<Vec<TableRow>, ExportError> {
    let df = match Format::from_path(path) {
        Some(Format::Csv) => CsvReadOptions::default()
            .with_has_header(true)
            // Scan every row before choosing types, so a column is never typed from a prefix.
            .with_infer_schema_length(None)
            .try_into_reader_with_file_path(Some(path.to_path_buf()))?
            .finish()?,
        Some(Format::Parquet) => {
            let file = File::open(path).map_err(|e| ExportError::io(path, e))?;
            ParquetReader::new(file).finish()?
        }
        _ => {
            return Err(ExportError::NotATable {
                path: path.to_path_buf(),
            });
        }
    };
    rows_of(&df, path)
}

fn rows_of(df: &DataFrame, path: &Path) -> Result<Vec<TableRow>, ExportError> {
    let layout = |reason: String| ExportError::TableLayout {
        path: path.to_path_buf(),
        reason,
    };
    let names: Vec<&str> = df.get_column_names().iter().map(|n| n.as_str()).collect();
    if names != COLUMNS {
        return Err(layout(format!(
            "columns are [{}], expected [{}]",
            names.join(", "),
            COLUMNS.join(", ")
        )));
    }
    let height = df.height();
    let mut floats = vec![[0.0f64; 26]; height];
    for (c, name) in COLUMNS[..SLOT_COLUMN].iter().enumerate() {
        let column = df.column(name)?;
        if column.null_count() > 0 {
            return Err(layout(format!("column {name} has missing values")));
        }
        let cast = column
            .strict_cast(&DataType::Float64)
            .map_err(|e| layout(format!("column {name} is not numeric: {e}")))?;
        for (k, v) in cast.f64()?.into_no_null_iter().enumerate() {
            floats[k][c] = v;
        }
    }
    let slot_column = df.column(COLUMNS[SLOT_COLUMN])?;
    if slot_column.null_count() > 0 {
        return Err(layout("column slot has missing values".into()));
    }
    if !slot_column.dtype().is_integer() {
        return Err(layout(format!(
            "column slot has type {}, expected an integer",
            slot_column.dtype()
        )));
    }
    let slots = slot_column
        .strict_cast(&DataType::UInt32)
        .map_err(|e| layout(format!("column slot does not fit u32: {e}")))?;
    Ok(floats
        .iter()
        .zip(slots.u32()?.into_no_null_iter())
        .map(|(v, slot)| TableRow::from_floats(v, slot))
        .collect())
}
