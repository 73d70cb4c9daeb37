//! Running a sweep: samples computed in parallel and written in order, chunk by chunk.
//!
//! The sample range is cut into chunks of [`SweepOptions::chunk_rows`] samples. Each chunk is
//! computed by the rayon pool in blocks of [`BLOCK`] samples (one immutable robot model shared
//! by reference; per-worker scratch buffers), each block writing its rows straight into its
//! share of the chunk's columns ([`crate::sample::ColumnChunk`]); the pool then encodes and
//! compresses the chunk, one column per task, into one Parquet row group
//! ([`crate::parts::RowGroupEncoder`]). With two or more threads a writer thread writes a chunk's
//! pages while the pool encodes the next and computes the one after (at most three
//! chunks in memory); with one thread the same thread does everything in turn (one chunk in
//! memory), so `--threads 1` really uses one core. The rows never pile up, whatever the
//! sweep's size, and a large sweep is cut into part files ([`crate::parts`]) so the Parquet
//! writer's per-row-group metadata does not pile up either. Every value depends only on the
//! sample number and chunks and parts are cut at fixed sample numbers, so the files are
//! byte-identical for any thread count.

use std::cell::RefCell;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use polars::prelude::DataFrame;
use rayon::prelude::*;
use urkin_kinematics::FlangeFrame;
use urkin_kinematics::{
    FlangeBatch, IkSolutions, Joints, RobotModel, SolverSettings, solve_flange_batch,
};

use crate::SweepSpec;
use crate::error::{AnalysisError, Result};
use crate::parts::{
    DEFAULT_PART_ROW_GROUPS, EncodedRowGroup, RowGroupEncoder, StagedParts, stage_parts_syncing,
};
use crate::region::{SamplePoint, Sampler};
use crate::sample::{ColumnBlock, ColumnChunk, SampleRow, evaluate};
use crate::schema::sweep_schema;
use crate::summary::SweepSummary;

/// Default rows per chunk (one Parquet row group): about 25 MB of columns in memory.
pub const DEFAULT_CHUNK_ROWS: usize = 32_768;

/// Samples per parallel task.
pub const BLOCK: usize = 256;

/// Which part of the samples a run computes: shard `index` of `count` (1-based), the contiguous
/// sample range `[(index - 1) n / count, index n / count)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub index: u32,
    /// Number of shards.
    pub count: u32,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` with `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            AnalysisError::Experiment(format!(
                "--shard {text:?}: expected K/N with 1 <= K <= N, e.g. 3/16"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = k.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The sample range of this shard of `total` samples.
    pub fn range(&self, total: u64) -> (u64, u64) {
        let at = |k: u32| (u128::from(total) * u128::from(k) / u128::from(self.count)) as u64;
        (at(self.index - 1), at(self.index))
    }

    /// Whether this is the whole sweep.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }

    /// File-name suffix: empty for the whole sweep, else `.shard-K-of-N`.
    pub fn suffix(&self) -> String {
        if self.is_whole() {
            String::new()
        } else {
            format!(".shard-{}-of-{}", self.index, self.count)
        }
    }
}

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepOptions {
    /// Worker threads (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
    /// The part to compute.
    pub shard: Shard,
    /// Show a progress bar if stderr is a terminal.
    pub progress: bool,
    /// Rows per chunk / row group.
    pub chunk_rows: usize,
    /// Row groups per part file ([`crate::parts`]).
    pub part_row_groups: usize,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            threads: None,
            shard: Shard::WHOLE,
            progress: false,
            chunk_rows: DEFAULT_CHUNK_ROWS,
            part_row_groups: DEFAULT_PART_ROW_GROUPS,
        }
    }
}

impl SweepOptions {
    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        if self.threads == Some(0) || self.threads.is_some_and(|t| t > 1024) {
            return Err(AnalysisError::Experiment(format!(
                "--threads {}: give 1 to 1024",
                self.threads.unwrap_or(0)
            )));
        }
        if self.chunk_rows == 0 || self.chunk_rows > 10_000_000 {
            return Err(AnalysisError::Experiment(format!(
                "chunk size {} must be 1 to 10,000,000 rows",
                self.chunk_rows
            )));
        }
        if self.part_row_groups == 0 || self.part_row_groups > 100_000 {
            return Err(AnalysisError::Experiment(format!(
                "{} row groups per part file: give 1 to 100,000",
                self.part_row_groups
            )));
        }
        Ok(())
    }

    /// Rows per part file.
    pub fn part_rows(&self) -> usize {
        self.chunk_rows.saturating_mul(self.part_row_groups)
    }

    /// A rayon pool with the requested threads.
    pub fn pool(&self) -> Result<rayon::ThreadPool> {
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = self.threads {
            builder = builder.num_threads(t);
        }
        builder
            .build()
            .map_err(|e| AnalysisError::Experiment(format!("cannot start worker threads: {e}")))
    }
}

/// Everything a sweep's rows depend on.
#[derive(Debug, Clone, Copy)]
pub struct SweepContext<'a> {
    /// The robot (shared by every worker).
    pub model: &'a RobotModel,
    /// Solver settings.
    pub settings: &'a SolverSettings,
    /// Previous configuration of every selection.
    pub previous: &'a Joints,
}

/// Per-worker scratch: reused buffers, so the hot loop does not allocate per sample.
#[derive(Debug, Default)]
pub struct Scratch {
    points: Vec<SamplePoint>,
    targets: Vec<FlangeFrame>,
    batch: FlangeBatch,
    solutions: Vec<IkSolutions>,
}

/// Computes the rows of samples `start..end` (one block) into `out`.
pub fn compute_block(
    ctx: &SweepContext<'_>,
    sampler: &Sampler<'_>,
    start: u64,
    end: u64,
    scratch: &mut Scratch,
    out: &mut Vec<SampleRow>,
) -> Result<()> {
    scratch.points.clear();
    scratch.targets.clear();
    scratch.batch.clear();
    for s in start..end {
        let point = sampler.at(s)?;
        let target = ctx.model.flange_target(&point.pose)?;
        scratch.batch.push(&target);
        scratch.targets.push(target);
        scratch.points.push(point);
    }
    // The batched solver: all eight slots of a block of poses at once (structure of arrays,
    // vectorised), the same results as the scalar solver.
    solve_flange_batch(
        ctx.model,
        &scratch.batch,
        ctx.settings,
        &mut scratch.solutions,
    );
    out.extend(
        scratch
            .points
            .iter()
            .zip(&scratch.targets)
            .zip(&scratch.solutions)
            .map(|((p, t), sol)| evaluate(ctx.model, ctx.settings, ctx.previous, p, t, sol)),
    );
    Ok(())
}

thread_local! {
    /// Each worker thread's [`Scratch`] and block of rows, kept between tasks (a few hundred
    /// KiB once grown, freed when the thread ends: a sweep's pool lives as long as the sweep).
    static SCRATCH: RefCell<(Scratch, Vec<SampleRow>)> = RefCell::default();
}

/// Computes one block's rows into its share of the chunk's columns.
fn fill_block(
    ctx: &SweepContext<'_>,
    sampler: &Sampler<'_>,
    (start, end): (u64, u64),
    (scratch, rows): &mut (Scratch, Vec<SampleRow>),
    block: ColumnBlock<'_>,
) -> Result<()> {
    rows.clear();
    compute_block(ctx, sampler, start, end, scratch, rows)?;
    block.fill(rows)
}

/// Computes samples `start..end` in parallel (call inside the pool) as one data frame of the
/// sweep's schema, rows in sample order.
///
/// Every block of [`BLOCK`] samples is its own task (`with_max_len(1)`): with rayon's adaptive
/// splitting a worker would otherwise run a long run of blocks as one task that an idle worker
/// cannot take a share of, and the pool would wait for it at the end of each chunk. A task
/// writes its rows straight into its share of every column while they are in its cache, and
/// each worker keeps its buffers in a thread-local, so one task per block allocates nothing.
pub fn compute_range(
    ctx: &SweepContext<'_>,
    sampler: &Sampler<'_>,
    start: u64,
    end: u64,
) -> Result<DataFrame> {
    let rows = usize::try_from(end - start).map_err(|_| {
        AnalysisError::Experiment(format!(
            "{} samples in one range do not fit in memory",
            end - start
        ))
    })?;
    let mut chunk = ColumnChunk::new(rows);
    chunk
        .blocks(BLOCK)
        .into_par_iter()
        .with_max_len(1)
        .enumerate()
        .try_for_each(|(b, block)| {
            let a = start + (b * BLOCK) as u64;
            let range = (a, a + block.rows() as u64);
            SCRATCH.with(|cell| match cell.try_borrow_mut() {
                Ok(mut buffers) => fill_block(ctx, sampler, range, &mut buffers, block),
                // Only if a task ran inside another on this thread: fresh buffers then.
                Err(_) => fill_block(ctx, sampler, range, &mut Default::default(), block),
            })
        })?;
    chunk.into_frame()
}

/// What a finished sweep wrote.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SweepRecord {
    /// Sweep name.
    pub sweep: String,
    /// The Parquet files written (in the output directory), in row order: one file, or the
    /// parts of a large sweep ([`crate::parts`]).
    pub files: Vec<PathBuf>,
    /// The shard computed.
    pub shard: Shard,
    /// Sample range `[start, end)` of this shard.
    pub range: (u64, u64),
    /// Samples in the whole sweep.
    pub total_samples: u64,
    /// Rows per row group.
    pub chunk_rows: usize,
    /// Rows per part file.
    pub part_rows: usize,
    /// Fingerprint of the experiment text.
    pub experiment_hash: u64,
    /// The counts.
    pub summary: SweepSummary,
}

fn progress_bar(show: bool, total: u64, label: &str) -> ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} ({per_sec}, eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_prefix(label.to_string());
    bar
}

/// How much the writer thread writes between syncs of a part's data: about one row group of
/// dense rows, so each sync is short and overlaps the computation of the next chunk.
const WRITER_SYNC_BYTES: u64 = 8 << 20;

/// Streams the encoded chunks that `produce` returns (in row order, `None` after the last) into
/// the part files of `stem` in `dir` ([`crate::parts`]) for the `rows` rows of the range,
/// staged, not yet renamed into place. With `overlap`, a writer thread writes one chunk's pages
/// while `produce` makes the next; without, one thread does both in turn.
fn stream_chunks<F>(
    options: &SweepOptions,
    overlap: bool,
    rows: u64,
    (dir, stem): (&Path, &str),
    encoder: &RowGroupEncoder,
    mut produce: F,
) -> Result<StagedParts>
where
    F: FnMut() -> Result<Option<EncodedRowGroup>>,
{
    if !overlap {
        return stage_parts_syncing(dir, stem, rows, options.part_rows(), encoder, None, produce);
    }
    std::thread::scope(|scope| -> Result<StagedParts> {
        let (send, receive) = sync_channel::<EncodedRowGroup>(0);
        let writing = scope.spawn(move || {
            let sync_every = Some(WRITER_SYNC_BYTES);
            stage_parts_syncing(
                dir,
                stem,
                rows,
                options.part_rows(),
                encoder,
                sync_every,
                || Ok(receive.recv().ok()),
            )
        });
        let computing = (|| -> Result<()> {
            while let Some(encoded) = produce()? {
                if send.send(encoded).is_err() {
                    break; // the writer failed; its error is reported below
                }
            }
            Ok(())
        })();
        drop(send);
        let written = writing.join().unwrap_or_else(|_| {
            Err(AnalysisError::Experiment(
                "the Parquet writer thread panicked".into(),
            ))
        });
        // A computing error ends the stream early, which the writer reports too; the cause
        // is the computing error.
        computing?;
        written
    })
}

/// Runs one sweep (or one shard of it) and writes `<out_dir>/<name>[.shard-K-of-N].parquet`, or
/// its parts `...part-K-of-N.parquet` ([`crate::parts`]), atomically: a failure renames no file
/// into place. Files of the sweep left by earlier runs are not touched here
/// ([`crate::run::run_experiment`] removes them once its manifest is written).
pub fn run_sweep(
    ctx: &SweepContext<'_>,
    sweep: &SweepSpec,
    experiment_hash: u64,
    out_dir: &Path,
    options: &SweepOptions,
) -> Result<SweepRecord> {
    let (record, staged) = stage_sweep(ctx, sweep, experiment_hash, out_dir, options)?;
    staged.commit()?;
    Ok(record)
}

/// [`run_sweep`] without renaming its files into place: its record, and its parts staged for
/// [`StagedParts::commit`] (a run commits all its sweeps together, once all are complete).
pub(crate) fn stage_sweep(
    ctx: &SweepContext<'_>,
    sweep: &SweepSpec,
    experiment_hash: u64,
    out_dir: &Path,
    options: &SweepOptions,
) -> Result<(SweepRecord, StagedParts)> {
    options.validate()?;
    let total = sweep.len();
    let (start, end) = options.shard.range(total);
    let pool = options.pool()?;
    let sampler = Sampler::new(ctx.model, &sweep.region);
    let bar = progress_bar(options.progress, end - start, &sweep.name);
    let mut summary = SweepSummary::default();

    let encoder = RowGroupEncoder::new(&sweep_schema())?;
    let stem = format!("{}{}", sweep.name, options.shard.suffix());
    let overlap = pool.current_num_threads() > 1;
    let chunk = options.chunk_rows as u64;
    let mut ranges = (start..end)
        .step_by(options.chunk_rows)
        .map(move |at| (at, (at + chunk).min(end)));
    let compute = |(at, stop): (u64, u64)| compute_range(ctx, &sampler, at, stop);
    let mut encode = |frame: DataFrame| {
        // The counts on one worker while the others encode the columns.
        let (counted, encoded) =
            rayon::join(|| summary.add_frame(&frame), || encoder.encode(&frame));
        bar.inc(frame.height() as u64);
        counted.and(encoded)
    };
    // With a writer thread, a two-stage pipeline on the pool: chunk k is counted and encoded
    // while chunk k + 1 is computed, so that neither stage's last, unevenly sized tasks leave
    // workers idle (at most three chunks alive: one computed, one encoded, one being written).
    // On one thread there is nothing to fill: one chunk at a time, one chunk alive.
    let mut computed: Option<DataFrame> = None;
    let mut produce = || -> Result<Option<EncodedRowGroup>> {
        if !overlap {
            return ranges
                .next()
                .map(|range| pool.install(|| compute(range).and_then(&mut encode)))
                .transpose();
        }
        loop {
            let next = ranges.next();
            let (encoded, frame) = pool.install(|| {
                rayon::join(
                    || computed.take().map(&mut encode).transpose(),
                    || next.map(compute).transpose(),
                )
            });
            computed = frame?;
            match encoded? {
                Some(encoded) => return Ok(Some(encoded)),
                // The first call has computed the first chunk and encoded nothing yet.
                None if computed.is_some() => continue,
                None => return Ok(None),
            }
        }
    };
    let staged = stream_chunks(
        options,
        overlap,
        end - start,
        (out_dir, &stem),
        &encoder,
        &mut produce,
    )?;
    bar.finish_and_clear();
    let record = SweepRecord {
        sweep: sweep.name.clone(),
        files: staged.names().iter().map(PathBuf::from).collect(),
        shard: options.shard,
        range: (start, end),
        total_samples: total,
        chunk_rows: options.chunk_rows,
        part_rows: options.part_rows(),
        experiment_hash,
        summary,
    };
    Ok((record, staged))
}
