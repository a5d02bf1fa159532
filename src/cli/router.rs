//! `rigsim router`: a zenoh router in this binary (issue 21 §1), for the room's edge: the one
//! way in from outside. It listens only on the explicit endpoints given (no wildcard address)
//! and routes between the room's hosts and whoever connects to it.

use anyhow::Result;
use rigsim_bus::{EngineersOn, Node, RouterTls};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, Clone, clap::Args)]
pub struct RouterArgs {
    /// Endpoints to listen on, named addresses with fixed ports, e.g. the room side and the
    /// outside side: `tcp/10.77.0.9:7447,tcp/192.168.1.20:7447`.
    #[arg(long, value_delimiter = ',', required = true)]
    pub listen: Vec<String>,
    /// The room hosts' endpoints to connect to.
    #[arg(long, value_delimiter = ',')]
    pub connect: Vec<String>,
    /// Rig id (the router routes any key; the id names its liveliness token).
    #[arg(long, default_value = rigsim_schemas::topics::DEFAULT_RIG, env = "RIGSIM_RIG")]
    pub rig: String,
    /// The room's certificates (`rigsim certs`): DIR/ca.pem and DIR/NAME.pem, DIR/NAME.key
    /// (NAME: --cert-name). Needed for `tls/` endpoints: mutual TLS, and access control that
    /// lets TLS clients (engineers) only read telemetry.
    #[arg(long, value_name = "DIR")]
    pub tls: Option<PathBuf>,
    /// The router's own certificate's name in --tls DIR.
    #[arg(long, default_value = "edge")]
    pub cert_name: String,
    /// The room's hosts' certificate names: over TLS, these may do anything (the rig's own
    /// hosts); any other certificate of the room's CA is an engineer's.
    #[arg(long, value_delimiter = ',')]
    pub room_host: Vec<String>,
    /// Engineers' certificate names allowed in (default: any certificate of the room's CA).
    #[arg(long, value_delimiter = ',')]
    pub engineer: Vec<String>,
    /// The `tls/` listen endpoints that face the outside network, e.g. `tls/10.78.0.1:7447`:
    /// engineers are let in only on their interfaces, room hosts only on the others. Without it
    /// any interface serves both.
    #[arg(long, value_delimiter = ',')]
    pub outside: Vec<String>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// A room router's TLS settings from a certificates directory: DIR/ca.pem, DIR/NAME.pem and
/// DIR/NAME.key.
pub fn router_tls(
    dir: &std::path::Path,
    name: &str,
    room_hosts: &[String],
    engineers: &[String],
    engineers_on: EngineersOn,
) -> RouterTls {
    RouterTls {
        ca: dir.join("ca.pem"),
        certificate: dir.join(format!("{name}.pem")),
        private_key: dir.join(format!("{name}.key")),
        room_hosts: room_hosts.to_vec(),
        engineers: engineers.to_vec(),
        engineers_on,
    }
}

pub fn run(a: RouterArgs) -> Result<()> {
    let engineers_on = if a.outside.is_empty() {
        EngineersOn::Anywhere
    } else {
        EngineersOn::Outside(a.outside.clone())
    };
    if a.tls.is_none() && !a.outside.is_empty() {
        anyhow::bail!(
            "--outside: engineers connect over TLS; give the room's certificates (--tls DIR)"
        );
    }
    let tls = a
        .tls
        .as_deref()
        .map(|d| router_tls(d, &a.cert_name, &a.room_host, &a.engineer, engineers_on));
    let node = Node::start_router("router", &a.rig, &a.listen, &a.connect, tls.as_ref())?;
    println!(
        "router: listening on {}, connecting to {}",
        node.locators().join(", "),
        if a.connect.is_empty() {
            "-".to_string()
        } else {
            a.connect.join(", ")
        }
    );
    let until = a
        .seconds
        .map(|s| Instant::now() + Duration::from_secs_f64(s));
    while node.running() && until.is_none_or(|u| Instant::now() < u) {
        std::thread::sleep(Duration::from_millis(50));
    }
    Ok(())
}
