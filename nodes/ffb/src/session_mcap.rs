//! Reads the torque of a session from a rigsim-logger MCAP file: the JSON channel whose topic
//! ends in `/steering/torque` (`column_torque_nm` [Nm]; `log_time` = receive time [ns] gives `t`),
//! and, when logged, `lap_distance_m` [m] of the newest `/vehicle/state` message before each
//! torque sample.

use crate::session_csv::{SessionError, TorqueSession};
use std::path::Path;

fn fmt_err(path: &Path, msg: String) -> SessionError {
    SessionError::Format {
        path: path.into(),
        msg,
    }
}

/// Reads a session from an MCAP file.
pub fn read_mcap(path: &Path) -> Result<TorqueSession, SessionError> {
    let bytes = std::fs::read(path).map_err(|e| fmt_err(path, format!("reading: {e}")))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| fmt_err(path, format!("not a readable MCAP file: {e}")))?;
    let mut s = TorqueSession::default();
    let mut dist: Vec<f64> = Vec::new();
    let mut last_dist: Option<f64> = None;
    let mut any_dist = false;
    let mut t0: Option<u64> = None;
    for (n, m) in stream.enumerate() {
        let m = m.map_err(|e| fmt_err(path, format!("message {n}: {e}")))?;
        if m.channel.message_encoding != "json" {
            continue;
        }
        let topic = &m.channel.topic;
        if topic.ends_with("/vehicle/state") {
            let v: serde_json::Value = serde_json::from_slice(&m.data)
                .map_err(|e| fmt_err(path, format!("{topic} message {n}: not JSON: {e}")))?;
            last_dist = v
                .get("lap_distance_m")
                .and_then(|d| d.as_f64())
                .filter(|d| d.is_finite());
            any_dist |= last_dist.is_some();
        } else if topic.ends_with("/steering/torque") {
            let v: serde_json::Value = serde_json::from_slice(&m.data)
                .map_err(|e| fmt_err(path, format!("{topic} message {n}: not JSON: {e}")))?;
            let tq = v
                .get("column_torque_nm")
                .and_then(|x| x.as_f64())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    fmt_err(
                        path,
                        format!("{topic} message {n}: no finite `column_torque_nm` [Nm]"),
                    )
                })?;
            let t0 = *t0.get_or_insert(m.log_time);
            s.t_s.push(m.log_time.saturating_sub(t0) as f64 * 1e-9);
            s.steer_torque_nm.push(tq);
            dist.push(last_dist.unwrap_or(f64::NAN));
        }
    }
    if s.t_s.is_empty() {
        return Err(fmt_err(
            path,
            "no JSON channel `.../steering/torque` with messages".into(),
        ));
    }
    // Receive times can tie or step back by a few µs between chunks; calibration needs strictly
    // increasing time, so order by time (stable) and drop exact duplicates' time ties by nudging 1 ns.
    let mut idx: Vec<usize> = (0..s.t_s.len()).collect();
    idx.sort_by(|a, b| s.t_s[*a].total_cmp(&s.t_s[*b]));
    let mut out = TorqueSession::default();
    let mut od = Vec::new();
    for i in idx {
        let mut t = s.t_s[i];
        if let Some(&prev) = out.t_s.last() {
            if t <= prev {
                t = prev + 1e-9;
            }
        }
        out.t_s.push(t);
        out.steer_torque_nm.push(s.steer_torque_nm[i]);
        od.push(dist[i]);
    }
    if any_dist {
        // Samples before the first vehicle state take the first known distance.
        let first = od.iter().copied().find(|d| d.is_finite()).unwrap_or(0.0);
        let mut last = first;
        for d in od.iter_mut() {
            if d.is_finite() {
                last = *d;
            } else {
                *d = last;
            }
        }
        out.lap_distance_m = Some(od);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn write_mcap(path: &Path, n: usize, with_state: bool) {
        let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
        let mut w = mcap::Writer::new(f).unwrap();
        let sid = w
            .add_schema("rigsim.SteeringTorque", "jsonschema", b"{}")
            .unwrap();
        let ch = w
            .add_channel(sid, "rigsim/desk/steering/torque", "json", &BTreeMap::new())
            .unwrap();
        let vs = w
            .add_channel(sid, "rigsim/desk/vehicle/state", "json", &BTreeMap::new())
            .unwrap();
        for i in 0..n {
            let t = 5_000_000_000u64 + i as u64 * 1_000_000;
            if with_state {
                let d = format!("{{\"lap_distance_m\": {}}}", i as f64 * 0.02);
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: vs,
                        sequence: i as u32,
                        log_time: t,
                        publish_time: t,
                    },
                    d.as_bytes(),
                )
                .unwrap();
            }
            let m = format!(
                "{{\"column_torque_nm\": {}, \"rack_force_n\": 0}}",
                i as f64 * 0.5
            );
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: t + 10,
                    publish_time: t,
                },
                m.as_bytes(),
            )
            .unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn reads_torque_time_and_lap_distance() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.mcap");
        write_mcap(&p, 200, true);
        let s = read_mcap(&p).unwrap();
        assert_eq!(s.steer_torque_nm.len(), 200);
        assert_eq!(s.steer_torque_nm[3], 1.5);
        assert!((s.t_s[3] - 0.003).abs() < 1e-12);
        assert_eq!(s.lap_distance_m.as_ref().unwrap()[10], 0.2);
    }

    #[test]
    fn without_vehicle_state_no_distance_and_bad_files_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.mcap");
        write_mcap(&p, 50, false);
        assert_eq!(read_mcap(&p).unwrap().lap_distance_m, None);
        let bad = dir.path().join("bad.mcap");
        std::fs::write(&bad, b"not mcap").unwrap();
        assert!(read_mcap(&bad)
            .unwrap_err()
            .to_string()
            .contains("bad.mcap"));
    }
}
