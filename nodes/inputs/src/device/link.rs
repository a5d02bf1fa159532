//! A device connection that survives unplug/replug: open → read the descriptor → find the pedals
//! → drain reports each tick; on a read error drop the device and retry every `retry_ms`. A
//! device that stays open but sends no report for `stale_ms` (a board that stopped without an
//! error) gives no reading, so the disconnect policy applies, until its reports come again.
//! Time is passed in, so the reconnect logic is tested with a scripted device.

use super::{DeviceError, DeviceOpener, PedalDevice};
use crate::calibration::Calibration;
use crate::hid::{FieldMap, RawInputs, ReportDescriptor};
use crate::processing::{Binding, PedalReading};

/// Most reports drained in one poll (a 1 kHz board sends one per ms; this bounds a tick's work).
const MAX_REPORTS_PER_POLL: usize = 64;

/// Connection state after a poll.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkStatus {
    /// Open, and at least one report has arrived since it was opened.
    Connected,
    /// Open, waiting for its first report (no reading yet: not live).
    Opened,
    /// Open, but no report for longer than `fallback.stale_ms` (not live).
    Stale { silent_ms: i64 },
    /// Not open; `error` says why (last open or read failure).
    Disconnected { error: String },
}

struct Open {
    dev: Box<dyn PedalDevice>,
    map: FieldMap,
    /// `None` in raw mode (calibration: the pedal axes are not known yet).
    binding: Option<Binding>,
    raw: RawInputs,
    reading: Option<PedalReading>,
    seen_report: bool,
    /// Time of the newest decoded report [ns, the caller's clock].
    last_report_ns: i64,
    /// No report for longer than the stale time (reported once per silence).
    stale: bool,
}

/// The pedal device, kept open.
pub struct PedalLink<O: DeviceOpener> {
    opener: O,
    cal: Calibration,
    raw_mode: bool,
    retry_ns: i64,
    /// No report for this long = not live [ns]; 0 = never.
    stale_ns: i64,
    /// Time of the last poll [ns], for `status`.
    last_poll_ns: i64,
    open: Option<Open>,
    next_retry_ns: i64,
    last_error: String,
    /// Reports that did not decode (wrong length, unknown ID), counted, skipped.
    pub bad_reports: u64,
    /// Times the device was (re)opened.
    pub opens: u64,
    /// Log lines about connects and losses since the last [`take_events`](Self::take_events).
    events: Vec<String>,
    buf: Vec<u8>,
}

impl<O: DeviceOpener> PedalLink<O> {
    pub fn new(opener: O, cal: &Calibration) -> Self {
        PedalLink {
            opener,
            cal: cal.clone(),
            raw_mode: false,
            retry_ns: (cal.fallback.retry_ms * 1e6) as i64,
            stale_ns: (cal.fallback.stale_ms * 1e6) as i64,
            last_poll_ns: 0,
            open: None,
            next_retry_ns: i64::MIN,
            last_error: "not opened yet".into(),
            bad_reports: 0,
            opens: 0,
            events: Vec::new(),
            buf: vec![0u8; 1024],
        }
    }

    /// A link that only decodes raw axes (no pedal binding needed): for `calibrate` and
    /// `monitor` before the axes are known. [`poll`](Self::poll) then returns `None`; use
    /// [`raw`](Self::raw).
    pub fn new_raw(opener: O, cal: &Calibration) -> Self {
        PedalLink {
            raw_mode: true,
            ..Self::new(opener, cal)
        }
    }

    fn try_open(&mut self) -> Result<Open, DeviceError> {
        let mut dev = self.opener.open()?;
        let bytes = dev.report_descriptor()?;
        let desc =
            ReportDescriptor::parse(&bytes).map_err(|e| DeviceError::Descriptor(e.to_string()))?;
        let map = FieldMap::from_descriptor(&desc);
        let binding = if self.raw_mode {
            None
        } else {
            Some(Binding::new(&self.cal, &map).map_err(DeviceError::Descriptor)?)
        };
        // The field layout once; a replug (or a simulated board's reopen) says just that.
        self.events.push(if self.opens == 0 {
            format!("pedals opened: {}; {}", dev.describe(), map.summary())
        } else {
            format!(
                "pedals opened again ({} reopen(s)): {}",
                self.opens,
                dev.describe()
            )
        });
        Ok(Open {
            dev,
            map,
            binding,
            raw: RawInputs::default(),
            reading: None,
            seen_report: false,
            last_report_ns: 0,
            stale: false,
        })
    }

    /// Reopens if due, drains the reports available now (never waits) and returns the newest
    /// pedal reading, or `None` when there is no live reading (not open, or nothing yet).
    pub fn poll(&mut self, now_ns: i64) -> Option<PedalReading> {
        self.last_poll_ns = now_ns;
        if self.open.is_none() && now_ns >= self.next_retry_ns {
            match self.try_open() {
                Ok(o) => {
                    self.open = Some(o);
                    self.opens += 1;
                }
                Err(e) => {
                    let msg = e.to_string();
                    if msg != self.last_error {
                        self.events.push(format!(
                            "pedals unavailable: {msg} (retrying every {} ms)",
                            self.retry_ns / 1_000_000
                        ));
                    }
                    self.last_error = msg;
                    self.next_retry_ns = now_ns.saturating_add(self.retry_ns);
                }
            }
        }
        let open = self.open.as_mut()?;
        for _ in 0..MAX_REPORTS_PER_POLL {
            match open.dev.read_report(&mut self.buf, 0) {
                Ok(0) => break,
                Ok(n) => match open.map.decode_into(&self.buf[..n], &mut open.raw) {
                    Ok(_) => {
                        open.seen_report = true;
                        open.last_report_ns = now_ns;
                        if open.stale {
                            open.stale = false;
                            self.events
                                .push("pedals live again: reports arrive again".to_string());
                        }
                        if let Some(r) = open.binding.as_ref().and_then(|b| b.reading(&open.raw)) {
                            open.reading = Some(r);
                        }
                    }
                    Err(_) => self.bad_reports += 1,
                },
                Err(e) => {
                    self.events.push(format!("pedals lost: {e}"));
                    self.last_error = e.to_string();
                    self.open = None;
                    self.next_retry_ns = now_ns.saturating_add(self.retry_ns);
                    return None;
                }
            }
        }
        let silent_ns = now_ns - open.last_report_ns;
        if open.seen_report && self.stale_ns > 0 && silent_ns > self.stale_ns {
            if !open.stale {
                open.stale = true;
                self.events.push(format!(
                    "pedals stale: no report for {} ms from {} (stopped without an error): treated as disconnected until reports come again",
                    silent_ns / 1_000_000,
                    open.dev.describe()
                ));
            }
            return None;
        }
        open.reading
    }

    /// Age of the newest report at `now_ns` [ns]; `None` before the first report of the open
    /// device, or while it is not open.
    pub fn report_age_ns(&self, now_ns: i64) -> Option<i64> {
        self.open
            .as_ref()
            .filter(|o| o.seen_report)
            .map(|o| now_ns - o.last_report_ns)
    }

    pub fn status(&self) -> LinkStatus {
        match &self.open {
            Some(o) if o.stale => LinkStatus::Stale {
                silent_ms: (self.last_poll_ns - o.last_report_ns) / 1_000_000,
            },
            Some(o) if o.seen_report => LinkStatus::Connected,
            Some(_) => LinkStatus::Opened,
            None => LinkStatus::Disconnected {
                error: self.last_error.clone(),
            },
        }
    }

    /// The decoded raw state of the open device (all axes), once it has sent a report.
    pub fn raw(&self) -> Option<&RawInputs> {
        self.open.as_ref().filter(|o| o.seen_report).map(|o| &o.raw)
    }

    /// The open device's field map.
    pub fn field_map(&self) -> Option<&FieldMap> {
        self.open.as_ref().map(|o| &o.map)
    }

    /// Connect/loss messages since the last call (for the log).
    pub fn take_events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.events)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hid::hex::parse_hex;
    use std::collections::VecDeque;
    use std::sync::{Arc, Mutex};

    const MS: i64 = 1_000_000;

    /// BU0836-style descriptor (same bytes as tests/data/bu0836-joystick.desc.hex).
    fn descriptor() -> Vec<u8> {
        parse_hex(include_str!("../../tests/data/bu0836-joystick.desc.hex")).unwrap()
    }

    fn report(x: u16, y: u16) -> Vec<u8> {
        let mut r = vec![0u8; 20];
        r[0..2].copy_from_slice(&x.to_le_bytes());
        r[2..4].copy_from_slice(&y.to_le_bytes());
        r
    }

    /// What the scripted device returns per read: a report, "nothing", or an unplug error.
    #[derive(Clone)]
    enum Step {
        Report(Vec<u8>),
        Unplug,
    }

    struct Scripted {
        steps: Arc<Mutex<VecDeque<Step>>>,
    }

    impl PedalDevice for Scripted {
        fn describe(&self) -> String {
            "scripted".into()
        }
        fn report_descriptor(&mut self) -> Result<Vec<u8>, DeviceError> {
            Ok(descriptor())
        }
        fn read_report(&mut self, buf: &mut [u8], _timeout_ms: i32) -> Result<usize, DeviceError> {
            match self.steps.lock().unwrap().pop_front() {
                None => Ok(0),
                Some(Step::Report(r)) => {
                    buf[..r.len()].copy_from_slice(&r);
                    Ok(r.len())
                }
                Some(Step::Unplug) => Err(DeviceError::Io("No such device (os error 19)".into())),
            }
        }
    }

    /// Opens succeed only while `plugged` is true.
    struct Opener {
        plugged: Arc<Mutex<bool>>,
        steps: Arc<Mutex<VecDeque<Step>>>,
        attempts: Arc<Mutex<u32>>,
    }

    impl DeviceOpener for Opener {
        fn open(&mut self) -> Result<Box<dyn PedalDevice>, DeviceError> {
            *self.attempts.lock().unwrap() += 1;
            if *self.plugged.lock().unwrap() {
                Ok(Box::new(Scripted {
                    steps: self.steps.clone(),
                }))
            } else {
                Err(DeviceError::NotFound("vendor 0x1dd2".into()))
            }
        }
    }

    #[test]
    fn unplug_and_replug_with_retry() {
        let plugged = Arc::new(Mutex::new(true));
        let steps = Arc::new(Mutex::new(VecDeque::new()));
        let attempts = Arc::new(Mutex::new(0));
        let opener = Opener {
            plugged: plugged.clone(),
            steps: steps.clone(),
            attempts: attempts.clone(),
        };
        let mut link = PedalLink::new(opener, &Calibration::default()); // retry every 500 ms

        // Opened, but no report yet: no reading.
        assert_eq!(link.poll(0), None);
        assert_eq!(link.status(), LinkStatus::Opened);
        // Two reports queued: the newest wins.
        steps.lock().unwrap().extend([
            Step::Report(report(1000, 500)),
            Step::Report(report(2000, 600)),
        ]);
        let r = link.poll(MS).unwrap();
        assert_eq!((r.throttle_counts, r.brake_counts), (2000, 600));
        // Nothing new: the last report still describes the pedals (HID semantics).
        assert_eq!(link.poll(2 * MS).unwrap().throttle_counts, 2000);
        // A short report is skipped and counted, not half-read.
        steps.lock().unwrap().push_back(Step::Report(vec![1, 2, 3]));
        assert_eq!(link.poll(3 * MS).unwrap().throttle_counts, 2000);
        assert_eq!(link.bad_reports, 1);

        // Unplugged: the read fails, no reading from then on.
        *plugged.lock().unwrap() = false;
        steps.lock().unwrap().push_back(Step::Unplug);
        assert_eq!(link.poll(10 * MS), None);
        assert!(matches!(link.status(), LinkStatus::Disconnected { .. }));
        let before = *attempts.lock().unwrap();
        // No reopen before the retry time; one attempt at it, which fails (still unplugged).
        assert_eq!(link.poll(200 * MS), None);
        assert_eq!(*attempts.lock().unwrap(), before);
        assert_eq!(link.poll(510 * MS), None);
        assert_eq!(*attempts.lock().unwrap(), before + 1);

        // Replugged: reopened at the next retry, a fresh report makes it live again.
        *plugged.lock().unwrap() = true;
        steps
            .lock()
            .unwrap()
            .push_back(Step::Report(report(3000, 700)));
        assert_eq!(link.poll(900 * MS), None, "retry not due until 1010 ms");
        let r = link.poll(1010 * MS).unwrap();
        assert_eq!(r.throttle_counts, 3000);
        assert_eq!(link.opens, 2);
        let events = link.take_events().join("\n");
        assert!(
            events.contains("pedals lost") && events.contains("pedals opened"),
            "{events}"
        );
    }
}
