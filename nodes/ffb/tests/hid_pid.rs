//! The HID descriptor parser and PID report builders, device-less, on the descriptor in
//! tests/data/pid_wheel_descriptor.hex (written from the USB HID PID 1.0 spec). Expected bytes are
//! worked out by hand from that descriptor's bit layout (HID 1.11 §8.4: fields packed LSB first in
//! declaration order, little-endian).

use rigsim_ffb::device::hid::descriptor::{
    get_bits, parse, usage, DescriptorError, ReportKind, PAGE_PID,
};
use rigsim_ffb::device::hid::input::InputLayout;
use rigsim_ffb::device::hid::pid::{DeviceControl, PidError, PidReports};

fn descriptor_bytes() -> Vec<u8> {
    let text = include_str!("data/pid_wheel_descriptor.hex");
    text.lines()
        .flat_map(|l| {
            l.split('#')
                .next()
                .unwrap()
                .split_whitespace()
                .map(|h| u8::from_str_radix(h, 16).unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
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
    let r = p.set_effect(3).to_bytes();
    assert_eq!(r[0], 0x11);
    let b = &r[1..];
    assert_eq!(b.len(), 12);
    assert_eq!(b[0], 3, "block index");
    assert_eq!(b[1], 1, "ET Constant Force is the 1st effect type");
    assert_eq!(&b[2..4], &[0xFF, 0xFF], "infinite duration");
    assert_eq!(&b[4..8], &[0, 0, 0, 0], "trigger repeat, sample period");
    assert_eq!(b[8], 255, "full effect gain");
    assert_eq!(b[9], 0, "no trigger button");
    // Bit 0 of byte 10: X axis enabled; bit 1: direction enable; then 6 padding bits.
    assert_eq!(b[10], 0b0000_0011);
    assert_eq!(b[11], 0, "direction 0");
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
    rigsim_ffb::device::hid::descriptor::put_bits(&mut buf, 3, 9, -5);
    assert_eq!(get_bits(&buf, 3, 9, true), Some(-5));
    assert_eq!(parse(&[0x05]), Err(DescriptorError::Truncated(0)));
    assert_eq!(parse(&[0xC0]), Err(DescriptorError::UnbalancedEnd(0)));
    assert!(parse(&[0xA1, 0x01]).is_err(), "unterminated collection");
    // A joystick without PID reports is refused with a clear reason.
    let plain = [
        0x05, 0x01, 0x09, 0x04, 0xA1, 0x01, 0x09, 0x30, 0x15, 0x00, 0x26, 0xFF, 0x03, 0x75, 0x10,
        0x95, 0x01, 0x81, 0x02, 0xC0,
    ];
    let e = PidReports::new(parse(&plain).unwrap()).unwrap_err();
    assert!(e.to_string().contains("not a USB HID PID"), "{e}");
}
