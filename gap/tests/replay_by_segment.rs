//! `rigsim gap compare` replays one segment per call (for its progress bar): the merged result
//! is the same as one per-segment replay over all segments, sample for sample.

use rigsim_gap::cli::replay_segment_by_segment;
use rigsim_gap::replay::{replay, Mode, ReplayOptions};
use rigsim_gap::segment::{segment, SegmentOptions};

mod common;

#[test]
fn segment_by_segment_equals_one_per_segment_replay() {
    let measured = common::every_nth(&common::lockstep_weave(12.0).channels_1khz, 10);
    let segs = segment(&measured, &SegmentOptions::default()).unwrap();
    assert!(segs.len() >= 2, "{segs:?}");
    let o = ReplayOptions {
        mode: Mode::PerSegment,
        ..ReplayOptions::default()
    };
    let whole = replay(&mut common::model(), &measured, Some(&segs), &o).unwrap();
    let (mut calls, mut samples) = (0, 0);
    let split = replay_segment_by_segment(&mut common::model(), &measured, &segs, &o, |n| {
        calls += 1;
        samples += n;
    })
    .unwrap();
    assert_eq!(calls, segs.len());
    // the segments tile the session
    assert_eq!(samples, measured.len());
    assert_eq!(split.ticks, whole.ticks);
    assert_eq!(split.speed_rms_kmh, whole.speed_rms_kmh);
    assert_eq!(split.channels.names(), whole.channels.names());
    for n in whole.channels.names() {
        assert_eq!(split.channels.column(n), whole.channels.column(n), "{n}");
    }
}
