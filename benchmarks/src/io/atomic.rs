//! Atomic file replacement: temporary file in the same directory, fsync, rename.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::error::{Error, Result};

/// Distinguishes temporary files of concurrent writers within one process.
static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically, creating missing parent directories.
///
/// The data goes to `.<name>.tmp.<pid>.<n>` beside `path`, is fsynced, then renamed over
/// `path` (atomic on POSIX within one filesystem); the directory is fsynced afterwards
/// where the platform allows. On any failure the temporary file is removed and the
/// error names `path` and the OS reason (e.g. "No space left on device", "Permission
/// denied"); the previous content of `path`, if any, is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::arg(path.display().to_string(), "not a file path"))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    fs::create_dir_all(parent).map_err(|e| Error::io(parent, "create directory", e))?;
    let (tmp, mut file) = create_temporary(parent, &name.to_string_lossy(), path)?;
    let result = (|| {
        write_atomic_to_file(&mut file, bytes, path)?;
        drop(file);
        fs::rename(&tmp, path).map_err(|e| Error::io(path, "rename into place", e))
    })();
    if result.is_err() {
        // Best effort: the error being reported matters more than a stray temp file.
        let _ = fs::remove_file(&tmp);
        return result;
    }
    sync_dir(parent);
    Ok(())
}

/// Creates a fresh temporary file beside the destination. The name mixes pid, a
/// counter and the clock so that writers on different machines sharing a directory
/// (e.g. sweep shards on NFS) do not collide; a collision is retried.
fn create_temporary(parent: &Path, name: &str, dest: &Path) -> Result<(PathBuf, File)> {
    let mut last = None;
    for _ in 0..8 {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let tmp = parent.join(format!(
            ".{name}.tmp.{}.{}.{nanos}",
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(Error::io(dest, "create temporary file for", e)),
        }
    }
    Err(Error::io(
        dest,
        "create temporary file for",
        last.unwrap_or_else(|| std::io::Error::other("name collisions")),
    ))
}

/// Writes all of `bytes` to an open `file` and fsyncs it; errors are reported against
/// `path` (the final destination). Exposed so full-disk handling can be exercised on
/// `/dev/full`.
pub fn write_atomic_to_file(file: &mut File, bytes: &[u8], path: &Path) -> Result<()> {
    file.write_all(bytes)
        .map_err(|e| Error::io(path, "write", e))?;
    file.flush().map_err(|e| Error::io(path, "write", e))?;
    file.sync_all().map_err(|e| Error::io(path, "sync", e))
}

/// Makes the rename durable; some filesystems refuse directory fsync, which is harmless.
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces_without_leaving_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/dir/a.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
    }

    #[test]
    fn unwritable_destination_is_reported_with_path() {
        // The parent "directory" is a regular file, so creation fails even as root.
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("blocker");
        fs::write(&blocker, b"x").unwrap();
        let path = blocker.join("out.json");
        let err = write_atomic(&path, b"{}").unwrap_err().to_string();
        assert!(err.contains("blocker"), "{err}");
        assert!(err.contains("cannot create directory"), "{err}");
    }

    #[test]
    fn existing_file_survives_failed_rename() {
        // Renaming a file onto a non-empty directory fails; the directory must survive.
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("keep"), b"k").unwrap();
        let err = write_atomic(&target, b"data").unwrap_err().to_string();
        assert!(err.contains("rename into place"), "{err}");
        assert_eq!(fs::read(target.join("keep")).unwrap(), b"k");
        let leftovers = fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 1, "temporary file was not cleaned up");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn full_disk_is_reported_not_ignored() {
        let mut full = OpenOptions::new().write(true).open("/dev/full").unwrap();
        let err = write_atomic_to_file(&mut full, &[0u8; 4096], Path::new("out/x.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("out/x.npy: cannot write"), "{err}");
        assert!(err.contains("No space left"), "{err}");
    }
}
