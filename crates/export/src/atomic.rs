//! Atomic file replacement: write a sibling temporary file, sync it, rename it over the target.
//!
//! The temporary file lives in the target's directory because a rename is only atomic within one
//! file system. `NamedTempFile` deletes it on drop, so every early return (encoder error, failed
//! sync, failed rename) cleans up without further code.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::ExportError;

/// Writes `path` by running `write` on a fresh temporary file and renaming it into place.
pub(crate) fn write_atomic<F>(path: &Path, write: F) -> Result<(), ExportError>
where
    F: FnOnce(&mut File) -> Result<(), ExportError>,
{
    write_atomic_with(path, |p, e| ExportError::io(p, e), write)
}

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

/// A file written and synced under a hidden temporary name beside its target, not yet renamed
/// into place: [`StagedFile::commit`] does that. Dropping it (an error elsewhere, a panic)
/// removes the temporary file, so a set of files can be staged one by one and committed only
/// when all of them are complete.
#[derive(Debug)]
pub struct StagedFile {
    temp: tempfile::NamedTempFile,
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
        temp,
        path: path.to_path_buf(),
    })
}
