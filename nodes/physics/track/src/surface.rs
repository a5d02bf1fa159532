//! Road-surface detail on top of the smooth road plane: deterministic roughness and kerbs.
//! Both are functions of (s, lateral offset d) and return the height with its two partial
//! derivatives, so the road normal stays analytic.

/// One sinusoid of the roughness field: height a·sin(ks·s + kd·d + φ).
#[derive(Debug, Clone, Copy)]
struct Wave {
    amplitude_m: f64,
    ks_radpm: f64,
    kd_radpm: f64,
    phase_rad: f64,
}

/// Seeded sum of sinusoids (see `RawRoughness` for the spectrum). Same seed, same road.
#[derive(Debug, Clone)]
pub struct Roughness {
    waves: Vec<Wave>,
}

/// SplitMix64: a tiny, well-known seeded generator, so a seed gives the same road everywhere.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(state: &mut u64) -> f64 {
    (splitmix64(state) >> 11) as f64 / (1u64 << 53) as f64
}

impl Roughness {
    /// `period_m`: the lap length of a circuit. Each wave's wavenumber along s is then rounded
    /// to a whole number of waves per lap, so the texture meets itself at the start/finish line
    /// (without it, the incommensurate waves left a height step of a few mm there, a bump every
    /// lap). The rounding moves a wavelength by at most half a wave per lap (< 0.5 % for 20 m
    /// waves on a 2 km lap) and leaves amplitudes and the RMS unchanged.
    pub fn new(
        seed: u64,
        rms_m: f64,
        wl_min_m: f64,
        wl_max_m: f64,
        components: u32,
        period_m: Option<f64>,
    ) -> Self {
        let mut st = seed;
        let n = components.max(1) as usize;
        let mut waves = Vec::with_capacity(n);
        for i in 0..n {
            let frac = if n == 1 {
                0.5
            } else {
                i as f64 / (n - 1) as f64
            };
            // Log-uniform wavelengths, jittered within their band.
            let jitter = (unit(&mut st) - 0.5) / n as f64;
            let wl = wl_min_m * (wl_max_m / wl_min_m).powf((frac + jitter).clamp(0.0, 1.0));
            let k = 2.0 * std::f64::consts::PI / wl;
            let dir = (unit(&mut st) - 0.5) * std::f64::consts::FRAC_PI_3; // ±30°
            let mut ks = k * dir.cos();
            if let Some(lap) = period_m {
                let turns = (ks * lap / std::f64::consts::TAU).round().max(1.0);
                ks = turns * std::f64::consts::TAU / lap;
            }
            waves.push(Wave {
                amplitude_m: wl, // ∝ wavelength, scaled below
                ks_radpm: ks,
                kd_radpm: k * dir.sin(),
                phase_rad: unit(&mut st) * 2.0 * std::f64::consts::PI,
            });
        }
        // RMS of a sum of independent sinusoids = sqrt(Σ a²/2).
        let rms_raw = (waves.iter().map(|w| w.amplitude_m.powi(2)).sum::<f64>() / 2.0).sqrt();
        for w in &mut waves {
            w.amplitude_m *= rms_m / rms_raw;
        }
        Roughness { waves }
    }

    /// Height, m, and its derivatives along s and d (m/m).
    #[inline]
    pub fn eval(&self, s_m: f64, d_m: f64) -> (f64, f64, f64) {
        let mut h = 0.0;
        let mut hs = 0.0;
        let mut hd = 0.0;
        for w in &self.waves {
            let arg = w.ks_radpm * s_m + w.kd_radpm * d_m + w.phase_rad;
            let (sn, cs) = arg.sin_cos();
            h += w.amplitude_m * sn;
            hs += w.amplitude_m * w.ks_radpm * cs;
            hd += w.amplitude_m * w.kd_radpm * cs;
        }
        (h, hs, hd)
    }
}

/// A raised kerb in the band just outside one track edge, over a range of lap distance.
/// Its surface rises linearly from the track edge (height 0) to `height_m` at the outer edge;
/// beyond it the ground is the road plane again (a step down, like a real raised kerb).
#[derive(Debug, Clone)]
pub struct Kerb {
    /// Start and end lap distance, m; on a circuit the range may wrap through s = 0.
    pub s_start_m: f64,
    pub s_end_m: f64,
    pub left: bool,
    pub right: bool,
    pub width_m: f64,
    pub height_m: f64,
}

impl Kerb {
    /// Whether lap distance `s_m` (m) lies in the kerb's range (which may wrap through 0).
    pub fn covers(&self, s_m: f64) -> bool {
        if self.s_start_m <= self.s_end_m {
            s_m >= self.s_start_m && s_m <= self.s_end_m
        } else {
            s_m >= self.s_start_m || s_m <= self.s_end_m
        }
    }

    /// If (s, d) is on this kerb: (height, dh/dd).
    #[inline]
    pub fn eval(&self, s_m: f64, d_m: f64, half_width_m: f64) -> Option<(f64, f64)> {
        let on_side = (d_m > 0.0 && self.left) || (d_m < 0.0 && self.right);
        if !on_side || !self.covers(s_m) {
            return None;
        }
        let u = (d_m.abs() - half_width_m) / self.width_m;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let slope = self.height_m / self.width_m * d_m.signum();
        Some((self.height_m * u, slope))
    }
}
