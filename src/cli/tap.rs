//! `rigsim tap`: print decoded messages live, or per-topic rates.

use anyhow::{anyhow, Result};
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::registry::decode_any;
use std::collections::BTreeMap;
use std::io::Write;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct TapArgs {
    /// Topic or glob: `vehicle/state`, `vehicle/*`, `**`, or a full `rigsim/<rig>/...` key.
    #[arg(default_value = "**")]
    pub topic: String,
    /// One JSON object per line: {"topic", "type", "msg"}.
    #[arg(long)]
    pub json: bool,
    /// Exit after this many decoded messages.
    #[arg(long)]
    pub count: Option<u64>,
    /// Exit after this many seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Print per-topic message rates once a second instead of the messages.
    #[arg(long)]
    pub rates: bool,
    /// With --rates: per topic, the one-way delay from the sender's header time to receipt,
    /// p50 and p99 [µs]. Meaningful only where sender and tap share one monotonic clock: the
    /// same PC (or network namespaces of one machine), not across PCs.
    #[arg(long, requires = "rates")]
    pub delay: bool,
    #[command(flatten)]
    pub bus: BusArgs,
}

#[derive(Default)]
struct TopicStat {
    total: u64,
    window: u64,
    undecodable: u64,
    last_type: &'static str,
    /// This window's delays [ns] (`--delay`).
    delays: Vec<i64>,
}

pub fn run(args: TapArgs) -> Result<()> {
    let node = Node::start(&format!("tap-{}", std::process::id()), &args.bus)?;
    let selector = node.topics().user_selector(&args.topic);
    let queue = node.raw_queue(&selector, 100_000)?;
    let started = Instant::now();
    let deadline = args.seconds.map(|s| started + Duration::from_secs_f64(s));
    let mut stats: BTreeMap<String, TopicStat> = BTreeMap::new();
    let mut decoded = 0u64;
    let mut undecodable = 0u64;
    let mut last_report = Instant::now();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    while node.running()
        && deadline.is_none_or(|d| Instant::now() < d)
        && args.count.is_none_or(|c| decoded < c)
    {
        if let Some(sample) = queue.recv_timeout(Duration::from_millis(50)) {
            let received = rigsim_bus::mono_now_ns();
            let stat = stats.entry(sample.key.clone()).or_default();
            match decode_any(&sample.payload) {
                Ok(any) => {
                    if args.delay {
                        stat.delays.push(received - any.header.sent_mono_ns);
                    }
                    decoded += 1;
                    stat.total += 1;
                    stat.window += 1;
                    stat.last_type = any.name;
                    if !args.rates {
                        if args.json {
                            let line = serde_json::json!({"topic": sample.key, "type": any.name, "msg": any.json});
                            writeln!(out, "{line}")?;
                        } else {
                            writeln!(
                                out,
                                "{} {} seq={} tick={} {}",
                                sample.key, any.name, any.header.seq, any.header.tick, any.json
                            )?;
                        }
                        if args.count.is_some() || decoded.is_multiple_of(64) {
                            out.flush()?;
                        }
                    }
                }
                Err(e) => {
                    undecodable += 1;
                    stat.undecodable += 1;
                    if stat.undecodable == 1 || stat.undecodable.is_multiple_of(1000) {
                        eprintln!(
                            "tap: {}: undecodable payload ({} so far on this topic): {e}",
                            sample.key, stat.undecodable
                        );
                    }
                }
            }
        }
        if args.rates && last_report.elapsed() >= Duration::from_secs(1) {
            let dt = last_report.elapsed().as_secs_f64();
            let delay_head = if args.delay {
                format!(" {:>9} {:>9}", "p50 µs", "p99 µs")
            } else {
                String::new()
            };
            writeln!(
                out,
                "{:<48} {:>10} {:>10} {:>8}{delay_head}  type",
                "topic", "msg/s", "total", "bad"
            )?;
            for (k, s) in stats.iter_mut() {
                let delay = if args.delay {
                    s.delays.sort_unstable();
                    let q = |f: f64| {
                        s.delays
                            .get(((s.delays.len() as f64 - 1.0) * f).round() as usize)
                            .map_or("-".to_string(), |d| format!("{:.0}", *d as f64 / 1e3))
                    };
                    format!(" {:>9} {:>9}", q(0.5), q(0.99))
                } else {
                    String::new()
                };
                writeln!(
                    out,
                    "{:<48} {:>10.1} {:>10} {:>8}{delay}  {}",
                    k,
                    s.window as f64 / dt,
                    s.total,
                    s.undecodable,
                    s.last_type
                )?;
                s.window = 0;
                s.delays.clear();
            }
            writeln!(out)?;
            out.flush()?;
            last_report = Instant::now();
        }
    }
    out.flush()?;
    drop(out);
    eprintln!(
        "tap: {decoded} message(s) decoded, {undecodable} undecodable, {} dropped (queue full) in {:.1} s",
        queue.dropped(),
        started.elapsed().as_secs_f64()
    );
    if let Some(c) = args.count {
        if decoded < c {
            return Err(anyhow!("tap: only {decoded} of {c} messages arrived"));
        }
    }
    Ok(())
}
