//! Helpers for the multi-process tests: a hub session in the test process, unique rig ids, and
//! child processes that are always killed when a test ends.

#![allow(dead_code)]

use rigsim_bus::{BusArgs, Node};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

pub fn rigsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rigsim"))
}

/// A rig id no other test (or test run) uses: the unique key prefix of one test.
pub fn unique_rig(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "t{}-{tag}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// The test process as the rig's hub: listens on a free loopback port, connects nowhere.
pub fn hub(rig: &str) -> Node {
    Node::start(
        "test-hub",
        &BusArgs {
            rig: rig.into(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            zenoh_config: None,
        },
    )
    .expect("hub session")
}

/// `--rig R --connect <hub's real locators>` for a child process.
pub fn child_bus_args(hub: &Node) -> Vec<String> {
    BusArgs::connecting_to(hub.topics().rig(), &hub.locators()).to_cli_args()
}

/// A child process that is killed when dropped, with its stdout lines readable from a channel.
pub struct Proc {
    pub child: Child,
    pub lines: mpsc::Receiver<String>,
    /// Lines read while waiting for another kind of line, kept for later waits: stdout and
    /// stderr arrive on two reader threads, so a stderr summary can overtake the last stdout
    /// line, and a wait for that stdout line must not throw the summary away.
    skipped: std::cell::RefCell<std::collections::VecDeque<String>>,
}

impl Proc {
    pub fn spawn(mut cmd: Command) -> Proc {
        cmd.stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .stdin(Stdio::null());
        let mut child = cmd.spawn().expect("spawn child");
        let out = child.stdout.take().unwrap();
        let err = child.stderr.take().unwrap();
        let (tx, rx) = mpsc::channel();
        let tx2 = tx.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        // stderr lines arrive on the same channel prefixed with "! ", and are echoed for
        // debugging a failing test.
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                eprintln!("  child: {line}");
                if tx2.send(format!("! {line}")).is_err() {
                    break;
                }
            }
        });
        Proc {
            child,
            lines: rx,
            skipped: Default::default(),
        }
    }

    /// Next stdout line (stderr lines skipped), waiting at most `timeout`.
    pub fn next_stdout(&self, timeout: Duration) -> Option<String> {
        self.wait_line(timeout, |l| !l.starts_with("! "))
    }

    /// Waits for a line satisfying `f`, for at most `timeout`.
    pub fn wait_line(&self, timeout: Duration, f: impl Fn(&str) -> bool) -> Option<String> {
        let mut skipped = self.skipped.borrow_mut();
        if let Some(i) = skipped.iter().position(|l| f(l)) {
            return skipped.remove(i);
        }
        let until = Instant::now() + timeout;
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(l) if f(&l) => return Some(l),
                Ok(l) => skipped.push_back(l),
                Err(_) => return None,
            }
        }
        None
    }

    /// Waits for the process to exit, for at most `timeout`.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<std::process::ExitStatus> {
        let until = Instant::now() + timeout;
        while Instant::now() < until {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    pub fn signal(&self, sig: i32) {
        unsafe { libc::kill(self.child.id() as i32, sig) };
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// True when `python3` can import the independent MCAP reader (`mcap`) and `jsonschema`; when
/// they are missing, installs them with pip first (and says so). Returns false, loudly, only
/// when the machine has no python3 at all; a failed install fails the test.
pub fn python_with_mcap() -> bool {
    let has = || {
        Command::new("python3")
            .args(["-c", "import mcap, jsonschema"])
            .status()
            .is_ok_and(|s| s.success())
    };
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("\n!!!!!!!! SKIPPED: python3 is not installed, the independent MCAP reader check did not run !!!!!!!!\n");
        return false;
    }
    if !has() {
        eprintln!(
            "python3 lacks mcap/jsonschema: running `python3 -m pip install mcap jsonschema`"
        );
        let out = Command::new("python3")
            .args(["-m", "pip", "install", "mcap", "jsonschema"])
            .output()
            .expect("running pip");
        eprintln!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success() && has(),
            "pip could not install mcap and jsonschema"
        );
    }
    true
}

/// Opens `mcap` with Python's `mcap` reader the way a user's tool does (summary from the footer,
/// no recovery): Ok with a one-line description, or Err with what the reader said.
pub fn python_reads_summary(mcap: &std::path::Path) -> Result<String, String> {
    const SCRIPT: &str = r#"
import sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    s = make_reader(f).get_summary()
if s is None:
    print("no summary section")
    sys.exit(1)
n = sum(s.statistics.channel_message_counts.values()) if s.statistics else 0
print(f"summary: {len(s.channels)} channels, {n} messages")
"#;
    let out = Command::new("python3")
        .args(["-c", SCRIPT])
        .arg(mcap)
        .output()
        .expect("running python3");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text.trim().to_string())
    } else {
        Err(text)
    }
}

/// The path in a logger's `wrote PATH (N bytes)` line.
pub fn written_path(line: &str) -> Option<std::path::PathBuf> {
    let rest = line.split("wrote ").nth(1)?;
    Some(rest.split(" (").next()?.trim().into())
}

/// The first tcp locator in a launcher's `hub listening on A, B` line.
pub fn hub_locator(line: &str) -> String {
    line.rsplit("hub listening on ")
        .next()
        .unwrap()
        .split(',')
        .map(str::trim)
        .find(|l| l.starts_with("tcp/"))
        .expect("a tcp locator")
        .to_string()
}

/// `rigsim launch FILE` on `rig`, its hub on a free loopback port, stopping after `seconds`.
pub fn launch_for(file: &std::path::Path, rig: &str, seconds: u32) -> Proc {
    let mut cmd = rigsim();
    cmd.arg("launch").arg(file).args([
        "--rig",
        rig,
        "--listen",
        "tcp/127.0.0.1:0",
        "--seconds",
        &seconds.to_string(),
    ]);
    Proc::spawn(cmd)
}

/// `rigsim router ARGS` started, and the endpoints it says it listens on ("router: listening on
/// A, B, connecting to …").
pub fn start_router<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (Proc, Vec<String>) {
    let mut cmd = rigsim();
    cmd.arg("router").args(args);
    let router = Proc::spawn(cmd);
    let line = router
        .wait_line(Duration::from_secs(20), |l| {
            l.starts_with("router: listening on")
        })
        .expect("the router says where it listens");
    let endpoints = line
        .trim_start_matches("router: listening on ")
        .split(", connecting to")
        .next()
        .unwrap_or_default()
        .split(", ")
        .map(String::from)
        .collect();
    (router, endpoints)
}

/// `rigsim certs ARGS`, which must succeed.
pub fn certs(args: &[&str]) {
    let out = rigsim().arg("certs").args(args).output().unwrap();
    assert!(
        out.status.success(),
        "rigsim certs {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `rigsim router` for `rig` with the room CA directory `ca` on free loopback ports, TCP and
/// TLS, plus `extra` arguments: the router and its (tcp, tls) endpoints.
pub fn start_tls_router(rig: &str, ca: &str, extra: &[&str]) -> (Proc, String, String) {
    let mut args = vec![
        "--rig",
        rig,
        "--listen",
        "tcp/127.0.0.1:0,tls/127.0.0.1:0",
        "--tls",
        ca,
    ];
    args.extend_from_slice(extra);
    let (router, endpoints) = start_router(&args);
    let endpoint = |proto: &str| {
        endpoints
            .iter()
            .find(|e| e.starts_with(proto))
            .unwrap_or_else(|| panic!("a {proto} endpoint in {endpoints:?}"))
            .clone()
    };
    let (tcp, tls) = (endpoint("tcp/"), endpoint("tls/"));
    (router, tcp, tls)
}

/// A room's edge router for a remote engineer: a CA and the edge's certificate made in `dir`,
/// the router on free loopback ports (TCP for the room's nodes, TLS for engineers), and the
/// engineer `name`'s zenoh file (`rigsim certs issue --client-config`, dialling the TLS port).
pub struct TlsEdge {
    pub router: Proc,
    /// The room side's endpoint, `tcp/127.0.0.1:PORT`.
    pub tcp: String,
    /// The engineer's zenoh configuration file.
    pub engineer_config: std::path::PathBuf,
}

pub fn tls_edge(rig: &str, dir: &std::path::Path, name: &str) -> TlsEdge {
    tls_edge_with(rig, dir, name, &[])
}

/// [`tls_edge`] with more arguments for `rigsim router` (e.g. `--outside`).
pub fn tls_edge_with(
    rig: &str,
    dir: &std::path::Path,
    name: &str,
    router_args: &[&str],
) -> TlsEdge {
    let ca = dir.join("ca");
    let ca_s = ca.to_str().unwrap();
    certs(&["ca", "--out", ca_s]);
    certs(&[
        "issue",
        "edge",
        "--ca",
        ca_s,
        "--san",
        "127.0.0.1",
        "--out",
        ca_s,
    ]);
    let (router, tcp, tls) = start_tls_router(rig, ca_s, router_args);
    let out = dir.join(name);
    certs(&[
        "issue",
        name,
        "--ca",
        ca_s,
        "--client-config",
        &tls,
        "--out",
        out.to_str().unwrap(),
    ]);
    TlsEdge {
        router,
        tcp,
        engineer_config: out.join(format!("{name}.json5")),
    }
}

/// Reads `n` JSON lines of `rigsim tap --json --count n` from `tap`, each on `topic`, and
/// checks that it then exits successfully; `what` names the tap in failures.
pub fn tap_sees(tap: &mut Proc, n: usize, topic: &str, what: &str) {
    for i in 0..n {
        let line = tap
            .next_stdout(Duration::from_secs(30))
            .unwrap_or_else(|| panic!("{what} saw {i} of {n} messages"));
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["topic"], topic, "{what}");
    }
    assert!(
        tap.wait_exit(Duration::from_secs(10))
            .expect("tap exits after --count")
            .success(),
        "{what}"
    );
}

/// Publishes one vehicle state every 10 ms (its tick counting up) from the hub until dropped:
/// a stand-in for the physics node for the render node's tests.
pub struct StatePublisher {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl StatePublisher {
    pub fn start(hub: &Node, state: rigsim_schemas::VehicleState) -> StatePublisher {
        let p = hub
            .publisher::<rigsim_schemas::VehicleState>()
            .expect("vehicle state publisher");
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let thread = {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut n = 0;
                while !stop.load(Ordering::Relaxed) {
                    let mut s = state.clone();
                    s.header.tick = n;
                    p.put(&mut s).expect("publishing the vehicle state");
                    n += 1;
                    std::thread::sleep(Duration::from_millis(10));
                }
            })
        };
        StatePublisher {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for StatePublisher {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The car at rest on the start line, facing along the straight (the track's +x).
pub fn car_on_the_start_line() -> rigsim_schemas::VehicleState {
    rigsim_schemas::VehicleState {
        position_m: [0.0, 0.0, 0.3],
        ..Default::default()
    }
}

/// γ-2.2 code of a linear value, as the renderer encodes (the room's screen file's gamma).
pub fn gamma_code(linear: f32) -> u8 {
    (f64::from(linear).powf(1.0 / 2.2) * 255.0).round() as u8
}

/// The sky's codes as every output shows them (hand: 0.30^(1/2.2)·255 = 147.5 → 148,
/// 0.51 → 188, 0.83 → 234); asserted against the renderer's SKY_LINEAR so a change there shows.
pub fn sky_codes() -> [u8; 3] {
    let sky = rigsim_render::scene::SKY_LINEAR.map(gamma_code);
    assert_eq!(sky, [148, 188, 234], "hand-computed codes");
    sky
}
