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
    #[command(flatten)]
    pub bus: BusArgs,
}

#[derive(Default)]
struct TopicStat {
    total: u64,
    window: u64,
    undecodable: u64,
    last_type: &'static str,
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
            let stat = stats.entry(sample.key.clone()).or_default();
            match decode_any(&sample.payload) {
                Ok(any) => {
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
            writeln!(
                out,
                "{:<48} {:>10} {:>10} {:>8}  type",
                "topic", "msg/s", "total", "bad"
            )?;
            for (k, s) in stats.iter_mut() {
                writeln!(
                    out,
                    "{:<48} {:>10.1} {:>10} {:>8}  {}",
                    k,
                    s.window as f64 / dt,
                    s.total,
                    s.undecodable,
                    s.last_type
                )?;
                s.window = 0;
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
