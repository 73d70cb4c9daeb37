use std::fs::File;

use polars::prelude::*;
use urkin_export::{COLUMNS, ExportError, Format, TableRow, read_table};

use crate::common;

/// Every float of a row as bits, so -0.0 and 0.0 (equal as floats) would differ.
fn bits(row: &TableRow) -> Vec<u64> {
    let mut v = vec![row.t];
    v.extend(row.q);
    v.extend(row.qd);
    v.extend(row.qdd);
    v.extend(row.position);
    v.extend(row.orientation);
    v.into_iter().map(f64::to_bits).collect()
}

fn expected_rows() -> (Vec<TableRow>, urkin_planner::trajectory::Trajectory) {
    let model = common::model();
    let trajectory = common::trajectory(&model);
    let rows = trajectory
        .samples
        .iter()
        .map(TableRow::from_sample)
        .collect();
    (rows, trajectory)
}

fn write(format: Format, name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let model = common::model();
    common::write_in_temp_dir(&model, &common::trajectory(&model), format, name)
}

#[test]
fn csv_reads_back_bit_exact() {
    let (_dir, path) = write(Format::Csv, "traj.csv");
    let (expected, trajectory) = expected_rows();
    let rows = read_table(&path).unwrap();
    assert_eq!(rows.len(), common::SAMPLES);
    // Exact: polars writes the shortest round-trip representation of each f64.
    for (k, (got, want)) in rows.iter().zip(&expected).enumerate() {
        assert_eq!(got, want, "row {k}");
        assert_eq!(bits(got), bits(want), "row {k}");
        assert_eq!(got.tcp(), trajectory.samples[k].tcp, "row {k}");
    }

    let text = std::fs::read_to_string(&path).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header, COLUMNS.join(","));
    assert_eq!(text.lines().count(), common::SAMPLES + 1);

    // An independent read with type inference: every column but slot is Float64, slot Int64.
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(None)
        .try_into_reader_with_file_path(Some(path.clone()))
        .unwrap()
        .finish()
        .unwrap();
    let names: Vec<&str> = df.get_column_names().iter().map(|n| n.as_str()).collect();
    assert_eq!(names, COLUMNS);
    for c in df.columns() {
        let want = if c.name().as_str() == "slot" {
            DataType::Int64
        } else {
            DataType::Float64
        };
        assert_eq!(c.dtype(), &want, "{}", c.name());
    }
}

#[test]
fn csv_longer_than_a_write_batch_reads_back_bit_exact_with_one_header() {
    // The CSV is written in batches of 65,536 rows: this one spans three.
    let n = 2 * 65_536 + 7;
    let model = common::model();
    let trajectory = common::trajectory_of(&model, n);
    let (_dir, path) = common::write_in_temp_dir(&model, &trajectory, Format::Csv, "long.csv");
    let rows = read_table(&path).unwrap();
    assert_eq!(rows.len(), n);
    for (k, (got, sample)) in rows.iter().zip(&trajectory.samples).enumerate() {
        assert_eq!(bits(got), bits(&TableRow::from_sample(sample)), "row {k}");
        assert_eq!(got.slot as usize, sample.slot, "row {k}");
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let header = COLUMNS.join(",");
    assert_eq!(text.lines().filter(|l| *l == header).count(), 1);
    assert_eq!(text.lines().count(), n + 1);
}

#[test]
fn parquet_reads_back_exact_with_declared_dtypes() {
    let (_dir, path) = write(Format::Parquet, "traj.parquet");
    let (expected, _) = expected_rows();
    assert_eq!(read_table(&path).unwrap(), expected);

    let df = ParquetReader::new(File::open(&path).unwrap())
        .finish()
        .unwrap();
    assert_eq!(df.height(), common::SAMPLES);
    let names: Vec<&str> = df.get_column_names().iter().map(|n| n.as_str()).collect();
    assert_eq!(names, COLUMNS);
    for c in df.columns() {
        let want = if c.name().as_str() == "slot" {
            DataType::UInt32
        } else {
            DataType::Float64
        };
        assert_eq!(c.dtype(), &want, "{}", c.name());
    }
    let slots: Vec<u32> = df
        .column("slot")
        .unwrap()
        .u32()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(&slots[..3], &[0, 0, 0]);
    assert_eq!(slots[150], 1);
    assert_eq!(slots[300], 3);
}

#[test]
fn read_table_rejects_other_files_and_layouts() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("x.mcap");
    std::fs::write(&other, b"").unwrap();
    assert!(matches!(
        read_table(&other),
        Err(ExportError::NotATable { .. })
    ));

    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "t,q1\n0.0,1.0\n").unwrap();
    let err = read_table(&bad).unwrap_err();
    assert!(matches!(err, ExportError::TableLayout { .. }), "{err}");

    let missing = dir.path().join("missing.csv");
    assert!(read_table(&missing).is_err());
}
