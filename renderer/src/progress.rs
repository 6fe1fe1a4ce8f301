//! How long work says how far it has got: a callback the caller supplies (the command line
//! turns it into a progress bar; a library user can log it or ignore it). The libraries never
//! draw or print anything themselves.

use std::sync::Arc;

/// A listener told `(done, total)` steps as a long computation proceeds; cheap to clone and
/// callable from any worker thread.
#[derive(Clone)]
pub struct Progress(Arc<dyn Fn(u64, u64) + Send + Sync>);

impl Progress {
    /// A listener calling `f(done, total)`.
    pub fn new(f: impl Fn(u64, u64) + Send + Sync + 'static) -> Self {
        Progress(Arc::new(f))
    }

    /// Tells the listener that `done` of `total` steps are finished.
    pub fn report(&self, done: u64, total: u64) {
        (self.0)(done, total)
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress(..)")
    }
}

/// Reports through an optional listener, so callers need not test for one.
pub fn report(p: &Option<Progress>, done: u64, total: u64) {
    if let Some(p) = p {
        p.report(done, total);
    }
}
