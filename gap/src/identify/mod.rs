//! Name the missing effect (issue 19 §2): given a measured session and the model, which effect
//! of the library ([`effects`]) the model is missing, with its fitted parameter, and how much of
//! the gap ([`session`]) it closes on held-out data — or that nothing is missing (`none`), or
//! that nothing the library knows explains what is (`unexplained`).
//!
//! The steps:
//! 1. **Pieces and folds**: the session's segments, cut to ≤ 4 s, alternate training and
//!    held-out within each segment class ([`session::Session`]).
//! 2. **Baseline**: the start options replayed through every piece (per-segment replay on the
//!    measured pedals with a speed trim, or following the measured speed when the session has
//!    no pedals), through their measurement chain: the gap before.
//! 3. **Screening**: each candidate's parameter moved by its probe step from its start: one
//!    replay for physics candidates (none for sensor ones). The one-sided difference is the
//!    residual's sensitivity; the Gauss–Newton prediction `(jᵀr)²/jᵀj` of how much of the
//!    training sum of squares it could remove ranks them. Those that could remove at least
//!    [`SCREEN_MIN`] of it are fitted.
//! 4. **Fit**: bounded Levenberg–Marquardt with Broyden updates ([`fit`]) on the training
//!    pieces, in parallel over candidates (rayon).
//! 5. **Score**: each fitted candidate's gap on the held-out pieces and an information
//!    criterion `AIC = n_eff·ln(SSE_heldout) + 2k` (n_eff: held-out time × [`EFFECTIVE_HZ`],
//!    k parameters; SSE as [`session::Session::residual`]), ranked by it.
//! 6. **Pairs**: only when no single candidate explains the gap, the best three in pairs.
//! 7. **Verdict** ([`Verdict`]): a candidate *explains* the gap when it shrinks the held-out
//!    gap by at least [`EXPLAIN_SHRINK`] and [`EXPLAIN_DROP`] and lowers the criterion by
//!    [`CRITERION_MARGIN`]. The best explaining one (by criterion) is the `effect` unless
//!    another single candidate's criterion is within [`CRITERION_MARGIN`] of it (`ambiguous`,
//!    both named). Nothing explains it: `none` when the gap before is below [`NOISE_GAP`] and
//!    the residual passes the whiteness and independence checks ([`residual_tests`]), else
//!    `unexplained`, with the largest entries of the disagreement map as where. Whatever the
//!    lateral channels say, a chosen model (or the start model for `none`) that needs other
//!    pedals than the car had to hold the measured speed ([`pedal_check`]) lacks a force
//!    along the car that no candidate has: `unexplained`, with the candidate that came
//!    closest named as such. And an `effect` (or the best of `ambiguous`) must leave a
//!    residual that is not structured ([`residual_tests::ResidualCheck::structured`]: more
//!    than half the autocorrelation lags outside the band): one that shrinks the gap but leaves a response of
//!    its own only mimics an effect the library lacks: `unexplained`, closest named.

pub mod effects;
pub mod fit;
pub mod options_file;
pub mod pedal_check;
pub mod residual_tests;
pub mod session;

use crate::compare::{compare, CompareOptions};
use crate::segment::{segment, SegmentOptions};
use effects::{library, Candidate, Setting, SplitContext};
use fit::{minimise, predicted_reduction, Point};
use pedal_check::{pedal_check, PedalCheck};
use rayon::prelude::*;
use residual_tests::ResidualCheck;
use rigsim_physics::channels::Channels;
use rigsim_physics::{Options, Setup};
use serde::Serialize;
use session::{Fold, Session};

/// A candidate is fitted when screening predicts it removes at least this share of the
/// training sum of squares (beyond the noise) [-].
pub const SCREEN_MIN: f64 = 0.05;
/// Held-out samples per second counted as independent in the criterion (assumed: residuals
/// of a car's responses are correlated over ~0.1 s).
pub const EFFECTIVE_HZ: f64 = 10.0;
/// A candidate explains the gap when it shrinks the held-out gap by at least this share …
pub const EXPLAIN_SHRINK: f64 = 0.5;
/// … by at least this much in absolute terms (gap units: fraction of the channels' scale), so
/// a model that is already right within the replay's own error is not "corrected" by fitting
/// that error …
pub const EXPLAIN_DROP: f64 = 0.01;
/// … leaves no more than this share of the gap (or no more than [`NOISE_GAP`]), so an effect
/// that only resembles the missing one (a gain for a clip) is not named for half a fit …
pub const REMAINDER_SHARE: f64 = 0.3;
/// … and lowers the criterion by at least this much against the start model. It is also the
/// margin by which the best must beat the runner-up to be named alone: Burnham & Anderson's
/// rule of thumb, a criterion difference above 10 leaves the other model essentially no
/// support; below it two candidates explain the data about equally (`ambiguous`).
pub const CRITERION_MARGIN: f64 = 10.0;
/// A held-out gap below this is within what the replay itself reproduces on an unchanged model
/// (its floor: 0.3–0.6 % on laps logged at 200 Hz through realistic sensors, README) [-].
pub const NOISE_GAP: f64 = 0.02;
/// A fit stops when its step is below this share of each parameter's bound range (0.1 %: a
/// grip scale to ±0.001, a column friction to ±0.006 N·m). `rigsim bench gap` (10 minutes
/// at 200 Hz, every candidate): 41 replays, 60.3 s at 1e-4; 31 replays, 45.6 s at 1e-3.
pub const FIT_TOL: f64 = 1e-3;
/// Evaluations per fit: replays for physics candidates, cheap sensor evaluations.
pub const MAX_EVALS_REPLAY: usize = 6;
pub const MAX_EVALS_SENSOR: usize = 25;

/// The verdict of an identification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// One candidate explains the gap.
    Effect,
    /// Two or more explain it about equally.
    Ambiguous,
    /// The residual is consistent with noise and no candidate improves on it.
    None,
    /// A gap remains that no candidate explains.
    Unexplained,
}

/// One scored candidate (or pair).
#[derive(Debug, Clone, Serialize)]
pub struct Scored {
    pub name: String,
    /// Parameter name → fitted value (in the candidate's unit).
    pub parameters: Vec<(String, f64)>,
    /// Screening: predicted share of the training sum of squares it could remove.
    pub screening: f64,
    pub fitted: bool,
    pub heldout_gap: f64,
    /// 1 − heldout_gap / gap_before.
    pub shrink: f64,
    pub criterion: f64,
    /// Per gap channel, held-out gap after the fit.
    pub channel_gaps: Vec<(String, f64)>,
    /// Replays or evaluations spent on it.
    pub evaluations: usize,
    /// Options-file keys it sets.
    #[serde(skip)]
    pub settings: Vec<Setting>,
    #[serde(skip)]
    pub simulated: Option<Channels>,
}

/// What a [`Where`] entry is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WhereKind {
    /// A gap channel (largest held-out gap first): `size` its held-out gap, `class` and
    /// `signature` the segment class and kind of its largest disagreement-map entry (both
    /// empty when the map has no entry for it).
    Gap,
    /// The pedal check failed ([`pedal_check`]): `channel` is `throttle`, `size` the mean trim
    /// as a fraction of full throttle, `signature` it in words.
    Pedals,
    /// The best candidate (`class`) shrank the gap but left this channel's residual structured
    /// ([`ResidualCheck::structured`]): `size` the channel's held-out gap after it,
    /// `signature` the lags outside the band.
    Structured,
    /// The gap is within the replay's floor but this channel's residual fails the noise
    /// checks: `size` its held-out gap, `signature` the lags outside the band.
    Residual,
}

/// Where an unexplained gap is: a failed pedal check first, then channels a rejected
/// candidate left structured, then (for a gap within the floor) the channels whose residual
/// is not noise, then the gap channels.
#[derive(Debug, Clone, Serialize)]
pub struct Where {
    pub kind: WhereKind,
    pub channel: String,
    pub class: String,
    pub signature: String,
    pub size: f64,
}

impl Where {
    /// In words, as the CLI and the report say it.
    pub fn describe(&self) -> String {
        match self.kind {
            WhereKind::Pedals => format!("along the car: {}", self.signature),
            WhereKind::Structured => format!(
                "{} after {}: its residual is still structured, {}, so {} only mimics part \
                 of an effect the library does not have (gap after {:.3})",
                self.channel, self.class, self.signature, self.class, self.size
            ),
            WhereKind::Residual => format!(
                "{}: a held-out gap of only {:.3}, but a residual that is not noise ({}): a \
                 small effect that no candidate explains",
                self.channel, self.size, self.signature
            ),
            WhereKind::Gap if self.class.is_empty() => format!(
                "{}, held-out gap {:.3}, of none of the disagreement map's kinds (not an \
                 offset, gain, lag, phase, speed, load or saturation)",
                self.channel, self.size
            ),
            WhereKind::Gap => format!(
                "{}, held-out gap {:.3}, largest in {} segments, as a {} disagreement",
                self.channel, self.size, self.class, self.signature
            ),
        }
    }
}

/// The whole identification.
#[derive(Debug, Clone, Serialize)]
pub struct Identification {
    pub verdict: Verdict,
    pub effect: Option<String>,
    pub parameters: Vec<(String, f64)>,
    pub alternatives: Vec<String>,
    pub gap_before: f64,
    pub gap_after: f64,
    pub gap_shrink: f64,
    /// Per gap channel, held-out gap before.
    pub channel_gaps_before: Vec<(String, f64)>,
    /// Ranked by criterion (best first).
    pub candidates: Vec<Scored>,
    /// For `ambiguous`: what would separate the alternatives.
    pub separate_by: Option<String>,
    /// For `unexplained`: where the gap is ([`Where`]: a failed pedal check, channels a
    /// rejected candidate left structured, residuals that are not noise, the gap channels).
    pub unexplained_where: Vec<Where>,
    /// The residual checks of the chosen model (the best alternative for `ambiguous`; the
    /// start model when nothing was added or a candidate was rejected).
    pub residual_checks: Vec<ResidualCheck>,
    /// The pedal check ([`pedal_check`]) of the chosen model (the best of the alternatives,
    /// or the start model); `None` when the session is not replayed on its pedals.
    pub pedals: Option<PedalCheck>,
    /// For `unexplained`: the candidate that came closest (the one rejected by the pedal or
    /// structure check, else the best fitted by criterion), if any.
    pub closest: Option<String>,
    /// Training / held-out pieces and seconds.
    pub pieces: [usize; 2],
    pub seconds: [f64; 2],
    /// Replays run.
    pub replays: usize,
    #[serde(skip)]
    pub simulated_before: Channels,
    #[serde(skip)]
    pub simulated_after: Option<Channels>,
}

/// What one evaluation gives: held-out residual and the simulated channels.
#[derive(Clone)]
struct Extra {
    heldout: Vec<f64>,
    simulated: Channels,
}

struct Evaluator<'a> {
    setup: &'a Setup,
    session: &'a Session<'a>,
    ctx: SplitContext,
    baseline_truth: &'a Channels,
}

impl Evaluator<'_> {
    /// The options with `cands` set to `p` (one parameter each).
    fn options(&self, cands: &[&Candidate], p: &[f64]) -> (Options, Vec<Setting>) {
        effects::with_candidates(&self.setup.options, &self.ctx, cands, p)
    }

    fn evaluate(&self, cands: &[&Candidate], p: &[f64]) -> anyhow::Result<(Vec<f64>, Extra)> {
        let (o, _) = self.options(cands, p);
        let truth = if cands.iter().any(|c| c.replay) {
            self.session.replay_truth(self.setup, &o)?
        } else {
            self.baseline_truth.clone()
        };
        let simulated = self.session.measure(&truth, &o.measurement);
        Ok((
            self.session.residual(&simulated, Fold::Train),
            Extra {
                heldout: self.session.residual(&simulated, Fold::HeldOut),
                simulated,
            },
        ))
    }
}

/// Settings of an identification.
#[derive(Clone, Default)]
pub struct IdentifyOptions {
    pub segments: SegmentOptions,
    /// How the replay drives; `None`: on the measured pedals with a speed trim when the
    /// session has throttle and brake pressure, else following the measured speed.
    pub drive: Option<crate::replay::Drive>,
    /// Candidates to consider (names); empty = the whole library.
    pub only: Vec<String>,
    /// Called after each fitted candidate with (done, total) — for a progress bar.
    pub progress: Option<std::sync::Arc<dyn Fn(usize, usize) + Send + Sync>>,
}

fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Identify the effect missing from `setup` (its options are the start) in `measured`.
pub fn identify(
    measured: &Channels,
    setup: &Setup,
    o: &IdentifyOptions,
) -> anyhow::Result<Identification> {
    let segs = segment(measured, &o.segments)?;
    let mut session = Session::new(measured, &segs)?;
    // the measured pedals when the session has them (the same slips and load transfer as the
    // car had), else speed following
    session.drive = o.drive.unwrap_or(
        if measured.column("throttle").is_some() && measured.column("brake_pressure").is_some() {
            crate::replay::Drive::TrimmedPedals
        } else {
            crate::replay::Drive::SpeedFollowing
        },
    );
    let truth0 = session.replay_truth(setup, &setup.options)?;
    let sim0 = session.measure(&truth0, &setup.options.measurement);
    let r0 = session.residual(&sim0, Fold::Train);
    let h0 = session.residual(&sim0, Fold::HeldOut);
    let gap_before = session.gap_of_residual(&h0, Fold::HeldOut);
    let n_eff = |fold: Fold| {
        let s: f64 = session
            .ranges(fold)
            .iter()
            .map(|&(a, b)| (b + 1 - a) as f64 * session.dt)
            .sum();
        (s * EFFECTIVE_HZ).max(1.0)
    };
    let n_held = n_eff(Fold::HeldOut);
    let aic = |sse: f64, k: usize| n_held * sse.max(1e-300).ln() + 2.0 * k as f64;
    let ev = Evaluator {
        setup,
        session: &session,
        ctx: SplitContext::of(setup),
        baseline_truth: &truth0,
    };
    let lib: Vec<Candidate> = library()
        .into_iter()
        .filter(|c| o.only.is_empty() || o.only.iter().any(|n| n == c.name))
        .collect();
    // the training SSE beyond the noise: what a candidate could remove
    let noise_train: f64 = session
        .channels
        .iter()
        .map(|c| c.noise_var[0] / (c.scale * c.scale))
        .sum();
    let removable = (sse(&r0) - noise_train).max(1e-12);

    // 3. screening (parallel): from the start (or a first guess from the data), one probe step
    type Screened = (f64, Vec<f64>, Point<Extra>, Point<Extra>, usize);
    let start_extra = Extra {
        heldout: h0.clone(),
        simulated: sim0.clone(),
    };
    let screened: Vec<anyhow::Result<Screened>> = lib
        .par_iter()
        .map(|c| {
            let p_opt = (c.start)(&setup.options, &ev.ctx);
            let guess = c
                .first_guess
                .and_then(|g| g(measured))
                .map(|g| g.clamp(c.bounds.0, c.bounds.1));
            let mut replays = 0;
            let (p0, start) = match guess {
                Some(g) if g != p_opt => {
                    let (r, extra) = ev.evaluate(&[c], &[g])?;
                    replays += usize::from(c.replay);
                    (g, Point::new(vec![g], r, extra))
                }
                _ => (
                    p_opt,
                    Point::new(vec![p_opt], r0.clone(), start_extra.clone()),
                ),
            };
            let mut p1 = (p0 + c.probe).clamp(c.bounds.0, c.bounds.1);
            if p1 == p0 {
                p1 = (p0 - c.probe).clamp(c.bounds.0, c.bounds.1);
            }
            let (r1, extra) = ev.evaluate(&[c], &[p1])?;
            replays += usize::from(c.replay);
            let j: Vec<f64> = r1
                .iter()
                .zip(&start.r)
                .map(|(a, b)| (a - b) / (p1 - p0))
                .collect();
            // what the start point already removed counts too (a first guess)
            let pred =
                (predicted_reduction(&j, &start.r) + (sse(&r0) - start.sse).max(0.0)) / removable;
            Ok((pred, j, start, Point::new(vec![p1], r1, extra), replays))
        })
        .collect();
    let screened: Vec<Screened> = screened.into_iter().collect::<anyhow::Result<_>>()?;
    let mut replays = 1 + screened.iter().map(|s| s.4).sum::<usize>();

    // 4. fit (parallel) those that pass screening
    let total = lib.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let fitted: Vec<anyhow::Result<Scored>> = lib
        .par_iter()
        .zip(&screened)
        .map(|(c, (pred, j, start, probe_point, first))| {
            let mut best = start.clone();
            let mut evals = *first;
            let fitted = *pred >= SCREEN_MIN;
            if fitted {
                let max = if c.replay {
                    MAX_EVALS_REPLAY
                } else {
                    MAX_EVALS_SENSOR
                };
                let (b, n) = minimise(
                    |p| ev.evaluate(&[c], p),
                    best.clone(),
                    vec![j.clone()],
                    &[c.bounds],
                    max,
                    FIT_TOL,
                )?;
                best = b;
                evals += n;
            }
            if probe_point.sse < best.sse {
                best = probe_point.clone();
            }
            let (_, settings) = ev.options(&[c], &best.p);
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if let Some(f) = &o.progress {
                f(d, total);
            }
            let heldout_gap = session.gap_of_residual(&best.extra.heldout, Fold::HeldOut);
            Ok(Scored {
                name: c.name.to_string(),
                parameters: vec![(c.parameter.to_string(), best.p[0])],
                screening: *pred,
                fitted,
                heldout_gap,
                shrink: 1.0 - heldout_gap / gap_before.max(1e-12),
                criterion: aic(sse(&best.extra.heldout), 1),
                channel_gaps: own(session.channel_gaps(&best.extra.simulated, Fold::HeldOut)),
                evaluations: evals,
                settings,
                simulated: Some(best.extra.simulated),
            })
        })
        .collect();
    let mut scored: Vec<Scored> = fitted.into_iter().collect::<anyhow::Result<_>>()?;
    replays += scored
        .iter()
        .zip(&lib)
        .zip(&screened)
        .filter(|((_, c), _)| c.replay)
        .map(|((s, _), sc)| s.evaluations.saturating_sub(sc.4))
        .sum::<usize>();
    scored.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));

    // 6. pairs, only when no single candidate explains the gap
    let explains = |s: &Scored| {
        s.shrink >= EXPLAIN_SHRINK
            && gap_before - s.heldout_gap >= EXPLAIN_DROP
            && s.heldout_gap <= NOISE_GAP.max(REMAINDER_SHARE * gap_before)
            && s.criterion < aic(sse(&h0), 0) - CRITERION_MARGIN
    };
    if !scored.iter().any(explains) && gap_before >= NOISE_GAP {
        let mut top: Vec<&Scored> = scored.iter().filter(|s| s.fitted).collect();
        top.sort_by(|a, b| a.heldout_gap.total_cmp(&b.heldout_gap));
        top.truncate(3);
        let names: Vec<String> = top.iter().map(|s| s.name.clone()).collect();
        let mut pairs = Vec::new();
        for i in 0..names.len() {
            for k in i + 1..names.len() {
                pairs.push((names[i].clone(), names[k].clone()));
            }
        }
        let pair_results: Vec<anyhow::Result<(Scored, usize)>> = pairs
            .par_iter()
            .map(|(a, b)| {
                let ia = lib.iter().position(|c| c.name == a).unwrap();
                let ib = lib.iter().position(|c| c.name == b).unwrap();
                let (ca, cb) = (&lib[ia], &lib[ib]);
                // each from where its screening started (its first guess, if it had one)
                let p0 = vec![screened[ia].2.p[0], screened[ib].2.p[0]];
                let (r, extra) = ev.evaluate(&[ca, cb], &p0)?;
                let start = Point::new(p0, r, extra);
                let max = if ca.replay || cb.replay {
                    2 * MAX_EVALS_REPLAY
                } else {
                    MAX_EVALS_SENSOR
                };
                let (best, n) = minimise(
                    |p| ev.evaluate(&[ca, cb], p),
                    start,
                    vec![screened[ia].1.clone(), screened[ib].1.clone()],
                    &[ca.bounds, cb.bounds],
                    max,
                    FIT_TOL,
                )?;
                let (_, settings) = ev.options(&[ca, cb], &best.p);
                let heldout_gap = session.gap_of_residual(&best.extra.heldout, Fold::HeldOut);
                let replays = if ca.replay || cb.replay { n + 1 } else { 0 };
                Ok((
                    Scored {
                        name: format!("{a}+{b}"),
                        parameters: vec![
                            (format!("{a}.{}", ca.parameter), best.p[0]),
                            (format!("{b}.{}", cb.parameter), best.p[1]),
                        ],
                        screening: 0.0,
                        fitted: true,
                        heldout_gap,
                        shrink: 1.0 - heldout_gap / gap_before.max(1e-12),
                        criterion: aic(sse(&best.extra.heldout), 2),
                        channel_gaps: own(
                            session.channel_gaps(&best.extra.simulated, Fold::HeldOut)
                        ),
                        evaluations: n,
                        settings,
                        simulated: Some(best.extra.simulated),
                    },
                    replays,
                ))
            })
            .collect();
        for r in pair_results {
            let (s, n) = r?;
            replays += n;
            scored.push(s);
        }
        scored.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
    }

    // 7. verdict
    // ranked by the criterion (`scored` is sorted by it)
    let explaining: Vec<&Scored> = scored.iter().filter(|s| explains(s)).collect();
    let (verdict, chosen, alternatives) = match choose(&explaining, |s| (&s.name, s.criterion)) {
        Some(v) => v,
        None => (
            if gap_before < NOISE_GAP {
                Verdict::None
            } else {
                Verdict::Unexplained
            },
            None,
            Vec::new(),
        ),
    };
    // the model the verdict rests on: the chosen effect, the best of the alternatives, or the
    // start model
    let verdict_model = chosen.or(explaining.first().copied());
    let model_sim = verdict_model
        .and_then(|c| c.simulated.as_ref())
        .unwrap_or(&sim0);
    let model_checks = residual_checks(&session, model_sim);
    // a model that needs other pedals than the car had to hold its speed lacks a force along
    // the car that no candidate has: nothing known explains the session, whatever the lateral
    // channels say
    let pedals = pedal_check(&session, model_sim);
    let pedals_fail = pedals.as_ref().is_some_and(|p| !p.consistent);
    // an added effect must leave a residual that is not structured: one that shrinks the gap
    // but leaves a response it does not have only mimics the missing effect
    let structured: Vec<&ResidualCheck> = match verdict_model {
        Some(_) => model_checks.iter().filter(|c| c.structured()).collect(),
        None => Vec::new(),
    };
    let verdict = match verdict {
        _ if pedals_fail => Verdict::Unexplained,
        Verdict::Effect | Verdict::Ambiguous if !structured.is_empty() => Verdict::Unexplained,
        // `none` also needs the residual to look like noise
        Verdict::None if !model_checks.iter().all(|c| c.white && c.independent) => {
            Verdict::Unexplained
        }
        v => v,
    };
    let rejected = if verdict == Verdict::Unexplained {
        verdict_model
    } else {
        None
    };
    let (chosen, alternatives) = if verdict == Verdict::Unexplained {
        (None, Vec::new())
    } else {
        (chosen, alternatives)
    };
    // the checks of what is reported: the start model when a candidate was rejected
    let checks = match rejected {
        Some(_) => residual_checks(&session, &sim0),
        None => model_checks.clone(),
    };
    let closest = (verdict == Verdict::Unexplained)
        .then(|| {
            rejected
                .or(scored.iter().find(|s| s.fitted))
                .map(|s| s.name.clone())
        })
        .flatten();
    let separate_by = (verdict == Verdict::Ambiguous).then(|| separating(&scored, &alternatives));
    // where: the gap channels by their held-out gap, each with its largest entry of the
    // disagreement map (the segment class and kind of disagreement)
    let channel_gaps_before = session.channel_gaps(&sim0, Fold::HeldOut);
    let unexplained_where = if verdict == Verdict::Unexplained {
        let cmp = compare(measured, &sim0, &segs, &CompareOptions::default());
        let mut by_gap = channel_gaps_before.clone();
        by_gap.sort_by(|a, b| b.1.total_cmp(&a.1));
        let along = pedals.iter().filter(|p| !p.consistent).map(|p| Where {
            kind: WhereKind::Pedals,
            channel: "throttle".into(),
            class: "off the brake".into(),
            signature: p.describe(),
            size: p.trim_pct.abs() / 100.0,
        });
        // a gap within the replay's floor, but a residual that is not noise: the checks say
        // where (the gap channels below would not: they are too small to list)
        let small = rejected.is_none() && !pedals_fail && gap_before < NOISE_GAP;
        let not_noise = checks
            .iter()
            .filter(move |c| small && !(c.white && c.independent))
            .map(|c| Where {
                kind: WhereKind::Residual,
                channel: c.channel.clone(),
                class: String::new(),
                signature: format!(
                    "{} of {} autocorrelation lags and {} of {} input cross-correlation lags \
                     outside the 99 % band",
                    c.autocorrelation_outside,
                    residual_tests::LAGS,
                    c.cross_correlation_outside,
                    2 * residual_tests::LAGS + 1
                ),
                size: channel_gaps_before
                    .iter()
                    .find(|(n, _)| *n == c.channel)
                    .map_or(0.0, |g| g.1),
            });
        let mimic = rejected.into_iter().flat_map(|r| {
            structured
                .iter()
                .filter(|_| !pedals_fail)
                .map(move |c| Where {
                    kind: WhereKind::Structured,
                    channel: c.channel.clone(),
                    class: r.name.clone(),
                    signature: format!(
                        "{} of {} autocorrelation lags outside the 99 % band where a right \
                         model leaves a few",
                        c.autocorrelation_outside,
                        residual_tests::LAGS,
                    ),
                    size: r
                        .channel_gaps
                        .iter()
                        .find(|(n, _)| *n == c.channel)
                        .map_or(0.0, |g| g.1),
                })
        });
        along
            .chain(mimic)
            .chain(not_noise)
            .chain(
                by_gap
                    .iter()
                    .filter(|(_, g)| *g >= 0.5 * NOISE_GAP)
                    .map(
                        |(c, g)| match cmp.signatures.iter().find(|s| s.channel == *c) {
                            Some(s) => Where {
                                kind: WhereKind::Gap,
                                channel: c.to_string(),
                                class: s.class.to_string(),
                                signature: serde_json::to_value(s.kind)
                                    .ok()
                                    .and_then(|v| v.as_str().map(String::from))
                                    .unwrap_or_default(),
                                size: *g,
                            },
                            None => Where {
                                kind: WhereKind::Gap,
                                channel: c.to_string(),
                                class: String::new(),
                                signature: String::new(),
                                size: *g,
                            },
                        },
                    ),
            )
            .collect()
    } else {
        Vec::new()
    };
    let gap_after = chosen.map_or(gap_before, |c| c.heldout_gap);
    let seconds = [Fold::Train, Fold::HeldOut].map(|f| n_eff(f) / EFFECTIVE_HZ);
    let pieces =
        [Fold::Train, Fold::HeldOut].map(|f| session.folds.iter().filter(|x| **x == f).count());
    Ok(Identification {
        verdict,
        effect: chosen.map(|c| c.name.clone()),
        parameters: chosen.map(|c| c.parameters.clone()).unwrap_or_default(),
        alternatives,
        gap_before,
        gap_after,
        gap_shrink: 1.0 - gap_after / gap_before.max(1e-12),
        channel_gaps_before: own(channel_gaps_before),
        simulated_after: chosen.and_then(|c| c.simulated.clone()),
        candidates: scored,
        separate_by,
        unexplained_where,
        residual_checks: checks,
        pedals,
        closest,
        pieces,
        seconds,
        replays,
        simulated_before: sim0,
    })
}

/// From the candidates that explain the gap, ranked best first by their criterion (`key`: name
/// and criterion): the best is the `effect` unless another single candidate (not a pair,
/// "a+b") comes within [`CRITERION_MARGIN`] of it (`ambiguous`, the best and those named).
/// `None` when none explains.
pub(crate) fn choose<'a, T>(
    explaining: &[&'a T],
    key: impl Fn(&T) -> (&String, f64),
) -> Option<(Verdict, Option<&'a T>, Vec<String>)> {
    let best = *explaining.first()?;
    let (best_name, best_criterion) = key(best);
    let rivals: Vec<&String> = explaining[1..]
        .iter()
        .map(|s| key(s))
        .filter(|(n, c)| *c < best_criterion + CRITERION_MARGIN && !n.contains('+'))
        .map(|(n, _)| n)
        .collect();
    Some(if rivals.is_empty() {
        (Verdict::Effect, Some(best), Vec::new())
    } else {
        let mut alt = vec![best_name.clone()];
        alt.extend(rivals.into_iter().cloned());
        (Verdict::Ambiguous, None, alt)
    })
}

fn own(v: Vec<(&'static str, f64)>) -> Vec<(String, f64)> {
    v.into_iter().map(|(n, g)| (n.to_string(), g)).collect()
}

/// The residual checks of `simulated` on the held-out pieces, per gap channel, against the
/// steering input.
fn residual_checks(session: &Session, simulated: &Channels) -> Vec<ResidualCheck> {
    let ranges = session.ranges(Fold::HeldOut);
    let input = session
        .measured
        .column("steer_angle")
        .expect("replay checked it");
    session
        .channels
        .iter()
        .map(|c| {
            let m = session.measured.column(c.name).unwrap();
            let s = simulated.column(c.name).unwrap();
            let e: Vec<f64> = m.iter().zip(s).map(|(a, b)| a - b).collect();
            residual_tests::check(c.name, &e, input, &ranges, session.dt)
        })
        .collect()
}

/// For an ambiguous verdict: the gap channel on which the alternatives' fits differ most (a
/// manoeuvre that excites that channel separates them), in words.
fn separating(scored: &[Scored], names: &[String]) -> String {
    let fits: Vec<&Scored> = scored.iter().filter(|s| names.contains(&s.name)).collect();
    let mut best: Option<(String, f64)> = None;
    if let Some(first) = fits.first() {
        for (k, (ch, _)) in first.channel_gaps.iter().enumerate() {
            let v: Vec<f64> = fits.iter().map(|s| s.channel_gaps[k].1).collect();
            let spread = v.iter().cloned().fold(f64::MIN, f64::max)
                - v.iter().cloned().fold(f64::MAX, f64::min);
            if best.as_ref().is_none_or(|(_, b)| spread > *b) {
                best = Some((ch.clone(), spread));
            }
        }
    }
    let (ch, _) = best.unwrap_or(("steer_torque".into(), 0.0));
    format!(
        "{} fit this session about equally well; they differ most on {ch}. A session that \
         varies what tells them apart separates them: speed at constant ay (aero against \
         suspension), ay at constant speed (load against balance), straights (offsets), and \
         steering-rate reversals (friction, lags).",
        names.join(" and ")
    )
}
