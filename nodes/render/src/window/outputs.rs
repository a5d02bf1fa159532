//! Which monitor shows which projector's output (pure: no window system).
//!
//! Default: the monitors sorted left to right by their position on the desktop, assigned to the
//! projectors in the screen file's order (left, centre, right for the room). `--outputs
//! left=DP-1,centre=DP-2,right=HDMI-1` names them instead (monitor names as the X server's
//! RandR reports them: `xrandr --listmonitors`). Never a silent overlap: fewer monitors than
//! projectors, an unknown name, a monitor given twice, or a monitor whose mode is not the
//! projector's resolution is an error that lists the monitors found.

use std::fmt;

/// A monitor as the window system reports it (physical pixels on the X screen).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Monitor {
    /// RandR output name, e.g. "DP-1" (empty if the server gave none).
    pub name: String,
    /// Top-left corner on the desktop [px].
    pub x: i32,
    pub y: i32,
    /// Current mode [px].
    pub width: u32,
    pub height: u32,
    /// Current refresh rate [mHz], if known.
    pub refresh_mhz: Option<u32>,
}

impl fmt::Display for Monitor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = if self.name.is_empty() {
            "(unnamed)"
        } else {
            &self.name
        };
        write!(
            f,
            "{name} at ({}, {}), {}×{}",
            self.x, self.y, self.width, self.height
        )?;
        if let Some(r) = self.refresh_mhz {
            write!(f, " {:.2} Hz", f64::from(r) / 1000.0)?;
        }
        Ok(())
    }
}

/// A projector to place: its name (the screen file's) and resolution [px].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Projector {
    pub name: String,
    pub width: u32,
    pub height: u32,
}

/// `--outputs`: projector name → monitor name, in the order given.
pub type Explicit = Vec<(String, String)>;

/// Parses `--outputs left=DP-1,centre=DP-2,right=HDMI-1`.
pub fn parse_outputs(s: &str) -> Result<Explicit, String> {
    let mut out: Explicit = Vec::new();
    for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
        let Some((p, m)) = item.split_once('=') else {
            return Err(format!(
                "--outputs {s:?}: expected PROJECTOR=MONITOR pairs separated by commas, e.g. \
                 left=DP-1,centre=DP-2,right=HDMI-1; {item:?} has no '='"
            ));
        };
        let (p, m) = (p.trim(), m.trim());
        if p.is_empty() || m.is_empty() {
            return Err(format!(
                "--outputs {s:?}: {item:?} needs a projector name and a monitor name"
            ));
        }
        if out.iter().any(|(q, _)| q == p) {
            return Err(format!("--outputs {s:?}: projector {p:?} is given twice"));
        }
        out.push((p.to_string(), m.to_string()));
    }
    if out.is_empty() {
        return Err(format!(
            "--outputs {s:?}: expected PROJECTOR=MONITOR pairs, e.g. left=DP-1,centre=DP-2"
        ));
    }
    Ok(out)
}

/// Why the projectors could not be placed; every message lists the monitors found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputsError {
    pub problem: String,
    pub monitors: Vec<Monitor>,
}

impl fmt::Display for OutputsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}; monitors found:", self.problem)?;
        if self.monitors.is_empty() {
            write!(f, " none")?;
        }
        for m in &self.monitors {
            write!(f, "\n  {m}")?;
        }
        Ok(())
    }
}

impl std::error::Error for OutputsError {}

/// For each projector (in order), the index into `monitors` that shows it.
///
/// A monitor whose current mode is not its projector's resolution is refused, not warned about:
/// the warp is computed per projector pixel, so a 1280×800 output on a 1920×1080 mode would be
/// scaled (by the GPU or the projector) and every pixel would land off its calibrated place on
/// the screen, seams and blend included. Set the mode (`xrandr --output NAME --mode 1280x800`)
/// or fix the screen file's `resolution_px`.
pub fn assign(
    projectors: &[Projector],
    monitors: &[Monitor],
    explicit: Option<&Explicit>,
) -> Result<Vec<usize>, OutputsError> {
    let err = |problem: String| OutputsError {
        problem,
        monitors: monitors.to_vec(),
    };
    let chosen: Vec<usize> = match explicit {
        None => {
            if monitors.len() < projectors.len() {
                return Err(err(format!(
                    "{} projectors ({}) need {} monitors, {} found (or name them with --outputs)",
                    projectors.len(),
                    names(projectors),
                    projectors.len(),
                    monitors.len()
                )));
            }
            let mut order: Vec<usize> = (0..monitors.len()).collect();
            // left to right; top to bottom, then name, only to make ties deterministic
            order.sort_by_key(|&i| (monitors[i].x, monitors[i].y, monitors[i].name.clone()));
            order.truncate(projectors.len());
            order
        }
        Some(explicit) => {
            for (p, _) in explicit {
                if !projectors.iter().any(|q| &q.name == p) {
                    return Err(err(format!(
                        "--outputs: no projector {p:?} in the screen file (it has {})",
                        names(projectors)
                    )));
                }
            }
            let mut chosen = Vec::new();
            for pr in projectors {
                let Some((_, m)) = explicit.iter().find(|(p, _)| p == &pr.name) else {
                    return Err(err(format!(
                        "--outputs names no monitor for projector {:?} (every projector of the \
                         screen file needs one: {})",
                        pr.name,
                        names(projectors)
                    )));
                };
                let Some(i) = monitors.iter().position(|x| &x.name == m) else {
                    return Err(err(format!(
                        "--outputs {}={m}: no monitor named {m:?}",
                        pr.name
                    )));
                };
                if let Some(k) = chosen.iter().position(|&c| c == i) {
                    return Err(err(format!(
                        "--outputs: monitor {m:?} is given to both {:?} and {:?}",
                        projectors[k].name, pr.name
                    )));
                }
                chosen.push(i);
            }
            chosen
        }
    };
    for (pr, &i) in projectors.iter().zip(&chosen) {
        let m = &monitors[i];
        if (m.width, m.height) != (pr.width, pr.height) {
            return Err(err(format!(
                "monitor {} for projector {:?} runs at {}×{}, the projector's resolution is \
                 {}×{} (the warp is per projector pixel: set the mode with `xrandr --output {} \
                 --mode {}x{}`, or fix resolution_px in the screen file)",
                m.name,
                pr.name,
                m.width,
                m.height,
                pr.width,
                pr.height,
                m.name,
                pr.width,
                pr.height
            )));
        }
    }
    Ok(chosen)
}

fn names(projectors: &[Projector]) -> String {
    projectors
        .iter()
        .map(|p| p.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mon(name: &str, x: i32, w: u32, h: u32) -> Monitor {
        Monitor {
            name: name.into(),
            x,
            y: 0,
            width: w,
            height: h,
            refresh_mhz: None,
        }
    }

    fn room() -> Vec<Projector> {
        ["left", "centre", "right"]
            .map(|n| Projector {
                name: n.into(),
                width: 1280,
                height: 800,
            })
            .to_vec()
    }

    #[test]
    fn by_default_monitors_go_left_to_right_in_the_screen_files_order() {
        // listed out of order; positions say DP-2 is leftmost
        let ms = [
            mon("HDMI-1", 2560, 1280, 800),
            mon("DP-2", 0, 1280, 800),
            mon("DP-1", 1280, 1280, 800),
        ];
        assert_eq!(assign(&room(), &ms, None).unwrap(), vec![1, 2, 0]);
    }

    #[test]
    fn outputs_name_the_monitors() {
        let ms = abc();
        let e = parse_outputs("left=C, centre=A,right=B").unwrap();
        assert_eq!(assign(&room(), &ms, Some(&e)).unwrap(), vec![2, 0, 1]);
    }

    /// Monitors A, B, C left to right, each 1280×800.
    fn abc() -> [Monitor; 3] {
        [
            mon("A", 0, 1280, 800),
            mon("B", 1280, 1280, 800),
            mon("C", 2560, 1280, 800),
        ]
    }

    #[test]
    fn too_few_monitors_is_an_error_listing_them() {
        let ms = [mon("DP-1", 0, 1280, 800)];
        let e = assign(&room(), &ms, None).unwrap_err().to_string();
        assert!(
            e.starts_with("3 projectors (left, centre, right) need 3 monitors, 1 found"),
            "{e}"
        );
        assert!(
            e.ends_with("monitors found:\n  DP-1 at (0, 0), 1280×800"),
            "{e}"
        );
    }

    #[test]
    fn an_unknown_monitor_name_is_an_error() {
        let ms = abc();
        let e = parse_outputs("left=A,centre=DP-9,right=C").unwrap();
        let msg = assign(&room(), &ms, Some(&e)).unwrap_err().to_string();
        assert!(
            msg.starts_with("--outputs centre=DP-9: no monitor named \"DP-9\""),
            "{msg}"
        );
        assert!(msg.contains("\n  B at (1280, 0)"), "{msg}");
    }

    #[test]
    fn a_monitor_twice_or_a_projector_left_out_is_an_error() {
        let ms = abc();
        let twice = parse_outputs("left=A,centre=A,right=C").unwrap();
        let msg = assign(&room(), &ms, Some(&twice)).unwrap_err().to_string();
        assert!(
            msg.contains("monitor \"A\" is given to both \"left\" and \"centre\""),
            "{msg}"
        );
        let short = parse_outputs("left=A,centre=B").unwrap();
        let msg = assign(&room(), &ms, Some(&short)).unwrap_err().to_string();
        assert!(msg.contains("no monitor for projector \"right\""), "{msg}");
        let unknown = parse_outputs("middle=A").unwrap();
        let msg = assign(&room(), &ms, Some(&unknown))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("no projector \"middle\""), "{msg}");
    }

    #[test]
    fn a_wrong_mode_is_refused_with_the_fix() {
        let ms = [
            mon("A", 0, 1280, 800),
            mon("B", 1280, 1920, 1080),
            mon("C", 3200, 1280, 800),
        ];
        let msg = assign(&room(), &ms, None).unwrap_err().to_string();
        assert!(
            msg.starts_with("monitor B for projector \"centre\" runs at 1920×1080, the projector's resolution is 1280×800"),
            "{msg}"
        );
        assert!(msg.contains("xrandr --output B --mode 1280x800"), "{msg}");
    }

    #[test]
    fn bad_outputs_syntax_says_what_was_expected() {
        let e = parse_outputs("left:DP-1").unwrap_err();
        assert!(e.contains("expected PROJECTOR=MONITOR pairs"), "{e}");
        assert!(parse_outputs("left=")
            .unwrap_err()
            .contains("needs a projector name and a monitor name"));
        assert!(parse_outputs("left=A,left=B")
            .unwrap_err()
            .contains("\"left\" is given twice"));
    }
}
