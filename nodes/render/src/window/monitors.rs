//! The monitors winit sees. On X11 that is one per active RandR CRTC (winit's X11 backend
//! lists CRTCs with a mode and an output; `xrandr --setmonitor` monitors do not count), named
//! after the CRTC's first output ("DP-1", "HDMI-1"; "DUMMY0" on Xorg's dummy driver).

use winit::event_loop::ActiveEventLoop;
use winit::monitor::MonitorHandle;

use super::outputs::Monitor;

/// Every monitor with its handle (for placing a window on it), in winit's order.
pub fn list(event_loop: &ActiveEventLoop) -> Vec<(Monitor, MonitorHandle)> {
    event_loop
        .available_monitors()
        .map(|h| (describe(&h), h))
        .collect()
}

/// A monitor's name, position, current size and refresh rate.
pub fn describe(h: &MonitorHandle) -> Monitor {
    let (pos, size) = (h.position(), h.size());
    Monitor {
        name: h.name().unwrap_or_default(),
        x: pos.x,
        y: pos.y,
        width: size.width,
        height: size.height,
        refresh_mhz: h.refresh_rate_millihertz(),
    }
}
