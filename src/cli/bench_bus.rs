//! `rigsim bench bus`: one-hop latency and maximum rate of the rigsim bus between two
//! processes, measured side by side with a raw UDP socket on loopback (the platform's floor).
//!
//! Latency is `receive CLOCK_MONOTONIC − sender's CLOCK_MONOTONIC stamp`, both processes on this
//! PC, so it is a true one-way figure with no round-trip halving.

use anyhow::{bail, Context, Result};
use rigsim_bus::{mono_now_ns, ticker::percentile, BusArgs, Node, Ticker};
use rigsim_schemas::{codec, BenchProbe, Header};
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct BenchBusArgs {
    /// Length of each latency run [s].
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Publication rate of the latency runs [Hz].
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// Size of one message on the wire [bytes].
    #[arg(long, default_value_t = 300)]
    pub size: usize,
    /// Length of each maximum-rate run [s].
    #[arg(long, default_value_t = 3.0)]
    pub burst_seconds: f64,
}

/// The sending side, run as a child process (`rigsim bench-source ...`).
#[derive(clap::Args, Debug)]
pub struct BenchSourceArgs {
    /// `zenoh` or `udp`.
    pub transport: String,
    /// UDP destination (udp only), e.g. 127.0.0.1:40000.
    #[arg(long)]
    pub target: Option<String>,
    /// Rate [Hz]; 0 = as fast as possible.
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    #[arg(long, default_value_t = 300)]
    pub size: usize,
    #[command(flatten)]
    pub bus: BusArgs,
}

/// A probe whose encoded envelope is exactly `size` bytes (or as close as the varint length
/// prefix allows).
fn probe_of_size(size: usize) -> BenchProbe {
    let mut p = BenchProbe {
        header: Header {
            seq: u64::MAX / 2,
            tick: 0,
            sim_time_ns: 0,
            sent_mono_ns: i64::MAX / 2,
        },
        padding: vec![],
    };
    let empty = codec::encode(&p).len();
    p.padding = vec![0xA5; size.saturating_sub(empty + 2)];
    p.header = Header::default();
    p
}

pub fn run_source(a: BenchSourceArgs) -> Result<()> {
    let until = Instant::now() + Duration::from_secs_f64(a.seconds);
    let mut ticker = (a.rate > 0.0).then(|| {
        Ticker::new(
            Duration::from_secs_f64(1.0 / a.rate),
            Duration::from_micros(100),
        )
    });
    let mut sent = 0u64;
    match a.transport.as_str() {
        "zenoh" => {
            let node = Node::start("bench-source", &a.bus)?;
            let publ = node.publisher::<BenchProbe>()?;
            std::thread::sleep(Duration::from_millis(500));
            let mut p = probe_of_size(a.size);
            while Instant::now() < until {
                if let Some(t) = &mut ticker {
                    t.wait();
                }
                publ.put(&mut p)?;
                sent += 1;
            }
            std::thread::sleep(Duration::from_millis(300));
        }
        "udp" => {
            let target = a.target.context("udp needs --target")?;
            let sock = UdpSocket::bind("127.0.0.1:0")?;
            let mut buf = vec![0xA5u8; a.size.max(16)];
            while Instant::now() < until {
                if let Some(t) = &mut ticker {
                    t.wait();
                }
                buf[0..8].copy_from_slice(&sent.to_le_bytes());
                buf[8..16].copy_from_slice(&mono_now_ns().to_le_bytes());
                // Flat-out UDP can fill the socket buffer: that loss is part of the measurement.
                let _ = sock.send_to(&buf, &target);
                sent += 1;
            }
        }
        other => bail!("unknown transport {other:?}: expected zenoh or udp"),
    }
    println!("sent {sent}");
    Ok(())
}

struct Run {
    latencies_us: Vec<f64>,
    received: u64,
    sent: u64,
    seconds: f64,
}

fn source_cmd(transport: &str, rate: f64, seconds: f64, size: usize) -> Result<Command> {
    let mut c = Command::new(std::env::current_exe()?);
    c.args([
        "bench-source",
        transport,
        "--rate",
        &rate.to_string(),
        "--seconds",
        &seconds.to_string(),
        "--size",
        &size.to_string(),
    ]);
    c.stdout(Stdio::piped()).stderr(Stdio::inherit());
    Ok(c)
}

fn finish(mut c: std::process::Child) -> Result<u64> {
    let out = c.stdout.take().context("no stdout")?;
    let mut s = String::new();
    std::io::Read::read_to_string(&mut std::io::BufReader::new(out), &mut s)?;
    let status = c.wait()?;
    if !status.success() {
        bail!("bench source failed: {status}");
    }
    s.lines()
        .find_map(|l| l.strip_prefix("sent "))
        .context("bench source printed no count")?
        .trim()
        .parse()
        .context("bad count")
}

fn zenoh_run(hub: &Node, rig_args: &[String], rate: f64, seconds: f64, size: usize) -> Result<Run> {
    let lat = Arc::new(Mutex::new(Vec::with_capacity(
        (rate * seconds) as usize + 10,
    )));
    let count = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let (l, n) = (lat.clone(), count.clone());
    let record = rate > 0.0;
    let _sub = {
        use zenoh::Wait;
        hub.session()
            .declare_subscriber(hub.topics().of::<BenchProbe>())
            .callback(move |s| {
                let now = mono_now_ns();
                if let Ok(p) = codec::decode::<BenchProbe>(&s.payload().to_bytes()) {
                    n.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if record {
                        l.lock()
                            .unwrap()
                            .push((now - p.header.sent_mono_ns) as f64 / 1e3);
                    }
                }
            })
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))?
    };
    let mut cmd = source_cmd("zenoh", rate, seconds, size)?;
    cmd.args(rig_args);
    let t0 = Instant::now();
    let sent = finish(cmd.spawn()?)?;
    std::thread::sleep(Duration::from_millis(200));
    let latencies_us = std::mem::take(&mut *lat.lock().unwrap());
    Ok(Run {
        latencies_us,
        received: count.load(std::sync::atomic::Ordering::Relaxed),
        sent,
        seconds: t0.elapsed().as_secs_f64().min(seconds + 0.8),
    })
}

fn udp_run(rate: f64, seconds: f64, size: usize) -> Result<Run> {
    let sock = UdpSocket::bind("127.0.0.1:0")?;
    sock.set_read_timeout(Some(Duration::from_millis(200)))?;
    let addr = sock.local_addr()?.to_string();
    let child = source_cmd("udp", rate, seconds, size)?
        .args(["--target", &addr])
        .spawn()?;
    let until = Instant::now() + Duration::from_secs_f64(seconds + 1.0);
    let mut buf = vec![0u8; 65536];
    let (mut latencies_us, mut received) = (Vec::new(), 0u64);
    while Instant::now() < until {
        if let Ok(n) = sock.recv(&mut buf) {
            let now = mono_now_ns();
            if n >= 16 {
                received += 1;
                if rate > 0.0 {
                    let sent = i64::from_le_bytes(buf[8..16].try_into().unwrap());
                    latencies_us.push((now - sent) as f64 / 1e3);
                }
            }
        }
    }
    let sent = finish(child)?;
    Ok(Run {
        latencies_us,
        received,
        sent,
        seconds,
    })
}

fn row(name: &str, r: &Run) -> [f64; 4] {
    let v = &r.latencies_us;
    let f = [
        percentile(v, 50.0),
        percentile(v, 99.0),
        percentile(v, 99.9),
        percentile(v, 100.0),
    ];
    println!(
        "{name:<14} {:>9.1} {:>9.1} {:>9.1} {:>10.1} {:>9}/{:<9}",
        f[0], f[1], f[2], f[3], r.received, r.sent
    );
    f
}

pub fn run(a: BenchBusArgs) -> Result<()> {
    let rig = format!("bench{}", std::process::id());
    let hub = Node::start(
        "bench-hub",
        &BusArgs {
            rig: rig.clone(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..Default::default()
        },
    )?;
    let child_bus = BusArgs::connecting_to(&rig, &hub.locators()).to_cli_args();
    println!(
        "one-hop latency, {} B messages at {} Hz for {} s each, two processes on loopback",
        a.size, a.rate, a.seconds
    );
    let z = zenoh_run(&hub, &child_bus, a.rate, a.seconds, a.size)?;
    let u = udp_run(a.rate, a.seconds, a.size)?;
    println!(
        "{:<14} {:>9} {:>9} {:>9} {:>10} {:>19}",
        "transport", "p50 µs", "p99 µs", "p99.9 µs", "max µs", "received/sent"
    );
    let fz = row("rigsim bus", &z);
    let fu = row("raw UDP", &u);
    println!(
        "{:<14} {:>9.2} {:>9.2} {:>9.2} {:>10.2}   (target: p50 and p99 ≤ 2.00)",
        "ratio bus/UDP",
        fz[0] / fu[0],
        fz[1] / fu[1],
        fz[2] / fu[2],
        fz[3] / fu[3]
    );
    println!(
        "\nmaximum sustained rate, flat-out sender for {} s",
        a.burst_seconds
    );
    let zb = zenoh_run(&hub, &child_bus, 0.0, a.burst_seconds, a.size)?;
    let ub = udp_run(0.0, a.burst_seconds, a.size)?;
    let (zr, ur) = (
        zb.received as f64 / a.burst_seconds,
        ub.received as f64 / a.burst_seconds,
    );
    println!(
        "{:<14} {:>12.0} msg/s received ({} of {} sent)",
        "rigsim bus", zr, zb.received, zb.sent
    );
    println!(
        "{:<14} {:>12.0} msg/s received ({} of {} sent)",
        "raw UDP", ur, ub.received, ub.sent
    );
    println!("{:<14} {:>12.2}", "ratio bus/UDP", zr / ur);
    let _ = (z.seconds, u.seconds);
    Ok(())
}
