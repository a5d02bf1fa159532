//! The comparison finds disagreements made by hand (issue 18 §6): an offset on one channel, a
//! gain on another, a delay on a third, each with the right signature on the right channel and
//! the right size (±10 %), and nothing large elsewhere.

use rigsim_gap::compare::{compare, CompareOptions, SignatureKind};
use rigsim_gap::segment::{segment, SegmentOptions};
use rigsim_physics::channels::Channels;
use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
use rigsim_physics::{Model, Setup};
use std::path::Path;

fn session() -> Channels {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f312");
    let mut m = Model::new(Setup::load(&dir).unwrap()).unwrap();
    run(
        &mut m,
        &RunSpec {
            manoeuvre: Manoeuvre::Weave {
                amplitude_deg: 15.0,
                freq_hz: 0.5,
            },
            speed_kmh: 150.0,
            duration_s: 24.0,
            log_hz: 100.0,
        },
    )
}

/// `ch` with column `name` replaced by `f(samples)`.
fn with(ch: &Channels, name: &str, f: impl Fn(&[f64]) -> Vec<f64>) -> Channels {
    let mut out = Channels::new(
        &ch.names()
            .iter()
            .zip(ch.units())
            .map(|(n, u)| (n.as_str(), u.as_str()))
            .collect::<Vec<_>>(),
    );
    let cols: Vec<Vec<f64>> = ch
        .names()
        .iter()
        .map(|n| {
            let c = ch.column(n).unwrap();
            if n == name {
                f(c)
            } else {
                c.to_vec()
            }
        })
        .collect();
    for k in 0..ch.len() {
        let row: Vec<f64> = cols.iter().map(|c| c[k]).collect();
        out.push_row(&row);
    }
    out
}

#[test]
fn offset_gain_and_delay_made_by_hand_are_found() {
    let sim = session();
    // yaw rate + 2 deg/s; ay × 1.1; steer torque 50 ms late (5 samples at 100 Hz)
    let m = with(&sim, "yaw_rate", |c| c.iter().map(|v| v + 2.0).collect());
    let m = with(&m, "ay", |c| c.iter().map(|v| v * 1.1).collect());
    let m = with(&m, "steer_torque", |c| {
        (0..c.len()).map(|k| c[k.saturating_sub(5)]).collect()
    });
    let segs = segment(&m, &SegmentOptions::default()).unwrap();
    let cmp = compare(&m, &sim, &segs, &CompareOptions::default());
    for s in &cmp.signatures {
        eprintln!(
            "{:14} {:18} {:?} size {:.4} value {:.5}",
            s.channel, s.class, s.kind, s.size, s.value
        );
    }
    // the largest signature of each changed channel is the one made, of the right size
    let top = |c: &str| {
        cmp.signatures
            .iter()
            .find(|s| s.channel == c)
            .unwrap_or_else(|| panic!("no signature on {c}"))
    };
    let y = top("yaw_rate");
    assert_eq!(y.kind, SignatureKind::Offset);
    assert!((y.value / 2.0 - 1.0).abs() < 0.1, "{y:?}");
    let a = top("ay");
    assert_eq!(a.kind, SignatureKind::Gain);
    assert!((a.value / 0.1 - 1.0).abs() < 0.1, "{a:?}");
    let t = top("steer_torque");
    assert_eq!(t.kind, SignatureKind::Lag);
    assert!((t.value / 0.05 - 1.0).abs() < 0.1, "{t:?}");
    // nothing on the channels left alone
    for s in &cmp.signatures {
        assert!(
            ["yaw_rate", "ay", "steer_torque"].contains(&s.channel.as_str()),
            "unexpected {s:?}"
        );
    }
}

#[test]
fn a_session_against_itself_has_no_disagreement() {
    let sim = session();
    let segs = segment(&sim, &SegmentOptions::default()).unwrap();
    let cmp = compare(&sim, &sim, &segs, &CompareOptions::default());
    assert!(cmp.signatures.is_empty(), "{:?}", cmp.signatures);
    for seg in &cmp.segments {
        for (c, st) in &seg.channels {
            assert_eq!(st.rms_error, 0.0, "{c}");
            assert!(
                (st.gain - 1.0).abs() < 1e-9 || st.samples < 3,
                "{c}: {}",
                st.gain
            );
        }
    }
}
