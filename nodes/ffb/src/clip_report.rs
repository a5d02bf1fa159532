//! Clip statistics: how often the requested motor torque (physics torque × gain) is above the
//! device limit, the peak request, and a suggested gain when clipping exceeds 2.5 % of the time
//! (irFFB's threshold).
//!
//! Only ticks where the car is driving (speed fade at 1), data is fresh and output is enabled are
//! counted: a parked car's scrub torque, faded out anyway, says nothing about the gain.
//! The suggested gain comes from a histogram of |physics torque| (bins of [`BIN_NM`]), so it needs
//! no stored session: g = limit / q, q = upper edge of the bin holding the 97.5th percentile, so at
//! gain g at most 2.5 % of the counted ticks would request more than the limit.

/// Clipping threshold above which a new gain is suggested [-] (irFFB's 2.5 %).
pub const SUGGEST_ABOVE_SHARE: f64 = 0.025;
/// Histogram bin width of |physics torque| [Nm].
pub const BIN_NM: f64 = 0.05;
/// Histogram range [Nm]; beyond counts in an overflow bin.
pub const MAX_NM: f64 = 400.0;
/// Time constant of the running ("recent") clip share [s].
pub const RECENT_TAU_S: f64 = 5.0;

/// Accumulated statistics.
#[derive(Debug, Clone)]
pub struct ClipStats {
    counted: u64,
    clipped: u64,
    peak_requested_nm: f64,
    peak_physics_nm: f64,
    recent_share: f64,
    hist: Vec<u64>,
    overflow: u64,
}

impl Default for ClipStats {
    fn default() -> Self {
        Self {
            counted: 0,
            clipped: 0,
            peak_requested_nm: 0.0,
            peak_physics_nm: 0.0,
            recent_share: 0.0,
            hist: vec![0; (MAX_NM / BIN_NM) as usize],
            overflow: 0,
        }
    }
}

/// A snapshot for `FfbStatus` and the end-of-session print.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipReport {
    /// Ticks counted (driving, fresh data, output enabled).
    pub counted_ticks: u64,
    /// Share of counted ticks with |requested| > limit, whole session [-].
    pub clip_share: f64,
    /// Same, exponentially weighted over the last ~[`RECENT_TAU_S`] [-].
    pub recent_clip_share: f64,
    /// Largest |physics torque × gain| [Nm].
    pub peak_requested_nm: f64,
    /// Gain giving ≤ 2.5 % clipping, when the session share is above 2.5 %.
    pub suggested_gain: Option<f64>,
}

impl ClipStats {
    /// Records one counted tick of `dt_ms`: |physics| and |requested| torque [Nm].
    pub fn record(&mut self, physics_nm: f64, requested_nm: f64, limit_nm: f64, dt_ms: f64) {
        if !physics_nm.is_finite() || !requested_nm.is_finite() {
            return;
        }
        let clipped = requested_nm.abs() > limit_nm;
        self.counted += 1;
        self.clipped += clipped as u64;
        self.peak_requested_nm = self.peak_requested_nm.max(requested_nm.abs());
        self.peak_physics_nm = self.peak_physics_nm.max(physics_nm.abs());
        let a = (dt_ms.clamp(0.0, 1000.0) * 1e-3 / RECENT_TAU_S).min(1.0);
        self.recent_share += a * ((clipped as u8 as f64) - self.recent_share);
        let bin = (physics_nm.abs() / BIN_NM) as usize;
        match self.hist.get_mut(bin) {
            Some(b) => *b += 1,
            None => self.overflow += 1,
        }
    }

    /// |physics torque| at or below which at least `p` of the counted ticks lie [Nm] (bin upper
    /// edge; the peak when the percentile falls in the overflow bin). None without data.
    pub fn physics_percentile(&self, p: f64) -> Option<f64> {
        if self.counted == 0 {
            return None;
        }
        let need = (p * self.counted as f64).ceil() as u64;
        let mut acc = 0;
        for (i, n) in self.hist.iter().enumerate() {
            acc += n;
            if acc >= need {
                return Some(((i + 1) as f64 * BIN_NM).min(self.peak_physics_nm.max(BIN_NM)));
            }
        }
        Some(self.peak_physics_nm)
    }

    /// The report at this point.
    pub fn report(&self, limit_nm: f64) -> ClipReport {
        let share = if self.counted > 0 {
            self.clipped as f64 / self.counted as f64
        } else {
            0.0
        };
        let suggested_gain = if share > SUGGEST_ABOVE_SHARE {
            self.physics_percentile(1.0 - SUGGEST_ABOVE_SHARE)
                .filter(|q| *q > 0.0)
                .map(|q| limit_nm / q)
        } else {
            None
        };
        ClipReport {
            counted_ticks: self.counted,
            clip_share: share,
            recent_clip_share: self.recent_share,
            peak_requested_nm: self.peak_requested_nm,
            suggested_gain,
        }
    }
}

impl std::fmt::Display for ClipReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "FFB clip report ({} ticks counted while driving)",
            self.counted_ticks
        )?;
        writeln!(
            f,
            "  time at the limit: {:.2} % (last ~{RECENT_TAU_S:.0} s: {:.2} %)",
            self.clip_share * 100.0,
            self.recent_clip_share * 100.0
        )?;
        writeln!(
            f,
            "  peak requested torque: {:.2} Nm",
            self.peak_requested_nm
        )?;
        match self.suggested_gain {
            Some(g) => write!(
                f,
                "  clipping above {:.1} %: suggested gain {g:.4}",
                SUGGEST_ABOVE_SHARE * 100.0
            ),
            None => write!(
                f,
                "  clipping within {:.1} %: gain fine",
                SUGGEST_ABOVE_SHARE * 100.0
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn share_peak_and_suggestion() {
        let mut s = ClipStats::default();
        // 100 ticks with physics torque 1..=100 Nm at gain 0.2, limit 16 Nm: requests above 16 Nm
        // are physics > 80 Nm → 20 ticks → 20 % clipping.
        for i in 1..=100 {
            let phys = i as f64;
            s.record(phys, 0.2 * phys, 16.0, 1.0);
        }
        let r = s.report(16.0);
        assert_eq!(r.counted_ticks, 100);
        assert!((r.clip_share - 0.20).abs() < 1e-12);
        assert!((r.peak_requested_nm - 20.0).abs() < 1e-12);
        // 97.5th percentile: ceil(97.5) = 98th tick = 98 Nm, in bin [97.95, 98.0) or [98.0, 98.05):
        // upper edge ≤ 98.05 → gain ≥ 16/98.05.
        let g = r.suggested_gain.unwrap();
        assert!(g > 16.0 / 98.06 && g <= 16.0 / 98.0 + 1e-9, "{g}");
        // Check the promise: at that gain at most 2.5 % of these ticks exceed the limit.
        let over = (1..=100).filter(|&i| g * i as f64 > 16.0).count();
        assert!(over as f64 / 100.0 <= 0.025);
    }

    #[test]
    fn no_suggestion_below_threshold_and_nan_ignored() {
        let mut s = ClipStats::default();
        for i in 0..1000 {
            s.record(5.0, 5.0, 16.0, 1.0);
            if i % 100 == 0 {
                s.record(20.0, 20.0, 16.0, 1.0); // 1 % clipped
            }
        }
        s.record(f64::NAN, f64::NAN, 16.0, 1.0);
        let r = s.report(16.0);
        assert_eq!(r.counted_ticks, 1010);
        assert!(r.clip_share < 0.025 && r.clip_share > 0.0);
        assert_eq!(r.suggested_gain, None);
        assert!(r.to_string().contains("gain fine"));
    }
}
