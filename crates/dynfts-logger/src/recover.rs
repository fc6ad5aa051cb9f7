//! `dynfts recover IN OUT`: rebuilds an MCAP file whose writer died (SIGKILL, power loss)
//! from every record a linear read can still decode, into a finished, indexed file.

use dynfts_core::error::{Error, Result};
use std::path::Path;

/// What was kept.
pub struct Recovered {
    /// Messages written to the rebuilt file.
    pub messages: u64,
    /// The latest log time among them \[ns\].
    pub last_log_time: Option<u64>,
    /// Why the linear read stopped before the end of the input, if it did.
    pub stopped_by: Option<String>,
    /// Each damaged stretch that was skipped (where, the log times it claimed, why).
    pub skipped: Vec<String>,
    /// Chunks kept without a CRC to check them against (their writer wrote none).
    pub unverified_chunks: u64,
    /// Messages dropped because their channel's definition was lost with a damaged record.
    pub orphaned: u64,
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
            if let Err(err) = w.write_to_known_channel(&header, &data) {
                if matches!(err, mcap::McapError::UnknownChannel(..)) {
                    kept.orphaned += 1;
                    return Ok(());
                }
                return Err(e(err));
            }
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

/// Copies every intact record of `bytes` into a new MCAP at `out`: a chunk that fails
/// its CRC, does not decompress or does not parse is skipped (and reported), and the read
/// goes on with the next intact record after it.
pub fn recover(bytes: &[u8], out: &std::path::Path) -> Result<Recovered> {
    let file =
        std::fs::File::create(out).map_err(|e| Error::Io(format!("{}: {e}", out.display())))?;
    recover_releasing(bytes, file, out, &mut |_| {})
}

/// One top-level record at `at`: (opcode, body, the offset after it), or why not.
fn frame(bytes: &[u8], at: usize) -> std::result::Result<(u8, &[u8], usize), String> {
    let Some(head) = bytes.get(at..at + 9) else {
        return Err(format!("the file ends inside a record header at byte {at}"));
    };
    let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
    let body_at = at + 9;
    match usize::try_from(len)
        .ok()
        .and_then(|n| bytes.get(body_at..body_at.checked_add(n)?))
    {
        Some(body) => Ok((head[0], body, body_at + body.len())),
        None => Err(format!(
            "the file ends inside a record of {len} bytes at byte {at}"
        )),
    }
}

/// A chunk's records, decompressed into `buf` and checked against its CRC; Err(why).
fn chunk_records<'b>(
    header: &mcap::records::ChunkHeader,
    data: &'b [u8],
    buf: &'b mut Vec<u8>,
    unverified: &mut u64,
) -> std::result::Result<&'b [u8], String> {
    let declared = usize::try_from(header.uncompressed_size).unwrap_or(usize::MAX);
    if declared > chunk_limit(data.len()) {
        return Err(format!(
            "it declares {declared} bytes uncompressed from {}, which cannot be right",
            data.len()
        ));
    }
    let inner: &[u8] = match header.compression.as_str() {
        "" => data,
        "zstd" => {
            *buf = zstd::bulk::decompress(data, declared)
                .map_err(|e| format!("it does not decompress ({e})"))?;
            buf
        }
        other => return Err(format!("it is compressed with '{other}', not zstd")),
    };
    if inner.len() != declared {
        return Err(format!(
            "it decompresses to {} bytes, not the {declared} it declares",
            inner.len()
        ));
    }
    if header.uncompressed_crc == 0 {
        *unverified += 1;
    } else if crc32fast::hash(inner) != header.uncompressed_crc {
        return Err("its records fail the chunk's CRC (altered bytes)".into());
    }
    Ok(inner)
}

/// Whether a verifiable record starts at `at`: a chunk whose records pass their CRC, an
/// attachment that passes its CRC, or the data end; where a damaged stretch ends.
fn intact_at(bytes: &[u8], at: usize) -> bool {
    use mcap::records::{Record, op};
    let Ok((code, body, _)) = frame(bytes, at) else {
        return false;
    };
    match code {
        op::CHUNK => match mcap::parse_record(code, body) {
            Ok(Record::Chunk { header, data }) => {
                let mut buf = Vec::new();
                let mut unverified = 0;
                header.uncompressed_crc != 0
                    && chunk_records(&header, &data, &mut buf, &mut unverified).is_ok()
            }
            _ => false,
        },
        op::ATTACHMENT => matches!(
            mcap::parse_record(code, body),
            Ok(Record::Attachment { crc, .. }) if crc != 0
        ),
        op::DATA_END => body.len() == 4,
        _ => false,
    }
}

/// The next offset after `from` where an intact record starts, if any.
fn resync(bytes: &[u8], from: usize) -> Option<usize> {
    use mcap::records::op;
    (from..bytes.len().saturating_sub(9)).find(|&i| {
        matches!(bytes[i], op::CHUNK | op::ATTACHMENT | op::DATA_END) && intact_at(bytes, i)
    })
}

/// The log-time range a damaged chunk claims, for the report.
fn claimed_times(bytes: &[u8], at: usize) -> String {
    match frame(bytes, at).ok().and_then(|(code, body, _)| {
        match mcap::parse_record(code, body).ok()? {
            mcap::records::Record::Chunk { header, .. } => {
                Some((header.message_start_time, header.message_end_time))
            }
            _ => None,
        }
    }) {
        Some((a, b)) => format!(", log times {a}..{b} ns as its header claims"),
        None => String::new(),
    }
}

/// [`recover`] into `file` (`out` names it in errors), calling `release(end)` after each
/// record with the offset up to which the input is no longer needed.
fn recover_releasing(
    bytes: &[u8],
    file: std::fs::File,
    out: &std::path::Path,
    release: &mut dyn FnMut(usize),
) -> Result<Recovered> {
    use mcap::records::Record;
    check_magic(bytes).map_err(Error::Refused)?;
    let io = |e: mcap::McapError| Error::Io(format!("{}: {e}", out.display()));
    let mut w = mcap::WriteOptions::new()
        .profile(header_profile(bytes).unwrap_or_default())
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(file))
        .map_err(io)?;
    let mut kept = Recovered {
        messages: 0,
        last_log_time: None,
        stopped_by: None,
        skipped: Vec::new(),
        unverified_chunks: 0,
        orphaned: 0,
    };
    // Top-level records, read in place (opcode, u64 length, body): each record's offset
    // is known, so the input behind the reader can be released.
    let mut buf: Vec<u8> = Vec::new();
    let mut at = MAGIC.len();
    // A damaged stretch from `at`: skip to the next intact record, or stop.
    let skip = |kept: &mut Recovered, at: usize, why: String| -> Option<usize> {
        match resync(bytes, at + 1) {
            Some(next) => {
                kept.skipped.push(format!(
                    "bytes {at}..{next}{}: {why}",
                    claimed_times(bytes, at)
                ));
                Some(next)
            }
            None => {
                kept.stopped_by = Some(format!("at byte {at}: {why}"));
                None
            }
        }
    };
    while at < bytes.len() {
        let (code, body, next) = match frame(bytes, at) {
            Ok(f) => f,
            Err(why) => match skip(&mut kept, at, why) {
                Some(n) => {
                    at = n;
                    continue;
                }
                None => break,
            },
        };
        if code == mcap::records::op::FOOTER {
            break;
        }
        let record = match mcap::parse_record(code, body) {
            Ok(Record::Unknown { opcode, .. }) => {
                // A record type this reader does not know (a later MCAP version's).
                kept.skipped.push(format!(
                    "bytes {at}..{next}: a record of unknown opcode 0x{opcode:02x}, left out"
                ));
                at = next;
                continue;
            }
            Ok(r) => r,
            Err(e) => match skip(&mut kept, at, format!("the record does not parse ({e})")) {
                Some(n) => {
                    at = n;
                    continue;
                }
                None => break,
            },
        };
        let Record::Chunk { header, data } = record else {
            if let Err(why) = keep(&mut w, &mut kept, record) {
                kept.stopped_by = Some(why);
                break;
            }
            at = next;
            release(at);
            continue;
        };
        let inner = match chunk_records(&header, &data, &mut buf, &mut kept.unverified_chunks) {
            Ok(inner) => inner,
            Err(why) => match skip(&mut kept, at, format!("a chunk skipped: {why}")) {
                Some(n) => {
                    at = n;
                    continue;
                }
                None => break,
            },
        };
        // The chunk passed its CRC: its records are what the writer wrote.
        for r in mcap::read::LinearReader::sans_magic(inner) {
            let outcome = r
                .map_err(|e| e.to_string())
                .and_then(|r| keep(&mut w, &mut kept, r));
            if let Err(why) = outcome {
                kept.skipped
                    .push(format!("bytes {at}..{next}: the rest of a chunk: {why}"));
                break;
            }
        }
        at = next;
        release(at);
    }
    w.finish().map_err(io)?;
    Ok(kept)
}

/// Rebuilds `input` into `output` (under the output policy: nothing is left on error).
pub fn recover_file(input: &Path, output: &Path) -> Result<Recovered> {
    dynfts_io::paths::check_outputs(&[("OUTPUT", output)], &[("INPUT", input)])?;
    let mapped = Mapped::open(input)?;
    check_magic(mapped.bytes()).map_err(|m| Error::Data {
        source: input.display().to_string(),
        line: 0,
        message: m,
    })?;
    let (file, pending) = dynfts_io::output::create(output)?;
    let mut released = 0usize;
    let kept = recover_releasing(mapped.bytes(), file, output, &mut |end| {
        released = mapped.release(released, end)
    })?;
    pending.commit()?;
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
