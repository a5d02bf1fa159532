//! Digests: of a vehicle's data files (so a worker refuses a job for data that differs from the
//! caller's) and of a run's channels (equal digests, equal runs). FNV-1a 64: not cryptographic,
//! only a guard against honest mistakes (a stale copy on one PC).

use rigsim_physics::Setup;
use std::path::{Path, PathBuf};

/// FNV-1a, 64 bit.
#[derive(Debug, Clone)]
pub struct Fnv(u64);

impl Fnv {
    pub fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv {
    fn default() -> Self {
        Fnv::new()
    }
}

/// Digest of every file under `dir` (relative path and contents, in path order) and of the
/// setup's two tyre files (which setup.toml may name outside `dir`).
pub fn vehicle_digest(dir: &Path, setup: &Setup) -> Result<u64, String> {
    let mut files = Vec::new();
    collect(dir, &mut files)?;
    files.sort();
    let mut h = Fnv::new();
    for f in &files {
        let rel = f.strip_prefix(dir).unwrap_or(f);
        h.write(rel.to_string_lossy().as_bytes());
        h.write(&[0]);
        let bytes = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
        h.write(&(bytes.len() as u64).to_le_bytes());
        h.write(&bytes);
    }
    let t = &setup.vehicle.setup.files;
    for f in [&t.tyre_front, &t.tyre_rear] {
        let bytes = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
        h.write(&bytes);
    }
    Ok(h.finish())
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for e in rd {
        let e = e.map_err(|e| format!("{}: {e}", dir.display()))?;
        let p = e.path();
        if p.is_dir() {
            collect(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Fnv;

    /// FNV-1a 64 reference values (the algorithm's published test vectors: "" and "a").
    #[test]
    fn fnv1a_reference_vectors() {
        assert_eq!(Fnv::new().finish(), 0xcbf29ce484222325);
        let mut h = Fnv::new();
        h.write(b"a");
        assert_eq!(h.finish(), 0xaf63dc4c8601ec8c);
    }
}
