//! The loader boundary for third-party readers (`gltf`, `tobj`): their panics on malformed
//! input become one-line errors naming the file, and print nothing.
//!
//! weft validates what it knows those crates do not (glTF accessors and node graphs in
//! [`super::gltf_check`], MTL colour statements in [`super::obj`]) before calling them; this is
//! the backstop for whatever the fuzzer has not found yet — a bad file must never crash a
//! render farm job with a backtrace. Panics of weft's own code are not contained: they are bugs
//! and print as such.

use crate::error::{Error, Result};
use std::cell::Cell;
use std::path::Path;
use std::sync::Once;

thread_local! {
    /// Whether this thread is inside [`contain`] (its panics are reported as errors).
    static CONTAINED: Cell<bool> = const { Cell::new(false) };
}

/// Runs `read` (a third-party reader of `path`); a panic inside it becomes an error
/// "`what` failed on this file: …".
pub fn contain<T>(path: &Path, what: &str, read: impl FnOnce() -> Result<T>) -> Result<T> {
    static QUIET_HOOK: Once = Once::new();
    QUIET_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CONTAINED.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = CONTAINED.with(|c| c.replace(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read));
    CONTAINED.with(|c| c.set(was));
    match r {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown failure".into());
            Err(Error::file(
                path,
                format!("malformed file ({what} failed on it: {msg})"),
            ))
        }
    }
}

/// The levels of the tiled EXR at `path` ([`crate::texture::pyramid_file::read_levels`]),
/// read inside [`contain`] (the exr crate panics on some malformed tiled files); errors name
/// the file.
pub fn read_file_levels(path: &Path) -> Result<crate::texture::pyramid_file::FileLevels> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    contain(path, "the exr crate", || {
        crate::texture::pyramid_file::read_levels(&bytes).map_err(|e| Error::file(path, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_naming_the_file() {
        let r: Result<()> = contain(Path::new("x.gltf"), "the gltf crate", || {
            panic!("index out of bounds")
        });
        let msg = r.unwrap_err().to_string();
        assert_eq!(
            msg,
            "x.gltf: malformed file (the gltf crate failed on it: index out of bounds)"
        );
        assert_eq!(contain(Path::new("x"), "t", || Ok(3)).unwrap(), 3);
    }
}
