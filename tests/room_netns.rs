//! Issue 21 §1: the room of `launch/room.toml`, run from that file, on one machine: a network
//! namespace per PC (cockpit, render, engineering, edge) on one bridge (10.77.0.0/24, the
//! file's addresses) and one for a remote engineer, who reaches only the edge (10.78.0.0/24;
//! namespaces do not forward, so the edge's router is the only way in), over TLS with a
//! certificate `rigsim certs` made. Each host runs `rigsim launch launch/room.toml --host NAME`
//! in its namespace; the one change to the file is the render host's view, a tap of the
//! vehicle state in place of the fullscreen render node (no display in a namespace).
//!
//! Needs root and `ip` (iproute2): the test says so and does nothing where it cannot make
//! namespaces. Only the namespaces' own addresses and loopback are used.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const HOSTS: [(&str, &str); 4] = [
    ("cockpit", "10.77.0.1"),
    ("render", "10.77.0.2"),
    ("engineering", "10.77.0.3"),
    ("edge", "10.77.0.9"),
];
/// A machine on the room network that is not one of the rig's hosts (its namespace is made,
/// nothing of the room runs in it).
const INTRUDER: (&str, &str) = ("intruder", "10.77.0.66");
/// The remote engineer's zenoh client file (`rigsim certs issue --client-config`), in the room's
/// directory: TLS to the edge's outside address.
const ENGINEER: &str = "alice/alice.json5";

fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// The namespaces and links, removed (with every process in them) on drop.
struct Room {
    prefix: String,
    launchers: Vec<(String, Child)>,
    dir: tempfile::TempDir,
}

impl Room {
    fn ns(&self, host: &str) -> String {
        format!("{}-{host}", self.prefix)
    }

    /// The bridge and the namespaces; `Err` says why they cannot be made here.
    fn build(tag: char) -> Result<Room, String> {
        // interface names are at most 15 bytes: a short prefix unique to this test process
        // and test
        let prefix = format!("rs{}{tag}", std::process::id() % 100_000);
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let room = Room {
            prefix: prefix.clone(),
            launchers: Vec::new(),
            dir,
        };
        let sw = room.ns("sw");
        ip(&["netns", "add", &sw])?;
        ip(&["-n", &sw, "link", "add", "br0", "type", "bridge"])?;
        ip(&["-n", &sw, "link", "set", "br0", "up"])?;
        for (i, (host, addr)) in HOSTS.iter().chain([&INTRUDER]).enumerate() {
            let ns = room.ns(host);
            let (h, s) = (format!("{prefix}h{i}"), format!("{prefix}s{i}"));
            ip(&["netns", "add", &ns])?;
            ip(&["-n", &ns, "link", "set", "lo", "up"])?;
            ip(&["link", "add", &h, "type", "veth", "peer", "name", &s])?;
            ip(&["link", "set", &h, "netns", &ns])?;
            ip(&["link", "set", &s, "netns", &sw])?;
            ip(&["-n", &ns, "link", "set", &h, "name", "eth0"])?;
            ip(&[
                "-n",
                &ns,
                "addr",
                "add",
                &format!("{addr}/24"),
                "dev",
                "eth0",
            ])?;
            ip(&["-n", &ns, "link", "set", "eth0", "up"])?;
            ip(&["-n", &sw, "link", "set", &s, "master", "br0"])?;
            ip(&["-n", &sw, "link", "set", &s, "up"])?;
        }
        let (edge, remote) = (room.ns("edge"), room.ns("remote"));
        let (a, b) = (format!("{prefix}r0"), format!("{prefix}r1"));
        ip(&["netns", "add", &remote])?;
        ip(&["-n", &remote, "link", "set", "lo", "up"])?;
        ip(&["link", "add", &a, "type", "veth", "peer", "name", &b])?;
        ip(&["link", "set", &a, "netns", &edge])?;
        ip(&["link", "set", &b, "netns", &remote])?;
        ip(&["-n", &edge, "link", "set", &a, "name", "eth1"])?;
        ip(&["-n", &remote, "link", "set", &b, "name", "eth0"])?;
        ip(&["-n", &edge, "addr", "add", "10.78.0.1/24", "dev", "eth1"])?;
        ip(&["-n", &remote, "addr", "add", "10.78.0.2/24", "dev", "eth0"])?;
        ip(&["-n", &edge, "link", "set", "eth1", "up"])?;
        ip(&["-n", &remote, "link", "set", "eth0", "up"])?;
        // the launch file's relative paths, with the logger's logs/ in the test's own directory
        let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
        for d in ["vehicles", "tracks", "nodes"] {
            std::os::unix::fs::symlink(repo.join(d), room.dir.path().join(d))
                .map_err(|e| e.to_string())?;
        }
        // The namespaces have no display: the render host's view (the render node, fullscreen)
        // becomes a tap of the vehicle state, whose rates the test reads; the rest of the
        // file is the room's own.
        let file =
            std::fs::read_to_string(repo.join("launch/room.toml")).map_err(|e| e.to_string())?;
        let view = "name = \"view\"\nhost = \"render\"\nnode = \"render\"\nargs = [\"--out\", \"logs/render\"]\n";
        assert!(
            file.contains(view),
            "launch/room.toml's view node changed: update this test"
        );
        let tap = "name = \"view\"\nhost = \"render\"\nprogram = \"rigsim\"\nargs = [\"tap\", \"vehicle/state\", \"--rates\"]\n";
        std::fs::create_dir(room.dir.path().join("launch")).map_err(|e| e.to_string())?;
        std::fs::write(
            room.dir.path().join("launch/room.toml"),
            file.replace(view, tap),
        )
        .map_err(|e| e.to_string())?;
        // the room's certificates, as the launch file's comment says to make them (one
        // directory for all: every namespace sees the same files), and two for the intruder:
        // bob, an engineer of the room's CA, and a "cockpit" of another CA
        let issue = |name: &'static str, ca: &'static str, extra: &[&'static str]| {
            let mut a = vec!["certs", "issue", name, "--ca", ca];
            a.extend_from_slice(extra);
            a
        };
        for args in [
            vec!["certs", "ca", "--out", "certs"],
            issue(
                "cockpit",
                "certs",
                &["--san", "10.77.0.1", "--out", "certs"],
            ),
            issue("render", "certs", &["--san", "10.77.0.2", "--out", "certs"]),
            issue(
                "engineering",
                "certs",
                &["--san", "10.77.0.3", "--out", "certs"],
            ),
            issue(
                "edge",
                "certs",
                &["--san", "10.77.0.9", "--san", "10.78.0.1", "--out", "certs"],
            ),
            issue(
                "alice",
                "certs",
                &["--client-config", "tls/10.78.0.1:7447", "--out", "alice"],
            ),
            issue(
                "bob",
                "certs",
                &["--client-config", "tls/10.77.0.1:7447", "--out", "bob"],
            ),
            // the cockpit's name on a second certificate of the room's CA, dialling the edge
            // from outside (a host's key gone astray)
            issue(
                "cockpit",
                "certs",
                &["--client-config", "tls/10.78.0.1:7447", "--out", "stolen"],
            ),
            vec!["certs", "ca", "--out", "other-ca"],
            issue(
                "cockpit",
                "other-ca",
                &["--client-config", "tls/10.77.0.1:7447", "--out", "mallory"],
            ),
        ] {
            let out = Command::new(env!("CARGO_BIN_EXE_rigsim"))
                .args(&args)
                .current_dir(room.dir.path())
                .output()
                .map_err(|e| e.to_string())?;
            if !out.status.success() {
                return Err(format!(
                    "rigsim {args:?}: {}",
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
        }
        Ok(room)
    }

    /// `rigsim ARGS` in namespace `ns`, from the room's directory.
    fn command(&self, ns: &str, args: &[&str]) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns, env!("CARGO_BIN_EXE_rigsim")])
            .args(args)
            .current_dir(self.dir.path())
            .env("NO_COLOR", "1")
            .stdin(Stdio::null());
        c
    }

    fn start(&mut self, host: &str) {
        let log = std::fs::File::create(self.log(host)).unwrap();
        let child = self
            .command(
                &self.ns(host),
                &["launch", "launch/room.toml", "--host", host],
            )
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap();
        self.launchers.push((host.to_string(), child));
    }

    fn log(&self, host: &str) -> PathBuf {
        self.dir.path().join(format!("{host}.log"))
    }

    /// `rigsim nodes` of the remote engineer, through the edge over TLS: the live node names.
    fn nodes_from_remote(&self) -> Vec<String> {
        let out = self
            .command(
                &self.ns("remote"),
                &["nodes", "--rig", "room", "--zenoh-config", ENGINEER],
            )
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .filter_map(|l| l.split_whitespace().next().map(String::from))
            .collect()
    }

    /// The logger's received count of `topic`, from its health message, tapped by the remote
    /// engineer through the edge.
    fn logger_received(&self, topic: &str) -> Option<u64> {
        let out = self
            .command(
                &self.ns("remote"),
                &[
                    "tap",
                    "health/logger",
                    "--rig",
                    "room",
                    "--zenoh-config",
                    ENGINEER,
                    "--json",
                    "--count",
                    "1",
                    "--seconds",
                    "5",
                ],
            )
            .output()
            .ok()?;
        let line = String::from_utf8_lossy(&out.stdout)
            .lines()
            .next()?
            .to_string();
        let v: serde_json::Value = serde_json::from_str(&line).ok()?;
        v["msg"]["topics"]
            .as_array()?
            .iter()
            .find(|t| t["topic"] == format!("rigsim/room/{topic}"))?["received"]
            .as_u64()
    }

    /// How many vehicle states the logger receives over `seconds`, between two reads of its
    /// health (each sent once a second, so the span is `seconds` ± 1 s).
    fn logger_receives_over(&self, seconds: u64) -> u64 {
        let before = self
            .logger_received("vehicle/state")
            .expect("logger health");
        std::thread::sleep(Duration::from_secs(seconds));
        let after = self
            .logger_received("vehicle/state")
            .expect("logger health");
        after.saturating_sub(before)
    }

    /// Stops host `host`'s launcher (SIGTERM: it stops its nodes) and waits for it.
    fn stop(&mut self, host: &str) {
        if let Some(i) = self.launchers.iter().position(|(h, _)| h == host) {
            let (_, mut c) = self.launchers.remove(i);
            // `ip netns exec` execs rigsim: the child is the launcher itself
            unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
            let until = Instant::now() + Duration::from_secs(15);
            while Instant::now() < until {
                if let Ok(Some(_)) = c.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for Room {
    fn drop(&mut self) {
        // a failed test keeps its hosts' logs for the diagnosis (the temporary directory goes)
        if std::thread::panicking() || std::env::var_os("RIGSIM_KEEP_ROOM_LOGS").is_some() {
            let keep = std::env::temp_dir().join(format!("room-netns-failed-{}", self.prefix));
            if std::fs::create_dir_all(&keep).is_ok() {
                for (h, c) in &self.launchers {
                    let _ = std::fs::copy(self.log(h), keep.join(format!("{h}.log")));
                    // where each of the launcher's threads is, while it still runs: a router
                    // that stood still shows what it waits on (needs gdb; skipped without it)
                    if !std::thread::panicking() {
                        continue;
                    }
                    if let Ok(out) = Command::new("timeout")
                        .args(["30", "gdb", "-p", &c.id().to_string(), "-batch", "-ex"])
                        .arg("thread apply all bt 30")
                        .output()
                    {
                        let _ = std::fs::write(keep.join(format!("{h}.stacks.txt")), out.stdout);
                    }
                }
                eprintln!("the hosts' logs are kept in {}", keep.display());
            }
        }
        let hosts: Vec<String> = self.launchers.iter().map(|(h, _)| h.clone()).collect();
        for h in hosts {
            self.stop(&h);
        }
        for ns in [
            "remote",
            "sw",
            "cockpit",
            "render",
            "engineering",
            "edge",
            INTRUDER.0,
        ] {
            let ns = self.ns(ns);
            // anything still running in it, then the namespace (its links go with it)
            if let Ok(out) = Command::new("ip").args(["netns", "pids", &ns]).output() {
                for pid in String::from_utf8_lossy(&out.stdout).split_whitespace() {
                    if let Ok(p) = pid.parse::<i32>() {
                        unsafe { libc::kill(p, libc::SIGKILL) };
                    }
                }
            }
            let _ = ip(&["netns", "del", &ns]);
        }
    }
}

fn wait_for(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let until = Instant::now() + timeout;
    while Instant::now() < until {
        if ok() {
            return;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    panic!("timed out after {timeout:?} waiting for {what}");
}

const RIG_NODES: [&str; 6] = ["physics", "driver", "inputs", "ffb", "logger", "mirror"];

/// The one-way delay of vehicle states from the physics node's publisher to a `rigsim tap
/// --rates --delay` in namespace `ns` connected to `endpoint` (CLOCK_MONOTONIC is one clock for
/// every namespace of a machine): the median over 5 one-second windows of each window's p50
/// and p99 [µs].
fn state_delay_us(room: &Room, ns: &str, endpoint: &str) -> (f64, f64) {
    let out = room
        .command(
            ns,
            &[
                "tap",
                "vehicle/state",
                "--rig",
                "room",
                "--connect",
                endpoint,
                "--rates",
                "--delay",
                "--seconds",
                "6.5",
            ],
        )
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let windows: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| l.starts_with("rigsim/room/vehicle/state"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            Some((f.get(4)?.parse().ok()?, f.get(5)?.parse().ok()?))
        })
        .skip(1) // the first window covers the tap's start
        .collect();
    assert!(windows.len() >= 3, "tap in {ns}: {text}");
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (
        median(windows.iter().map(|w| w.0).collect()),
        median(windows.iter().map(|w| w.1).collect()),
    )
}

/// The room built and every host started, or `None` (said why) where namespaces cannot be made.
fn started_room(tag: char) -> Option<Room> {
    if unsafe { libc::geteuid() } != 0 {
        eprintln!("SKIPPED: network namespaces need root (the test runs as root here and in CI)");
        return None;
    }
    let mut room = match Room::build(tag) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("SKIPPED: cannot make network namespaces here: {e}");
            return None;
        }
    };
    for (host, _) in HOSTS {
        room.start(host);
    }
    Some(room)
}

#[test]
fn the_room_runs_across_namespaces_and_survives_a_lost_host() {
    let Some(mut room) = started_room('a') else {
        return;
    };

    // 1. the remote engineer, through the edge only, sees every node of every host
    wait_for(
        "every node seen from the remote namespace",
        Duration::from_secs(60),
        || {
            let n = room.nodes_from_remote();
            RIG_NODES.iter().all(|x| n.iter().any(|m| m == x))
                && HOSTS
                    .iter()
                    .all(|(h, _)| n.iter().any(|m| *m == format!("launcher-{h}")))
        },
    );
    // the render host's view gets the vehicle state at the physics rate (1 kHz), one link away
    wait_for("the view's rate line", Duration::from_secs(20), || {
        std::fs::read_to_string(room.log("render"))
            .unwrap_or_default()
            .lines()
            .filter(|l| l.contains("rigsim/room/vehicle/state"))
            .filter_map(|l| l.split_whitespace().nth(2)?.parse::<f64>().ok())
            .any(|rate| rate > 900.0)
    });
    // figures for the note: one-way delay of the vehicle state to a tap on the cockpit (where
    // physics runs) and on the render host (through both hosts' routers and the TLS link), each
    // on its host's loopback endpoint
    let local = state_delay_us(&room, &room.ns("cockpit"), "tcp/127.0.0.1:7447");
    let across = state_delay_us(&room, &room.ns("render"), "tcp/127.0.0.1:7447");
    println!(
        "vehicle state physics -> tap: on the cockpit p50 {:.0} µs p99 {:.0} µs; on the render \
         host p50 {:.0} µs p99 {:.0} µs (one hop across the room: +{:.0} µs at p50)",
        local.0,
        local.1,
        across.0,
        across.1,
        across.0 - local.0
    );

    // a remote subscriber that stops reading does not slow the rig: the edge drops for it
    let mut stalled = room
        .command(
            &room.ns("remote"),
            &[
                "tap",
                "vehicle/state",
                "--rig",
                "room",
                "--zenoh-config",
                ENGINEER,
                "--json",
            ],
        )
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(3));
    unsafe { libc::kill(stalled.id() as i32, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_secs(3));
    let n = room.logger_receives_over(4);
    // 4 s at 1 kHz while the remote tap is stopped; at least half of it, for a loaded machine
    assert!(
        n >= 2000,
        "logger while a remote tap is stopped: {n} states in 4 s"
    );
    println!(
        "while a remote subscriber was stopped: the engineering logger received {n} vehicle \
         states between two of its health reports 4 s apart"
    );
    let _ = stalled.kill();
    let _ = stalled.wait();

    // 2. inside the room, only the rig's hosts: a machine on the room network reaches nothing
    // over plain TCP; with an engineer's certificate it may read, but what it publishes never
    // reaches the rig; a host's name on a certificate of another CA is refused at the handshake
    let intruder = room.ns(INTRUDER.0);
    let nodes_from = |args: &[&str]| -> Vec<String> {
        let mut a = vec!["nodes", "--rig", "room"];
        a.extend_from_slice(args);
        let out = room.command(&intruder, &a).output().unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .filter_map(|l| l.split_whitespace().next().map(String::from))
            .collect()
    };
    let plain = nodes_from(&["--connect", "tcp/10.77.0.1:7447"]);
    assert!(
        !plain.iter().any(|m| m == "physics"),
        "plain TCP: {plain:?}"
    );
    // engineers come in only on the edge's outside interface: bob, an engineer's certificate
    // straight to the cockpit on the room network, reads nothing
    let bob = nodes_from(&["--zenoh-config", "bob/bob.json5"]);
    assert!(
        !bob.iter().any(|m| m == "physics"),
        "bob, an engineer's certificate, straight to the cockpit: {bob:?}"
    );
    let mallory = nodes_from(&["--zenoh-config", "mallory/cockpit.json5"]);
    assert!(
        !mallory.iter().any(|m| m == "physics"),
        "'cockpit' of another CA: {mallory:?}"
    );
    // bob publishes vehicle states of his own (the synthetic node's: 6000 rpm in 4th, never the
    // physics' values) while a tap on the cockpit's loopback watches the vehicle state
    let fakes_seen_on_cockpit = |synth_ns: &str, synth_bus: &[&str]| -> usize {
        let tap = room
            .command(
                &room.ns("cockpit"),
                &[
                    "tap",
                    "vehicle/state",
                    "--rig",
                    "room",
                    "--connect",
                    "tcp/127.0.0.1:7447",
                    "--json",
                    "--seconds",
                    "5",
                ],
            )
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(500));
        let mut a = vec![
            "node", "synth", "--rig", "room", "--name", "fake", "--rate", "200", "--count", "600",
            "--topics", "vehicle",
        ];
        a.extend_from_slice(synth_bus);
        let synth = room.command(synth_ns, &a).output().unwrap();
        let out = tap.wait_with_output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.lines().count() > 1000,
            "the cockpit's tap saw the physics' states: {} lines; synth: {}",
            text.lines().count(),
            String::from_utf8_lossy(&synth.stderr)
        );
        text.lines()
            .filter(|l| l.contains("\"engine_rpm\":6000.0") && l.contains("\"gear\":4"))
            .count()
    };
    let from_bob = fakes_seen_on_cockpit(&intruder, &["--zenoh-config", "bob/bob.json5"]);
    assert_eq!(from_bob, 0, "bob's vehicle states reached the cockpit");
    // the same fake states published on the cockpit itself do arrive (the check can see them)
    let from_cockpit =
        fakes_seen_on_cockpit(&room.ns("cockpit"), &["--connect", "tcp/127.0.0.1:7447"]);
    assert!(
        from_cockpit >= 300,
        "fake states from the cockpit's own loopback: {from_cockpit} of 600 seen"
    );
    println!(
        "intruder on the room network: plain TCP sees {} nodes, an engineer's certificate {} \
         nodes and 0 of its 600 vehicle states reach the cockpit ({from_cockpit} of 600 \
         published on the cockpit's loopback do), another CA's \"cockpit\" sees {} nodes",
        plain.len(),
        bob.len(),
        mallory.len()
    );
    // a room host's own certificate (the room's CA, name "cockpit") used from outside, through
    // the edge's outside interface: an engineer's rights there, not the rig's — it reads the
    // telemetry, and none of what it publishes reaches the rig
    let stolen = ["--zenoh-config", "stolen/cockpit.json5"];
    let mut a = vec!["nodes", "--rig", "room"];
    a.extend_from_slice(&stolen);
    let out = room.command(&room.ns("remote"), &a).output().unwrap();
    let seen = String::from_utf8_lossy(&out.stdout);
    assert!(
        seen.lines().any(|l| l.starts_with("physics")),
        "the cockpit's certificate from outside reads the telemetry: {seen}"
    );
    let from_stolen = fakes_seen_on_cockpit(&room.ns("remote"), &stolen);
    assert_eq!(
        from_stolen, 0,
        "vehicle states published from outside with the cockpit's own certificate reached the \
         cockpit"
    );
    println!(
        "the cockpit's certificate from outside: reads {} nodes, 0 of its 600 vehicle states \
         reach the cockpit",
        seen.lines().skip(1).count()
    );

    // 3. the render host goes: physics and FFB keep running, and the states keep flowing
    room.stop("render");
    wait_for("the render host gone", Duration::from_secs(20), || {
        let n = room.nodes_from_remote();
        !n.iter()
            .any(|m| m == "launcher-render" || m.starts_with("tap-"))
            && ["physics", "ffb"].iter().all(|x| n.iter().any(|m| m == x))
    });
    let n = room.logger_receives_over(2);
    // 2 s at 1 kHz; at least half of it, for a loaded machine
    assert!(
        n >= 1000,
        "logger after the render host went: {n} states in 2 s"
    );
}

/// After the engineering PC's link has been down for longer than the lease (12 s) its logger is
/// out of sight from the remote, and when the link comes back its router reconnects by itself,
/// the logger is seen again and records again, no node restarted.
///
/// This failed in every run (9 of 9 on this 2-core VM; earlier, over plain TCP, about 1 run in
/// 4) until the routers bounded their sockets' unacknowledged data (`TCP_USER_TIMEOUT`,
/// `rigsim_bus::bound_unacknowledged_tcp`): the cockpit, still sending 1 kHz of vehicle states
/// to the dead link, filled its socket's send buffer, and when zenoh closed the transport (on the
/// lease, or on "Unable to push non droppable network message") its TLS link's close flushed the
/// TLS stream with no timeout, waiting for the kernel to give up on the connection (15
/// retransmissions, about 15 minutes). Half closed, the transport kept its routing face, so the
/// remote still saw the logger through the cockpit while its link was down, and the returning
/// host met the stale face. And the engineering and edge routers, closing theirs with unsent
/// data in the socket, stood still for 10 s: zenoh sets `SO_LINGER` to 10 s, so that close(2)
/// blocks, here on the router's one receive thread (`rigsim_bus::ONE_RECEIVE_THREAD`), and
/// every other lease of the router expired meanwhile, its own logger's loopback link included
/// (the logger's subscriber and token dropped). With the timeout (8 s, below the lease) the
/// kernel fails the dead connection first: 12 of 12 runs passed, the logger seen again about
/// 1.4 s and recording again about 5 s after the link returned; 30 of 31 over every run with it
/// (the one failure: the logger not seen again from the remote within 30 s, the engineering
/// router logging "Unknown resource" for an undeclared `health/*` subscription as the link
/// returned; not explained, see zenoh issue #1886).
/// (`RIGSIM_KEEP_ROOM_LOGS=1 RUST_LOG=info,zenoh_link_tls=trace,zenoh_transport=debug`
/// keeps the hosts' logs, which show each close.)
///
/// Later, 35 of 35 more runs passed (with another build loading the machine): 65 of 66 in all.
/// On 2026-12-25 it failed 4 times in 21 runs (the logger not seen again, or not recording
/// again), and one failure's logs showed the cockpit's router failing its reopened link to the
/// engineering PC 12.6 s after opening it with "TX task failed: handshake not complete": zenoh's
/// TLS link used one rustls connection from its reading and writing tasks at once
/// (eclipse-zenoh/zenoh#2557). With that crate patched (`third_party/zenoh-link-tls/`, the
/// stream behind a per-poll lock): 14 of 14 runs passed, the logger seen again after 1.3–1.4 s
/// and recording again after 4.5–5.5 s, and no "handshake not complete" in any host's log; on
/// 2026-12-25 34 more (25 on a quiet machine, then 8 with two `yes` processes keeping both cores
/// busy, then one printing: seen again after 1.4 s, recording again after 5.0 s): 48 of 48.
///
/// `#[ignore]`d so that it runs on its own, as it was measured, not beside the other room test:
/// `.ci/run` runs it after the tests, and its failure fails CI. Run it by hand after touching the
/// bus or the room: `cargo test -p rigsim --test room_netns -- --ignored`.
#[test]
#[ignore = "runs on its own (.ci/run, after the tests; blocking): cargo test --test room_netns -- --ignored"]
fn a_room_link_down_for_longer_than_the_lease_comes_back() {
    let Some(room) = started_room('b') else {
        return;
    };
    wait_for(
        "the logger seen from the remote",
        Duration::from_secs(60),
        || room.nodes_from_remote().iter().any(|m| m == "logger"),
    );
    // 3. the engineering PC's link down for longer than zenoh's 10 s lease, then up again: its
    // router reconnects by itself and its logger records again, no node restarted
    let link = format!("{}s2", room.prefix);
    ip(&["-n", &room.ns("sw"), "link", "set", &link, "down"]).unwrap();
    std::thread::sleep(Duration::from_secs(12));
    wait_for(
        "the engineering host out of sight",
        Duration::from_secs(10),
        || !room.nodes_from_remote().iter().any(|m| m == "logger"),
    );
    ip(&["-n", &room.ns("sw"), "link", "set", &link, "up"]).unwrap();
    let up = Instant::now();
    wait_for("the logger back", Duration::from_secs(30), || {
        room.nodes_from_remote().iter().any(|m| m == "logger")
    });
    let seen = up.elapsed().as_secs_f64();
    // and records again: states flowing at (at least half) the physics rate
    wait_for(
        "the logger receiving states again",
        Duration::from_secs(40),
        || room.logger_receives_over(2) >= 1000,
    );
    println!(
        "engineering link up -> logger seen again from the remote after {seen:.1} s, receiving \
         states again (checked over 2 s) after {:.1} s",
        up.elapsed().as_secs_f64()
    );
    let eng = std::fs::read_to_string(room.log("engineering")).unwrap();
    assert!(eng.matches("started logger").count() == 1, "{eng}");
}
