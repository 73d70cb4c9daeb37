//! The atomic report writer: everything is staged in a sibling temporary directory and swapped
//! into place on [`ReportWriter::commit`]; an interrupted or failed run leaves the previous report
//! intact.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;

use crate::document::Document;
use crate::error::{ReportError, Result};
use crate::style::PlotFiles;

/// Value of the manifest's `generator` field; a directory is only ever replaced if it is empty
/// or holds a manifest with this generator and nothing but the files that manifest lists.
pub const GENERATOR: &str = "urkin-report";

/// Name of the manifest file in every report.
pub const MANIFEST: &str = "manifest.json";

/// What produced a file: recorded in the manifest for the report and for every file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Default)]
pub struct Provenance {
    /// Experiment name, e.g. `"singularity-sweep"`.
    pub experiment: String,
    /// Robot preset or model names involved.
    pub robots: Vec<String>,
    /// Random seed, if the experiment is randomised.
    pub seed: Option<u64>,
    /// The urkin version that produced it (e.g. `env!("CARGO_PKG_VERSION")` of the CLI).
    pub urkin_version: String,
}

/// One file of the manifest.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ManifestEntry {
    /// Path relative to the report directory, `/`-separated.
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// `png`, `svg`, `markdown`, `html`, `json`, `csv`, `text` or `other` (from the extension).
    pub kind: String,
    /// What the file shows (caller-supplied; empty when not described).
    pub description: String,
    /// What produced it (the file's own, or the report's).
    pub provenance: Provenance,
}

/// The manifest written as `manifest.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Manifest {
    /// Always [`GENERATOR`].
    pub generator: String,
    /// The report crate's version.
    pub generator_version: String,
    /// The document title.
    pub title: String,
    /// The report-wide provenance.
    pub provenance: Provenance,
    /// Every file in the report except the manifest itself, sorted by path.
    pub files: Vec<ManifestEntry>,
}

#[derive(Debug, Clone)]
struct FileMeta {
    description: String,
    provenance: Option<Provenance>,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A report being built in a staging directory beside its final place.
///
/// Draw plots into [`ReportWriter::dir`], describe them, then [`commit`](ReportWriter::commit)
/// with the [`Document`]. Dropping the writer without committing removes the staging directory
/// and leaves any previous report untouched.
#[derive(Debug)]
pub struct ReportWriter {
    out: PathBuf,
    staging: PathBuf,
    provenance: Provenance,
    files: BTreeMap<String, FileMeta>,
    /// Files described twice (or whose names differ only in case, the same file on macOS and
    /// Windows): two figures wrote one file, so [`commit`](ReportWriter::commit) refuses.
    collisions: Vec<String>,
    /// The staging directory, listed for removal if the process is interrupted
    /// ([`urkin_atomic_files::remove_staged`]) until the swap starts.
    listed: Option<urkin_atomic_files::StagedPath>,
    done: bool,
}

impl ReportWriter {
    /// Starts a report that will replace `out` on commit; creates the staging directory
    /// `.<out>.urkin-<ns>-<pid>.<n>.tmp` (and `out`'s parent if needed), first removing the
    /// staging directories there of runs that were killed outright.
    ///
    /// Errors if `out` exists and is not a directory, or is a non-empty directory that is not a
    /// report written by this crate, or is such a report but holds files (or empty directories)
    /// its manifest does not list: replacing deletes the whole directory, so unrelated data is
    /// never deleted. The check is repeated just before the swap in
    /// [`commit`](Self::commit).
    pub fn create(out: impl AsRef<Path>, provenance: Provenance) -> Result<Self> {
        let out = out.as_ref().to_path_buf();
        let name = out
            .file_name()
            .ok_or_else(|| ReportError::Report {
                path: out.clone(),
                reason: "output path has no final component".into(),
            })?
            .to_string_lossy()
            .into_owned();
        check_replaceable(&out)?;
        let parent = out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| Path::new("."));
        fs::create_dir_all(parent).map_err(|e| ReportError::io(parent, e))?;
        // Best effort: an unlistable parent fails just below, naming itself.
        let _ = urkin_atomic_files::remove_abandoned(parent);
        let staging = parent.join(urkin_atomic_files::staging_dir_name(
            &name,
            &COUNTER.fetch_add(1, Ordering::Relaxed).to_string(),
        ));
        fs::create_dir(&staging).map_err(|e| ReportError::io(&staging, e))?;
        let listed = Some(urkin_atomic_files::StagedPath::register(&staging));
        Ok(Self {
            out,
            staging,
            provenance,
            files: BTreeMap::new(),
            collisions: Vec::new(),
            listed,
            done: false,
        })
    }

    /// The staging directory: pass it to the plot functions.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// The final report directory.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Records a description (and optionally a provenance other than the report's) for a file
    /// in the staging directory, for the manifest.
    ///
    /// Every file is described once: describing a file again (or one whose name differs only in
    /// case) means two figures or data files were written under one name, the later one
    /// replacing the earlier; [`commit`](Self::commit) then fails, naming both.
    pub fn describe(
        &mut self,
        file: impl Into<String>,
        description: impl Into<String>,
        provenance: Option<Provenance>,
    ) {
        let file = file.into();
        let meta = FileMeta {
            description: description.into(),
            provenance,
        };
        let lower = file.to_lowercase();
        if let Some((old, m)) = self.files.iter().find(|(k, _)| k.to_lowercase() == lower) {
            let what = |name: &str, m: &FileMeta| match &m.provenance {
                Some(p) => format!("{name} ({}, experiment {})", m.description, p.experiment),
                None => format!("{name} ({})", m.description),
            };
            self.collisions
                .push(format!("{} and {}", what(old, m), what(&file, &meta)));
            return;
        }
        self.files.insert(file, meta);
    }

    /// [`describe`](Self::describe) for both files of a plot.
    pub fn describe_plot(
        &mut self,
        files: &PlotFiles,
        description: &str,
        provenance: Option<Provenance>,
    ) {
        self.describe(files.png.clone(), description, provenance.clone());
        self.describe(files.svg.clone(), description, provenance);
    }

    /// Writes an extra file (e.g. a CSV of the data behind a plot) into the staging directory
    /// and describes it. `name` must be a plain file name.
    pub fn write_file(
        &mut self,
        name: &str,
        bytes: &[u8],
        description: &str,
        provenance: Option<Provenance>,
    ) -> Result<()> {
        crate::render::check_stem(name)?;
        if matches!(name, "index.md" | "index.html" | MANIFEST) {
            return Err(ReportError::Report {
                path: self.staging.join(name),
                reason: "reserved file name".into(),
            });
        }
        let path = self.staging.join(name);
        fs::write(&path, bytes).map_err(|e| ReportError::io(&path, e))?;
        self.describe(name, description, provenance);
        Ok(())
    }

    /// Writes `index.md`, `index.html` and `manifest.json`, checks that every file the document
    /// links to exists, and swaps the staged report into place. Returns the manifest.
    ///
    /// On any error the previous report (if any) is left as it was and the staging directory is
    /// removed.
    pub fn commit(mut self, doc: &Document) -> Result<Manifest> {
        if let Some(first) = self.collisions.first() {
            return Err(ReportError::Report {
                path: self.out.clone(),
                reason: format!(
                    "{} file name(s) would be written twice, the later file replacing the \
                     earlier: {first}{}; give the files distinct names (report figures are named \
                     <experiment>-<sweep>-<map>: rename an experiment or a sweep)",
                    self.collisions.len(),
                    if self.collisions.len() > 1 {
                        " (and more)"
                    } else {
                        ""
                    }
                ),
            });
        }
        for f in doc.linked_files() {
            if !is_plain_relative(f) || !self.staging.join(f).is_file() {
                return Err(ReportError::Report {
                    path: self.out.join(f),
                    reason: "the document links to a file that is not in the report".into(),
                });
            }
        }
        for f in self.files.keys() {
            if !self.staging.join(f).is_file() {
                return Err(ReportError::Report {
                    path: self.out.join(f),
                    reason: "a described file was never written".into(),
                });
            }
        }
        self.write("index.md", doc.to_markdown().as_bytes())?;
        self.write("index.html", doc.to_html().as_bytes())?;
        self.describe("index.md", "the report (Markdown)", None);
        self.describe("index.html", "the report (self-contained HTML)", None);

        let mut files = Vec::new();
        list_files(&self.staging, "", &mut files)?;
        let mut entries = Vec::new();
        for (rel, bytes) in files {
            if rel == MANIFEST {
                continue;
            }
            let meta = self.files.get(&rel);
            entries.push(ManifestEntry {
                kind: kind_of(&rel).to_string(),
                description: meta.map(|m| m.description.clone()).unwrap_or_default(),
                provenance: meta
                    .and_then(|m| m.provenance.clone())
                    .unwrap_or_else(|| self.provenance.clone()),
                path: rel,
                bytes,
            });
        }
        entries.sort_by(|a, b| a.path.cmp(&b.path));
        let manifest = Manifest {
            generator: GENERATOR.to_string(),
            generator_version: env!("CARGO_PKG_VERSION").to_string(),
            title: doc.title.clone(),
            provenance: self.provenance.clone(),
            files: entries,
        };
        let json = serde_json::to_vec_pretty(&manifest).map_err(|e| ReportError::Json {
            path: self.staging.join(MANIFEST),
            source: e,
        })?;
        self.write(MANIFEST, &json)?;
        sync_tree(&self.staging)?;
        // From here an interruption must not remove the staging directory: once the previous
        // report is moved aside, the staging directory is the only complete report.
        self.listed = None;
        self.swap()?;
        self.done = true;
        Ok(manifest)
    }

    fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.staging.join(name);
        fs::write(&path, bytes).map_err(|e| ReportError::io(&path, e))
    }

    /// Replaces `out` by the staging directory, keeping the old one until the new one is in place.
    fn swap(&self) -> Result<()> {
        check_replaceable(&self.out)?;
        let backup = if self.out.exists() {
            let name = self
                .out
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let backup = self
                .staging
                .with_file_name(format!("{name}.old-{}", unique()));
            fs::rename(&self.out, &backup).map_err(|e| ReportError::io(&self.out, e))?;
            Some(backup)
        } else {
            None
        };
        if let Err(e) = fs::rename(&self.staging, &self.out) {
            if let Some(b) = &backup {
                // Put the previous report back; if even that fails, say where it is.
                if let Err(e2) = fs::rename(b, &self.out) {
                    return Err(ReportError::Report {
                        path: self.out.clone(),
                        reason: format!(
                            "moving the new report into place failed ({e}) and restoring the previous one failed ({e2}); it is at {}",
                            b.display()
                        ),
                    });
                }
            }
            return Err(ReportError::io(&self.out, e));
        }
        if let Some(b) = backup {
            // The new report is in place; a leftover backup is untidy but harmless.
            let _ = fs::remove_dir_all(&b);
        }
        if let Some(parent) = self.out.parent() {
            sync_dir(parent);
        }
        Ok(())
    }
}

impl Drop for ReportWriter {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// `<pid>-<n>`, unique within this machine's running processes.
fn unique() -> String {
    format!(
        "{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// A relative path without `..`, root or drive components.
fn is_plain_relative(p: &str) -> bool {
    let path = Path::new(p);
    !p.is_empty()
        && path
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
}

/// How many foreign files an error lists.
const FOREIGN_SHOWN: usize = 5;

/// `out` may be replaced: absent, an empty directory, or a report of ours that holds nothing
/// but the files its manifest lists (replacing deletes the whole directory, so a file the user
/// added, e.g. notes or their own data, must stop it).
fn check_replaceable(out: &Path) -> Result<()> {
    let refuse = |reason: &str| {
        Err(ReportError::Report {
            path: out.to_path_buf(),
            reason: reason.to_string(),
        })
    };
    let meta = match fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(ReportError::io(out, e)),
    };
    if !meta.is_dir() {
        return refuse("exists and is not a directory; refusing to replace it");
    }
    let mut entries = fs::read_dir(out).map_err(|e| ReportError::io(out, e))?;
    if entries.next().is_none() {
        return Ok(());
    }
    let manifest = out.join(MANIFEST);
    let value = fs::read(&manifest)
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .filter(|v| v.get("generator").and_then(|g| g.as_str()) == Some(GENERATOR));
    let Some(value) = value else {
        return refuse(
            "is a non-empty directory that is not an urkin report; refusing to replace it",
        );
    };
    let mut listed: std::collections::BTreeSet<String> = value
        .get("files")
        .and_then(|f| f.as_array())
        .into_iter()
        .flatten()
        .filter_map(|e| e.get("path").and_then(|p| p.as_str()).map(String::from))
        .collect();
    listed.insert(MANIFEST.to_string());
    let mut foreign = Vec::new();
    foreign_files(out, "", &listed, &mut foreign)?;
    if foreign.is_empty() {
        return Ok(());
    }
    let mut shown = foreign
        .iter()
        .take(FOREIGN_SHOWN)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if foreign.len() > FOREIGN_SHOWN {
        shown.push_str(&format!(", ... ({} in all)", foreign.len()));
    }
    refuse(&format!(
        "holds files its manifest.json does not list ({shown}); refusing to replace the report, \
         which would delete them: move them out of the report directory, or write the report \
         elsewhere"
    ))
}

/// Collects the entries under `dir` that are not among `listed` (manifest paths, relative,
/// `/`-separated), sorted: files, symlinks and other entries not listed, and directories that
/// are empty and hold no listed file (shown with a trailing `/`).
fn foreign_files(
    dir: &Path,
    prefix: &str,
    listed: &std::collections::BTreeSet<String>,
    out: &mut Vec<String>,
) -> Result<()> {
    let mut entries = Vec::new();
    for (rel, e) in dir_entries(dir, prefix)? {
        // The entry itself, not a symlink's target: a link to a directory is not descended.
        let is_dir = e
            .file_type()
            .map_err(|err| ReportError::io(e.path(), err))?
            .is_dir();
        entries.push((rel, e.path(), is_dir));
    }
    entries.sort();
    for (rel, path, is_dir) in entries {
        if is_dir {
            let before = out.len();
            foreign_files(&path, &rel, listed, out)?;
            let inside = format!("{rel}/");
            if out.len() == before && !listed.iter().any(|l| l.starts_with(&inside)) {
                out.push(inside);
            }
        } else if !listed.contains(&rel) && !is_os_metadata(&rel) {
            out.push(rel);
        }
    }
    Ok(())
}

/// Files a desktop leaves in any folder it shows (Finder's `.DS_Store` and `._*` resource forks,
/// Windows Explorer's `Thumbs.db` and `desktop.ini`): not the user's data, so they do not stop a
/// report from being replaced.
fn is_os_metadata(rel: &str) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    matches!(name, ".DS_Store" | "Thumbs.db" | "desktop.ini") || name.starts_with("._")
}

/// Every file under `dir` with its size, as `/`-separated relative paths.
fn list_files(dir: &Path, prefix: &str, out: &mut Vec<(String, u64)>) -> Result<()> {
    for (rel, e) in dir_entries(dir, prefix)? {
        let meta = e.metadata().map_err(|err| ReportError::io(e.path(), err))?;
        if meta.is_dir() {
            list_files(&e.path(), &rel, out)?;
        } else {
            out.push((rel, meta.len()));
        }
    }
    Ok(())
}

/// The entries of `dir`, each with its `/`-separated path below the report (`prefix` is `dir`'s).
fn dir_entries(dir: &Path, prefix: &str) -> Result<Vec<(String, fs::DirEntry)>> {
    let mut entries = Vec::new();
    for e in fs::read_dir(dir).map_err(|e| ReportError::io(dir, e))? {
        let e = e.map_err(|e| ReportError::io(dir, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let rel = if prefix.is_empty() {
            name
        } else {
            format!("{prefix}/{name}")
        };
        entries.push((rel, e));
    }
    Ok(entries)
}

/// The manifest kind of a file, from its extension.
fn kind_of(path: &str) -> &'static str {
    let ext = Path::new(path)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "png" => "png",
        "svg" => "svg",
        "md" => "markdown",
        "html" | "htm" => "html",
        "json" => "json",
        "csv" => "csv",
        "txt" => "text",
        _ => "other",
    }
}

/// Flushes every file under `dir` (and the directories themselves, where the OS allows) to disk.
fn sync_tree(dir: &Path) -> Result<()> {
    for e in fs::read_dir(dir).map_err(|e| ReportError::io(dir, e))? {
        let e = e.map_err(|e| ReportError::io(dir, e))?;
        let path = e.path();
        if path.is_dir() {
            sync_tree(&path)?;
        } else {
            fs::File::open(&path)
                .and_then(|f| f.sync_all())
                .map_err(|err| ReportError::io(&path, err))?;
        }
    }
    sync_dir(dir);
    Ok(())
}

/// Best-effort directory sync (not possible on every platform).
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(f) = fs::File::open(dir) {
        let _ = f.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}
