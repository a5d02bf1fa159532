//! `rigsim bridge foxglove`: the rig's telemetry live in Foxglove (issue 21 §3), over the
//! Foxglove WebSocket protocol (the `foxglove` crate's server). An engineer opens Foxglove,
//! "Open connection → Foxglove WebSocket → ws://HOST:8765", and plots any field.
//!
//! Subscribes to the telemetry keys ([`TelemetryPump`]), one Foxglove channel per rig topic
//! with its message type's JSON Schema ([`ChannelTable`]), each topic's newest message at most
//! `--rate` times a second. Read-only: the server advertises no capability, so a client's
//! publish, parameters and services are refused by the server, and nothing a client sends is
//! put on the bus (this process publishes only its node's health and liveliness).
//!
//! A slow client costs the others nothing: the server queues at most [`MESSAGE_BACKLOG`]
//! messages per client and drops the oldest beyond that (the `foxglove` crate's per-client
//! data queue); its control queue (advertisements, status) has the same bound, and a client
//! that fills it is disconnected.

use super::telemetry_pump::TelemetryPump;
use anyhow::{anyhow, Context as _, Result};
use foxglove::{RawChannel, Schema};
use rigsim_bridge::foxglove::{
    bind_host, parse_listen, ChannelTable, DEFAULT_LISTEN, MESSAGE_ENCODING, SCHEMA_ENCODING,
};
use rigsim_bridge::Decimator;
use rigsim_bus::{BusArgs, Node};
use std::sync::atomic::Ordering::Relaxed;
use std::sync::Arc;

/// Messages the server holds per client before it drops the oldest: a quarter of a second of
/// the 1 kHz vehicle state at `--rate 1000`, five seconds at the default 50 Hz. A vehicle
/// state is at most about 2.2 kB of JSON (full-precision numbers), so a stalled client costs at
/// most about 0.6 MB here, besides its socket's kernel buffers.
pub const MESSAGE_BACKLOG: usize = 256;

#[derive(clap::Args, Debug)]
// The bus's own `--listen` (zenoh endpoints) is `--bus-listen` here: `--listen` is the server's.
#[command(mut_arg("listen", |a| a.long("bus-listen")))]
pub struct FoxgloveArgs {
    /// Where the WebSocket server listens, IP:PORT: loopback unless told otherwise (give one of
    /// this PC's addresses for the room); port 0 picks a free port (printed).
    #[arg(
        id = "ws_listen",
        long = "listen",
        value_name = "IP:PORT",
        default_value = DEFAULT_LISTEN
    )]
    pub listen: String,
    /// Messages per second per channel at most [Hz]: each topic's newest message, decimated.
    #[arg(long, default_value_t = 50.0)]
    pub rate: f64,
    /// Node name.
    #[arg(long, default_value = "foxglove")]
    pub name: String,
    #[command(flatten)]
    pub bus: BusArgs,
}

pub fn run(args: FoxgloveArgs) -> Result<()> {
    // Refused before anything connects: a bad address or rate is the user's to fix.
    let listen = parse_listen(&args.listen).map_err(|e| anyhow!(e))?;
    let decimator = Decimator::new(args.rate).map_err(|e| anyhow!(e))?;
    let node = Node::start(&args.name, &args.bus)?;
    let topics = node.topics().clone();
    let mut pump = TelemetryPump::subscribe(&node, decimator)?;

    // One worker thread: the server only copies JSON out to a few sockets.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .thread_name("foxglove-ws")
        .enable_all()
        .build()
        .context("starting the WebSocket server's runtime")?;
    let ctx = foxglove::Context::new();
    let server = runtime
        .block_on(
            ctx.websocket_server()
                .name(format!("rigsim {}", topics.rig()))
                .bind(bind_host(&listen), listen.port())
                .message_backlog_size(MESSAGE_BACKLOG)
                .start(),
        )
        .map_err(|e| anyhow!("--listen {listen}: cannot serve Foxglove WebSocket there: {e}"))?;
    eprintln!(
        "foxglove: ws://{}:{} serves rig {}: {} as JSON, at most {} Hz per channel, read-only",
        bind_host(&listen),
        server.port(),
        topics.rig(),
        rigsim_bridge::sources().join(", "),
        args.rate
    );

    let mut table: ChannelTable<Arc<RawChannel>> = ChannelTable::new();
    let (mut sent, mut refused) = (0u64, 0u64);
    pump.run(&node, |key, payload| {
        let Some(suffix) = topics.suffix_of(key) else {
            return Ok(());
        };
        let routed = table.route(suffix, &payload, |spec| {
            ctx.channel_builder(spec.topic.clone())
                .message_encoding(MESSAGE_ENCODING)
                .schema(Schema::new(
                    spec.schema_name,
                    SCHEMA_ENCODING,
                    spec.schema.clone().into_bytes(),
                ))
                .build_raw()
        });
        match routed {
            Ok((channel, json)) => {
                // logged with the bridge's wall-clock time; the rig's own times are in the
                // message's header (sim_time_ns, sent_mono_ns)
                channel.log(&json);
                node.counters().topic(key).sent.fetch_add(1, Relaxed);
                sent += 1;
            }
            Err(e) => {
                refused += 1;
                if refused == 1 || refused.is_multiple_of(1000) {
                    eprintln!("foxglove: {key}: not passed on ({refused} so far): {e}");
                }
            }
        }
        Ok(())
    })?;
    runtime.block_on(server.stop().wait());
    eprintln!(
        "foxglove: {sent} message(s) on {} channel(s); {refused} refused, {} dropped (queue full), {} refused (more than {} topics)",
        table.len(),
        pump.dropped(),
        pump.refused(),
        rigsim_bridge::MAX_TOPICS
    );
    Ok(())
}
