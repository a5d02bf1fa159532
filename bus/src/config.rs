//! Command-line bus options and the zenoh configuration they produce.

use crate::room_access::RouterTls;
use anyhow::{bail, Context, Result};
use rigsim_schemas::topics::{validate_name, DEFAULT_RIG};
use std::path::PathBuf;

/// Endpoint of the rig's hub on one PC: the launcher listens here, every node connects here.
pub const DEFAULT_HUB: &str = "tcp/127.0.0.1:7447";

/// Bus options shared by every rigsim process.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct BusArgs {
    /// Rig id: every key is `rigsim/<rig>/...`, so several rigs can share a network.
    #[arg(long, default_value = DEFAULT_RIG, env = "RIGSIM_RIG")]
    pub rig: String,
    /// A zenoh configuration file (zenoh's own json5 format) for a room of PCs. `--connect` and
    /// `--listen` given as well are applied on top of it.
    #[arg(long, value_name = "FILE", env = "RIGSIM_ZENOH_CONFIG")]
    pub zenoh_config: Option<PathBuf>,
    /// Endpoint(s) to connect to, e.g. `tcp/10.0.0.2:7447`. Default (without a config file): the
    /// local hub `tcp/127.0.0.1:7447`; with no `--listen` either, the first rigsim process on
    /// the PC becomes that hub (see [`HubRole`]). `none` connects nowhere (the hub itself).
    #[arg(
        long,
        value_name = "ENDPOINT",
        env = "RIGSIM_CONNECT",
        value_delimiter = ','
    )]
    pub connect: Vec<String>,
    /// Endpoint(s) to listen on. Default (without a config file): `tcp/127.0.0.1:0`, a free port
    /// on loopback that other peers learn by gossip.
    #[arg(
        long,
        value_name = "ENDPOINT",
        env = "RIGSIM_LISTEN",
        value_delimiter = ','
    )]
    pub listen: Vec<String>,
}

/// How a process joins the bus on one PC.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HubRole {
    /// No bus option given and the hub's port was free: this process listens on [`DEFAULT_HUB`]
    /// and is the hub every later rigsim process on the PC connects to. Without it, a node and
    /// a `rigsim tap` started by hand (no launcher) each waited for a hub that never came.
    TakesHub,
    /// Connects to these endpoints (a hub, or a room's router) and listens on a free port.
    Connects(Vec<String>),
    /// Connects nowhere (`--connect none`, or a config file without connect endpoints).
    Alone,
}

/// The endpoints (listen, connect) of a process given no bus option: the hub's if its port is
/// free, else a free port and the hub.
fn default_endpoints(hub_port_free: bool) -> (Vec<String>, Vec<String>) {
    if hub_port_free {
        (vec![DEFAULT_HUB.to_string()], vec![])
    } else {
        (
            vec!["tcp/127.0.0.1:0".to_string()],
            vec![DEFAULT_HUB.to_string()],
        )
    }
}

/// Whether nothing listens on the hub's loopback port now (another process may take it a moment
/// later: [`crate::Node::start`] then connects to it instead).
pub fn hub_port_free() -> bool {
    let addr = DEFAULT_HUB.trim_start_matches("tcp/");
    std::net::TcpListener::bind(addr).is_ok()
}

impl BusArgs {
    /// True when no bus option (config file, `--listen`, `--connect`) was given.
    pub fn is_default(&self) -> bool {
        self.zenoh_config.is_none() && self.listen.is_empty() && self.connect.is_empty()
    }

    /// Options for a process that connects to `endpoints` (tests pass the real locator here).
    pub fn connecting_to(rig: &str, endpoints: &[String]) -> Self {
        Self {
            rig: rig.to_string(),
            connect: endpoints.to_vec(),
            ..Self::default()
        }
    }

    /// The same options as command-line arguments, to pass on to a child process.
    pub fn to_cli_args(&self) -> Vec<String> {
        let mut v = vec!["--rig".to_string(), self.rig.clone()];
        if let Some(p) = &self.zenoh_config {
            v.push("--zenoh-config".into());
            v.push(p.display().to_string());
        }
        if !self.connect.is_empty() {
            v.push("--connect".into());
            v.push(self.connect.join(","));
        }
        if !self.listen.is_empty() {
            v.push("--listen".into());
            v.push(self.listen.join(","));
        }
        v
    }

    /// Builds the zenoh configuration. Errors name the file or the option that is wrong.
    pub fn zenoh_config(&self) -> Result<zenoh::Config> {
        Ok(self
            .zenoh_config_and_role(self.is_default() && hub_port_free())?
            .0)
    }

    /// The zenoh configuration and how it joins the bus. `take_hub`: with no bus option given,
    /// listen on the hub's endpoint (else a default process connects to it).
    pub(crate) fn zenoh_config_and_role(&self, take_hub: bool) -> Result<(zenoh::Config, HubRole)> {
        validate_name("rig id", &self.rig).map_err(|e| anyhow::anyhow!("--rig: {e}"))?;
        let mut config = match &self.zenoh_config {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| {
                anyhow::anyhow!(
                    "{}: not a valid zenoh json5 configuration: {e}",
                    path.display()
                )
            })?,
            None => rig_config("peer")?,
        };
        let defaults = self.zenoh_config.is_none();
        let (default_listen, default_connect) = default_endpoints(take_hub && self.is_default());
        let file_listens = match &self.zenoh_config {
            Some(path) => safe_file_defaults(&mut config, path)?,
            None => false,
        };
        let listen = if self.listen.is_empty() && defaults {
            default_listen
        } else if self.listen.is_empty() && !file_listens {
            // A room file that names no listen endpoint: loopback, not zenoh's all interfaces.
            vec!["tcp/127.0.0.1:0".to_string()]
        } else {
            self.listen.clone()
        };
        let connect: Vec<String> = if self.connect.is_empty() && defaults {
            default_connect
        } else {
            self.connect
                .iter()
                .filter(|e| e.as_str() != "none")
                .cloned()
                .collect()
        };
        for e in listen.iter().chain(connect.iter()) {
            check_endpoint(e)?;
        }
        if !listen.is_empty() || defaults {
            set(
                &mut config,
                "listen/endpoints",
                &serde_json::to_string(&listen)?,
            )?;
        }
        if !connect.is_empty() || defaults || self.connect.iter().any(|e| e == "none") {
            set(
                &mut config,
                "connect/endpoints",
                &serde_json::to_string(&connect)?,
            )?;
        }
        let role = if take_hub && self.is_default() {
            HubRole::TakesHub
        } else if connect.is_empty() {
            HubRole::Alone
        } else {
            HubRole::Connects(connect)
        };
        Ok((config, role))
    }
}

/// rigsim's zenoh configuration in `mode` ("peer" for nodes, "router" for a room's routers).
fn rig_config(mode: &str) -> Result<zenoh::Config> {
    let mut c = zenoh::Config::default();
    set(&mut c, "mode", &format!("\"{mode}\""))?;
    set(&mut c, "scouting/multicast/enabled", "false")?;
    // Peers learn each other's loopback listeners from the hub and connect directly.
    set(&mut c, "scouting/gossip/enabled", "true")?;
    // Room for the real-time queue while the link's tx task is held up (a loaded or
    // paused VM): 16 batches (zenoh's maximum) of up to 64 KB each, about 1 s of the
    // rig's ~0.8 MB/s (4 101 messages/s of ~200 bytes), since the 1 kHz topics are
    // batched, not express (see `Publisher::declare`). zenoh's default of 2: 0.15 s.
    set(&mut c, "transport/link/tx/queue/size/real_time", "16")?;
    Ok(c)
}

/// The configuration of a room's router (issue 21 §1): `rigsim router`, and each room host's
/// launcher, which routes between its own nodes (peers on loopback) and the other hosts.
/// Listens only on the explicit endpoints given ([`check_room_endpoint`]: no wildcard
/// address), connects to `connect`; multicast scouting off.
pub fn router_config(
    listen: &[String],
    connect: &[String],
    tls: Option<&RouterTls>,
) -> Result<zenoh::Config> {
    let mut c = rig_config("router")?;
    for e in listen {
        check_room_endpoint(e)?;
    }
    for e in connect {
        check_endpoint(e)?;
    }
    let tls_listen = listen.iter().any(|e| e.starts_with("tls/"));
    match tls {
        Some(t) => router_tls(&mut c, t, listen)?,
        None if tls_listen => {
            bail!("a tls/ listen endpoint needs the room's certificates (--tls DIR)")
        }
        None => {}
    }
    set(&mut c, "listen/endpoints", &serde_json::to_string(listen)?)?;
    set(
        &mut c,
        "connect/endpoints",
        &serde_json::to_string(connect)?,
    )?;
    Ok(c)
}

/// TLS with mutual authentication on the router's `tls/` endpoints (a client without a
/// certificate of the room's CA is refused at the handshake), access control by certificate
/// name and interface, and telemetry to other PCs dropped rather than waited for
/// ([`crate::room_access`]).
fn router_tls(c: &mut zenoh::Config, t: &RouterTls, listen: &[String]) -> Result<()> {
    let ifs = crate::room_access::this_pcs_router_interfaces(listen, &t.engineers_on)?;
    for (what, p) in [
        ("CA certificate", &t.ca),
        ("certificate", &t.certificate),
        ("private key", &t.private_key),
    ] {
        if !p.is_file() {
            bail!(
                "the router's {what} {} does not exist (rigsim certs makes it)",
                p.display()
            );
        }
    }
    let path = |p: &std::path::Path| serde_json::to_string(&p.display().to_string());
    set(c, "transport/link/tls/root_ca_certificate", &path(&t.ca)?)?;
    set(
        c,
        "transport/link/tls/listen_certificate",
        &path(&t.certificate)?,
    )?;
    set(
        c,
        "transport/link/tls/listen_private_key",
        &path(&t.private_key)?,
    )?;
    // the same certificate when this router dials another room host over TLS (mutual TLS
    // both ways: the other side checks this router's name too)
    set(
        c,
        "transport/link/tls/connect_certificate",
        &path(&t.certificate)?,
    )?;
    set(
        c,
        "transport/link/tls/connect_private_key",
        &path(&t.private_key)?,
    )?;
    set(c, "transport/link/tls/enable_mtls", "true")?;
    set(
        c,
        "access_control",
        &serde_json::to_string(&crate::room_access::access_control(t, &ifs))?,
    )?;
    set(
        c,
        "qos/network",
        &serde_json::to_string(&crate::room_access::telemetry_never_blocks())?,
    )?;
    Ok(())
}

/// An endpoint a room host listens on: a named address, never a wildcard (`0.0.0.0`, `[::]`:
/// every interface, the outside network's too), and a fixed port (others connect to it), except
/// on loopback, where port 0 (a free one) serves the host's own nodes.
pub fn check_room_endpoint(e: &str) -> Result<()> {
    check_endpoint(e)?;
    let (host, port) = endpoint_host_port(e);
    let wildcard = host.is_empty()
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_unspecified());
    if wildcard {
        bail!(
            "endpoint {e:?}: a wildcard address listens on every interface; name the address of \
             the room network's interface (e.g. tcp/10.77.0.1:7447)"
        );
    }
    if port.parse::<u16>().map_or(true, |p| p == 0) && !is_loopback_endpoint(e) {
        bail!("endpoint {e:?}: a room endpoint needs a fixed port (1–65535) for the others to connect to");
    }
    Ok(())
}

/// The host (brackets of an IPv6 address removed) and port of an endpoint `proto/host:port`;
/// the port is "" when there is none.
pub(crate) fn endpoint_host_port(e: &str) -> (&str, &str) {
    let addr = e.split_once('/').map_or(e, |(_, a)| a);
    let (host, port) = addr.rsplit_once(':').unwrap_or((addr, ""));
    (host.trim_start_matches('[').trim_end_matches(']'), port)
}

/// An endpoint on the loopback interface (`127.0.0.0/8`, `[::1]`, `localhost`): only this PC
/// reaches it.
pub fn is_loopback_endpoint(e: &str) -> bool {
    let (host, _) = endpoint_host_port(e);
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// What a configuration file leaves unsaid is set safe (issue 21 §1): multicast scouting off
/// unless the file turns it on (zenoh's default is on: every PC on the network would find the
/// rig and be found). Returns whether the file (or its mode) decides the listen endpoints
/// itself: it names some, or it is a client, which does not listen. If not, the caller listens
/// on loopback instead of zenoh's default of every interface.
fn safe_file_defaults(config: &mut zenoh::Config, path: &std::path::Path) -> Result<bool> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the zenoh configuration", path.display()))?;
    let raw: serde_json::Value = json5::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not a valid zenoh json5 configuration: {e}",
            path.display()
        )
    })?;
    if raw.pointer("/scouting/multicast/enabled").is_none() {
        set(config, "scouting/multicast/enabled", "false")?;
    }
    let client = raw.pointer("/mode").and_then(|m| m.as_str()) == Some("client");
    Ok(client || raw.pointer("/listen/endpoints").is_some())
}

fn set(config: &mut zenoh::Config, key: &str, json5: &str) -> Result<()> {
    config
        .insert_json5(key, json5)
        .map_err(|e| anyhow::anyhow!("zenoh config {key} = {json5}: {e}"))
        .context("building the zenoh configuration")
}

fn check_endpoint(e: &str) -> Result<()> {
    let Some((proto, addr)) = e.split_once('/') else {
        bail!("endpoint {e:?}: expected <protocol>/<address>:<port>, e.g. tcp/127.0.0.1:7447");
    };
    if !matches!(proto, "tcp" | "udp" | "tls") {
        bail!("endpoint {e:?}: this build of rigsim has only the tcp, udp and tls transports");
    }
    if !addr.contains(':') {
        bail!("endpoint {e:?}: missing :<port>");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_endpoints_are_named_addresses_with_fixed_ports() {
        for ok in [
            "tcp/10.77.0.1:7447",
            "tcp/127.0.0.1:0",
            "udp/[fd00::1]:7447",
        ] {
            check_room_endpoint(ok).unwrap();
        }
        for (bad, why) in [
            ("tcp/0.0.0.0:7447", "wildcard"),
            ("tcp/[::]:7447", "wildcard"),
            ("tcp/:7447", "wildcard"),
            ("tcp/10.77.0.1:0", "fixed port"),
            ("tcp/10.77.0.1", "missing :<port>"),
        ] {
            let e = check_room_endpoint(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
        let e = router_config(&["tcp/0.0.0.0:7447".into()], &[], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("wildcard"), "{e}");
    }

    #[test]
    fn bad_options_are_named() {
        let mut a = BusArgs {
            rig: "desk".into(),
            ..Default::default()
        };
        a.connect = vec!["127.0.0.1:7447".into()];
        let e = a.zenoh_config().unwrap_err().to_string();
        assert!(e.contains("expected <protocol>/<address>:<port>"), "{e}");
        a.connect = vec!["quic/127.0.0.1:7447".into()];
        assert!(a
            .zenoh_config()
            .unwrap_err()
            .to_string()
            .contains("tcp, udp and tls"));
        let b = BusArgs {
            rig: "a/b".into(),
            ..Default::default()
        };
        assert!(b.zenoh_config().unwrap_err().to_string().contains("--rig"));
        let c = BusArgs {
            rig: "x".into(),
            zenoh_config: Some("/nonexistent.json5".into()),
            ..Default::default()
        };
        assert!(c
            .zenoh_config()
            .unwrap_err()
            .to_string()
            .contains("/nonexistent.json5"));
    }

    /// The configuration file `json5` as the process would run it: (listen endpoints,
    /// multicast scouting enabled).
    fn from_file(json5: &str, listen: &[&str]) -> (String, String) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("room.json5");
        std::fs::write(&path, json5).unwrap();
        let a = BusArgs {
            rig: "room".into(),
            zenoh_config: Some(path),
            listen: listen.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        let (c, _) = a.zenoh_config_and_role(false).unwrap();
        (
            c.get_json("listen/endpoints").unwrap(),
            c.get_json("scouting/multicast/enabled").unwrap(),
        )
    }

    #[test]
    fn a_file_that_says_nothing_gets_loopback_and_no_multicast() {
        // zenoh's own defaults for a peer (its DEFAULT_CONFIG.json5): listen on every interface
        // ("tcp/[::]:0"), multicast scouting on. A room file naming only where to connect:
        let (listen, multicast) = from_file(
            r#"{ mode: "peer", connect: { endpoints: ["tcp/10.0.0.2:7447"] } }"#,
            &[],
        );
        assert!(listen.contains("tcp/127.0.0.1:0"), "{listen}");
        assert!(
            !listen.contains("[::]") && !listen.contains("0.0.0.0"),
            "{listen}"
        );
        assert_eq!(multicast, "false");
        // --listen given: that, and still no multicast.
        let (listen, multicast) = from_file("{}", &["tcp/10.0.0.1:7447"]);
        assert!(listen.contains("tcp/10.0.0.1:7447"), "{listen}");
        assert_eq!(multicast, "false");
    }

    #[test]
    fn a_file_that_says_it_is_obeyed() {
        let (listen, multicast) = from_file(
            r#"{ listen: { endpoints: ["tcp/10.0.0.1:7447"] },
                 scouting: { multicast: { enabled: true } } }"#,
            &[],
        );
        assert!(listen.contains("tcp/10.0.0.1:7447"), "{listen}");
        assert!(!listen.contains("127.0.0.1"), "{listen}");
        assert_eq!(multicast, "true");
    }

    #[test]
    fn defaults_are_loopback_peer_without_multicast() {
        let a = BusArgs {
            rig: "desk".into(),
            ..Default::default()
        };
        // The hub's port taken: a free port of our own, and connect to the hub.
        let (c, role) = a.zenoh_config_and_role(false).unwrap();
        let json = format!("{c}");
        assert!(json.contains("tcp/127.0.0.1:7447"), "{json}");
        assert!(json.contains("tcp/127.0.0.1:0"), "{json}");
        assert_eq!(role, HubRole::Connects(vec![DEFAULT_HUB.into()]));
        // The hub's port free: take it.
        let (c, role) = a.zenoh_config_and_role(true).unwrap();
        let json = format!("{c}");
        assert!(json.contains("tcp/127.0.0.1:7447"), "{json}");
        assert!(!json.contains("tcp/127.0.0.1:0"), "{json}");
        assert_eq!(role, HubRole::TakesHub);
        // Any bus option given: never the hub by default.
        let b = BusArgs {
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..a.clone()
        };
        assert_eq!(
            b.zenoh_config_and_role(true).unwrap().1,
            HubRole::Connects(vec![DEFAULT_HUB.into()])
        );
        let hub = BusArgs {
            connect: vec!["none".into()],
            ..b
        };
        assert_eq!(hub.zenoh_config_and_role(true).unwrap().1, HubRole::Alone);
    }

    #[test]
    fn args_round_trip_to_a_child_command_line() {
        let a = BusArgs {
            rig: "r1".into(),
            connect: vec!["tcp/127.0.0.1:5000".into()],
            ..Default::default()
        };
        assert_eq!(
            a.to_cli_args(),
            ["--rig", "r1", "--connect", "tcp/127.0.0.1:5000"]
        );
    }
}
