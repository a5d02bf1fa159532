//! The HID path without a device: real-format descriptors and hand-encoded raw reports (see the
//! comments in tests/data) through the same parser and decoder the hidapi backend uses.

use rigsim_hid::{usage, ReportKind, PAGE_GENERIC_DESKTOP};
use rigsim_inputs::hid::hex::parse_hex;
use rigsim_inputs::hid::{AxisId, FieldMap, RawInputs, ReportDescriptor, ReportError};

fn data(name: &str) -> String {
    let p = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn map_of(desc: &str) -> FieldMap {
    let bytes = parse_hex(&data(desc)).unwrap();
    FieldMap::from_descriptor(&ReportDescriptor::parse(&bytes).unwrap())
}

fn reports(name: &str) -> Vec<Vec<u8>> {
    data(name)
        .lines()
        .map(|l| parse_hex(l).unwrap())
        .filter(|r| !r.is_empty())
        .collect()
}

fn ax(name: &str) -> AxisId {
    AxisId::parse(name).unwrap()
}

#[test]
fn bu0836_descriptor_has_eight_12_bit_axes_and_32_buttons() {
    let bytes = parse_hex(&data("bu0836-joystick.desc.hex")).unwrap();
    let d = ReportDescriptor::parse(&bytes).unwrap();
    assert!(!d.uses_report_ids);
    assert_eq!(
        d.applications(),
        vec![usage(PAGE_GENERIC_DESKTOP, 0x04)],
        "a Joystick application collection"
    );
    // 8 axes × 16 bits + 32 × 1 bit = 160 bits = 20 bytes.
    assert_eq!(d.payload_len(ReportKind::Input, 0), 20);
    let m = FieldMap::from_descriptor(&d);
    let names: Vec<String> = m.axes.iter().map(|a| a.id.to_string()).collect();
    assert_eq!(names, ["X", "Y", "Z", "Rx", "Ry", "Rz", "Slider", "Dial"]);
    for (k, a) in m.axes.iter().enumerate() {
        assert_eq!((a.field.bit_offset, a.field.bit_size), (16 * k as u32, 16));
        assert_eq!(
            (a.field.logical_min, a.field.logical_max, a.field.signed),
            (0, 4095, false)
        );
    }
    assert_eq!(m.button_count(), 32);
}

#[test]
fn bu0836_reports_decode_to_the_encoded_values() {
    let m = map_of("bu0836-joystick.desc.hex");
    let r = reports("bu0836-reports.hex");
    let s = m.decode(&r[0]).unwrap();
    let expect = [
        ("X", 400),
        ("Y", 3600),
        ("Z", 0),
        ("Rx", 4095),
        ("Ry", 2048),
        ("Rz", 1),
        ("Slider", 2748),
        ("Dial", 291),
    ];
    for (n, v) in expect {
        assert_eq!(s.axis(ax(n)), Some(v), "axis {n}");
    }
    assert_eq!(
        s.buttons,
        (1 << 0) | (1 << 1) | (1 << 31),
        "buttons 1, 2, 32"
    );
    let s = m.decode(&r[1]).unwrap();
    assert!(s.axes.values().all(|&v| v == 0));
    assert_eq!(s.buttons, 0);
}

#[test]
fn variant_with_report_ids_and_packed_signed_axes() {
    let m = map_of("variant-report-ids.desc.hex");
    assert!(m.uses_report_ids);
    let names: Vec<String> = m.axes.iter().map(|a| a.id.to_string()).collect();
    assert_eq!(
        names,
        ["Rz", "Y", "X", "Slider", "Brake", "Accelerator"],
        "descriptor order, not an assumed one"
    );
    // Slider comes after 3 × 12 bits and 4 padding bits; Pop restored size/count, not the offset.
    assert_eq!(m.axis(ax("Slider")).unwrap().field.bit_offset, 40);
    assert!(m.axis(ax("Rz")).unwrap().field.signed);
    assert!(!m.axis(ax("Slider")).unwrap().field.signed);
    assert_eq!(m.button_count(), 8);

    let r = reports("variant-reports.hex");
    let mut s = RawInputs::default();
    assert_eq!(m.decode_into(&r[0], &mut s), Ok(1));
    assert_eq!(s.axis(ax("Rz")), Some(-2048));
    assert_eq!(s.axis(ax("Y")), Some(-1));
    assert_eq!(s.axis(ax("X")), Some(1000));
    assert_eq!(s.axis(ax("Slider")), Some(4000));
    assert_eq!(
        s.buttons,
        (1 << 1) | (1 << 4),
        "array slots 2 and 5, third slot empty"
    );
    assert_eq!(s.axis(ax("Brake")), None, "report 2 not seen yet");
    // Report 2 adds its axes and leaves report 1's values alone.
    assert_eq!(m.decode_into(&r[1], &mut s), Ok(2));
    assert_eq!(s.axis(ax("Brake")), Some(3000));
    assert_eq!(s.axis(ax("Accelerator")), Some(150));
    assert_eq!(s.axis(ax("X")), Some(1000));
    assert_eq!(s.buttons, (1 << 1) | (1 << 4));
}

#[test]
fn bad_reports_are_refused_not_half_read() {
    let m = map_of("variant-report-ids.desc.hex");
    assert_eq!(m.decode(&[3, 0, 0]), Err(ReportError::UnknownReportId(3)));
    assert_eq!(
        m.decode(&[1, 0, 0]),
        Err(ReportError::TooShort {
            report_id: 1,
            got: 2,
            expected: 8
        })
    );
    assert_eq!(m.decode(&[]), Err(ReportError::Empty));
    let m = map_of("bu0836-joystick.desc.hex");
    assert_eq!(
        m.decode(&[0; 19]),
        Err(ReportError::TooShort {
            report_id: 0,
            got: 19,
            expected: 20
        })
    );
}

#[test]
fn raw_report_through_calibration_to_bar() {
    use rigsim_inputs::{Binding, Calibration, PedalProcessor};
    use rigsim_schemas::DeviceStatus;
    let m = map_of("bu0836-joystick.desc.hex");
    let cal = Calibration::default(); // throttle X, brake Y
    let b = Binding::new(&cal, &m).unwrap();
    let r = reports("bu0836-reports.hex");
    let reading = b.reading(&m.decode(&r[2]).unwrap()).unwrap();
    let mut p = PedalProcessor::new(&cal, 1e-3);
    let o = p.step(0, Some(&reading));
    assert_eq!(o.status, DeviceStatus::Live);
    // Throttle: (2048 − 410) / (3686 − 410) = 0.5; dead zones 0.02 each: (0.5 − 0.02) / 0.96 = 0.5.
    assert!((o.throttle - 0.5).abs() < 1e-12, "{}", o.throttle);
    // Brake: 2253 × 5 / 4096 = 2.750244 V → (2.250244 / 4) × 160 = 90.00977 bar; u = /110 = 0.818271;
    // dead zone 0.01: (0.818271 − 0.01) / 0.99 × 110 = 89.8078 bar.
    assert!((o.brake_bar - 89.8078).abs() < 1e-3, "{}", o.brake_bar);
    assert!(o.gear_up && !o.gear_down);
    // A device without the configured axis is refused with the axes it has.
    let mut cal2 = Calibration::default();
    cal2.brake.axis = "Brake".into();
    let e = Binding::new(&cal2, &m).unwrap_err();
    assert!(
        e.contains("brake.axis = Brake") && e.contains("X, Y, Z, Rx, Ry, Rz, Slider, Dial"),
        "{e}"
    );
}

#[test]
fn example_calibration_file_is_the_defaults() {
    use rigsim_inputs::Calibration;
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pedals.example.toml");
    assert_eq!(Calibration::load(&p).unwrap(), Calibration::default());
}

/// The encoder the simulated pedal board uses (`FieldMap::encode`) is the exact inverse of the
/// decoder: re-encoding each hand-packed report of both descriptors gives back the same bytes.
#[test]
fn encode_is_the_inverse_of_decode_byte_for_byte() {
    for (desc, reps) in [
        ("bu0836-joystick.desc.hex", "bu0836-reports.hex"),
        ("variant-report-ids.desc.hex", "variant-reports.hex"),
    ] {
        let m = map_of(desc);
        for r in reports(reps) {
            let mut s = RawInputs::default();
            let rid = m.decode_into(&r, &mut s).unwrap();
            assert_eq!(m.encode(rid, &s).unwrap(), r, "{reps}: report {r:02x?}");
        }
    }
    let m = map_of("variant-report-ids.desc.hex");
    assert_eq!(
        m.encode(3, &RawInputs::default()),
        Err(ReportError::UnknownReportId(3))
    );
}
