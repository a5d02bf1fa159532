//! Bit fields of HID reports: little-endian bit streams, least significant bit first, fields
//! packed in declaration order (HID 1.11 §5.8 and §8.4). Every access is bounds-checked.

/// Widest value [bits] [`get_bits`] reads: HID logical values are 32-bit (HID 1.11 §6.2.2.7).
pub const MAX_VALUE_BITS: u32 = 32;

/// Reads `size` bits (1..=32) at bit `offset` of `buf`, sign-extended when `signed`. `None` when
/// the size is out of range or the field does not lie wholly inside `buf`.
pub fn get_bits(buf: &[u8], offset: u32, size: u32, signed: bool) -> Option<i64> {
    if size == 0 || size > MAX_VALUE_BITS {
        return None;
    }
    let end = offset as u64 + size as u64;
    if end.div_ceil(8) > buf.len() as u64 {
        return None;
    }
    let first = (offset / 8) as usize;
    let last = ((end - 1) / 8) as usize;
    let mut v: u64 = 0;
    for (k, b) in buf[first..=last].iter().enumerate() {
        v |= (*b as u64) << (8 * k);
    }
    let v = (v >> (offset % 8)) & ((1u64 << size) - 1);
    Some(if signed {
        sign_extend(v as u32, size) as i64
    } else {
        v as i64
    })
}

/// Writes the low `size` bits of `value` (two's complement for negative values) at bit `offset`
/// of `buf`; bits past the end of `buf` are dropped, never written elsewhere.
pub fn put_bits(buf: &mut [u8], offset: u32, size: u32, value: i64) {
    let v = value as u64;
    for b in 0..size.min(64) {
        let pos = offset as u64 + b as u64;
        if let Some(byte) = buf.get_mut((pos / 8) as usize) {
            let mask = 1u8 << (pos % 8);
            if (v >> b) & 1 == 1 {
                *byte |= mask;
            } else {
                *byte &= !mask;
            }
        }
    }
}

/// Sign-extends the low `size` bits of `v` (two's complement); `size` ≥ 32 returns `v` as i32.
pub fn sign_extend(v: u32, size: u32) -> i32 {
    if size == 0 {
        return 0;
    }
    if size >= 32 {
        return v as i32;
    }
    let shift = 32 - size;
    ((v << shift) as i32) >> shift
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lsb_first_across_bytes() {
        // Two packed 12-bit values 0xABC then 0x123: bytes BC, 3A, 12 (hand-packed, LSB first).
        let data = [0xBC, 0x3A, 0x12];
        assert_eq!(get_bits(&data, 0, 12, false), Some(0xABC));
        assert_eq!(get_bits(&data, 12, 12, false), Some(0x123));
        assert_eq!(get_bits(&data, 4, 4, false), Some(0xB));
        // 0xABC as signed 12 bits: 0xABC − 0x1000 = −1348.
        assert_eq!(get_bits(&data, 0, 12, true), Some(-1348));
    }

    #[test]
    fn out_of_bounds_and_bad_sizes_read_none() {
        let data = [0xFF, 0xFF];
        assert_eq!(get_bits(&data, 9, 8, false), None, "bit 16 is past the end");
        assert_eq!(get_bits(&data, 0, 0, false), None);
        assert_eq!(get_bits(&data, 0, 33, false), None);
        assert_eq!(
            get_bits(&data, u32::MAX, 32, false),
            None,
            "no offset overflow"
        );
        let mut buf = [0u8; 2];
        put_bits(&mut buf, u32::MAX - 3, 32, -1);
        assert_eq!(buf, [0, 0], "writes past the end are dropped");
    }

    #[test]
    fn round_trip_and_sign_extension() {
        let mut buf = [0u8; 4];
        put_bits(&mut buf, 3, 9, -5);
        assert_eq!(get_bits(&buf, 3, 9, true), Some(-5));
        // −5 in 9 bits = 0x1FB: unsigned reading 507.
        assert_eq!(get_bits(&buf, 3, 9, false), Some(507));
        assert_eq!(sign_extend(0x800, 12), -2048);
        assert_eq!(sign_extend(0xFFF, 12), -1);
        assert_eq!(sign_extend(0x7FF, 12), 2047);
        assert_eq!(sign_extend(0xFFFF_FFFF, 32), -1);
    }
}
