//! Pedals: throttle and hydraulic brake line pressure from a 12-bit USB HID controller
