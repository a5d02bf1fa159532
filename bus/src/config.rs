//! Command-line bus options and the zenoh configuration they produce.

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
    /// local hub `tcp/127.0.0.1:7447`. `none` connects nowhere (the hub itself).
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

impl BusArgs {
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
        validate_name("rig id", &self.rig).map_err(|e| anyhow::anyhow!("--rig: {e}"))?;
        let mut config = match &self.zenoh_config {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| {
                anyhow::anyhow!(
                    "{}: not a valid zenoh json5 configuration: {e}",
                    path.display()
                )
            })?,
            None => {
                let mut c = zenoh::Config::default();
                set(&mut c, "mode", "\"peer\"")?;
                set(&mut c, "scouting/multicast/enabled", "false")?;
                // Peers learn each other's loopback listeners from the hub and connect directly.
                set(&mut c, "scouting/gossip/enabled", "true")?;
                // Room for the real-time queue while the link's tx task is held up (a loaded or
                // paused VM): 16 batches (zenoh's maximum) of up to 64 KB each, about 1 s of the
                // rig's ~0.8 MB/s (4 101 messages/s of ~200 bytes), since the 1 kHz topics are
                // batched, not express (see `Publisher::declare`). zenoh's default of 2: 0.15 s.
                set(&mut c, "transport/link/tx/queue/size/real_time", "16")?;
                c
            }
        };
        let defaults = self.zenoh_config.is_none();
        let listen = if self.listen.is_empty() && defaults {
            vec!["tcp/127.0.0.1:0".to_string()]
        } else {
            self.listen.clone()
        };
        let connect: Vec<String> = if self.connect.is_empty() && defaults {
            vec![DEFAULT_HUB.to_string()]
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
        Ok(config)
    }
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
    if !matches!(proto, "tcp" | "udp") {
        bail!("endpoint {e:?}: this build of rigsim has only the tcp and udp transports");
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
            .contains("tcp and udp"));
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

    #[test]
    fn defaults_are_loopback_peer_without_multicast() {
        let a = BusArgs {
            rig: "desk".into(),
            ..Default::default()
        };
        let c = a.zenoh_config().unwrap();
        let json = format!("{c}");
        assert!(json.contains("tcp/127.0.0.1:7447"), "{json}");
        assert!(json.contains("tcp/127.0.0.1:0"), "{json}");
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
