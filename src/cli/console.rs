//! Where the command line's reports go: standard output and standard error, or, while a
//! front end runs a subcommand in-process ([`captured`], the Python package), buffers of
//! that thread's own. No file descriptor is touched, so other threads print as before.

use std::cell::RefCell;
use std::io::Write;

thread_local! {
    /// This thread's (stdout, stderr) buffers while [`captured`] runs.
    static SINK: RefCell<Option<(Vec<u8>, Vec<u8>)>> = const { RefCell::new(None) };
}

/// Writes a report to standard output (or this thread's buffer).
pub fn out(args: std::fmt::Arguments) {
    SINK.with(|s| match &mut *s.borrow_mut() {
        Some((o, _)) => {
            let _ = o.write_fmt(args);
        }
        None => print!("{args}"),
    });
}

/// Writes a note or warning to standard error (or this thread's buffer).
pub fn err(args: std::fmt::Arguments) {
    SINK.with(|s| match &mut *s.borrow_mut() {
        Some((_, e)) => {
            let _ = e.write_fmt(args);
        }
        None => eprint!("{args}"),
    });
}

/// Runs `f` with this thread's reports collected; returns its result and what it wrote
/// to standard output and to standard error.
pub fn captured<R>(f: impl FnOnce() -> R) -> (R, String, String) {
    let before = SINK.with(|s| s.borrow_mut().replace((Vec::new(), Vec::new())));
    let result = f();
    let (o, e) = SINK
        .with(|s| std::mem::replace(&mut *s.borrow_mut(), before))
        .unwrap_or_default();
    (
        result,
        String::from_utf8_lossy(&o).into_owned(),
        String::from_utf8_lossy(&e).into_owned(),
    )
}
