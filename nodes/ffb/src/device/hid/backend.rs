//! A USB HID PID wheel: the PID report path over any [`PidTransport`] — hidapi for a real wheel
//! (Linux `hidraw`; `linux-native-basic-udev`, no system libraries), or a socket to a simulated
//! PID device. Reads the report descriptor, drives one constant-force effect of finite duration
//! that it keeps restarting (see [`super::pid`]), and reads the steering axis.

use super::input::InputLayout;
use super::pid::{
    DeviceControl, ForceDirection, PidReports, Report, EFFECT_DURATION_S, EFFECT_REFRESH_S,
};
use super::transport::{HidapiTransport, PidTransport};
use crate::device::{WheelDevice, WheelSample};
use anyhow::{anyhow, bail, Context, Result};
use rigsim_hid::{ReportDescriptor, ReportKind};
use rigsim_schemas::DeviceStatus;
use std::time::Instant;

/// How to find and scale the wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct HidWheelConfig {
    /// hidraw path, e.g. `/dev/hidraw3` (wins over vid/pid).
    pub path: Option<String>,
    /// USB vendor and product id.
    pub vid_pid: Option<(u16, u16)>,
    /// Motor torque at full PID magnitude [Nm] (SimSteering: 16 Nm, thesis §2.2.3). Capped at
    /// the device's own declared maximum when its descriptor gives one.
    pub max_torque_nm: f64,
    /// Lock-to-lock rotation the axis' logical range spans [deg] (set in the wheel's own tool).
    pub rotation_range_deg: f64,
    /// +1 or −1: device direction of a positive magnitude relative to rigsim's (anticlockwise).
    pub torque_sign: f64,
    /// +1 or −1: device axis direction relative to rigsim's (anticlockwise positive).
    pub angle_sign: f64,
}

impl Default for HidWheelConfig {
    fn default() -> Self {
        Self {
            path: None,
            vid_pid: None,
            max_torque_nm: 16.0,
            rotation_range_deg: 900.0,
            torque_sign: 1.0,
            angle_sign: 1.0,
        }
    }
}

/// A PID wheel on a transport.
pub struct PidWheel<T: PidTransport> {
    dev: T,
    cfg: HidWheelConfig,
    pid: PidReports,
    input: InputLayout,
    block: u8,
    /// Torque at full magnitude [Nm] and the largest torque commanded [Nm].
    full_scale_nm: f64,
    limit_nm: f64,
    direction: ForceDirection,
    last_start: Instant,
    angle_rad: f64,
    rate_rad_s: f64,
    buttons: u32,
    torque_nm: f64,
    last_angle_at: Option<Instant>,
    status: DeviceStatus,
}

/// A wheel over hidapi.
pub type HidWheel = PidWheel<HidapiTransport>;

impl HidWheel {
    /// Opens the device by path or vid/pid (see [`PidWheel::new`]).
    pub fn open(cfg: HidWheelConfig) -> Result<Self> {
        let api = hidapi::HidApi::new().context("initialising hidapi")?;
        let dev = match (&cfg.path, cfg.vid_pid) {
            (Some(p), _) => {
                let c = std::ffi::CString::new(p.as_str())?;
                api.open_path(&c).with_context(|| {
                    format!("opening {p} (permissions? see the udev rule in nodes/ffb/README.md)")
                })?
            }
            (None, Some((v, p))) => api
                .open(v, p)
                .with_context(|| format!("opening HID device {v:04x}:{p:04x}"))?,
            (None, None) => {
                bail!("no wheel given: --wheel-path /dev/hidrawN or --wheel-vid-pid VVVV:PPPP")
            }
        };
        dev.set_blocking_mode(false)?;
        PidWheel::new(HidapiTransport(dev), cfg)
    }
}

/// Largest motor torque accepted as a configured maximum [Nm]. The strongest direct-drive sim
/// wheels sold give about 32 Nm; a value far above is a typing error (Nm vs Ncm, an extra 0).
pub const MAX_PLAUSIBLE_TORQUE_NM: f64 = 100.0;

/// Checks a configured wheel maximum torque [Nm]: finite, positive, at most
/// [`MAX_PLAUSIBLE_TORQUE_NM`]. Parses the command-line text.
pub fn parse_max_torque_nm(text: &str) -> std::result::Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number (expected a torque in Nm, e.g. 16)"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!(
            "{text} Nm: expected a positive, finite torque in Nm"
        ));
    }
    if v > MAX_PLAUSIBLE_TORQUE_NM {
        return Err(format!(
            "{text} Nm is not plausible for a steering wheel motor (at most {MAX_PLAUSIBLE_TORQUE_NM} Nm); \
             the value is the torque at full PID magnitude, in Nm"
        ));
    }
    Ok(v)
}

/// The torque at full magnitude and the command limit [Nm]: the device's declared maximum when
/// it gives one (then the configured value can only lower the limit), else the configured value.
pub fn torque_scale(configured_nm: f64, declared_nm: Option<f64>) -> (f64, f64) {
    match declared_nm {
        Some(d) => (d, configured_nm.min(d)),
        None => (configured_nm, configured_nm),
    }
}

impl<T: PidTransport> PidWheel<T> {
    /// Parses the device's descriptor and sets up the constant-force effect (actuators stay
    /// disabled until [`WheelDevice::set_enabled`]).
    pub fn new(mut dev: T, cfg: HidWheelConfig) -> Result<Self> {
        parse_max_torque_nm(&cfg.max_torque_nm.to_string())
            .map_err(|e| anyhow!("wheel max torque: {e}"))?;
        let desc = ReportDescriptor::parse(&dev.report_descriptor()?)?;
        let input = InputLayout::new(&desc)
            .ok_or_else(|| anyhow!("no steering axis (Steering or X) in the input report"))?;
        let pid = PidReports::new(desc)?;
        let (full_scale_nm, limit_nm) =
            torque_scale(cfg.max_torque_nm, pid.declared_max_torque_nm());
        let mut me = Self {
            dev,
            cfg,
            pid,
            input,
            block: 1,
            full_scale_nm,
            limit_nm,
            direction: ForceDirection::Positive,
            last_start: Instant::now(),
            angle_rad: 0.0,
            rate_rad_s: 0.0,
            buttons: 0,
            torque_nm: 0.0,
            last_angle_at: None,
            status: DeviceStatus::Live,
        };
        me.setup_effect()?;
        Ok(me)
    }

    /// The largest torque this wheel commands [Nm].
    pub fn limit_nm(&self) -> f64 {
        self.limit_nm
    }

    fn send(&mut self, r: &Report) -> Result<()> {
        match r.kind {
            ReportKind::Feature => self.dev.send_feature(&r.to_bytes()),
            _ => self.dev.write_output(&r.to_bytes()),
        }
    }

    fn start(&mut self) -> Result<()> {
        self.send(&self.pid.start_effect(self.block))?;
        self.last_start = Instant::now();
        Ok(())
    }

    fn setup_effect(&mut self) -> Result<()> {
        self.send(&self.pid.device_control(DeviceControl::StopAllEffects))?;
        if let Some(create) = self.pid.create_new_effect() {
            self.send(&create)?;
            if let Some((id, len)) = self.pid.block_load_report() {
                let mut buf = vec![0u8; len + 1];
                buf[0] = id;
                let n = self.dev.get_feature(&mut buf)?;
                self.block = self.pid.parse_block_load(&buf[1..n.max(1)])?;
            }
        }
        if let Some(g) = self.pid.device_gain(1.0) {
            self.send(&g)?;
        }
        self.send(
            &self
                .pid
                .set_effect(self.block, EFFECT_DURATION_S, self.direction),
        )?;
        self.send(&self.pid.constant_force(self.block, 0.0))?;
        self.start()
    }

    fn write_fraction(&mut self, fraction: f64) -> Result<()> {
        let dir = self.pid.direction_for(fraction);
        if dir != self.direction {
            self.send(&self.pid.set_effect(self.block, EFFECT_DURATION_S, dir))?;
            self.direction = dir;
        }
        self.send(&self.pid.constant_force(self.block, fraction))?;
        if self.last_start.elapsed().as_secs_f64() >= EFFECT_REFRESH_S {
            self.start()?;
        }
        Ok(())
    }
}

impl<T: PidTransport> WheelDevice for PidWheel<T> {
    fn read(&mut self) -> Result<WheelSample> {
        let mut buf = [0u8; 256];
        let range = self.cfg.rotation_range_deg.to_radians();
        // Drain everything queued; keep the newest.
        loop {
            match self.dev.read_input(&mut buf) {
                Ok(0) => break,
                Ok(n) => {
                    if let Some(a) = self.input.angle_rad(&buf[..n], range) {
                        let a = a * self.cfg.angle_sign;
                        let now = Instant::now();
                        if let Some(prev) = self.last_angle_at {
                            let dt = now.duration_since(prev).as_secs_f64();
                            if dt > 1e-4 {
                                // 2 ms low-pass on the differentiated angle (encoder steps).
                                let raw = (a - self.angle_rad) / dt;
                                let k = dt / (0.002 + dt);
                                self.rate_rad_s += k * (raw - self.rate_rad_s);
                            }
                        }
                        self.last_angle_at = Some(now);
                        self.angle_rad = a;
                        self.buttons = self.input.buttons(&buf[..n]);
                    }
                }
                Err(e) => {
                    self.status = DeviceStatus::Disconnected;
                    return Err(anyhow!("reading the wheel: {e}"));
                }
            }
        }
        Ok(WheelSample {
            angle_rad: self.angle_rad,
            rate_rad_s: self.rate_rad_s,
            buttons: self.buttons,
            motor_torque_nm: self.torque_nm,
            status: self.status,
        })
    }

    fn write_torque(&mut self, torque_nm: f64) -> Result<()> {
        let t = if torque_nm.is_finite() {
            torque_nm.clamp(-self.limit_nm, self.limit_nm)
        } else {
            0.0
        };
        let fraction = self.cfg.torque_sign * t / self.full_scale_nm;
        self.write_fraction(fraction)
            .inspect_err(|_| self.status = DeviceStatus::Disconnected)?;
        self.torque_nm = t;
        Ok(())
    }

    fn set_enabled(&mut self, enabled: bool) -> Result<()> {
        let c = if enabled {
            DeviceControl::EnableActuators
        } else {
            DeviceControl::DisableActuators
        };
        self.send(&self.pid.device_control(c))
    }

    fn status(&self) -> DeviceStatus {
        self.status
    }
}

impl<T: PidTransport> Drop for PidWheel<T> {
    fn drop(&mut self) {
        // Leave the wheel limp whatever happened.
        let _ = self.send(&self.pid.constant_force(self.block, 0.0));
        let _ = self.send(&self.pid.device_control(DeviceControl::StopAllEffects));
        let _ = self.send(&self.pid.device_control(DeviceControl::DisableActuators));
    }
}
