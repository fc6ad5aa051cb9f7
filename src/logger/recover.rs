//! `dynfts recover IN OUT`: rebuilds an MCAP file whose writer died (SIGKILL, power loss)
//! from every record a linear read can still decode, into a finished, indexed file.

use crate::error::{Error, Result};
use std::path::Path;

/// What was kept.
pub struct Recovered {
    /// Messages written to the rebuilt file.
    pub messages: u64,
    /// The latest log time among them [ns].
    pub last_log_time: Option<u64>,
    /// Why the linear read stopped before the end of the input, if it did.
    pub stopped_by: Option<String>,
}

/// Largest uncompressed chunk accepted: 1024 times its compressed size, at least 64 MiB,
/// at most 4 GiB. A corrupted size field must not make the reader allocate without bound
/// (the mcap crate reserves a chunk's inner record lengths before checking them, which
/// aborted the process on a fuzzed file), so chunks are decompressed here, into at most
/// their declared size, and their records read with a length limit.
fn chunk_limit(compressed: usize) -> usize {
    compressed.saturating_mul(1024).clamp(64 << 20, 4 << 30)
}

/// What to do with one record; Err stops the recovery there with the reason.
fn keep<W: std::io::Write + std::io::Seek>(
    w: &mut mcap::Writer<W>,
    kept: &mut Recovered,
    record: mcap::records::Record<'_>,
) -> std::result::Result<(), String> {
    use mcap::records::Record;
    let e = |e: mcap::McapError| e.to_string();
    match record {
        Record::Schema { header, data } => {
            w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                .map_err(e)?;
        }
        Record::Channel(c) => {
            w.add_channel_with_id(
                c.id,
                c.schema_id,
                &c.topic,
                &c.message_encoding,
                &c.metadata,
            )
            .map_err(e)?;
        }
        Record::Message { header, data } => {
            w.write_to_known_channel(&header, &data).map_err(e)?;
            kept.messages += 1;
            kept.last_log_time = Some(
                kept.last_log_time
                    .map_or(header.log_time, |t| t.max(header.log_time)),
            );
        }
        Record::Metadata(m) => w.write_metadata(&m).map_err(e)?,
        Record::Attachment { header, data, .. } => w
            .attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })
            .map_err(e)?,
        _ => {}
    }
    Ok(())
}

/// The magic every MCAP file starts (and ends) with.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Why `bytes` cannot be an MCAP file, if they cannot.
fn check_magic(bytes: &[u8]) -> std::result::Result<(), String> {
    if bytes.len() < MAGIC.len() {
        return Err(format!(
            "it holds {} bytes, fewer than the MCAP magic: there is nothing to recover",
            bytes.len()
        ));
    }
    if !bytes.starts_with(MAGIC) {
        return Err(
            "it is not an MCAP file (it does not start with the MCAP magic, 0x89 MCAP0 CR LF)"
                .into(),
        );
    }
    Ok(())
}

/// The profile of the header that follows the magic, if it is readable.
fn header_profile(bytes: &[u8]) -> Option<String> {
    let rest = bytes.get(MAGIC.len()..)?;
    if *rest.first()? != 0x01 {
        return None;
    }
    let len = u32::from_le_bytes(rest.get(9..13)?.try_into().ok()?) as usize;
    let text = rest.get(13..13 + len)?;
    String::from_utf8(text.to_vec()).ok()
}

/// Copies every decodable record of `bytes` into a new MCAP at `out`, stopping at the
/// first record that cannot be read (or kept: a message on a channel never declared).
pub fn recover(bytes: &[u8], out: &std::path::Path) -> Result<Recovered> {
    recover_releasing(bytes, out, &mut |_| {})
}

/// [`recover`], calling `release(end)` after each chunk with the offset up to which the
/// input is no longer needed.
fn recover_releasing(
    bytes: &[u8],
    out: &std::path::Path,
    release: &mut dyn FnMut(usize),
) -> Result<Recovered> {
    use mcap::records::Record;
    check_magic(bytes).map_err(Error::Refused)?;
    let io = |e: mcap::McapError| Error::Io(format!("{}: {e}", out.display()));
    let file =
        std::fs::File::create(out).map_err(|e| Error::Io(format!("{}: {e}", out.display())))?;
    let mut w = mcap::WriteOptions::new()
        .profile(header_profile(bytes).unwrap_or_default())
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(file))
        .map_err(io)?;
    let mut kept = Recovered {
        messages: 0,
        last_log_time: None,
        stopped_by: None,
    };
    // Top-level records, read in place (opcode, u64 length, body): each record's offset
    // is known, so the input behind the reader can be released.
    let mut buf: Vec<u8>;
    let mut at = MAGIC.len();
    'records: while at < bytes.len() {
        let Some(head) = bytes.get(at..at + 9) else {
            kept.stopped_by = Some(format!("the file ends inside a record header at byte {at}"));
            break;
        };
        let op = head[0];
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let body_at = at + 9;
        let Some(body) = usize::try_from(len)
            .ok()
            .and_then(|n| bytes.get(body_at..body_at.checked_add(n)?))
        else {
            kept.stopped_by = Some(format!(
                "the file ends inside a record of {len} bytes at byte {at}"
            ));
            break;
        };
        let chunk_end = body_at + body.len();
        at = chunk_end;
        if op == mcap::records::op::FOOTER {
            break;
        }
        let record = match mcap::parse_record(op, body) {
            Ok(r) => r,
            Err(e) => {
                kept.stopped_by = Some(e.to_string());
                break;
            }
        };
        let Record::Chunk { header, data } = record else {
            if let Err(why) = keep(&mut w, &mut kept, record) {
                kept.stopped_by = Some(why);
                break;
            }
            continue;
        };
        let declared = usize::try_from(header.uncompressed_size).unwrap_or(usize::MAX);
        if declared > chunk_limit(data.len()) {
            kept.stopped_by = Some(format!(
                "a chunk declares {declared} bytes uncompressed from {}, which cannot be right",
                data.len()
            ));
            break;
        }
        let inner: &[u8] = match header.compression.as_str() {
            "" => &data,
            "zstd" => match zstd::bulk::decompress(&data, declared) {
                Ok(d) => {
                    buf = d;
                    &buf
                }
                Err(e) => {
                    kept.stopped_by = Some(format!("a chunk does not decompress: {e}"));
                    break;
                }
            },
            other => {
                kept.stopped_by = Some(format!("a chunk is compressed with '{other}', not zstd"));
                break;
            }
        };
        for r in mcap::read::LinearReader::sans_magic(inner) {
            let outcome = r
                .map_err(|e| e.to_string())
                .and_then(|r| keep(&mut w, &mut kept, r));
            if let Err(why) = outcome {
                kept.stopped_by = Some(why);
                break 'records;
            }
        }
        release(chunk_end);
    }
    w.finish().map_err(io)?;
    Ok(kept)
}

/// Rebuilds `input` into `output` (written atomically: nothing is left on error).
pub fn recover_file(input: &Path, output: &Path) -> Result<Recovered> {
    crate::io::paths::check_outputs(&[("OUTPUT", output)], &[("INPUT", input)])?;
    let mapped = Mapped::open(input)?;
    check_magic(mapped.bytes()).map_err(|m| Error::Data {
        source: input.display().to_string(),
        line: 0,
        message: m,
    })?;
    let tmp = output.with_file_name(format!(".recover.tmp{}", std::process::id()));
    let mut released = 0usize;
    let kept = match recover_releasing(mapped.bytes(), &tmp, &mut |end| {
        released = mapped.release(released, end)
    }) {
        Ok(k) => k,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
    };
    std::fs::rename(&tmp, output).map_err(|e| Error::Io(format!("{}: {e}", output.display())))?;
    Ok(kept)
}

/// A read-only map of the input, so that a file larger than memory is read through the
/// page cache, and pages behind the reader are given back (bounded memory).
struct Mapped {
    ptr: *mut libc::c_void,
    len: usize,
}

impl Mapped {
    fn open(path: &Path) -> Result<Mapped> {
        let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
        let file = std::fs::File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len() as usize;
        if len == 0 {
            return Ok(Mapped {
                ptr: std::ptr::null_mut(),
                len: 0,
            });
        }
        use std::os::unix::io::AsRawFd;
        // SAFETY: a private read-only map of an open file; the file may change under it
        // (a writer still appending), which only makes later records fail to decode.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ,
                libc::MAP_PRIVATE,
                file.as_raw_fd(),
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return Err(io(std::io::Error::last_os_error()));
        }
        // SAFETY: advice on the range just mapped.
        unsafe { libc::madvise(ptr, len, libc::MADV_SEQUENTIAL) };
        Ok(Mapped { ptr, len })
    }

    fn bytes(&self) -> &[u8] {
        if self.len == 0 {
            return &[];
        }
        // SAFETY: `len` readable bytes are mapped at `ptr` for the life of `self`.
        unsafe { std::slice::from_raw_parts(self.ptr as *const u8, self.len) }
    }

    /// Drops the pages in [from, to) (page-aligned inward); returns how far is released.
    fn release(&self, from: usize, to: usize) -> usize {
        let page = 1usize << 16;
        let end = (to.min(self.len) / page) * page;
        if end > from && self.len > 0 {
            // SAFETY: the range lies in the mapping; nothing borrowed from it is read
            // again (the reader is past it), and a private map reads it back if it were.
            unsafe {
                libc::madvise(
                    (self.ptr as *mut u8).add(from) as *mut libc::c_void,
                    end - from,
                    libc::MADV_DONTNEED,
                )
            };
            end
        } else {
            from
        }
    }
}

impl Drop for Mapped {
    fn drop(&mut self) {
        if self.len > 0 {
            // SAFETY: unmaps what `open` mapped, once.
            unsafe { libc::munmap(self.ptr, self.len) };
        }
    }
}
