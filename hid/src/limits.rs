//! Explicit bounds on what a report descriptor may declare. A descriptor comes from a device —
//! a buggy firmware or a hostile gadget — so every count that sizes an allocation or a bit offset
//! is checked against one of these before it is used. The defaults follow the Linux HID core
//! (`include/linux/hid.h`), so any descriptor Linux accepts within them is accepted here.

/// Bounds for [`crate::ReportDescriptor::parse_with`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Longest descriptor [bytes] (Linux `HID_MAX_DESCRIPTOR_SIZE` = 4096).
    pub descriptor_len: usize,
    /// Largest Report Size of a main item [bits per element] (Linux refuses > 256).
    pub report_size_bits: u32,
    /// Largest Report Count of a main item [elements] (Linux `HID_MAX_USAGES` = 12288).
    pub report_count: u32,
    /// Longest report payload [bytes] after the report-ID byte (Linux `HID_MAX_BUFFER_SIZE`).
    pub report_len_bytes: u32,
    /// Most main items with data (fields) in one descriptor.
    pub fields: usize,
    /// Most usages one Usage Minimum/Maximum range may name.
    pub usage_range: u32,
    /// Most usages (single or from ranges) before one main item.
    pub usages_per_item: usize,
    /// Most usages summed over all fields of the descriptor.
    pub total_usages: usize,
    /// Most data elements (Report Counts of non-constant fields) summed over the descriptor:
    /// bounds what a node expands into one entry per element.
    pub total_elements: u64,
    /// Deepest collection nesting.
    pub collection_depth: usize,
    /// Most collections in the descriptor.
    pub collections: usize,
    /// Deepest Push stack (Linux `HID_GLOBAL_STACK_SIZE` = 4; a little room above it).
    pub push_depth: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            descriptor_len: 4096,
            report_size_bits: 256,
            report_count: 12288,
            report_len_bytes: 16384,
            fields: 1024,
            usage_range: 4096,
            usages_per_item: 12288,
            total_usages: 65536,
            total_elements: 65536,
            collection_depth: 32,
            collections: 1024,
            push_depth: 16,
        }
    }
}

/// Which bound a descriptor broke (named in the error message).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    DescriptorLen,
    ReportSize,
    ReportCount,
    ReportLen,
    Fields,
    UsageRange,
    UsagesPerItem,
    TotalUsages,
    TotalElements,
    CollectionDepth,
    Collections,
    PushDepth,
}

impl Limit {
    /// What the bound limits, with its unit, for error messages.
    pub fn describe(self) -> &'static str {
        match self {
            Limit::DescriptorLen => "descriptor length [bytes]",
            Limit::ReportSize => "Report Size [bits]",
            Limit::ReportCount => "Report Count",
            Limit::ReportLen => "report length [bytes]",
            Limit::Fields => "number of fields",
            Limit::UsageRange => "usages in one Usage Minimum..Maximum range",
            Limit::UsagesPerItem => "usages before one main item",
            Limit::TotalUsages => "usages in the whole descriptor",
            Limit::TotalElements => "data elements in the whole descriptor",
            Limit::CollectionDepth => "collection nesting depth",
            Limit::Collections => "number of collections",
            Limit::PushDepth => "Push depth",
        }
    }

    /// The bound's value in `limits`.
    pub fn value_in(self, l: &Limits) -> u64 {
        match self {
            Limit::DescriptorLen => l.descriptor_len as u64,
            Limit::ReportSize => l.report_size_bits as u64,
            Limit::ReportCount => l.report_count as u64,
            Limit::ReportLen => l.report_len_bytes as u64,
            Limit::Fields => l.fields as u64,
            Limit::UsageRange => l.usage_range as u64,
            Limit::UsagesPerItem => l.usages_per_item as u64,
            Limit::TotalUsages => l.total_usages as u64,
            Limit::TotalElements => l.total_elements,
            Limit::CollectionDepth => l.collection_depth as u64,
            Limit::Collections => l.collections as u64,
            Limit::PushDepth => l.push_depth as u64,
        }
    }
}
