//! One interface over the three pedal sources (real device, mock profile, replay), stepped once
//! per tick with the time since the source started.

use super::{MockProfile, Replay};
use crate::calibration::Calibration;
use crate::device::{DeviceOpener, LinkStatus, PedalLink};
use crate::monitor::RawAxisView;
use crate::processing::{PedalOutput, PedalProcessor};
use rigsim_schemas::DriverInputs;

/// Step period of the pedal processing [s] (1 kHz).
pub const PERIOD_S: f64 = 1e-3;

/// A pedal source.
pub enum Pedals<O: DeviceOpener> {
    Device {
        link: Box<PedalLink<O>>,
        processor: Box<PedalProcessor>,
        cal: Box<Calibration>,
    },
    Mock(MockProfile),
    Replay(Replay),
}

impl PedalOutput {
    /// The output a mock or replay sample stands for (voltages unknown).
    pub fn from_inputs(d: &DriverInputs) -> PedalOutput {
        PedalOutput {
            throttle: d.throttle,
            brake_bar: d.brake_bar,
            gear_up: d.gear_up,
            gear_down: d.gear_down,
            buttons: d.buttons,
            status: d.device,
            ..Default::default()
        }
    }
}

impl<O: DeviceOpener> Pedals<O> {
    pub fn device(opener: O, cal: &Calibration) -> Self {
        Pedals::Device {
            link: Box::new(PedalLink::new(opener, cal)),
            processor: Box::new(PedalProcessor::new(cal, PERIOD_S)),
            cal: Box::new(cal.clone()),
        }
    }

    /// The pedals at `t_ns` since start [ns]. Devices are polled (never blocking).
    pub fn tick(&mut self, t_ns: i64) -> PedalOutput {
        match self {
            Pedals::Device {
                link, processor, ..
            } => {
                let reading = link.poll(t_ns);
                processor.step(t_ns, reading.as_ref())
            }
            Pedals::Mock(p) => PedalOutput::from_inputs(&p.sample(t_ns as f64 * 1e-9)),
            Pedals::Replay(r) => PedalOutput::from_inputs(&r.sample(t_ns as f64 * 1e-9)),
        }
    }

    /// Age of the input behind the output at `t_ns` [ms]: for a device, the time since its newest
    /// report (since the start while it has sent none); 0 for mock and replay, whose samples are
    /// computed for the tick itself.
    pub fn input_age_ms(&self, t_ns: i64) -> f64 {
        match self {
            Pedals::Device { link, .. } => link.report_age_ns(t_ns).unwrap_or(t_ns) as f64 * 1e-6,
            Pedals::Mock(_) | Pedals::Replay(_) => 0.0,
        }
    }

    /// Log lines from the device link since the last call (empty for mock/replay).
    pub fn take_events(&mut self) -> Vec<String> {
        match self {
            Pedals::Device { link, .. } => link.take_events(),
            _ => vec![],
        }
    }

    /// Short description of the source and its state, for logs and `monitor`.
    pub fn describe(&self) -> String {
        match self {
            Pedals::Device { link, .. } => match link.status() {
                LinkStatus::Connected => {
                    format!("device connected ({} bad reports)", link.bad_reports)
                }
                LinkStatus::Opened => "device opened, waiting for its first report".into(),
                LinkStatus::Stale { silent_ms } => {
                    format!("device silent: no report for {silent_ms} ms")
                }
                LinkStatus::Disconnected { error } => format!("device disconnected: {error}"),
            },
            Pedals::Mock(p) => format!("mock pedals {p}"),
            Pedals::Replay(r) => format!("replay of {} rows, {:.3} s", r.rows(), r.duration_s()),
        }
    }

    /// Raw axes of the device, for `monitor` (empty for mock/replay or while disconnected).
    pub fn raw_view(&self) -> Vec<RawAxisView> {
        let Pedals::Device { link, cal, .. } = self else {
            return vec![];
        };
        let (Some(map), Some(raw)) = (link.field_map(), link.raw()) else {
            return vec![];
        };
        let adc = cal.adc();
        let (t, b) = (cal.throttle_axis(), cal.brake_axis());
        map.counts(raw)
            .into_iter()
            .map(|(id, counts)| RawAxisView {
                name: id.to_string(),
                counts,
                volts: adc.volts(counts as f64),
                full_scale_counts: cal.adc.full_scale_counts,
                role: if id == t {
                    Some("throttle")
                } else if id == b {
                    Some("brake")
                } else {
                    None
                },
            })
            .collect()
    }
}
