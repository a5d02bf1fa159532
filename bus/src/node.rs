//! A running node: session, presence, shutdown signals, counters and health.

use crate::clock::mono_now_ns;
use crate::config::{BusArgs, HubRole, DEFAULT_HUB};
use crate::counters::CounterRegistry;
use crate::pubsub::{Latest, Publisher, Queue, RawQueue};
use anyhow::{anyhow, Context, Result};
use rigsim_schemas::topics::validate_name;
use rigsim_schemas::{LoopStats, Message, NodeHealth, Topics};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// How often a node publishes its [`NodeHealth`].
pub const HEALTH_PERIOD: Duration = Duration::from_secs(1);

struct Shared {
    loop_stats: Mutex<Option<LoopStats>>,
    warnings: Mutex<Vec<String>>,
    stop_health: AtomicBool,
}

/// A rigsim node's connection to the bus. Dropping it undeclares everything and closes the
/// session.
pub struct Node {
    name: String,
    session: zenoh::Session,
    topics: Topics,
    counters: CounterRegistry,
    shutdown: Arc<AtomicBool>,
    shared: Arc<Shared>,
    health_thread: Option<std::thread::JoinHandle<()>>,
    _token: zenoh::liveliness::LivelinessToken,
}

impl Node {
    /// Opens the zenoh session, declares the node's liveliness token, installs SIGINT/SIGTERM
    /// handling (first signal: [`Node::running`] turns false; a second within
    /// [`crate::SHUTDOWN_GRACE`] lets the clean-up finish; a third, or one after the grace
    /// period, exits at once: see [`crate::signals`]) and starts
    /// publishing [`NodeHealth`] at 1 Hz on `rigsim/<rig>/health/<name>`.
    pub fn start(name: &str, args: &BusArgs) -> Result<Node> {
        validate_name("node name", name)?;
        let topics = Topics::new(&args.rig).map_err(|e| anyhow!("--rig: {e}"))?;
        let session = open_session(name, args)?;
        Node::with_session(name, topics, session)
    }

    /// As [`Node::start`], as a zenoh router (a room host's launcher, `rigsim router`: see
    /// [`crate::config::router_config`]) listening on `listen` and connecting to `connect`.
    pub fn start_router(
        name: &str,
        rig: &str,
        listen: &[String],
        connect: &[String],
        tls: Option<&crate::room_access::RouterTls>,
    ) -> Result<Node> {
        validate_name("node name", name)?;
        let topics = Topics::new(rig).map_err(|e| anyhow!("--rig: {e}"))?;
        let config = crate::config::router_config(listen, connect, tls)?;
        // the links to other PCs: a dead one's close must not wait on its full send buffer
        // (tcp_timeout.rs)
        crate::tcp_timeout::bound_unacknowledged_tcp(crate::tcp_timeout::ROOM_TCP_USER_TIMEOUT)
            .map_err(|e| anyhow!("starting the TCP user-timeout thread: {e}"))?;
        let session = zenoh::open(config).wait().map_err(|e| {
            anyhow!(
                "opening the zenoh router {name} on {}: {e} (is the endpoint already in use, or \
                 not an address of this PC?)",
                listen.join(", ")
            )
        })?;
        Node::with_session(name, topics, session)
    }

    fn with_session(name: &str, topics: Topics, session: zenoh::Session) -> Result<Node> {
        let token = session
            .liveliness()
            .declare_token(topics.alive(name))
            .wait()
            .map_err(|e| anyhow!("declaring liveliness of {name}: {e}"))?;

        let shutdown = Arc::new(AtomicBool::new(false));
        crate::signals::install(shutdown.clone())?;

        let shared = Arc::new(Shared {
            loop_stats: Mutex::new(None),
            warnings: Mutex::new(Vec::new()),
            stop_health: AtomicBool::new(false),
        });
        let counters = CounterRegistry::default();
        let health_pub: Publisher<NodeHealth> = Publisher::declare(
            &session,
            topics.health(name),
            counters.topic(&topics.health(name)),
        )?;
        let health_thread = {
            let shared = shared.clone();
            let counters = counters.clone();
            let name = name.to_string();
            let started = Instant::now();
            std::thread::Builder::new()
                .name(format!("{name}-health"))
                .spawn(move || health_loop(&name, started, &health_pub, &shared, &counters))
                .context("starting the health thread")?
        };
        let locators = session_locators(&session);
        tracing::info!(
            "node {name} on rig {} listening on {}",
            topics.rig(),
            locators.join(", ")
        );
        Ok(Node {
            name: name.to_string(),
            session,
            topics,
            counters,
            shutdown,
            shared,
            health_thread: Some(health_thread),
            _token: token,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn topics(&self) -> &Topics {
        &self.topics
    }

    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    pub fn counters(&self) -> &CounterRegistry {
        &self.counters
    }

    /// Endpoints this node listens on, as other processes can connect to them.
    pub fn locators(&self) -> Vec<String> {
        session_locators(&self.session)
    }

    /// Publisher on `T`'s topic, with `T`'s delivery class.
    pub fn publisher<T: Message>(&self) -> Result<Publisher<T>> {
        self.publisher_on(self.topics.of::<T>())
    }

    /// Publisher of `T` on another key (per-node topics, tests with unique prefixes).
    pub fn publisher_on<T: Message>(&self, key: String) -> Result<Publisher<T>> {
        let c = self.counters.topic(&key);
        Publisher::declare(&self.session, key, c)
    }

    /// Keeps the newest `T` from its topic.
    pub fn latest<T: Message>(&self) -> Result<Latest<T>> {
        self.latest_on(self.topics.of::<T>())
    }

    pub fn latest_on<T: Message>(&self, key: String) -> Result<Latest<T>> {
        let c = self.counters.topic(&key);
        Latest::declare(&self.session, key, c)
    }

    /// Bounded FIFO of `T` from its topic.
    pub fn queue<T: Message>(&self, capacity: usize) -> Result<Queue<T>> {
        self.queue_on(self.topics.of::<T>(), capacity)
    }

    pub fn queue_on<T: Message>(&self, key: String, capacity: usize) -> Result<Queue<T>> {
        let c = self.counters.topic(&key);
        Queue::declare(&self.session, key, capacity, c)
    }

    /// Every payload on `key_expr` (may contain `*` and `**`), undecoded.
    pub fn raw_queue(&self, key_expr: &str, capacity: usize) -> Result<RawQueue> {
        RawQueue::declare(
            &self.session,
            key_expr.to_string(),
            capacity,
            self.counters.clone(),
        )
    }

    /// False once SIGINT or SIGTERM arrived (or [`Node::request_shutdown`] was called).
    pub fn running(&self) -> bool {
        !self.shutdown.load(Ordering::Relaxed)
    }

    pub fn shutdown_flag(&self) -> Arc<AtomicBool> {
        self.shutdown.clone()
    }

    pub fn request_shutdown(&self) {
        self.shutdown.store(true, Ordering::Relaxed);
    }

    /// Loop timing for the next health message.
    pub fn set_loop_stats(&self, stats: LoopStats) {
        *self.shared.loop_stats.lock().expect("poisoned") = Some(stats);
    }

    /// Current warnings for the next health message (replaces the previous list).
    pub fn set_warnings(&self, warnings: Vec<String>) {
        *self.shared.warnings.lock().expect("poisoned") = warnings;
    }

    /// Names of the live nodes of this rig (from liveliness tokens).
    pub fn live_nodes(&self) -> Result<Vec<String>> {
        live_nodes(&self.session, &self.topics)
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        self.shared.stop_health.store(true, Ordering::Relaxed);
        if let Some(t) = self.health_thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// Opens the zenoh session of node `name`, taking the PC's hub port when no bus option says
/// otherwise and it is free, and says in plain words how the process joined the bus.
fn open_session(name: &str, args: &BusArgs) -> Result<zenoh::Session> {
    let open = |take_hub: bool| -> Result<(zenoh::Session, HubRole)> {
        let (config, role) = args.zenoh_config_and_role(take_hub)?;
        let session = zenoh::open(config).wait().map_err(|e| {
            anyhow!("opening the zenoh session for node {name}: {e} (is the endpoint already in use, or unreachable?)")
        })?;
        Ok((session, role))
    };
    let take_hub = args.is_default() && crate::config::hub_port_free();
    let (session, role) = match open(take_hub) {
        // Another rigsim process took the hub's port between the probe and our listen: join it.
        Err(_) if take_hub => open(false)?,
        other => other?,
    };
    match &role {
        HubRole::TakesHub => tracing::info!(
            "{name}: no rigsim hub was running on this PC, so this process is the hub on {DEFAULT_HUB}: rigsim processes started after it (nodes, `rigsim tap`, `rigsim nodes`) find it there"
        ),
        HubRole::Connects(endpoints) => {
            if !reaches_a_peer(&session, NO_HUB_WAIT) {
                tracing::warn!(
                    "{name}: no rigsim hub answers at {}: nothing else of the rig can be seen yet (still trying in the background). Start the rig with `rigsim launch FILE` or `rigsim demo`, or give --connect the hub's address{}",
                    endpoints.join(", "),
                    if endpoints.iter().any(|e| e == DEFAULT_HUB) {
                        format!(" (something that is not a rigsim process may hold {DEFAULT_HUB})")
                    } else {
                        String::new()
                    }
                );
            }
        }
        HubRole::Alone => {}
    }
    Ok(session)
}

/// How long a process that connects to a hub waits for it before saying that none answers.
const NO_HUB_WAIT: Duration = Duration::from_millis(1500);

/// Whether the session is connected to at least one other zenoh peer or router within `wait`.
fn reaches_a_peer(session: &zenoh::Session, wait: Duration) -> bool {
    let until = Instant::now() + wait;
    loop {
        let info = session.info();
        if info.peers_zid().wait().next().is_some() || info.routers_zid().wait().next().is_some() {
            return true;
        }
        if Instant::now() >= until {
            return false;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Names of the live nodes of a rig.
pub fn live_nodes(session: &zenoh::Session, topics: &Topics) -> Result<Vec<String>> {
    let replies = session
        .liveliness()
        .get(topics.alive("*"))
        .timeout(Duration::from_millis(1000))
        .wait()
        .map_err(|e| anyhow!("querying liveliness: {e}"))?;
    let prefix = format!("{}/", topics.alive("").trim_end_matches('/'));
    let mut names = Vec::new();
    while let Ok(reply) = replies.recv() {
        if let Ok(sample) = reply.result() {
            let key = sample.key_expr().as_str();
            names.push(key.strip_prefix(&prefix).unwrap_or(key).to_string());
        }
    }
    names.sort();
    names.dedup();
    Ok(names)
}

fn session_locators(session: &zenoh::Session) -> Vec<String> {
    session
        .info()
        .locators()
        .wait()
        .iter()
        .map(|l| l.to_string())
        .collect()
}

fn health_loop(
    name: &str,
    started: Instant,
    publisher: &Publisher<NodeHealth>,
    shared: &Shared,
    counters: &CounterRegistry,
) {
    let pid = std::process::id();
    let mut next = Instant::now();
    while !shared.stop_health.load(Ordering::Relaxed) {
        if Instant::now() >= next {
            let mut msg = NodeHealth {
                node: name.to_string(),
                pid,
                uptime_s: started.elapsed().as_secs_f64(),
                loop_stats: shared.loop_stats.lock().expect("poisoned").clone(),
                topics: counters.snapshot(),
                warnings: shared.warnings.lock().expect("poisoned").clone(),
                ..Default::default()
            };
            msg.header.sent_mono_ns = mono_now_ns();
            if let Err(e) = publisher.put(&mut msg) {
                tracing::warn!("{name}: health not published: {e}");
            }
            next += HEALTH_PERIOD;
            // After a long stall, don't publish a burst of health messages.
            if next < Instant::now() {
                next = Instant::now() + HEALTH_PERIOD;
            }
        }
        // Sleeps until the next health message; `Node::drop` wakes it to stop. (It used to poll
        // the stop flag every 50 ms: 20 wake-ups a second in every process, each ~40 µs of CPU
        // on this VM.)
        std::thread::park_timeout(next.saturating_duration_since(Instant::now()));
    }
}
