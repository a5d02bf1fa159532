//! Records the git commit the logger is built from, for every session's metadata
//! (`rigsim.session` → `git_commit`): `RIGSIM_BUILD_GIT_COMMIT` at compile time, "unknown" when
//! the source is not a git checkout or git is not installed.

use std::path::PathBuf;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// Watch a git file for changes, if it exists (a missing path would rerun this on every build).
fn watch(git_path: &str) {
    if let Some(p) = git(&["rev-parse", "--git-path", git_path]).map(PathBuf::from) {
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=RIGSIM_BUILD_GIT_COMMIT={commit}");
    // Build again when HEAD moves: a commit, a checkout, or the branch it points to advancing.
    // (`--git-path` resolves worktrees, where `.git` is a file.)
    watch("HEAD");
    watch("packed-refs");
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch(&branch);
    }
    println!("cargo:rerun-if-env-changed=GIT_DIR");
}
