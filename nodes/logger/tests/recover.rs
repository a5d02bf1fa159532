//! Crash safety: a file cut anywhere is detected as truncated and recovered to exactly the
//! messages of its complete chunks. (A logger process killed with SIGKILL and recovered with
//! `rigsim log recover` is tested in the workspace's tests/logger_process.rs.)

use rigsim_logger::recover::{check, recover, FileState};
use rigsim_logger::synthetic::RigTraffic;
use rigsim_logger::*;
use std::path::{Path, PathBuf};

fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

fn write_complete_file(dir: &Path) -> PathBuf {
    let mut cfg = RecorderConfig::new(dir);
    // Small chunks, so that a cut falls among many chunk boundaries.
    cfg.file.chunk_size_bytes = 16 * 1024;
    let rec = Recorder::start(
        cfg,
        SessionInfo {
            rig: "desk".into(),
            git_commit: "c0ffee".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let mut gen = RigTraffic::new("desk").unwrap();
    let mut out = Vec::new();
    for tick in 0..3000 {
        gen.tick(tick, 1_000_000_000 + tick as i64 * 1_000_000, &mut out);
    }
    for r in out {
        assert!(rec.push(r));
    }
    rec.finish().unwrap().files[0].path.clone()
}

#[test]
fn a_file_cut_at_any_byte_recovers_to_its_complete_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let original = write_complete_file(dir.path());
    assert_eq!(check(&original).unwrap(), FileState::Complete);
    let bytes = std::fs::read(&original).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let data_end = mcap::read::footer(&bytes).unwrap().summary_start as usize;
    let all = messages(&original);
    assert!(
        summary.chunk_indexes.len() > 20,
        "{} chunks",
        summary.chunk_indexes.len()
    );

    // Cut points from a fixed linear congruential sequence (deterministic), most of them in the
    // last quarter of the data section, plus the exact end of one chunk.
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut cuts = vec![
        (summary.chunk_indexes[10].chunk_start_offset + summary.chunk_indexes[10].chunk_length)
            as usize,
    ];
    for i in 0..12 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let span = if i < 9 { data_end / 4 } else { data_end };
        cuts.push(data_end - 1 - (x >> 11) as usize % span);
    }
    for cut in cuts {
        let path = dir.path().join(format!("cut_{cut}.mcap"));
        std::fs::write(&path, &bytes[..cut]).unwrap();
        assert!(
            matches!(check(&path).unwrap(), FileState::Truncated { .. }),
            "cut at {cut}"
        );
        let report = recover(&path, None).unwrap();
        assert!(!report.already_complete);
        assert_eq!(check(&path).unwrap(), FileState::Complete, "cut at {cut}");
        let rec_bytes = std::fs::read(&path).unwrap();
        assert!(mcap::Summary::read(&rec_bytes).unwrap().is_some());
        let got = messages(&path);
        assert_eq!(report.messages as usize, got.len());
        // The recovered messages are the original ones, in order, with nothing made up...
        assert_eq!(&all[..got.len()], &got[..], "cut at {cut}");
        // ...and every chunk that ended before the cut is in.
        let last_whole = summary
            .chunk_indexes
            .iter()
            .filter(|c| (c.chunk_start_offset + c.chunk_length) as usize <= cut)
            .map(|c| c.message_end_time)
            .max()
            .unwrap_or(0);
        let got_end = got.iter().map(|m| m.1).max().unwrap_or(0);
        assert!(
            got_end >= last_whole,
            "cut at {cut}: recovered up to {got_end}, a whole chunk ended at {last_whole}"
        );
        // Session metadata survives.
        let info = rigsim_logger::info::read_info(&path).unwrap();
        assert_eq!(info.metadata[SESSION_METADATA]["git_commit"], "c0ffee");
        assert!(info
            .metadata
            .contains_key(rigsim_logger::recover::RECOVERED_METADATA));
        std::fs::remove_file(&path).unwrap();
    }
    // A complete file is left alone.
    assert!(recover(&original, None).unwrap().already_complete);
}

#[test]
fn not_mcap_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.mcap");
    std::fs::write(&p, b"hello").unwrap();
    assert_eq!(check(&p).unwrap(), FileState::NotMcap);
    assert!(recover(&p, None)
        .unwrap_err()
        .to_string()
        .contains("not an MCAP file"));
}
