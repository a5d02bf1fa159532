//! A USB HID PID wheel over hidapi (Linux `hidraw`; `linux-native-basic-udev`, no system
//! libraries). Opens by path or vendor/product id, reads its report descriptor, drives one
//! infinite constant-force effect and reads the steering axis.

use super::descriptor::parse;
use super::input::InputLayout;
use super::pid::{DeviceControl, PidReports};
use crate::device::{WheelDevice, WheelSample};
use anyhow::{anyhow, bail, Context, Result};
use rigsim_schemas::DeviceStatus;
use std::time::Instant;

/// How to find and scale the wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct HidWheelConfig {
    /// hidraw path, e.g. `/dev/hidraw3` (wins over vid/pid).
    pub path: Option<String>,
    /// USB vendor and product id.
    pub vid_pid: Option<(u16, u16)>,
    /// Motor torque at full PID magnitude [Nm] (SimSteering: 16 Nm, thesis §2.2.3).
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

/// An open PID wheel.
pub struct HidWheel {
    dev: hidapi::HidDevice,
    cfg: HidWheelConfig,
    pid: PidReports,
    input: InputLayout,
    block: u8,
    angle_rad: f64,
    rate_rad_s: f64,
    buttons: u32,
    torque_nm: f64,
    last_angle_at: Option<Instant>,
    status: DeviceStatus,
}

impl HidWheel {
    /// Opens the device, parses its descriptor and sets up the constant-force effect (actuators
    /// stay disabled until [`WheelDevice::set_enabled`]).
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
        let mut buf = vec![0u8; 4096];
        let n = dev
            .get_report_descriptor(&mut buf)
            .context("reading the report descriptor")?;
        let desc = parse(&buf[..n])?;
        let input = InputLayout::new(&desc)
            .ok_or_else(|| anyhow!("no steering axis (Steering or X) in the input report"))?;
        let pid = PidReports::new(desc)?;
        dev.set_blocking_mode(false)?;
        let mut me = Self {
            dev,
            cfg,
            pid,
            input,
            block: 1,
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

    fn send(&self, r: &super::pid::Report) -> Result<()> {
        match r.kind {
            super::descriptor::ReportKind::Feature => {
                self.dev.send_feature_report(&r.to_bytes())?
            }
            _ => {
                self.dev.write(&r.to_bytes())?;
            }
        }
        Ok(())
    }

    fn setup_effect(&mut self) -> Result<()> {
        self.send(&self.pid.device_control(DeviceControl::StopAllEffects))?;
        if let Some(create) = self.pid.create_new_effect() {
            self.send(&create)?;
            if let Some((id, len)) = self.pid.block_load_report() {
                let mut buf = vec![0u8; len + 1];
                buf[0] = id;
                let n = self.dev.get_feature_report(&mut buf)?;
                self.block = self.pid.parse_block_load(&buf[1..n.max(1)])?;
            }
        }
        if let Some(g) = self.pid.device_gain(1.0) {
            self.send(&g)?;
        }
        self.send(&self.pid.set_effect(self.block))?;
        self.send(&self.pid.constant_force(self.block, 0.0))?;
        self.send(&self.pid.start_effect(self.block))?;
        Ok(())
    }
}

impl WheelDevice for HidWheel {
    fn read(&mut self) -> Result<WheelSample> {
        let mut buf = [0u8; 256];
        let range = self.cfg.rotation_range_deg.to_radians();
        // Drain everything queued; keep the newest.
        loop {
            match self.dev.read_timeout(&mut buf, 0) {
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
            torque_nm.clamp(-self.cfg.max_torque_nm, self.cfg.max_torque_nm)
        } else {
            0.0
        };
        let r = self.pid.constant_force(
            self.block,
            self.cfg.torque_sign * t / self.cfg.max_torque_nm,
        );
        self.send(&r)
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

impl Drop for HidWheel {
    fn drop(&mut self) {
        // Leave the wheel limp whatever happened.
        let _ = self.send(&self.pid.constant_force(self.block, 0.0));
        let _ = self.send(&self.pid.device_control(DeviceControl::StopAllEffects));
        let _ = self.send(&self.pid.device_control(DeviceControl::DisableActuators));
    }
}
