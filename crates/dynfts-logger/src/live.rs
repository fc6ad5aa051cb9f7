//! The live side of a run (`dynfts run --live`, `--realtime`): the records the MCAP
//! writer writes, mirrored as they are written to a [`LiveSink`] (the Foxglove WebSocket
//! server of the command line), and the run paced against the wall clock.
//!
//! The logger knows no protocol: the sink is a trait that the front end supplies, so the
//! file's channels, schemas and messages are the live ones by construction.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A channel's schema, as the MCAP file declares it.
pub struct LiveSchema<'a> {
    /// The schema's name (`sensor_msgs/msg/JointState`).
    pub name: &'a str,
    /// Its encoding (`ros2msg`).
    pub encoding: &'a str,
    /// Its text.
    pub data: &'a [u8],
}

/// Where a run's records go live, beside the file.
pub trait LiveSink: Send {
    /// A channel, as the file declares it: its id, topic, message encoding and schema.
    fn channel(&mut self, id: u16, topic: &str, message_encoding: &str, schema: &LiveSchema);
    /// One message, the bytes the file holds, at log time `log_time` \[ns\]. Must not
    /// block: a client that cannot keep up loses live messages, never the file's.
    fn message(&mut self, channel: u16, log_time: u64, data: &[u8]);
}

/// The sink handed to the process that writes the file (taken once: the supervisor, or
/// this process with `--in-process`).
pub type LiveSlot = Arc<Mutex<Option<Box<dyn LiveSink>>>>;

/// What `--live` and `--realtime` ask of a run.
#[derive(Clone, Default)]
pub struct LiveView {
    /// The live sink (None: the file only).
    pub sink: Option<LiveSlot>,
    /// Simulated seconds per wall-clock second (None: as fast as it can).
    pub realtime: Option<f64>,
}

impl LiveView {
    /// Takes the sink for the file's writer (None when there is none or it was taken).
    pub fn take_sink(&self) -> Option<Box<dyn LiveSink>> {
        let slot = self.sink.as_ref()?;
        slot.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// Paces a run against the wall clock: the sample at simulated time t is written no
/// earlier than (t - t0) / factor after the first.
pub struct Pace {
    factor: Option<f64>,
    t0: f64,
    start: Instant,
}

impl Pace {
    /// Starts the clock at simulated time `t0` \[s\]; `factor` from [`LiveView::realtime`].
    pub fn new(factor: Option<f64>, t0: f64) -> Pace {
        Pace {
            factor,
            t0,
            start: Instant::now(),
        }
    }

    /// Sleeps until the wall clock reaches simulated time `t` \[s\] (at once without a
    /// factor, or when the run is behind).
    #[inline]
    pub fn wait(&self, t: f64) {
        let Some(factor) = self.factor else {
            return;
        };
        let due = Duration::from_secs_f64(((t - self.t0) / factor).max(0.0));
        if let Some(ahead) = due.checked_sub(self.start.elapsed()) {
            std::thread::sleep(ahead);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paced_run_takes_its_simulated_time_over_the_factor() {
        // 0.2 s simulated at factor 2 is at least 0.1 s of wall time, whatever the steps.
        let pace = Pace::new(Some(2.0), 1.0);
        for k in 0..=20 {
            pace.wait(1.0 + 0.01 * k as f64);
        }
        assert!(pace.start.elapsed() >= Duration::from_millis(100));
        // Without a factor nothing waits: a simulated hour passes at once.
        let free = Pace::new(None, 0.0);
        free.wait(3600.0);
        assert!(free.start.elapsed() < Duration::from_secs(60));
    }
}
