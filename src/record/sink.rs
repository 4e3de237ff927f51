//! Where recorded messages go: an MCAP file ([`super::McapSink`]) or, with the `live` feature, a
//! Foxglove WebSocket server. The recorder encodes every message once and hands the bytes to
//! each sink.

use super::topics::Schema;
use crate::error::Result;

/// A destination for encoded messages. Channels are numbered from 0 in the order they are
/// declared; every channel is declared before the first message.
pub trait Sink {
    /// Declares the next channel.
    fn add_channel(&mut self, topic: &str, schema: &Schema) -> Result<()>;

    /// Writes one message; `log_time_ns` is simulation time from the recording's epoch.
    fn write(&mut self, channel: usize, log_time_ns: u64, data: &[u8]) -> Result<()>;

    /// Simulation time has reached `now_ns` (once per instant, before its messages). A live
    /// sink broadcasts it and keeps pace with the wall clock.
    fn tick(&mut self, _now_ns: u64) -> Result<()> {
        Ok(())
    }

    /// Whether the sink wants the scene (walls, goal, robot) again, e.g. because a viewer has
    /// joined since it was written. A file has it once.
    fn wants_scene(&mut self) -> bool {
        false
    }

    /// An episode is over: a file closes its chunk, so that an interrupted run keeps every
    /// finished episode.
    fn end_episode(&mut self) -> Result<()> {
        Ok(())
    }

    /// Completes the output.
    fn finish(self: Box<Self>) -> Result<()>;

    /// Gives up after an error: removes what cannot be completed.
    fn abandon(self: Box<Self>);
}
