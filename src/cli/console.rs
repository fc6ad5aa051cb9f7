//! Where the command line's reports and records go: standard output and error and the
//! files named, or, while a front end runs a subcommand in-process ([`captured`], the
//! Python package), buffers of the calling thread's own. No file descriptor is touched,
//! so other threads print as before; a front end's records travel as bytes under
//! [`MEMORY`] paths, never through temporary files.

use crate::error::{Error, Result};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// While a front end captures, a path that starts with this names one of its in-memory
/// records (`dynfts-memory:hammer.csv`): read from the bytes it gave, written into bytes
/// it receives.
pub const MEMORY: &str = "dynfts-memory:";

/// What a front end collects: standard output, standard error, and its records by path.
#[derive(Default)]
struct Capture {
    out: Vec<u8>,
    err: Vec<u8>,
    files: BTreeMap<PathBuf, Vec<u8>>,
}

thread_local! {
    /// This thread's capture while [`captured`] runs.
    static SINK: RefCell<Option<Capture>> = const { RefCell::new(None) };
}

/// Writes a report to standard output (or this thread's buffer).
pub fn out(args: std::fmt::Arguments) {
    SINK.with(|s| match &mut *s.borrow_mut() {
        Some(c) => {
            let _ = c.out.write_fmt(args);
        }
        None => print!("{args}"),
    });
}

/// Writes a note or warning to standard error (or this thread's buffer).
pub fn err(args: std::fmt::Arguments) {
    SINK.with(|s| match &mut *s.borrow_mut() {
        Some(c) => {
            let _ = c.err.write_fmt(args);
        }
        None => eprint!("{args}"),
    });
}

/// Whether `path` is one of the capturing front end's in-memory records.
fn in_memory(path: &Path) -> bool {
    path.to_str().is_some_and(|p| p.starts_with(MEMORY)) && SINK.with(|s| s.borrow().is_some())
}

/// Opens a record: the front end's bytes for an in-memory path, else the file.
pub fn open(path: &Path) -> Result<Box<dyn std::io::BufRead>> {
    let name = path.display().to_string();
    if in_memory(path) {
        let bytes = SINK
            .with(|s| s.borrow().as_ref().and_then(|c| c.files.get(path).cloned()))
            .ok_or_else(|| Error::Io(format!("{name}: no such in-memory record")))?;
        return Ok(Box::new(std::io::Cursor::new(bytes)));
    }
    let file = std::fs::File::open(path).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    Ok(Box::new(std::io::BufReader::new(file)))
}

/// Writes a CSV record of `columns` under `header`: into the front end's bytes for an
/// in-memory path, else to the file (atomically, the output policy).
pub fn write_table(path: &Path, header: &[&str], columns: &[&[f64]]) -> Result<()> {
    if in_memory(path) {
        let mut bytes = Vec::new();
        crate::io::record::write_csv(&mut bytes, header, columns)
            .map_err(|e| Error::Io(e.to_string()))?;
        SINK.with(|s| {
            if let Some(c) = &mut *s.borrow_mut() {
                c.files.insert(path.to_path_buf(), bytes);
            }
        });
        return Ok(());
    }
    crate::io::record::write_atomically(path, |w| crate::io::record::write_csv(w, header, columns))
}

/// What [`captured`] returns: the result, standard output, standard error, and the
/// in-memory records written.
pub type Captured<R> = (R, String, String, BTreeMap<PathBuf, Vec<u8>>);

/// Runs `f` with this thread's reports collected and `files` (in-memory records under
/// [`MEMORY`] paths) readable; returns its result, what it wrote to standard output and
/// standard error, and the in-memory records it wrote.
pub fn captured<R>(files: BTreeMap<PathBuf, Vec<u8>>, f: impl FnOnce() -> R) -> Captured<R> {
    let given: Vec<PathBuf> = files.keys().cloned().collect();
    let before = SINK.with(|s| {
        s.borrow_mut().replace(Capture {
            files,
            ..Capture::default()
        })
    });
    let result = f();
    let mut c = SINK
        .with(|s| std::mem::replace(&mut *s.borrow_mut(), before))
        .unwrap_or_default();
    for p in given {
        c.files.remove(&p);
    }
    (
        result,
        String::from_utf8_lossy(&c.out).into_owned(),
        String::from_utf8_lossy(&c.err).into_owned(),
        c.files,
    )
}
