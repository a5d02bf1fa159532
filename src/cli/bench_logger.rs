//! `rigsim bench logger`: how fast the MCAP writer sustains messages, its CPU share at the rig's
//! load and its write latency. Parts 1-4 are the same code as `cargo bench -p rigsim-logger`
//! ([`rigsim_logger::bench`], whose documentation says what each figure measures). Part 5 runs
//! the real thing: a logger process (`rigsim node logger`) recording the rig's traffic from this
//! process over the bus for `--bus-seconds`, and reports that process's CPU share (bus receive,
//! queueing, decoding, writing: everything the node does) and whether every message arrived.

use anyhow::{bail, Context, Result};
use rigsim_bus::{ticker::percentile, BusArgs, Node, Publisher};
use rigsim_logger::bench::{
    load_average, run as run_bench, thread_cpu_s, BenchOptions, TARGET_CPU_PERCENT,
};
use rigsim_logger::synthetic::{RigTraffic, MESSAGES_PER_SECOND};
use rigsim_logger::ChunkCompression;
use rigsim_schemas::{
    DriverInputs, FfbStatus, Message, NodeHealth, SteeringTorque, VehicleState, WheelState,
};
use std::collections::{BTreeMap, HashMap};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct BenchLoggerArgs {
    /// Length of the run at the rig's real load (4 101 messages/s), writer only [s].
    #[arg(long, default_value_t = 5.0)]
    pub rig_seconds: f64,
    /// Length of the paced zero-drop run at 80 % of the measured rate [s].
    #[arg(long, default_value_t = 3.0)]
    pub paced_seconds: f64,
    /// 300-byte messages in each throughput run.
    #[arg(long, default_value_t = 200_000)]
    pub messages: usize,
    /// Measure zstd only (the logger's default) instead of zstd, lz4 and none.
    #[arg(long)]
    pub zstd_only: bool,
    /// Length of each run of a real logger process over the bus at rig load [s]; 0 skips them.
    #[arg(long, default_value_t = 10.0)]
    pub bus_seconds: f64,
    /// Rounds of part 5, each a run with receive coalescing and one without (alternating which
    /// goes first); the verdict is on the median, since one run on a shared VM moves ±1 point.
    #[arg(long, default_value_t = 3)]
    pub bus_rounds: usize,
}

pub fn run(a: BenchLoggerArgs) -> Result<()> {
    let mut opts = BenchOptions::full();
    opts.rig_seconds = a.rig_seconds;
    opts.paced_seconds = a.paced_seconds;
    opts.probe_messages = a.messages;
    if a.zstd_only {
        opts.compressions = vec![ChunkCompression::Zstd];
    }
    run_bench(&opts, &mut std::io::stdout())?;
    if a.bus_seconds > 0.0 && a.bus_rounds > 0 {
        bus_runs(a.bus_seconds, a.bus_rounds)?;
    }
    Ok(())
}

/// CPU time (user + system) of process `pid` [s], from /proc/<pid>/stat.
fn process_cpu_s(pid: u32) -> Result<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .with_context(|| format!("reading /proc/{pid}/stat"))?;
    // Fields after the command name (which may contain spaces) start at field 3 (state);
    // utime and stime are fields 14 and 15, in clock ticks.
    let rest = stat.rsplit_once(')').context("malformed /proc stat")?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11).context("no utime")?.parse::<f64>()?
        + f.get(12).context("no stime")?.parse::<f64>()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    Ok(ticks / hz)
}

/// Context switches (voluntary + involuntary) of all threads of process `pid` so far: each
/// voluntary one is a thread going to sleep, and so one wake-up later.
fn process_context_switches(pid: u32) -> Result<u64> {
    let mut total = 0;
    let dir = format!("/proc/{pid}/task");
    for task in std::fs::read_dir(&dir).with_context(|| format!("reading {dir}"))? {
        let status = std::fs::read_to_string(task?.path().join("status")).unwrap_or_default();
        for line in status.lines() {
            if let Some(v) = line
                .strip_prefix("voluntary_ctxt_switches:")
                .or_else(|| line.strip_prefix("nonvoluntary_ctxt_switches:"))
            {
                total += v.trim().parse::<u64>().unwrap_or(0);
            }
        }
    }
    Ok(total)
}

/// CPU share of one core [%] of a thread that does nothing but receive a UDP datagram sent to
/// it every millisecond for `seconds`: the floor of any process that is woken by the rig's
/// 1 kHz traffic on this machine (the sending thread's own cost is not counted).
fn udp_wake_floor_percent(seconds: f64) -> Result<f64> {
    let rx = std::net::UdpSocket::bind("127.0.0.1:0")?;
    let tx = std::net::UdpSocket::bind("127.0.0.1:0")?;
    tx.connect(rx.local_addr()?)?;
    rx.set_read_timeout(Some(Duration::from_millis(500)))?;
    let n = (seconds * 1000.0) as u64;
    let receiver = std::thread::spawn(move || {
        let mut buf = [0u8; 512];
        let (c0, t0) = (thread_cpu_s(), Instant::now());
        let mut got = 0;
        while got < n && rx.recv(&mut buf).is_ok() {
            got += 1;
        }
        100.0 * (thread_cpu_s() - c0) / t0.elapsed().as_secs_f64()
    });
    let t0 = Instant::now();
    for k in 0..n {
        sleep_until(t0 + Duration::from_millis(k));
        tx.send(&[0xA5; 300])?;
    }
    receiver
        .join()
        .map_err(|_| anyhow::anyhow!("the UDP floor thread panicked"))
}

/// Sleeps until `due`; returns at once if it has passed (a late tick is not made up twice).
fn sleep_until(due: Instant) {
    if let Some(w) = due.checked_duration_since(Instant::now()) {
        std::thread::sleep(w);
    }
}

/// Publishes one encoded payload on its topic.
type RawPut = Box<dyn Fn(&[u8]) -> Result<()>>;

/// A raw publisher per topic of the rig traffic, each with its message type's delivery class.
fn publishers(node: &Node) -> Result<HashMap<String, RawPut>> {
    fn raw<T: Message>(p: Publisher<T>) -> RawPut {
        Box::new(move |b| p.put_raw(b))
    }
    let t = node.topics();
    Ok(HashMap::from([
        (
            t.of::<VehicleState>(),
            raw(node.publisher::<VehicleState>()?),
        ),
        (
            t.of::<SteeringTorque>(),
            raw(node.publisher::<SteeringTorque>()?),
        ),
        (t.of::<WheelState>(), raw(node.publisher::<WheelState>()?)),
        (
            t.of::<DriverInputs>(),
            raw(node.publisher::<DriverInputs>()?),
        ),
        (t.of::<FfbStatus>(), raw(node.publisher::<FfbStatus>()?)),
        (
            t.health("physics"),
            raw(node.publisher_on::<NodeHealth>(t.health("physics"))?),
        ),
    ]))
}

/// What one run of a real logger process over the bus measured.
struct BusRun {
    cpu_percent: f64,
    wakes_per_s: f64,
    /// CPU share of each of the logger's threads, by thread name [% of one core].
    threads: BTreeMap<String, f64>,
    sent: u64,
    written: u64,
    dropped: u64,
    gaps: u64,
}

impl BusRun {
    fn line(&self) -> String {
        let threads: Vec<String> = self
            .threads
            .iter()
            .filter(|(_, p)| **p >= 0.05)
            .map(|(n, p)| format!("{n} {p:.2}"))
            .collect();
        format!(
            "CPU {:.2} % of one core ({}), woke {:.0} times/s; {} of {} messages written, {} dropped by the logger, {} lost on the bus",
            self.cpu_percent,
            threads.join(", "),
            self.wakes_per_s,
            self.written,
            self.sent,
            self.dropped,
            self.gaps
        )
    }
}

/// The median of `v` (nearest rank: the middle one of an odd count, the lower middle of an even one).
fn median(v: &[f64]) -> f64 {
    percentile(v, 50.0)
}

/// Part 5: `rounds` × (the logger as it runs, with receive coalescing; and with
/// `--no-coalesce`), alternating which goes first, each run on a rig id and in a directory of
/// its own. Judged on the medians.
fn bus_runs(seconds: f64, rounds: usize) -> Result<()> {
    println!("5. a logger process (rigsim node logger, this build) recording the rig's traffic ({MESSAGES_PER_SECOND} msg/s) from this process over the bus, {rounds} × {seconds:.0} s each way (per-thread shares in brackets):");
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        let order: [bool; 2] = if round % 2 == 0 {
            [true, false]
        } else {
            [false, true]
        };
        for coalesce in order {
            let tag = format!("{round}{}", if coalesce { "a" } else { "b" });
            let rig = format!("benchlog{}{tag}", std::process::id());
            // A fresh directory of our own (removed at the end), for the logger's file.
            let dir = std::env::temp_dir()
                .join(format!("rigsim-bench-logger-{}{tag}", std::process::id()));
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            let result = bus_run_in(seconds, &rig, &dir, (!coalesce).then_some("--no-coalesce"));
            let _ = std::fs::remove_dir_all(&dir);
            let r = result?;
            let name = if coalesce {
                "as it runs (coalescing)"
            } else {
                "with --no-coalesce"
            };
            println!(
                "   round {} {name:<24} {} (load {})",
                round + 1,
                r.line(),
                load_average()
            );
            if coalesce {
                on.push(r)
            } else {
                off.push(r)
            }
        }
    }
    let floor = udp_wake_floor_percent(3.0)?;
    let med_on = median(&on.iter().map(|r| r.cpu_percent).collect::<Vec<_>>());
    let med_off = median(&off.iter().map(|r| r.cpu_percent).collect::<Vec<_>>());
    let range = |v: &[BusRun]| {
        let c = v.iter().map(|r| r.cpu_percent);
        (
            c.clone().fold(f64::INFINITY, f64::min),
            c.fold(0.0, f64::max),
        )
    };
    let (lo_on, hi_on) = range(&on);
    let (lo_off, hi_off) = range(&off);
    let all_written = on.iter().chain(&off).all(|r| r.written == r.sent);
    println!(
        "   median CPU: as it runs {med_on:.2} % (range {lo_on:.2}-{hi_on:.2}), with --no-coalesce {med_off:.2} % (range {lo_off:.2}-{hi_off:.2}); ratio of the medians {:.2}; median wake-ups/s {:.0} against {:.0}\n   \
         the floor here: a thread woken by a 300-byte UDP datagram every 1 ms, doing nothing else, uses {floor:.2} % of a core\n   \
         target < {TARGET_CPU_PERCENT} % of one core (as it runs, median of {rounds}, every message written): {}",
        med_on / med_off,
        median(&on.iter().map(|r| r.wakes_per_s).collect::<Vec<_>>()),
        median(&off.iter().map(|r| r.wakes_per_s).collect::<Vec<_>>()),
        if med_on < TARGET_CPU_PERCENT && all_written { "met" } else { "NOT met" }
    );
    Ok(())
}

/// CPU time of each thread of process `pid` so far, summed by thread name [ns], from
/// /proc/<pid>/task/*/schedstat (ns resolution; /proc/<pid>/stat counts 10 ms ticks). The
/// main thread is named after the executable; it is reported as `main`.
fn thread_cpu_ns(pid: u32) -> Result<BTreeMap<String, u64>> {
    let exe = std::fs::read_to_string(format!("/proc/{pid}/comm"))
        .unwrap_or_default()
        .trim()
        .to_string();
    let mut out = BTreeMap::new();
    let dir = format!("/proc/{pid}/task");
    for task in std::fs::read_dir(&dir).with_context(|| format!("reading {dir}"))? {
        let path = task?.path();
        let name = std::fs::read_to_string(path.join("comm"))
            .unwrap_or_default()
            .trim()
            .to_string();
        let name = if name == exe {
            "main".to_string()
        } else {
            name
        };
        let ns: u64 = std::fs::read_to_string(path.join("schedstat"))
            .unwrap_or_default()
            .split_whitespace()
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        *out.entry(name).or_default() += ns;
    }
    Ok(out)
}

fn bus_run_in(
    seconds: f64,
    rig: &str,
    dir: &std::path::Path,
    extra_arg: Option<&str>,
) -> Result<BusRun> {
    let rig = rig.to_string();
    let node = Node::start(
        "bench-rig",
        &BusArgs {
            rig: rig.clone(),
            connect: vec!["none".into()],
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..Default::default()
        },
    )?;
    let mut cmd = Command::new(std::env::current_exe()?);
    cmd.args(["node", "logger", "--out-dir"])
        .arg(dir)
        .args(extra_arg)
        .args(BusArgs::connecting_to(&rig, &node.locators()).to_cli_args());
    let mut child = cmd
        .stdout(Stdio::piped())
        .spawn()
        .context("starting the logger process")?;
    let pid = child.id();
    let mut lines = BufReader::new(child.stdout.take().context("no stdout")?).lines();
    loop {
        let Some(line) = lines.next() else {
            bail!("the logger exited before recording")
        };
        if line?.starts_with("recording ") {
            break;
        }
    }
    let pubs = publishers(&node)?;
    // Let the logger's subscription reach this session before the first message.
    std::thread::sleep(Duration::from_secs(1));
    let ticks = (seconds * 1000.0) as u64;
    let mut gen = RigTraffic::new(&rig)?;
    let mut recs = Vec::new();
    let cpu0 = process_cpu_s(pid)?;
    let threads0 = thread_cpu_ns(pid)?;
    let switches0 = process_context_switches(pid)?;
    let t0 = Instant::now();
    let mut published: HashMap<String, u64> = HashMap::new();
    for tick in 0..ticks {
        sleep_until(t0 + Duration::from_millis(tick));
        recs.clear();
        gen.tick(tick, rigsim_bus::mono_now_ns(), &mut recs);
        for r in &recs {
            pubs[&r.key](&r.payload)?;
            *published.entry(r.key.clone()).or_default() += 1;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = process_cpu_s(pid)? - cpu0;
    let switches = process_context_switches(pid)? - switches0;
    let threads = thread_cpu_ns(pid)?
        .into_iter()
        .map(|(name, ns)| {
            let before = threads0.get(&name).copied().unwrap_or(0);
            (name, 100.0 * ns.saturating_sub(before) as f64 * 1e-9 / wall)
        })
        .collect();
    std::thread::sleep(Duration::from_secs(1));
    // SAFETY: kill() with the pid of our own child and a standard signal.
    unsafe { libc::kill(pid as i32, libc::SIGTERM) };
    let mut path = None;
    for line in lines {
        if let Some(rest) = line?.strip_prefix("wrote ") {
            path = Some(rest.split(" (").next().unwrap_or_default().to_string());
        }
    }
    if !child.wait()?.success() {
        bail!("the logger process failed");
    }
    let info = rigsim_logger::info::read_info(std::path::Path::new(
        &path.context("the logger named no file")?,
    ))?;
    let (mut sent, mut written, mut gaps) = (0u64, 0u64, 0u64);
    for (key, n) in &published {
        sent += n;
        written += info
            .topics
            .iter()
            .find(|t| &t.topic == key)
            .map_or(0, |t| t.count);
        gaps += info.seq_gaps.get(key).copied().unwrap_or(0);
    }
    let dropped: u64 = info.dropped.values().sum();
    Ok(BusRun {
        cpu_percent: 100.0 * cpu / wall,
        wakes_per_s: switches as f64 / wall,
        threads,
        sent,
        written,
        dropped,
        gaps,
    })
}
