//! Replay of recorded pedals from a rigsim standard-channels CSV (a header row of names, a second
//! row of units, then one row per sample). Used columns: `t` [s], `throttle` [%],
//! `brake_pressure` [bar] and, if present, `gear` [-]; other columns are ignored.
//!
//! MCAP recordings made by the logger are read too ([`Replay::load_mcap`]): the JSON-encoded
//! `DriverInputs` on the channel whose topic ends in `/driver/inputs`, timed by the log time;
//! a paddle's rising edge becomes a press.
//!
//! Sampling at any time is a pure function (linear interpolation between rows, the first/last
//! row held outside the recording), so a replay is deterministic whether it runs at real time or
//! in lockstep with the simulation. Gear changes become paddle presses: one pulse of
//! [`PADDLE_PULSE_S`] per gear step, starting at the row where the gear changed.

use super::mock::PADDLE_PULSE_S;
use rigsim_schemas::{DeviceStatus, DriverInputs};
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ReplayError {
    #[error("{file}: cannot read: {message}")]
    Read { file: PathBuf, message: String },
    #[error("{file}: line {line}: {message}")]
    Format {
        file: PathBuf,
        line: u64,
        message: String,
    },
}

/// A loaded pedal recording.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Replay {
    t_s: Vec<f64>,
    throttle: Vec<f64>,
    brake_bar: Vec<f64>,
    /// Times [s] at which an upshift / downshift paddle press starts.
    up_at_s: Vec<f64>,
    down_at_s: Vec<f64>,
}

impl Replay {
    pub fn load_csv(path: &Path) -> Result<Replay, ReplayError> {
        let f = std::fs::File::open(path).map_err(|e| ReplayError::Read {
            file: path.into(),
            message: e.to_string(),
        })?;
        Self::from_csv(f, path)
    }

    /// Parses CSV text from `reader`; `file` is used in errors only.
    pub fn from_csv<R: std::io::Read>(reader: R, file: &Path) -> Result<Replay, ReplayError> {
        let fmt = |line: u64, message: String| ReplayError::Format {
            file: file.into(),
            line,
            message,
        };
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(false)
            .trim(csv::Trim::All)
            .from_reader(reader);
        let mut rows = rd.records();
        let mut next = |what: &str| -> Result<csv::StringRecord, ReplayError> {
            match rows.next() {
                Some(Ok(r)) => Ok(r),
                Some(Err(e)) => Err(fmt(e.position().map_or(0, |p| p.line()), e.to_string())),
                None => Err(fmt(0, format!("missing the {what}"))),
            }
        };
        let names = next("header row of channel names (line 1)")?;
        let units = next("units row (line 2)")?;
        let col =
            |name: &str, unit: &[&str], required: bool| -> Result<Option<usize>, ReplayError> {
                let Some(i) = names.iter().position(|n| n == name) else {
                    return if required {
                        Err(fmt(
                            1,
                            format!(
                                "no `{name}` column (have: {})",
                                names.iter().collect::<Vec<_>>().join(", ")
                            ),
                        ))
                    } else {
                        Ok(None)
                    };
                };
                let u = units.get(i).unwrap_or("");
                if !unit.contains(&u) {
                    return Err(fmt(
                        2,
                        format!(
                            "column `{name}` has unit `{u}`, expected `{}`",
                            unit.join("` or `")
                        ),
                    ));
                }
                Ok(Some(i))
            };
        let it = col("t", &["s"], true)?.unwrap();
        let ith = col("throttle", &["%"], true)?.unwrap();
        let ibr = col("brake_pressure", &["bar"], true)?.unwrap();
        let igear = col("gear", &["", "-"], false)?;

        let mut r = Replay::default();
        let mut last_gear: Option<i64> = None;
        for rec in rows {
            let rec = rec.map_err(|e| fmt(e.position().map_or(0, |p| p.line()), e.to_string()))?;
            let line = rec.position().map_or(0, |p| p.line());
            let get = |i: usize, name: &str, unit: &str| -> Result<f64, ReplayError> {
                let s = rec.get(i).unwrap_or("");
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        fmt(
                            line,
                            format!("column `{name}` = `{s}` is not a number [{unit}]"),
                        )
                    })
            };
            let t = get(it, "t", "s")?;
            if let Some(&prev) = r.t_s.last() {
                if t <= prev {
                    return Err(fmt(
                        line,
                        format!("t = {t} s does not increase (previous row {prev} s)"),
                    ));
                }
            }
            let th = get(ith, "throttle", "%")?;
            if !(0.0..=100.0).contains(&th) {
                return Err(fmt(line, format!("throttle = {th} %: expected 0..=100 %")));
            }
            let br = get(ibr, "brake_pressure", "bar")?;
            if !(0.0..=250.0).contains(&br) {
                return Err(fmt(
                    line,
                    format!("brake_pressure = {br} bar: expected 0..=250 bar"),
                ));
            }
            if let Some(ig) = igear {
                let g = get(ig, "gear", "-")?;
                if g.fract() != 0.0 {
                    return Err(fmt(line, format!("gear = {g}: expected a whole number")));
                }
                let g = g as i64;
                if let Some(prev) = last_gear {
                    let steps = g - prev;
                    let list = if steps > 0 {
                        &mut r.up_at_s
                    } else {
                        &mut r.down_at_s
                    };
                    for k in 0..steps.unsigned_abs() {
                        list.push(t + k as f64 * 2.0 * PADDLE_PULSE_S);
                    }
                }
                last_gear = Some(g);
            }
            r.t_s.push(t);
            r.throttle.push(th / 100.0);
            r.brake_bar.push(br);
        }
        if r.t_s.is_empty() {
            return Err(fmt(3, "no data rows after the units row".into()));
        }
        Ok(r)
    }

    /// Reads the `DriverInputs` of an MCAP file (JSON channel ending in `/driver/inputs`).
    pub fn load_mcap(path: &Path) -> Result<Replay, ReplayError> {
        let bytes = std::fs::read(path).map_err(|e| ReplayError::Read {
            file: path.into(),
            message: e.to_string(),
        })?;
        Self::from_mcap(&bytes, path)
    }

    /// Parses MCAP bytes; `file` is used in errors only (line = message number, 1-based).
    pub fn from_mcap(bytes: &[u8], file: &Path) -> Result<Replay, ReplayError> {
        let fmt = |line: u64, message: String| ReplayError::Format {
            file: file.into(),
            line,
            message,
        };
        let stream = mcap::MessageStream::new(bytes)
            .map_err(|e| fmt(0, format!("not an MCAP file: {e}")))?;
        let mut r = Replay::default();
        let (mut up, mut down) = (false, false);
        let mut n = 0u64;
        let mut topics = std::collections::BTreeSet::new();
        for m in stream {
            let m = m.map_err(|e| fmt(n + 1, format!("corrupt MCAP record: {e}")))?;
            topics.insert(m.channel.topic.clone());
            if !(m.channel.topic.ends_with("/driver/inputs") || m.channel.topic == "driver/inputs")
            {
                continue;
            }
            n += 1;
            if m.channel.message_encoding != "json" {
                return Err(fmt(
                    n,
                    format!(
                        "channel `{}` has message encoding `{}`, expected `json`",
                        m.channel.topic, m.channel.message_encoding
                    ),
                ));
            }
            let d: DriverInputs = serde_json::from_slice(&m.data)
                .map_err(|e| fmt(n, format!("not a DriverInputs JSON message: {e}")))?;
            let t = m.log_time as f64 * 1e-9;
            if let Some(&prev) = r.t_s.last() {
                if t <= prev {
                    continue; // Same or older log time (a duplicate): keep the first.
                }
            }
            if d.gear_up && !up {
                r.up_at_s.push(t);
            }
            if d.gear_down && !down {
                r.down_at_s.push(t);
            }
            (up, down) = (d.gear_up, d.gear_down);
            r.t_s.push(t);
            r.throttle.push(d.throttle);
            r.brake_bar.push(d.brake_bar);
        }
        if r.t_s.is_empty() {
            return Err(fmt(
                0,
                format!(
                    "no `.../driver/inputs` messages (topics: {})",
                    topics.into_iter().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        Ok(r)
    }

    /// Loads `.mcap` files as MCAP, anything else as standard-channels CSV.
    pub fn load(path: &Path) -> Result<Replay, ReplayError> {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        {
            Self::load_mcap(path)
        } else {
            Self::load_csv(path)
        }
    }

    /// Time of the first row [s].
    pub fn start_s(&self) -> f64 {
        self.t_s[0]
    }

    /// Recording length [s].
    pub fn duration_s(&self) -> f64 {
        self.t_s[self.t_s.len() - 1] - self.t_s[0]
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.t_s.len()
    }

    /// The pedals `t_s` after the first row [s].
    pub fn sample(&self, t_s: f64) -> DriverInputs {
        let t = self.t_s[0] + t_s;
        let k = self.t_s.partition_point(|&x| x <= t);
        let (throttle, brake_bar) = if k == 0 {
            (self.throttle[0], self.brake_bar[0])
        } else if k == self.t_s.len() {
            (self.throttle[k - 1], self.brake_bar[k - 1])
        } else {
            let f = (t - self.t_s[k - 1]) / (self.t_s[k] - self.t_s[k - 1]);
            let l = |v: &[f64]| v[k - 1] + (v[k] - v[k - 1]) * f;
            (l(&self.throttle), l(&self.brake_bar))
        };
        let held = |starts: &[f64]| starts.iter().any(|&s| t >= s && t < s + PADDLE_PULSE_S);
        DriverInputs {
            throttle,
            brake_bar,
            gear_up: held(&self.up_at_s),
            gear_down: held(&self.down_at_s),
            device: DeviceStatus::Replay,
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<Replay, ReplayError> {
        Replay::from_csv(text.as_bytes(), Path::new("run.csv"))
    }

    const RUN: &str = "t,speed,throttle,brake_pressure,gear\ns,km/h,%,bar,\n10.0,200,100,0,5\n10.1,201,50,20,5\n10.2,199,0,80,4\n";

    #[test]
    fn interpolates_and_turns_gear_changes_into_paddle_presses() {
        let r = load(RUN).unwrap();
        assert_eq!(r.rows(), 3);
        assert!((r.duration_s() - 0.2).abs() < 1e-12);
        let s = r.sample(0.0);
        assert_eq!(
            (s.throttle, s.brake_bar, s.device),
            (1.0, 0.0, DeviceStatus::Replay)
        );
        // Halfway between rows 2 and 3 (t = 10.15 s): throttle 25 %, brake 50 bar.
        let s = r.sample(0.15);
        assert!(
            (s.throttle - 0.25).abs() < 1e-9 && (s.brake_bar - 50.0).abs() < 1e-9,
            "{s:?}"
        );
        assert!(!s.gear_down);
        // Gear 5 → 4 at 10.2 s: downshift held for the pulse, then released; end value held.
        assert!(r.sample(0.21).gear_down);
        assert!(!r.sample(0.2 + PADDLE_PULSE_S + 0.001).gear_down);
        assert_eq!(r.sample(5.0).brake_bar, 80.0);
    }

    #[test]
    fn mcap_driver_inputs_round_trip() {
        use std::collections::BTreeMap;
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut w = mcap::Writer::new(&mut buf).unwrap();
            let schema = w
                .add_schema("rigsim.DriverInputs", "jsonschema", b"{}")
                .unwrap();
            let ch = w
                .add_channel(
                    schema,
                    "rigsim/desk/driver/inputs",
                    "json",
                    &BTreeMap::new(),
                )
                .unwrap();
            let other = w
                .add_channel(0, "rigsim/desk/vehicle/state", "json", &BTreeMap::new())
                .unwrap();
            for k in 0..5u64 {
                let d = DriverInputs {
                    throttle: 0.1 * k as f64,
                    brake_bar: 10.0 * k as f64,
                    gear_up: k == 2 || k == 3,
                    ..Default::default()
                };
                let t = 1_000_000_000 + k * 1_000_000; // 1 ms apart
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: k as u32,
                    log_time: t,
                    publish_time: t,
                };
                w.write_to_known_channel(&h, &serde_json::to_vec(&d).unwrap())
                    .unwrap();
                let h = mcap::records::MessageHeader {
                    channel_id: other,
                    sequence: k as u32,
                    log_time: t,
                    publish_time: t,
                };
                w.write_to_known_channel(&h, b"{}").unwrap();
            }
            w.finish().unwrap();
        }
        let r = Replay::from_mcap(buf.get_ref(), Path::new("run.mcap")).unwrap();
        assert_eq!(r.rows(), 5);
        assert!((r.duration_s() - 0.004).abs() < 1e-12);
        // Halfway between messages 1 and 2 (1.5 ms): throttle 0.15, brake 15 bar.
        let s = r.sample(0.0015);
        assert!((s.throttle - 0.15).abs() < 1e-9 && (s.brake_bar - 15.0).abs() < 1e-9);
        assert_eq!(s.device, DeviceStatus::Replay);
        // One upshift press from the rising edge at 2 ms (held in the recording for 2 ms).
        assert!(r.sample(0.002).gear_up && !r.sample(0.001).gear_up);
        assert!(!r.sample(0.002 + PADDLE_PULSE_S + 1e-4).gear_up);
        let e = Replay::from_mcap(b"not mcap", Path::new("x.mcap"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.mcap: "), "{e}");
    }

    #[test]
    fn bad_files_name_line_column_and_unit() {
        let e = load("t,throttle,brake_pressure\ns,%,psi\n0,0,0\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "run.csv: line 2: column `brake_pressure` has unit `psi`, expected `bar`"
        );
        let e = load("t,throttle\ns,%\n").unwrap_err().to_string();
        assert!(e.contains("line 1: no `brake_pressure` column"), "{e}");
        let e = load("t,throttle,brake_pressure\ns,%,bar\n0,0,0\n0,1,x\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 4:") && e.contains("does not increase"),
            "{e}"
        );
        let e = load("t,throttle,brake_pressure\ns,%,bar\n0,0,0\n1,1,x\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "run.csv: line 4: column `brake_pressure` = `x` is not a number [bar]"
        );
        let e = load("t,throttle,brake_pressure\ns,%,bar\n0,150,0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("throttle = 150 %"), "{e}");
        let e = load("t,throttle,brake_pressure\ns,%,bar\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no data rows"), "{e}");
    }
}
