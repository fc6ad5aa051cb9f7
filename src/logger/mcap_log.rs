//! The MCAP side of `dynfts run`: one ROS 2 JointState channel per signal group, a ROS 2
//! Log channel, metadata and attachments, zstd chunks flushed at least once per
//! simulated or wall-clock second.
//!
//! Log time (and publish time) is the simulation time t in nanoseconds, round(t * 1e9),
//! with t = 0 s at the Unix epoch, which is how viewers display it.

use super::mcap_writer::Writer;
use super::ros2::{self, JointStateEncoder};
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Records per chunk before it closes, at most (chunks also close every simulated and
/// wall-clock second); Foxglove advises chunks of 4 MB or less.
const CHUNK_SIZE: usize = 4 << 20;

/// Converts a simulation time [s] to log time [ns].
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// Writes one message stamped `ns` (log time = publish time) and advances `sequence`.
#[inline]
fn put(
    writer: &mut Writer,
    path: &std::path::Path,
    channel: u16,
    sequence: &mut u32,
    ns: u64,
    data: &[u8],
) -> Result<()> {
    let s = *sequence;
    *sequence = sequence.wrapping_add(1);
    writer
        .message(channel, s, ns, ns, data)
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
    writer: Writer,
    joint_state_schema: u16,
    log_channel: u16,
    log_sequence: u32,
    log_buf: Vec<u8>,
    last_flush_sim: f64,
    last_flush_wall: Instant,
    /// Path of the file.
    pub path: std::path::PathBuf,
}

/// The error with its chain of causes ("No space left on device" sits at the bottom) and
/// what the user can do about the file.
fn write_error(path: &std::path::Path, e: &dyn std::error::Error) -> Error {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(&format!(": {c}"));
        cause = c.source();
    }
    Error::Io(format!(
        "{}: writing failed ({text}); the file holds every chunk flushed so far, and \
         `dynfts recover {} FIXED.mcap` rebuilds it into a finished file",
        path.display(),
        path.display()
    ))
}

fn mcap_err(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| write_error(path, &e)
}

impl McapLog {
    /// Creates the file with a ros2msg schema per message type.
    pub fn create(path: &std::path::Path, start_time: f64) -> Result<McapLog> {
        let file = std::fs::File::create(path)
            .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
        let library = format!("dynfts {}", env!("CARGO_PKG_VERSION"));
        let mut writer = Writer::new(file, &library, CHUNK_SIZE).map_err(mcap_err(path))?;
        let log_schema = writer
            .add_schema(
                "rcl_interfaces/msg/Log",
                "ros2msg",
                ros2::LOG_SCHEMA.as_bytes(),
            )
            .map_err(mcap_err(path))?;
        let joint_state_schema = writer
            .add_schema(
                "sensor_msgs/msg/JointState",
                "ros2msg",
                ros2::JOINT_STATE_SCHEMA.as_bytes(),
            )
            .map_err(mcap_err(path))?;
        let log_channel = writer
            .add_channel(log_schema, "/fmu/log", "cdr", &BTreeMap::new())
            .map_err(mcap_err(path))?;
        Ok(McapLog {
            writer,
            joint_state_schema,
            log_channel,
            log_sequence: 0,
            log_buf: Vec::new(),
            last_flush_sim: start_time,
            last_flush_wall: Instant::now(),
            path: path.to_path_buf(),
        })
    }

    /// Adds a signal group.
    pub fn group(&mut self, topic: &str, names: Vec<String>) -> Result<Group> {
        let channel = self
            .writer
            .add_channel(self.joint_state_schema, topic, "cdr", &BTreeMap::new())
            .map_err(mcap_err(&self.path))?;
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
        put(
            &mut self.writer,
            &self.path,
            g.channel,
            &mut g.sequence,
            ns,
            data,
        )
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
        put(
            &mut self.writer,
            &self.path,
            self.log_channel,
            &mut self.log_sequence,
            ns,
            &self.log_buf,
        )
    }

    /// A metadata record.
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        self.writer
            .metadata(name, &entries)
            .map_err(mcap_err(&self.path))
    }

    /// An attachment.
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<()> {
        self.writer
            .attach(0, 0, name, media_type, data)
            .map_err(mcap_err(&self.path))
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
        self.writer.flush().map_err(mcap_err(&self.path))?;
        self.last_flush_sim = t;
        self.last_flush_wall = Instant::now();
        Ok(())
    }

    /// Writes the summary and footer; the file is then complete and indexed.
    pub fn finish(self) -> Result<u64> {
        let path = self.path;
        let file = self.writer.finish().map_err(mcap_err(&path))?;
        let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
        file.sync_all().map_err(io)?;
        Ok(file.metadata().map(|m| m.len()).unwrap_or(0))
    }
}
