//! The live view of `dynfts run --live`: the run's channels, schemas and messages, as the
//! logger writes them to MCAP, served over the Foxglove WebSocket protocol
//! (`foxglove.websocket.v1`) by the official Foxglove SDK.
//!
//! The logger hands every record to a [`LiveSink`] as it writes it to the file
//! ([`dynfts_logger::live`]); this crate is that sink. A message is sent only to clients
//! subscribed to its channel and never waits for them: the SDK queues up to
//! [`BACKLOG`] messages per client and drops the oldest when a client falls further
//! behind, so a slow client loses live messages and the file loses none.
#![warn(missing_docs)]

use dynfts_logger::live::{LiveSchema, LiveSink};
use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer,
    WebSocketServerHandle,
};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// Where `--live` serves when given no address: loopback, Foxglove's usual port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Messages queued per client before the oldest are dropped.
pub const BACKLOG: usize = 1024;

/// The server's clock advances to a message's log time at most this often \[ns of log
/// time\], so that Foxglove's live playhead follows the simulated time.
const TIME_STEP_NS: u64 = 10_000_000;

/// What the live view did, counted as it went.
#[derive(Default)]
struct Counts {
    /// Messages handed to the server for at least one subscribed client.
    sent: AtomicU64,
    /// Messages logged while no client was subscribed to their channel.
    unheard: AtomicU64,
    /// Channels advertised.
    channels: AtomicU64,
}

/// Subscriptions open on the server, so that a message nobody subscribed to costs one
/// relaxed load (the SDK's own per-channel check is the precise one behind it).
#[derive(Default)]
struct Subscriptions(AtomicUsize);

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, _client: Client, _channel: ChannelView) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
    fn on_unsubscribe(&self, _client: Client, _channel: ChannelView) {
        let _ = self
            .0
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1));
    }
}

/// A Foxglove WebSocket server for one run.
pub struct LiveServer {
    addr: SocketAddr,
    counts: Arc<Counts>,
    sink: Option<FoxgloveSink>,
}

/// Parses `--live`'s address: `HOST:PORT` (an IP or a name such as `localhost`), or a
/// port alone, which serves on loopback.
pub fn parse_addr(text: &str) -> Result<SocketAddr, String> {
    let text = text.trim();
    if let Ok(port) = text.parse::<u16>() {
        return Ok(SocketAddr::from(([127, 0, 0, 1], port)));
    }
    let invalid = |why: String| {
        format!(
            "--live '{text}': {why}; give HOST:PORT (for example {DEFAULT_ADDR}, or \
             127.0.0.1:0 for any free port) or a port alone (served on loopback)"
        )
    };
    if let Ok(addr) = text.parse::<SocketAddr>() {
        return Ok(addr);
    }
    match text.to_socket_addrs() {
        Ok(mut addrs) => addrs
            .next()
            .ok_or_else(|| invalid("the name resolves to no address".into())),
        Err(e) => Err(invalid(e.to_string())),
    }
}

impl LiveServer {
    /// Binds `addr` and starts serving (no channel until the run's file declares them).
    pub fn start(addr: SocketAddr) -> Result<LiveServer, String> {
        let context = Context::new();
        let subscriptions = Arc::new(Subscriptions::default());
        let handle = WebSocketServer::new()
            .name(format!("dynfts {}", env!("CARGO_PKG_VERSION")))
            .bind(addr.ip().to_string(), addr.port())
            .capabilities([Capability::Time])
            .message_backlog_size(BACKLOG)
            .listener(subscriptions.clone())
            .context(&context)
            .start_blocking()
            .map_err(|e| {
                format!(
                    "--live {addr}: cannot serve the Foxglove WebSocket there ({e}); is another \
                     run serving it? Give another port, or 127.0.0.1:0 for any free one"
                )
            })?;
        let addr = SocketAddr::new(addr.ip(), handle.port());
        let counts = Arc::new(Counts::default());
        Ok(LiveServer {
            addr,
            sink: Some(FoxgloveSink {
                context,
                handle: Some(handle),
                channels: Vec::new(),
                counts: counts.clone(),
                subscriptions,
                pending: (0, 0),
                next_time: 0,
            }),
            counts,
        })
    }

    /// The address served (with the port the system chose for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The sink for the run's MCAP writer (once). The server stops when the writer drops
    /// it, at the end of the file.
    pub fn take_sink(&mut self) -> Option<Box<dyn LiveSink>> {
        self.sink.take().map(|s| Box::new(s) as Box<dyn LiveSink>)
    }

    /// One line for the run's report: what was sent, and what no client heard.
    pub fn report(&self) -> String {
        let sent = self.counts.sent.load(Ordering::Relaxed);
        let unheard = self.counts.unheard.load(Ordering::Relaxed);
        let channels = self.counts.channels.load(Ordering::Relaxed);
        format!(
            "live (ws://{}): {channels} channels; {sent} messages sent to subscribed clients, \
             {unheard} logged with no client subscribed (every one is in the file); a client \
             more than {BACKLOG} messages behind drops its oldest, uncounted by the SDK",
            self.addr
        )
    }
}

/// The logger's side of the server: the file's channels, advertised as declared.
struct FoxgloveSink {
    context: Arc<Context>,
    handle: Option<WebSocketServerHandle>,
    /// The server's channel for each of the file's channel ids.
    channels: Vec<Option<Arc<RawChannel>>>,
    counts: Arc<Counts>,
    subscriptions: Arc<Subscriptions>,
    /// Messages not yet added to `counts` (sent, unheard): the per-message path touches
    /// no shared cache line.
    pending: (u64, u64),
    /// The log time from which the server's clock is next advanced \[ns\].
    next_time: u64,
}

/// Messages between additions of [`FoxgloveSink::pending`] to the shared counts.
const COUNT_EVERY: u64 = 4096;

impl FoxgloveSink {
    fn publish_counts(&mut self) {
        let (sent, unheard) = std::mem::take(&mut self.pending);
        self.counts.sent.fetch_add(sent, Ordering::Relaxed);
        self.counts.unheard.fetch_add(unheard, Ordering::Relaxed);
    }
}

impl LiveSink for FoxgloveSink {
    fn channel(&mut self, id: u16, topic: &str, message_encoding: &str, schema: &LiveSchema) {
        let channel = ChannelBuilder::new(topic)
            .context(&self.context)
            .message_encoding(message_encoding)
            .schema(Schema::new(
                schema.name,
                schema.encoding,
                schema.data.to_vec(),
            ))
            .build_raw();
        let i = id as usize;
        if self.channels.len() <= i {
            self.channels.resize(i + 1, None);
        }
        match channel {
            Ok(c) => {
                self.counts.channels.fetch_add(1, Ordering::Relaxed);
                self.channels[i] = Some(c);
            }
            // The file keeps the channel; only the live view lacks it.
            Err(e) => eprintln!("--live: channel {topic} is not served: {e}"),
        }
    }

    #[inline]
    fn message(&mut self, channel: u16, log_time: u64, data: &[u8]) {
        let Some(Some(c)) = self.channels.get(channel as usize) else {
            return;
        };
        let heard = self.subscriptions.0.load(Ordering::Relaxed) > 0 && c.has_sinks();
        if heard {
            c.log_with_meta(data, PartialMetadata::with_log_time(log_time));
            self.pending.0 += 1;
        } else {
            self.pending.1 += 1;
        }
        if self.pending.0 + self.pending.1 >= COUNT_EVERY {
            self.publish_counts();
        }
        if heard && log_time >= self.next_time {
            if let Some(h) = &self.handle {
                h.broadcast_time(log_time);
            }
            self.next_time = log_time.saturating_add(TIME_STEP_NS);
        }
    }
}

impl Drop for FoxgloveSink {
    fn drop(&mut self) {
        self.publish_counts();
        for c in self.channels.iter().flatten() {
            c.close();
        }
        if let Some(h) = self.handle.take() {
            // Clients are told the server is going; what they have queued is delivered
            // while the process lives.
            h.stop().detach_all();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_address_is_host_and_port_or_a_port_on_loopback() {
        assert_eq!(parse_addr("8765").unwrap(), DEFAULT_ADDR.parse().unwrap());
        assert_eq!(
            parse_addr("0.0.0.0:9000").unwrap(),
            "0.0.0.0:9000".parse().unwrap()
        );
        assert!(parse_addr("localhost:8765").unwrap().ip().is_loopback());
        let e = parse_addr("127.0.0.1:99999").unwrap_err();
        assert!(
            e.contains("'127.0.0.1:99999'") && e.contains("HOST:PORT"),
            "{e}"
        );
    }

    #[test]
    fn a_port_in_use_is_refused_with_the_remedy() {
        let first = LiveServer::start("127.0.0.1:0".parse().unwrap()).unwrap();
        let e = match LiveServer::start(first.addr()) {
            Ok(_) => panic!("a second server bound {}", first.addr()),
            Err(e) => e,
        };
        assert!(
            e.contains(&first.addr().to_string()) && e.contains("another port"),
            "{e}"
        );
    }
}
