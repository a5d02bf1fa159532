//! Where a PID wheel's reports go: the bytes exchanged with a HID device, behind one small trait,
//! so the same PID report path ([`super::backend::PidWheel`]) drives a real wheel over hidapi or
//! a simulated PID device in another process ([`super::socket`]).

use anyhow::{Context, Result};

/// The HID report interface of one device. Reports are as hidapi takes and returns them: the
/// report ID first (0 when the device uses none).
pub trait PidTransport {
    /// The device's report descriptor.
    fn report_descriptor(&mut self) -> Result<Vec<u8>>;
    /// Sends an output report (interrupt OUT or SET_REPORT).
    fn write_output(&mut self, report: &[u8]) -> Result<()>;
    /// Sends a feature report (SET_REPORT Feature).
    fn send_feature(&mut self, report: &[u8]) -> Result<()>;
    /// Reads a feature report (GET_REPORT Feature); `buf[0]` holds the report ID. Returns the
    /// length, ID byte included.
    fn get_feature(&mut self, buf: &mut [u8]) -> Result<usize>;
    /// The next queued input report, without waiting; 0 when none is queued.
    fn read_input(&mut self, buf: &mut [u8]) -> Result<usize>;
}

/// A real device over hidapi (Linux hidraw).
pub struct HidapiTransport(pub hidapi::HidDevice);

impl PidTransport for HidapiTransport {
    fn report_descriptor(&mut self) -> Result<Vec<u8>> {
        let mut buf = vec![0u8; 4096];
        let n = self
            .0
            .get_report_descriptor(&mut buf)
            .context("reading the report descriptor")?;
        buf.truncate(n);
        Ok(buf)
    }
    fn write_output(&mut self, report: &[u8]) -> Result<()> {
        self.0.write(report)?;
        Ok(())
    }
    fn send_feature(&mut self, report: &[u8]) -> Result<()> {
        Ok(self.0.send_feature_report(report)?)
    }
    fn get_feature(&mut self, buf: &mut [u8]) -> Result<usize> {
        Ok(self.0.get_feature_report(buf)?)
    }
    fn read_input(&mut self, buf: &mut [u8]) -> Result<usize> {
        Ok(self.0.read_timeout(buf, 0)?)
    }
}
