//! The live view (cargo feature `live`): the recording's topics served over the Foxglove
//! WebSocket protocol with the foxglove crate's server, broadcasting simulation time.
//!
//! A simulation runs far faster than anyone can watch, and the server keeps no messages for
//! viewers that join late. So the sink waits for a viewer to subscribe before the first instant,
//! then keeps simulation time in step with the wall clock (times a speed factor), sends the scene
//! again to viewers that subscribe later, and after the run serves until the last viewer leaves.

use super::sink::Sink;
use super::topics::Schema;
use crate::error::{Error, Result};
use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{Context, PartialMetadata, RawChannel, WebSocketServer, WebSocketServerHandle};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// After the first subscription, how long to wait for the viewer's other subscriptions.
const SUBSCRIBE_GRACE: Duration = Duration::from_secs(1);
/// Messages queued per viewer; at `--live-speed 0` a run outpaces any connection.
const BACKLOG: usize = 1 << 16;
const POLL: Duration = Duration::from_millis(20);

/// What the server tells the sink about its viewers.
#[derive(Default)]
struct Viewers {
    subscribed: Mutex<BTreeSet<u64>>,
    joined: AtomicBool,
}

impl ServerListener for Viewers {
    fn on_subscribe(&self, _client: Client, channel: ChannelView) {
        self.subscribed
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .insert(channel.id().into());
        self.joined.store(true, Ordering::SeqCst);
    }
}

impl Viewers {
    fn subscriptions(&self) -> usize {
        self.subscribed
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .len()
    }
}

/// A Foxglove WebSocket server as a sink.
pub struct LiveSink {
    context: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    channels: Vec<Arc<RawChannel>>,
    viewers: Arc<Viewers>,
    speed: f64,
    /// Wall-clock and simulation time of the first instant, once a viewer is there.
    origin: Option<(Instant, u64)>,
    url: String,
}

impl LiveSink {
    /// Serves on `addr` (`HOST:PORT`; port 0 picks a free one, printed on stderr). `speed` is
    /// simulated seconds per wall-clock second, 0 for as fast as possible.
    pub fn start(addr: &str, speed: f64) -> Result<Self> {
        let bad = |why: String| Error::config("live.address", format!("{addr:?}: {why}"));
        let (host, port) = addr
            .rsplit_once(':')
            .ok_or_else(|| bad("expected HOST:PORT like 127.0.0.1:8765".into()))?;
        let port: u16 = port
            .parse()
            .map_err(|_| bad(format!("{port:?} is not a port number")))?;
        let context = Context::new();
        let viewers = Arc::new(Viewers::default());
        let server = WebSocketServer::new()
            .name("qnav")
            .bind(host, port)
            .capabilities([Capability::Time])
            .message_backlog_size(BACKLOG)
            .listener(viewers.clone())
            .context(&context)
            .start_blocking()
            .map_err(|e| bad(format!("cannot serve there: {e}")))?;
        let url = format!("ws://{host}:{}", server.port());
        crate::error::note!("live: serving {url}");
        Ok(Self {
            context,
            server: Some(server),
            channels: Vec::new(),
            viewers,
            speed,
            origin: None,
            url,
        })
    }

    fn wait_for_viewer(&self) {
        crate::error::note!(
            "live: waiting for a viewer (Foxglove: Open connection > Foxglove WebSocket > {})",
            self.url
        );
        while self.viewers.subscriptions() == 0 {
            std::thread::sleep(POLL);
        }
        let first = Instant::now();
        while self.viewers.subscriptions() < self.channels.len()
            && first.elapsed() < SUBSCRIBE_GRACE
        {
            std::thread::sleep(POLL);
        }
        crate::error::note!(
            "live: a viewer subscribed to {} of {} topics; running",
            self.viewers.subscriptions(),
            self.channels.len()
        );
    }
}

impl Sink for LiveSink {
    fn add_channel(&mut self, topic: &str, schema: &Schema) -> Result<()> {
        let channel = self
            .context
            .channel_builder(topic)
            .schema(foxglove::Schema::new(
                schema.name.clone(),
                schema.encoding.clone(),
                schema.data.clone(),
            ))
            .message_encoding(schema.message_encoding.clone())
            .build_raw()
            .map_err(|e| Error::config("live.address", format!("cannot serve {topic}: {e}")))?;
        self.channels.push(channel);
        Ok(())
    }

    fn write(&mut self, channel: usize, log_time_ns: u64, data: &[u8]) -> Result<()> {
        if let Some(c) = self.channels.get(channel) {
            c.log_with_meta(data, PartialMetadata::with_log_time(log_time_ns));
        }
        Ok(())
    }

    fn tick(&mut self, now_ns: u64) -> Result<()> {
        let (wall0, sim0) = match self.origin {
            Some(o) => o,
            None => {
                self.wait_for_viewer();
                // The scene goes to everyone with the first instant; later joiners get it again.
                self.viewers.joined.store(false, Ordering::SeqCst);
                let o = (Instant::now(), now_ns);
                self.origin = Some(o);
                o
            }
        };
        if self.speed > 0.0 {
            let sim_s = now_ns.saturating_sub(sim0) as f64 * 1e-9;
            let due = wall0 + Duration::from_secs_f64(sim_s / self.speed);
            let wait = due.saturating_duration_since(Instant::now());
            if !wait.is_zero() {
                std::thread::sleep(wait);
            }
        }
        if let Some(s) = &self.server {
            s.broadcast_time(now_ns);
        }
        Ok(())
    }

    fn wants_scene(&mut self) -> bool {
        self.origin.is_some() && self.viewers.joined.swap(false, Ordering::SeqCst)
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        if let Some(server) = self.server.take() {
            if server.client_count() > 0 {
                crate::error::note!(
                    "live: run finished; serving its last state until the viewer disconnects (Ctrl-C to quit)"
                );
            }
            while server.client_count() > 0 {
                std::thread::sleep(POLL);
            }
            server.stop().wait_blocking();
        }
        Ok(())
    }

    fn abandon(mut self: Box<Self>) {
        if let Some(server) = self.server.take() {
            server.stop().detach_all();
        }
    }
}
