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
            // Bit-identical (NaN included: turn slip with zero Kzgr0 gives MFeval's NaN Mz).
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
