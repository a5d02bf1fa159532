//! Reading an MPCDI archive written by `write` (or by another tool using the same layout).

use std::io::Read as _;

use nalgebra::Point3;

use super::pfm::Pfm;
use super::write::from_archive;
use super::{gray_png, Archive, MpcdiError, Profile};
use crate::{Calibration, Frustum, Region};

fn fmt_err(m: impl Into<String>) -> MpcdiError {
    MpcdiError::Format(m.into())
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn text_f64(n: roxmltree::Node, name: &str, ctx: &str) -> Result<f64, MpcdiError> {
    let c = child(n, name).ok_or_else(|| fmt_err(format!("{ctx}: <{name}> missing")))?;
    c.text()
        .unwrap_or("")
        .trim()
        .parse()
        .map_err(|_| fmt_err(format!("{ctx}: <{name}> is not a number")))
}

fn text<'a>(n: roxmltree::Node<'a, '_>, name: &str, ctx: &str) -> Result<&'a str, MpcdiError> {
    child(n, name)
        .and_then(|c| c.text())
        .map(str::trim)
        .ok_or_else(|| fmt_err(format!("{ctx}: <{name}> missing")))
}

/// An attribute, accepting `Xresolution` and `xResolution` spellings alike.
fn attr<'a>(n: roxmltree::Node<'a, '_>, name: &str) -> Option<&'a str> {
    n.attributes()
        .find(|a| a.name().eq_ignore_ascii_case(name))
        .map(|a| a.value())
}

/// Reads an archive's bytes.
pub fn read(bytes: &[u8]) -> Result<Archive, MpcdiError> {
    let zip_err = |e: zip::result::ZipError| MpcdiError::Zip(e.to_string());
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(zip_err)?;
    let mut get = |name: &str| -> Result<Vec<u8>, MpcdiError> {
        let mut f = z
            .by_name(name)
            .map_err(|e| MpcdiError::Zip(format!("{name}: {e}")))?;
        let mut b = Vec::new();
        f.read_to_end(&mut b)?;
        Ok(b)
    };
    let xml =
        String::from_utf8(get("mpcdi.xml")?).map_err(|_| fmt_err("mpcdi.xml is not UTF-8"))?;
    let doc = roxmltree::Document::parse(&xml).map_err(|e| fmt_err(format!("mpcdi.xml: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "MPCDI" {
        return Err(fmt_err("mpcdi.xml: the root element is not <MPCDI>"));
    }
    let profile = match attr(root, "profile") {
        Some("3d") => Profile::Simulation3d,
        Some("a3") => Profile::Advanced3d,
        p => return Err(fmt_err(format!("profile {p:?}: only 3d and a3 are read"))),
    };
    let date = attr(root, "date").unwrap_or("").to_string();
    let level: u8 = match attr(root, "level").map(|l| l.trim().parse()) {
        Some(Ok(l @ 1..=4)) => l,
        Some(_) => {
            return Err(fmt_err(format!(
                "mpcdi.xml: <MPCDI level={:?}>: expected 1, 2, 3 or 4",
                attr(root, "level").unwrap_or("")
            )))
        }
        None => return Err(fmt_err("mpcdi.xml: <MPCDI> has no level attribute")),
    };
    let display = child(root, "display").ok_or_else(|| fmt_err("<display> missing"))?;
    let files = child(root, "files").ok_or_else(|| fmt_err("<files> missing"))?;
    let mut eye = Point3::origin();
    let mut gamma = None;
    let mut bit_depth = None;
    let mut regions = Vec::new();
    for buffer in display.children().filter(|c| c.has_tag_name("buffer")) {
        for reg in buffer.children().filter(|c| c.has_tag_name("region")) {
            let id = attr(reg, "id")
                .ok_or_else(|| fmt_err("a <region> has no id"))?
                .to_string();
            let ctx = format!("mpcdi.xml, region {id}");
            let res = |a: &str| -> Result<u32, MpcdiError> {
                attr(reg, a)
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| fmt_err(format!("{ctx}: attribute {a} missing or not a number")))
            };
            let (width, height) = (res("Xresolution")?, res("Yresolution")?);
            let f = child(reg, "frustum")
                .ok_or_else(|| fmt_err(format!("{ctx}: <frustum> missing")))?;
            let frustum = Frustum {
                yaw_deg: text_f64(f, "yaw", &ctx)?,
                pitch_deg: text_f64(f, "pitch", &ctx)?,
                roll_deg: text_f64(f, "roll", &ctx)?,
                left_deg: text_f64(f, "leftAngle", &ctx)?,
                right_deg: text_f64(f, "rightAngle", &ctx)?,
                up_deg: text_f64(f, "upAngle", &ctx)?,
                down_deg: text_f64(f, "downAngle", &ctx)?,
            };
            if let Some(cf) = child(reg, "coordinateFrame") {
                let pos = [
                    text_f64(cf, "posx", &ctx)?,
                    text_f64(cf, "posy", &ctx)?,
                    text_f64(cf, "posz", &ctx)?,
                ];
                let axes: Vec<f64> = [
                    "yawx", "yawy", "yawz", "pitchx", "pitchy", "pitchz", "rollx", "rolly", "rollz",
                ]
                .iter()
                .map(|k| text_f64(cf, k, &ctx))
                .collect::<Result<_, _>>()?;
                if axes != [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0] {
                    return Err(fmt_err(format!(
                        "{ctx}: <coordinateFrame> axes (yaw, pitch, roll) {axes:?}: only x right, \
                         y up, z back is read (yaw 0 −1 0, pitch 1 0 0, roll 0 0 −1)"
                    )));
                }
                let e = from_archive(pos);
                eye = Point3::new(e[0], e[1], e[2]);
            }
            let fs = files
                .children()
                .find(|c| c.has_tag_name("fileset") && attr(*c, "region") == Some(id.as_str()))
                .ok_or_else(|| fmt_err(format!("{ctx}: no <fileset region=\"{id}\">")))?;
            let n = width as usize * height as usize;
            let gw = child(fs, "geometryWarpFile")
                .ok_or_else(|| fmt_err(format!("{ctx}: <geometryWarpFile> missing")))?;
            let warp_path = text(gw, "path", &ctx)?;
            let pfm = Pfm::from_bytes(&get(warp_path)?)
                .map_err(|e| fmt_err(format!("{warp_path}: {e}")))?;
            if pfm.width != width || pfm.height != height || pfm.channels != 3 {
                return Err(fmt_err(format!(
                    "{warp_path}: warp is {}×{}×{}, expected {width}×{height}×3 (region {id})",
                    pfm.width, pfm.height, pfm.channels
                )));
            }
            let (mut warp, mut points) = (Vec::new(), Vec::new());
            match profile {
                Profile::Simulation3d => {
                    // v from the bottom unless the file says its 2-D data starts top left.
                    let top_left = child(gw, "originOf2DData")
                        .and_then(|o| o.text())
                        .is_some_and(|t| t.trim().eq_ignore_ascii_case("topLeft"));
                    warp = pfm
                        .data
                        .chunks_exact(3)
                        .map(|c| [c[0], if top_left { c[1] } else { 1.0 - c[1] }])
                        .collect()
                }
                Profile::Advanced3d => {
                    let unit = text(gw, "geometricUnit", &ctx)?;
                    if unit != "m" {
                        return Err(fmt_err(format!(
                            "{ctx}: <geometryWarpFile><geometricUnit> is {unit:?}, only \"m\" is read"
                        )));
                    }
                    // The reference library's reader spells it originof3DData.
                    let origin = child(gw, "originOf3DData")
                        .or_else(|| child(gw, "originof3DData"))
                        .and_then(|o| o.text())
                        .map(str::trim)
                        .ok_or_else(|| {
                            fmt_err(format!("{ctx}: <geometryWarpFile><originOf3DData> missing"))
                        })?;
                    if origin != "idealEyePoint" {
                        return Err(fmt_err(format!(
                            "{ctx}: <geometryWarpFile><originOf3DData> is {origin:?}, only \
                             \"idealEyePoint\" is read"
                        )));
                    }
                    points = pfm
                        .data
                        .chunks_exact(3)
                        .map(|c| [-c[2], -c[0], c[1]])
                        .collect()
                }
            }
            let am = child(fs, "alphaMap")
                .ok_or_else(|| fmt_err(format!("{ctx}: <alphaMap> missing")))?;
            let g = text_f64(am, "gammaEmbedded", &ctx)?;
            if gamma.is_some_and(|x| x != g) {
                return Err(fmt_err(format!(
                    "{ctx}: gammaEmbedded {g} differs from another region's"
                )));
            }
            gamma = Some(g);
            let alpha_path = text(am, "path", &ctx)?;
            let (aw, ah, bits, alpha) = gray_png::decode(&get(alpha_path)?)
                .map_err(|e| fmt_err(format!("{alpha_path}: {e}")))?;
            if aw != width || ah != height || alpha.len() != n {
                return Err(fmt_err(format!(
                    "{alpha_path}: alpha map is {aw}×{ah}, expected {width}×{height} (region {id})"
                )));
            }
            if bit_depth.is_some_and(|b| b != bits) {
                return Err(fmt_err(format!(
                    "{ctx}: alpha map bit depth {bits} differs from another region's"
                )));
            }
            bit_depth = Some(bits);
            let beta = match child(fs, "betaMap") {
                None if level == 2 || level == 4 => {
                    return Err(fmt_err(format!(
                        "{ctx}: level {level} needs a <betaMap> in <fileset region=\"{id}\">"
                    )))
                }
                None => None,
                Some(bm) => {
                    // Beta maps are linear here (what the reference writer implies by writing
                    // no gammaEmbedded and nDisplay by reading them at gamma 1).
                    let bg = match child(bm, "gammaEmbedded") {
                        Some(_) => text_f64(bm, "gammaEmbedded", &ctx)?,
                        None => 1.0,
                    };
                    if bg != 1.0 {
                        return Err(fmt_err(format!(
                            "{ctx}: <betaMap><gammaEmbedded> is {bg}, only 1 (linear) is read"
                        )));
                    }
                    let beta_path = text(bm, "path", &ctx)?;
                    let (bw, bh, bbits, beta) = gray_png::decode(&get(beta_path)?)
                        .map_err(|e| fmt_err(format!("{beta_path}: {e}")))?;
                    if bw != width || bh != height || bbits != bits {
                        return Err(fmt_err(format!("{beta_path}: beta map is {bw}×{bh} at {bbits} bits, expected {width}×{height} at {bits} (region {id})")));
                    }
                    Some(beta)
                }
            };
            regions.push(Region {
                id,
                width,
                height,
                frustum,
                warp,
                points,
                alpha,
                beta,
            });
        }
    }
    if regions.is_empty() {
        return Err(fmt_err("no <region>"));
    }
    Ok(Archive {
        profile,
        date,
        calibration: Calibration {
            eye,
            gamma: gamma.unwrap_or(1.0),
            bit_depth: bit_depth.unwrap_or(8),
            regions,
        },
    })
}
