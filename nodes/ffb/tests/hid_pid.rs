//! The HID descriptor parser and PID report builders, device-less, on the descriptor in
//! tests/data/pid_wheel_descriptor.hex (written from the USB HID PID 1.0 spec). Expected bytes are
//! worked out by hand from that descriptor's bit layout (HID 1.11 §8.4: fields packed LSB first in
//! declaration order, little-endian).

use rigsim_ffb::device::hid::input::InputLayout;
use rigsim_ffb::device::hid::pid::{DeviceControl, ForceDirection, PidError, PidReports};
use rigsim_ffb::device::hid::pid_device::PidDevice;
use rigsim_ffb::device::hid::transport::PidTransport;
use rigsim_ffb::device::hid::{HidWheelConfig, PidWheel};
use rigsim_ffb::device::WheelDevice;
use rigsim_hid::{get_bits, put_bits, usage, Problem, ReportDescriptor, ReportKind, PAGE_PID};
use std::cell::{Cell, RefCell};
use std::rc::Rc;

fn descriptor_bytes() -> Vec<u8> {
    rigsim_hid::hex::parse_hex(include_str!("data/pid_wheel_descriptor.hex")).unwrap()
}

fn parse(d: &[u8]) -> Result<ReportDescriptor, rigsim_hid::DescriptorError> {
    ReportDescriptor::parse(d)
}

fn reports() -> PidReports {
    PidReports::new(parse(&descriptor_bytes()).unwrap()).unwrap()
}

#[test]
fn parser_finds_report_ids_and_lengths_from_the_descriptor() {
    let d = parse(&descriptor_bytes()).unwrap();
    assert!(d.uses_report_ids);
    // Input 3: X 16 bits + 8 button bits = 3 bytes.
    assert_eq!(d.payload_len(ReportKind::Input, 3), 3);
    // Set Effect 17: 8+8+3·16+8+8+1+1+6+8 = 96 bits = 12 bytes.
    assert_eq!(d.payload_len(ReportKind::Output, 17), 12);
    // Set Constant Force 21: 8 + 16 bits = 3 bytes.
    assert_eq!(d.payload_len(ReportKind::Output, 21), 3);
    // Create New Effect feature 5: 8 + 9 + 7 = 24 bits.
    assert_eq!(d.payload_len(ReportKind::Feature, 5), 3);
    assert_eq!(
        d.report_of_collection(ReportKind::Output, usage(PAGE_PID, 0x73)),
        Some(21)
    );
    let mag = d.find(ReportKind::Output, usage(PAGE_PID, 0x70)).unwrap();
    assert_eq!(
        (
            mag.logical_min,
            mag.logical_max,
            mag.bit_offset,
            mag.bit_size
        ),
        (-10000, 10000, 8, 16)
    );
    let dur = d.find(ReportKind::Output, usage(PAGE_PID, 0x50)).unwrap();
    assert_eq!(dur.count, 3);
    assert_eq!(dur.usages.len(), 3);
    // 4-byte logical maximum 65535 with minimum 0.
    let ram = d.find(ReportKind::Feature, usage(PAGE_PID, 0xAC)).unwrap();
    assert_eq!(ram.logical_max, 65535);
}

#[test]
fn constant_force_report_scales_and_signs() {
    let p = reports();
    // +0.5 of full scale → 5000 = 0x1388 on block 1, report ID 21 (0x15) first.
    assert_eq!(
        p.constant_force(1, 0.5).to_bytes(),
        vec![0x15, 0x01, 0x88, 0x13]
    );
    // −1.0 → −10000 = 0xD8F0.
    assert_eq!(
        p.constant_force(2, -1.0).to_bytes(),
        vec![0x15, 0x02, 0xF0, 0xD8]
    );
    // Beyond full scale and NaN are clamped / zeroed.
    assert_eq!(
        p.constant_force(1, 7.0).to_bytes(),
        vec![0x15, 0x01, 0x10, 0x27]
    );
    assert_eq!(
        p.constant_force(1, f64::NAN).to_bytes(),
        vec![0x15, 0x01, 0x00, 0x00]
    );
}

#[test]
fn device_control_and_gain_and_operation() {
    let p = reports();
    // Array field, logical min 1: Enable = 1st usage → 1, Disable → 2, Stop All → 3.
    assert_eq!(
        p.device_control(DeviceControl::EnableActuators).to_bytes(),
        vec![0x1C, 1]
    );
    assert_eq!(
        p.device_control(DeviceControl::DisableActuators).to_bytes(),
        vec![0x1C, 2]
    );
    assert_eq!(
        p.device_control(DeviceControl::StopAllEffects).to_bytes(),
        vec![0x1C, 3]
    );
    assert_eq!(p.device_gain(1.0).unwrap().to_bytes(), vec![0x1D, 255]);
    assert_eq!(p.device_gain(0.5).unwrap().to_bytes(), vec![0x1D, 128]);
    // Effect Operation 26: block 4, Op Effect Start (1st → 1), loop count 1.
    assert_eq!(p.start_effect(4).to_bytes(), vec![0x1A, 4, 1, 1]);
    assert_eq!(
        p.create_new_effect().unwrap().to_bytes(),
        vec![0x05, 1, 0, 0]
    );
}

#[test]
fn set_effect_layout() {
    let p = reports();
    let r = p.set_effect(3, 0.1, ForceDirection::Positive).to_bytes();
    assert_eq!(r[0], 0x11);
    let b = &r[1..];
    assert_eq!(b.len(), 12);
    assert_eq!(b[0], 3, "block index");
    assert_eq!(b[1], 1, "ET Constant Force is the 1st effect type");
    // Duration 100 ms (PID times are ms): 0x0064, not the infinite 0xFFFF.
    assert_eq!(&b[2..4], &[0x64, 0x00], "100 ms duration");
    assert_eq!(&b[4..8], &[0, 0, 0, 0], "trigger repeat, sample period");
    assert_eq!(b[8], 255, "full effect gain");
    assert_eq!(b[9], 0, "no trigger button");
    // Bit 0 of byte 10: X axis enabled; bit 1: direction enable; then 6 padding bits.
    assert_eq!(b[10], 0b0000_0011);
    // Direction 90° on 0..255 = one turn: 255 × 90/360 = 63.75 → 64.
    assert_eq!(b[11], 64, "direction 90°");
    // 270°: 255 × 0.75 = 191.25 → 191.
    assert_eq!(
        p.set_effect(3, 0.1, ForceDirection::Negative).to_bytes()[12],
        191
    );
}

#[test]
fn block_load_parsing() {
    let p = reports();
    assert_eq!(p.block_load_report(), Some((6, 4)));
    // Block 7, status Success (1st → 1), RAM 0x1234.
    assert_eq!(p.parse_block_load(&[7, 1, 0x34, 0x12]), Ok(7));
    assert!(matches!(
        p.parse_block_load(&[7, 2, 0, 0]),
        Err(PidError::BlockLoad(_))
    ));
    assert!(matches!(
        p.parse_block_load(&[0, 1, 0, 0]),
        Err(PidError::BlockLoad(_))
    ));
}

#[test]
fn input_axis_and_buttons() {
    let d = parse(&descriptor_bytes()).unwrap();
    let l = InputLayout::new(&d).unwrap();
    let range = 900f64.to_radians();
    // X = 16384 (0x4000), centre −0.5, half-span 32767.5: (16384 + 0.5)/32767.5 × 450° = 225.0103°.
    let a = l.angle_rad(&[3, 0x00, 0x40, 0b0000_0101], range).unwrap();
    assert!(
        (a.to_degrees() - 225.0103).abs() < 1e-3,
        "{}",
        a.to_degrees()
    );
    let a = l.angle_rad(&[3, 0x00, 0x80, 0], range).unwrap();
    assert!((a.to_degrees() + 450.0).abs() < 0.01);
    // Buttons 1 and 3 pressed.
    assert_eq!(l.buttons(&[3, 0, 0, 0b0000_0101]), 0b101);
    // Another report ID is not the axis.
    assert_eq!(l.angle_rad(&[4, 0, 0, 0], range), None);
}

#[test]
fn bits_round_trip_and_errors() {
    let mut buf = [0u8; 4];
    put_bits(&mut buf, 3, 9, -5);
    assert_eq!(get_bits(&buf, 3, 9, true), Some(-5));
    let e = parse(&[0x05]).unwrap_err();
    assert_eq!(
        (e.offset, e.problem),
        (0, Problem::Truncated { needed: 1, left: 0 })
    );
    let e = parse(&[0xC0]).unwrap_err();
    assert_eq!(
        (e.offset, e.problem),
        (0, Problem::EndCollectionWithoutCollection)
    );
    assert!(parse(&[0xA1, 0x01]).is_err(), "unterminated collection");
    // A joystick without PID reports is refused with a clear reason.
    let plain = [
        0x05, 0x01, 0x09, 0x04, 0xA1, 0x01, 0x09, 0x30, 0x15, 0x00, 0x26, 0xFF, 0x03, 0x75, 0x10,
        0x95, 0x01, 0x81, 0x02, 0xC0,
    ];
    let e = PidReports::new(parse(&plain).unwrap()).unwrap_err();
    assert!(e.to_string().contains("not a USB HID PID"), "{e}");
}

/// A transport straight into a simulated [`PidDevice`] in this process, with a test clock [s].
#[derive(Clone)]
struct Direct {
    dev: Rc<RefCell<PidDevice>>,
    now: Rc<Cell<f64>>,
}

impl PidTransport for Direct {
    fn report_descriptor(&mut self) -> anyhow::Result<Vec<u8>> {
        Ok(self.dev.borrow().descriptor().to_vec())
    }
    fn write_output(&mut self, r: &[u8]) -> anyhow::Result<()> {
        self.dev.borrow_mut().output_report(r, self.now.get());
        Ok(())
    }
    fn send_feature(&mut self, r: &[u8]) -> anyhow::Result<()> {
        self.dev.borrow_mut().set_feature(r);
        Ok(())
    }
    fn get_feature(&mut self, buf: &mut [u8]) -> anyhow::Result<usize> {
        let r = self.dev.borrow_mut().get_feature(buf[0]);
        buf[..r.len()].copy_from_slice(&r);
        Ok(r.len())
    }
    fn read_input(&mut self, _buf: &mut [u8]) -> anyhow::Result<usize> {
        Ok(0)
    }
}

fn wheel_on(fixture: &str) -> (PidWheel<Direct>, Direct) {
    let bytes = rigsim_hid::hex::parse_hex(fixture).unwrap();
    let t = Direct {
        dev: Rc::new(RefCell::new(PidDevice::new(&bytes).unwrap())),
        now: Rc::new(Cell::new(0.0)),
    };
    let mut w = PidWheel::new(t.clone(), HidWheelConfig::default()).unwrap();
    w.set_enabled(true).unwrap();
    (w, t)
}

const SIGNED: &str = include_str!("data/pid_wheel_descriptor.hex");
const UNSIGNED: &str = include_str!("data/pid_wheel_unsigned_magnitude.hex");

/// −8 Nm of 16 Nm full scale is −0.5 of full force on both descriptor variants: a signed
/// Magnitude carries the sign; an unsigned one (logical 0..10000) gets |0.5| with the Set Effect
/// direction 270°. Before: an unsigned device got |−0.5| and no sign anywhere (Direction was
/// always 0), so a negative request could never come out negative; and Direction 0, which a
/// polar PID device plays as no X force, for both variants.
#[test]
fn negative_torque_is_negative_on_signed_and_unsigned_magnitude_devices() {
    for (name, fixture) in [("signed", SIGNED), ("unsigned", UNSIGNED)] {
        let (mut w, t) = wheel_on(fixture);
        for (nm, expect) in [
            (8.0, 0.5),
            (-8.0, -0.5),
            (4.0, 0.25),
            (-16.0, -1.0),
            (0.0, 0.0),
        ] {
            w.write_torque(nm).unwrap();
            let f = t.dev.borrow().force_fraction(t.now.get());
            // Direction 64 of 0..255 is 90.35°, 191 is 269.65°: sin = ±0.99998.
            assert!(
                (f - expect).abs() < 1e-4,
                "{name}: {nm} Nm gave {f} of full force"
            );
        }
    }
    // The unsigned magnitude itself never carries a sign.
    let p =
        PidReports::new(parse(&rigsim_hid::hex::parse_hex(UNSIGNED).unwrap()).unwrap()).unwrap();
    assert!(!p.magnitude_is_signed());
    assert_eq!(
        p.constant_force(1, -0.5).to_bytes(),
        vec![0x15, 0x01, 0x88, 0x13]
    );
}

/// An unsigned Magnitude with no Direction in Set Effect cannot give a negative torque: refused.
#[test]
fn unsigned_magnitude_without_direction_is_refused() {
    // The Direction collection's field with Report Count 0: no Direction field at all.
    let text = UNSIGNED.replace(
        "0B 01 00 0A 00 #     Usage (Ordinals: Instance 1)\n15 00        #       Logical Minimum (0)\n26 FF 00     #       Logical Maximum (255)\n75 08        #       Report Size (8)\n95 01",
        "0B 01 00 0A 00 #\n15 00 #\n26 FF 00 #\n75 08 #\n95 00",
    );
    assert_ne!(text, UNSIGNED);
    let e = PidReports::new(parse(&rigsim_hid::hex::parse_hex(&text).unwrap()).unwrap());
    assert!(
        matches!(e, Err(PidError::UnsignedWithoutDirection(0, 10000))),
        "{e:?}"
    );
}

/// The effect lasts 100 ms from its last Start, as the device plays it: torque held at 99 ms
/// after the last report, zero at 100 ms with no further report. Before: duration 0xFFFF
/// (infinite), and the device kept the torque for ever.
#[test]
fn the_device_drops_the_torque_100_ms_after_the_host_goes_silent() {
    for fixture in [SIGNED, UNSIGNED] {
        let (mut w, t) = wheel_on(fixture);
        w.write_torque(12.0).unwrap();
        let d = t.dev.borrow();
        assert!((d.force_fraction(0.0) - 0.75).abs() < 1e-4);
        assert!(
            (d.force_fraction(0.099) - 0.75).abs() < 1e-4,
            "held within the duration"
        );
        assert_eq!(
            d.force_fraction(0.100),
            0.0,
            "expired: the host sent nothing more"
        );
    }
}

/// A declared maximum caps the configured one. HID units (HID 1.11 §6.2.2.7): Unit 0xE121 = SI
/// Linear, length² · mass · time⁻² = g·cm²/s² = 10⁻⁷ Nm; Physical Maximum 12 000 at Unit
/// Exponent 4 is 1.2·10⁸ g·cm²/s² = 12 Nm at full Magnitude.
#[test]
fn configured_max_torque_is_capped_at_the_declared_maximum() {
    use rigsim_ffb::device::hid::backend::{parse_max_torque_nm, torque_scale};
    let text = SIGNED.replace(
        "26 10 27     #     Logical Maximum (10000)\n75 10",
        "26 10 27 #\n47 E0 2E 00 00 # Physical Maximum 12000\n55 04 # Unit Exponent 4\n67 21 E1 00 00 # Unit\n75 10",
    );
    assert_ne!(text, SIGNED);
    let p = PidReports::new(parse(&rigsim_hid::hex::parse_hex(&text).unwrap()).unwrap()).unwrap();
    let declared = p.declared_max_torque_nm().unwrap();
    assert!((declared - 12.0).abs() < 1e-9, "{declared}");
    assert_eq!(torque_scale(16.0, Some(declared)), (12.0, 12.0));
    assert_eq!(torque_scale(8.0, Some(declared)), (12.0, 8.0));
    assert_eq!(torque_scale(16.0, None), (16.0, 16.0));
    // No unit on the fixture's Magnitude: nothing declared.
    assert_eq!(reports().declared_max_torque_nm(), None);
    for bad in ["NaN", "0", "-1", "inf", "101", "x"] {
        assert!(parse_max_torque_nm(bad).is_err(), "{bad}");
    }
    assert_eq!(parse_max_torque_nm("16"), Ok(16.0));
    // A wheel configured with a bad maximum is refused, not a panic at the first torque.
    let bytes = rigsim_hid::hex::parse_hex(SIGNED).unwrap();
    let t = Direct {
        dev: Rc::new(RefCell::new(PidDevice::new(&bytes).unwrap())),
        now: Rc::new(Cell::new(0.0)),
    };
    let cfg = HidWheelConfig {
        max_torque_nm: f64::NAN,
        ..Default::default()
    };
    assert!(PidWheel::new(t, cfg).is_err());
}
