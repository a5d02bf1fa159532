//! The one key-expression scheme: `rigsim/<rig-id>/<suffix>`.
//!
//! Suffixes come from [`crate::Message::TOPIC`]; node health lives under `health/<node>` and node
//! presence (zenoh liveliness tokens) under `alive/<node>`.

use crate::Message;

/// First chunk of every rigsim key.
pub const ROOT: &str = "rigsim";
/// Rig id used when none is configured (one PC, `rigsim demo`).
pub const DEFAULT_RIG: &str = "desk";

/// Builds every key for one rig.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    rig: String,
}

/// Why a rig id or node name was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("invalid {what} {value:?}: expected 1-64 characters of a-z, A-Z, 0-9, '-' or '_'")]
pub struct InvalidName {
    pub what: &'static str,
    pub value: String,
}

/// Checks a rig id or node name: it becomes one key chunk, so no '/', '*', '$', '?', '#' or '@'.
pub fn validate_name(what: &'static str, value: &str) -> Result<(), InvalidName> {
    let ok = !value.is_empty()
        && value.len() <= 64
        && value
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(InvalidName {
            what,
            value: value.to_string(),
        })
    }
}

/// The telemetry a remote engineer may read (issue 21 §2), as key suffixes under
/// `rigsim/<rig>/`: the vehicle's state, the FFB's status, the nodes' health, and their
/// liveliness (`rigsim nodes`). Not control, steering torque, the wheel or driver inputs, or
/// setups: an engineer declares nothing on those, not even a subscriber. `json/**` is the JSON
/// mirror of the others (`rigsim node mirror`, issue 21 §3), for clients without a decoder of
/// the envelope (Python): it republishes only these keys, so it shows nothing more.
pub const TELEMETRY: &[&str] = &[
    "vehicle/**",
    "ffb/status",
    "health/**",
    "alive/**",
    "json/**",
];

/// First chunk after `rigsim/<rig>/` of the JSON mirror's keys: `rigsim/<rig>/json/<suffix>`
/// carries the message of `rigsim/<rig>/<suffix>` as JSON text.
pub const JSON_MIRROR: &str = "json";

impl Topics {
    pub fn new(rig: &str) -> Result<Self, InvalidName> {
        validate_name("rig id", rig)?;
        Ok(Self {
            rig: rig.to_string(),
        })
    }

    pub fn rig(&self) -> &str {
        &self.rig
    }

    /// `rigsim/<rig>`.
    pub fn prefix(&self) -> String {
        format!("{ROOT}/{}", self.rig)
    }

    /// Key of a message type's topic, e.g. `rigsim/desk/vehicle/state`.
    pub fn of<T: Message>(&self) -> String {
        self.key(T::TOPIC)
    }

    /// `rigsim/<rig>/<suffix>`.
    pub fn key(&self, suffix: &str) -> String {
        format!("{ROOT}/{}/{suffix}", self.rig)
    }

    /// Health topic of one node: `rigsim/<rig>/health/<node>`.
    pub fn health(&self, node: &str) -> String {
        format!("{ROOT}/{}/health/{node}", self.rig)
    }

    /// Liveliness token of one node: `rigsim/<rig>/alive/<node>`.
    pub fn alive(&self, node: &str) -> String {
        format!("{ROOT}/{}/alive/{node}", self.rig)
    }

    /// Everything of this rig: `rigsim/<rig>/**`.
    pub fn all(&self) -> String {
        format!("{ROOT}/{}/**", self.rig)
    }

    /// Turns what a user typed (`vehicle/state`, `vehicle/*`, `**`, or a full `rigsim/...` key)
    /// into a key expression of this rig.
    pub fn user_selector(&self, typed: &str) -> String {
        let typed = typed.trim().trim_matches('/');
        if typed.starts_with("rigsim/") || typed == "rigsim" {
            typed.to_string()
        } else if typed.is_empty() {
            self.all()
        } else {
            self.key(typed)
        }
    }

    /// The part of a full key after `rigsim/<rig>/`, if it belongs to this rig.
    pub fn suffix_of<'a>(&self, key: &'a str) -> Option<&'a str> {
        key.strip_prefix(ROOT)?
            .strip_prefix('/')?
            .strip_prefix(self.rig.as_str())?
            .strip_prefix('/')
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NodeHealth, VehicleState};

    #[test]
    fn keys_follow_one_scheme() {
        let t = Topics::new("rig-1").unwrap();
        assert_eq!(t.of::<VehicleState>(), "rigsim/rig-1/vehicle/state");
        assert_eq!(t.health("physics"), "rigsim/rig-1/health/physics");
        assert_eq!(t.of::<NodeHealth>(), "rigsim/rig-1/health");
        assert_eq!(t.alive("ffb"), "rigsim/rig-1/alive/ffb");
        assert_eq!(t.user_selector("vehicle/*"), "rigsim/rig-1/vehicle/*");
        assert_eq!(t.user_selector("rigsim/other/**"), "rigsim/other/**");
        assert_eq!(t.user_selector(""), "rigsim/rig-1/**");
        assert_eq!(t.suffix_of("rigsim/rig-1/wheel/state"), Some("wheel/state"));
        assert_eq!(t.suffix_of("rigsim/rig-10/wheel/state"), None);
    }

    #[test]
    fn the_json_mirror_is_telemetry() {
        assert!(TELEMETRY.contains(&format!("{JSON_MIRROR}/**").as_str()));
    }

    #[test]
    fn bad_names_are_refused_with_the_reason() {
        for bad in ["", "a/b", "x*", "@n", "sp ace", &"x".repeat(65)] {
            let err = Topics::new(bad).unwrap_err();
            assert!(
                err.to_string().contains("expected 1-64 characters"),
                "{err}"
            );
        }
    }
}
