//! Atomic file replacement for urkin: write a sibling temporary file, sync it, rename it over the
//! target, so a reader never sees a half-written file and a failed write leaves the old contents.
//!
//! The temporary file lives in the target's directory because a rename is only atomic within one
//! file system. `NamedTempFile` deletes it on drop, so every early return (encoder error, failed
//! sync, failed rename) cleans up without further code. An interrupted process unwinds nothing,
//! so every temporary path is also listed in a process-wide registry that a signal handler
//! empties with [`remove_staged`].
//!
//! A process killed outright (SIGKILL, a node failure) runs no handler at all. Each temporary
//! name therefore carries its writer's PID namespace and PID (`.NAME.urkin-NS-PID.XXXXXX.tmp`),
//! and the first file a run stages in a directory removes the temporary files there whose writer
//! is gone ([`remove_abandoned`]); a live writer's files, or those whose writer cannot be checked,
//! stay.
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

    // Best effort: a directory that cannot be listed still takes the new file.
    remove_abandoned_once(dir);

    // A dot prefix hides the partial file from casual listings and from globs such as `*.csv`.
    let prefix = format!(".{file_name}.{}.", writer_tag());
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

/// The tag in this process's temporary names: `urkin-NS-PID`, NS being the PID namespace's inode
/// (0 where there is none to read, and then no later run removes the files: it cannot check).
fn writer_tag() -> String {
    format!(
        "urkin-{}-{}",
        pid_namespace().unwrap_or(0),
        std::process::id()
    )
}

/// The inode of this process's PID namespace: two runs see each other's PIDs only when it is
/// the same (containers on one host differ).
/// Read once: it names every temporary file this process stages.
fn pid_namespace() -> Option<u64> {
    static NAMESPACE: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();
    *NAMESPACE.get_or_init(|| {
        let link = std::fs::read_link("/proc/self/ns/pid").ok()?;
        let text = link.to_str()?;
        text.strip_prefix("pid:[")?.strip_suffix(']')?.parse().ok()
    })
}

/// The writer of a temporary name this crate made: `(namespace, pid)`.
fn writer_of(name: &str) -> Option<(u64, u32)> {
    if !name.starts_with('.') || !name.ends_with(".tmp") {
        return None;
    }
    let (_, tag) = name.rsplit_once(".urkin-")?;
    let (namespace, rest) = tag.split_once('-')?;
    let (pid, _) = rest.split_once('.')?;
    Some((namespace.parse().ok()?, pid.parse().ok()?))
}

/// Whether a temporary file's writer has certainly ended: same PID namespace as this process
/// (else its PID means nothing here), not this process, and no such process now. A reused PID
/// keeps the file, on the safe side.
fn writer_is_gone(namespace: u64, pid: u32) -> bool {
    namespace != 0
        && Some(namespace) == pid_namespace()
        && pid != std::process::id()
        && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Removes, from `dir`, the temporary files and directories left by urkin runs that ended
/// without cleaning up (killed outright); returns what it removed. The files of a run still
/// alive, and names not made by this crate, are never touched.
pub fn remove_abandoned(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let Some((namespace, pid)) = name.to_str().and_then(writer_of) else {
            continue;
        };
        if !writer_is_gone(namespace, pid) {
            continue;
        }
        let path = entry.path();
        let gone = match entry.file_type() {
            Ok(kind) if kind.is_dir() => std::fs::remove_dir_all(&path),
            Ok(_) => std::fs::remove_file(&path),
            Err(e) => Err(e),
        };
        if gone.is_ok() {
            removed.push(path);
        }
    }
    Ok(removed)
}

/// [`remove_abandoned`] the first time this process stages a file in `dir`.
fn remove_abandoned_once(dir: &Path) {
    static SWEPT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    let mut swept = SWEPT
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if swept.iter().any(|d| d == dir) {
        return;
    }
    swept.push(dir.to_path_buf());
    let _ = remove_abandoned(dir);
}

/// A name for a temporary directory beside `target` (hidden, tagged like the files, so that
/// [`remove_abandoned`] knows its writer): `.NAME.urkin-NS-PID.SUFFIX.tmp`.
pub fn staging_dir_name(target: &str, suffix: &str) -> String {
    format!(".{target}.{}.{suffix}.tmp", writer_tag())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, b"partial").unwrap();
        path
    }

    /// A PID no process can have: above the kernel's maximum.
    fn dead_pid() -> u32 {
        let max: u32 = std::fs::read_to_string("/proc/sys/kernel/pid_max")
            .ok()
            .and_then(|t| t.trim().parse().ok())
            .unwrap_or(4_194_304);
        max + 1
    }

    #[test]
    fn a_temporary_name_records_its_writer() {
        let name = format!(".run.json.{}.a1B2c3.tmp", writer_tag());
        let (namespace, pid) = writer_of(&name).unwrap();
        assert_eq!(pid, std::process::id());
        assert_eq!(Some(namespace), pid_namespace().or(Some(0)));
        assert_eq!(writer_of(".run.json.x1.tmp"), None);
        assert_eq!(writer_of("run.json.urkin-1-2.x.tmp"), None, "not hidden");
        assert_eq!(writer_of(".run.json.urkin-1-2.x.parquet"), None);
    }

    #[test]
    fn only_the_files_of_ended_writers_are_removed() {
        let Some(namespace) = pid_namespace() else {
            return; // No /proc: nothing can be checked, and nothing is removed.
        };
        let dir = tempfile::tempdir().unwrap();
        let dead = touch(
            dir.path(),
            &format!(".a.csv.urkin-{namespace}-{}.x1.tmp", dead_pid()),
        );
        let dead_dir = dir.path().join(staging_dir_name("report", "7"));
        let dead_dir = PathBuf::from(dead_dir.to_str().unwrap().replace(
            &format!("-{}.", std::process::id()),
            &format!("-{}.", dead_pid()),
        ));
        std::fs::create_dir(&dead_dir).unwrap();
        touch(&dead_dir, "index.md");
        let mine = touch(dir.path(), &format!(".b.csv.{}.x2.tmp", writer_tag()));
        let init = touch(dir.path(), &format!(".c.csv.urkin-{namespace}-1.x3.tmp"));
        let elsewhere = touch(
            dir.path(),
            &format!(".d.csv.urkin-{}-{}.x4.tmp", namespace + 1, dead_pid()),
        );
        let foreign = touch(dir.path(), ".e.csv.x5.tmp");
        let result = touch(dir.path(), "a.csv");

        let mut removed = remove_abandoned(dir.path()).unwrap();
        removed.sort();
        let mut expected = vec![dead.clone(), dead_dir.clone()];
        expected.sort();
        assert_eq!(removed, expected);
        assert!(!dead.exists() && !dead_dir.exists());
        for kept in [mine, init, elsewhere, foreign, result] {
            assert!(kept.exists(), "{} was removed", kept.display());
        }
    }

    #[test]
    fn staging_a_file_clears_what_a_killed_run_left_in_its_directory() {
        let Some(namespace) = pid_namespace() else {
            return;
        };
        let dir = tempfile::tempdir().unwrap();
        let dead = touch(
            dir.path(),
            &format!(".x.csv.urkin-{namespace}-{}.q.tmp", dead_pid()),
        );
        write_atomic_with(
            &dir.path().join("y.csv"),
            |_, e| e,
            |file| file.write_all(b"t\n"),
        )
        .unwrap();
        assert!(!dead.exists());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["y.csv"]);
    }
}
