//! Joining the shards of a sharded run into the files an unsharded run writes.
//!
//! `merge` reads every `run.shard-K-of-N.json` in a directory, checks that all `N` shards of the
//! same experiment text are there with contiguous sample ranges, streams each sweep's parts in
//! order into `<sweep>.parquet` (re-cut into the same row groups and part files as an unsharded
//! run, so the files are the same), adds up the counts, and writes `summary.md` and `run.json`. The shard files
//! are left in place.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::error::{AnalysisError, Result};
use crate::parts::{RowGroupEncoder, StagedParts, part_sizes, stage_parts_syncing};
use crate::run::{RunManifest, RunOutput, finish_run, record_tables, remove_stale_sweep_files};
use crate::schema::{SweepColumn, sweep_schema};
use crate::summary::SweepSummary;
use crate::sweep::{Shard, SweepRecord};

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

fn merge_sweep(dir: &Path, parts: &[&SweepRecord]) -> Result<(SweepRecord, StagedParts)> {
    let first = parts[0];
    let mut expected = 0;
    for p in parts {
        let file = format!("run.shard-{}-of-{}.json", p.shard.index, p.shard.count);
        if p.chunk_rows == 0 || p.part_rows == 0 || p.part_rows % p.chunk_rows != 0 {
            return Err(bad(format!(
                "{file}: sweep {}: chunk size {} and part size {} must be positive, the part a \
                 multiple of the chunk",
                first.sweep, p.chunk_rows, p.part_rows
            )));
        }
        if (p.chunk_rows, p.part_rows) != (first.chunk_rows, first.part_rows) {
            return Err(bad(format!(
                "{file}: sweep {}: chunk and part sizes {} and {} differ from shard {}'s {} and {}",
                first.sweep,
                p.chunk_rows,
                p.part_rows,
                first.shard.index,
                first.chunk_rows,
                first.part_rows
            )));
        }
        if p.range.0 != expected || p.range.1 < p.range.0 || p.total_samples != first.total_samples
        {
            return Err(bad(format!(
                "{file}: sweep {} covers samples {:?}, expected a range starting at {expected}",
                first.sweep, p.range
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
    let mut sources: Vec<(PathBuf, u64)> = Vec::new();
    for p in parts {
        let sizes = part_sizes(p.range.1 - p.range.0, p.part_rows);
        if sizes.len() != p.files.len() {
            return Err(bad(format!(
                "sweep {}: shard {} lists {} files for {} samples in parts of {} rows",
                first.sweep,
                p.shard.index,
                p.files.len(),
                p.range.1 - p.range.0,
                p.part_rows
            )));
        }
        for f in &p.files {
            plain_file_name(f)?;
        }
        sources.extend(p.files.iter().map(|f| dir.join(f)).zip(sizes));
    }
    let chunk = first.chunk_rows;
    let schema = sweep_schema();
    let encoder = RowGroupEncoder::new(&schema)?;
    let mut summary = SweepSummary::default();
    let mut source = 0;
    let mut offset = 0u64;
    let mut next_sample = 0u64;
    let staged = stage_parts_syncing(
        dir,
        &first.sweep,
        first.total_samples,
        first.part_rows,
        &encoder,
        None,
        || {
            // Re-cut the shards' rows into the row groups of an unsharded run.
            let mut acc: Option<DataFrame> = None;
            while acc.as_ref().map_or(0, DataFrame::height) < chunk && source < sources.len() {
                let (path, rows) = &sources[source];
                let need = chunk - acc.as_ref().map_or(0, DataFrame::height);
                let take = (need as u64).min(rows - offset);
                let slice = read_slice(path, offset as usize, take as usize)?;
                if slice.height() as u64 != take {
                    return Err(bad(format!(
                        "{}: expected {take} rows at {offset}, found {}",
                        path.display(),
                        slice.height()
                    )));
                }
                let slice = slice.select(schema.iter_names().cloned()).map_err(|e| {
                    AnalysisError::polars(format!("{}: shard schema", path.display()), e)
                })?;
                acc = Some(match acc.take() {
                    Some(mut a) => {
                        a.vstack_mut(&slice).map_err(|e| {
                            AnalysisError::polars(format!("{}: schema", path.display()), e)
                        })?;
                        a
                    }
                    None => slice,
                });
                offset += take;
                if offset == *rows {
                    source += 1;
                    offset = 0;
                }
            }
            match acc {
                Some(mut frame) if frame.height() > 0 => {
                    frame.rechunk_mut();
                    check_sample_numbers(&frame, next_sample, &first.sweep)?;
                    next_sample += frame.height() as u64;
                    summary.add_frame(&frame)?;
                    encoder.encode(&frame).map(Some)
                }
                _ => Ok(None),
            }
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
    let record = SweepRecord {
        sweep: first.sweep.clone(),
        files: staged.names().iter().map(PathBuf::from).collect(),
        shard: Shard::WHOLE,
        range: (0, first.total_samples),
        total_samples: first.total_samples,
        chunk_rows: chunk,
        part_rows: first.part_rows,
        experiment_hash: first.experiment_hash,
        summary,
    };
    Ok((record, staged))
}

/// Checks that a file a shard manifest lists is a plain name inside the run's directory: a
/// changed manifest must not make the merge read files elsewhere (`../x`, `/etc/x`).
fn plain_file_name(file: &Path) -> Result<()> {
    let mut parts = file.components();
    match (parts.next(), parts.next()) {
        (Some(std::path::Component::Normal(_)), None) => Ok(()),
        _ => Err(bad(format!(
            "a shard manifest lists {}, which is not a file name inside the run's directory",
            file.display()
        ))),
    }
}

/// Checks that the merged rows of `frame` are samples `first`, `first + 1`, ... of the sweep: a
/// shard file swapped for another (or a copy of another) holds the right number of rows but
/// the wrong samples.
fn check_sample_numbers(frame: &DataFrame, first: u64, sweep: &str) -> Result<()> {
    let samples = frame
        .column(&SweepColumn::Sample.name())
        .and_then(|c| c.u64().cloned())
        .map_err(|e| AnalysisError::polars(format!("sweep {sweep}: the sample column"), e))?;
    for (i, sample) in samples.iter().enumerate() {
        let expected = first + i as u64;
        if sample != Some(expected) {
            return Err(bad(format!(
                "sweep {sweep}: merged row {expected} holds sample {}, not {expected} (a shard \
                 file was replaced by another)",
                sample.map_or("null".to_string(), |s| s.to_string())
            )));
        }
    }
    Ok(())
}

/// Merges the shards in `dir` (see the module docs).
pub fn merge_shards(dir: &Path) -> Result<RunOutput> {
    let manifests = shard_manifests(dir)?;
    let first = &manifests[0];
    let text_path = dir.join("experiment.toml");
    let text = std::fs::read_to_string(&text_path).map_err(|e| AnalysisError::io(&text_path, e))?;
    if urkin_formats::experiment::fingerprint(&text) != first.experiment_hash {
        return Err(bad(format!(
            "{}: does not match the shards' experiment fingerprint",
            text_path.display()
        )));
    }
    let names = |m: &RunManifest| m.sweeps.iter().map(|r| r.sweep.clone()).collect::<Vec<_>>();
    for m in &manifests {
        if names(m) != names(first) {
            return Err(bad(format!(
                "{}: shard {} records the sweeps [{}], shard {} the sweeps [{}]; every shard of \
                 a run records the same sweeps",
                dir.display(),
                m.shard.index,
                names(m).join(", "),
                first.shard.index,
                names(first).join(", ")
            )));
        }
    }
    let mut records = Vec::new();
    let mut files = Vec::new();
    // All sweeps are staged before any is renamed into place (as in a run), so a shard found
    // wrong in a later sweep leaves every earlier merged file as it was.
    let mut staged = Vec::new();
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
        let (record, parts) = merge_sweep(dir, &parts)?;
        files.extend(record.files.iter().cloned());
        records.push(record);
        staged.push(parts);
    }
    let mut tables = record_tables(&records);
    let paths_file = manifests.iter().find_map(|m| m.paths_file.clone());
    if let Some(p) = &paths_file {
        plain_file_name(p)?;
        let path = dir.join(p);
        let file = File::open(&path).map_err(|e| AnalysisError::io(&path, e))?;
        let frame = ParquetReader::new(file)
            .finish()
            .map_err(|e| AnalysisError::polars(format!("reading {}", path.display()), e))?;
        tables.extend(crate::paths::path_summary(&frame)?.tables);
    }
    for parts in staged {
        parts.commit()?;
    }
    let manifest = RunManifest {
        shard: Shard::WHOLE,
        sweeps: records,
        paths_file,
        ..first.clone()
    };
    let out = finish_run(dir, "", &text, manifest, tables, files)?;
    remove_stale_sweep_files(dir, "", &out.manifest.sweeps)?;
    Ok(out)
}
