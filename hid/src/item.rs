//! The item walk (HID 1.11 §6.2.2.2–3): a descriptor is a sequence of short items — a prefix byte
//! (tag, type, data size 0/1/2/4) and up to four little-endian data bytes — and long items
//! (prefix 0xFE, none defined by HID 1.11), which are skipped.

use crate::error::{DescriptorError, Problem};

/// The item type in bits 2..3 of the prefix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ItemType {
    Main,
    Global,
    Local,
    Reserved,
}

/// One short item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Item {
    /// Byte offset of the prefix in the descriptor.
    pub offset: usize,
    pub kind: ItemType,
    /// Tag in bits 4..7 of the prefix.
    pub tag: u8,
    /// Number of data bytes: 0, 1, 2 or 4.
    pub size: usize,
    /// The data bytes, little-endian, zero-extended.
    pub data: u32,
}

impl Item {
    /// The data as a two's-complement number of its own size (logical and physical extents,
    /// unit exponent).
    pub fn signed(&self) -> i32 {
        match self.size {
            0 => 0,
            1 => self.data as u8 as i8 as i32,
            2 => self.data as u16 as i16 as i32,
            _ => self.data as i32,
        }
    }

    /// The item's name (HID 1.11 §6.2.2.4–8), for error messages.
    pub fn name(&self) -> &'static str {
        match (self.kind, self.tag) {
            (ItemType::Main, 0x8) => "Input",
            (ItemType::Main, 0x9) => "Output",
            (ItemType::Main, 0xA) => "Collection",
            (ItemType::Main, 0xB) => "Feature",
            (ItemType::Main, 0xC) => "End Collection",
            (ItemType::Global, 0x0) => "Usage Page",
            (ItemType::Global, 0x1) => "Logical Minimum",
            (ItemType::Global, 0x2) => "Logical Maximum",
            (ItemType::Global, 0x3) => "Physical Minimum",
            (ItemType::Global, 0x4) => "Physical Maximum",
            (ItemType::Global, 0x5) => "Unit Exponent",
            (ItemType::Global, 0x6) => "Unit",
            (ItemType::Global, 0x7) => "Report Size",
            (ItemType::Global, 0x8) => "Report ID",
            (ItemType::Global, 0x9) => "Report Count",
            (ItemType::Global, 0xA) => "Push",
            (ItemType::Global, 0xB) => "Pop",
            (ItemType::Local, 0x0) => "Usage",
            (ItemType::Local, 0x1) => "Usage Minimum",
            (ItemType::Local, 0x2) => "Usage Maximum",
            (ItemType::Local, _) => "local item",
            (ItemType::Main, _) => "main item",
            (ItemType::Global, _) => "global item",
            (ItemType::Reserved, _) => "reserved item",
        }
    }
}

/// Iterates the short items of `desc`; yields an error (and then stops) on a truncated item.
pub fn items(desc: &[u8]) -> Items<'_> {
    Items { desc, pos: 0 }
}

/// See [`items`].
pub struct Items<'a> {
    desc: &'a [u8],
    pos: usize,
}

impl Iterator for Items<'_> {
    type Item = Result<Item, DescriptorError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let offset = self.pos;
            let prefix = *self.desc.get(offset)?;
            let left = self.desc.len() - offset - 1;
            let truncated = |needed: usize, item: &'static str| {
                Some(Err(DescriptorError {
                    offset,
                    item,
                    problem: Problem::Truncated { needed, left },
                }))
            };
            if prefix == 0xFE {
                // Long item: bDataSize, bLongItemTag, then bDataSize bytes.
                let Some(&size) = self.desc.get(offset + 1) else {
                    self.pos = self.desc.len();
                    return truncated(2, "long item");
                };
                let needed = 2 + size as usize;
                if needed > left {
                    self.pos = self.desc.len();
                    return truncated(needed, "long item");
                }
                self.pos = offset + 1 + needed;
                continue;
            }
            let size = [0usize, 1, 2, 4][(prefix & 3) as usize];
            let kind = match (prefix >> 2) & 3 {
                0 => ItemType::Main,
                1 => ItemType::Global,
                2 => ItemType::Local,
                _ => ItemType::Reserved,
            };
            let mut item = Item {
                offset,
                kind,
                tag: prefix >> 4,
                size,
                data: 0,
            };
            if size > left {
                self.pos = self.desc.len();
                return truncated(size, item.name());
            }
            for (k, b) in self.desc[offset + 1..offset + 1 + size].iter().enumerate() {
                item.data |= (*b as u32) << (8 * k);
            }
            self.pos = offset + 1 + size;
            return Some(Ok(item));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_long_and_truncated_items() {
        // Usage Page (0x05 0x01), a long item of 1 data byte (FE 01 22 AA), Logical Maximum with
        // a 4-byte value (27 FF FF 00 00), then Report Size with its byte missing (75).
        let d = [
            0x05, 0x01, 0xFE, 0x01, 0x22, 0xAA, 0x27, 0xFF, 0xFF, 0x00, 0x00, 0x75,
        ];
        let v: Vec<_> = items(&d).collect();
        assert_eq!(v.len(), 3);
        let a = v[0].as_ref().unwrap();
        assert_eq!(
            (a.offset, a.kind, a.tag, a.data),
            (0, ItemType::Global, 0, 1)
        );
        let b = v[1].as_ref().unwrap();
        assert_eq!((b.offset, b.tag, b.size, b.data), (6, 2, 4, 0xFFFF));
        assert_eq!(
            v[2],
            Err(DescriptorError {
                offset: 11,
                item: "Report Size",
                problem: Problem::Truncated { needed: 1, left: 0 }
            })
        );
    }

    #[test]
    fn signed_data_by_size() {
        let it = |size, data| Item {
            offset: 0,
            kind: ItemType::Global,
            tag: 1,
            size,
            data,
        };
        assert_eq!(it(1, 0x81).signed(), -127);
        assert_eq!(it(2, 0xD8F0).signed(), -10000);
        assert_eq!(it(4, 0xFFFF_FFFF).signed(), -1);
        assert_eq!(it(0, 0).signed(), 0);
    }
}
