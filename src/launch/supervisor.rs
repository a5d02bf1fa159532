//! Runs the nodes of a launch file as child processes: prefixes their output with the node
//! name, restarts a node that dies (with exponential backoff, and says so), and stops them all
//! cleanly (SIGTERM, then SIGKILL after a grace period).

use super::file::{LaunchFile, NodeSpec, Restart};
use anyhow::{Context, Result};
use rigsim_bus::{BusArgs, Node};
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// First restart delay; doubled for every further crash within [`CRASH_WINDOW`].
pub const RESTART_BASE: Duration = Duration::from_millis(250);
/// Longest restart delay.
pub const RESTART_MAX: Duration = Duration::from_secs(10);
/// Crashes closer together than this count as "keeps crashing".
pub const CRASH_WINDOW: Duration = Duration::from_secs(60);
/// From this many crashes within the window on, the launcher reports a crash loop.
pub const CRASH_LOOP_COUNT: usize = 4;
/// How long children get to exit after SIGTERM before SIGKILL.
pub const STOP_GRACE: Duration = Duration::from_secs(5);

/// Prints a launcher line (children's lines carry their node name instead).
pub fn say(msg: impl std::fmt::Display) {
    let out = std::io::stdout();
    let mut out = out.lock();
    let _ = writeln!(out, "[launch] {msg}");
    let _ = out.flush();
}

struct Managed {
    spec: NodeSpec,
    child: Option<Child>,
    started: Instant,
    crashes: Vec<Instant>,
    restart_at: Option<Instant>,
    restarts: u32,
    finished: Option<ExitStatus>,
}

/// Per-node outcome, for the caller's summary.
#[derive(Debug, Clone)]
pub struct NodeOutcome {
    pub name: String,
    pub restarts: u32,
    pub last_exit: Option<String>,
}

/// A running rig: the hub session and the supervised children.
pub struct Rig {
    pub hub: Node,
    pub bus_for_children: BusArgs,
    nodes: Vec<Managed>,
    exe: PathBuf,
    /// The launch file, given to built-in logger nodes to attach to their sessions.
    launch_file: Option<PathBuf>,
}

impl Rig {
    /// Opens the hub and starts every node of `file`. `overrides` (from the command line) win
    /// over the file's `[bus]` section.
    pub fn start(file: &LaunchFile, overrides: &BusArgs) -> Result<Rig> {
        if !file.hosts.is_empty() {
            anyhow::bail!(
                "{}: a room file: give --host NAME (one of {}) to start that PC's share",
                file.source
                    .as_deref()
                    .unwrap_or(std::path::Path::new("launch file"))
                    .display(),
                file.host_names()
            );
        }
        let rig =
            if overrides.rig.is_empty() || overrides.rig == rigsim_schemas::topics::DEFAULT_RIG {
                file.rig.clone()
            } else {
                overrides.rig.clone()
            };
        let zenoh_config = overrides
            .zenoh_config
            .clone()
            .or_else(|| file.bus.zenoh_config.clone());
        let mut connect = if overrides.connect.is_empty() {
            file.bus.connect.clone()
        } else {
            overrides.connect.clone()
        };
        let hub_listen = if !overrides.listen.is_empty() {
            overrides.listen.clone()
        } else if !file.bus.listen.is_empty() {
            file.bus.listen.clone()
        } else {
            vec![rigsim_bus::DEFAULT_HUB.to_string()]
        };
        if connect.is_empty()
            && hub_listen == [rigsim_bus::DEFAULT_HUB]
            && !rigsim_bus::hub_port_free()
        {
            // A rigsim process started by hand (a node, `rigsim tap`) became the PC's hub
            // before us: join it rather than fail to listen.
            say(format!(
                "{} is taken (by a rigsim process started before the launcher?): connecting the rig there",
                rigsim_bus::DEFAULT_HUB
            ));
            connect = vec![rigsim_bus::DEFAULT_HUB.to_string()];
        }
        let (hub_args, child_connect) = if connect.is_empty() {
            // The launcher is the hub: listen, connect nowhere; children connect to us.
            let listen = hub_listen;
            (
                BusArgs {
                    rig: rig.clone(),
                    zenoh_config: zenoh_config.clone(),
                    connect: vec!["none".into()],
                    listen,
                },
                None,
            )
        } else {
            (
                BusArgs {
                    rig: rig.clone(),
                    zenoh_config: zenoh_config.clone(),
                    connect: connect.clone(),
                    listen: overrides.listen.clone(),
                },
                Some(connect),
            )
        };
        let hub = Node::start("launcher", &hub_args)
            .context("starting the launcher's bus session (hub)")?;
        let child_connect = match child_connect {
            Some(c) => c,
            None => {
                let locs = hub.locators();
                say(format!("hub listening on {}", locs.join(", ")));
                locs
            }
        };
        let bus_for_children = BusArgs {
            rig,
            zenoh_config,
            connect: child_connect,
            listen: vec![],
        };
        Rig::with_hub(hub, bus_for_children, file, |_| true)
    }

    /// Starts the share of room host `host` (issue 21 §1): the launcher is a zenoh router
    /// listening on the host's endpoints (and a free loopback port for its own nodes) and
    /// dialling its `connect` list; its nodes connect to it on loopback. Only the rig id of
    /// `overrides` applies: the room file sets the endpoints.
    pub fn start_host(file: &LaunchFile, host: &str, overrides: &BusArgs) -> Result<Rig> {
        let source = file
            .source
            .as_deref()
            .unwrap_or(std::path::Path::new("launch file"))
            .display()
            .to_string();
        let Some(h) = file.hosts.iter().find(|h| h.name == host) else {
            anyhow::bail!(
                "{source}: no [[host]] named {host:?}; expected one of {}",
                if file.hosts.is_empty() {
                    "(none: not a room file)".to_string()
                } else {
                    file.host_names()
                }
            );
        };
        if !overrides.listen.is_empty()
            || !overrides.connect.is_empty()
            || overrides.zenoh_config.is_some()
        {
            anyhow::bail!("{source}: --listen, --connect and --zenoh-config do not apply with --host: the room file sets each host's endpoints");
        }
        let rig =
            if overrides.rig.is_empty() || overrides.rig == rigsim_schemas::topics::DEFAULT_RIG {
                file.rig.clone()
            } else {
                overrides.rig.clone()
            };
        let mut listen = h.listen.clone();
        // the host's own nodes reach its router on loopback: the file's loopback endpoint
        // (a fixed port, for tools run by hand on this PC), or a free port
        if !listen.iter().any(|e| rigsim_bus::is_loopback_endpoint(e)) {
            listen.push("tcp/127.0.0.1:0".into());
        }
        let tls = h.tls.as_deref().map(|d| {
            // engineers only on the edge's outside endpoints; on any other host, none
            let on = if h.outside.is_empty() {
                rigsim_bus::EngineersOn::Nowhere
            } else {
                rigsim_bus::EngineersOn::Outside(h.outside.clone())
            };
            crate::cli::router::router_tls(d, host, &file.host_name_list(), &h.engineers, on)
        });
        let hub = Node::start_router(
            &format!("launcher-{host}"),
            &rig,
            &listen,
            &h.connect,
            tls.as_ref(),
        )
        .with_context(|| format!("starting host {host}'s router"))?;
        let locals: Vec<String> = hub
            .locators()
            .into_iter()
            .filter(|l| l.starts_with("tcp/127.0.0.1:"))
            .collect();
        say(format!(
            "host {host}: router on {} (its nodes on {}), dialling {}",
            h.listen.join(", "),
            locals.join(", "),
            if h.connect.is_empty() {
                "nobody".to_string()
            } else {
                h.connect.join(", ")
            }
        ));
        let bus_for_children = BusArgs {
            rig,
            zenoh_config: None,
            connect: locals,
            listen: vec![],
        };
        Rig::with_hub(hub, bus_for_children, file, |n| {
            n.host.as_deref() == Some(host)
        })
    }

    /// Starts the nodes of `file` that `mine` picks, their bus options `bus_for_children`.
    fn with_hub(
        hub: Node,
        bus_for_children: BusArgs,
        file: &LaunchFile,
        mine: impl Fn(&NodeSpec) -> bool,
    ) -> Result<Rig> {
        let exe = std::env::current_exe().context("finding the rigsim executable")?;
        let mut r = Rig {
            hub,
            bus_for_children,
            nodes: Vec::new(),
            exe,
            launch_file: file.source.clone(),
        };
        for spec in file.nodes.iter().filter(|n| mine(n)) {
            let mut m = Managed {
                spec: spec.clone(),
                child: None,
                started: Instant::now(),
                crashes: vec![],
                restart_at: None,
                restarts: 0,
                finished: None,
            };
            r.spawn(&mut m)?;
            r.nodes.push(m);
        }
        Ok(r)
    }

    fn command_for(&self, spec: &NodeSpec) -> Command {
        let mut cmd = match (&spec.node, &spec.program) {
            (Some(builtin), _) => {
                let mut c = Command::new(&self.exe);
                c.arg("node").arg(builtin);
                c
            }
            // `program = "rigsim"`: this same binary (a room host's tools, e.g. `rigsim tap`)
            (None, Some(p)) if p.as_os_str() == "rigsim" => Command::new(&self.exe),
            (None, Some(p)) => Command::new(p),
            (None, None) => unreachable!("validated by LaunchFile"),
        };
        cmd.args(&spec.args);
        if let Some(launch) = &self.launch_file {
            let logger = spec.node.as_deref() == Some("logger");
            if logger && !spec.args.iter().any(|a| a == "--launch-file") {
                cmd.arg("--launch-file").arg(launch);
            }
        }
        if spec.bus_args {
            cmd.args(self.bus_for_children.to_cli_args());
        }
        cmd.stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        cmd
    }

    fn spawn(&self, m: &mut Managed) -> Result<()> {
        let mut child = self.command_for(&m.spec).spawn().with_context(|| {
            format!(
                "starting node {} ({:?})",
                m.spec.name,
                m.spec
                    .program
                    .as_ref()
                    .or(m.spec.node.as_ref().map(|_| &self.exe))
            )
        })?;
        for stream in [
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ]
        .into_iter()
        .flatten()
        {
            let name = m.spec.name.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines() {
                    let Ok(line) = line else { break };
                    let out = std::io::stdout();
                    let mut out = out.lock();
                    let _ = writeln!(out, "[{name}] {line}");
                    let _ = out.flush();
                }
            });
        }
        say(format!("started {} (pid {})", m.spec.name, child.id()));
        m.child = Some(child);
        m.started = Instant::now();
        m.restart_at = None;
        Ok(())
    }

    /// One supervision pass: reaps exited children and (re)starts due ones. Returns false when
    /// no node is running or scheduled any more.
    pub fn supervise_once(&mut self) -> bool {
        let now = Instant::now();
        let mut due = Vec::new();
        for (i, m) in self.nodes.iter_mut().enumerate() {
            if let Some(child) = &mut m.child {
                if let Ok(Some(status)) = child.try_wait() {
                    m.child = None;
                    let ran = now - m.started;
                    say(format!(
                        "{} exited ({}) after {:.1} s",
                        m.spec.name,
                        describe(status),
                        ran.as_secs_f64()
                    ));
                    let restart = match m.spec.restart {
                        Restart::Never => false,
                        Restart::OnFailure => !status.success(),
                        Restart::Always => true,
                    };
                    if !restart {
                        m.finished = Some(status);
                        continue;
                    }
                    m.crashes.retain(|t| now - *t < CRASH_WINDOW);
                    m.crashes.push(now);
                    let n = m.crashes.len() as u32;
                    let delay = RESTART_BASE
                        .saturating_mul(1 << (n - 1).min(6))
                        .min(RESTART_MAX);
                    if m.crashes.len() >= CRASH_LOOP_COUNT {
                        say(format!(
                            "{} keeps crashing ({} times in the last {} s): backing off, next restart in {:.1} s",
                            m.spec.name, n, CRASH_WINDOW.as_secs(), delay.as_secs_f64()
                        ));
                    } else {
                        say(format!(
                            "restarting {} in {:.2} s",
                            m.spec.name,
                            delay.as_secs_f64()
                        ));
                    }
                    m.restart_at = Some(now + delay);
                }
            }
            if m.restart_at.is_some_and(|t| t <= now) {
                due.push(i);
            }
        }
        for i in due {
            let mut m = std::mem::replace(&mut self.nodes[i], placeholder());
            m.restarts += 1;
            if let Err(e) = self.spawn(&mut m) {
                say(format!("could not restart {}: {e:#}", m.spec.name));
                m.restart_at = Some(Instant::now() + RESTART_MAX);
            }
            self.nodes[i] = m;
        }
        self.nodes
            .iter()
            .any(|m| m.child.is_some() || m.restart_at.is_some())
    }

    /// Supervises until `stop` turns true, a node-free state is reached, or `deadline` passes.
    pub fn supervise(&mut self, stop: &AtomicBool, deadline: Option<Instant>) {
        while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
            // a router-only host (the room's edge) has no nodes and runs until stopped
            if !self.supervise_once() && !self.nodes.is_empty() {
                say("no node left running");
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Stops every child: SIGTERM, then SIGKILL after [`STOP_GRACE`].
    pub fn stop(&mut self) -> Vec<NodeOutcome> {
        for m in &mut self.nodes {
            m.restart_at = None;
            if let Some(c) = &m.child {
                // SAFETY: plain kill(2) on our own child's pid.
                unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
            }
        }
        let until = Instant::now() + STOP_GRACE;
        loop {
            let mut alive = 0;
            for m in &mut self.nodes {
                if let Some(c) = &mut m.child {
                    match c.try_wait() {
                        Ok(Some(st)) => {
                            m.finished = Some(st);
                            m.child = None;
                        }
                        _ => alive += 1,
                    }
                }
            }
            if alive == 0 {
                break;
            }
            if Instant::now() > until {
                for m in &mut self.nodes {
                    if let Some(c) = &mut m.child {
                        say(format!(
                            "{} did not stop within {} s: killing it",
                            m.spec.name,
                            STOP_GRACE.as_secs()
                        ));
                        let _ = c.kill();
                        m.finished = c.wait().ok();
                        m.child = None;
                    }
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        say("all nodes stopped");
        self.nodes
            .iter()
            .map(|m| NodeOutcome {
                name: m.spec.name.clone(),
                restarts: m.restarts,
                last_exit: m.finished.map(describe),
            })
            .collect()
    }

    /// pid of a running node (tests kill it).
    pub fn pid_of(&self, name: &str) -> Option<u32> {
        self.nodes
            .iter()
            .find(|m| m.spec.name == name)
            .and_then(|m| m.child.as_ref())
            .map(|c| c.id())
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        if self.nodes.iter().any(|m| m.child.is_some()) {
            self.stop();
        }
    }
}

fn placeholder() -> Managed {
    Managed {
        spec: NodeSpec {
            name: String::new(),
            node: None,
            program: None,
            args: vec![],
            restart: Restart::Never,
            bus_args: false,
            host: None,
        },
        child: None,
        started: Instant::now(),
        crashes: vec![],
        restart_at: None,
        restarts: 0,
        finished: None,
    }
}

fn describe(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("killed by signal {s}"),
        _ => "unknown status".into(),
    }
}

/// `rigsim launch FILE`: runs until Ctrl-C (or `seconds`).
pub fn launch(
    file_path: &std::path::Path,
    overrides: &BusArgs,
    host: Option<&str>,
    check_only: bool,
    seconds: Option<f64>,
) -> Result<()> {
    let file = LaunchFile::load(file_path)?;
    if check_only && !file.hosts.is_empty() {
        for h in &file.hosts {
            let nodes: Vec<&str> = file
                .nodes
                .iter()
                .filter(|n| n.host.as_deref() == Some(h.name.as_str()))
                .map(|n| n.name.as_str())
                .collect();
            say(format!(
                "{}: host {} listens on {}, dials {}, engineers {}: {}",
                file_path.display(),
                h.name,
                h.listen.join(", "),
                if h.connect.is_empty() {
                    "-".to_string()
                } else {
                    h.connect.join(", ")
                },
                if h.outside.is_empty() {
                    "none".to_string()
                } else {
                    format!("on {}", h.outside.join(", "))
                },
                if nodes.is_empty() {
                    "router only".to_string()
                } else {
                    nodes.join(", ")
                }
            ));
        }
        return Ok(());
    }
    if check_only {
        say(format!(
            "{}: OK, {} node(s): {}",
            file_path.display(),
            file.nodes.len(),
            file.nodes
                .iter()
                .map(|n| n.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        return Ok(());
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())?;
    }
    let mut rig = match host {
        Some(h) => Rig::start_host(&file, h, overrides)?,
        None => Rig::start(&file, overrides)?,
    };
    let deadline = seconds.map(|s| Instant::now() + Duration::from_secs_f64(s));
    rig.supervise(&stop, deadline);
    for o in rig.stop() {
        say(format!(
            "{}: {} restart(s), last exit: {}",
            o.name,
            o.restarts,
            o.last_exit.as_deref().unwrap_or("-")
        ));
    }
    Ok(())
}
