//! Magic Formula at operating points *not* in the reference grid, against hand calculations
//! and physical laws (the reference check alone could be matched by the numbers).

use rigsim_tyre::{Mode, Tyre, TyreInput};
use std::path::PathBuf;

fn fsae() -> Tyre {
    Tyre::from_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference/FSAE_Defaults.tir"),
    )
    .unwrap()
}

#[test]
fn pure_fx_hand_calculation_off_grid() {
    // FSAE defaults at Fz = FNOMIN (dfz = 0), no camber, no shifts, E = 0:
    // Fx = D sin(C atan(B k)), D = PDX1 Fz, C = PCX1, B = PKX1 Fz / (C D)  (book 4.E9–4.E16).
    let t = fsae();
    let p = &t.p;
    assert_eq!((p.PEX1, p.PHX1, p.PVX1), (0.0, 0.0, 0.0));
    let fz = p.FNOMIN;
    for kappa in [0.013, 0.05, 0.21] {
        let d = p.PDX1 * fz;
        let c = p.PCX1;
        let b = p.PKX1 * fz / (c * d + 1e-6);
        let hand = d * (c * (b * kappa).atan()).sin();
        let o = t.evaluate(&TyreInput::new(fz, kappa, 0.0, 0.0, 0.0, 20.0), Mode::M111);
        assert!(
            (o.fx - hand).abs() < 1e-9 * hand.abs(),
            "kappa {kappa}: {} vs {hand}",
            o.fx
        );
    }
}

#[test]
fn symmetric_tyre_is_antisymmetric_in_alpha() {
    // FSAE defaults have no shifts: Fy(−α) = −Fy(α) and Mz(−α) = −Mz(α) at κ = γ = 0.
    let t = fsae();
    for &alpha in &[0.007, 0.04, 0.13, 0.5] {
        for &fz in &[450.0, 1234.0] {
            let a = t.evaluate(&TyreInput::new(fz, 0.0, alpha, 0.0, 0.0, 13.0), Mode::M121);
            let b = t.evaluate(&TyreInput::new(fz, 0.0, -alpha, 0.0, 0.0, 13.0), Mode::M121);
            assert_eq!(a.fy, -b.fy);
            assert_eq!(a.mz, -b.mz);
            assert!(a.fy < 0.0, "ISO-W: positive alpha gives negative Fy");
        }
    }
}

#[test]
fn mode_numbers_round_trip() {
    for n in [111, 112, 121, 122, 211, 212, 221, 222] {
        assert_eq!(Mode::from_mfeval(n).unwrap().number(), n);
    }
    for n in [0, 11, 131, 123, 311, 1121] {
        assert!(Mode::from_mfeval(n).is_err(), "{n}");
    }
}

#[test]
fn evaluation_is_deterministic_and_finite_at_standstill() {
    let t = fsae();
    let i = TyreInput::new(800.0, 0.1, 0.05, 0.02, 0.0, 0.0);
    let a = t.evaluate(&i, Mode::M121);
    let b = t.evaluate(&i, Mode::M121);
    assert_eq!(a, b);
    assert!(
        a.fx.is_finite() && a.fy.is_finite() && a.mz.is_finite(),
        "{a:?}"
    );
}

#[test]
fn forces_only_path_gives_identical_numbers() {
    let t = fsae();
    for &(k, al, g) in &[(0.0, 0.0, 0.0), (0.05, -0.1, 0.03), (-0.2, 0.3, -0.06)] {
        for mode in [Mode::M121, Mode::M111, Mode::from_mfeval(222).unwrap()] {
            let i = TyreInput {
                phit_per_m: 0.1,
                ..TyreInput::new(1500.0, k, al, g, 0.0, 15.0)
            };
            let full = t.evaluate(&i, mode);
            let f = t.evaluate_forces(&i, mode);
            // Bit-identical (FSAE in mode 222 has Kzgr0 = 0: exercises the Dr = 0 branch).
            let a = [
                f.fx,
                f.fy,
                f.mx,
                f.my,
                f.mz,
                f.trail_m,
                f.mzr,
                f.kya_nprad,
                f.kxk_n,
                f.mux,
                f.muy,
            ];
            let b = [
                full.fx,
                full.fy,
                full.mx,
                full.my,
                full.mz,
                full.trail_m,
                full.mzr,
                full.kya_nprad,
                full.kxk_n,
                full.mux,
                full.muy,
            ];
            assert_eq!(
                a.map(f64::to_bits),
                b.map(f64::to_bits),
                "{mode:?} {k} {al} {g}"
            );
        }
    }
}

fn mf61() -> Tyre {
    Tyre::from_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/reference/MagicFormula61_Paramerters.tir"),
    )
    .unwrap()
}

#[test]
fn turn_slip_mz_at_zero_phit_is_the_limit_not_nan() {
    // MFeval 4.0 returns NaN Mz/Mzr at phit = 0 in the turn-slip modes (acos(0/0), reference
    // README). The equations are continuous in phit (Mzp90 and Drp both vanish linearly), so
    // the value at phit = 0 must be the limit from either side: Mz(±h) - Mz(0) shrinks in
    // proportion to h (first order) — checked at h = 1e-5 and 1e-7 1/m, off the reference grid.
    let t = mf61();
    for mode in [122, 222] {
        let mode = Mode::from_mfeval(mode).unwrap();
        for &(fz, k, a, g) in &[
            (3100.0, 0.0, 0.03, 0.0),
            (5700.0, -0.04, -0.11, 0.025),
            (8800.0, 0.07, 0.2, -0.05),
        ] {
            let mz = |phit: f64| {
                let o = t.evaluate(&TyreInput::new(fz, k, a, g, phit, 21.0), mode);
                (o.mz, o.mzr)
            };
            let (m0, r0) = mz(0.0);
            assert!(
                m0.is_finite() && r0.is_finite(),
                "{mode:?} Fz {fz}: Mz {m0} Mzr {r0}"
            );
            for sgn in [1.0, -1.0] {
                let d5 = (mz(sgn * 1e-5).0 - m0).abs();
                let d7 = (mz(sgn * 1e-7).0 - m0).abs();
                println!("{mode:?} Fz {fz} phit {sgn:+}: Mz(0) = {m0:.6} N·m, |dMz| {d5:.3e} (1e-5) {d7:.3e} (1e-7)");
                // First order: 100x smaller h gives ~100x smaller change (allow 50x + rounding).
                // (A jump at 0, as a wrong limit would give, keeps d7 ≈ d5.)
                assert!(d7 <= d5 / 50.0 + 1e-9 * m0.abs().max(1.0), "{d5} {d7}");
            }
        }
    }
}

#[test]
fn turn_slip_without_residual_torque_reduces_to_plain_mode_at_zero_spin() {
    // The F3 front file has no residual torque (QDZ6..QDZ11 = 0, so Dr = 0 and Kzgr0 = 0).
    // MFeval 4.0 gives Mz = 0·Inf = NaN for every row in mode 122 with such a file. With
    // phit = 0 and gamma = 0 the spin is zero, every zeta factor is 1 (book 4.E-turn-slip
    // definitions) and Mzr = 0, so Mz must equal the mode-121 value.
    let t = Tyre::from_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312/tyres/front.tir"),
    )
    .unwrap();
    for &(fz, k, a) in &[(1177.2, 0.0, 0.04), (2600.0, 0.05, -0.08)] {
        let i = TyreInput::new(fz, k, a, 0.0, 0.0, 30.0);
        let plain = t.evaluate(&i, Mode::M121);
        let ts = t.evaluate(&i, Mode::from_mfeval(122).unwrap());
        assert_eq!(ts.mzr, 0.0);
        assert!(
            (ts.mz - plain.mz).abs() <= 1e-9 * plain.mz.abs(),
            "{} vs {}",
            ts.mz,
            plain.mz
        );
        assert!((ts.fy - plain.fy).abs() <= 1e-9 * plain.fy.abs());
        // With turn slip on, Mz stays finite too (not MFeval's NaN).
        let turning = t.evaluate(
            &TyreInput {
                phit_per_m: 0.2,
                ..i
            },
            Mode::from_mfeval(122).unwrap(),
        );
        assert!(turning.mz.is_finite(), "{turning:?}");
    }
}

#[test]
fn inflation_pressure_terms_hand_calculation() {
    // Every reference file runs at INFLPRES = NOMPRES (dpi = 0), so the pressure terms are
    // checked here instead: book eqs. 4.E13, 4.E15, 4.E17, 4.E22, 4.E25 (Pacejka 2012), paper
    // eq. A48 (My) and eq. 9 (contact length), written out by hand at 2.2 and 3.1 bar.
    let t = mf61();
    let p = &t.p;
    let fz = 4321.0;
    let vx = 12.0;
    for pr in [220000.0, 310000.0] {
        let i = TyreInput {
            pressure_pa: Some(pr),
            ..TyreInput::new(fz, 0.0, 0.0, 0.0, 0.0, vx)
        };
        let o = t.evaluate(&i, Mode::M111);
        let dpi = (pr - p.NOMPRES) / p.NOMPRES;
        let fz0 = p.FNOMIN; // LFZO = 1
        let dfz = (fz - fz0) / fz0;
        let mux = (p.PDX1 + p.PDX2 * dfz) * (1.0 + p.PPX3 * dpi + p.PPX4 * dpi * dpi);
        let muy = (p.PDY1 + p.PDY2 * dfz) * (1.0 + p.PPY3 * dpi + p.PPY4 * dpi * dpi);
        let kxk = fz
            * (p.PKX1 + p.PKX2 * dfz)
            * (p.PKX3 * dfz).exp()
            * (1.0 + p.PPX1 * dpi + p.PPX2 * dpi * dpi);
        let kya = p.PKY1
            * fz0
            * (1.0 + p.PPY1 * dpi)
            * (p.PKY4 * (fz / (fz0 * p.PKY2 * (1.0 + p.PPY2 * dpi))).atan()).sin();
        // Rolling resistance at kappa = 0 (no low-speed reduction: |Vx| > VXLOW), given Fx.
        let v = vx / p.LONGVL;
        let my = -p.UNLOADED_RADIUS
            * fz0
            * (p.QSY1 + p.QSY2 * o.fx / fz0 + p.QSY3 * v.abs() + p.QSY4 * v.powi(4))
            * (fz / fz0).powf(p.QSY7)
            * (pr / p.NOMPRES).powf(p.QSY8);
        // Contact length 2a with the pressure-dependent vertical stiffness Cz(1 + PFZ1 dpi).
        let q = fz / (p.VERTICAL_STIFFNESS * (1.0 + p.PFZ1 * dpi) * p.UNLOADED_RADIUS);
        let a2 = 2.0 * p.UNLOADED_RADIUS * (p.Q_RA2 * q + p.Q_RA1 * q.sqrt());
        for (what, ours, hand) in [
            ("mux", o.mux, mux),
            ("muy", o.muy, muy),
            ("Kxk", o.kxk_n, kxk),
            ("Kya", o.kya_nprad, kya),
            ("My", o.my, my),
            ("2a", o.contact_length_m, a2),
        ] {
            assert!(
                (ours - hand).abs() <= 1e-12 * hand.abs(),
                "{pr} Pa {what}: {ours} vs hand {hand}"
            );
        }
        // And the pressure really acts (the terms are not all zero in this file).
        let nominal = t.evaluate(&TyreInput::new(fz, 0.0, 0.0, 0.0, 0.0, vx), Mode::M111);
        assert!((o.kya_nprad / nominal.kya_nprad - 1.0).abs() > 0.01);
    }
}

#[test]
fn pure_fy_mz_mx_hand_calculation_on_the_f3_file() {
    // A file not in the reference folder (F3 front: no shifts, PKY4 = 2, constant Ey, no
    // residual torque, Et = 0), mode 111 (alpha, not tan alpha), gamma = kappa = 0, off-grid
    // point. Book eqs. 4.E19–4.E30 (Fy), 4.E31–4.E43 (trail), Besselink 2010 eq. 49 (Mx).
    let t = Tyre::from_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../vehicles/f312/tyres/front.tir"),
    )
    .unwrap();
    let p = &t.p;
    assert_eq!(
        (p.PHY1, p.PVY1, p.PEY3, p.QEZ1, p.QHZ1, p.QDZ6, p.QSX1, p.QSX4),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        "the hand formulas below assume these are zero"
    );
    let (fz0, r0) = (p.FNOMIN, p.UNLOADED_RADIUS);
    for &(fz, alpha, vx) in &[(1777.0, 0.0731, 23.0), (3350.0, -0.151, 41.0)] {
        let dfz = (fz - fz0) / fz0;
        let kya = p.PKY1 * fz0 * (2.0 * (fz / (p.PKY2 * fz0)).atan()).sin();
        let dy = (p.PDY1 + p.PDY2 * dfz) * fz;
        let (cy, ey) = (p.PCY1, p.PEY1 + p.PEY2 * dfz);
        let by = kya / (cy * dy);
        let ba = by * alpha;
        let fy = dy * (cy * (ba - ey * (ba - ba.atan())).atan()).sin();
        let dt = p.QDZ1 * fz * r0 / fz0;
        let trail = dt * (p.QCZ1 * (p.QBZ1 * alpha).atan()).cos() * alpha.cos();
        let mz = -trail * fy;
        let mx = r0 * fz * p.QSX3 * fy / fz0;
        let o = t.evaluate(&TyreInput::new(fz, 0.0, alpha, 0.0, 0.0, vx), Mode::M111);
        // 1e-7: the model's eps guards (1e-6 added to C·D and to the speed) are not in the
        // hand formulas.
        for (what, ours, hand) in [
            ("Fy", o.fy, fy),
            ("t", o.trail_m, trail),
            ("Mz", o.mz, mz),
            ("Mx", o.mx, mx),
        ] {
            assert!(
                (ours - hand).abs() <= 1e-7 * hand.abs(),
                "Fz {fz} alpha {alpha}: {what} {ours} vs hand {hand}"
            );
        }
        // ISO-W: Fy opposes alpha; Mz is self-aligning while the trail is positive (the F3
        // trail crosses zero near 8 deg, so the 8.7 deg point has a small reversed Mz).
        assert!(
            o.fy * alpha < 0.0 && (trail <= 0.0 || o.mz * alpha > 0.0),
            "ISO-W signs"
        );
    }
}
