//! Terminal rendering for `rigsim inputs monitor`: plain-ANSI bar graphs of raw axes and the
//! calibrated pedals. Pure: builds a string from a frame, so it is tested without a terminal.

use crate::processing::PedalOutput;
use rigsim_schemas::DeviceStatus;

/// Clear screen and home the cursor (ANSI).
pub const CLEAR: &str = "\x1b[2J\x1b[H";

/// One raw axis as shown: name, counts, volts, and its ADC full scale.
#[derive(Debug, Clone, PartialEq)]
pub struct RawAxisView {
    pub name: String,
    pub counts: i32,
    pub volts: f64,
    pub full_scale_counts: u32,
    /// `throttle` / `brake` when the calibration uses this axis.
    pub role: Option<&'static str>,
}

/// Everything one screen shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub title: String,
    pub raw: Vec<RawAxisView>,
    pub output: PedalOutput,
    /// Brake pressure at a full bar [bar].
    pub max_bar: f64,
    /// Extra line (link status, error, counters).
    pub note: String,
}

/// `[#####.....]` with `width` cells for `frac` in 0..1 (clamped).
pub fn bar(frac: f64, width: usize) -> String {
    let f = if frac.is_finite() {
        frac.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let full = (f * width as f64).round() as usize;
    format!("[{}{}]", "#".repeat(full), ".".repeat(width - full))
}

fn status_word(s: DeviceStatus) -> &'static str {
    match s {
        DeviceStatus::Live => "LIVE",
        DeviceStatus::Mock => "MOCK",
        DeviceStatus::Replay => "REPLAY",
        DeviceStatus::Disconnected => "DISCONNECTED (fallback values)",
        DeviceStatus::Fault => "SENSOR FAULT (fallback values)",
    }
}

/// Renders a frame (no clear-screen; the caller prefixes [`CLEAR`]).
pub fn render(f: &Frame) -> String {
    const W: usize = 40;
    let mut s = String::new();
    s.push_str(&format!("{}\n", f.title));
    s.push_str(&format!("status: {}\n\n", status_word(f.output.status)));
    if !f.raw.is_empty() {
        s.push_str("raw axes            counts     volts\n");
        for a in &f.raw {
            let role = a.role.map(|r| format!(" <- {r}")).unwrap_or_default();
            s.push_str(&format!(
                "  {:<8} {} {:>6} {:>7.3} V{}\n",
                a.name,
                bar(a.counts as f64 / a.full_scale_counts as f64, W),
                a.counts,
                a.volts,
                role
            ));
        }
        s.push('\n');
    }
    let o = &f.output;
    let flag = |fault: bool| if fault { "  FAULT" } else { "" };
    s.push_str(&format!(
        "  throttle {} {:>6.1} %{}\n",
        bar(o.throttle, W),
        o.throttle * 100.0,
        flag(o.throttle_fault)
    ));
    s.push_str(&format!(
        "  brake    {} {:>6.1} bar{}\n",
        bar(o.brake_bar / f.max_bar, W),
        o.brake_bar,
        flag(o.brake_fault)
    ));
    s.push_str(&format!(
        "  paddles  up {}  down {}   buttons {:#010x}\n",
        if o.gear_up { "[X]" } else { "[ ]" },
        if o.gear_down { "[X]" } else { "[ ]" },
        o.buttons
    ));
    if !f.note.is_empty() {
        s.push_str(&format!("\n{}\n", f.note));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_scale_and_clamp() {
        assert_eq!(bar(0.5, 10), "[#####.....]");
        assert_eq!(bar(0.0, 4), "[....]");
        assert_eq!(bar(1.7, 4), "[####]");
        assert_eq!(bar(f64::NAN, 4), "[....]");
    }

    #[test]
    fn frame_shows_raw_and_calibrated_values() {
        let f = Frame {
            title: "pedals".into(),
            raw: vec![RawAxisView {
                name: "Y".into(),
                counts: 2048,
                volts: 2.5,
                full_scale_counts: 4096,
                role: Some("brake"),
            }],
            output: PedalOutput {
                throttle: 0.25,
                brake_bar: 55.0,
                status: DeviceStatus::Live,
                gear_up: true,
                ..Default::default()
            },
            max_bar: 110.0,
            note: String::new(),
        };
        let s = render(&f);
        assert!(s.contains("status: LIVE"));
        assert!(
            s.contains(
                "  Y        [####################....................]   2048   2.500 V <- brake"
            ),
            "{s}"
        );
        assert!(
            s.contains("throttle [##########..............................]   25.0 %"),
            "{s}"
        );
        assert!(
            s.contains("brake    [####################....................]   55.0 bar"),
            "{s}"
        );
        assert!(s.contains("up [X]  down [ ]"));
    }
}
