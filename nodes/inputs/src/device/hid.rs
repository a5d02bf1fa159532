//! The real backend over hidapi (`linux-native-basic-udev`: hidraw, no libudev needed).

use super::{DeviceError, DeviceOpener, PedalDevice};
use crate::calibration::DeviceConfig;
use hidapi::{HidApi, HidDevice};
use std::ffi::CString;

/// Generic Desktop usages of a joystick / gamepad top-level collection (HID Usage Tables §4).
const USAGE_JOYSTICK: u16 = 0x04;
const USAGE_GAMEPAD: u16 = 0x05;

/// Largest report descriptor hidapi returns (HID_API_MAX_REPORT_DESCRIPTOR_SIZE).
const MAX_DESCRIPTOR: usize = 4096;

/// One HID device as enumeration shows it, for `rigsim inputs monitor --list`.
#[derive(Debug, Clone)]
pub struct HidSummary {
    pub path: String,
    pub vendor_id: u16,
    pub product_id: u16,
    pub usage_page: u16,
    pub usage: u16,
    pub product: String,
}

impl HidSummary {
    pub fn is_joystick(&self) -> bool {
        self.usage_page == 0x01 && (self.usage == USAGE_JOYSTICK || self.usage == USAGE_GAMEPAD)
    }
}

fn io(e: hidapi::HidError) -> DeviceError {
    DeviceError::Io(e.to_string())
}

/// Lists HID devices.
pub fn list(api: &HidApi) -> Vec<HidSummary> {
    api.device_list()
        .map(|d| HidSummary {
            path: d.path().to_string_lossy().into_owned(),
            vendor_id: d.vendor_id(),
            product_id: d.product_id(),
            usage_page: d.usage_page(),
            usage: d.usage(),
            product: d.product_string().unwrap_or("").to_string(),
        })
        .collect()
}

/// Opens the configured device: by path, else by vendor/product id, else the first joystick.
pub struct HidOpener {
    api: Option<HidApi>,
    cfg: DeviceConfig,
}

impl HidOpener {
    pub fn new(cfg: DeviceConfig) -> Self {
        HidOpener { api: None, cfg }
    }
}

impl DeviceOpener for HidOpener {
    fn open(&mut self) -> Result<Box<dyn PedalDevice>, DeviceError> {
        let api = match &mut self.api {
            Some(api) => {
                api.refresh_devices().map_err(io)?; // Replugged devices get a new hidraw node.
                api
            }
            None => self.api.insert(HidApi::new().map_err(io)?),
        };
        let devices = list(api);
        let chosen = if let Some(p) = &self.cfg.path {
            devices
                .iter()
                .find(|d| &d.path == p)
                .ok_or_else(|| DeviceError::NotFound(format!("path {p}")))?
        } else if let (Some(v), Some(p)) = (self.cfg.vendor_id, self.cfg.product_id) {
            // A composite device lists one entry per interface: prefer its joystick interface.
            devices
                .iter()
                .filter(|d| d.vendor_id == v && d.product_id == p)
                .max_by_key(|d| d.is_joystick())
                .ok_or_else(|| DeviceError::NotFound(format!("vendor {v:#06x} product {p:#06x}")))?
        } else {
            devices.iter().find(|d| d.is_joystick()).ok_or_else(|| {
                DeviceError::NotFound(format!(
                    "no joystick among {} HID device(s); set [device] path or vendor_id/product_id",
                    devices.len()
                ))
            })?
        };
        let cpath =
            CString::new(chosen.path.clone()).map_err(|e| DeviceError::Io(e.to_string()))?;
        let dev = api.open_path(&cpath).map_err(io)?;
        Ok(Box::new(HidPedals {
            dev,
            name: format!(
                "{} ({:04x}:{:04x} {})",
                chosen.path, chosen.vendor_id, chosen.product_id, chosen.product
            ),
        }))
    }
}

/// An open hidapi device.
pub struct HidPedals {
    dev: HidDevice,
    name: String,
}

impl PedalDevice for HidPedals {
    fn describe(&self) -> String {
        self.name.clone()
    }

    fn report_descriptor(&mut self) -> Result<Vec<u8>, DeviceError> {
        let mut buf = vec![0u8; MAX_DESCRIPTOR];
        let n = self.dev.get_report_descriptor(&mut buf).map_err(io)?;
        buf.truncate(n);
        Ok(buf)
    }

    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, DeviceError> {
        self.dev.read_timeout(buf, timeout_ms).map_err(io)
    }
}
