//! Fuzzing the parser with a seeded generator: random bytes, random well-formed items (biased to
//! hostile values such as a 32-bit Report Count), and mutated fixtures (the real-format
//! descriptors both nodes test). Property for every descriptor: no panic; a parsed descriptor
//! stays within the limits; reading and writing every element of every report it declares stays
//! inside the report; and the parse allocates at most a fixed bound (measured by a counting
//! allocator on this thread), whatever the descriptor declares.
//!
//! `cargo test -p rigsim-hid --test fuzz` runs 100 000 descriptors; the ignored test runs
//! 1 000 000 (`cargo test --release -p rigsim-hid --test fuzz -- --ignored`).

use rigsim_hid::{Limits, ReportDescriptor, ReportKind};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Instant;

/// Counts this thread's live and peak heap bytes.
struct Counting;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = LIVE.try_with(|live| {
            let now = live.get() + l.size();
            live.set(now);
            let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
        });
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        let _ = LIVE.try_with(|live| live.set(live.get().saturating_sub(l.size())));
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Heap bound for one parse [bytes]. From the default limits: ≤ 1024 fields × ~150 B, ≤ 65 536
/// field usages × 4 B, ≤ 12 288 pending local usages × 8 B, ≤ 1024 collection paths of ≤ 32
/// usages × 4 B per field, Vec doubling ×2: well under 2 MiB. A Vec sized by a hostile
/// 32-bit count would need gigabytes.
const HEAP_BOUND: usize = 4 << 20;

/// SplitMix64: a small, well-mixed, seeded generator (Steele, Lea & Flood 2014).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn fixtures() -> Vec<Vec<u8>> {
    [
        include_str!("../../nodes/inputs/tests/data/bu0836-joystick.desc.hex"),
        include_str!("../../nodes/inputs/tests/data/variant-report-ids.desc.hex"),
        include_str!("../../nodes/ffb/tests/data/pid_wheel_descriptor.hex"),
        include_str!("../../nodes/ffb/tests/data/pid_wheel_unsigned_magnitude.hex"),
    ]
    .iter()
    .map(|t| rigsim_hid::hex::parse_hex(t).unwrap())
    .collect()
}

/// A data value biased to the edges a hostile device would pick.
fn edgy(r: &mut Rng) -> u32 {
    match r.below(6) {
        0 => 0,
        1 => u32::MAX,
        2 => 1 << r.below(32),
        3 => (1u32 << r.below(32)).wrapping_sub(1),
        _ => r.next() as u32,
    }
}

/// One short item: any tag and type, data size 0/1/2/4.
fn push_item(r: &mut Rng, out: &mut Vec<u8>) {
    let size = r.below(4) as u8;
    let prefix = ((r.below(16) as u8) << 4) | ((r.below(4) as u8) << 2) | size;
    let prefix = if prefix == 0xFE { 0xFF } else { prefix };
    out.push(prefix);
    let v = edgy(r);
    out.extend_from_slice(&v.to_le_bytes()[..[0, 1, 2, 4][size as usize]]);
}

fn random_bytes(r: &mut Rng) -> Vec<u8> {
    let n = r.below(300);
    (0..n).map(|_| r.next() as u8).collect()
}

fn random_items(r: &mut Rng) -> Vec<u8> {
    let mut v = Vec::new();
    for _ in 0..r.below(120) {
        push_item(r, &mut v);
    }
    v
}

fn mutated(r: &mut Rng, fx: &[Vec<u8>]) -> Vec<u8> {
    let mut v = fx[r.below(fx.len())].clone();
    for _ in 0..1 + r.below(6) {
        let at = r.below(v.len() + 1);
        match r.below(6) {
            0 if !v.is_empty() => {
                let i = at.min(v.len() - 1);
                v[i] ^= 1 << r.below(8);
            }
            1 if !v.is_empty() => {
                let i = at.min(v.len() - 1);
                v[i] = r.next() as u8;
            }
            2 => {
                let mut item = Vec::new();
                push_item(r, &mut item);
                v.splice(at..at, item);
            }
            3 => {
                let end = (at + r.below(8)).min(v.len());
                v.drain(at..end);
            }
            4 => {
                // A hostile global right here: Report Count/Size or Report ID with a 4-byte value.
                let tag = [0x97u8, 0x77, 0x87, 0x2B, 0x1B][r.below(5)];
                let mut item = vec![tag];
                item.extend_from_slice(&edgy(r).to_le_bytes());
                v.splice(at..at, item);
            }
            _ => {
                // Duplicate a slice (nesting, repeated main items).
                let end = (at + r.below(40)).min(v.len());
                let copy = v[at..end].to_vec();
                v.splice(at..at, copy);
            }
        }
    }
    v
}

/// Checks one descriptor; returns whether it parsed.
fn check(desc: &[u8], limits: &Limits) -> bool {
    let base = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(base));
    let parsed = ReportDescriptor::parse_with(desc, limits);
    let peak = PEAK.with(|p| p.get()) - base;
    assert!(
        peak <= HEAP_BOUND,
        "parse allocated {peak} bytes for {desc:02x?}"
    );
    match parsed {
        Err(e) => {
            assert!(e.offset <= desc.len().max(limits.descriptor_len), "{e}");
            assert!(!e.to_string().is_empty());
            false
        }
        Ok(d) => {
            assert!(d.fields.len() <= limits.fields);
            assert!(d.collections.len() <= limits.collections);
            let usages: usize = d.fields.iter().map(|f| f.usages.len()).sum();
            assert!(usages <= limits.total_usages);
            for f in &d.fields {
                assert!(f.count >= 1 && f.count <= limits.report_count);
                assert!(f.bit_size >= 1 && f.bit_size <= limits.report_size_bits);
                assert!(f.collections.len() <= limits.collection_depth);
            }
            for kind in [ReportKind::Input, ReportKind::Output, ReportKind::Feature] {
                for id in d.report_ids(kind).collect::<Vec<_>>() {
                    let len = d.payload_len(kind, id);
                    assert!(len <= limits.report_len_bytes as usize);
                    let mut buf = vec![0xA5u8; len];
                    for f in d.fields_of(kind, id) {
                        // Every element lies inside its report.
                        let end = f.bit_offset as u64 + f.count as u64 * f.bit_size as u64;
                        assert!(end <= len as u64 * 8);
                        for i in 0..f.count.min(64) {
                            if f.bit_size <= 32 {
                                assert!(f.read(&buf, i).is_some());
                            }
                            f.write(&mut buf, i, -1);
                        }
                    }
                }
            }
            true
        }
    }
}

fn run(n: u64, seed: u64) {
    let fx = fixtures();
    let limits = Limits::default();
    for f in &fx {
        assert!(check(f, &limits), "a fixture must parse");
    }
    let mut r = Rng(seed);
    let (mut ok, mut kinds) = (0u64, [0u64; 3]);
    let t0 = Instant::now();
    for _ in 0..n {
        let k = r.below(3);
        let d = match k {
            0 => random_bytes(&mut r),
            1 => random_items(&mut r),
            _ => mutated(&mut r, &fx),
        };
        kinds[k] += 1;
        ok += check(&d, &limits) as u64;
    }
    println!(
        "{n} descriptors (random bytes {}, random items {}, mutated fixtures {}) in {:.1} s, {ok} parsed",
        kinds[0],
        kinds[1],
        kinds[2],
        t0.elapsed().as_secs_f64()
    );
    assert!(
        ok > 0,
        "some descriptors must parse, or the property checks nothing"
    );
}

#[test]
fn fuzz_ci() {
    run(100_000, 0x5EED_0001);
}

#[test]
#[ignore = "1 M descriptors: cargo test --release -p rigsim-hid --test fuzz -- --ignored --nocapture"]
fn fuzz_one_million() {
    run(1_000_000, 0x5EED_0002);
}
