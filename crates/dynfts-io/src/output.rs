//! How every output file is written, one policy for every subcommand:
//!
//! - a regular file (or a new one) is written into a new temporary file beside it and
//!   renamed over it only when complete, so a failed or killed run never leaves a partial
//!   output in its place, and of two concurrent writers the last rename wins whole;
//! - a symbolic link is written through: the file it points to is replaced the same way,
//!   and the link stays a link;
//! - a device, FIFO or socket (`/dev/null`, `/dev/stdout`) is written into directly, never
//!   replaced;
//! - a directory is refused.

use dynfts_core::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Symbolic links followed at most when resolving an output (as the kernel's own limit).
const MAX_LINKS: usize = 40;

/// Where an output's bytes go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A regular file (existing or not), replaced by renaming a sibling temporary file.
    Replace(PathBuf),
    /// A device, FIFO or socket, written into directly.
    Direct(PathBuf),
}

fn refused(path: &Path, why: &str) -> Error {
    Error::Refused(format!("{}: {why}", path.display()))
}

/// Resolves `path` under the policy: the file a symbolic link chain ends at, and how it
/// is written.
pub fn target(path: &Path) -> Result<Target> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Target::Replace(p)),
            Err(e) => return Err(Error::Io(format!("{}: {e}", p.display()))),
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .map_err(|e| Error::Io(format!("{}: {e}", p.display())))?;
                p = match p.parent() {
                    Some(d) if link.is_relative() => d.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_dir() => {
                return Err(refused(
                    path,
                    "is a directory; give a file path for the output",
                ));
            }
            Ok(m) if m.is_file() => return Ok(Target::Replace(p)),
            Ok(_) => return Ok(Target::Direct(p)),
        }
    }
    Err(refused(
        path,
        "is a chain of more than 40 symbolic links (a loop?); give a file path",
    ))
}

/// The temporary sibling of `final_path` for this process and call: unique, so that
/// concurrent writers never share one.
fn temp_beside(final_path: &Path) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = final_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    final_path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Whether `name` is one of this policy's temporary files of process `pid`.
pub fn is_temp_of(name: &str, pid: u32) -> bool {
    name.starts_with('.') && name.contains(&format!(".tmp-{pid}-"))
}

/// An output being written: the file to write, and what makes it the output.
#[derive(Debug)]
pub struct Pending {
    /// The path the user gave.
    pub path: PathBuf,
    /// The temporary file, renamed over `final_path` on commit (None: written directly).
    temp: Option<PathBuf>,
    final_path: PathBuf,
    kept: bool,
}

impl Pending {
    /// Where the bytes are being written now: the temporary file, or the target itself.
    pub fn writing_to(&self) -> &Path {
        self.temp.as_deref().unwrap_or(&self.final_path)
    }

    /// Makes the written file the output (renames the temporary file over the target).
    pub fn commit(mut self) -> Result<()> {
        self.kept = true;
        match &self.temp {
            Some(t) => std::fs::rename(t, &self.final_path).map_err(|e| {
                let _ = std::fs::remove_file(t);
                Error::Io(format!("{}: {e}", self.path.display()))
            }),
            None => Ok(()),
        }
    }

    /// Keeps the temporary file when this handle is dropped uncommitted (it holds a
    /// partial log to recover).
    pub fn keep_on_drop(&mut self) {
        self.kept = true;
    }

    /// Leaves the temporary file where it is (a partial log to recover); returns its path.
    pub fn keep(mut self) -> PathBuf {
        self.kept = true;
        self.writing_to().to_path_buf()
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.kept
            && let Some(t) = &self.temp
        {
            let _ = std::fs::remove_file(t);
        }
    }
}

/// Opens `path` for writing under the policy; the file and the handle that commits it.
/// Nothing at `path` changes until [`Pending::commit`].
pub fn create(path: &Path) -> Result<(std::fs::File, Pending)> {
    let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
    match target(path)? {
        Target::Replace(final_path) => {
            let temp = temp_beside(&final_path);
            let file = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&temp)
                .map_err(|e| {
                    Error::Io(format!(
                        "{}: cannot write {} beside it: {e}",
                        path.display(),
                        temp.display()
                    ))
                })?;
            Ok((
                file,
                Pending {
                    path: path.to_path_buf(),
                    temp: Some(temp),
                    final_path,
                    kept: false,
                },
            ))
        }
        Target::Direct(p) => {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .map_err(io)?;
            Ok((
                file,
                Pending {
                    path: path.to_path_buf(),
                    temp: None,
                    final_path: p,
                    kept: false,
                },
            ))
        }
    }
}

/// Writes a whole output with `fill` under the policy: nothing at `path` changes unless
/// all of it was written.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
    let (file, pending) = create(path)?;
    let mut w = std::io::BufWriter::new(file);
    fill(&mut w).map_err(io)?;
    w.flush().map_err(io)?;
    sync(w.get_ref());
    drop(w);
    pending.commit()
}

/// Syncs a regular file to disk (devices and pipes need not support it).
pub fn sync(f: &std::fs::File) {
    let _ = f.sync_all();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dynfts-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_symlink_stays_a_link_and_its_target_is_replaced() {
        let d = dir("link");
        let real = d.join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = d.join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_with(&link, |w| w.write_all(b"new")).unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // Nothing else is left in the folder.
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_fill_leaves_the_old_file_and_no_temp() {
        let d = dir("fail");
        let p = d.join("out.csv");
        std::fs::write(&p, "old").unwrap();
        let r = write_with(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        });
        assert!(r.unwrap_err().to_string().contains("disk on fire"));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_directory_is_refused_and_a_fifo_written_into() {
        let d = dir("kinds");
        let e = write_with(&d, |w| w.write_all(b"x")).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let fifo = d.join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).unwrap())
        };
        write_with(&fifo, |w| w.write_all(b"through the pipe")).unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        assert_eq!(target(&fifo).unwrap(), Target::Direct(fifo.clone()));
        assert!(!std::fs::symlink_metadata(&fifo).unwrap().is_file());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_link_loop_is_refused() {
        let d = dir("loop");
        std::os::unix::fs::symlink("b", d.join("a")).unwrap();
        std::os::unix::fs::symlink("a", d.join("b")).unwrap();
        let e = target(&d.join("a")).unwrap_err();
        assert!(e.to_string().contains("symbolic links"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn temps_are_unique_per_call() {
        let p = Path::new("/tmp/x.mcap");
        let (a, b) = (temp_beside(p), temp_beside(p));
        assert_ne!(a, b);
        let name = a.file_name().unwrap().to_str().unwrap();
        assert!(is_temp_of(name, std::process::id()), "{name}");
    }
}
