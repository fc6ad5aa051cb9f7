//! `dynfts recover IN OUT`: rebuilds an MCAP file whose writer died (SIGKILL, power loss)
//! from every record a linear read can still decode, into a finished, indexed file.

use clap::Args;
use dynfts::error::{Error, Result};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RecoverArgs {
    /// The damaged MCAP file.
    pub input: PathBuf,
    /// Where to write the rebuilt file (must differ from the input).
    pub output: PathBuf,
}

/// What was kept.
pub struct Recovered {
    pub messages: u64,
    pub last_log_time: Option<u64>,
    pub stopped_by: Option<String>,
}

/// Copies every decodable record of `bytes` into a new MCAP at `out`.
pub fn recover(bytes: &[u8], out: &std::path::Path) -> Result<Recovered> {
    use mcap::records::Record;
    let io = |e: mcap::McapError| Error::Io(format!("{}: {e}", out.display()));
    let file =
        std::fs::File::create(out).map_err(|e| Error::Io(format!("{}: {e}", out.display())))?;
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(file))
        .map_err(io)?;
    let mut kept = Recovered {
        messages: 0,
        last_log_time: None,
        stopped_by: None,
    };
    let reader = mcap::read::ChunkFlattener::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )
    .map_err(|e| Error::Data {
        source: "input".into(),
        line: 0,
        message: format!("not an MCAP file: {e}"),
    })?;
    for record in reader {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                kept.stopped_by = Some(e.to_string());
                break;
            }
        };
        match record {
            Record::Schema { header, data } => {
                w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                    .map_err(io)?;
            }
            Record::Channel(c) => {
                w.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )
                .map_err(io)?;
            }
            Record::Message { header, data } => {
                w.write_to_known_channel(&header, &data).map_err(io)?;
                kept.messages += 1;
                kept.last_log_time = Some(
                    kept.last_log_time
                        .map_or(header.log_time, |t| t.max(header.log_time)),
                );
            }
            Record::Metadata(m) => w.write_metadata(&m).map_err(io)?,
            Record::Attachment { header, data, .. } => w
                .attach(&mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data,
                })
                .map_err(io)?,
            _ => {}
        }
    }
    w.finish().map_err(io)?;
    Ok(kept)
}

pub fn run(a: &RecoverArgs) -> Result<()> {
    if a.input == a.output {
        return Err(Error::InvalidParameter {
            name: "OUTPUT".into(),
            value: a.output.display().to_string(),
            valid: "a path other than the input".into(),
        });
    }
    let bytes =
        std::fs::read(&a.input).map_err(|e| Error::Io(format!("{}: {e}", a.input.display())))?;
    let tmp = a
        .output
        .with_file_name(format!(".recover.tmp{}", std::process::id()));
    let kept = match recover(&bytes, &tmp) {
        Ok(k) => k,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
    };
    std::fs::rename(&tmp, &a.output)
        .map_err(|e| Error::Io(format!("{}: {e}", a.output.display())))?;
    eprintln!(
        "recovered {} messages up to log time {} ns into {}{}",
        kept.messages,
        kept.last_log_time.map_or("-".into(), |t| t.to_string()),
        a.output.display(),
        kept.stopped_by
            .map_or(String::new(), |e| format!(" (the input ended there: {e})"))
    );
    Ok(())
}
