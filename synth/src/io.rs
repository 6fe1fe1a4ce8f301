//! The one file reader and the one atomic file writer of weft (both crates go through them).
//!
//! Reading: [`read_input`] opens only regular files (a FIFO or a device would block or never
//! end), refuses files larger than the memory limit, and reads them whole.
//!
//! Writing: [`write_atomic`] streams the data into a uniquely named temporary file in the
//! target's own folder, checks every write, flushes, fsyncs, and only then renames it over the
//! target — so a full disk, an I/O error or an interrupted run never leaves a broken file and
//! never loses the old one. Temporary files are registered while they exist so that a signal
//! handler ([`remove_temporaries`]) can delete them before the process exits. [`check_output`]
//! tells, before any work starts, whether a path can be written at all.
//!
//! Fault injection (for the write-path tests): the environment variable `WEFT_FAULT_INJECT`
//! set to `write-error-at=N` makes every temporary file's writer fail with "No space left on
//! device" once N bytes have been written; `pause-mid-write=MS` sleeps MS milliseconds after
//! the first byte is written (so a test can deliver a signal mid-write).

use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Paths of the temporary files being written now, for [`remove_temporaries`].
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Reads a whole input file: regular files only, no larger than [`crate::memory::limit`].
/// Errors are one line without the path (callers name the file).
pub fn read_input(path: &Path) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err(if meta.is_dir() {
            "is a directory, not a file".into()
        } else {
            "is not a regular file (a FIFO, socket or device would block)".into()
        });
    }
    crate::memory::check("reading the file", meta.len())?;
    std::fs::read(path).map_err(|e| e.to_string())
}

/// [`read_input`] for text: the file must be UTF-8.
pub fn read_text(path: &Path) -> Result<String, String> {
    String::from_utf8(read_input(path)?).map_err(|e| {
        format!(
            "is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

/// [`read_input`] for text in UTF-8, or UTF-16 with a byte-order mark, or failing those
/// Latin-1 (ISO 8859-1: every byte one character, as old OBJ and MTL exporters write): the
/// text and the encoding's name when it was not UTF-8.
pub fn read_text_any(path: &Path) -> Result<(String, Option<&'static str>), String> {
    let bytes = read_input(path)?;
    let utf16 = |be: bool| -> String {
        let units: Vec<u16> = bytes[2..]
            .chunks_exact(2)
            .map(|c| {
                if be {
                    u16::from_be_bytes([c[0], c[1]])
                } else {
                    u16::from_le_bytes([c[0], c[1]])
                }
            })
            .collect();
        String::from_utf16_lossy(&units)
    };
    match bytes.get(..2) {
        Some([0xfe, 0xff]) => return Ok((utf16(true), Some("UTF-16 (big-endian)"))),
        Some([0xff, 0xfe]) => return Ok((utf16(false), Some("UTF-16 (little-endian)"))),
        _ => {}
    }
    match String::from_utf8(bytes) {
        Ok(s) => Ok((
            s.strip_prefix('\u{feff}').map(str::to_owned).unwrap_or(s),
            None,
        )),
        Err(e) => Ok((
            e.into_bytes().iter().map(|&b| b as char).collect(),
            Some("Latin-1 (ISO 8859-1)"),
        )),
    }
}

/// Checks, before any work, that `path` can be written: it is not a directory, its folder
/// exists and is a folder, and a file can be created there. Errors are one line without the
/// path.
pub fn check_output(path: &Path) -> Result<(), String> {
    if path.as_os_str().is_empty() {
        return Err("the output path is empty".into());
    }
    if path.is_dir() {
        return Err("is a directory; give a file name".into());
    }
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() {
            return Err("exists and is not a regular file".into());
        }
    }
    let dir = folder_of(path);
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(format!("`{}` is not a folder", dir.display())),
        Err(_) => return Err(format!("folder `{}` does not exist", dir.display())),
    }
    tempfile::Builder::new()
        .prefix(".weft-probe.")
        .tempfile_in(dir)
        .map(drop)
        .map_err(|e| format!("cannot create files in `{}`: {e}", dir.display()))
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The writer [`write_atomic`] hands out: a buffered temporary file that counts its bytes
/// (and fails where fault injection asks it to).
pub struct Sink {
    file: std::io::BufWriter<std::fs::File>,
    written: u64,
    fail_at: Option<u64>,
    pause_ms: Option<u64>,
}

impl Sink {
    fn new(file: std::fs::File) -> Sink {
        let (mut fail_at, mut pause_ms) = (None, None);
        if let Ok(spec) = std::env::var("WEFT_FAULT_INJECT") {
            if let Some(n) = spec.strip_prefix("write-error-at=") {
                fail_at = n.parse().ok();
            } else if let Some(ms) = spec.strip_prefix("pause-mid-write=") {
                pause_ms = ms.parse().ok();
            }
        }
        Sink {
            file: std::io::BufWriter::with_capacity(1 << 16, file),
            written: 0,
            fail_at,
            pause_ms,
        }
    }

    /// Flushes the buffer and fsyncs the file, reporting any error.
    fn finish(mut self) -> std::io::Result<()> {
        self.file.flush()?;
        let file = self.file.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    }
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut n = buf.len();
        if let Some(at) = self.fail_at {
            if self.written + n as u64 > at {
                n = at.saturating_sub(self.written) as usize;
                if n == 0 {
                    return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
                }
            }
        }
        let n = self.file.write(&buf[..n])?;
        if self.written == 0 && n > 0 {
            if let Some(ms) = self.pause_ms.take() {
                self.file.flush()?;
                std::thread::sleep(std::time::Duration::from_millis(ms));
            }
        }
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Seek for Sink {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.file.seek(pos)
    }
}

/// A new, uniquely named temporary file beside `path` (`.NAME.XXXXXX.tmp`), registered for
/// [`remove_temporaries`].
fn temporary_beside(path: &Path) -> Result<tempfile::NamedTempFile, String> {
    if path.is_dir() {
        return Err("is a directory".into());
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // The file a user gets has the permissions of the one it replaces, or the ordinary ones
    // (0666 less the umask) — not a temporary file's private 0600.
    let mut builder = tempfile::Builder::new();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o666, |m| m.permissions().mode() & 0o7777);
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    let tmp = builder
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(folder_of(path))
        .map_err(|e| e.to_string())?;
    TEMPORARIES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(tmp.path().to_owned());
    Ok(tmp)
}

/// Writes `path` atomically: `write` streams the contents into a [`Sink`] (a temporary file in
/// the same folder); after every write, the flush and the fsync have succeeded it replaces
/// `path`. On any failure the temporary file is removed and `path` is untouched. Errors are
/// the writer's message, or the file system's.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut Sink) -> Result<(), String>,
) -> Result<(), String> {
    let tmp = temporary_beside(path)?;
    let tmp_path = tmp.path().to_owned();
    let result = (|| {
        let mut sink = Sink::new(tmp.reopen().map_err(|e| e.to_string())?);
        write(&mut sink)?;
        sink.finish().map_err(|e| e.to_string())?;
        tmp.persist(path).map_err(|e| e.error.to_string())?;
        Ok(())
    })();
    TEMPORARIES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|p| p != &tmp_path);
    result
}

/// [`write_atomic`] for bytes already in memory.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    write_atomic(path, |w| w.write_all(bytes).map_err(|e| e.to_string()))
}

/// Writes several files as one update: each is written to a temporary file beside it and
/// fsynced; only when all are complete are they renamed into place, in order — so give the
/// file that records the others (a manifest with their hashes) last. A failure before the
/// renames leaves every old file; a signal cannot interrupt the renames (the handler waits
/// for them); only a crash or power loss between two renames can leave the set mixed, which
/// the manifest's hashes reveal.
pub fn write_atomic_all(files: &[(&Path, &[u8])]) -> Result<(), String> {
    let mut staged = Vec::with_capacity(files.len());
    let unregister = |staged: &[(tempfile::NamedTempFile, &Path)]| {
        let mut list = TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
        list.retain(|p| !staged.iter().any(|(t, _)| t.path() == p));
    };
    for (path, bytes) in files {
        let tmp = match temporary_beside(path) {
            Ok(t) => t,
            Err(e) => {
                unregister(&staged);
                return Err(format!("{}: {e}", path.display()));
            }
        };
        let written = tmp
            .reopen()
            .map(Sink::new)
            .and_then(|mut sink| sink.write_all(bytes).and_then(|()| sink.finish()));
        staged.push((tmp, *path));
        if let Err(e) = written {
            unregister(&staged);
            return Err(format!("{}: {e}", path.display()));
        }
    }
    // The commit: hold the registry so that a signal handler waits until every rename is done.
    let mut list = TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    let mut result = Ok(());
    for (tmp, path) in staged {
        let tmp_path = tmp.path().to_owned();
        list.retain(|p| p != &tmp_path);
        if result.is_ok() {
            if let Err(e) = tmp.persist(path) {
                result = Err(format!("{}: {}", path.display(), e.error));
            }
        }
    }
    result
}

/// Deletes every temporary file being written now (for a signal handler, just before exit).
pub fn remove_temporaries() {
    let list = TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether a temporary inside `dir` is still registered (other tests run concurrently and
    /// register their own).
    fn registered_in(dir: &Path) -> bool {
        TEMPORARIES
            .lock()
            .unwrap()
            .iter()
            .any(|p| p.starts_with(dir))
    }

    #[test]
    fn failure_keeps_the_old_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.png");
        std::fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |w| {
            w.write_all(b"half").unwrap();
            Err("disk full".into())
        });
        assert_eq!(r, Err("disk full".into()));
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_bytes_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(
            !registered_in(dir.path()),
            "a temporary is still registered"
        );
    }

    #[test]
    fn a_write_error_at_any_byte_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        std::fs::write(&p, b"old").unwrap();
        let data = vec![7u8; 200_000]; // larger than the buffer: errors surface in write and in flush
        for at in [0u64, 1, 65_535, 65_536, 199_999] {
            let sink_fail = |w: &mut Sink| {
                w.fail_at = Some(at);
                w.write_all(&data).map_err(|e| e.to_string())
            };
            let r = write_atomic(&p, sink_fail);
            assert!(r.unwrap_err().contains("No space left"), "at {at}");
            assert_eq!(std::fs::read(&p).unwrap(), b"old", "at {at}");
            assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "at {at}");
        }
    }

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.exr"), dir.path().join("a.json"));
        std::fs::write(&a, b"old a").unwrap();
        std::fs::write(&b, b"old b").unwrap();
        // The second file cannot be written (its name is a folder): neither changes.
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let r = write_atomic_all(&[(&a, b"new a"), (&sub, b"x"), (&b, b"new b")]);
        assert!(r.is_err());
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert_eq!(std::fs::read(&b).unwrap(), b"old b");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
        write_atomic_all(&[(&a, b"new a"), (&b, b"new b")]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(std::fs::read(&b).unwrap(), b"new b");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
        assert!(
            !registered_in(dir.path()),
            "a temporary is still registered"
        );
    }

    #[cfg(unix)]
    #[test]
    fn outputs_get_ordinary_permissions_or_keep_the_old_ones() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("new.png");
        write_bytes_atomic(&p, b"x").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_ne!(mode, 0o600, "a private temporary file's mode leaked");
        assert_eq!(mode & 0o600, 0o600);
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_bytes_atomic(&p, b"y").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
    }

    #[test]
    fn inputs_must_be_regular_files_and_outputs_writable_places() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read_input(dir.path()).unwrap_err().contains("directory"));
        assert!(read_input(Path::new("/dev/null"))
            .unwrap_err()
            .contains("not a regular file"));
        assert!(check_output(dir.path()).unwrap_err().contains("directory"));
        let missing = dir.path().join("nope").join("a.exr");
        assert!(check_output(&missing)
            .unwrap_err()
            .contains("does not exist"));
        check_output(&dir.path().join("a.exr")).unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
