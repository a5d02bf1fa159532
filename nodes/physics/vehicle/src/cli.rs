//! `rigsim vehicle ...` commands (wired into the root `rigsim` binary; the crate's `vehicle` example
//! runs the same code). [`run_to`] writes to any `Write`, so tests read the real output.

use crate::rfactor_pm;
use crate::summary::Summary;
use crate::Vehicle;
use anyhow::Context;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Vehicle data and kinematics commands.
#[derive(Debug, clap::Subcommand)]
pub enum VehicleCommand {
    /// Static loads, CG, roll stiffness, static kinematics per corner, steering, aero loads.
    Info {
        /// Vehicle directory (holds setup.toml), e.g. vehicles/f312.
        dir: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Write the rFactor suspension (.pm) file generated from the hardpoints.
    ExportPm {
        /// Vehicle directory.
        dir: PathBuf,
        /// Output file, e.g. F312.pm.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs a command, printing to stdout. A closed pipe (`rigsim vehicle info ... | head`) ends the
/// output quietly instead of panicking in `println!`.
pub fn run(cmd: VehicleCommand) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    match run_to(cmd, &mut stdout.lock()) {
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(())
        }
        r => r,
    }
}

/// Runs a command, writing its output to `out`.
pub fn run_to(cmd: VehicleCommand, out: &mut dyn Write) -> anyhow::Result<()> {
    match cmd {
        VehicleCommand::Info { dir, json } => {
            let v = Vehicle::load(&dir)?;
            let summary = Summary::compute(&v)?;
            // Wall-clock timing of the K&C build is measured here, at the edge, for information only.
            let t0 = Instant::now();
            let tables = v.build_kc_tables()?;
            let secs = t0.elapsed().as_secs_f64();
            let nodes: usize = tables.corners.iter().map(|t| t.nodes()).sum();
            if json {
                let mut value = serde_json::to_value(&summary)?;
                value["kc_table"] = serde_json::json!({ "nodes": nodes, "build_time_s": secs });
                writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
            } else {
                write!(out, "{}", render_text(&summary))?;
                writeln!(
                    out,
                    "K&C tables: {nodes} grid nodes over 4 corners solved in {:.1} ms",
                    secs * 1e3
                )?;
            }
            Ok(())
        }
        VehicleCommand::ExportPm { dir, out: path } => {
            let v = Vehicle::load(&dir)?;
            let text = rfactor_pm::export_pm(&v)?;
            write_atomically(&path, &text)
                .with_context(|| format!("writing {}", path.display()))?;
            writeln!(out, "wrote {} ({} bytes)", path.display(), text.len())?;
            Ok(())
        }
    }
}

/// Writes through a temporary file in the same directory and renames, so a failure leaves no
/// half-written file.
fn write_atomically(path: &std::path::Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("pm.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

/// Human-readable `info` output.
pub fn render_text(s: &Summary) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", s.name);
    let _ = writeln!(o, "mass {:.1} kg (sprung {:.1} kg), front weight {:.1} %, CG height {:.0} mm, CG at x = {:.3} m from the front axle",
        s.total_mass_kg, s.sprung_mass_kg, s.front_weight_fraction * 100.0, s.cg_height_m * 1e3, s.cg_m[0]);
    let _ = writeln!(
        o,
        "wheelbase {:.0} mm, track (contact points) front {:.1} mm / rear {:.1} mm",
        s.wheelbase_m * 1e3,
        s.front_track_m * 1e3,
        s.rear_track_m * 1e3
    );
    let _ = writeln!(o, "roll stiffness front {:.0} / rear {:.0} N*m/deg: {:.1} % front (setup-sheet target {:.1} %)",
        s.roll_stiffness_front_n_m_per_deg, s.roll_stiffness_rear_n_m_per_deg, s.front_roll_stiffness_fraction * 100.0, s.front_roll_stiffness_fraction_target * 100.0);
    let _ = writeln!(o, "steering ratio {:.2}:1 (steering-arm lever {:.1} mm / pinion radius), Ackermann at 10 mm rack: {}",
        s.steering_ratio, s.steering_arm_lever_mm, s.ackermann_percent_at_10mm_rack.map_or("-".to_string(), |a| format!("{a:.0} %")));
    let _ = writeln!(
        o,
        "roll centre height front {:.1} mm / rear {:.1} mm; anti-dive {:.1} %, anti-squat {:.1} %",
        s.front_roll_centre_height_mm,
        s.rear_roll_centre_height_mm,
        s.anti_dive_percent,
        s.anti_squat_percent
    );
    let _ = writeln!(o, "\ncorner  load_N  camber  toe    caster  KPI    trail_mm scrub_mm kp_off_mm  spring_MR  damper_MR  wheel_rate_N/mm  camber_gain  bump_toe_in");
    for (name, c) in [("fl", &s.fl), ("fr", &s.fr), ("rl", &s.rl), ("rr", &s.rr)] {
        let _ = writeln!(o, "{name:<6} {:7.1} {:6.2} {:6.3} {:6.2} {:6.2} {:8.1} {:8.1} {:9.1} {:10.3} {:10.3} {:12.1} {:12.3} {:12.4}",
            c.static_load_n, c.camber_deg, c.toe_deg, c.caster_deg, c.kpi_deg, c.mechanical_trail_mm, c.scrub_radius_mm,
            c.kingpin_offset_at_wheel_centre_mm, c.spring_motion_ratio, c.damper_motion_ratio, c.wheel_rate_n_per_mm,
            c.camber_gain_deg_per_10mm, c.bump_toe_in_deg_per_10mm);
    }
    let _ = writeln!(o, "(angles in deg, toe positive in; camber gain and bump toe-in in deg per 10 mm of bump; spring MR front in rad of rocker per m of wheel travel, rear m/m)");
    for a in &s.aero {
        let _ = writeln!(
            o,
            "aero at {:.0} km/h: downforce front {:.0} N, rear {:.0} N, drag {:.0} N",
            a.speed_kmh, a.front_downforce_n, a.rear_downforce_n, a.drag_n
        );
    }
    o
}
