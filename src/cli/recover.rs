//! `dynfts recover IN OUT`: arguments and report; the work is `crate::logger::recover`.

use crate::error::Result;
use crate::logger::recover::recover_file;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RecoverArgs {
    /// The damaged MCAP file.
    pub input: PathBuf,
    /// Where to write the rebuilt file (must differ from the input).
    pub output: PathBuf,
}

pub fn run(a: &RecoverArgs) -> Result<()> {
    let kept = recover_file(&a.input, &a.output)?;
    for s in &kept.skipped {
        errln!("skipped {s}");
    }
    errln!(
        "recovered {} messages up to log time {} ns into {}{}",
        kept.messages,
        kept.last_log_time.map_or("-".into(), |t| t.to_string()),
        a.output.display(),
        kept.stopped_by
            .map_or(String::new(), |e| format!(" (the input ended there: {e})"))
    );
    if !kept.skipped.is_empty() {
        errln!(
            "  {} damaged stretch(es) skipped; every message kept passed its chunk's CRC",
            kept.skipped.len()
        );
    }
    if kept.unverified_chunks > 0 {
        errln!(
            "  {} chunk(s) carry no CRC (their writer wrote none): their messages could not be verified",
            kept.unverified_chunks
        );
    }
    if kept.orphaned > 0 {
        errln!(
            "  {} message(s) left out: their channel's definition was in a damaged stretch",
            kept.orphaned
        );
    }
    Ok(())
}
