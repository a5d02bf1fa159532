//! Real runs of the F312: determinism, a sweep where one setup spins and one does not, and the
//! thesis's Table 6.7 rows (whose outcomes this test does not fix: see the README — the F312
//! model completes all six; only directions that vehicle dynamics predicts are asserted).

use rigsim_schemas::{SweepOutcome, SweepParam, SweepSetting};
use rigsim_sweep::pool::run_all;
use rigsim_sweep::run::apply;
use rigsim_sweep::{plan, run_job, Base, Sweep, Table};
use rigsim_vehicle::Spring;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn base() -> Base {
    Base::load(&root().join("vehicles"), "f312").unwrap()
}

fn sweep(text: &str) -> Sweep {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    Sweep::load(&p).unwrap()
}

/// Base aero balance against no rear downforce, 3 s weave at 210 km/h.
const BALANCE: &str = r#"name = "balance"
vehicle = "f312"
combine = "rows"
[run]
manoeuvre = "weave"
amplitude = { value = 12.0, unit = "deg", source = "test" }
frequency = { value = 0.5, unit = "Hz", source = "test" }
speed = { value = 210.0, unit = "km/h", source = "test" }
duration = { value = 3.0, unit = "s", source = "test" }
[[parameter]]
name = "rear_downforce"
unit = "%"
values = [100, 0]
"#;

/// Vehicle dynamics, not a fitted number: at 210 km/h the rear wing's downforce is a large
/// share of the rear tyres' load (thesis §6.5: less front and more rear downforce makes the car
/// understeer, the converse oversteer). With none of it the rear axle saturates first in the
/// first weave lobe and the car spins; with the base balance it completes the weave. (Observed
/// with this model; the spin time is not asserted, only that it is inside the first lobes.)
#[test]
fn no_rear_downforce_spins_the_base_balance_does_not() {
    let s = sweep(BALANCE);
    let b = base();
    let jobs = plan::jobs(&s, &b, None).unwrap();
    let r: Vec<_> = run_all(&b, None, &jobs, &indicatif::ProgressBar::hidden())
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert_eq!(r[0].outcome, SweepOutcome::Success, "{:?}", r[0]);
    let SweepOutcome::Spin { t_s, sideslip_rad } = r[1].outcome else {
        panic!("no rear downforce did not spin: {:?}", r[1]);
    };
    assert!(t_s > 1.0 && t_s < 3.0, "spin at {t_s} s");
    assert!(sideslip_rad.abs() > s.spin_sideslip_rad);
    // a spun run stops at the spin and has no steering metrics
    assert!(r[1].simulated_s < 3.0 && r[1].steering_sensitivity_deg_per_g.is_none());
    assert!(r[0].steering_sensitivity_deg_per_g.is_some());
    let t = Table::new(&s, &r.into_iter().map(Ok).collect::<Vec<_>>());
    assert_eq!(t.rows[0].solution, "Yes");
    assert_eq!(t.rows[1].solution, "No");
    assert!(t.text().contains("spin at"));
}

/// The same job twice, sequentially and on rayon's pool among others: bit-identical summaries
/// (the digest covers every logged channel value).
#[test]
fn runs_are_deterministic() {
    let s = sweep(BALANCE);
    let b = base();
    let jobs = plan::jobs(&s, &b, None).unwrap();
    let one = run_job(&b, None, &jobs[0]).unwrap();
    let again = run_job(&b, None, &jobs[0]).unwrap();
    assert_eq!(one, again);
    let many: Vec<_> = [jobs[1].clone(), jobs[0].clone(), jobs[0].clone()].to_vec();
    let pooled = run_all(&b, None, &many, &indicatif::ProgressBar::hidden());
    assert_eq!(pooled[1].as_ref().unwrap(), &one);
    assert_eq!(pooled[2].as_ref().unwrap(), &one);
    assert_ne!(
        pooled[0].as_ref().unwrap().channels_digest,
        one.channels_digest
    );
}

/// A job whose vehicle digest is not this copy's is refused, not run.
#[test]
fn other_vehicle_data_is_refused() {
    let s = sweep(BALANCE);
    let b = base();
    let mut job = plan::jobs(&s, &b, None).unwrap().remove(0);
    job.vehicle_digest ^= 1;
    let e = run_job(&b, None, &job).unwrap_err().to_string();
    assert!(e.contains("differs from the caller's"), "{e}");
}

/// A spring setting reaches the model's setup in SI: 24.5 N*m/deg = 24.5 · 180 / π =
/// 1403.75 N*m/rad on the front torsion spring; 600 lbf/in = 105 076.1 N/m on the rear coil.
#[test]
fn spring_settings_set_the_vehicle_springs() {
    let b = base();
    let s = apply(
        &b.setup,
        &[
            SweepSetting {
                param: SweepParam::FrontSpringRate,
                value: 24.5 * 180.0 / std::f64::consts::PI,
            },
            SweepSetting {
                param: SweepParam::RearSpringRate,
                value: 105_076.1,
            },
        ],
    )
    .unwrap();
    let Spring::Rotational { rate_n_m_per_rad } = s.vehicle.springs.front else {
        panic!()
    };
    assert!((rate_n_m_per_rad - 1403.75).abs() < 0.01);
    assert_eq!(
        s.vehicle.springs.rear,
        Spring::Linear {
            rate_n_per_m: 105_076.1
        }
    );
}

/// The thesis's six rows. What is asserted are directions from vehicle dynamics, each with the
/// reason: the outcomes themselves are reported (README), not fixed here.
#[test]
fn thesis_table_rows_follow_vehicle_dynamics() {
    let s = Sweep::load(&root().join("sweeps/thesis-table-6-7.toml")).unwrap();
    let b = base();
    let jobs = plan::jobs(&s, &b, None).unwrap();
    let r: Vec<_> = run_all(&b, None, &jobs, &indicatif::ProgressBar::hidden())
        .into_iter()
        .map(Result::unwrap)
        .collect();
    let done = |i: usize| r[i].outcome == SweepOutcome::Success;
    // 45 % of the steering (row 6) against 100 % (row 1), same setup: a smaller steering input
    // gives a smaller lateral acceleration.
    assert!(r[5].max_abs_ay_mps2 < r[0].max_abs_ay_mps2);
    // Half the front downforce (row 2 against row 1): less front grip and cornering stiffness,
    // so more understeer: less lateral acceleration for the same steering, and (when both runs
    // completed) more steering per g.
    assert!(r[1].max_abs_ay_mps2 < r[0].max_abs_ay_mps2);
    if done(0) && done(1) {
        assert!(
            r[1].steering_sensitivity_deg_per_g.unwrap()
                > r[0].steering_sensitivity_deg_per_g.unwrap()
        );
    }
    // 50 % rear downforce more (row 3 against row 2): more rear grip, a more understeering
    // balance, so less body sideslip.
    assert!(r[2].max_abs_sideslip_rad < r[1].max_abs_sideslip_rad);
    println!(
        "{}",
        Table::new(&s, &r.into_iter().map(Ok).collect::<Vec<_>>()).text()
    );
}
