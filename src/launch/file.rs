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
//! bus_args = false                    #  bus_args = false)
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
}

fn yes() -> bool {
    true
}

/// Built-in nodes `rigsim node <name>` can run.
pub const BUILTIN_NODES: &[&str] = &["synth", "physics", "driver", "ffb", "inputs", "logger"];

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
        if self.nodes.is_empty() {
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

/// Line number (1-based) of the `i`-th `[[node]]` header.
fn line_of_node(text: &str, i: usize) -> Option<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with("[[node]]"))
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
