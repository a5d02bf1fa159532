//! Bounded nonlinear least squares for a few parameters whose residual costs a whole replay to
//! evaluate: Levenberg–Marquardt with a Broyden-updated Jacobian (the documented equivalent of
//! the "argmin or levenberg-marquardt" crates, chosen because their solvers take a
//! fresh finite-difference Jacobian — n + 1 replays — every iteration, where Broyden's update
//! reuses the last step: one replay per iteration).
//!
//! Start: a point with its residual and a Jacobian estimate (the screening's one-sided
//! differences). Each iteration solves `(JᵀJ + λ·diag(JᵀJ)) Δ = −Jᵀr`, clamps the step to the
//! bounds and evaluates it; a better point is taken and λ shrunk, a worse one grows λ. The
//! Jacobian is corrected by Broyden's rank-one update from every evaluated step, good or bad.
//! Stops after `max_evals` evaluations or when the step is below `tol` of each bound range.

use nalgebra::{DMatrix, DVector};

/// One evaluated point.
#[derive(Debug, Clone)]
pub struct Point<T> {
    pub p: Vec<f64>,
    /// Residual minimised (training).
    pub r: Vec<f64>,
    pub sse: f64,
    /// What else the evaluation gave (held-out residual, simulated channels …).
    pub extra: T,
}

impl<T> Point<T> {
    pub fn new(p: Vec<f64>, r: Vec<f64>, extra: T) -> Point<T> {
        let sse = r.iter().map(|v| v * v).sum();
        Point { p, r, sse, extra }
    }
}

/// Minimise `f`'s sum of squares from `start` (Jacobian columns `jac`, one per parameter),
/// each parameter within `bounds`. Returns the best point and the evaluations made.
pub fn minimise<T: Clone, F>(
    mut f: F,
    start: Point<T>,
    mut jac: Vec<Vec<f64>>,
    bounds: &[(f64, f64)],
    max_evals: usize,
    tol: f64,
) -> anyhow::Result<(Point<T>, usize)>
where
    F: FnMut(&[f64]) -> anyhow::Result<(Vec<f64>, T)>,
{
    let n = start.p.len();
    assert_eq!(jac.len(), n);
    assert_eq!(bounds.len(), n);
    let mut best = start;
    let mut lambda = 0.0f64;
    let mut evals = 0;
    while evals < max_evals {
        let m = best.r.len();
        let j = DMatrix::from_fn(m, n, |i, k| jac[k][i]);
        let jtj = j.transpose() * &j;
        let g = j.transpose() * DVector::from_column_slice(&best.r);
        let mut a = jtj.clone();
        for k in 0..n {
            a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
        }
        let Some(step) = a.lu().solve(&(-g)) else {
            break;
        };
        let cand: Vec<f64> = (0..n)
            .map(|k| (best.p[k] + step[k]).clamp(bounds[k].0, bounds[k].1))
            .collect();
        let moved: Vec<f64> = (0..n).map(|k| cand[k] - best.p[k]).collect();
        let small = (0..n).all(|k| moved[k].abs() <= tol * (bounds[k].1 - bounds[k].0));
        if small {
            break;
        }
        let (r, extra) = f(&cand)?;
        evals += 1;
        let next = Point::new(cand, r, extra);
        // Broyden: J += (Δr − JΔp) Δpᵀ / (ΔpᵀΔp)
        let dp = DVector::from_column_slice(&moved);
        let dr = DVector::from_iterator(m, next.r.iter().zip(&best.r).map(|(a, b)| a - b));
        let denom = dp.dot(&dp);
        if denom > 0.0 {
            let u = (dr - &j * &dp) / denom;
            for (k, col) in jac.iter_mut().enumerate() {
                for (i, v) in col.iter_mut().enumerate() {
                    *v += u[i] * dp[k];
                }
            }
        }
        if next.sse < best.sse {
            best = next;
            lambda *= 0.3;
        } else {
            lambda = if lambda == 0.0 { 1.0 } else { lambda * 10.0 };
        }
    }
    Ok((best, evals))
}

/// The predicted best reduction of the sum of squares along one Jacobian column `j` from
/// residual `r`: (jᵀr)² / jᵀj (the Gauss–Newton step's gain; 0 for a column of zeros).
pub fn predicted_reduction(j: &[f64], r: &[f64]) -> f64 {
    let jj: f64 = j.iter().map(|v| v * v).sum();
    if jj <= 0.0 {
        return 0.0;
    }
    let jr: f64 = j.iter().zip(r).map(|(a, b)| a * b).sum();
    jr * jr / jj
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A residual linear in p: r_i = a_i·p − b_i. Least squares by hand: p* = Σab / Σa²;
    /// with a = (1, 2, 3), b = (2, 4.2, 5.7): p* = (2 + 8.4 + 17.1) / 14 = 27.5 / 14.
    #[test]
    fn a_linear_problem_is_solved_in_one_step() {
        let a = [1.0, 2.0, 3.0];
        let b = [2.0, 4.2, 5.7];
        let f = |p: &[f64]| -> anyhow::Result<(Vec<f64>, ())> {
            Ok(((0..3).map(|i| a[i] * p[0] - b[i]).collect(), ()))
        };
        let (r0, _) = f(&[0.0]).unwrap();
        let start = Point::new(vec![0.0], r0, ());
        let (best, evals) =
            minimise(f, start, vec![a.to_vec()], &[(-10.0, 10.0)], 5, 1e-9).unwrap();
        assert!((best.p[0] - 27.5 / 14.0).abs() < 1e-9, "{}", best.p[0]);
        assert!(evals <= 2, "{evals}");
    }

    /// A nonlinear residual r = (p² − 2, p³ − 2√2) has its exact zero at p = √2; starting
    /// from a poor Jacobian, the Broyden updates still get there.
    #[test]
    fn a_nonlinear_problem_converges_from_a_rough_jacobian() {
        let f = |p: &[f64]| -> anyhow::Result<(Vec<f64>, ())> {
            Ok((
                vec![p[0] * p[0] - 2.0, p[0].powi(3) - 2.0 * 2f64.sqrt()],
                (),
            ))
        };
        let (r0, _) = f(&[1.0]).unwrap();
        let start = Point::new(vec![1.0], r0, ());
        let (best, _) = minimise(f, start, vec![vec![1.0, 1.0]], &[(0.0, 5.0)], 30, 1e-12).unwrap();
        assert!((best.p[0] - 2f64.sqrt()).abs() < 1e-4, "{}", best.p[0]);
    }

    /// Bounds hold: the unconstrained optimum p* = 3 of r = p − 3 lies outside [0, 1], so the
    /// answer is the bound 1.
    #[test]
    fn the_answer_stays_within_the_bounds() {
        let f = |p: &[f64]| -> anyhow::Result<(Vec<f64>, ())> { Ok((vec![p[0] - 3.0], ())) };
        let start = Point::new(vec![0.0], vec![-3.0], ());
        let (best, _) = minimise(f, start, vec![vec![1.0]], &[(0.0, 1.0)], 10, 1e-9).unwrap();
        assert_eq!(best.p[0], 1.0);
    }

    /// (jᵀr)²/jᵀj by hand: j = (1, 1), r = (1, 3): 16 / 2 = 8.
    #[test]
    fn predicted_reduction_by_hand() {
        assert_eq!(predicted_reduction(&[1.0, 1.0], &[1.0, 3.0]), 8.0);
        assert_eq!(predicted_reduction(&[0.0, 0.0], &[1.0, 3.0]), 0.0);
    }
}
