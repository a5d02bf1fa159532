//! How old a `SteeringTorque` really is, judged by its own header, not by when it arrived.
//!
//! Why: after a network or process stall zenoh delivers the queued torques in a burst. Judged by
//! receipt time every one of them looks brand new, and the watchdog would let the wheel play a
//! half-second-old torque at full gain. Judged by the header, each sample is as old as it is.
//!
//! The header's `sent_mono_ns` is the sender's CLOCK_MONOTONIC. On one PC that is this node's
//! clock, and a sample's age is simply `now − sent`. On another PC it is offset by an unknown
//! amount, so the tracker keeps a *baseline*: the smallest `received − sent` seen, i.e. the clock
//! offset plus the fastest delivery. A sample's send time on this node's clock is then
//! `sent + baseline`, and its age `now − (sent + baseline)`: a sample that waited in a queue has
//! `received − sent` above the baseline by exactly the wait. The baseline may rise by at most
//! [`BASELINE_RISE_PER_NS`] per ns of receive time, so it follows the drift between two PCs'
//! clocks (well under 100 ppm) but not a stall (a 500 ms stall raises it by 0.5 ms).
//!
//! Which case applies is read from the baseline itself: in `[0, SAME_CLOCK_MAX_OFFSET_NS)` it is
//! taken as the same clock (baseline 0, so even a stream that was late from its first sample is
//! as old as it is); anywhere else (negative, or more than a second) as another PC's clock. Two
//! PCs' monotonic clocks (time since boot) agree within a second only by chance; if they do and
//! the receiver's is ahead, samples look older than they are and the output fades — fail-safe.
//!
//! Order: within one publisher's life `seq` and `sent_mono_ns` both strictly increase. A sample
//! whose `seq` and `sent_mono_ns` are both not above the last accepted one is a repeat or arrived
//! out of order: refused (it refreshes nothing). When only one of them went back, the publisher
//! restarted (`seq` starts at 0 again; on another PC the clock differs): a new *epoch*, accepted,
//! with its baseline measured afresh. A restarted publisher on a PC whose clock is behind looks
//! like a stream of old samples; after [`EPOCH_AFTER_REFUSED`] refused samples that increase
//! among themselves it is taken as a new epoch (until then the output fades: fail-safe).

use rigsim_schemas::Header;

/// Fastest rise of the baseline [ns per ns of receive time]: 1000 ppm, ten times the worst
/// crystal drift between two PCs, and 1 ms per second of data.
pub const BASELINE_RISE_PER_NS: f64 = 1e-3;

/// Baselines in `[0, this)` [ns] mean the sender's clock is this node's clock (one PC).
pub const SAME_CLOCK_MAX_OFFSET_NS: f64 = 1e9;

/// Refused samples in a row, each newer than the one before, after which they are taken as a
/// restarted publisher whose clock is behind (200 ms of a 1 kHz stream).
pub const EPOCH_AFTER_REFUSED: u32 = 200;

/// What [`Freshness::judge`] made of one received message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A newer sample than any before. `sent_ns`: when it was sent, on this node's clock [ns];
    /// its age is `now − sent_ns`.
    New { sent_ns: i64 },
    /// The same sample as the last accepted one (a latest-value slot read again).
    Seen,
    /// A repeat or an out-of-order sample older than the last accepted one: ignored.
    Refused,
}

#[derive(Debug, Clone, Copy)]
struct Stamp {
    seq: u64,
    sent_ns: i64,
}

impl Stamp {
    fn of(h: &Header) -> Self {
        Self {
            seq: h.seq,
            sent_ns: h.sent_mono_ns,
        }
    }
    /// Both stamps moved forward: the next sample of the same publisher.
    fn follows(self, prev: Stamp) -> bool {
        self.seq > prev.seq && self.sent_ns > prev.sent_ns
    }
    /// Neither moved forward: a repeat or an older sample.
    fn not_after(self, prev: Stamp) -> bool {
        self.seq <= prev.seq && self.sent_ns <= prev.sent_ns
    }
}

/// Per-topic freshness state. Times on this node's monotonic clock [ns].
#[derive(Debug, Clone, Default)]
pub struct Freshness {
    last: Option<Stamp>,
    /// Smallest `received − sent` [ns] (see the module docs), and the receive time it was set at.
    baseline: Option<(f64, i64)>,
    /// Refused samples in a row that increase among themselves, and the newest of them.
    refused_run: Option<(u32, Stamp)>,
    refused: u64,
    epochs: u64,
}

impl Freshness {
    /// Judges one message received at `received_ns` (this node's clock).
    pub fn judge(&mut self, header: &Header, received_ns: i64) -> Verdict {
        let s = Stamp::of(header);
        let Some(last) = self.last else {
            return self.accept(s, received_ns, true);
        };
        if s.seq == last.seq && s.sent_ns == last.sent_ns {
            return Verdict::Seen;
        }
        if s.follows(last) {
            return self.accept(s, received_ns, false);
        }
        if s.not_after(last) {
            // Refused, unless these refusals are a restarted publisher's steady stream.
            let run = match self.refused_run {
                Some((n, prev)) if s.follows(prev) => n + 1,
                Some((_, prev)) if s.seq == prev.seq && s.sent_ns == prev.sent_ns => {
                    return Verdict::Refused; // the same refused sample read again
                }
                _ => 1,
            };
            self.refused += 1;
            if run < EPOCH_AFTER_REFUSED {
                self.refused_run = Some((run, s));
                return Verdict::Refused;
            }
        }
        // A new epoch: one stamp went back and the other forward, or a long refused run.
        self.epochs += 1;
        self.accept(s, received_ns, true)
    }

    fn accept(&mut self, s: Stamp, received_ns: i64, new_epoch: bool) -> Verdict {
        let offset = received_ns as f64 - s.sent_ns as f64;
        let baseline = match self.baseline {
            Some((b, at)) if !new_epoch => {
                let rise = (received_ns.saturating_sub(at)).max(0) as f64 * BASELINE_RISE_PER_NS;
                offset.min(b + rise)
            }
            _ => offset,
        };
        self.baseline = Some((baseline, received_ns));
        self.last = Some(s);
        self.refused_run = None;
        let offset_here = if (0.0..SAME_CLOCK_MAX_OFFSET_NS).contains(&baseline) {
            0.0 // one PC: the sender's clock is ours
        } else {
            baseline
        };
        let sent_here = (s.sent_ns as f64 + offset_here).min(received_ns as f64);
        Verdict::New {
            sent_ns: sent_here as i64,
        }
    }

    /// Samples refused as repeats or out of order so far.
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// Publisher restarts (new epochs) seen so far, not counting the first.
    pub fn epochs(&self) -> u64 {
        self.epochs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    fn h(seq: u64, sent_ns: i64) -> Header {
        Header {
            seq,
            sent_mono_ns: sent_ns,
            ..Default::default()
        }
    }

    fn sent(v: Verdict) -> i64 {
        match v {
            Verdict::New { sent_ns } => sent_ns,
            other => panic!("expected New, got {other:?}"),
        }
    }

    #[test]
    fn steady_stream_is_as_old_as_its_fastest_delivery() {
        let mut f = Freshness::default();
        // The sender's clock is 7 s ahead of ours (another PC); delivery takes 0.3 ms.
        let ahead = 7_000 * MS;
        for i in 0..100i64 {
            let v = f.judge(&h(i as u64, ahead + i * MS), i * MS + 300_000);
            // On our clock it was sent when it was received (the fastest delivery is the baseline).
            assert_eq!(sent(v), i * MS + 300_000);
        }
        assert_eq!(f.judge(&h(99, ahead + 99 * MS), 200 * MS), Verdict::Seen);
    }

    #[test]
    fn on_one_pc_the_age_is_from_the_send_time() {
        let mut f = Freshness::default();
        // Every sample arrives 300 ms after it was sent (a stalled link from the start).
        for i in 0..100i64 {
            let v = f.judge(&h(i as u64, i * MS), i * MS + 300 * MS);
            assert_eq!(sent(v), i * MS);
        }
        // A burst after a 500 ms stall: each dated to its send time, not to its arrival.
        for i in 100..600i64 {
            assert_eq!(sent(f.judge(&h(i as u64, i * MS), 900 * MS)), i * MS);
        }
    }

    #[test]
    fn a_burst_after_a_stall_is_as_old_as_it_is_across_pcs() {
        let mut f = Freshness::default();
        // The sender's clock is an hour behind ours: received − sent ≈ 3600 s.
        let behind = 3_600_000 * MS;
        let h = |seq: i64, sent: i64| h(seq as u64, sent - behind);
        for i in 0..100i64 {
            f.judge(&h(i, i * MS), i * MS + 100_000);
        }
        // The network stalls for 500 ms: samples 100..599 (sent every ms) all arrive at 600 ms.
        for i in 100..600i64 {
            let v = f.judge(&h(i, i * MS), 600 * MS);
            // Each is dated to when it was sent (+ the 0.1 ms fastest delivery, + the baseline
            // rise allowed over the 500.9 ms without data: 1e-3 × 500.9 ms = 0.5009 ms), not to
            // 600 ms.
            let s = sent(v);
            assert!(
                s >= i * MS + 100_000 && s <= i * MS + 100_000 + 501_000,
                "{i}: {s}"
            );
        }
    }

    #[test]
    fn repeats_and_out_of_order_samples_are_refused() {
        let mut f = Freshness::default();
        sent(f.judge(&h(10, 10 * MS), 10 * MS));
        sent(f.judge(&h(11, 11 * MS), 11 * MS));
        assert_eq!(f.judge(&h(11, 11 * MS), 12 * MS), Verdict::Seen);
        // An older sample delivered late, and a repeat of an old one.
        assert_eq!(f.judge(&h(9, 9 * MS), 12 * MS), Verdict::Refused);
        assert_eq!(f.judge(&h(10, 10 * MS), 12 * MS), Verdict::Refused);
        assert_eq!(f.refused(), 2);
        // The stream goes on from where it was.
        sent(f.judge(&h(12, 12 * MS), 12 * MS));
        assert_eq!(f.epochs(), 0);
    }

    #[test]
    fn a_restarted_publisher_is_a_new_epoch() {
        let mut f = Freshness::default();
        for i in 0..50i64 {
            f.judge(&h(i as u64, i * MS), i * MS);
        }
        // Physics restarts on the same PC: seq from 0, its clock moved on.
        let v = f.judge(&h(0, 80 * MS), 80 * MS + 200_000);
        assert_eq!(sent(v), 80 * MS);
        assert_eq!(f.epochs(), 1);
        sent(f.judge(&h(1, 81 * MS), 81 * MS + 200_000));
    }

    #[test]
    fn a_restart_on_a_pc_whose_clock_is_behind_is_taken_after_a_run() {
        let mut f = Freshness::default();
        for i in 0..50i64 {
            f.judge(&h(1000 + i as u64, 5_000 * MS + i * MS), i * MS);
        }
        // Restarted elsewhere: seq and clock both lower. Refused (output fades) for a while...
        let mut first_new = None;
        for i in 0..(EPOCH_AFTER_REFUSED as i64 + 10) {
            let v = f.judge(&h(i as u64, i * MS), 100 * MS + i * MS);
            if let (None, Verdict::New { .. }) = (first_new, v) {
                first_new = Some(i);
            }
        }
        // ...then taken: the 200th sample of the steady run is the new epoch.
        assert_eq!(first_new, Some(EPOCH_AFTER_REFUSED as i64 - 1));
        assert_eq!(f.epochs(), 1);
    }

    #[test]
    fn slow_clock_drift_is_followed() {
        let mut f = Freshness::default();
        // Another PC whose clock is an hour behind and runs 100 ppm slow: received − sent grows by
        // 0.1 ms per second.
        let behind = 3_600_000 * MS;
        for i in 0..60_000i64 {
            let recv = i * MS;
            let v = f.judge(&h(i as u64, recv - behind - i * 100), recv);
            // After a minute (6 ms of drift) the estimated send time is still the receive time.
            assert_eq!(sent(v), recv, "{i}");
        }
    }
}
