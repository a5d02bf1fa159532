//! Name the missing effect from measured steering metrics (issue 22 §3): the effect library's
//! candidates ([`crate::identify::effects`]) fitted to a targets file's values, validated by
//! leaving one case out, with the session workflow's verdicts.
//!
//! A targets file holds few numbers (the thesis: three cases × two metrics), each with a
//! standard uncertainty, so the steps differ from a session's where they must:
//! 1. **Baseline**: every case run with the start options; residual = relative error in
//!    units of the target's uncertainty ([`super::evaluate::residual`]), so the sum of squares is a
//!    χ² for a right model.
//! 2. **Screening**: one probe step per candidate (every case run again); the Gauss–Newton
//!    prediction of how much of the χ² beyond its expectation (the number of targets) it could
//!    remove; those above [`SCREEN_MIN`] are fitted.
//! 3. **Fit with leave-one-case-out**: for each case, the candidate's parameter fitted
//!    ([`minimise`], the session workflow's bounded Levenberg–Marquardt) to the *other*
//!    cases' targets, and the left-out case predicted with it; and once to all cases (the
//!    parameter reported and written). The criterion is the χ² of the left-out predictions:
//!    a parameter that only fits the cases it saw does not predict the one it did not.
//! 4. **Verdict**: the start model is within the targets' uncertainty (χ² below its 99 %
//!    point, [`chi2_99`]): `none`. A candidate *explains* the targets when its left-out χ² is
//!    below that point, its left-out gap at most `1 − EXPLAIN_SHRINK` of the start's, and its
//!    criterion [`CRITERION_MARGIN`] below the start's. The best is the `effect` unless
//!    another explains within the margin (`ambiguous`). With none explaining, the best three in
//!    pairs; still none: `unexplained`, with the targets the closest candidate still misses.

use super::evaluate::{chi2_99, gap, relative_error, residual, rows, values, Row};
use super::file::{Case, Metric};
use crate::identify::effects::{library, Candidate, Setting, SplitContext};
use crate::identify::fit::{minimise, predicted_reduction, Point};
use crate::identify::{choose, Verdict, CRITERION_MARGIN, EXPLAIN_SHRINK, FIT_TOL, SCREEN_MIN};
use rayon::prelude::*;
use rigsim_physics::{Options, Setup};
use serde::Serialize;

/// Evaluations (each a run of every case) per fit of one parameter.
pub const MAX_EVALS: usize = 6;

/// A target's relative error is listed as still missed beyond this many standard
/// uncertainties (the normal distribution's two-sided 99 % point).
pub const MISSED_SIGMAS: f64 = 2.58;

/// Settings of a targets identification.
#[derive(Clone, Default)]
pub struct TargetOptions {
    /// Candidates to consider (names); empty = the whole library.
    pub only: Vec<String>,
    /// Called after each candidate with (done, total), for a progress bar.
    pub progress: Option<std::sync::Arc<dyn Fn(usize, usize) + Send + Sync>>,
}

/// One candidate (or pair) fitted with every fold.
#[derive(Debug, Clone, Serialize)]
pub struct TargetScored {
    pub name: String,
    /// Fitted to all cases: parameter name → value (the candidate's unit).
    pub parameters: Vec<(String, f64)>,
    /// Per left-out case (file order): the parameters fitted without it.
    pub fold_parameters: Vec<Vec<f64>>,
    /// Whether a parameter fitted to all cases sits on its bound: the targets would have it
    /// go further than the library lets the effect go, so its size is not an estimate.
    pub at_bound: bool,
    pub screening: f64,
    pub fitted: bool,
    /// χ² of the left-out predictions: the criterion.
    pub criterion: f64,
    /// Gap (RMS relative error) of the left-out predictions, and of the fit to all cases.
    pub heldout_gap: f64,
    pub fit_gap: f64,
    /// 1 − heldout_gap / gap_before.
    pub shrink: f64,
    /// `[case][target]`: predicted without the case, and fitted to all cases.
    pub heldout_values: Vec<Vec<f64>>,
    pub fit_values: Vec<Vec<f64>>,
    /// Runs of every case spent on it.
    pub evaluations: usize,
    #[serde(skip)]
    pub settings: Vec<Setting>,
}

/// One line of the before/after table.
#[derive(Debug, Clone, Serialize)]
pub struct TableRow {
    pub case: String,
    pub metric: Metric,
    pub unit: &'static str,
    pub real: f64,
    pub uncertainty: f64,
    pub source: String,
    pub before: f64,
    /// The model of [`TargetIdentification::after_model`] fitted to all cases, and predicted
    /// with its case left out; `None` when there is none.
    pub after: Option<f64>,
    pub after_heldout: Option<f64>,
}

/// A target the closest candidate (or the start model) still misses.
#[derive(Debug, Clone, Serialize)]
pub struct Missed {
    pub case: String,
    pub metric: Metric,
    pub real: f64,
    pub model: f64,
    /// (model − real) / real [-].
    pub relative_error: f64,
    /// |relative_error| / uncertainty.
    pub sigmas: f64,
}

/// The whole answer.
#[derive(Debug, Clone, Serialize)]
pub struct TargetIdentification {
    pub verdict: Verdict,
    pub effect: Option<String>,
    pub parameters: Vec<(String, f64)>,
    pub alternatives: Vec<String>,
    /// For `unexplained`: the candidate that came closest (best criterion), not named.
    pub closest: Option<String>,
    /// Targets, and the χ² a right model stays below with 99 % probability.
    pub targets: usize,
    pub chi2_limit: f64,
    pub chi2_before: f64,
    pub gap_before: f64,
    pub gap_after: f64,
    /// The model in the table's "after" columns: the effect; for `ambiguous` the best of the
    /// alternatives and for `unexplained` the closest candidate, neither of them named
    /// (`after_named` false); none for `none`.
    pub after_model: Option<String>,
    pub after_named: bool,
    pub table: Vec<TableRow>,
    /// Ranked by criterion (best first).
    pub candidates: Vec<TargetScored>,
    /// For `unexplained`: what the closest candidate (or the start model) still misses.
    pub missed: Vec<Missed>,
    /// For `ambiguous`: the target on which the alternatives' left-out predictions differ most.
    pub separate_by: Option<String>,
    /// Runs of every case in all.
    pub evaluations: usize,
}

/// A fold: which targets a fit sees.
#[derive(Clone, Copy)]
enum Fold {
    Without(usize),
    All,
}

struct Problem<'a> {
    setup: &'a Setup,
    cases: &'a [Case],
    ctx: SplitContext,
    rows: Vec<Row>,
}

impl Problem<'_> {
    fn fold_rows(&self, f: Fold) -> Vec<Row> {
        self.rows
            .iter()
            .copied()
            .filter(|r| !matches!(f, Fold::Without(k) if r.case == k))
            .collect()
    }

    fn options(&self, cands: &[&Candidate], p: &[f64]) -> (Options, Vec<Setting>) {
        crate::identify::effects::with_candidates(&self.setup.options, &self.ctx, cands, p)
    }

    fn values(&self, cands: &[&Candidate], p: &[f64]) -> anyhow::Result<Vec<Vec<f64>>> {
        values(self.setup, &self.options(cands, p).0, self.cases)
    }

    /// Fit `cands` on every fold from `start` (values `v0` there), with Jacobian columns `jac`
    /// over all rows; returns the scored result.
    #[allow(clippy::too_many_arguments)]
    fn fit(
        &self,
        name: String,
        cands: &[&Candidate],
        start: &[f64],
        v0: &[Vec<f64>],
        jac: &[Vec<f64>],
        probe: Option<(&[f64], &[Vec<f64>])>,
        screening: f64,
        fitted: bool,
        gap_before: f64,
    ) -> anyhow::Result<TargetScored> {
        let bounds: Vec<(f64, f64)> = cands.iter().map(|c| c.bounds).collect();
        let folds: Vec<Fold> = (0..self.cases.len())
            .map(Fold::Without)
            .chain([Fold::All])
            .collect();
        let mut evaluations = 0;
        let mut best_of = Vec::new();
        for f in folds {
            let fr = self.fold_rows(f);
            let pick = |r: &[f64]| -> Vec<f64> {
                fr.iter()
                    .map(|x| r[self.rows.iter().position(|y| y == x).unwrap()])
                    .collect()
            };
            let start_pt = Point::new(start.to_vec(), residual(self.cases, v0, &fr), v0.to_vec());
            let mut best = start_pt.clone();
            if fitted {
                let cols: Vec<Vec<f64>> = jac.iter().map(|j| pick(j)).collect();
                let (b, n) = minimise(
                    |p| {
                        let v = self.values(cands, p)?;
                        Ok((residual(self.cases, &v, &fr), v))
                    },
                    start_pt,
                    cols,
                    &bounds,
                    MAX_EVALS * cands.len(),
                    FIT_TOL,
                )?;
                best = b;
                evaluations += n;
            }
            if let Some((pp, pv)) = probe {
                let probe_pt = Point::new(pp.to_vec(), residual(self.cases, pv, &fr), pv.to_vec());
                if probe_pt.sse < best.sse {
                    best = probe_pt;
                }
            }
            best_of.push(best);
        }
        let all = best_of.pop().expect("the all-cases fold");
        // the left-out predictions: each case from the fit that did not see it
        let heldout_values: Vec<Vec<f64>> = best_of
            .iter()
            .enumerate()
            .map(|(k, b)| b.extra[k].clone())
            .collect();
        let criterion: f64 = residual(self.cases, &heldout_values, &self.rows)
            .iter()
            .map(|r| r * r)
            .sum();
        let heldout_gap = gap(self.cases, &heldout_values, &self.rows);
        let (_, settings) = self.options(cands, &all.p);
        Ok(TargetScored {
            parameters: cands
                .iter()
                .zip(&all.p)
                .map(|(c, v)| {
                    let key = if cands.len() == 1 {
                        c.parameter.to_string()
                    } else {
                        format!("{}.{}", c.name, c.parameter)
                    };
                    (key, *v)
                })
                .collect(),
            fold_parameters: best_of.iter().map(|b| b.p.clone()).collect(),
            at_bound: fitted
                && all
                    .p
                    .iter()
                    .zip(&bounds)
                    .any(|(v, (lo, hi))| v <= lo || v >= hi),
            name,
            screening,
            fitted,
            criterion,
            heldout_gap,
            fit_gap: gap(self.cases, &all.extra, &self.rows),
            shrink: 1.0 - heldout_gap / gap_before.max(1e-12),
            heldout_values,
            fit_values: all.extra,
            evaluations,
            settings,
        })
    }
}

/// Identify the effect missing from `setup` (its options are the start) in `cases`' targets.
pub fn identify_targets(
    cases: &[Case],
    setup: &Setup,
    o: &TargetOptions,
) -> anyhow::Result<TargetIdentification> {
    let pb = Problem {
        setup,
        cases,
        ctx: SplitContext::of(setup),
        rows: rows(cases),
    };
    anyhow::ensure!(!pb.rows.is_empty(), "the targets file has no targets");
    let lib: Vec<Candidate> = library()
        .into_iter()
        .filter(|c| o.only.is_empty() || o.only.iter().any(|n| n == c.name))
        .collect();
    if let Some(n) = o
        .only
        .iter()
        .find(|n| !lib.iter().any(|c| c.name == n.as_str()))
    {
        anyhow::bail!("--only: no candidate named '{n}' in the effect library");
    }
    let v0 = values(setup, &setup.options, cases)?;
    let r0 = residual(cases, &v0, &pb.rows);
    let chi2_before: f64 = r0.iter().map(|r| r * r).sum();
    let gap_before = gap(cases, &v0, &pb.rows);
    let n = pb.rows.len();
    let chi2_limit = chi2_99(n);
    // what a candidate could remove: the χ² beyond what a right model leaves (n on average)
    let removable = (chi2_before - n as f64).max(1e-12);

    // screening and the folds' fits, candidates in parallel
    let total = lib.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    type Screened = (TargetScored, Vec<f64>, f64, Vec<f64>);
    let singles: Vec<anyhow::Result<Screened>> = lib
        .par_iter()
        .map(|c| {
            let p0 = (c.start)(&setup.options, &pb.ctx);
            let mut p1 = (p0 + c.probe).clamp(c.bounds.0, c.bounds.1);
            if p1 == p0 {
                p1 = (p0 - c.probe).clamp(c.bounds.0, c.bounds.1);
            }
            let v1 = pb.values(&[c], &[p1])?;
            let r1 = residual(cases, &v1, &pb.rows);
            let j: Vec<f64> = r1
                .iter()
                .zip(&r0)
                .map(|(a, b)| (a - b) / (p1 - p0))
                .collect();
            let screening = predicted_reduction(&j, &r0) / removable;
            let mut s = pb.fit(
                c.name.to_string(),
                &[c],
                &[p0],
                &v0,
                std::slice::from_ref(&j),
                Some((&[p1], &v1)),
                screening,
                screening >= SCREEN_MIN,
                gap_before,
            )?;
            s.evaluations += 1;
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if let Some(f) = &o.progress {
                f(d, total);
            }
            Ok((s, j, p0, vec![p1]))
        })
        .collect();
    let singles: Vec<Screened> = singles.into_iter().collect::<anyhow::Result<_>>()?;
    let mut scored: Vec<TargetScored> = singles.iter().map(|s| s.0.clone()).collect();
    scored.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));

    let explains = |s: &TargetScored| {
        s.criterion <= chi2_limit
            && s.heldout_gap <= (1.0 - EXPLAIN_SHRINK) * gap_before
            && s.criterion < chi2_before - CRITERION_MARGIN
    };
    let start_is_right = chi2_before <= chi2_limit;
    if !start_is_right && !scored.iter().any(explains) {
        // the best three fitted singles in pairs
        let mut top: Vec<&TargetScored> = scored.iter().filter(|s| s.fitted).collect();
        top.truncate(3);
        let idx: Vec<usize> = top
            .iter()
            .map(|s| lib.iter().position(|c| c.name == s.name).unwrap())
            .collect();
        let mut pairs = Vec::new();
        for a in 0..idx.len() {
            for b in a + 1..idx.len() {
                pairs.push((idx[a], idx[b]));
            }
        }
        let fitted_pairs: Vec<anyhow::Result<TargetScored>> = pairs
            .par_iter()
            .map(|&(a, b)| {
                let (ca, cb) = (&lib[a], &lib[b]);
                let p0 = [singles[a].2, singles[b].2];
                pb.fit(
                    format!("{}+{}", ca.name, cb.name),
                    &[ca, cb],
                    &p0,
                    &v0,
                    &[singles[a].1.clone(), singles[b].1.clone()],
                    None,
                    0.0,
                    true,
                    gap_before,
                )
            })
            .collect();
        for p in fitted_pairs {
            scored.push(p?);
        }
        scored.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
    }

    let explaining: Vec<&TargetScored> = if start_is_right {
        Vec::new()
    } else {
        scored.iter().filter(|s| explains(s)).collect()
    };
    let (verdict, chosen, alternatives) = match choose(&explaining, |s| (&s.name, s.criterion)) {
        Some(v) => v,
        None if start_is_right => (Verdict::None, None, Vec::new()),
        None => (Verdict::Unexplained, None, Vec::new()),
    };
    let closest = (verdict == Verdict::Unexplained)
        .then(|| scored.iter().find(|s| s.fitted).map(|s| s.name.clone()))
        .flatten();
    let missed = if verdict == Verdict::Unexplained {
        // the closest candidate's left-out predictions, or the start model's values
        let values = closest
            .as_ref()
            .and_then(|c| scored.iter().find(|s| &s.name == c))
            .map_or(&v0, |s| &s.heldout_values);
        pb.rows
            .iter()
            .map(|&r| {
                let t = &cases[r.case].targets[r.target];
                let e = relative_error(cases, values, r);
                Missed {
                    case: cases[r.case].name.clone(),
                    metric: t.metric,
                    real: t.value,
                    model: values[r.case][r.target],
                    relative_error: e,
                    sigmas: e.abs() / t.uncertainty,
                }
            })
            .filter(|m| m.sigmas > MISSED_SIGMAS)
            .collect()
    } else {
        Vec::new()
    };
    let separate_by = (verdict == Verdict::Ambiguous).then(|| {
        let fits: Vec<&TargetScored> = scored
            .iter()
            .filter(|s| alternatives.contains(&s.name))
            .collect();
        let spread = |r: Row| {
            let v: Vec<f64> = fits
                .iter()
                .map(|s| s.heldout_values[r.case][r.target])
                .collect();
            let t = cases[r.case].targets[r.target].value;
            (v.iter().cloned().fold(f64::MIN, f64::max)
                - v.iter().cloned().fold(f64::MAX, f64::min))
                / t.abs()
        };
        let r = pb
            .rows
            .iter()
            .copied()
            .max_by(|a, b| spread(*a).total_cmp(&spread(*b)))
            .expect("rows checked");
        format!(
            "{} fit these targets about equally well; their left-out predictions differ most \
             on {} of {} ({:.0} % of the target apart): a measurement of that, or a case that \
             varies what tells them apart, separates them",
            alternatives.join(" and "),
            cases[r.case].targets[r.target].metric.name(),
            cases[r.case].name,
            100.0 * spread(r)
        )
    });
    let after_model = chosen.or_else(|| {
        let name = alternatives.first().or(closest.as_ref())?;
        scored.iter().find(|s| &s.name == name)
    });
    let table = pb
        .rows
        .iter()
        .map(|&r| {
            let t = &cases[r.case].targets[r.target];
            TableRow {
                case: cases[r.case].name.clone(),
                metric: t.metric,
                unit: t.metric.unit(),
                real: t.value,
                uncertainty: t.uncertainty,
                source: t.source.clone(),
                before: v0[r.case][r.target],
                after: after_model.map(|c| c.fit_values[r.case][r.target]),
                after_heldout: after_model.map(|c| c.heldout_values[r.case][r.target]),
            }
        })
        .collect();
    let evaluations = 1 + scored.iter().map(|s| s.evaluations).sum::<usize>();
    Ok(TargetIdentification {
        verdict,
        effect: chosen.map(|c| c.name.clone()),
        parameters: chosen.map(|c| c.parameters.clone()).unwrap_or_default(),
        alternatives,
        closest,
        targets: n,
        chi2_limit,
        chi2_before,
        gap_before,
        gap_after: chosen.map_or(gap_before, |c| c.heldout_gap),
        after_model: after_model.map(|c| c.name.clone()),
        after_named: chosen.is_some(),
        table,
        candidates: scored,
        missed,
        separate_by,
        evaluations,
    })
}

/// The fitted settings of the chosen effect (for `options.toml`).
pub fn chosen_settings(id: &TargetIdentification) -> Option<&[Setting]> {
    let e = id.effect.as_ref()?;
    id.candidates
        .iter()
        .find(|c| &c.name == e)
        .map(|c| c.settings.as_slice())
}
