//! The job list of a sweep: one [`SweepJobSpec`] per row, on the caller's copy of the vehicle
//! (and, for a lap sweep, of the track).

use crate::file::{Column, Sweep};
use crate::lap::TrackBase;
use crate::run::Base;
use rigsim_schemas::{SweepJobSpec, SweepParam, SweepSetting, SweepTrack};
use rigsim_vehicle::Spring;

/// Every run of `sweep` on `base`, in row order. Refuses a spring unit that does not fit the
/// vehicle's spring on that axle (a rotational rate for a coil spring, or the other way round),
/// and a lap sweep without its track loaded (`track`: the sweep file's track, `None` for a
/// manoeuvre).
pub fn jobs(
    sweep: &Sweep,
    base: &Base,
    track: Option<&TrackBase>,
) -> Result<Vec<SweepJobSpec>, String> {
    for c in &sweep.columns {
        check_spring_kind(c, base)?;
    }
    let track = match (&sweep.track, track) {
        (None, _) => None,
        (Some(want), Some(t)) if *want == t.path => Some(SweepTrack {
            path: t.path.clone(),
            digest: t.digest,
        }),
        (Some(want), t) => {
            return Err(format!(
                "the sweep laps {want}, but {} is loaded",
                t.map_or("no track".into(), |t| t.path.clone())
            ))
        }
    };
    Ok(sweep
        .rows
        .iter()
        .map(|row| SweepJobSpec {
            vehicle: sweep.vehicle.clone(),
            vehicle_digest: base.digest,
            manoeuvre: sweep.manoeuvre,
            speed_mps: sweep.speed_mps,
            duration_s: sweep.duration_s,
            spin_sideslip_rad: sweep.spin_sideslip_rad,
            settings: sweep
                .columns
                .iter()
                .zip(row)
                .map(|(c, &value)| SweepSetting {
                    param: c.param,
                    value,
                })
                .collect(),
            track: track.clone(),
        })
        .collect())
}

fn check_spring_kind(c: &Column, base: &Base) -> Result<(), String> {
    let (axle, spring) = match c.param {
        SweepParam::FrontSpringRate => ("front", base.setup.vehicle.springs.front),
        SweepParam::RearSpringRate => ("rear", base.setup.vehicle.springs.rear),
        _ => return Ok(()),
    };
    let rotational = matches!(spring, Spring::Rotational { .. });
    if rotational != c.rotational {
        let (has, wants) = if rotational {
            ("rotational (torsion)", "N*m/rad, N*m/deg or kg*m/deg")
        } else {
            ("linear (coil)", "N/m, N/mm or lbf/in")
        };
        return Err(format!(
            "parameter {}: unit `{}` does not fit vehicle {}'s {axle} spring, which is {has} \
             (springs.toml {axle}.kind): expected {wants}",
            c.name, c.unit, base.name
        ));
    }
    Ok(())
}
