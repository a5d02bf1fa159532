//! `rigsim inputs ...` commands: `calibrate` and `monitor`. The shared pedal-source options
//! ([`SourceArgs`]) are also flattened into the node's arguments.

use crate::calibrate::{Calibrator, Step};
use crate::calibration::Calibration;
use crate::device::hid::{list, HidOpener};
use crate::device::PedalLink;
use crate::monitor::{render, Frame, CLEAR};
use crate::source::{MockProfile, Pedals, Replay};
use anyhow::{bail, Context, Result};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Subcommand, Debug, Clone)]
pub enum InputsCommand {
    /// Interactive calibration: feet off, press the throttle fully and release, press the brake
    /// as hard as in a braking zone and release. Finds the axes, writes the calibration file.
    Calibrate(CalibrateArgs),
    /// Live bar graphs of the raw axes and the calibrated pedals in the terminal.
    Monitor(MonitorArgs),
}

/// Which device to open (overrides the calibration file's `[device]`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct DeviceArgs {
    /// hidraw path of the pedal board, e.g. /dev/hidraw3.
    #[arg(long)]
    pub device_path: Option<String>,
    /// USB vendor id (hex 0x1dd2 or decimal).
    #[arg(long, value_parser = parse_u16)]
    pub vid: Option<u16>,
    /// USB product id (hex or decimal).
    #[arg(long, value_parser = parse_u16)]
    pub pid: Option<u16>,
}

/// The mock profile of a bare `--mock`: the README's braking zone, with its default peak and
/// period.
pub const DEFAULT_MOCK_PROFILE: &str = "braking-zone";

/// Where the pedals come from: the device (default), a mock profile or a replay.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SourceArgs {
    /// Calibration file (TOML); defaults are used (with a warning) when not given.
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// Mock pedals: `constant:throttle=0.3,brake_bar=0`, `ramp:throttle=0..1,brake_bar=0..0,duration_s=2`
    /// `braking-zone:peak_bar=100,period_s=10` or `steps:brake_bar=0/15/30,throttle=0,hold_s=1.5`.
    /// `--mock` alone runs the braking zone with its defaults.
    #[arg(
        long,
        conflicts_with = "replay",
        num_args = 0..=1,
        default_missing_value = DEFAULT_MOCK_PROFILE,
        value_name = "PROFILE"
    )]
    pub mock: Option<String>,
    /// Replay a recording: a standard-channels CSV (columns t [s], throttle [%],
    /// brake_pressure [bar], gear) or an `.mcap` log (JSON `.../driver/inputs` channel).
    #[arg(long)]
    pub replay: Option<PathBuf>,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug, Clone)]
pub struct CalibrateArgs {
    /// Calibration file to write (atomically).
    #[arg(long, default_value = "pedals.toml")]
    pub out: PathBuf,
    /// Start from this calibration (sensor settings, dead zones, curves); default: built-in defaults.
    #[arg(long)]
    pub base: Option<PathBuf>,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug, Clone)]
pub struct MonitorArgs {
    /// List HID devices and exit.
    #[arg(long)]
    pub list: bool,
    #[command(flatten)]
    pub source: SourceArgs,
    /// Screen refreshes per second.
    #[arg(long, default_value_t = 20.0)]
    pub rate_hz: f64,
    /// Stop after this many seconds (default: until Ctrl-C).
    #[arg(long)]
    pub seconds: Option<f64>,
}

fn parse_u16(s: &str) -> Result<u16, String> {
    let r = match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        Some(h) => u16::from_str_radix(h, 16),
        None => s.parse::<u16>(),
    };
    r.map_err(|_| format!("`{s}`: expected a 16-bit id, hex (0x1dd2) or decimal"))
}

impl DeviceArgs {
    fn apply(&self, cal: &mut Calibration) {
        if let Some(p) = &self.device_path {
            cal.device.path = Some(p.clone());
        }
        if self.vid.is_some() {
            cal.device.vendor_id = self.vid;
        }
        if self.pid.is_some() {
            cal.device.product_id = self.pid;
        }
    }
}

impl SourceArgs {
    /// The calibration to use: the file, or the defaults (with a warning on stderr).
    pub fn calibration(&self) -> Result<Calibration> {
        let mut cal = match &self.calibration {
            Some(p) => Calibration::load(p)?,
            None => {
                if self.mock.is_none() && self.replay.is_none() {
                    tracing::warn!("no --calibration given: using the built-in defaults (run `rigsim inputs calibrate`)");
                }
                Calibration::default()
            }
        };
        self.device.apply(&mut cal);
        Ok(cal)
    }

    /// Builds the pedal source.
    pub fn build(&self) -> Result<Pedals<HidOpener>> {
        if let Some(m) = &self.mock {
            return Ok(Pedals::Mock(
                MockProfile::parse(m).map_err(anyhow::Error::msg)?,
            ));
        }
        if let Some(p) = &self.replay {
            return Ok(Pedals::Replay(Replay::load(p)?));
        }
        let cal = self.calibration()?;
        Ok(Pedals::device(HidOpener::new(cal.device.clone()), &cal))
    }
}

/// Runs one `rigsim inputs` command.
pub fn run(cmd: InputsCommand) -> Result<()> {
    match cmd {
        InputsCommand::Calibrate(a) => calibrate(a),
        InputsCommand::Monitor(a) => monitor(a),
    }
}

fn monitor(a: MonitorArgs) -> Result<()> {
    if a.list {
        let api = hidapi::HidApi::new().context("cannot enumerate HID devices")?;
        let devs = list(&api);
        if devs.is_empty() {
            println!("no HID devices found (is /dev/hidraw* readable by this user?)");
        }
        for d in devs {
            println!(
                "{}  {:04x}:{:04x}  usage {:04x}:{:04x}{}  {}",
                d.path,
                d.vendor_id,
                d.product_id,
                d.usage_page,
                d.usage,
                if d.is_joystick() { " (joystick)" } else { "" },
                d.product
            );
        }
        return Ok(());
    }
    if !(a.rate_hz > 0.0 && a.rate_hz <= 100.0) {
        bail!(
            "--rate-hz {}: expected 0 < rate <= 100 refreshes per second",
            a.rate_hz
        );
    }
    let max_bar = a.source.calibration()?.brake.max_bar;
    let mut pedals = a.source.build()?;
    let tty = std::io::stdout().is_terminal();
    let start = Instant::now();
    let period = Duration::from_millis(1);
    let refresh_every = ((1000.0 / a.rate_hz).round() as u64).max(1);
    let mut next = start;
    let mut k: u64 = 0;
    let mut out = std::io::stdout().lock();
    loop {
        let t_ns = start.elapsed().as_nanos() as i64;
        if a.seconds.is_some_and(|s| t_ns as f64 * 1e-9 >= s) {
            break;
        }
        let o = pedals.tick(t_ns);
        for e in pedals.take_events() {
            tracing::info!("{e}");
        }
        if k.is_multiple_of(refresh_every) {
            let frame = Frame {
                title: format!("rigsim inputs monitor  t = {:.2} s", t_ns as f64 * 1e-9),
                raw: pedals.raw_view(),
                output: o,
                max_bar,
                note: pedals.describe(),
            };
            let text = render(&frame);
            if tty {
                write!(out, "{CLEAR}{text}")?;
            } else {
                writeln!(out, "{text}")?;
            }
            out.flush()?;
        }
        k += 1;
        // Absolute deadlines; after a stall, resynchronise instead of bursting.
        next += period;
        let now = Instant::now();
        if now > next + period {
            next = now;
        } else if next > now {
            std::thread::sleep(next - now);
        }
    }
    Ok(())
}

fn calibrate(a: CalibrateArgs) -> Result<()> {
    let mut base = match &a.base {
        Some(p) => Calibration::load(p)?,
        None => Calibration::default(),
    };
    a.device.apply(&mut base);
    let mut link = PedalLink::new_raw(HidOpener::new(base.device.clone()), &base);
    let mut cal = Calibrator::new(base);
    let start = Instant::now();
    let mut next = start;
    let mut waited_reported = false;
    println!("{}", cal.prompt());
    loop {
        let now_ns = start.elapsed().as_nanos() as i64;
        link.poll(now_ns);
        for e in link.take_events() {
            println!("{e}");
        }
        if let (Some(map), Some(raw)) = (link.field_map(), link.raw()) {
            if cal.feed(now_ns, &map.counts(raw)) {
                println!("{}", cal.prompt());
            }
        } else if now_ns > 3_000_000_000 && !waited_reported {
            println!("waiting for the pedal board ({:?}) ...", link.status());
            waited_reported = true;
        }
        match cal.step() {
            Step::Done => break,
            Step::Failed(why) => bail!("calibration failed: {why}"),
            _ => {}
        }
        next += Duration::from_millis(1);
        let now = Instant::now();
        if now > next + Duration::from_millis(1) {
            next = now;
        } else if next > now {
            std::thread::sleep(next - now);
        }
    }
    let result = cal.result().expect("done").clone();
    result.save(&a.out)?;
    println!(
        "throttle: axis {} released {} counts, pressed {} counts\nbrake: axis {}, zero {} V, 100 % = {} bar\nwrote {}",
        result.throttle.axis,
        result.throttle.released_counts,
        result.throttle.pressed_counts,
        result.brake.axis,
        result.brake.sensor_zero_v,
        result.brake.max_bar,
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_parse_hex_and_decimal() {
        assert_eq!(parse_u16("0x1dd2"), Ok(0x1dd2));
        assert_eq!(parse_u16("7634"), Ok(7634));
        assert!(parse_u16("0xfffff").is_err());
    }
}
