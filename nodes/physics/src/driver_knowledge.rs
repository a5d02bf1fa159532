//! What the autonomous driver is told about the car, computed from the vehicle files (the same
//! [`Setup`] the physics steps), so a changed car is driven as that car — not with assumed
//! Formula-3 figures. Static figures: loads at rest, tyres at those loads and zero camber,
//! aero at 200 km/h on the static ride heights.

use crate::setup::Setup;
use rigsim_driver::VehicleKnowledge;
use rigsim_tyre::{analysis, Mode, TyreInput};
use rigsim_vehicle::summary::Summary;

/// Speed at which the downforce is read to get Cz·A [km/h] (the aero map is evaluated at the
/// static ride heights, so the figure does not depend on this speed beyond the map's shape).
const AERO_SPEED_KMH: f64 = 200.0;

/// The driver's knowledge of `setup`. Fails only if the static kinematics cannot be solved
/// (which `Setup::load` has already checked).
pub fn driver_knowledge(setup: &Setup) -> Result<VehicleKnowledge, String> {
    let s = Summary::compute(&setup.vehicle).map_err(|e| format!("static kinematics: {e}"))?;
    // The tyres as the model runs them (the setup's `[tyre]` options applied).
    let tyres = crate::model_tyres::ModelTyres::build(setup).map_err(|e| e.to_string())?;
    let [front, rear] = &tyres.mf;
    let fz_f = 0.5 * (s.fl.static_load_n + s.fr.static_load_n);
    let fz_r = 0.5 * (s.rl.static_load_n + s.rr.static_load_n);
    let at = |fz: f64| TyreInput::new(fz, 0.0, 0.0, 0.0, 0.0, AERO_SPEED_KMH / 3.6);
    let out_f = front.evaluate(&at(fz_f), Mode::M121);
    let out_r = rear.evaluate(&at(fz_r), Mode::M121);
    let mu_f = analysis::peak_lateral(front, fz_f, 0.0, Mode::M121).1;
    let mu_r = analysis::peak_lateral(rear, fz_r, 0.0, Mode::M121).1;
    // Cz·A from the downforce at the static ride heights: F = ½ ρ v² Cz·A.
    let v = &setup.vehicle;
    let speed = AERO_SPEED_KMH / 3.6;
    let rh = v.setup.static_setup.ride_height_m;
    let loads = v.aero.loads(speed, rh[0], rh[1]);
    let o = &setup.options;
    let cla_m2 = (loads.front_downforce_n * o.front_downforce_scale
        + loads.rear_downforce_n * o.rear_downforce_scale)
        / (0.5 * v.aero.air_density_kg_per_m3 * speed * speed);
    // Peak power at the wheels: max over the full-throttle curve of T·ω, times the driveline
    // efficiency.
    let pt = &setup.powertrain;
    let power_w = pt
        .engine
        .curve_w
        .iter()
        .map(|&w| pt.engine_torque(w, 1.0) * w)
        .fold(0.0, f64::max)
        * pt.efficiency;
    // Brake force per bar at the contact patches: wheel torques at 1 bar over the rolling radius.
    let t = setup.brakes.wheel_torques(1.0);
    let brake_n_per_bar = (t[0] + t[1]) / out_f.re_m + (t[2] + t[3]) / out_r.re_m;
    Ok(VehicleKnowledge {
        mass_kg: s.total_mass_kg,
        wheelbase_m: s.wheelbase_m,
        front_weight_share: s.front_weight_fraction,
        front_cornering_stiffness_npr: 2.0 * out_f.kya_nprad.abs(),
        rear_cornering_stiffness_npr: 2.0 * out_r.kya_nprad.abs(),
        mu: mu_f.min(mu_r),
        cla_m2,
        power_w,
        brake_n_per_bar,
        steering_ratio: 1.0 / (s.steering_ratio * setup.options.steering.steering_ratio_scale),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn f312_knowledge_matches_the_vehicle_data() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/f312");
        let k = driver_knowledge(&Setup::load(&dir).unwrap()).unwrap();
        eprintln!("{k:?}");
        // Thesis Table 5.1 / masses.toml: 565 kg with driver, 42.2 % front; App. C: 2.8 m.
        assert!((k.mass_kg - 565.0).abs() < 1.0, "{}", k.mass_kg);
        assert!((k.front_weight_share - 0.422).abs() < 0.005);
        assert!((k.wheelbase_m - 2.8).abs() < 0.01);
        // Thesis §5.1.5: Cz·A 0.8384 + 1.3657 = 2.2041 m² (the aero map's reference point is the static
        // ride heights, 10 / 20 mm).
        assert!((k.cla_m2 - 2.2041).abs() < 0.01, "{}", k.cla_m2);
        // Steering ratio 12.443:1 by hand from the hardpoints: the steering-arm lever of the
        // formula in vehicle/tests/kinematics.rs (rotation about P7->P6 moving P8 along the tie
        // rod P5->P8, heading from the cambered spin axis P10->P9) is 97.056 mm, over the
        // 7.80 mm pinion radius (thesis §2.3.3); evaluated outside this code (by hand, in a
        // Python one-off of that formula). The solver differs from it by the 0.03 % bump-steer
        // coupling, so 0.15 % (0.02) is allowed.
        assert!(
            (1.0 / k.steering_ratio - 12.443).abs() < 0.02,
            "{}",
            1.0 / k.steering_ratio
        );
        // Sanity bounds that follow from the data, not tuned: a slick's μ in 1.2..2.5, brake
        // force per bar positive, power below the engine's peak torque × rev limit.
        assert!((1.2..2.5).contains(&k.mu), "{}", k.mu);
        assert!(
            k.brake_n_per_bar > 0.0
                && k.front_cornering_stiffness_npr > 0.0
                && k.rear_cornering_stiffness_npr > 0.0
        );
        let pt = Setup::load(&dir).unwrap().powertrain;
        let t_max = pt.engine.curve_t.iter().cloned().fold(0.0, f64::max);
        assert!(k.power_w > 0.0 && k.power_w < t_max * pt.engine.rev_limit_w);
    }
}
