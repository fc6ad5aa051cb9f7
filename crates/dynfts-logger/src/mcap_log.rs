//! The MCAP side of `dynfts run`: one ROS 2 JointState channel per signal group, a ROS 2
//! Log channel, metadata and attachments, zstd chunks flushed at least once per
//! simulated or wall-clock second.
//!
//! Log time (and publish time) is the simulation time t in nanoseconds, round(t * 1e9),
//! with t = 0 s at the Unix epoch, which is how viewers display it.

use super::mcap_writer::{Writer, write_error};
use super::ros2::{self, JointStateEncoder};
use dynfts_core::error::{Error, Result};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Records per chunk before it closes, at most (chunks also close every simulated and
/// wall-clock second); Foxglove advises chunks of 4 MB or less.
const CHUNK_SIZE: usize = 4 << 20;

/// Converts a simulation time \[s\] to log time \[ns\].
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// Where the records go: the file, or (in a supervised child) the supervisor that
/// writes it.
// One per run: boxing the writer would only add an indirection on the per-message path.
#[allow(clippy::large_enum_variant)]
enum Backend {
    Local(Writer, dynfts_io::output::Pending),
    Remote(super::supervise::Remote),
}

impl Backend {
    #[inline]
    fn message(&mut self, channel: u16, seq: u32, ns: u64, data: &[u8]) -> std::io::Result<()> {
        match self {
            Backend::Local(w, _) => w.message(channel, seq, ns, ns, data),
            Backend::Remote(r) => {
                r.message(channel, seq, ns, ns, data);
                Ok(())
            }
        }
    }
    fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> std::io::Result<u16> {
        match self {
            Backend::Local(w, _) => w.add_schema(name, encoding, data),
            Backend::Remote(r) => Ok(r.add_schema(name, encoding, data)),
        }
    }
    fn add_channel(&mut self, schema: u16, topic: &str) -> std::io::Result<u16> {
        match self {
            Backend::Local(w, _) => w.add_channel(schema, topic, "cdr", &BTreeMap::new()),
            Backend::Remote(r) => Ok(r.add_channel(schema, topic, "cdr")),
        }
    }
    fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> std::io::Result<()> {
        match self {
            Backend::Local(w, _) => w.metadata(name, entries),
            Backend::Remote(r) => {
                r.metadata(name, entries);
                Ok(())
            }
        }
    }
    fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> std::io::Result<()> {
        match self {
            Backend::Local(w, _) => w.attach(0, 0, name, media_type, data),
            Backend::Remote(r) => {
                r.attach(name, media_type, data);
                Ok(())
            }
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Backend::Local(w, _) => w.flush(),
            Backend::Remote(r) => {
                r.flush();
                Ok(())
            }
        }
    }
    /// After a write error the file is kept (every chunk flushed so far), for recover.
    fn keep_on_drop(&mut self) {
        if let Backend::Local(_, p) = self {
            p.keep_on_drop();
        }
    }
}

/// Writes one message stamped `ns` (log time = publish time) and advances `sequence`.
#[inline]
fn put(
    writer: &mut Backend,
    path: &std::path::Path,
    channel: u16,
    sequence: &mut u32,
    ns: u64,
    data: &[u8],
) -> Result<()> {
    let s = *sequence;
    *sequence = sequence.wrapping_add(1);
    writer
        .message(channel, s, ns, data)
        .map_err(|e| write_error(path, &e))
}

/// One JointState channel.
pub struct Group {
    channel: u16,
    encoder: JointStateEncoder,
    sequence: u32,
}

/// An open MCAP file being written.
pub struct McapLog {
    writer: Backend,
    joint_state_schema: u16,
    log_channel: u16,
    log_sequence: u32,
    log_buf: Vec<u8>,
    last_flush_sim: f64,
    last_flush_wall: Instant,
    /// Where the file is being written (the output policy's temporary file).
    pub path: std::path::PathBuf,
    /// The path the user gave.
    target: std::path::PathBuf,
}

fn mcap_err(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| write_error(path, &e)
}

impl McapLog {
    /// Creates the file with a ros2msg schema per message type.
    ///
    /// Under the output policy ([`dynfts_io::output`]) the bytes go to a temporary file
    /// beside `path`, which [`McapLog::finish`] renames over it; a write error keeps the
    /// temporary file (every chunk flushed so far) for `dynfts recover`.
    ///
    /// The live sink, if any, is taken by the process that writes the file: this one, or
    /// the supervisor of a child ([`super::supervise`]).
    pub fn create(
        path: &std::path::Path,
        start_time: f64,
        live: &super::live::LiveView,
    ) -> Result<McapLog> {
        let library = format!("dynfts {}", env!("CARGO_PKG_VERSION"));
        let (mut writer, writing) = if super::supervise::in_child() {
            let r = super::supervise::Remote::create(path, &library, CHUNK_SIZE)
                .map_err(Error::Refused)?;
            (Backend::Remote(r), path.to_path_buf())
        } else {
            let (file, pending) = dynfts_io::output::create(path)?;
            let writing = pending.writing_to().to_path_buf();
            let mut w =
                Writer::new(file, &library, CHUNK_SIZE).map_err(|e| write_error(&writing, &e))?;
            if let Some(sink) = live.take_sink() {
                w.set_live(sink);
            }
            (Backend::Local(w, pending), writing)
        };
        let mcap_err = |e: std::io::Error| write_error(&writing, &e);
        let log_schema = writer
            .add_schema(
                "rcl_interfaces/msg/Log",
                "ros2msg",
                ros2::LOG_SCHEMA.as_bytes(),
            )
            .map_err(mcap_err)?;
        let joint_state_schema = writer
            .add_schema(
                "sensor_msgs/msg/JointState",
                "ros2msg",
                ros2::JOINT_STATE_SCHEMA.as_bytes(),
            )
            .map_err(mcap_err)?;
        let log_channel = writer
            .add_channel(log_schema, "/fmu/log")
            .map_err(mcap_err)?;
        Ok(McapLog {
            writer,
            joint_state_schema,
            log_channel,
            log_sequence: 0,
            log_buf: Vec::new(),
            last_flush_sim: start_time,
            last_flush_wall: Instant::now(),
            path: writing,
            target: path.to_path_buf(),
        })
    }

    /// Adds a signal group.
    pub fn group(&mut self, topic: &str, names: Vec<String>) -> Result<Group> {
        let channel = self
            .writer
            .add_channel(self.joint_state_schema, topic)
            .map_err(mcap_err(&self.path));
        let channel = self.kept_on(channel)?;
        Ok(Group {
            encoder: JointStateEncoder::new(&names),
            channel,
            sequence: 0,
        })
    }

    /// Writes one sample of a group.
    pub fn write(&mut self, g: &mut Group, t: f64, values: &[f64]) -> Result<()> {
        let ns = log_time(t);
        let data = g.encoder.encode(ns, values);
        let r = put(
            &mut self.writer,
            &self.path,
            g.channel,
            &mut g.sequence,
            ns,
            data,
        );
        self.kept_on(r)
    }

    /// After a write error the file is kept (every chunk flushed so far), for recover.
    fn kept_on<T>(&mut self, r: Result<T>) -> Result<T> {
        if r.is_err() {
            self.writer.keep_on_drop();
        }
        r
    }

    /// Writes one log message (`level` from [`ros2::level`]).
    pub fn log(
        &mut self,
        t: f64,
        level: u8,
        name: &str,
        message: &str,
        function: &str,
    ) -> Result<()> {
        let ns = log_time(t);
        ros2::encode_log(&mut self.log_buf, ns, level, name, message, function);
        let r = put(
            &mut self.writer,
            &self.path,
            self.log_channel,
            &mut self.log_sequence,
            ns,
            &self.log_buf,
        );
        self.kept_on(r)
    }

    /// A metadata record.
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        let r = self
            .writer
            .metadata(name, &entries)
            .map_err(mcap_err(&self.path));
        self.kept_on(r)
    }

    /// An attachment.
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<()> {
        let r = self
            .writer
            .attach(name, media_type, data)
            .map_err(mcap_err(&self.path));
        self.kept_on(r)
    }

    /// Flushes when a simulated second has passed since the last flush, or (checked
    /// every call with `check_wall`) a wall-clock second.
    pub fn maybe_flush(&mut self, t: f64, check_wall: bool) -> Result<()> {
        if t - self.last_flush_sim >= 1.0
            || (check_wall && self.last_flush_wall.elapsed() >= Duration::from_secs(1))
        {
            self.flush(t)?;
        }
        Ok(())
    }

    /// Closes the current chunk and pushes it to the file.
    pub fn flush(&mut self, t: f64) -> Result<()> {
        let r = self.writer.flush().map_err(mcap_err(&self.path));
        self.kept_on(r)?;
        self.last_flush_sim = t;
        self.last_flush_wall = Instant::now();
        Ok(())
    }

    /// Writes the summary and footer and makes the file the output; it is then complete
    /// and indexed. A write error keeps what was flushed, for `dynfts recover`.
    pub fn finish(self) -> Result<u64> {
        let McapLog { writer, path, .. } = self;
        match writer {
            Backend::Remote(r) => r.finish().map_err(Error::Refused),
            Backend::Local(w, mut pending) => {
                let file = match w.finish() {
                    Ok(f) => f,
                    Err(e) => {
                        pending.keep_on_drop();
                        return Err(write_error(&path, &e));
                    }
                };
                dynfts_io::output::sync(&file);
                let size = file.metadata().map(|m| m.len()).unwrap_or(0);
                drop(file);
                pending.commit()?;
                Ok(size)
            }
        }
    }

    /// The path the user gave for the file.
    pub fn target(&self) -> &std::path::Path {
        &self.target
    }
}
