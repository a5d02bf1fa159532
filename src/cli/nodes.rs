//! `rigsim nodes`: which nodes are alive on the rig, with their latest health.

use anyhow::Result;
use rigsim_bus::{BusArgs, Node};
use rigsim_schemas::NodeHealth;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct NodesArgs {
    #[command(flatten)]
    pub bus: BusArgs,
}

pub fn run(args: NodesArgs) -> Result<()> {
    let me = format!("nodes-{}", std::process::id());
    let node = Node::start(&me, &args.bus)?;
    let health = node.queue_on::<NodeHealth>(node.topics().health("*"), 1000)?;
    // Health is published once a second: listen a little longer than that.
    let until = Instant::now() + Duration::from_millis(1300);
    let mut latest = std::collections::BTreeMap::new();
    while Instant::now() < until {
        if let Some(h) = health.recv_timeout(Duration::from_millis(50)) {
            latest.insert(h.msg.node.clone(), h.msg);
        }
    }
    let names: Vec<String> = node
        .live_nodes()?
        .into_iter()
        .filter(|n| n != &me)
        .collect();
    println!(
        "{:<20} {:>8} {:>10}  topics / warnings",
        "node", "pid", "uptime s"
    );
    for n in &names {
        match latest.get(n) {
            Some(h) => println!(
                "{:<20} {:>8} {:>10.1}  {} topic(s){}",
                n,
                h.pid,
                h.uptime_s,
                h.topics.len(),
                if h.warnings.is_empty() {
                    String::new()
                } else {
                    format!("; {}", h.warnings.join("; "))
                }
            ),
            None => println!("{n:<20} {:>8} {:>10}  (no health message yet)", "-", "-"),
        }
    }
    if names.is_empty() {
        println!("(no live nodes on rig {})", node.topics().rig());
    }
    Ok(())
}
