//! Session metadata written at the start of every file: who recorded what, with which car.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// What the caller knows about the session. Nothing here is read from a clock or a repository:
/// the caller (the node, or a test) passes it in.
#[derive(Debug, Clone, Default)]
pub struct SessionInfo {
    /// Rig id (`--rig`), also the first part of the file name.
    pub rig: String,
    /// rigsim version (the caller's `CARGO_PKG_VERSION`).
    pub rigsim_version: String,
    /// Git commit the binaries were built from ("unknown" when not known).
    pub git_commit: String,
    /// Launch file that started the session, attached to the file when given.
    pub launch_file: Option<PathBuf>,
    /// Vehicle setup files (TOML), attached to the file.
    pub setup_files: Vec<PathBuf>,
    /// Tyre property files (.tir), attached to the file.
    pub tyre_files: Vec<PathBuf>,
    /// Setup name for the file name; when empty, the stem of the first setup file, else `nosetup`.
    pub setup_name: String,
    /// `unix_ns − CLOCK_MONOTONIC_ns` at start-up [ns], when known: adding it to a log_time gives
    /// wall-clock time. Written into the metadata; the message times themselves stay monotonic.
    pub mono_to_unix_offset_ns: Option<i64>,
    /// Further key/value pairs for the `rigsim.session` metadata record.
    pub extra: BTreeMap<String, String>,
}

impl SessionInfo {
    /// Setup part of the file name.
    pub fn setup_for_name(&self) -> String {
        if !self.setup_name.is_empty() {
            return self.setup_name.clone();
        }
        self.setup_files
            .first()
            .and_then(|p| p.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// A file attached to every log file of the session, read once at start so that every rotated
/// file carries the same bytes even if the file on disk changes later.
#[derive(Debug, Clone)]
pub struct LoadedAttachment {
    /// Attachment name: `<role>/<file name>`, role = `launch`, `setup` or `tyre`.
    pub name: String,
    pub media_type: String,
    /// File modification time [ns since the Unix epoch], 0 if unknown.
    pub create_time_ns: u64,
    pub data: Vec<u8>,
}

/// Why a session could not be set up.
#[derive(Debug, thiserror::Error)]
#[error("cannot read the {role} file {path} to attach it to the log: {source}")]
pub struct AttachError {
    pub role: &'static str,
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

fn media_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => "application/toml",
        Some("json") | Some("json5") => "application/json",
        _ => "text/plain",
    }
}

fn load(role: &'static str, path: &Path) -> Result<LoadedAttachment, AttachError> {
    let err = |source| AttachError {
        role,
        path: path.to_path_buf(),
        source,
    };
    let data = std::fs::read(path).map_err(err)?;
    let create_time_ns = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(SystemTime::UNIX_EPOCH).ok())
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(LoadedAttachment {
        name: format!("{role}/{file}"),
        media_type: media_type(path).to_string(),
        create_time_ns,
        data,
    })
}

/// Reads the launch, setup and tyre files. A missing file is an error naming it: a session
/// whose setup cannot be recorded should not start silently without it.
pub fn load_attachments(info: &SessionInfo) -> Result<Vec<LoadedAttachment>, AttachError> {
    let mut out = Vec::new();
    if let Some(launch) = &info.launch_file {
        out.push(load("launch", launch)?);
    }
    for p in &info.setup_files {
        out.push(load("setup", p)?);
    }
    for p in &info.tyre_files {
        out.push(load("tyre", p)?);
    }
    Ok(out)
}

fn join(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(";")
}

/// The `rigsim.session` metadata record of one file.
pub fn session_metadata(
    info: &SessionInfo,
    file_index: u32,
    opened: SystemTime,
) -> BTreeMap<String, String> {
    let mut m = info.extra.clone();
    m.insert("rig".into(), info.rig.clone());
    m.insert("rigsim_version".into(), info.rigsim_version.clone());
    m.insert("git_commit".into(), info.git_commit.clone());
    m.insert(
        "launch_file".into(),
        info.launch_file
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
    );
    m.insert("setup_files".into(), join(&info.setup_files));
    m.insert("tyre_files".into(), join(&info.tyre_files));
    m.insert("setup_name".into(), info.setup_for_name());
    m.insert("file_index".into(), file_index.to_string());
    m.insert(
        "opened_utc".into(),
        humantime::format_rfc3339_seconds(opened).to_string(),
    );
    m.insert(
        "time_base".into(),
        "log_time = receive time, publish_time = header.sent_mono_ns; both CLOCK_MONOTONIC [ns] of the PC"
            .into(),
    );
    if let Some(off) = info.mono_to_unix_offset_ns {
        m.insert("mono_to_unix_offset_ns".into(), off.to_string());
    }
    m
}
