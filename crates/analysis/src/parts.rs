//! Splitting a large sweep file into part files of a fixed number of rows.
//!
//! A Parquet writer keeps the metadata of every row group (and of every page) until it writes
//! the footer, so one file of 10^8 rows would hold thousands of row groups' metadata in memory
//! (measured: about 0.3 MB per 32,768-row group of the 84-column sweep rows). Cutting the
//! output into parts of [`DEFAULT_PART_ROWS`] rows bounds that state, and so the memory of a
//! sweep, whatever its size.
//!
//! A file of at most `part_rows` rows is written as `<stem>.parquet`; a longer one as
//! `<stem>.part-K-of-N.parquet` (K = 1..N, zero-padded to N's width so names sort in order),
//! part K holding rows `[(K - 1) part_rows, K part_rows)`. Polars and other Parquet readers read
//! the parts as one dataset (`<stem>.part-*.parquet`). Parts are cut at fixed row numbers, so
//! the files are byte-identical for any thread count, and merged shards give the same parts as
//! an unsharded run.

use std::cell::RefCell;
use std::io::{BufWriter, Write};
use std::path::Path;

use polars::prelude::*;
use polars_parquet::parquet::CowBuffer;
use polars_parquet::parquet::page::{CompressedDictPage, DataPageHeader};
use polars_parquet::write::{
    CompressedDataPage, CompressedPage, CompressionOptions, Encoding, Page, ParquetType,
    StatisticsOptions, Version, WriteOptions, array_to_columns, compress, get_dtype_encoding,
    to_parquet_schema,
};
use rayon::prelude::*;

use urkin_atomic_files::{StagedFile, stage_with};

use crate::error::{AnalysisError, Result};

/// Default row groups per part file: with the default chunk size (32,768 rows) 1,048,576 rows per
/// part (about 460 MB of Parquet for dense random joint samples, less for maps).
pub const DEFAULT_PART_ROW_GROUPS: usize = 32;

/// Default rows per part file.
pub const DEFAULT_PART_ROWS: usize = DEFAULT_PART_ROW_GROUPS * crate::sweep::DEFAULT_CHUNK_ROWS;

/// Row counts of the parts of a file of `rows` rows.
pub fn part_sizes(rows: u64, part_rows: usize) -> Vec<u64> {
    let part = part_rows as u64;
    if rows <= part {
        return vec![rows];
    }
    (0..rows.div_ceil(part))
        .map(|k| part.min(rows - k * part))
        .collect()
}

/// File names of the parts of a file `stem` of `rows` rows (see the module docs).
pub fn part_names(stem: &str, rows: u64, part_rows: usize) -> Vec<String> {
    let count = part_sizes(rows, part_rows).len();
    if count == 1 {
        return vec![format!("{stem}.parquet")];
    }
    let width = count.to_string().len();
    (1..=count)
        .map(|k| format!("{stem}.part-{k:0width$}-of-{count}.parquet"))
        .collect()
}

/// Whether `name` is one of the files a run may have written for `stem` (the single file or
/// any part), used to clear files a previous run of a different size left behind.
fn belongs_to(name: &str, stem: &str) -> bool {
    let Some(rest) = name.strip_prefix(stem) else {
        return false;
    };
    if rest == ".parquet" {
        return true;
    }
    let Some(numbers) = rest
        .strip_prefix(".part-")
        .and_then(|r| r.strip_suffix(".parquet"))
    else {
        return false;
    };
    let mut halves = numbers.splitn(2, "-of-");
    let digits =
        |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()));
    digits(halves.next()) && digits(halves.next())
}

/// Removes files of `stem` in `dir` that are not in `keep` (left by an earlier run of another
/// size), so a glob over the parts reads only this run's rows.
pub fn remove_stale(dir: &Path, stem: &str, keep: &[String]) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| AnalysisError::io(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| AnalysisError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if belongs_to(&name, stem) && !keep.contains(&name) {
            std::fs::remove_file(entry.path()).map_err(|e| AnalysisError::io(entry.path(), e))?;
        }
    }
    Ok(())
}

/// A Parquet writer with this crate's settings (zstd, statistics, serial encoding so the bytes
/// do not depend on polars' own thread pool), for the small tables written in one piece; sweep
/// row groups are encoded by [`RowGroupEncoder`] with the same settings.
pub(crate) fn configured_writer<W: Write>(sink: W) -> ParquetWriter<W> {
    ParquetWriter::new(sink)
        .with_compression(COMPRESSION)
        .set_parallel(false)
}

/// zstd at its default level, for every Parquet file this crate writes.
const COMPRESSION: ParquetCompression = ParquetCompression::Zstd(None);

/// The page options [`configured_writer`] gives its encoder: zstd at its default level,
/// polars' default statistics, format version 1, default page size.
fn encoding_options() -> WriteOptions {
    WriteOptions {
        statistics: StatisticsOptions::default(),
        compression: COMPRESSION.into(),
        version: Version::V1,
        data_page_size: None,
    }
}

/// One row group, encoded and compressed, ready to be appended to a part file by
/// [`write_parts`].
pub struct EncodedRowGroup {
    rows: u64,
    /// The pages of each leaf column, in schema order.
    columns: Vec<Vec<CompressedPage>>,
}

/// Encodes frames of one schema into row groups, each column encoded and compressed as its own
/// task on the current rayon pool, giving the same pages as `configured_writer`'s serial
/// encoder. Encoding is a third of a sweep's work; done by the workers, it is shared by all
/// threads instead of falling to the one thread that writes the file.
pub struct RowGroupEncoder {
    schema: Schema,
    types: Vec<ParquetType>,
    encodings: Vec<Vec<Encoding>>,
    options: WriteOptions,
}

impl RowGroupEncoder {
    /// An encoder for frames of `schema`.
    pub fn new(schema: &Schema) -> Result<Self> {
        let arrow = schema.to_arrow(CompatLevel::newest());
        let parquet = to_parquet_schema(&arrow)
            .map_err(|e| AnalysisError::polars("the Parquet schema", e))?;
        Ok(Self {
            schema: schema.clone(),
            types: parquet.fields().to_vec(),
            encodings: arrow
                .iter_values()
                .map(|field| match field.dtype {
                    // polars-parquet tries a dictionary for a Float64 column: it estimates the
                    // column's cardinality (a hash of every value), then cannot build a Float64
                    // dictionary and writes Plain. Asking for Plain writes the same bytes (the
                    // test against the serial writer below) without that pass.
                    ArrowDataType::Float64 => vec![Encoding::Plain],
                    _ => get_dtype_encoding(&field.dtype),
                })
                .collect(),
            options: encoding_options(),
        })
    }

    /// Encodes `frame` (whose columns must each be one chunk, as frames built in one piece or
    /// rechunked are) as one row group.
    pub fn encode(&self, frame: &DataFrame) -> Result<EncodedRowGroup> {
        if **frame.schema() != self.schema {
            let found: Vec<String> = frame
                .schema()
                .iter()
                .map(|(name, dtype)| format!("{name}: {dtype}"))
                .collect();
            return Err(AnalysisError::Experiment(format!(
                "a row group's columns ({}) do not match the file's schema",
                found.join(", ")
            )));
        }
        if frame.should_rechunk() || frame.first_col_n_chunks() > 1 {
            return Err(AnalysisError::Experiment(
                "a row group of several chunks (rechunk the frame first)".into(),
            ));
        }
        let rows = frame.height() as u64;
        let Some(batch) = frame.iter_chunks(CompatLevel::newest(), false).next() else {
            return Ok(EncodedRowGroup {
                rows,
                columns: Vec::new(),
            });
        };
        let leaves: Vec<Vec<Vec<CompressedPage>>> = batch
            .columns()
            .par_iter()
            .zip(&self.types)
            .zip(&self.encodings)
            // One task per column: their sizes differ a lot (see `crate::sweep::compute_range`).
            .with_max_len(1)
            .map(|((array, type_), encoding)| {
                let encoded = array_to_columns(array, type_.clone(), self.options, encoding)
                    .map_err(|e| AnalysisError::polars("encoding a column", e))?;
                encoded
                    .into_iter()
                    .map(|pages| {
                        pages
                            .map(|page| {
                                let page =
                                    page.map_err(|e| AnalysisError::polars("encoding a page", e))?;
                                compress_page(page, self.options.compression)
                            })
                            .collect::<Result<Vec<_>>>()
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<_>>()?;
        Ok(EncodedRowGroup {
            rows,
            columns: leaves.into_iter().flatten().collect(),
        })
    }
}

/// A worker's zstd context and output buffer, kept between pages. A kept context compresses a
/// page to the same bytes as a fresh one: zstd resets its tables for every frame, and the salt
/// of its row match finder (the middle levels), new at each reset, is XORed into every hash
/// alike, which renames the hash rows without changing which positions share one.
struct PageCompressor {
    /// The level the context was made for.
    level: i32,
    context: zstd::bulk::Compressor<'static>,
    /// Room for the largest output of the pages so far (zstd's bound); never shrunk.
    output: Vec<u8>,
}

impl PageCompressor {
    fn new(level: i32) -> Result<Self> {
        let context = zstd::bulk::Compressor::new(level)
            .map_err(|e| AnalysisError::polars("starting zstd", e.into()))?;
        Ok(Self {
            level,
            context,
            output: Vec::new(),
        })
    }

    /// `input` compressed into a vector of exactly its compressed size.
    fn compress(&mut self, input: &[u8]) -> Result<Vec<u8>> {
        self.output.clear();
        self.output
            .reserve(zstd::zstd_safe::compress_bound(input.len()));
        self.context
            .compress_to_buffer(input, &mut self.output)
            .map_err(|e| AnalysisError::polars("compressing a page", e.into()))?;
        Ok(self.output.clone())
    }
}

thread_local! {
    /// Each worker's [`PageCompressor`] (a zstd context of about 1 MB at the default level and
    /// its output buffer): polars-parquet's `compress` makes a fresh context and a zeroed output
    /// buffer of zstd's bound for every page, which is fresh memory to fault in and zero each
    /// time. A sweep's pool ends with the sweep and takes them along; a thread that lives on
    /// (rayon's global pool) keeps its own until it ends.
    static PAGE_COMPRESSOR: RefCell<Option<PageCompressor>> = const { RefCell::new(None) };
}

/// `page` compressed as polars-parquet's `compress` does it (the same bytes and page fields),
/// with zstd through the worker's reused [`PageCompressor`]; other codecs and format-2 data
/// pages (which this crate does not write) go through `compress` itself.
fn compress_page(page: Page, compression: CompressionOptions) -> Result<CompressedPage> {
    let polars_compress = |page| {
        compress(page, Vec::new(), compression)
            .map_err(|e| AnalysisError::polars("compressing a page", e.into()))
    };
    let CompressionOptions::Zstd(level) = compression else {
        return polars_compress(page);
    };
    if matches!(&page, Page::Data(data) if !matches!(data.header(), DataPageHeader::V1(_))) {
        return polars_compress(page);
    }
    let level = level.map(|l| l.compression_level()).unwrap_or_default();
    let squeeze = |input: &[u8]| {
        PAGE_COMPRESSOR.with(|cell| {
            // Never borrowed twice: nothing below runs other tasks or calls back.
            let mut slot = cell.borrow_mut();
            match slot.as_mut().filter(|c| c.level == level) {
                Some(compressor) => compressor.compress(input),
                None => slot.insert(PageCompressor::new(level)?).compress(input),
            }
        })
    };
    Ok(match page {
        Page::Data(data) => {
            let num_rows = data.num_rows.ok_or_else(|| {
                AnalysisError::Experiment("a data page without its row count".into())
            })?;
            let compressed = squeeze(data.buffer())?;
            CompressedPage::Data(CompressedDataPage::new(
                data.header().clone(),
                CowBuffer::Owned(compressed),
                compression.into(),
                data.buffer().len(),
                data.descriptor,
                num_rows,
            ))
        }
        Page::Dict(dict) => CompressedPage::Dict(CompressedDictPage::new(
            CowBuffer::Owned(squeeze(&dict.buffer)?),
            compression.into(),
            dict.buffer.len(),
            dict.num_values,
            dict.is_sorted,
        )),
    })
}

/// Opens a row-group-at-a-time Parquet writer with this crate's settings
/// (`configured_writer`).
pub fn parquet_writer<W: Write>(
    sink: W,
    schema: &Schema,
) -> Result<polars::io::parquet::write::BatchedWriter<W>> {
    configured_writer(sink)
        .batched(schema)
        .map_err(|e| AnalysisError::polars("opening the Parquet writer", e))
}

/// A buffered file writer that, given `sync_every`, flushes and syncs the file's data whenever
/// that many bytes have been written since the last sync.
struct SyncingWriter<'f> {
    buffer: BufWriter<&'f mut std::fs::File>,
    sync_every: Option<u64>,
    unsynced: u64,
}

impl Write for SyncingWriter<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let written = self.buffer.write(bytes)?;
        self.unsynced += written as u64;
        if let Some(every) = self.sync_every
            && self.unsynced >= every
        {
            self.buffer.flush()?;
            self.buffer.get_ref().sync_data()?;
            self.unsynced = 0;
        }
        Ok(written)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.buffer.flush()
    }
}

/// Writes the `rows` rows that `next` yields (row groups from `encoder`, in order) as the part
/// files of `stem` in `dir`; returns their names. Every part is first written and synced under a
/// hidden temporary name, and all are renamed into place only when the last one is complete: if
/// anything fails (including `next` ending early, a row group crossing a part boundary, a panic, or
/// the process being killed), no part is renamed and any earlier files of the same names are
/// left as they were.
pub fn write_parts<F>(
    dir: &Path,
    stem: &str,
    rows: u64,
    part_rows: usize,
    encoder: &RowGroupEncoder,
    next: F,
) -> Result<Vec<String>>
where
    F: FnMut() -> Result<Option<EncodedRowGroup>>,
{
    write_parts_syncing(dir, stem, rows, part_rows, encoder, None, next)
}

/// [`write_parts`], syncing each part's data to disk whenever `sync_every` bytes have been
/// written since the last sync (`None`: once, when the part is complete).
///
/// For a writer on its own thread: the syncs then wait beside the computation of the next rows
/// instead of after the last of them. Syncing only at the end leaves the whole part in the page
/// cache, to be synced in one long wait (benches/README, "Sweep"), during which the computing
/// threads wait for the writer and, after the last part, sit idle.
pub fn write_parts_syncing<F>(
    dir: &Path,
    stem: &str,
    rows: u64,
    part_rows: usize,
    encoder: &RowGroupEncoder,
    sync_every: Option<u64>,
    next: F,
) -> Result<Vec<String>>
where
    F: FnMut() -> Result<Option<EncodedRowGroup>>,
{
    stage_parts_syncing(dir, stem, rows, part_rows, encoder, sync_every, next)?.commit()
}

/// The part files of one sweep, written and synced under hidden temporary names and not yet
/// renamed into place. A run stages every sweep's parts and commits them only when all its
/// sweeps are complete, so that a failure in a later sweep leaves the earlier files, and the
/// manifest that counts them, as they were. Dropping it removes the temporary files.
#[derive(Debug)]
pub struct StagedParts {
    names: Vec<String>,
    files: Vec<StagedFile>,
}

impl StagedParts {
    /// The file names the parts will have, in part order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Renames every part into place; returns their names.
    pub fn commit(self) -> Result<Vec<String>> {
        for file in self.files {
            file.commit(|p, e| AnalysisError::io(p, e))?;
        }
        Ok(self.names)
    }
}

/// [`write_parts_syncing`] without the renames: the parts stay staged until
/// [`StagedParts::commit`].
pub fn stage_parts_syncing<F>(
    dir: &Path,
    stem: &str,
    rows: u64,
    part_rows: usize,
    encoder: &RowGroupEncoder,
    sync_every: Option<u64>,
    mut next: F,
) -> Result<StagedParts>
where
    F: FnMut() -> Result<Option<EncodedRowGroup>>,
{
    let names = part_names(stem, rows, part_rows);
    let sizes = part_sizes(rows, part_rows);
    let mut staged: Vec<StagedFile> = Vec::with_capacity(names.len());
    for (name, &size) in names.iter().zip(&sizes) {
        let path = dir.join(name);
        staged.push(stage_with(
            &path,
            |p, e| AnalysisError::io(p, e),
            |file| {
                let mut buffered = SyncingWriter {
                    buffer: BufWriter::with_capacity(1 << 20, file),
                    sync_every,
                    unsynced: 0,
                };
                let mut writer = parquet_writer(&mut buffered, &encoder.schema)?;
                let mut filled = 0u64;
                while filled < size {
                    let group = next()?.ok_or_else(|| {
                        AnalysisError::Experiment(format!(
                            "{name}: the rows ended after {filled} of {size}"
                        ))
                    })?;
                    filled += group.rows;
                    if filled > size {
                        return Err(AnalysisError::Experiment(format!(
                            "{name}: a row group crosses the end of the part ({filled} > {size} \
                             rows)"
                        )));
                    }
                    if group.rows == 0 {
                        continue; // as polars' writer does, no empty row group
                    }
                    writer
                        .write_row_group(group.rows, &group.columns)
                        .map_err(|e| {
                            AnalysisError::polars(
                                format!("{}: writing a row group", path.display()),
                                e,
                            )
                        })?;
                }
                writer.finish().map_err(|e| {
                    AnalysisError::polars(format!("{}: finishing the file", path.display()), e)
                })?;
                drop(writer);
                buffered.flush().map_err(|e| AnalysisError::io(&path, e))
            },
        )?);
    }
    Ok(StagedParts {
        names,
        files: staged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_cover_the_rows_in_order() {
        assert_eq!(part_sizes(0, 10), vec![0]);
        assert_eq!(part_sizes(10, 10), vec![10]);
        assert_eq!(part_sizes(11, 10), vec![10, 1]);
        assert_eq!(part_sizes(30, 10), vec![10, 10, 10]);
        for rows in 0..200u64 {
            let sizes = part_sizes(rows, 7);
            assert_eq!(sizes.iter().sum::<u64>(), rows);
            assert!(sizes.iter().all(|&s| s <= 7));
            assert!(sizes[..sizes.len() - 1].iter().all(|&s| s == 7));
        }
    }

    #[test]
    fn names_sort_in_part_order_and_are_recognised() {
        assert_eq!(part_names("a", 5, 10), vec!["a.parquet"]);
        let names = part_names("a.shard-2-of-3", 1_000, 10);
        assert_eq!(names.len(), 100);
        assert_eq!(names[0], "a.shard-2-of-3.part-001-of-100.parquet");
        assert_eq!(names[99], "a.shard-2-of-3.part-100-of-100.parquet");
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(sorted, names);
        assert!(names.iter().all(|n| belongs_to(n, "a.shard-2-of-3")));
        assert!(belongs_to("a.parquet", "a"));
        assert!(!belongs_to("a.shard-2-of-3.part-001-of-100.parquet", "a"));
        assert!(!belongs_to("ab.parquet", "a"));
        assert!(!belongs_to("a.part-x-of-2.parquet", "a"));
        assert!(!belongs_to("a.part-1-of-.parquet", "a"));
        assert!(!belongs_to("a.parquet.tmp", "a"));
    }

    fn frame(start: u64, rows: u64) -> EncodedRowGroup {
        let frame = DataFrame::new(
            rows as usize,
            vec![Column::new(
                "x".into(),
                (start..start + rows).collect::<Vec<u64>>(),
            )],
        )
        .unwrap();
        encoder().encode(&frame).unwrap()
    }

    fn encoder() -> RowGroupEncoder {
        RowGroupEncoder::new(&schema()).unwrap()
    }

    fn schema() -> Schema {
        Schema::from_iter([Field::new("x".into(), DataType::UInt64)])
    }

    #[test]
    fn parts_hold_the_rows_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let mut at = 0;
        let names = write_parts(dir.path(), "s", 25, 10, &encoder(), || {
            let f = (at < 25).then(|| frame(at, 5.min(25 - at)));
            at += 5;
            Ok(f)
        })
        .unwrap();
        assert_eq!(names, part_names("s", 25, 10));
        let mut seen = Vec::new();
        for (name, rows) in names.iter().zip([10, 10, 5]) {
            let file = std::fs::File::open(dir.path().join(name)).unwrap();
            let part = ParquetReader::new(file).finish().unwrap();
            assert_eq!(part.height(), rows, "{name}");
            seen.extend(part.column("x").unwrap().u64().unwrap().into_no_null_iter());
        }
        assert_eq!(seen, (0..25).collect::<Vec<u64>>());
    }

    /// A worker's reused zstd context gives each page exactly what polars-parquet's `compress`
    /// gives it, data and dictionary pages alike, at fast, middle (row match finder) and strong
    /// levels, each level twice in a row and changing between pages.
    #[test]
    fn reused_compressors_give_the_pages_of_polars_compress() {
        use polars_parquet::write::ZstdLevel;
        let words = ["wrist", "elbow", "shoulder", "none"];
        let frame = DataFrame::new(
            40_000,
            vec![
                Column::new(
                    "x".into(),
                    (0..40_000u64)
                        .map(|i| (i * 7919 % 251 + i / 1000) as f64 * 0.25)
                        .collect::<Vec<_>>(),
                ),
                Column::new(
                    "w".into(),
                    (0..40_000).map(|i| words[i * 7 % 4]).collect::<Vec<_>>(),
                ),
            ],
        )
        .unwrap();
        let encoder = RowGroupEncoder::new(frame.schema()).unwrap();
        let batch = frame
            .iter_chunks(CompatLevel::newest(), false)
            .next()
            .unwrap();
        let pages = |column: usize| -> Vec<Page> {
            let array = &batch.columns()[column];
            let (type_, encoding) = (&encoder.types[column], &encoder.encodings[column]);
            let columns =
                array_to_columns(array, type_.clone(), encoder.options, encoding).unwrap();
            columns
                .into_iter()
                .flatten()
                .map(|page| page.unwrap())
                .collect()
        };
        let mut kinds = [0; 2];
        for level in [
            None,
            None,
            Some(1),
            Some(6),
            Some(6),
            Some(12),
            Some(12),
            Some(19),
            Some(1),
        ] {
            let compression =
                CompressionOptions::Zstd(level.map(|l| ZstdLevel::try_new(l).unwrap()));
            for column in 0..2 {
                for (ours, theirs) in pages(column).into_iter().zip(pages(column)) {
                    kinds[usize::from(matches!(ours, Page::Dict(_)))] += 1;
                    let ours = compress_page(ours, compression).unwrap();
                    let theirs = compress(theirs, Vec::new(), compression).unwrap();
                    assert_eq!(
                        format!("{ours:?}"),
                        format!("{theirs:?}"),
                        "level {level:?}"
                    );
                }
            }
        }
        assert!(
            kinds.iter().all(|&n| n > 0),
            "data and dictionary pages: {kinds:?}"
        );
    }

    /// The pool-encoded row groups make the same file, byte for byte, as polars' own serial
    /// writer with the same settings (also when synced along the way), for the sweep's schema
    /// (every column type it has: floats, integers, booleans, strings, nulls) and several row
    /// groups.
    #[test]
    fn encoded_row_groups_write_the_bytes_of_the_serial_writer() {
        use crate::schema::sweep_schema;
        use crate::sweep::{SweepContext, compute_range};
        use urkin_formats::parse_experiment;
        let experiment = parse_experiment(
            r#"
name = "bytes"
robot = "ur5e"
previous = "ur-home"
[[sweep]]
name = "mixed"
region = { type = "joint-random", count = 700, seed = 5 }
[[sweep]]
name = "map"
region = { type = "slice", origin = [0.0, 0.0, 0.3], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = [-1.2, 1.2], v_range = [-1.2, 1.2], resolution = 0.1 }
orientations = { type = "random", count = 2, seed = 1 }
"#,
            |n| urkin_kinematics::RobotModel::preset(n).map_err(|e| e.to_string()),
        )
        .unwrap();
        let ctx = SweepContext {
            model: &experiment.model,
            settings: &experiment.settings,
            previous: &experiment.previous,
        };
        let schema = sweep_schema();
        let encoder = RowGroupEncoder::new(&schema).unwrap();
        for sweep in &experiment.sweeps {
            let sampler = crate::region::Sampler::new(ctx.model, &sweep.region);
            let frames: Vec<DataFrame> = [(0, 300), (300, sweep.len())]
                .iter()
                .map(|&(a, b)| compute_range(&ctx, &sampler, a, b).unwrap())
                .collect();
            let mut serial = Vec::new();
            let mut writer = parquet_writer(&mut serial, &schema).unwrap();
            for f in &frames {
                writer.write_batch(f).unwrap();
            }
            writer.finish().unwrap();
            drop(writer);
            let dir = tempfile::tempdir().unwrap();
            let mut groups = frames.iter().map(|f| encoder.encode(f).unwrap());
            let names = write_parts(dir.path(), "s", sweep.len(), 1 << 20, &encoder, || {
                Ok(groups.next())
            })
            .unwrap();
            let pooled = std::fs::read(dir.path().join(&names[0])).unwrap();
            assert!(pooled == serial, "{}: the files differ", sweep.name);
            // Syncing along the way (here every 4 KiB, many times per file) changes no byte.
            let synced_dir = tempfile::tempdir().unwrap();
            let mut groups = frames.iter().map(|f| encoder.encode(f).unwrap());
            let every = Some(4096);
            let names = write_parts_syncing(
                synced_dir.path(),
                "s",
                sweep.len(),
                1 << 20,
                &encoder,
                every,
                || Ok(groups.next()),
            )
            .unwrap();
            assert!(
                serial.len() > 10 * 4096,
                "{}: too small to sync often",
                sweep.name
            );
            let synced = std::fs::read(synced_dir.path().join(&names[0])).unwrap();
            assert!(synced == serial, "{}: the synced file differs", sweep.name);
        }
    }

    #[test]
    fn a_frame_of_another_schema_is_refused() {
        let encoder = encoder();
        let floats = DataFrame::new(2, vec![Column::new("x".into(), [1.0f64, 2.0])]).unwrap();
        let error = encoder.encode(&floats).err().expect("refused");
        assert!(error.to_string().contains("x: f64"), "{error}");
        let renamed = DataFrame::new(1, vec![Column::new("y".into(), [1u64])]).unwrap();
        assert!(encoder.encode(&renamed).is_err());
    }

    #[test]
    fn a_failure_leaves_no_part_behind() {
        let dir = tempfile::tempdir().unwrap();
        let mut calls = 0;
        let error = write_parts(dir.path(), "s", 30, 10, &encoder(), || {
            calls += 1;
            if calls == 4 {
                return Err(AnalysisError::Experiment("computing failed".into()));
            }
            Ok(Some(frame(0, 5)))
        })
        .unwrap_err();
        assert!(error.to_string().contains("computing failed"), "{error}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        // Rows ending early and a row group crossing a part's end are errors too.
        let mut once = true;
        let short = write_parts(dir.path(), "s", 30, 10, &encoder(), || {
            Ok(std::mem::take(&mut once).then(|| frame(0, 10)))
        })
        .unwrap_err();
        assert!(short.to_string().contains("ended after 0 of 10"), "{short}");
        let crossing = write_parts(dir.path(), "s", 30, 10, &encoder(), || {
            Ok(Some(frame(0, 15)))
        })
        .unwrap_err();
        assert!(
            crossing.to_string().contains("crosses the end"),
            "{crossing}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
    #[test]
    fn a_failed_rewrite_keeps_the_previous_parts() {
        let dir = tempfile::tempdir().unwrap();
        let mut at = 0;
        let names = write_parts(dir.path(), "s", 30, 10, &encoder(), || {
            at += 10;
            Ok(Some(frame(at - 10, 10)))
        })
        .unwrap();
        let before: Vec<Vec<u8>> = names
            .iter()
            .map(|n| std::fs::read(dir.path().join(n)).unwrap())
            .collect();
        // The rewrite fails in its last part, after two parts are complete.
        let mut calls = 0;
        write_parts(dir.path(), "s", 30, 10, &encoder(), || {
            calls += 1;
            if calls == 3 {
                return Err(AnalysisError::Experiment("computing failed".into()));
            }
            Ok(Some(frame(100, 10)))
        })
        .unwrap_err();
        for (name, bytes) in names.iter().zip(&before) {
            assert!(
                &std::fs::read(dir.path().join(name)).unwrap() == bytes,
                "{name} changed"
            );
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }

    #[test]
    fn stale_files_are_only_those_of_the_same_stem() {
        let dir = tempfile::tempdir().unwrap();
        let all = [
            "s.parquet",
            "s.part-1-of-2.parquet",
            "s.part-2-of-2.parquet",
            "s.shard-1-of-2.parquet",
            "s.shard-1-of-2.part-1-of-2.parquet",
            "s-1cm.parquet",
            "s.b.parquet",
            ".s.parquet.x1.tmp",
            "run.json",
        ];
        for name in all {
            std::fs::write(dir.path().join(name), b"x").unwrap();
        }
        remove_stale(dir.path(), "s", &["s.parquet".to_string()]).unwrap();
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let mut expected: Vec<&str> = all
            .iter()
            .copied()
            .filter(|n| !n.starts_with("s.part-"))
            .collect();
        expected.sort();
        assert_eq!(left, expected);
    }
}
