//! Which keys a bridge of the rig's telemetry reads.

use rigsim_schemas::topics::{JSON_MIRROR, TELEMETRY};

/// The key suffixes a bridge reads (the JSON mirror and the Foxglove bridge alike): the
/// telemetry an engineer may read ([`TELEMETRY`]), less the mirror's own output (the mirror
/// would mirror itself forever, and its JSON text is no envelope to decode) and the liveliness
/// tokens (`alive/**`: presence, no messages).
pub fn sources() -> Vec<&'static str> {
    let own = format!("{JSON_MIRROR}/**");
    TELEMETRY
        .iter()
        .copied()
        .filter(|s| *s != own && *s != "alive/**")
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_telemetry_but_not_the_mirrors_output_or_liveliness() {
        let s = sources();
        assert_eq!(s, ["vehicle/**", "ffb/status", "health/**"]);
        for t in TELEMETRY {
            assert!(s.contains(t) || *t == "json/**" || *t == "alive/**", "{t}");
        }
    }
}
