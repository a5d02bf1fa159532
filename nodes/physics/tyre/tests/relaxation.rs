//! Transient slip relaxation against the first-order law and at standstill.

use rigsim_tyre::relax::{RelaxationParams, SlipKinematics, SlipRelaxation};
use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::f64::consts::PI;
use std::path::PathBuf;

fn front() -> Tyre {
    Tyre::from_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312/tyres/front.tir"),
    )
    .unwrap()
}

/// Phase lag [rad] of Fy behind a sinusoidal slip angle, by projection on sin/cos over whole
/// periods after the start-up transient.
fn phase_lag(tyre: &Tyre, v: f64, f_hz: f64) -> (f64, f64) {
    let fz = 2000.0;
    let (_, sigma) = tyre.relaxation_lengths(fz, 0.0);
    let mut r = SlipRelaxation::new(RelaxationParams::from_tyre(tyre), true);
    let w = 2.0 * PI * f_hz;
    let a0 = 0.2f64.to_radians(); // small: linear range of Fy(alpha)
    let dt = 1e-4;
    let periods = 12.0;
    let n = (periods / f_hz / dt).round() as usize;
    let start = (4.0 / f_hz / dt).round() as usize; // skip 4 periods of transient
    let (mut ss, mut sc) = (0.0, 0.0);
    for i in 0..n {
        let t = (i as f64 + 0.5) * dt; // mid-step value of the held input
        let alpha = a0 * (w * t).sin();
        let k = SlipKinematics {
            vx_mps: v,
            vsx_mps: 0.0,
            vsy_mps: v * alpha.tan(),
            sigma_x_m: 0.1,
            sigma_y_m: sigma,
        };
        let s = r.step(&k, dt);
        let fy = tyre
            .evaluate(
                &TyreInput::new(fz, 0.0, s.alpha_rad, 0.0, 0.0, v),
                Mode::M121,
            )
            .fy;
        if i >= start {
            let te = (i + 1) as f64 * dt;
            // Fy ≈ −|K|·A·sin(ωt − φ): project −Fy on sin and cos.
            ss += -fy * (w * te).sin();
            sc += -fy * (w * te).cos();
        }
    }
    let lag = (-sc).atan2(ss);
    (lag, (w * sigma / v).atan())
}

#[test]
fn frequency_response_matches_first_order_phase_at_two_speeds() {
    let t = front();
    for (v, f) in [(10.0, 4.0), (40.0, 8.0)] {
        let (lag, law) = phase_lag(&t, v, f);
        println!(
            "V = {v} m/s, f = {f} Hz: phase lag {:.3}°, first-order law atan(ωσ/V) = {:.3}°, error {:.1e}°",
            lag.to_degrees(),
            law.to_degrees(),
            (lag - law).to_degrees()
        );
        assert!(law.to_degrees() > 10.0, "test must excite a visible lag");
        assert!((lag - law).abs().to_degrees() < 2.0);
    }
}

#[test]
fn steady_state_equals_kinematic_slip() {
    let t = front();
    let mut r = SlipRelaxation::new(RelaxationParams::from_tyre(&t), true);
    let k = SlipKinematics {
        vx_mps: 20.0,
        vsx_mps: -1.0,
        vsy_mps: 20.0 * 0.03f64.tan(),
        sigma_x_m: 0.15,
        sigma_y_m: 0.35,
    };
    let mut s = r.step(&k, 1e-3);
    for _ in 0..2000 {
        s = r.step(&k, 1e-3);
    }
    // Steady state: κ' = −Vsx/|Vx| = 0.05, tan α' = Vsy/|Vx|.
    assert!((s.kappa - 0.05).abs() < 1e-9, "{s:?}");
    assert!((s.alpha_rad - 0.03).abs() < 1e-9, "{s:?}");
    let off = SlipRelaxation::new(RelaxationParams::from_tyre(&t), false).step(&k, 1e-3);
    assert!((off.kappa - 0.05).abs() < 1e-12 && (off.alpha_rad - 0.03).abs() < 1e-12);
}

#[test]
fn standstill_neither_blows_up_nor_freezes() {
    let t = front();
    let p = RelaxationParams::from_tyre(&t);
    let mut r = SlipRelaxation::new(p, true);
    // At Vx = 0 a lateral slip velocity deflects the contact like a spring (dv/dt = Vsy) ...
    let k = |vx: f64, vsy: f64| SlipKinematics {
        vx_mps: vx,
        vsx_mps: 0.0,
        vsy_mps: vsy,
        sigma_x_m: 0.15,
        sigma_y_m: 0.35,
    };
    for _ in 0..100 {
        r.step(&k(0.0, 0.01), 1e-3);
    }
    assert!((r.v_m - 0.001).abs() < 1e-12, "{}", r.v_m);
    // ... bounded by the slip range when pushed for long (sliding) ...
    for _ in 0..100_000 {
        r.step(&k(0.0, 1.0), 1e-3);
    }
    assert!(r.v_m.is_finite() && (r.v_m - 0.35 * p.alpha_max_rad.tan()).abs() < 1e-12);
    // ... and it still responds: reversing the slip velocity unwinds it at once.
    let before = r.v_m;
    r.step(&k(0.0, -1.0), 1e-3);
    assert!(r.v_m < before);
    // Driving off, the deflection relaxes to the steady state within a few σ of travel.
    for _ in 0..5000 {
        r.step(&k(5.0, 0.0), 1e-3);
    }
    assert!(r.v_m.abs() < 1e-6, "{}", r.v_m);
    // Large dt is stable too (exact exponential step).
    let mut r2 = SlipRelaxation::new(p, true);
    let s = r2.step(&k(80.0, 3.0), 1.0);
    assert!(s.alpha_rad.is_finite() && (s.alpha_rad - (3.0f64 / 80.0).atan()).abs() < 1e-9);
}
