//! The parser on hand-written descriptors (bytes from HID 1.11 §6.2.2, comments give each item)
//! and on the real-format fixtures of both nodes, and every limit refused with its offset.

use rigsim_hid::{
    usage, DescriptorError, Limit, Limits, Problem, ReportDescriptor, ReportKind,
    PAGE_GENERIC_DESKTOP, PAGE_PID, PAGE_SIMULATION,
};

fn fixture(path: &str) -> Vec<u8> {
    let p = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
    rigsim_hid::hex::parse_hex(&text).unwrap()
}

/// Every descriptor the nodes test against (pedal boards, a PID wheel).
pub const FIXTURES: &[&str] = &[
    "nodes/inputs/tests/data/bu0836-joystick.desc.hex",
    "nodes/inputs/tests/data/variant-report-ids.desc.hex",
    "nodes/ffb/tests/data/pid_wheel_descriptor.hex",
    "nodes/ffb/tests/data/pid_wheel_unsigned_magnitude.hex",
];

fn over(offset: usize, item: &'static str, limit: Limit, value: u64, max: u64) -> DescriptorError {
    DescriptorError {
        offset,
        item,
        problem: Problem::OverLimit { limit, value, max },
    }
}

#[test]
fn fixtures_parse_with_their_layouts() {
    for f in FIXTURES {
        let d = ReportDescriptor::parse(&fixture(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(!d.fields.is_empty(), "{f}");
    }
    // BU0836: 8 axes × 16 bits + 32 buttons × 1 bit = 160 bits = 20 bytes, no report IDs.
    let d = ReportDescriptor::parse(&fixture(FIXTURES[0])).unwrap();
    assert!(!d.uses_report_ids);
    assert_eq!(d.payload_len(ReportKind::Input, 0), 20);
    assert_eq!(d.applications(), vec![usage(PAGE_GENERIC_DESKTOP, 0x04)]);
    // PID wheel: Set Constant Force (report 21) = block index 8 bits + magnitude 16 bits.
    let d = ReportDescriptor::parse(&fixture(FIXTURES[2])).unwrap();
    assert_eq!(d.payload_len(ReportKind::Output, 21), 3);
    let mag = d
        .find_in(
            ReportKind::Output,
            usage(PAGE_PID, 0x73),
            usage(PAGE_PID, 0x70),
        )
        .unwrap();
    assert_eq!(
        (mag.bit_offset, mag.bit_size, mag.logical_min),
        (8, 16, -10000)
    );
}

#[test]
fn logical_maximum_is_unsigned_when_the_minimum_is_not_negative() {
    // Logical Min 0, Logical Max 0xFF (one byte) = 255, not −1.
    let d = [
        0x05, 0x01, 0x09, 0x30, 0x15, 0x00, 0x25, 0xFF, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
    ];
    let f = &ReportDescriptor::parse(&d).unwrap().fields[0];
    assert_eq!(
        (f.logical_min, f.logical_max, f.is_signed()),
        (0, 255, false)
    );
    // Logical Min −127 (0x81), Logical Max 127: signed.
    let d = [
        0x05, 0x01, 0x09, 0x30, 0x15, 0x81, 0x25, 0x7F, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
    ];
    let f = &ReportDescriptor::parse(&d).unwrap().fields[0];
    assert_eq!(
        (f.logical_min, f.logical_max, f.is_signed()),
        (-127, 127, true)
    );
}

#[test]
fn usage_pages_extended_usages_and_the_trailing_page_rule() {
    // Page Generic Desktop, then a 4-byte usage naming Simulation Controls / Brake (0x0002_00C5).
    let d = [
        0x05, 0x01, 0x0B, 0xC5, 0x00, 0x02, 0x00, 0x75, 0x0C, 0x95, 0x01, 0x81, 0x02,
    ];
    let f = &ReportDescriptor::parse(&d).unwrap().fields[0];
    assert_eq!(f.usages, vec![usage(PAGE_SIMULATION, 0xC5)]);
    // Usage X (GD), Usage Page Simulation, Usage Brake: each takes the page declared before it.
    let d = [
        0x05, 0x01, 0x09, 0x30, 0x05, 0x02, 0x09, 0xC5, 0x75, 0x08, 0x95, 0x02, 0x81, 0x02,
    ];
    let f = &ReportDescriptor::parse(&d).unwrap().fields[0];
    assert_eq!(
        f.usages,
        vec![
            usage(PAGE_GENERIC_DESKTOP, 0x30),
            usage(PAGE_SIMULATION, 0xC5)
        ]
    );
    // Usage X before any Usage Page, then Usage Page Generic Desktop: the page applies (Linux).
    let d = [0x09, 0x30, 0x05, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02];
    let f = &ReportDescriptor::parse(&d).unwrap().fields[0];
    assert_eq!(f.usages, vec![usage(PAGE_GENERIC_DESKTOP, 0x30)]);
}

#[test]
fn push_pop_restores_globals_but_not_the_offset() {
    // Size 8 × 1 pushed, then size 4 × 2 input, Pop, input again: 8 + 8 bits, second at bit 8.
    let d = [
        0x75, 0x08, 0x95, 0x01, 0xA4, 0x75, 0x04, 0x95, 0x02, 0x09, 0x30, 0x81, 0x02, 0xB4, 0x09,
        0x31, 0x81, 0x02,
    ];
    let r = ReportDescriptor::parse(&d).unwrap();
    assert_eq!((r.fields[0].bit_size, r.fields[0].count), (4, 2));
    assert_eq!((r.fields[1].bit_size, r.fields[1].bit_offset), (8, 8));
}

#[test]
fn structural_errors_name_the_item_and_offset() {
    let e = ReportDescriptor::parse(&[0x05, 0x01, 0xB4]).unwrap_err();
    assert_eq!(
        (e.offset, e.item, e.problem),
        (2, "Pop", Problem::PopWithoutPush)
    );
    let e = ReportDescriptor::parse(&[0x05, 0x01, 0x26, 0xFF]).unwrap_err();
    assert_eq!(e.to_string(), "report descriptor byte 2 (Logical Maximum): truncated: the item needs 2 more byte(s), 1 left");
    let e = ReportDescriptor::parse(&[0x05, 0x01, 0x09, 0x04, 0xA1, 0x01]).unwrap_err();
    assert_eq!((e.offset, e.problem), (6, Problem::UnclosedCollections(1)));
    let e = ReportDescriptor::parse(&[0xC0]).unwrap_err();
    assert_eq!(e.problem, Problem::EndCollectionWithoutCollection);
    let e = ReportDescriptor::parse(&[0x85, 0x00]).unwrap_err();
    assert_eq!(e.problem, Problem::BadReportId(0));
    let e = ReportDescriptor::parse(&[0x86, 0x00, 0x01]).unwrap_err();
    assert_eq!(e.problem, Problem::BadReportId(256));
    let e = ReportDescriptor::parse(&[0x05, 0x09, 0x19, 0x08, 0x29, 0x01]).unwrap_err();
    assert_eq!(
        (e.offset, e.item, e.problem),
        (
            4,
            "Usage Maximum",
            Problem::ReversedUsageRange {
                min: 0x9_0008,
                max: 0x9_0001
            }
        )
    );
}

#[test]
fn hostile_counts_are_refused_at_their_item() {
    let l = Limits::default();
    // Report Count 0xFFFF_FFFF (4 data bytes) at byte 2.
    let d = [0x75, 0x01, 0x97, 0xFF, 0xFF, 0xFF, 0xFF, 0x81, 0x02];
    let e = ReportDescriptor::parse(&d).unwrap_err();
    assert_eq!(
        e,
        over(2, "Report Count", Limit::ReportCount, 0xFFFF_FFFF, 12288)
    );
    assert_eq!(
        e.to_string(),
        "report descriptor byte 2 (Report Count): Report Count 4294967295 is above the limit 12288"
    );
    // Report Size 0x1_0000 bits.
    let e = ReportDescriptor::parse(&[0x77, 0x00, 0x00, 0x01, 0x00]).unwrap_err();
    assert_eq!(e, over(0, "Report Size", Limit::ReportSize, 0x1_0000, 256));
    // Usage range of 0xFFFF usages (buttons 1..=65535) on the Button page.
    let d = [0x05, 0x09, 0x19, 0x01, 0x2A, 0xFF, 0xFF];
    let e = ReportDescriptor::parse(&d).unwrap_err();
    assert_eq!(
        e,
        over(
            4,
            "Usage Maximum",
            Limit::UsageRange,
            0xFFFF,
            l.usage_range as u64
        )
    );
    // 256 bits × 12288 = 393 216 bytes in one report: above 16 384.
    let d = [0x76, 0x00, 0x01, 0x96, 0x00, 0x30, 0x81, 0x02];
    let e = ReportDescriptor::parse(&d).unwrap_err();
    assert_eq!(e, over(6, "Input", Limit::ReportLen, 393_216, 16384));
    // A descriptor longer than 4096 bytes (Usage Page items).
    let long: Vec<u8> = [0x05, 0x01].repeat(2049);
    let e = ReportDescriptor::parse(&long).unwrap_err();
    assert_eq!(
        e,
        over(4096, "descriptor", Limit::DescriptorLen, 4098, 4096)
    );
}

#[test]
fn nesting_push_and_field_counts_are_bounded() {
    let tight = Limits {
        collection_depth: 2,
        push_depth: 2,
        fields: 2,
        total_elements: 3,
        ..Limits::default()
    };
    // Three nested Collection (Application) items: the third (byte 4) is too deep.
    let e =
        ReportDescriptor::parse_with(&[0xA1, 0x01, 0xA1, 0x01, 0xA1, 0x01], &tight).unwrap_err();
    assert_eq!(e, over(4, "Collection", Limit::CollectionDepth, 3, 2));
    let e = ReportDescriptor::parse_with(&[0xA4, 0xA4, 0xA4], &tight).unwrap_err();
    assert_eq!(e, over(2, "Push", Limit::PushDepth, 3, 2));
    // Size 1, count 1, then three Input (Data) items: the third (byte 8) is field 3.
    let d = [0x75, 0x01, 0x95, 0x01, 0x81, 0x02, 0x81, 0x02, 0x81, 0x02];
    let e = ReportDescriptor::parse_with(&d, &tight).unwrap_err();
    assert_eq!(e, over(8, "Input", Limit::Fields, 3, 2));
    // Count 2 twice: 4 data elements over the limit 3 (the constant one does not count).
    let d = [0x75, 0x01, 0x95, 0x02, 0x81, 0x03, 0x81, 0x02, 0x81, 0x02];
    let e = ReportDescriptor::parse_with(&d, &Limits { fields: 8, ..tight }).unwrap_err();
    assert_eq!(e, over(8, "Input", Limit::TotalElements, 4, 3));
}
