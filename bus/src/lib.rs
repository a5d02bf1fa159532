//! # rigsim-bus — how a rigsim process talks to the others
//!
//! - [`BusArgs`]: the command-line options every node shares (`--rig`, `--zenoh-config`,
//!   `--connect`, `--listen`) and the zenoh configuration they make. The default is an embedded
//!   zenoh **peer** on loopback with multicast scouting off: a single PC needs no router and no
//!   configuration. The launcher (or `rigsim demo`) listens on the rig's hub endpoint
//!   [`DEFAULT_HUB`]; every other process connects to it, and gossip scouting lets the peers find
//!   each other's own (random-port) listeners so they form a full mesh.
//! - [`Node`]: a running node: its zenoh session, its liveliness token (`rigsim nodes`), SIGINT/
//!   SIGTERM handling, per-topic counters and the 1 Hz [`rigsim_schemas::NodeHealth`] message.
//! - [`Publisher`], [`Latest`], [`Queue`], [`RawQueue`]: typed publication and subscription.
//!   Everything here is synchronous (zenoh's blocking API), so a real-time loop can run on a plain
//!   thread with no async runtime in its way, and no `put` waits on the bus: RealTime topics are
//!   dropped on congestion, Reliable ones go through a bounded queue to a sending thread
//!   ([`reliable_sender`]).

mod clock;
mod config;
mod counters;
mod logging;
mod node;
mod pubsub;
pub mod reliable_sender;
pub mod room_access;
mod runtime;
pub mod sched;
pub mod signals;
mod tcp_timeout;
pub mod ticker;

pub use clock::mono_now_ns;
pub use config::{
    check_room_endpoint, hub_port_free, is_loopback_endpoint, router_config, BusArgs, HubRole,
    DEFAULT_HUB,
};
pub use counters::{CounterRegistry, TopicCounter};
pub use logging::init_logging;
pub use node::{live_nodes, Node, HEALTH_PERIOD};
pub use pubsub::{Latest, Publisher, Queue, RawQueue, RawSample, Received};
pub use room_access::{EngineersOn, RouterTls};
pub use runtime::{zenoh_receive_on_one_thread, ONE_RECEIVE_THREAD};
pub use signals::SHUTDOWN_GRACE;
pub use tcp_timeout::{bound_unacknowledged_tcp, ROOM_TCP_USER_TIMEOUT};
pub use ticker::{Tick, Ticker};

/// zenoh itself, for the few tools (tap, launcher) that need the raw session.
pub use zenoh;
