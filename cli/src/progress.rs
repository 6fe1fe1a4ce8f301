//! weft's progress bars on stderr, drawn for the libraries' progress callbacks — only when
//! asked for and when stderr is a terminal, so scripts and logs see none.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use weft_render::progress::Progress;

/// A bar of `len` steps on stderr, hidden unless `show` and stderr is a terminal.
pub fn bar(show: bool, len: u64) -> ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// A renderer progress listener drawing a bar (a new one for each piece of work that starts
/// at step 0), or none unless `show` and stderr is a terminal.
pub fn terminal_progress(show: bool) -> Option<Progress> {
    if !show || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = bar(true, 1);
    Some(Progress::new(move |done, total| {
        if done == 0 {
            b.reset();
        }
        b.set_length(total);
        b.set_position(done);
        if done >= total {
            b.finish_and_clear();
        }
    }))
}
