//! Joining the shards of a sharded run into the files an unsharded run writes.
//!
//! `merge` reads every `run.shard-K-of-N.json` in a directory, checks that all `N` shards of the
//! same experiment text are there with contiguous sample ranges, streams each sweep's parts in
//! order into `<sweep>.parquet` (re-cut into the same row groups as an unsharded run, so the
//! file is the same), adds up the counts, and writes `summary.md` and `run.json`. The shard files
//! are left in place.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use polars::prelude::*;

use crate::error::{AnalysisError, Result};
use crate::run::{RunManifest, RunOutput, finish_run, record_tables};
use crate::sample::sweep_schema;
use crate::summary::SweepSummary;
use crate::sweep::{Shard, SweepRecord, parquet_writer};

fn bad(message: String) -> AnalysisError {
    AnalysisError::Experiment(message)
}

fn read_manifest(path: &Path) -> Result<RunManifest> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| bad(format!("{}: not a run manifest: {e}", path.display())))
}

/// The shard manifests of `dir`, ordered by shard number, after checking they form one run.
pub fn shard_manifests(dir: &Path) -> Result<Vec<RunManifest>> {
    let entries = std::fs::read_dir(dir).map_err(|e| AnalysisError::io(dir, e))?;
    let mut manifests = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| AnalysisError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("run.shard-") && name.ends_with(".json") {
            manifests.push(read_manifest(&entry.path())?);
        }
    }
    if manifests.is_empty() {
        return Err(bad(format!(
            "{}: no shard manifests (run.shard-K-of-N.json) to merge",
            dir.display()
        )));
    }
    manifests.sort_by_key(|m| m.shard.index);
    let first = &manifests[0];
    let count = first.shard.count;
    for m in &manifests {
        if m.experiment_hash != first.experiment_hash || m.shard.count != count {
            return Err(bad(format!(
                "{}: shard {}/{} comes from a different run than shard {}/{} (experiment text or \
                 shard count differs)",
                dir.display(),
                m.shard.index,
                m.shard.count,
                first.shard.index,
                count
            )));
        }
    }
    let present: Vec<u32> = manifests.iter().map(|m| m.shard.index).collect();
    let missing: Vec<String> = (1..=count)
        .filter(|k| !present.contains(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() || present.len() != count as usize {
        return Err(bad(format!(
            "{}: shards of {count} missing or repeated (missing: {})",
            dir.display(),
            if missing.is_empty() {
                "none".into()
            } else {
                missing.join(", ")
            }
        )));
    }
    Ok(manifests)
}

fn read_slice(path: &Path, offset: usize, len: usize) -> Result<DataFrame> {
    let file = File::open(path).map_err(|e| AnalysisError::io(path, e))?;
    ParquetReader::new(file)
        .with_slice(Some((offset, len)))
        .finish()
        .map_err(|e| AnalysisError::polars(format!("reading {}", path.display()), e))
}

fn merge_sweep(dir: &Path, parts: &[&SweepRecord]) -> Result<SweepRecord> {
    let first = parts[0];
    let mut expected = 0;
    for p in parts {
        if p.range.0 != expected || p.total_samples != first.total_samples {
            return Err(bad(format!(
                "sweep {}: shard {} covers samples {:?}, expected to start at {expected}",
                first.sweep, p.shard.index, p.range
            )));
        }
        expected = p.range.1;
    }
    if expected != first.total_samples {
        return Err(bad(format!(
            "sweep {}: the shards cover {expected} of {} samples",
            first.sweep, first.total_samples
        )));
    }
    let name = format!("{}.parquet", first.sweep);
    let path = dir.join(&name);
    let chunk = first.chunk_rows;
    let schema = sweep_schema();
    let mut summary = SweepSummary::default();
    urkin_export::write_atomic_with(
        &path,
        |p, e| AnalysisError::io(p, e),
        |file| {
            let mut buffered = BufWriter::with_capacity(1 << 20, file);
            let mut writer = parquet_writer(&mut buffered, &schema)?;
            let mut pending: Option<DataFrame> = None;
            let mut emit = |frame: &DataFrame| -> Result<()> {
                let frame = frame
                    .clone()
                    .select(schema.iter_names().cloned())
                    .map_err(|e| {
                        AnalysisError::polars(format!("sweep {}: shard schema", first.sweep), e)
                    })?;
                let mut frame = frame;
                frame.rechunk_mut();
                writer
                    .write_batch(&frame)
                    .map_err(|e| AnalysisError::polars("writing a row group", e))
            };
            for p in parts {
                let part = dir.join(&p.file);
                let rows = (p.range.1 - p.range.0) as usize;
                let mut offset = 0;
                while offset < rows {
                    let need = chunk - pending.as_ref().map_or(0, DataFrame::height);
                    let take = need.min(rows - offset);
                    let slice = read_slice(&part, offset, take)?;
                    if slice.height() != take {
                        return Err(bad(format!(
                            "{}: expected {take} rows at {offset}, found {}",
                            part.display(),
                            slice.height()
                        )));
                    }
                    offset += take;
                    let joined = match pending.take() {
                        Some(mut acc) => {
                            acc.vstack_mut(&slice).map_err(|e| {
                                AnalysisError::polars(format!("{}: schema", part.display()), e)
                            })?;
                            acc
                        }
                        None => slice,
                    };
                    if joined.height() == chunk {
                        summary.add_frame(&joined)?;
                        emit(&joined)?;
                    } else {
                        pending = Some(joined);
                    }
                }
            }
            if let Some(rest) = pending {
                summary.add_frame(&rest)?;
                emit(&rest)?;
            }
            writer
                .finish()
                .map_err(|e| AnalysisError::polars("finishing the Parquet file", e))?;
            buffered.flush().map_err(|e| AnalysisError::io(&path, e))
        },
    )?;
    let mut added = SweepSummary::default();
    for p in parts {
        added.merge(&p.summary);
    }
    if added != summary {
        return Err(bad(format!(
            "sweep {}: the shard files do not hold the rows their manifests count (a shard file \
             was changed or truncated)",
            first.sweep
        )));
    }
    Ok(SweepRecord {
        sweep: first.sweep.clone(),
        file: name.into(),
        shard: Shard::WHOLE,
        range: (0, first.total_samples),
        total_samples: first.total_samples,
        chunk_rows: chunk,
        experiment_hash: first.experiment_hash,
        summary,
    })
}

/// Merges the shards in `dir` (see the module docs).
pub fn merge_shards(dir: &Path) -> Result<RunOutput> {
    let manifests = shard_manifests(dir)?;
    let first = &manifests[0];
    let text_path = dir.join("experiment.toml");
    let text = std::fs::read_to_string(&text_path).map_err(|e| AnalysisError::io(&text_path, e))?;
    if crate::experiment::fingerprint(&text) != first.experiment_hash {
        return Err(bad(format!(
            "{}: does not match the shards' experiment fingerprint",
            text_path.display()
        )));
    }
    let mut records = Vec::new();
    let mut files = Vec::new();
    for (i, sweep) in first.sweeps.iter().enumerate() {
        let parts: Vec<&SweepRecord> = manifests
            .iter()
            .map(|m| {
                m.sweeps
                    .get(i)
                    .filter(|r| r.sweep == sweep.sweep)
                    .ok_or_else(|| {
                        bad(format!(
                            "shard {} has no record of sweep {}",
                            m.shard.index, sweep.sweep
                        ))
                    })
            })
            .collect::<Result<_>>()?;
        let record = merge_sweep(dir, &parts)?;
        files.push(record.file.clone());
        records.push(record);
    }
    let mut tables = record_tables(&records);
    let paths_file = manifests.iter().find_map(|m| m.paths_file.clone());
    if let Some(p) = &paths_file {
        let path = dir.join(p);
        let file = File::open(&path).map_err(|e| AnalysisError::io(&path, e))?;
        let frame = ParquetReader::new(file)
            .finish()
            .map_err(|e| AnalysisError::polars(format!("reading {}", path.display()), e))?;
        tables.extend(crate::paths::path_summary(&frame)?.tables);
    }
    let manifest = RunManifest {
        shard: Shard::WHOLE,
        sweeps: records,
        paths_file,
        ..first.clone()
    };
    finish_run(dir, "", &text, manifest, tables, files)
}
