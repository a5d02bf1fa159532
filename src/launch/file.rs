//! Launch files: which nodes a rig runs, as TOML.
//!
//! ```toml
//! rig = "desk"                        # optional, default "desk"
//! [bus]                               # optional
//! listen = ["tcp/127.0.0.1:7447"]     # the hub endpoint the launcher listens on
//! zenoh_config = "room.json5"         # optional zenoh file for a room of PCs
//!
//! [[node]]
//! name = "physics"                    # unique; the name in log prefixes and `rigsim nodes`
//! node = "physics"                    # a built-in node: runs `rigsim node physics ...`
//! args = ["--vehicle", "vehicles/f312"]
//! restart = "on-failure"              # "on-failure" (default) | "always" | "never"
//!
//! [[node]]
//! name = "dash"
//! program = "/opt/dash/bin/dash"      # or any program (gets the bus options appended unless
//! bus_args = false                    #  bus_args = false); "rigsim": this same binary
//! ```
//!
//! A room of PCs (issue 21 §1) adds `[[host]]` entries, and every node names its host;
//! `rigsim launch FILE --host NAME` on each PC starts that PC's share:
//!
//! ```toml
//! [[host]]
//! name = "cockpit"
//! listen = ["tcp/10.77.0.1:7447"]     # explicit addresses of the room network, no wildcard
//! connect = []                        # other hosts' listen endpoints it dials
//!
//! [[node]]
//! name = "physics"
//! host = "cockpit"
//! node = "physics"
//! ```

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    #[serde(default = "default_rig")]
    pub rig: String,
    #[serde(default)]
    pub bus: BusSection,
    #[serde(rename = "node", default)]
    pub nodes: Vec<NodeSpec>,
    /// The PCs of a room (empty: one PC).
    #[serde(rename = "host", default, skip_serializing_if = "Vec::is_empty")]
    pub hosts: Vec<HostSpec>,
    /// The file this was read from ([`LaunchFile::load`]): the launcher gives it to the logger,
    /// which attaches it to every session (`--launch-file`).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

fn default_rig() -> String {
    rigsim_schemas::topics::DEFAULT_RIG.to_string()
}

#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BusSection {
    #[serde(default)]
    pub listen: Vec<String>,
    #[serde(default)]
    pub connect: Vec<String>,
    pub zenoh_config: Option<PathBuf>,
}

/// One PC of a room. Its launcher is a zenoh router (`rigsim_bus::router_config`): it
/// listens on `listen` for the other hosts, dials `connect`, and its own nodes reach it on
/// loopback; a host with no nodes is only a router (the room's edge).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HostSpec {
    pub name: String,
    /// Endpoints the host listens on: named addresses with fixed ports, never a wildcard.
    pub listen: Vec<String>,
    /// Other hosts' endpoints it connects to (one side of each link is enough).
    #[serde(default)]
    pub connect: Vec<String>,
    /// For `tls/` listen endpoints (the edge): the room's certificates directory (`rigsim
    /// certs`), holding ca.pem and `<host name>.pem`/`.key`; TLS clients are then engineers
    /// who may only read telemetry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tls: Option<PathBuf>,
    /// Engineers' certificate names let in on the `outside` endpoints (empty: any certificate
    /// of the room's CA).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub engineers: Vec<String>,
    /// The `tls/` listen endpoints facing the outside network (the edge's): engineers are let
    /// in there and nowhere else, and the room's hosts only on the other interfaces. A host
    /// without any lets no engineer in.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outside: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Restart {
    #[default]
    OnFailure,
    Always,
    Never,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub name: String,
    /// A built-in node name (`rigsim node <node>`).
    pub node: Option<String>,
    /// Any other program.
    pub program: Option<PathBuf>,
    #[serde(default)]
    pub args: Vec<String>,
    #[serde(default)]
    pub restart: Restart,
    /// Append `--rig/--connect` to the program's arguments (default true).
    #[serde(default = "yes")]
    pub bus_args: bool,
    /// The `[[host]]` it runs on (room files only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host: Option<String>,
}

fn yes() -> bool {
    true
}

/// Built-in nodes `rigsim node <name>` can run.
pub const BUILTIN_NODES: &[&str] = &[
    "synth", "physics", "driver", "ffb", "inputs", "logger", "mirror", "render",
];

impl LaunchFile {
    /// Reads and validates a launch file. Errors name the file, and the line and field where the
    /// TOML parser can tell.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading launch file {}", path.display()))?;
        let mut file = Self::parse(&text, path)?;
        file.source = Some(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()));
        Ok(file)
    }

    /// Writes the file as TOML (what `rigsim demo` ran, for the logger to attach).
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = toml::to_string(self).context("writing a launch file as TOML")?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file: LaunchFile = toml::from_str(text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        file.validate(text, path)?;
        Ok(file)
    }

    fn validate(&self, text: &str, path: &Path) -> Result<()> {
        let at = |i: usize, field: &str| {
            let line = line_of_node(text, i)
                .map(|l| format!(", line {l}"))
                .unwrap_or_default();
            format!(
                "{}{line}: [[node]] #{} field `{field}`",
                path.display(),
                i + 1
            )
        };
        rigsim_schemas::topics::validate_name("rig id", &self.rig)
            .map_err(|e| anyhow::anyhow!("{}: field `rig`: {e}", path.display()))?;
        self.validate_hosts(text, path)?;
        if self.nodes.is_empty() && self.hosts.is_empty() {
            bail!(
                "{}: no [[node]] entries: a launch file must start at least one node",
                path.display()
            );
        }
        let mut seen = std::collections::BTreeSet::new();
        for (i, n) in self.nodes.iter().enumerate() {
            rigsim_schemas::topics::validate_name("node name", &n.name)
                .map_err(|e| anyhow::anyhow!("{}: {e}", at(i, "name")))?;
            if !seen.insert(n.name.clone()) {
                bail!("{}: node name {:?} is used twice", at(i, "name"), n.name);
            }
            match (&n.node, &n.program) {
                (Some(_), Some(_)) => bail!(
                    "{}: give either `node` or `program`, not both",
                    at(i, "node")
                ),
                (None, None) => bail!(
                    "{}: missing: expected `node = \"<one of {}>\"` or `program = \"<path>\"`",
                    at(i, "node"),
                    BUILTIN_NODES.join(", ")
                ),
                (Some(b), None) if !BUILTIN_NODES.contains(&b.as_str()) => {
                    bail!(
                        "{}: unknown built-in node {b:?}; expected one of {}",
                        at(i, "node"),
                        BUILTIN_NODES.join(", ")
                    )
                }
                _ => {}
            }
        }
        Ok(())
    }
}

impl LaunchFile {
    /// Room files: host names valid and unique, endpoints explicit, every node on a host that
    /// exists (and no node names a host in a one-PC file).
    fn validate_hosts(&self, text: &str, path: &Path) -> Result<()> {
        let at = |i: usize, field: &str| {
            let line = line_of(text, "[[host]]", i)
                .map(|l| format!(", line {l}"))
                .unwrap_or_default();
            format!(
                "{}{line}: [[host]] #{} field `{field}`",
                path.display(),
                i + 1
            )
        };
        let mut seen = std::collections::BTreeSet::new();
        for (i, h) in self.hosts.iter().enumerate() {
            rigsim_schemas::topics::validate_name("host name", &h.name)
                .map_err(|e| anyhow::anyhow!("{}: {e}", at(i, "name")))?;
            if !seen.insert(h.name.clone()) {
                bail!("{}: host name {:?} is used twice", at(i, "name"), h.name);
            }
            if h.listen.is_empty() {
                bail!(
                    "{}: empty: a room host listens on at least one address of the room network",
                    at(i, "listen")
                );
            }
            for e in &h.listen {
                rigsim_bus::check_room_endpoint(e)
                    .map_err(|err| anyhow::anyhow!("{}: {err}", at(i, "listen")))?;
            }
            for e in &h.connect {
                rigsim_bus::check_room_endpoint(e)
                    .map_err(|err| anyhow::anyhow!("{}: {err}", at(i, "connect")))?;
            }
            if !h.engineers.is_empty() && h.outside.is_empty() {
                bail!(
                    "{}: {:?}, but the host has no `outside` endpoint: engineers come in only \
                     there (the edge's), so these could never connect",
                    at(i, "engineers"),
                    h.engineers
                );
            }
            for e in &h.outside {
                if !h.listen.contains(e) {
                    bail!(
                        "{}: {e:?}: not one of this host's `listen` endpoints ({})",
                        at(i, "outside"),
                        h.listen.join(", ")
                    );
                }
                if !e.starts_with("tls/") || h.tls.is_none() {
                    bail!(
                        "{}: {e:?}: engineers connect over TLS only: expected a tls/ endpoint \
                         and the host's `tls` certificates",
                        at(i, "outside")
                    );
                }
            }
            if h.tls.is_none() && h.listen.iter().any(|e| e.starts_with("tls/")) {
                bail!(
                    "{}: a tls/ endpoint needs `tls = \"<certificates directory>\"` (rigsim certs)",
                    at(i, "tls")
                );
            }
            // A host with TLS refuses plain links from other machines (its access control
            // trusts loopback and the room's certificates only), so a room is TLS throughout
            // or not at all.
            if self.hosts.iter().any(|o| o.tls.is_some()) {
                if h.tls.is_none() {
                    bail!(
                        "{}: missing: another host of this room has `tls`, and a TLS host \
                         accepts only TLS links from the room's hosts; give every host its \
                         certificates (rigsim certs issue {} --ca certs --san <its address>)",
                        at(i, "tls"),
                        h.name
                    );
                }
                for (field, list) in [("listen", &h.listen), ("connect", &h.connect)] {
                    if let Some(e) = list
                        .iter()
                        .find(|e| !e.starts_with("tls/") && !rigsim_bus::is_loopback_endpoint(e))
                    {
                        bail!(
                            "{}: {e:?}: in a room with TLS, links between hosts are tls/ (a \
                             TLS host refuses plain TCP or UDP from another machine)",
                            at(i, field)
                        );
                    }
                }
            }
        }
        for (i, n) in self.nodes.iter().enumerate() {
            let line = line_of(text, "[[node]]", i)
                .map(|l| format!(", line {l}"))
                .unwrap_or_default();
            let at = format!("{}{line}: [[node]] #{} field `host`", path.display(), i + 1);
            match &n.host {
                None if !self.hosts.is_empty() => bail!(
                    "{at}: missing: in a room file every node names its host (one of {})",
                    self.host_names()
                ),
                Some(h) if self.hosts.is_empty() => {
                    bail!("{at}: {h:?}, but the file has no [[host]] entries")
                }
                Some(h) if !self.hosts.iter().any(|x| &x.name == h) => {
                    bail!(
                        "{at}: no [[host]] named {h:?}; expected one of {}",
                        self.host_names()
                    )
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The hosts' names, comma separated (for messages).
    pub fn host_names(&self) -> String {
        self.host_name_list().join(", ")
    }

    /// The `[[host]]` names: over TLS, the certificate names of the rig's own hosts.
    pub fn host_name_list(&self) -> Vec<String> {
        self.hosts.iter().map(|h| h.name.clone()).collect()
    }
}

/// Line number (1-based) of the `i`-th `[[node]]` header.
fn line_of_node(text: &str, i: usize) -> Option<usize> {
    line_of(text, "[[node]]", i)
}

/// Line number (1-based) of the `i`-th `header` line.
fn line_of(text: &str, header: &str, i: usize) -> Option<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with(header))
        .nth(i)
        .map(|(n, _)| n + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<LaunchFile> {
        LaunchFile::parse(s, Path::new("launch/x.toml"))
    }

    #[test]
    fn a_good_file_parses() {
        let f = parse(
            "rig = \"r\"\n[[node]]\nname = \"a\"\nnode = \"synth\"\nargs = [\"--rate\", \"10\"]\n",
        )
        .unwrap();
        assert_eq!(f.rig, "r");
        assert_eq!(f.nodes[0].restart, Restart::OnFailure);
        assert!(f.nodes[0].bus_args);
    }

    #[test]
    fn room_files_name_every_nodes_host_and_explicit_endpoints() {
        let room = "[[host]]\nname = \"cockpit\"\nlisten = [\"tcp/10.77.0.1:7447\"]\n\
                    [[host]]\nname = \"edge\"\nlisten = [\"tcp/10.77.0.9:7447\"]\n\
                    connect = [\"tcp/10.77.0.1:7447\"]\n\
                    [[node]]\nname = \"physics\"\nnode = \"physics\"\nhost = \"cockpit\"\n";
        let f = parse(room).unwrap();
        assert_eq!(f.host_names(), "cockpit, edge");
        let e = parse(&room.replace(
            "tcp/10.77.0.1:7447\"]\n[[host]]",
            "tcp/0.0.0.0:7447\"]\n[[host]]",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("launch/x.toml, line 1: [[host]] #1 field `listen`")
                && e.contains("wildcard"),
            "{e}"
        );
        let e = parse(&room.replace("host = \"cockpit\"", "host = \"render\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 8: [[node]] #1 field `host`: no [[host]] named \"render\"; expected one of cockpit, edge"),
            "{e}"
        );
        let e = parse(&room.replace("host = \"cockpit\"\n", ""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("field `host`: missing"), "{e}");
        let e = parse("[[node]]\nname = \"a\"\nnode = \"synth\"\nhost = \"x\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no [[host]] entries"), "{e}");
    }

    #[test]
    fn a_room_with_tls_is_tls_between_every_pair_of_hosts() {
        let room = "[[host]]\nname = \"cockpit\"\nlisten = [\"tls/10.77.0.1:7447\"]\n\
                    tls = \"certs\"\n\
                    [[host]]\nname = \"edge\"\nlisten = [\"tls/10.77.0.9:7447\"]\n\
                    connect = [\"tls/10.77.0.1:7447\"]\ntls = \"certs\"\n";
        let f = parse(room).unwrap();
        assert_eq!(f.host_name_list(), ["cockpit", "edge"]);
        // a plain TCP link between two hosts of a TLS room is refused, naming the field
        let e = parse(&room.replace(
            "connect = [\"tls/10.77.0.1:7447\"]",
            "connect = [\"tcp/10.77.0.1:7447\"]",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("[[host]] #2 field `connect`") && e.contains("\"tcp/10.77.0.1:7447\""),
            "{e}"
        );
        // loopback stays plain (the host's own nodes)
        parse(&room.replace(
            "listen = [\"tls/10.77.0.1:7447\"]",
            "listen = [\"tls/10.77.0.1:7447\", \"tcp/127.0.0.1:7448\"]",
        ))
        .unwrap();
        // one host without certificates in a TLS room
        let e = parse(&room.replacen("tls = \"certs\"\n", "", 1).replace(
            "listen = [\"tls/10.77.0.1:7447\"]",
            "listen = [\"tcp/10.77.0.1:7447\"]",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("[[host]] #1 field `tls`: missing")
                && e.contains("rigsim certs issue cockpit"),
            "{e}"
        );
    }

    #[test]
    fn the_outside_endpoints_are_tls_listen_endpoints_of_their_host() {
        let room = "[[host]]\nname = \"edge\"\n\
                    listen = [\"tls/10.77.0.9:7447\", \"tls/10.78.0.1:7447\"]\n\
                    outside = [\"tls/10.78.0.1:7447\"]\ntls = \"certs\"\n";
        let f = parse(room).unwrap();
        assert_eq!(f.hosts[0].outside, ["tls/10.78.0.1:7447"]);
        let e = parse(&room.replace(
            "outside = [\"tls/10.78.0.1:7447\"]",
            "outside = [\"tls/10.78.0.2:7447\"]",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("[[host]] #1 field `outside`")
                && e.contains("not one of this host's `listen` endpoints"),
            "{e}"
        );
        let plain = "[[host]]\nname = \"edge\"\n\
                     listen = [\"tcp/10.77.0.9:7447\", \"tcp/10.78.0.1:7447\"]\n\
                     outside = [\"tcp/10.78.0.1:7447\"]\n";
        let e = parse(plain).unwrap_err().to_string();
        assert!(
            e.contains("field `outside`") && e.contains("over TLS only"),
            "{e}"
        );
        // engineers named on a host where no engineer can connect
        let e = parse(&room.replace(
            "outside = [\"tls/10.78.0.1:7447\"]\n",
            "engineers = [\"alice\"]\n",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("field `engineers`") && e.contains("no `outside` endpoint"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let e = parse(
            "[[node]]\nname = \"a\"\nnode = \"synth\"\n\n[[node]]\nname = \"b\"\nnode = \"warp\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains(
                "launch/x.toml, line 5: [[node]] #2 field `node`: unknown built-in node \"warp\""
            ),
            "{e}"
        );
        let e = parse("[[node]]\nname = \"a\"\nnode = \"synth\"\nrestrat = \"always\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("launch/x.toml") && e.contains("line 4") && e.contains("restrat"),
            "{e}"
        );
        let e = parse("[[node]]\nname = \"a\"\nnode = \"synth\"\nrestart = \"sometimes\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4") && e.contains("sometimes"), "{e}");
        let e = parse("[[node]]\nname = \"a\"\n").unwrap_err().to_string();
        assert!(
            e.contains("line 1: [[node]] #1 field `node`: missing"),
            "{e}"
        );
        let e = parse(
            "[[node]]\nname = \"a\"\nnode=\"synth\"\n[[node]]\nname = \"a\"\nnode=\"synth\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("used twice"), "{e}");
        let e = parse("rig = \"a b\"\n[[node]]\nname = \"a\"\nnode=\"synth\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("field `rig`"), "{e}");
        assert!(parse("").unwrap_err().to_string().contains("no [[node]]"));
    }
}
