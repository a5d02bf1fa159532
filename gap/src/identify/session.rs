//! A measured session prepared for identification: its pieces (segments cut to at most
//! [`PIECE_S`], alternately training and held-out within each segment class), its gap channels
//! with their scales and noise levels, and the replay of any model options through it.
//!
//! **The gap** (README, "the gap measure"): over the held-out pieces, for each gap channel c
//! that both sides have ([`GAP_CHANNELS`]: steering torque, ay, yaw rate),
//! `g_c² = max(0, MSE_c − σ_c²) / scale_c²`, where MSE_c is the mean squared residual
//! (measured − simulated), σ_c² the measurement-noise variance estimated from the measured
//! channel itself (second differences, [`noise_variance`]) and scale_c the channel's RMS about
//! its session mean (at least its floor: [`crate::compare::channel_scale`], the same scale the
//! comparison uses). The gap is `sqrt(mean_c g_c²)`: the
//! disagreement beyond the sensors' noise, as a fraction of how much each channel moves,
//! weighting the three channels alike. 0 = the model explains everything but the noise.

use crate::replay::{replay, Drive, Mode, ReplayOptions};
use crate::segment::Segment;
use rigsim_physics::channels::Channels;
use rigsim_physics::measurement::{MeasurementChain, MeasurementOptions};
use rigsim_physics::{Model, Options, Setup};

/// The channels the gap is measured on.
pub const GAP_CHANNELS: &[&str] = &["steer_torque", "ay", "yaw_rate"];

/// Longest piece of a segment [s]: long segments are cut so that even a one-manoeuvre session
/// has training and held-out pieces of every kind.
pub const PIECE_S: f64 = 4.0;

/// Training or held-out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fold {
    Train,
    HeldOut,
}

/// One gap channel of the session.
#[derive(Debug, Clone)]
pub struct GapChannel {
    pub name: &'static str,
    pub scale: f64,
    /// Measurement-noise variance per fold (channel unit²).
    pub noise_var: [f64; 2],
}

/// The session as the identification sees it.
pub struct Session<'a> {
    pub measured: &'a Channels,
    /// The pieces replayed (segments cut to at most [`PIECE_S`]).
    pub pieces: Vec<Segment>,
    /// The fold of each piece.
    pub folds: Vec<Fold>,
    pub channels: Vec<GapChannel>,
    /// Grid step [s].
    pub dt: f64,
    /// Samples per fold.
    pub samples: [usize; 2],
    /// How the replay finds throttle and brake.
    pub drive: Drive,
}

fn fold_index(f: Fold) -> usize {
    match f {
        Fold::Train => 0,
        Fold::HeldOut => 1,
    }
}

/// Measurement-noise variance of `x` over `ranges`: white noise of variance σ² gives second
/// differences of variance 6σ², a smooth signal sampled fast next to none.
pub fn noise_variance(x: &[f64], ranges: &[(usize, usize)]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for &(a, b) in ranges {
        for i in a + 1..b {
            let d2 = x[i + 1] - 2.0 * x[i] + x[i - 1];
            s += d2 * d2;
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        s / (6.0 * n as f64)
    }
}

impl<'a> Session<'a> {
    /// Cut `segments` into pieces and assign folds: within each segment class, pieces alternate
    /// training, held-out, training, … in time order.
    pub fn new(measured: &'a Channels, segments: &[Segment]) -> anyhow::Result<Session<'a>> {
        let t = measured
            .column("t")
            .ok_or_else(|| anyhow::anyhow!("the session has no time channel 't'"))?;
        anyhow::ensure!(t.len() > 2, "the session has {} samples", t.len());
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        let per_piece = (PIECE_S / dt).round().max(2.0) as usize;
        let mut pieces = Vec::new();
        let mut folds = Vec::new();
        let mut count_per_class: Vec<(&'static str, usize)> = Vec::new();
        for seg in segments {
            let n = seg.last + 1 - seg.first;
            let k = n.div_ceil(per_piece).max(1);
            for j in 0..k {
                let first = seg.first + j * n / k;
                let last = seg.first + (j + 1) * n / k - 1;
                if last <= first + 2 {
                    continue;
                }
                let name = seg.kind.name();
                let c = match count_per_class.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, c)) => c,
                    None => {
                        count_per_class.push((name, 0));
                        &mut count_per_class.last_mut().unwrap().1
                    }
                };
                folds.push(if *c % 2 == 0 {
                    Fold::Train
                } else {
                    Fold::HeldOut
                });
                *c += 1;
                pieces.push(Segment {
                    first,
                    last,
                    start_s: t[first],
                    end_s: t[last],
                    ..seg.clone()
                });
            }
        }
        anyhow::ensure!(
            folds.contains(&Fold::HeldOut),
            "the session is too short to hold out a piece ({:.1} s): identification needs at least two pieces of up to {PIECE_S} s",
            t[t.len() - 1] - t[0]
        );
        let mut samples = [0usize; 2];
        for (p, f) in pieces.iter().zip(&folds) {
            samples[fold_index(*f)] += p.last + 1 - p.first;
        }
        let mut s = Session {
            measured,
            pieces,
            folds,
            channels: Vec::new(),
            dt,
            samples,
            drive: Drive::SpeedFollowing,
        };
        for name in GAP_CHANNELS {
            let Some(x) = measured.column(name) else {
                continue;
            };
            let scale = crate::compare::channel_scale(name, x);
            let noise_var = [Fold::Train, Fold::HeldOut].map(|f| noise_variance(x, &s.ranges(f)));
            s.channels.push(GapChannel {
                name,
                scale,
                noise_var,
            });
        }
        anyhow::ensure!(
            !s.channels.is_empty(),
            "the session has none of the gap channels {GAP_CHANNELS:?}"
        );
        Ok(s)
    }

    /// Sample ranges (inclusive) of the pieces in `fold`.
    pub fn ranges(&self, fold: Fold) -> Vec<(usize, usize)> {
        self.pieces
            .iter()
            .zip(&self.folds)
            .filter(|(_, f)| **f == fold)
            .map(|(p, _)| (p.first, p.last))
            .collect()
    }

    /// The measured session with its steering angle as the car saw it under `chain`: the
    /// replay prescribes the steering, so a steering sensor's gain and offset are undone
    /// (true = (measured − offset) / gain) before the model gets it.
    fn replay_inputs(&self, chain: &MeasurementOptions) -> Channels {
        let spec = chain.get("steer_angle");
        let mut m = self.measured.clone();
        if spec.gain != 1.0 || spec.offset != 0.0 {
            let col = m.index("steer_angle").expect("replay checks it");
            for v in m.column_mut(col) {
                *v = (*v - spec.offset) / spec.gain;
            }
        }
        m
    }

    /// The model with `options` replayed through every piece (truth: no sensor applied).
    pub fn replay_truth(&self, setup: &Setup, options: &Options) -> anyhow::Result<Channels> {
        let mut s = setup.clone();
        s.options = options.clone();
        let mut model = Model::new(s)?;
        let inputs = self.replay_inputs(&options.measurement);
        let o = ReplayOptions {
            mode: Mode::PerSegment,
            drive: self.drive,
            ..ReplayOptions::default()
        };
        Ok(replay(&mut model, &inputs, Some(&self.pieces), &o)?.channels)
    }

    /// The simulated channels as the sensors of `chain` would log them, piece by piece,
    /// without their noise (noise is not what a model predicts). The steering angle is an input
    /// and is left as the model had it.
    pub fn measure(&self, truth: &Channels, chain: &MeasurementOptions) -> Channels {
        let mut quiet = chain.clone();
        quiet.channels.retain(|(n, _)| n != "steer_angle");
        for (_, spec) in &mut quiet.channels {
            spec.noise_sd = 0.0;
        }
        if quiet.is_ideal() {
            return truth.clone();
        }
        let names = truth.names();
        let cols: Vec<&[f64]> = names.iter().map(|n| truth.column(n).unwrap()).collect();
        let mut rows: Vec<Vec<f64>> = (0..truth.len())
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect();
        for p in &self.pieces {
            let mut chain = MeasurementChain::new(&quiet, names, self.dt, 0);
            for row in &mut rows[p.first..=p.last] {
                chain.apply_row(row);
            }
        }
        let mut out = Channels::new(
            &names
                .iter()
                .zip(truth.units())
                .map(|(n, u)| (n.as_str(), u.as_str()))
                .collect::<Vec<_>>(),
        );
        for row in &rows {
            out.push_row(row);
        }
        out
    }

    /// The normalised residual of `simulated` over `fold`: per gap channel and sample
    /// (measured − simulated) / (scale · √samples), so its sum of squares is the sum over
    /// channels of MSE_c / scale_c².
    pub fn residual(&self, simulated: &Channels, fold: Fold) -> Vec<f64> {
        let ranges = self.ranges(fold);
        let n = self.samples[fold_index(fold)].max(1) as f64;
        let mut r = Vec::new();
        for c in &self.channels {
            let (m, s) = (
                self.measured.column(c.name).unwrap(),
                simulated
                    .column(c.name)
                    .expect("the replay writes every gap channel"),
            );
            let k = 1.0 / (c.scale * n.sqrt());
            for &(a, b) in &ranges {
                r.extend((a..=b).map(|i| (m[i] - s[i]) * k));
            }
        }
        r
    }

    /// Per gap channel, the noise-corrected normalised gap g_c over `fold` (module docs).
    pub fn channel_gaps(&self, simulated: &Channels, fold: Fold) -> Vec<(&'static str, f64)> {
        let ranges = self.ranges(fold);
        let n = self.samples[fold_index(fold)].max(1) as f64;
        self.channels
            .iter()
            .map(|c| {
                let (m, s) = (
                    self.measured.column(c.name).unwrap(),
                    simulated.column(c.name).unwrap(),
                );
                let mse: f64 = ranges
                    .iter()
                    .flat_map(|&(a, b)| (a..=b).map(|i| (m[i] - s[i]).powi(2)))
                    .sum::<f64>()
                    / n;
                let excess = (mse - c.noise_var[fold_index(fold)]).max(0.0);
                (c.name, excess.sqrt() / c.scale)
            })
            .collect()
    }

    /// The gap of `simulated` over `fold` (module docs).
    pub fn gap(&self, simulated: &Channels, fold: Fold) -> f64 {
        let g = self.channel_gaps(simulated, fold);
        (g.iter().map(|(_, v)| v * v).sum::<f64>() / g.len() as f64).sqrt()
    }

    /// The gap from a residual vector of [`Session::residual`] (same fold): its sum of squares
    /// less the noise, per channel.
    pub fn gap_of_residual(&self, r: &[f64], fold: Fold) -> f64 {
        let per = r.len() / self.channels.len();
        let mut total = 0.0;
        for (k, c) in self.channels.iter().enumerate() {
            let ss: f64 = r[k * per..(k + 1) * per].iter().map(|v| v * v).sum();
            let noise = c.noise_var[fold_index(fold)] / (c.scale * c.scale);
            total += (ss - noise).max(0.0);
        }
        (total / self.channels.len() as f64).sqrt()
    }
}
