//! Issue 5 §6 fidelity report: the three thesis manoeuvres through `manoeuvre::run` and the
//! steering metrics, printed next to the real-car values of thesis Tables 6.1–6.6.
//! `cargo run -p rigsim-physics --release --example fidelity [-- vehicles/f312]`
use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
use rigsim_physics::metrics::{steering_metrics, Selection};
use rigsim_physics::{Model, Setup};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| "vehicles/f312".into());
    let setup = Setup::load(&dir)?;
    // (name, manoeuvre, speed, real-car deg/g, real-car Nm/g)
    let cases = [
        (
            "weave 210 km/h (12 deg, 0.5 Hz)",
            Manoeuvre::Weave {
                amplitude_deg: 12.0,
                freq_hz: 0.5,
            },
            210.0,
            5.0434,
            8.0317,
        ),
        (
            "constant radius 230 km/h (R 185 m, right)",
            Manoeuvre::ConstantRadius { radius_m: -185.0 },
            230.0,
            7.8128,
            7.5340,
        ),
        (
            "constant radius 150 km/h (R 90 m, left)",
            Manoeuvre::ConstantRadius { radius_m: 90.0 },
            150.0,
            12.5804,
            4.3230,
        ),
    ];
    println!(
        "{:<44} {:>7} {:>10} {:>10} {:>10} {:>10}",
        "run", "max|ay|", "SS deg/g", "real", "TG Nm/g", "real"
    );
    for (name, man, kmh, ss_real, tg_real) in cases {
        let mut m = Model::new(setup.clone())?;
        let ch = run(
            &mut m,
            &RunSpec {
                manoeuvre: man,
                speed_kmh: kmh,
                duration_s: 20.0,
                log_hz: 100.0,
            },
        );
        let c = |n: &str| ch.column(n).unwrap();
        let r = steering_metrics(
            c("t"),
            c("ay"),
            c("steer_angle"),
            c("steer_torque"),
            Selection {
                from_s: Some(1.0),
                ..Default::default()
            },
            name,
        )?;
        let max_ay = c("ay").iter().fold(0.0f64, |a, v| a.max(v.abs()));
        println!(
            "{:<44} {:>7.2} {:>10.2} {:>10.2} {:>10.2} {:>10.2}",
            name,
            max_ay,
            r.steering_sensitivity.gradient,
            ss_real,
            r.steering_torque_gradient.gradient,
            tg_real
        );
        let st = m.state().steering;
        println!(
            "    end state: column {:.2} Nm = aligning {:.2} + trail {:.2} + jacking {:.2} + scrub {:.2} + column {:.2}; road-wheel steer fl/fr {:.2}/{:.2} deg",
            st.column_torque_nm, st.parts_nm.aligning, st.parts_nm.trail, st.parts_nm.jacking, st.parts_nm.scrub, st.column_part_nm,
            m.state().corners[0].steer.to_degrees(), m.state().corners[1].steer.to_degrees()
        );
    }
    Ok(())
}
