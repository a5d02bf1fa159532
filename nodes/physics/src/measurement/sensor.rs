//! One measured channel's sensor and acquisition chain, sample by sample (streaming, allocation
//! only at construction).
//!
//! Stages, in this order (a sensor, its wiring, then the logger's converter):
//! 1. gain and offset: `g·x + b`;
//! 2. pure delay (transport delay, e.g. a CAN bus), fractional: linear interpolation between the
//!    two input samples either side of `t − delay`;
//! 3. first-order lag with time constant τ (the sensor's own bandwidth), exact discretisation
//!    `y += (1 − e^(−dt/τ))·(x − y)`;
//! 4. anti-alias filter, only when the channel's sample rate is below the input rate: a
//!    2nd-order Butterworth low-pass at [`ANTI_ALIAS_FRACTION`] × sample rate (bilinear
//!    transform, unit DC gain);
//! 5. sampling at the channel's rate, held between samples (how a logger's slower channel looks on
//!    a faster export grid); sample instants `k / sample_rate` from the first input sample;
//! 6. white Gaussian noise (standard deviation σ, seeded, one draw per new sample);
//! 7. clip to ±limit (a sensor's range or a motor's limit);
//! 8. quantisation to a step q: `q·round(y/q)`.
//!
//! Every stage with its neutral value (gain 1, offset 0, delay 0, τ 0, no sample rate, σ 0, no
//! clip, q 0) passes the value through unchanged, bit for bit. The first input primes the delay,
//! lag and filter states (the chain starts settled, with no start-up transient).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Anti-alias cut-off as a fraction of the channel's sample rate (assumed: a 2nd-order filter
/// attenuates by about 12 dB at twice its cut-off, so 0.25·fs puts the Nyquist frequency there).
pub const ANTI_ALIAS_FRACTION: f64 = 0.25;

/// What one channel's chain does, in the channel's own unit (the unit of the value it is fed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSpec {
    pub gain: f64,
    pub offset: f64,
    /// Pure delay [s].
    pub delay_s: f64,
    /// First-order lag time constant [s].
    pub lag_s: f64,
    /// Sample rate [Hz]; `None`: every input sample is a sample.
    pub sample_hz: Option<f64>,
    /// Noise standard deviation.
    pub noise_sd: f64,
    /// Symmetric range limit; `None`: unlimited.
    pub clip: Option<f64>,
    /// Quantisation step; 0: none.
    pub quantum: f64,
}

impl SensorSpec {
    /// The ideal sensor: the value itself.
    pub const IDEAL: SensorSpec = SensorSpec {
        gain: 1.0,
        offset: 0.0,
        delay_s: 0.0,
        lag_s: 0.0,
        sample_hz: None,
        noise_sd: 0.0,
        clip: None,
        quantum: 0.0,
    };

    /// Whether every stage is neutral.
    pub fn is_ideal(&self) -> bool {
        *self == SensorSpec::IDEAL
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec::IDEAL
    }
}

/// 2nd-order low-pass, direct form II transposed (also the disagreement workflow's zero-phase
/// steering pre-filter, run forwards and backwards).
#[derive(Debug, Clone)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    /// Butterworth (Q = 1/√2) at `fc` for samples every `dt` (RBJ cookbook low-pass).
    pub fn butterworth(fc: f64, dt: f64) -> Biquad {
        let w0 = 2.0 * std::f64::consts::PI * fc * dt;
        let (sw, cw) = w0.sin_cos();
        let alpha = sw / std::f64::consts::SQRT_2;
        let a0 = 1.0 + alpha;
        Biquad {
            b: [
                (1.0 - cw) / 2.0 / a0,
                (1.0 - cw) / a0,
                (1.0 - cw) / 2.0 / a0,
            ],
            a: [-2.0 * cw / a0, (1.0 - alpha) / a0],
            z: [0.0; 2],
        }
    }
    /// Settle the state on a constant input `x` (output `x`: unit DC gain).
    pub fn prime(&mut self, x: f64) {
        self.z[1] = (self.b[2] - self.a[1]) * x;
        self.z[0] = (self.b[1] - self.a[0]) * x + self.z[1];
    }
    pub fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// One channel's chain with its state.
#[derive(Debug, Clone)]
pub struct Sensor {
    spec: SensorSpec,
    dt: f64,
    /// Past inputs after gain/offset, newest at `head`.
    history: Vec<f64>,
    head: usize,
    /// Delay in input samples (whole part, fraction).
    delay_whole: usize,
    delay_frac: f64,
    lag_k: f64,
    lag_y: f64,
    filter: Option<Biquad>,
    /// Input samples seen; the time of the next sample instant [s].
    n: u64,
    next_sample_k: u64,
    held: f64,
    rng: ChaCha8Rng,
    noise: Option<Normal<f64>>,
}

impl Sensor {
    /// A chain fed every `dt` seconds; `seed` makes its noise repeatable.
    pub fn new(spec: SensorSpec, dt: f64, seed: u64) -> Sensor {
        let d = (spec.delay_s / dt).max(0.0);
        let delay_whole = d.floor() as usize;
        let lag_k = if spec.lag_s > 0.0 {
            1.0 - (-dt / spec.lag_s).exp()
        } else {
            1.0
        };
        let filter = match spec.sample_hz {
            Some(fs) if fs * dt < 1.0 => Some(Biquad::butterworth(ANTI_ALIAS_FRACTION * fs, dt)),
            _ => None,
        };
        Sensor {
            spec,
            dt,
            history: vec![0.0; delay_whole + 2],
            head: 0,
            delay_whole,
            delay_frac: d - delay_whole as f64,
            lag_k,
            lag_y: 0.0,
            filter,
            n: 0,
            next_sample_k: 0,
            held: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise: (spec.noise_sd > 0.0).then(|| Normal::new(0.0, spec.noise_sd).unwrap()),
        }
    }

    /// The measured value for the true value `x` of this input sample.
    pub fn step(&mut self, x: f64) -> f64 {
        let s = &self.spec;
        let v = s.gain * x + s.offset;
        if self.n == 0 {
            self.history.iter_mut().for_each(|h| *h = v);
            self.lag_y = v;
            if let Some(f) = &mut self.filter {
                f.prime(v);
            }
        }
        // 2. delay
        let len = self.history.len();
        self.head = (self.head + 1) % len;
        self.history[self.head] = v;
        let at = |k: usize| self.history[(self.head + len - k) % len];
        let delayed = if self.delay_frac == 0.0 {
            at(self.delay_whole)
        } else {
            at(self.delay_whole) * (1.0 - self.delay_frac)
                + at(self.delay_whole + 1) * self.delay_frac
        };
        // 3. lag
        self.lag_y += self.lag_k * (delayed - self.lag_y);
        let lagged = if s.lag_s > 0.0 { self.lag_y } else { delayed };
        // 4. anti-alias
        let filtered = match &mut self.filter {
            Some(f) => f.step(lagged),
            None => lagged,
        };
        // 5. sampling: a new sample when this input's time reaches the next sample instant
        let k = self.n;
        self.n += 1;
        let new_sample = match s.sample_hz {
            Some(fs) if fs * self.dt < 1.0 => {
                let due = (self.next_sample_k as f64 / fs) <= (k as f64 * self.dt) + 1e-9 * self.dt;
                if due {
                    self.next_sample_k += 1;
                }
                due
            }
            _ => true,
        };
        if new_sample {
            // 6.–8. noise, clip, quantisation
            let mut y = filtered;
            if let Some(n) = &self.noise {
                y += n.sample(&mut self.rng);
            }
            if let Some(c) = s.clip {
                y = y.clamp(-c, c);
            }
            if s.quantum > 0.0 {
                y = s.quantum * (y / s.quantum).round();
            }
            self.held = y;
        }
        self.held
    }
}
