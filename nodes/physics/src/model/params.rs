//! The model's constants derived from a setup (SI, vehicle frame: origin on the ground at the
//! front axle), computed once when the model is built.

use super::{axle_of, ModelError, DT, G};
use crate::bore_torque::BoreParams;
use crate::setup::Setup;
use nalgebra::Vector3;
use rigsim_tyre::relax::RelaxationParams;
use rigsim_tyre::{Mode, TyreInput};
use rigsim_vehicle::{Axle, Corner, Spring, Vehicle};

/// Derived constants of a setup (SI, vehicle frame: origin on the ground at the front axle).
#[derive(Debug, Clone)]
pub(super) struct Params {
    pub(super) h: f64,
    pub(super) substeps: usize,
    pub(super) m_total: f64,
    pub(super) m_sprung: f64,
    pub(super) m_unsprung: [f64; 4],
    /// Body inertia about the CG's roll, pitch and yaw axes (diagonal) [kg·m²]; yaw includes the
    /// unsprung masses, which yaw with the body.
    pub(super) inertia: [f64; 3],
    /// CG, vehicle frame [m].
    pub(super) cg: Vector3<f64>,
    /// Design wheel centres, vehicle frame [m].
    pub(super) design_wc: [Vector3<f64>; 4],
    pub(super) spring_rate: [f64; 4],
    pub(super) rotational: [bool; 4],
    pub(super) damper: [f64; 4],
    /// ARB per axle [N/m of travel difference].
    pub(super) arb: [f64; 2],
    pub(super) preload: [f64; 4],
    pub(super) fz_static: [f64; 4],
    pub(super) r0: [f64; 2],
    pub(super) kz: [f64; 2],
    pub(super) cz: [f64; 2],
    pub(super) j_wheel: [f64; 4],
    pub(super) pinion_r: f64,
    pub(super) rack_max: f64,
    pub(super) axle_x: [f64; 2],
    /// Static ride heights front / rear [m] (setup.toml): the ride heights of the reset state.
    pub(super) ride_height0: [f64; 2],
    /// Height of the reset state's body over its design position [m] (the tyres' static
    /// deflection, mean of the four corners): the body height at which the ride heights are
    /// `ride_height0`.
    pub(super) static_offset: f64,
    pub(super) relax: [RelaxationParams; 2],
    /// Bore-torque model per axle (front, rear).
    pub(super) bore: [BoreParams; 2],
}

/// The constants of `setup` with its tyres (front, rear; the options applied): refuses unsprung
/// masses over the total and tyres without a usable radius or vertical stiffness.
pub(super) fn params(setup: &Setup, tyres: &[rigsim_tyre::Tyre; 2]) -> Result<Params, ModelError> {
    let v: &Vehicle = &setup.vehicle;
    let bad = |m: String| ModelError::Invalid(m);
    let m = &v.masses;
    let refs = v.frame_refs();
    let cg = refs.cg_vehicle(m.cg_height_m);
    let mut design_wc = [Vector3::zeros(); 4];
    let mut contact = [Vector3::zeros(); 4];
    let mut spring_rate = [0.0; 4];
    let mut rotational = [false; 4];
    let mut damper = [0.0; 4];
    let mut fz_static = [0.0; 4];
    let mut m_unsprung = [0.0; 4];
    let mut j_wheel = [0.0; 4];
    for (i, c) in Corner::ALL.iter().enumerate() {
        let kc = setup.kc.corner_kc(*c, 0.0, 0.0);
        design_wc[i] = kc.wheel_centre_m;
        contact[i] = kc.contact_point_m;
        spring_rate[i] = v.spring_rate_si(*c);
        rotational[i] = matches!(v.spring(*c), Spring::Rotational { .. });
        damper[i] = v.damper_coefficient_n_s_per_m(*c);
        fz_static[i] = v.static_wheel_load_n(*c);
        let front = c.axle() == Axle::Front;
        m_unsprung[i] = m.unsprung_kg(front);
        j_wheel[i] = if front {
            m.front_corner.wheel_spin_inertia_kg_m2
        } else {
            m.rear_corner.wheel_spin_inertia_kg_m2
        };
    }
    let track = [contact[0].y - contact[1].y, contact[2].y - contact[3].y];
    let o = &setup.options;
    let arb = [
        v.arb_roll_stiffness_n_m_per_rad(Axle::Front) * o.arb_front_scale / (track[0] * track[0]),
        v.arb_roll_stiffness_n_m_per_rad(Axle::Rear) * o.arb_rear_scale / (track[1] * track[1]),
    ];
    let preload: Vec<f64> = (0..4).map(|i| fz_static[i] - m_unsprung[i] * G).collect();
    let m_total = m.total_kg;
    let m_sprung = m_total - m_unsprung.iter().sum::<f64>();
    if m_sprung.is_nan() || m_sprung <= 0.0 {
        return Err(bad(format!(
            "unsprung masses {:?} kg exceed the total {m_total} kg",
            m_unsprung
        )));
    }
    let mut izz = m.chassis_inertia_kg_m2[2];
    for i in 0..4 {
        let r = design_wc[i] - cg;
        izz += m_unsprung[i] * (r.x * r.x + r.y * r.y);
    }
    let t = tyres;
    let r0 = [t[0].p.UNLOADED_RADIUS, t[1].p.UNLOADED_RADIUS];
    let kz = [t[0].p.VERTICAL_STIFFNESS, t[1].p.VERTICAL_STIFFNESS];
    for a in 0..2 {
        if !(r0[a] > 0.1 && kz[a] > 1e4) {
            return Err(bad(format!(
                "tyre {a}: UNLOADED_RADIUS {} m / VERTICAL_STIFFNESS {} N/m not usable",
                r0[a], kz[a]
            )));
        }
    }
    Ok(Params {
        h: DT / o.substeps as f64,
        substeps: o.substeps,
        m_total,
        m_sprung,
        m_unsprung,
        inertia: [m.chassis_inertia_kg_m2[0], m.chassis_inertia_kg_m2[1], izz],
        cg,
        design_wc,
        spring_rate,
        rotational,
        damper,
        arb,
        preload: [preload[0], preload[1], preload[2], preload[3]],
        fz_static,
        r0,
        kz,
        cz: [t[0].p.VERTICAL_DAMPING, t[1].p.VERTICAL_DAMPING],
        j_wheel,
        pinion_r: v.steering.pinion_radius_m(),
        rack_max: v.steering.rack_travel_max_m,
        axle_x: [refs.axle_x_m(Axle::Front), refs.axle_x_m(Axle::Rear)],
        ride_height0: v.setup.static_setup.ride_height_m,
        static_offset: (0..4)
            .map(|i| {
                let a = axle_of(i);
                (r0[a] - fz_static[i] / kz[a] - design_wc[i].z) / 4.0
            })
            .sum(),
        relax: [
            RelaxationParams::from_tyre(&t[0]),
            RelaxationParams::from_tyre(&t[1]),
        ],
        bore: [
            bore_params(&t[0], fz_static[0], o.tyre.low_speed_blend_mps),
            bore_params(&t[1], fz_static[2], o.tyre.low_speed_blend_mps),
        ],
    })
}

/// The bore-torque constants of a tyre at its static load `fz` (bore_torque.rs): patch half
/// length, cornering stiffness and relaxation length as the Magic Formula gives them there.
fn bore_params(tyre: &rigsim_tyre::Tyre, fz: f64, blend_speed_mps: f64) -> BoreParams {
    let o = tyre.evaluate(
        &TyreInput::new(fz, 0.0, 0.0, 0.0, 0.0, tyre.p.LONGVL),
        Mode::M121,
    );
    BoreParams {
        half_length_m: 0.5 * o.contact_length_m,
        reference_load_n: fz,
        cornering_stiffness_n_per_rad: o.kya_nprad.abs(),
        relaxation_length_m: o.sigmay_m,
        blend_speed_mps,
    }
}
