//! A streaming MCAP writer for the logger, built for one message per channel per step at
//! a million steps per second.
//!
//! The stepping thread serialises each message into the open chunk (an in-memory buffer)
//! and its message index; a finished chunk goes to a worker thread, which compresses it
//! with zstd in one call, writes it with its message indexes and keeps the chunk index.
//! `finish` writes the summary (schemas, channels, statistics, chunk, attachment and
//! metadata indexes, summary offsets) and the footer. Schemas, channels, metadata and
//! attachments are written outside chunks as they come. Chunk buffers go back to the
//! stepping thread once written, so a message allocates nothing there.
//!
//! Why not the `mcap` crate's writer: it writes each message field by field into a
//! streaming compressor and keeps a map entry per message, about 1.2 us for the logger's
//! two messages per step, which capped `dynfts run` near 600,000 steps per second on the
//! project's machine. The files are read back with the `mcap` crate and with Python's
//! mcap and Rerun's converter in the tests.

use super::live::{LiveSchema, LiveSink};
use std::collections::BTreeMap;
use std::io::{self, Write};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const ATTACHMENT: u8 = 0x09;
    pub const ATTACHMENT_INDEX: u8 = 0x0A;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// zstd's fast mode: on the logger's records (repeated signal names, slowly varying
/// values) level -1 compresses about 2.5 GB/s at a ratio of 10.7, against 1.7 GB/s and
/// 11.0 for level 1 (measured on a 4 MiB chunk of a `dynfts run` file).
const ZSTD_LEVEL: i32 = -1;
/// Finished chunks that may wait for the worker before the stepping thread blocks.
const QUEUE: usize = 2;

/// Record serialisation into a byte buffer (little-endian, MCAP's layout).
trait Put {
    fn u8(&mut self, v: u8);
    fn u16(&mut self, v: u16);
    fn u32(&mut self, v: u32);
    fn u64(&mut self, v: u64);
    fn str(&mut self, s: &str);
    fn map(&mut self, m: &BTreeMap<String, String>);
    /// Opens a record: opcode and a length patched by [`Put::close`].
    fn open(&mut self, op: u8) -> usize;
    fn close(&mut self, start: usize);
}

impl Put for Vec<u8> {
    fn u8(&mut self, v: u8) {
        self.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.extend_from_slice(s.as_bytes());
    }
    fn map(&mut self, m: &BTreeMap<String, String>) {
        let len: usize = m.iter().map(|(k, v)| 8 + k.len() + v.len()).sum();
        self.u32(len as u32);
        for (k, v) in m {
            self.str(k);
            self.str(v);
        }
    }
    fn open(&mut self, op: u8) -> usize {
        self.push(op);
        self.u64(0);
        self.len()
    }
    fn close(&mut self, start: usize) {
        let len = (self.len() - start) as u64;
        self[start - 8..start].copy_from_slice(&len.to_le_bytes());
    }
}

/// The open chunk: its records and, per channel id, (log time, offset) of each message.
struct ChunkBuf {
    records: Vec<u8>,
    index: Vec<Vec<(u64, u64)>>,
    start: u64,
    end: u64,
}

impl ChunkBuf {
    fn new(capacity: usize, channels: usize) -> ChunkBuf {
        ChunkBuf {
            records: Vec::with_capacity(capacity),
            index: vec![Vec::new(); channels],
            start: u64::MAX,
            end: 0,
        }
    }
    fn clear(&mut self) {
        self.records.clear();
        self.index.iter_mut().for_each(Vec::clear);
        self.start = u64::MAX;
        self.end = 0;
    }
}

/// What a raw record is, for the summary's indexes.
enum Indexed {
    Plain,
    Attachment {
        log_time: u64,
        create_time: u64,
        data_size: u64,
        name: String,
        media_type: String,
    },
    Metadata {
        name: String,
    },
}

enum Job {
    Raw(Vec<u8>, Indexed),
    Chunk(ChunkBuf),
    Flush,
    /// The summary's schema and channel records, and the statistics but the chunk count.
    Finish {
        schemas: Vec<u8>,
        channels: Vec<u8>,
        statistics: Statistics,
    },
}

#[derive(Clone, Default)]
struct Statistics {
    message_count: u64,
    schema_count: u16,
    channel_count: u32,
    attachment_count: u32,
    metadata_count: u32,
    start: u64,
    end: u64,
    per_channel: BTreeMap<u16, u64>,
}

/// The error with its chain of causes ("No space left on device" sits at the bottom) and
/// what the user can do about the file.
pub fn write_error(path: &std::path::Path, e: &dyn std::error::Error) -> dynfts_core::error::Error {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(&format!(": {c}"));
        cause = c.source();
    }
    dynfts_core::error::Error::Io(format!(
        "{}: writing failed ({text}); the file holds every chunk flushed so far, and \
         `dynfts recover {} FIXED.mcap` rebuilds it into a finished file",
        path.display(),
        path.display()
    ))
}

/// The sink of a writer that compresses and writes on its caller's thread.
struct Inline {
    sink: Sink,
    zstd: zstd::bulk::Compressor<'static>,
    give_back: mpsc::Sender<ChunkBuf>,
}

/// The header's profile: the well-known `ros2` (ros2msg schemas, CDR messages).
pub const PROFILE: &str = "ros2";

/// An MCAP file being written.
pub struct Writer {
    open: ChunkBuf,
    chunk_size: usize,
    jobs: Option<SyncSender<Job>>,
    spare: Receiver<ChunkBuf>,
    worker: Option<JoinHandle<io::Result<std::fs::File>>>,
    /// In inline mode, the sink itself: jobs are done on the calling thread.
    inline: Option<Inline>,
    schemas: Vec<u8>,
    channels: Vec<u8>,
    next_channel: u16,
    stats: Statistics,
    /// Messages per channel id, counted on the per-step path without a map.
    counts: Vec<u64>,
    /// Where every channel and message also goes as it is written (`dynfts run --live`),
    /// and the schemas (name, encoding, text) it is told with each channel.
    live: Option<(Box<dyn LiveSink>, Vec<SchemaCopy>)>,
}

/// A schema's name, encoding and text, kept for the live sink's channels.
type SchemaCopy = (String, String, Vec<u8>);

impl Writer {
    /// Starts `file` with the magic and a header (profile [`PROFILE`]) naming `library`; chunks close at about
    /// `chunk_size` bytes of records.
    pub fn new(file: std::fs::File, library: &str, chunk_size: usize) -> io::Result<Writer> {
        Writer::with_thread(file, library, chunk_size, true)
    }

    /// [`Writer::new`], compressing and writing chunks on a thread of its own (`threaded`)
    /// or on the caller's (for a caller that is itself a stage of a pipeline, as the
    /// supervisor is: one thread fewer to share the cores).
    pub fn with_thread(
        file: std::fs::File,
        library: &str,
        chunk_size: usize,
        threaded: bool,
    ) -> io::Result<Writer> {
        let mut head = MAGIC.to_vec();
        let r = head.open(op::HEADER);
        // Every channel is ROS 2 (ros2msg schemas, CDR messages): the `ros2` profile.
        head.str(PROFILE);
        head.str(library);
        head.close(r);
        let (jobs, queue) = mpsc::sync_channel(QUEUE);
        let (give_back, spare) = mpsc::channel();
        let mut sink = Sink::new(io::BufWriter::with_capacity(1 << 20, file));
        sink.write(&head)?;
        let (jobs, worker, inline) = if threaded {
            let worker = std::thread::Builder::new()
                .name("mcap-writer".into())
                .spawn(move || sink.run(queue, give_back))?;
            (Some(jobs), Some(worker), None)
        } else {
            let inline = Inline {
                sink,
                zstd: zstd::bulk::Compressor::new(ZSTD_LEVEL)?,
                give_back,
            };
            (None, None, Some(inline))
        };
        Ok(Writer {
            open: ChunkBuf::new(chunk_size + (64 << 10), 0),
            chunk_size,
            jobs,
            spare,
            worker,
            inline,
            schemas: Vec::new(),
            channels: Vec::new(),
            next_channel: 0,
            stats: Statistics::default(),
            counts: Vec::new(),
            live: None,
        })
    }

    /// Mirrors every schema, channel and message from now on to `sink` (set before the
    /// first schema, so that every channel reaches it).
    pub fn set_live(&mut self, sink: Box<dyn LiveSink>) {
        self.live = Some((sink, Vec::new()));
    }

    fn send(&mut self, job: Job) -> io::Result<()> {
        if let Some(i) = self.inline.as_mut() {
            i.sink.handle(job, &mut i.zstd, &i.give_back)?;
            return Ok(());
        }
        let sent = self.jobs.as_ref().map(|j| j.send(job).is_ok());
        if sent == Some(true) {
            return Ok(());
        }
        // The worker stopped: its result says why.
        Err(self
            .join()
            .err()
            .unwrap_or_else(|| io::Error::other("the MCAP writer thread stopped without an error")))
    }

    fn join(&mut self) -> io::Result<std::fs::File> {
        if let Some(mut i) = self.inline.take() {
            i.sink.out.flush()?;
            return i.sink.out.into_inner().map_err(|e| e.into_error());
        }
        self.jobs = None;
        match self.worker.take() {
            Some(w) => w
                .join()
                .unwrap_or_else(|_| Err(io::Error::other("the MCAP writer thread panicked"))),
            None => Err(io::Error::other("the MCAP writer has already stopped")),
        }
    }

    /// Adds a schema; returns its id (from 1).
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        self.stats.schema_count += 1;
        let id = self.stats.schema_count;
        let mut rec = Vec::new();
        let r = rec.open(op::SCHEMA);
        rec.u16(id);
        rec.str(name);
        rec.str(encoding);
        rec.u32(data.len() as u32);
        rec.extend_from_slice(data);
        rec.close(r);
        self.schemas.extend_from_slice(&rec);
        self.send(Job::Raw(rec, Indexed::Plain))?;
        if let Some((_, schemas)) = &mut self.live {
            schemas.push((name.into(), encoding.into(), data.to_vec()));
        }
        Ok(id)
    }

    /// Adds a channel; returns its id (from 0).
    pub fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> io::Result<u16> {
        let id = self.next_channel;
        self.next_channel += 1;
        self.stats.channel_count += 1;
        let mut rec = Vec::new();
        let r = rec.open(op::CHANNEL);
        rec.u16(id);
        rec.u16(schema_id);
        rec.str(topic);
        rec.str(message_encoding);
        rec.map(metadata);
        rec.close(r);
        self.channels.extend_from_slice(&rec);
        self.open.index.resize(id as usize + 1, Vec::new());
        self.counts.resize(id as usize + 1, 0);
        self.send(Job::Raw(rec, Indexed::Plain))?;
        if let Some((sink, schemas)) = &mut self.live
            && let Some((name, encoding, data)) = schema_id
                .checked_sub(1)
                .and_then(|i| schemas.get(i as usize))
        {
            let schema = LiveSchema {
                name,
                encoding,
                data,
            };
            sink.channel(id, topic, message_encoding, &schema);
        }
        Ok(id)
    }

    /// Writes one message on channel `channel` (an id from [`Writer::add_channel`]).
    #[inline]
    pub fn message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> io::Result<()> {
        let c = &mut self.open;
        let offset = c.records.len() as u64;
        let mut head = [0u8; 31];
        head[0] = op::MESSAGE;
        head[1..9].copy_from_slice(&(22 + data.len() as u64).to_le_bytes());
        head[9..11].copy_from_slice(&channel.to_le_bytes());
        head[11..15].copy_from_slice(&sequence.to_le_bytes());
        head[15..23].copy_from_slice(&log_time.to_le_bytes());
        head[23..31].copy_from_slice(&publish_time.to_le_bytes());
        c.records.extend_from_slice(&head);
        c.records.extend_from_slice(data);
        c.index[channel as usize].push((log_time, offset));
        c.start = c.start.min(log_time);
        c.end = c.end.max(log_time);
        self.counts[channel as usize] += 1;
        if let Some((sink, _)) = &mut self.live {
            sink.message(channel, log_time, data);
        }
        if c.records.len() >= self.chunk_size {
            self.close_chunk()?;
        }
        Ok(())
    }

    /// Hands the open chunk to the worker (nothing when it is empty).
    fn close_chunk(&mut self) -> io::Result<()> {
        if self.open.records.is_empty() {
            return Ok(());
        }
        let channels = self.open.index.len();
        let mut next = match self.spare.try_recv() {
            Ok(b) => b,
            Err(_) => ChunkBuf::new(self.open.records.capacity(), channels),
        };
        next.index.resize(channels, Vec::new());
        let full = std::mem::replace(&mut self.open, next);
        self.stats.start = self.stats.start.min(full.start);
        self.stats.end = self.stats.end.max(full.end);
        self.send(Job::Chunk(full))
    }

    /// Writes a metadata record (outside chunks).
    pub fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> io::Result<()> {
        self.stats.metadata_count += 1;
        let mut rec = Vec::new();
        let r = rec.open(op::METADATA);
        rec.str(name);
        rec.map(entries);
        rec.close(r);
        let name = name.to_string();
        self.send(Job::Raw(rec, Indexed::Metadata { name }))
    }

    /// Writes an attachment (outside chunks).
    pub fn attach(
        &mut self,
        log_time: u64,
        create_time: u64,
        name: &str,
        media_type: &str,
        data: &[u8],
    ) -> io::Result<()> {
        self.stats.attachment_count += 1;
        let mut rec = Vec::new();
        let r = rec.open(op::ATTACHMENT);
        rec.u64(log_time);
        rec.u64(create_time);
        rec.str(name);
        rec.str(media_type);
        rec.u64(data.len() as u64);
        rec.extend_from_slice(data);
        let crc = crc32fast::hash(&rec[r..]);
        rec.u32(crc);
        rec.close(r);
        let index = Indexed::Attachment {
            log_time,
            create_time,
            data_size: data.len() as u64,
            name: name.into(),
            media_type: media_type.into(),
        };
        self.send(Job::Raw(rec, index))
    }

    /// Closes the open chunk and has the worker push everything to the file.
    pub fn flush(&mut self) -> io::Result<()> {
        self.close_chunk()?;
        self.send(Job::Flush)
    }

    /// Writes the summary and footer and returns the file, flushed.
    pub fn finish(mut self) -> io::Result<std::fs::File> {
        self.close_chunk()?;
        let mut statistics = self.stats.clone();
        statistics.message_count = self.counts.iter().sum();
        statistics.per_channel = self
            .counts
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(c, n)| (c as u16, *n))
            .collect();
        if statistics.message_count == 0 {
            (statistics.start, statistics.end) = (0, 0);
        }
        let finish = Job::Finish {
            schemas: std::mem::take(&mut self.schemas),
            channels: std::mem::take(&mut self.channels),
            statistics,
        };
        self.send(finish)?;
        self.join()
    }
}

impl Drop for Writer {
    /// An unfinished writer (an error on the way) still gets every chunk it closed into
    /// the file, for `dynfts recover`.
    fn drop(&mut self) {
        if self.worker.is_some() || self.inline.is_some() {
            let _ = self.close_chunk();
            let _ = self.join();
        }
    }
}

/// The worker's side: the file, its write position and the summary's indexes.
struct Sink {
    out: io::BufWriter<std::fs::File>,
    position: u64,
    /// CRC of the data section so far.
    crc: crc32fast::Hasher,
    chunk_indexes: Vec<u8>,
    attachment_indexes: Vec<u8>,
    metadata_indexes: Vec<u8>,
    chunk_count: u32,
    compressed: Vec<u8>,
    tail: Vec<u8>,
}

impl Sink {
    fn new(out: io::BufWriter<std::fs::File>) -> Sink {
        Sink {
            out,
            position: 0,
            crc: crc32fast::Hasher::new(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            chunk_count: 0,
            compressed: Vec::new(),
            tail: Vec::new(),
        }
    }

    fn write(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out.write_all(bytes)?;
        self.crc.update(bytes);
        self.position += bytes.len() as u64;
        Ok(())
    }

    fn run(
        mut self,
        jobs: Receiver<Job>,
        give_back: mpsc::Sender<ChunkBuf>,
    ) -> io::Result<std::fs::File> {
        let mut zstd = zstd::bulk::Compressor::new(ZSTD_LEVEL)?;
        while let Ok(job) = jobs.recv() {
            if self.handle(job, &mut zstd, &give_back)? {
                return self.out.into_inner().map_err(|e| e.into_error());
            }
        }
        // The stepping thread dropped the writer unfinished: keep what came.
        self.out.flush()?;
        self.out.into_inner().map_err(|e| e.into_error())
    }

    /// Does one job; true when it finished the file.
    fn handle(
        &mut self,
        job: Job,
        zstd: &mut zstd::bulk::Compressor,
        give_back: &mpsc::Sender<ChunkBuf>,
    ) -> io::Result<bool> {
        match job {
            Job::Raw(rec, index) => self.raw(&rec, index)?,
            Job::Chunk(mut c) => {
                self.chunk(&c, zstd)?;
                c.clear();
                // The stepping thread may have finished; then the buffer just goes.
                let _ = give_back.send(c);
            }
            Job::Flush => self.out.flush()?,
            Job::Finish {
                schemas,
                channels,
                statistics,
            } => {
                self.summary(&schemas, &channels, statistics)?;
                self.out.flush()?;
                return Ok(true);
            }
        }
        Ok(false)
    }

    fn raw(&mut self, rec: &[u8], index: Indexed) -> io::Result<()> {
        let (offset, length) = (self.position, rec.len() as u64);
        self.write(rec)?;
        match index {
            Indexed::Plain => {}
            Indexed::Attachment {
                log_time,
                create_time,
                data_size,
                name,
                media_type,
            } => {
                let b = &mut self.attachment_indexes;
                let r = b.open(op::ATTACHMENT_INDEX);
                b.u64(offset);
                b.u64(length);
                b.u64(log_time);
                b.u64(create_time);
                b.u64(data_size);
                b.str(&name);
                b.str(&media_type);
                b.close(r);
            }
            Indexed::Metadata { name } => {
                let b = &mut self.metadata_indexes;
                let r = b.open(op::METADATA_INDEX);
                b.u64(offset);
                b.u64(length);
                b.str(&name);
                b.close(r);
            }
        }
        Ok(())
    }

    fn chunk(&mut self, c: &ChunkBuf, zstd: &mut zstd::bulk::Compressor) -> io::Result<()> {
        self.compressed.clear();
        self.compressed
            .reserve(zstd::zstd_safe::compress_bound(c.records.len()));
        zstd.compress_to_buffer(&c.records, &mut self.compressed)?;
        let chunk_start = self.position;
        let mut head = Vec::with_capacity(64);
        let r = head.open(op::CHUNK);
        head.u64(c.start);
        head.u64(c.end);
        head.u64(c.records.len() as u64);
        head.u32(crc32fast::hash(&c.records));
        head.str("zstd");
        head.u64(self.compressed.len() as u64);
        let body = (head.len() - r + self.compressed.len()) as u64;
        head[r - 8..r].copy_from_slice(&body.to_le_bytes());
        self.write(&head)?;
        let compressed = std::mem::take(&mut self.compressed);
        let written = self.write(&compressed);
        self.compressed = compressed;
        written?;
        let chunk_length = self.position - chunk_start;

        let mut tail = std::mem::take(&mut self.tail);
        tail.clear();
        let mut offsets = Vec::new();
        for (channel, entries) in c.index.iter().enumerate() {
            if entries.is_empty() {
                continue;
            }
            offsets.push((channel as u16, self.position + tail.len() as u64));
            let r = tail.open(op::MESSAGE_INDEX);
            tail.u16(channel as u16);
            tail.u32((entries.len() * 16) as u32);
            for (t, o) in entries {
                tail.u64(*t);
                tail.u64(*o);
            }
            tail.close(r);
        }
        let written = self.write(&tail);
        let index_length = tail.len() as u64;
        self.tail = tail;
        written?;

        let b = &mut self.chunk_indexes;
        let r = b.open(op::CHUNK_INDEX);
        b.u64(c.start);
        b.u64(c.end);
        b.u64(chunk_start);
        b.u64(chunk_length);
        b.u32((offsets.len() * 10) as u32);
        for (channel, at) in offsets {
            b.u16(channel);
            b.u64(at);
        }
        b.u64(index_length);
        b.str("zstd");
        b.u64(self.compressed.len() as u64);
        b.u64(c.records.len() as u64);
        b.close(r);
        self.chunk_count += 1;
        Ok(())
    }

    fn summary(&mut self, schemas: &[u8], channels: &[u8], s: Statistics) -> io::Result<()> {
        let mut end = Vec::new();
        let r = end.open(op::DATA_END);
        end.u32(self.crc.clone().finalize());
        end.close(r);
        self.write(&end)?;

        let summary_start = self.position;
        let mut stats = Vec::new();
        let r = stats.open(op::STATISTICS);
        stats.u64(s.message_count);
        stats.u16(s.schema_count);
        stats.u32(s.channel_count);
        stats.u32(s.attachment_count);
        stats.u32(s.metadata_count);
        stats.u32(self.chunk_count);
        stats.u64(s.start);
        stats.u64(s.end);
        stats.u32((s.per_channel.len() * 10) as u32);
        for (c, n) in &s.per_channel {
            stats.u16(*c);
            stats.u64(*n);
        }
        stats.close(r);
        let groups: [(u8, &[u8]); 6] = [
            (op::SCHEMA, schemas),
            (op::CHANNEL, channels),
            (op::STATISTICS, &stats),
            (op::CHUNK_INDEX, &self.chunk_indexes),
            (op::ATTACHMENT_INDEX, &self.attachment_indexes),
            (op::METADATA_INDEX, &self.metadata_indexes),
        ];
        let mut summary = Vec::new();
        let mut offsets = Vec::new();
        for (opcode, bytes) in groups {
            if bytes.is_empty() {
                continue;
            }
            let r = offsets.open(op::SUMMARY_OFFSET);
            offsets.u8(opcode);
            offsets.u64(summary_start + summary.len() as u64);
            offsets.u64(bytes.len() as u64);
            offsets.close(r);
            summary.extend_from_slice(bytes);
        }
        let offset_start = summary_start + summary.len() as u64;
        summary.extend_from_slice(&offsets);
        summary.u8(op::FOOTER);
        summary.u64(20);
        summary.u64(summary_start);
        summary.u64(offset_start);
        // The summary CRC covers the summary and offsets up to the footer's CRC field.
        let crc = crc32fast::hash(&summary);
        summary.u32(crc);
        summary.extend_from_slice(MAGIC);
        self.out.write_all(&summary)?;
        self.position += summary.len() as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads a finished file back with the `mcap` crate, through its indexes as well as
    /// linearly.
    #[test]
    fn the_mcap_crate_reads_everything_back_linearly_and_through_the_indexes() {
        let dir = std::env::temp_dir().join(format!("dynfts-writer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.mcap");
        let mut w = Writer::new(std::fs::File::create(&path).unwrap(), "test", 1000).unwrap();
        let schema = w.add_schema("s", "ros2msg", b"int32 x").unwrap();
        let topics = ["/a", "/b", "/c"];
        let mut meta = BTreeMap::new();
        meta.insert("k".to_string(), "v".to_string());
        let ids: Vec<u16> = topics
            .iter()
            .map(|t| w.add_channel(schema, t, "cdr", &meta).unwrap())
            .collect();
        // Interleaved channels, payloads of varying length, a flush and an attachment
        // midway, times not monotonic across channels.
        let mut sent = Vec::new();
        for k in 0..3000u64 {
            let c = (k * 7 % 3) as usize;
            let t = k * 1000 + (c as u64) * 333;
            let data: Vec<u8> = (0..(k % 37) as u8).map(|b| b ^ (k as u8)).collect();
            w.message(ids[c], k as u32, t, t + 1, &data).unwrap();
            sent.push((topics[c], k as u32, t, data));
            if k == 1500 {
                w.flush().unwrap();
                w.attach(5, 6, "a.xml", "application/xml", b"<x/>").unwrap();
            }
        }
        w.metadata("run", &meta).unwrap();
        let file = w.finish().unwrap();
        drop(file);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();

        let linear: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
        assert_eq!(linear.len(), sent.len());
        for (m, (topic, seq, t, data)) in linear.iter().zip(&sent) {
            assert_eq!(
                (
                    m.channel.topic.as_str(),
                    m.sequence,
                    m.log_time,
                    m.publish_time
                ),
                (*topic, *seq, *t, t + 1)
            );
            assert_eq!(&m.data[..], &data[..]);
            assert_eq!(m.channel.metadata, meta);
        }

        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        let stats = summary.stats.as_ref().expect("statistics");
        assert_eq!(stats.message_count, 3000);
        assert_eq!((stats.schema_count, stats.channel_count), (1, 3));
        assert_eq!((stats.attachment_count, stats.metadata_count), (1, 1));
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 20);
        assert_eq!(
            (stats.message_start_time, stats.message_end_time),
            (0, 2999 * 1000 + 666)
        );
        assert_eq!(stats.channel_message_counts.values().sum::<u64>(), 3000);
        let mut through_index = 0;
        for ci in &summary.chunk_indexes {
            for (channel, entries) in summary.read_message_indexes(&bytes, ci).unwrap() {
                for e in entries {
                    let m = summary.seek_message(&bytes, ci, &e).unwrap();
                    assert_eq!(
                        (m.channel.topic.as_str(), m.log_time),
                        (channel.topic.as_str(), e.log_time)
                    );
                    assert!(
                        ci.message_start_time <= e.log_time && e.log_time <= ci.message_end_time
                    );
                    let (_, seq, _, data) = &sent[m.sequence as usize];
                    assert_eq!((&m.data[..], m.sequence), (&data[..], *seq));
                    through_index += 1;
                }
            }
        }
        assert_eq!(through_index, 3000);
        let a = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(
            (a.name.as_str(), &a.data[..], a.log_time, a.create_time),
            ("a.xml", &b"<x/>"[..], 5, 6)
        );
        let md = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
        assert_eq!((md.name.as_str(), &md.metadata), ("run", &meta));

        // The footer's summary CRC and the data section CRC hold.
        let n = bytes.len();
        let footer = &bytes[n - 8 - 29..n - 8];
        let summary_start = u64::from_le_bytes(footer[9..17].try_into().unwrap()) as usize;
        let crc = u32::from_le_bytes(footer[25..29].try_into().unwrap());
        assert_eq!(crc32fast::hash(&bytes[summary_start..n - 8 - 4]), crc);
        let data_end = summary_start - 13;
        assert_eq!(bytes[data_end], op::DATA_END);
        let data_crc = u32::from_le_bytes(bytes[data_end + 9..data_end + 13].try_into().unwrap());
        assert_eq!(crc32fast::hash(&bytes[..data_end]), data_crc);
    }

    #[test]
    fn a_file_cut_anywhere_recovers_every_chunk_before_the_cut() {
        // What a killed writer leaves: the file up to some byte. `dynfts recover` keeps
        // exactly the messages of the chunks that ended before it, in order.
        let dir = std::env::temp_dir().join(format!("dynfts-cut-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("whole.mcap");
        let mut w = Writer::new(std::fs::File::create(&path).unwrap(), "test", 4000).unwrap();
        let schema = w.add_schema("s", "ros2msg", b"int32 x").unwrap();
        let ids = [
            w.add_channel(schema, "/a", "cdr", &BTreeMap::new())
                .unwrap(),
            w.add_channel(schema, "/b", "cdr", &BTreeMap::new())
                .unwrap(),
        ];
        for k in 0..2000u64 {
            let data = k.to_le_bytes();
            w.message(ids[(k % 2) as usize], k as u32, k * 10, k * 10, &data)
                .unwrap();
            if k % 300 == 0 {
                w.flush().unwrap();
            }
        }
        drop(w.finish().unwrap());
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let ends: Vec<(u64, u64)> = summary
            .chunk_indexes
            .iter()
            .map(|c| {
                let n: usize = summary
                    .read_message_indexes(&bytes, c)
                    .unwrap()
                    .values()
                    .map(Vec::len)
                    .sum();
                (c.chunk_start_offset + c.chunk_length, n as u64)
            })
            .collect();
        let n = bytes.len();
        for cut in (1..40)
            .map(|i| n * i / 40)
            .chain(ends.iter().map(|e| e.0 as usize))
        {
            let expected: u64 = ends
                .iter()
                .filter(|e| e.0 as usize <= cut)
                .map(|e| e.1)
                .sum();
            let out = dir.join("fixed.mcap");
            let kept = super::super::recover::recover(&bytes[..cut], &out).unwrap();
            assert_eq!(kept.messages, expected, "cut at {cut} of {n}");
            let fixed = std::fs::read(&out).unwrap();
            let got: Vec<u32> = mcap::MessageStream::new(&fixed)
                .unwrap()
                .map(|m| m.unwrap().sequence)
                .collect();
            assert_eq!(
                got,
                (0..expected as u32).collect::<Vec<_>>(),
                "cut at {cut}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_empty_file_is_valid() {
        let path =
            std::env::temp_dir().join(format!("dynfts-writer-empty-{}.mcap", std::process::id()));
        let w = Writer::new(std::fs::File::create(&path).unwrap(), "test", 1000).unwrap();
        drop(w.finish().unwrap());
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(mcap::MessageStream::new(&bytes).unwrap().count(), 0);
        let s = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(s.stats.unwrap().message_count, 0);
    }
}
