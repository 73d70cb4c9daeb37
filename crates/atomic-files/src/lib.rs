//! Atomic file replacement for urkin: write a sibling temporary file, sync it, rename it over the
//! target, so a reader never sees a half-written file and a failed write leaves the old contents.
//!
//! The temporary file lives in the target's directory because a rename is only atomic within one
//! file system. `NamedTempFile` deletes it on drop, so every early return (encoder error, failed
//! sync, failed rename) cleans up without further code. An interrupted process unwinds nothing,
//! so every temporary path is also listed in a process-wide registry that a signal handler
//! empties with [`remove_staged`].
//!
//! Every function takes the caller's error type and a function that turns an I/O failure on the
//! target into it, so the exporters, the sweeps and the report each keep their own errors.
//!
//! ```
//! use std::io::Write;
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("table.csv");
//! urkin_atomic_files::write_atomic_with(
//!     &path,
//!     |p, e| format!("{}: {e}", p.display()),
//!     |file| writeln!(file, "t,q1").map_err(|e| e.to_string()),
//! )
//! .unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "t,q1\n");
//! ```

#![warn(missing_docs)]

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Writes `path` atomically with the caller's error type: `write` fills a fresh temporary file
/// in the target's directory, which is then synced and renamed over `path`. On any error the
/// temporary file is removed and `path` is left as it was. `io_error` turns an I/O failure on
/// `path` into `E`.
pub fn write_atomic_with<E, F>(
    path: &Path,
    io_error: impl Fn(&Path, std::io::Error) -> E,
    write: F,
) -> Result<(), E>
where
    F: FnOnce(&mut File) -> Result<(), E>,
{
    stage_with(path, &io_error, write)?.commit(io_error)
}

/// The temporary files and directories this process has made and not yet renamed into place or
/// removed, for [`remove_staged`]: an interrupted process unwinds nothing, so whatever catches
/// the signal removes them.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn staged_paths() -> MutexGuard<'static, Vec<PathBuf>> {
    // The list stays consistent even if a holder panicked: every change is one push or remove.
    STAGED
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A temporary path listed for [`remove_staged`] while this value lives. [`stage_with`] lists its
/// files itself; a writer that stages a whole directory lists it with this.
#[derive(Debug)]
pub struct StagedPath(PathBuf);

impl StagedPath {
    /// Lists `path` until the returned value is dropped.
    pub fn register(path: impl Into<PathBuf>) -> StagedPath {
        let path = path.into();
        staged_paths().push(path.clone());
        StagedPath(path)
    }
}

impl Drop for StagedPath {
    fn drop(&mut self) {
        let mut paths = staged_paths();
        if let Some(i) = paths.iter().position(|p| *p == self.0) {
            paths.swap_remove(i);
        }
    }
}

/// Removes every temporary file and directory still listed (see [`StagedPath`]); returns how many
/// it removed. For a signal handler on its way to ending the process: the targets keep their old
/// contents, and no partial file is left behind.
///
/// The list stays locked afterwards, until the process ends: a thread about to commit a file, or
/// to take a path off the list before moving it into place (the report's directory swap), waits
/// instead of racing the removal, so nothing that was already renamed into place, and nothing
/// that is about to be, is removed.
pub fn remove_staged() -> usize {
    let paths = staged_paths();
    let removed = paths
        .iter()
        .filter(|path| {
            let removed = match std::fs::symlink_metadata(path) {
                Ok(meta) if meta.is_dir() => std::fs::remove_dir_all(path),
                Ok(_) => std::fs::remove_file(path),
                Err(e) => Err(e),
            };
            removed.is_ok()
        })
        .count();
    std::mem::forget(paths);
    removed
}

/// A file written and synced under a hidden temporary name beside its target, not yet renamed
/// into place: [`StagedFile::commit`] does that. Dropping it (an error elsewhere, a panic)
/// removes the temporary file, so a set of files can be staged one by one and committed only
/// when all of them are complete.
#[derive(Debug)]
pub struct StagedFile {
    // Dropped first: the file is gone before its name leaves the list. Closed once synced, so a
    // run that stages many parts holds no descriptor for each.
    temp: tempfile::TempPath,
    listed: StagedPath,
    path: PathBuf,
}

impl StagedFile {
    /// The target path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the file over its target (atomic within the directory) and syncs the directory.
    pub fn commit<E>(self, io_error: impl Fn(&Path, std::io::Error) -> E) -> Result<(), E> {
        let dir = parent_dir(&self.path).to_path_buf();
        self.temp
            .persist(&self.path)
            .map_err(|e| io_error(&self.path, e.error))?;
        // Listed through the rename: an interrupt meanwhile either removed the temporary file
        // first (the rename then fails, the target keeps its old contents) or found it renamed.
        drop(self.listed);
        // Make the rename itself durable. Best effort: not every platform can open a directory.
        #[cfg(unix)]
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Runs `write` on a fresh temporary file beside `path` and syncs it; the result is committed
/// (renamed over `path`) by [`StagedFile::commit`]. On any error the temporary file is removed.
pub fn stage_with<E, F>(
    path: &Path,
    io_error: impl Fn(&Path, std::io::Error) -> E,
    write: F,
) -> Result<StagedFile, E>
where
    F: FnOnce(&mut File) -> Result<(), E>,
{
    let dir = parent_dir(path);
    let file_name = path
        .file_name()
        .ok_or_else(|| {
            io_error(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name"),
            )
        })?
        .to_string_lossy()
        .into_owned();

    // Renaming over a device, a pipe or a link would replace that node (with `/dev/full`, say, a
    // regular file) instead of writing to what it stands for; a directory cannot be replaced.
    if let Ok(meta) = std::fs::symlink_metadata(path)
        && !meta.is_file()
    {
        let kind = if meta.is_dir() {
            "a directory"
        } else if meta.file_type().is_symlink() {
            "a symbolic link"
        } else {
            "a device, pipe or socket"
        };
        return Err(io_error(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("it is {kind}, not a regular file; urkin writes only regular files"),
            ),
        ));
    }

    // A dot prefix hides the partial file from casual listings and from globs such as `*.csv`.
    let prefix = format!(".{file_name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // tempfile creates 0600 files; ask for 0666 so the umask decides, as for File::create.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut temp = builder.tempfile_in(dir).map_err(|e| io_error(path, e))?;
    let listed = StagedPath::register(temp.path());

    // Replacing a file keeps its permissions, as an in-place rewrite would.
    if let Ok(meta) = std::fs::metadata(path)
        && meta.is_file()
    {
        temp.as_file()
            .set_permissions(meta.permissions())
            .map_err(|e| io_error(path, e))?;
    }

    write(temp.as_file_mut())?;

    let file = temp.as_file_mut();
    file.flush().map_err(|e| io_error(path, e))?;
    file.sync_all().map_err(|e| io_error(path, e))?;
    Ok(StagedFile {
        temp: temp.into_temp_path(),
        listed,
        path: path.to_path_buf(),
    })
}
