//! Output paths that must not be an input: writing one would destroy what is being read.

use dynfts_core::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The file a path names, through symbolic links and `..`, whether or not it exists yet.
fn resolved(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (parent.canonicalize(), p.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => p.to_path_buf(),
    }
}

/// Whether two paths name the same file (the same path, a link to it, a hard link).
pub fn same_file(a: &Path, b: &Path) -> bool {
    if resolved(a) == resolved(b) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses `output` (given by `flag`) when it is one of the `inputs` (flag, path) or
/// another output of the same run.
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let clash = inputs
            .iter()
            .map(|(f, p)| (*f, *p, "it would overwrite the input"))
            .chain(
                outputs[..i]
                    .iter()
                    .map(|(f, p)| (*f, *p, "both outputs would be written to one file")),
            )
            .find(|(_, p, _)| same_file(out, p));
        if let Some((other, _, why)) = clash {
            return Err(Error::Refused(format!(
                "{flag} {} is the file of {other}: {why}; choose another path",
                out.display()
            )));
        }
    }
    Ok(())
}
