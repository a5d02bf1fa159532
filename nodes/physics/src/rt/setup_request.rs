//! Which setups a `LoadSetup` request may name (issue 21 §2): only a vehicle directory under the
//! node's vehicles directory. Anyone who can publish on the bus can send the request, and a
//! path is resolved on the physics PC: without this check a request could make the node read
//! any directory it can see. The check is on the canonical path (symbolic links and `..`
//! resolved), so neither leads out of the directory.

use std::path::{Path, PathBuf};

/// The vehicles directory of a node running `vehicle`: the directory that holds it.
pub fn default_vehicles_dir(vehicle: &Path) -> PathBuf {
    match vehicle.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The setup directory a request names, if it is allowed: `requested` (absolute, or relative to
/// `vehicles_dir`) must exist and lie strictly inside `vehicles_dir`. The error says why not.
pub fn resolve_setup_request(requested: &str, vehicles_dir: &Path) -> Result<PathBuf, String> {
    if requested.trim().is_empty() {
        return Err("an empty path names no setup".into());
    }
    let root = vehicles_dir.canonicalize().map_err(|e| {
        format!(
            "the vehicles directory {} cannot be read ({e})",
            vehicles_dir.display()
        )
    })?;
    let asked = Path::new(requested);
    let joined = if asked.is_absolute() {
        asked.to_path_buf()
    } else {
        root.join(asked)
    };
    let setup = joined
        .canonicalize()
        .map_err(|e| format!("{requested}: no such setup ({e})"))?;
    if setup == root || !setup.starts_with(&root) {
        return Err(format!(
            "{requested}: not a setup under the vehicles directory {}; a load-setup request \
             may only name one there",
            root.display()
        ));
    }
    Ok(setup)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vehicles() -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let v = dir.path().join("vehicles");
        std::fs::create_dir_all(v.join("f312")).unwrap();
        std::fs::create_dir_all(dir.path().join("elsewhere")).unwrap();
        (dir, v)
    }

    #[test]
    fn a_setup_inside_is_allowed_by_absolute_or_relative_name() {
        let (_d, v) = vehicles();
        let want = v.join("f312").canonicalize().unwrap();
        assert_eq!(resolve_setup_request("f312", &v).unwrap(), want);
        let abs = v.join("f312").display().to_string();
        assert_eq!(resolve_setup_request(&abs, &v).unwrap(), want);
    }

    #[test]
    fn paths_leading_out_are_refused_with_the_reason() {
        let (d, v) = vehicles();
        let outside = d.path().join("elsewhere");
        std::os::unix::fs::symlink(&outside, v.join("sneaky")).unwrap();
        for asked in [
            "../elsewhere".to_string(),
            outside.display().to_string(),
            "sneaky".to_string(),
            "f312/../..".to_string(),
            ".".to_string(),
            "/".to_string(),
        ] {
            let e = resolve_setup_request(&asked, &v).unwrap_err();
            assert!(
                e.contains("not a setup under the vehicles directory"),
                "{asked}: {e}"
            );
        }
        let e = resolve_setup_request("missing", &v).unwrap_err();
        assert!(e.contains("missing: no such setup"), "{e}");
        assert!(resolve_setup_request(" ", &v)
            .unwrap_err()
            .contains("empty"));
    }

    #[test]
    fn the_default_vehicles_directory_holds_the_vehicle() {
        assert_eq!(
            default_vehicles_dir(Path::new("vehicles/f312")),
            PathBuf::from("vehicles")
        );
        assert_eq!(default_vehicles_dir(Path::new("f312")), PathBuf::from("."));
    }
}
