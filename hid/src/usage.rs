//! 32-bit extended usages (HID 1.11 §6.2.2.8): usage page in the high 16 bits, usage id in the low
//! 16 bits, and the usage pages rigsim reads (HID Usage Tables 1.3).

/// A 32-bit extended usage.
pub type Usage = u32;

/// Generic Desktop (HID Usage Tables §4): X, Y, Z, Rx, ..., Joystick.
pub const PAGE_GENERIC_DESKTOP: u16 = 0x01;
/// Simulation Controls (§5): Steering, Accelerator, Brake.
pub const PAGE_SIMULATION: u16 = 0x02;
/// Button (§12): usage id n = button n.
pub const PAGE_BUTTON: u16 = 0x09;
/// Physical Interface Device (USB HID PID 1.0 §5): force feedback.
pub const PAGE_PID: u16 = 0x0F;

/// The extended usage of `id` on `page`.
pub const fn usage(page: u16, id: u16) -> Usage {
    ((page as u32) << 16) | id as u32
}

/// Page of an extended usage.
pub const fn usage_page(u: Usage) -> u16 {
    (u >> 16) as u16
}

/// Id of an extended usage within its page.
pub const fn usage_id(u: Usage) -> u16 {
    (u & 0xFFFF) as u16
}
