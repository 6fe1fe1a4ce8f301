//! The one atomic file writer of weft (both crates write through it): the data goes to a
//! uniquely named temporary file in the target's own folder, is flushed to disk, and is renamed
//! over the target only when complete — so a failed or interrupted write never leaves a broken
//! file or loses the old one. Built on `tempfile` (unique names, removal on failure, `persist`).

use std::path::Path;

/// Writes `path` atomically: `write` fills a temporary file (given its path; the name keeps
/// `path`'s extension, so format-by-extension writers work), which then replaces `path`.
/// Errors are the writer's message, or the file system's.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let suffix = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(&suffix)
        .tempfile_in(dir)
        .map_err(|e| e.to_string())?;
    write(tmp.path())?;
    // The writer may have replaced the file by path; sync what is there now.
    std::fs::File::open(tmp.path())
        .and_then(|f| f.sync_all())
        .map_err(|e| e.to_string())?;
    tmp.persist(path).map_err(|e| e.error.to_string())?;
    Ok(())
}

/// [`write_atomic`] for bytes already in memory.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_keeps_the_old_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.png");
        std::fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |tmp| {
            std::fs::write(tmp, b"half").unwrap();
            Err("disk full".into())
        });
        assert_eq!(r, Err("disk full".into()));
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_bytes_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn temporary_keeps_the_extension() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.b.exr");
        write_atomic(&p, |tmp| {
            assert_eq!(tmp.extension().unwrap(), "exr");
            assert_eq!(tmp.parent().unwrap(), dir.path());
            std::fs::write(tmp, b"x").map_err(|e| e.to_string())
        })
        .unwrap();
    }
}
