//! A rigsim logger MCAP file (`nodes/logger`: one JSON channel per topic, messages the serde JSON
//! of the `rigsim_schemas` types) mapped to standard channels.
//!
//! | standard channel | from |
//! |---|---|
//! | `t` | `vehicle/state` `header.sim_time_ns` (the physics' simulation clock) |
//! | `speed`, `ax`, `ay`, `yaw_rate`, `roll`, `throttle`, `brake_pressure`, `gear`, `rpm` | `vehicle/state` (speed_mps, acceleration_mps2[0..1] / g, angular_velocity_rad_s[2], orientation_rad[0], …) |
//! | `steer_angle` | `vehicle/state` `steering_wheel_angle_rad` |
//! | `fz_*`, `alpha_*` | `vehicle/state` `corners[i].fz_n`, `slip_angle_rad` |
//! | `steer_torque` | `steering/torque` `−column_torque_nm` (the driver's torque as a column sensor reports it, as `rigsim sim` writes it) at its `sim_time_ns` |
//! | `throttle_demand` [%], `brake_demand` [bar] (not standard) | `driver/inputs` throttle, brake_bar |
//! | `wheel_angle` [deg], `wheel_torque` [Nm] (not standard) | `wheel/state` angle_rad, motor_torque_nm (what the driver felt) |
//!
//! Driver inputs and wheel state come from processes that may not know the simulation clock
//! (`sim_time_ns = 0` from real pedals), so their time is the message's publish time
//! (`header.sent_mono_ns`, one monotonic clock on one PC) shifted onto simulation time by the
//! median offset between the two clocks over the vehicle-state messages.
//!
//! Wheel speeds are not mapped: the log holds wheel spin [rad/s] but not the effective rolling
//! radius the standard `wheel_speed_*` channels [km/h] are made with.

use super::assemble::{Series, Source, TimeColumn, Timeline};
use crate::error::ImportError;
use crate::units::G0;
use rigsim_schemas::{DriverInputs, Header, SteeringTorque, VehicleState, WheelState};
use serde::de::DeserializeOwned;
use std::path::Path;

const KMH: f64 = 3.6;

/// The messages of the one topic whose key ends with `/suffix`, in file order, with their row
/// (message number) and publish time.
fn messages<T: DeserializeOwned>(
    file: &Path,
    bytes: &[u8],
    suffix: &str,
) -> Result<(String, Vec<(usize, T)>), ImportError> {
    let err = |message: String| ImportError::Mcap {
        file: file.to_path_buf(),
        message,
    };
    let stream =
        mcap::MessageStream::new(bytes).map_err(|e| err(format!("not readable as MCAP: {e}")))?;
    let mut topic: Option<String> = None;
    let mut out = Vec::new();
    for m in stream {
        let m = m.map_err(|e| err(format!("not readable as MCAP: {e}")))?;
        let t = m.channel.topic.as_str();
        if m.channel.message_encoding != "json"
            || !(t == suffix || t.ends_with(&format!("/{suffix}")))
        {
            continue;
        }
        match &topic {
            None => topic = Some(t.to_string()),
            Some(first) if first != t => {
                return Err(err(format!(
                    "two topics end with '{suffix}': {first} and {t} (two rigs in one file?)"
                )))
            }
            _ => {}
        }
        let row = out.len() + 1;
        let msg: T = serde_json::from_slice(&m.data).map_err(|e| {
            err(format!(
                "message {row} of {t}: not a valid {suffix} message ({e}; a NaN is logged as null)"
            ))
        })?;
        out.push((row, msg));
    }
    Ok((topic.unwrap_or_default(), out))
}

fn timeline(topic: &str, name: &str, unit: &str, rows: Vec<usize>, t: Vec<f64>) -> Timeline {
    Timeline {
        name: name.into(),
        unit: unit.into(),
        at: TimeColumn::Topic(topic.into()),
        rows,
        t,
    }
}

fn sim_s(h: &Header) -> f64 {
    h.sim_time_ns as f64 * 1e-9
}

pub fn read(file: &Path) -> Result<Source, ImportError> {
    let bytes = std::fs::read(file).map_err(|source| ImportError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    let (vs_topic, vs) = messages::<VehicleState>(file, &bytes, "vehicle/state")?;
    if vs.len() < 2 {
        return Err(ImportError::Missing {
            file: file.to_path_buf(),
            wanted: "'t' [s]".into(),
            hint: format!(
                ": {} vehicle/state message(s) in the log; the standard channels are made from them",
                vs.len()
            ),
        });
    }
    let mut src = Source::default();
    src.timelines.push(timeline(
        &vs_topic,
        "header.sim_time_ns",
        "ns",
        vs.iter().map(|(r, _)| *r).collect(),
        vs.iter().map(|(_, m)| sim_s(&m.header)).collect(),
    ));
    let push = |src: &mut Source, tl: usize, name: &str, unit: &str, y: Vec<f64>| {
        src.series.push(Series {
            name: name.into(),
            unit: unit.into(),
            timeline: tl,
            y,
        })
    };
    let col = |f: &dyn Fn(&VehicleState) -> f64| vs.iter().map(|(_, m)| f(m)).collect::<Vec<f64>>();
    push(&mut src, 0, "speed", "km/h", col(&|m| m.speed_mps * KMH));
    push(
        &mut src,
        0,
        "steer_angle",
        "deg",
        col(&|m| m.steering_wheel_angle_rad.to_degrees()),
    );
    push(
        &mut src,
        0,
        "ay",
        "g",
        col(&|m| m.acceleration_mps2[1] / G0),
    );
    push(
        &mut src,
        0,
        "ax",
        "g",
        col(&|m| m.acceleration_mps2[0] / G0),
    );
    push(
        &mut src,
        0,
        "yaw_rate",
        "deg/s",
        col(&|m| m.angular_velocity_rad_s[2].to_degrees()),
    );
    push(&mut src, 0, "throttle", "%", col(&|m| m.throttle * 100.0));
    push(&mut src, 0, "brake_pressure", "bar", col(&|m| m.brake_bar));
    push(&mut src, 0, "gear", "-", col(&|m| m.gear as f64));
    push(&mut src, 0, "rpm", "rpm", col(&|m| m.engine_rpm));
    push(
        &mut src,
        0,
        "roll",
        "deg",
        col(&|m| m.orientation_rad[0].to_degrees()),
    );
    for (i, c) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
        push(
            &mut src,
            0,
            &format!("fz_{c}"),
            "N",
            col(&|m| m.corners[i].fz_n),
        );
    }
    for (i, c) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
        push(
            &mut src,
            0,
            &format!("alpha_{c}"),
            "deg",
            col(&|m| m.corners[i].slip_angle_rad.to_degrees()),
        );
    }

    let (st_topic, st) = messages::<SteeringTorque>(file, &bytes, "steering/torque")?;
    if st.len() >= 2 {
        src.timelines.push(timeline(
            &st_topic,
            "header.sim_time_ns",
            "ns",
            st.iter().map(|(r, _)| *r).collect(),
            st.iter().map(|(_, m)| sim_s(&m.header)).collect(),
        ));
        let tl = src.timelines.len() - 1;
        push(
            &mut src,
            tl,
            "steer_torque",
            "Nm",
            st.iter().map(|(_, m)| -m.column_torque_nm).collect(),
        );
    }

    // Publish time → simulation time, by the median offset seen on vehicle/state.
    let mut offsets: Vec<f64> = vs
        .iter()
        .map(|(_, m)| sim_s(&m.header) - m.header.sent_mono_ns as f64 * 1e-9)
        .collect();
    let mid = offsets.len() / 2;
    let offset = *offsets.select_nth_unstable_by(mid, f64::total_cmp).1;
    let on_sim = |h: &Header| h.sent_mono_ns as f64 * 1e-9 + offset;

    let (di_topic, di) = messages::<DriverInputs>(file, &bytes, "driver/inputs")?;
    if di.len() >= 2 {
        src.timelines.push(timeline(
            &di_topic,
            "header.sent_mono_ns",
            "ns",
            di.iter().map(|(r, _)| *r).collect(),
            di.iter().map(|(_, m)| on_sim(&m.header)).collect(),
        ));
        let tl = src.timelines.len() - 1;
        push(
            &mut src,
            tl,
            "throttle_demand",
            "%",
            di.iter().map(|(_, m)| m.throttle * 100.0).collect(),
        );
        push(
            &mut src,
            tl,
            "brake_demand",
            "bar",
            di.iter().map(|(_, m)| m.brake_bar).collect(),
        );
    }
    let (ws_topic, ws) = messages::<WheelState>(file, &bytes, "wheel/state")?;
    if ws.len() >= 2 {
        src.timelines.push(timeline(
            &ws_topic,
            "header.sent_mono_ns",
            "ns",
            ws.iter().map(|(r, _)| *r).collect(),
            ws.iter().map(|(_, m)| on_sim(&m.header)).collect(),
        ));
        let tl = src.timelines.len() - 1;
        push(
            &mut src,
            tl,
            "wheel_angle",
            "deg",
            ws.iter().map(|(_, m)| m.angle_rad.to_degrees()).collect(),
        );
        push(
            &mut src,
            tl,
            "wheel_torque",
            "Nm",
            ws.iter().map(|(_, m)| m.motor_torque_nm).collect(),
        );
    }
    Ok(src)
}
