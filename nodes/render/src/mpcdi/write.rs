//! Writing an MPCDI archive.

use std::fmt::Write as _;
use std::io::Write as _;

use super::pfm::Pfm;
use super::{gray_png, MpcdiError, Profile};
use crate::Calibration;

/// The archive's file names for a region.
pub(super) fn file_names(id: &str) -> (String, String, String) {
    (
        format!("{id}_warp.pfm"),
        format!("{id}_alpha.png"),
        format!("{id}_beta.png"),
    )
}

/// Rig frame (x forward, y left, z up) → archive frame (x right, y up, z back).
pub(super) fn to_archive(p: [f64; 3]) -> [f64; 3] {
    [-p[1], p[2], -p[0]]
}

/// Archive frame → rig frame.
pub(super) fn from_archive(p: [f64; 3]) -> [f64; 3] {
    [-p[2], -p[0], p[1]]
}

fn to_archive_f32(p: [f32; 3]) -> [f32; 3] {
    [-p[1], p[2], -p[0]]
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The zip archive's bytes. `date` goes into the `date` attribute as given (the reference
/// reader expects `YYYY-MM-DD HH:MM:SS`); nothing in the archive depends on the clock, so the
/// same calibration gives the same bytes.
pub fn write(cal: &Calibration, profile: Profile, date: &str) -> Result<Vec<u8>, MpcdiError> {
    let total_w: u32 = cal.regions.iter().map(|r| r.width).sum();
    let max_h = cal.regions.iter().map(|r| r.height).max().unwrap_or(0);
    let has_beta = cal.regions.iter().any(|r| r.beta.is_some());
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="utf-8"?>"#);
    let _ = writeln!(
        x,
        r#"<MPCDI profile="{}" level="{}" version="1.0" date="{}">"#,
        profile.tag(),
        // Level 3 = per-pixel warp, level 4 = per-pixel warp and beta maps (the reference
        // library's `CreateProfile::UpdateLevel`; its `ValidateProfile` requires a beta map at
        // levels 2 and 4). Our warps are always per pixel.
        if has_beta { 4 } else { 3 },
        escape(date)
    );
    let _ = writeln!(x, "  <display>");
    let _ = writeln!(
        x,
        r#"    <buffer id="rigsim" Xresolution="{total_w}" Yresolution="{max_h}">"#
    );
    let mut x0 = 0u32;
    for r in &cal.regions {
        let f = &r.frustum;
        let _ = writeln!(
            x,
            r#"      <region id="{}" Xresolution="{}" Yresolution="{}" x="{:?}" y="0" xsize="{:?}" ysize="{:?}">"#,
            escape(&r.id),
            r.width,
            r.height,
            f64::from(x0) / f64::from(total_w),
            f64::from(r.width) / f64::from(total_w),
            f64::from(r.height) / f64::from(max_h)
        );
        x0 += r.width;
        // `{:?}` prints the shortest text that reads back to the same f64.
        let _ = writeln!(
            x,
            "        <frustum><yaw>{:?}</yaw><pitch>{:?}</pitch><roll>{:?}</roll>\
             <rightAngle>{:?}</rightAngle><leftAngle>{:?}</leftAngle>\
             <upAngle>{:?}</upAngle><downAngle>{:?}</downAngle></frustum>",
            f.yaw_deg, f.pitch_deg, f.roll_deg, f.right_deg, f.left_deg, f.up_deg, f.down_deg
        );
        // The archive's frame: x right, y up, z back towards the viewer (what Unreal nDisplay's
        // MPCDI loader assumes for a3 points; right-handed, metres). In MPCDI's airplane terms
        // the yaw axis points down (−y), the pitch axis right (+x), the roll axis forward (−z);
        // the position is the eye in that frame, origin below the eye on the floor.
        let e = to_archive([cal.eye.x, cal.eye.y, cal.eye.z]);
        let _ = writeln!(
            x,
            "        <coordinateFrame><posx>{:?}</posx><posy>{:?}</posy><posz>{:?}</posz>\
             <yawx>0</yawx><yawy>-1</yawy><yawz>0</yawz>\
             <pitchx>1</pitchx><pitchy>0</pitchy><pitchz>0</pitchz>\
             <rollx>0</rollx><rolly>0</rolly><rollz>-1</rollz></coordinateFrame>",
            e[0], e[1], e[2]
        );
        let _ = writeln!(x, "      </region>");
    }
    let _ = writeln!(x, "    </buffer>");
    let _ = writeln!(x, "  </display>");
    let _ = writeln!(x, "  <files>");
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for r in &cal.regions {
        let (warp_name, alpha_name, beta_name) = file_names(&r.id);
        let n = r.width as usize * r.height as usize;
        let data: Vec<f32> = match profile {
            Profile::Simulation3d => {
                if r.warp.len() != n {
                    return Err(MpcdiError::Format(format!(
                        "region {}: no 2-D warp to write",
                        r.id
                    )));
                }
                // v from the bottom edge of the view (0) to the top (1): PyMPCDI and ossia
                // score read 2-D warp data that way (score unless `originOf2DData` says
                // topLeft, an element the reference library does not know).
                r.warp
                    .iter()
                    .flat_map(|&[u, v]| [u, 1.0 - v, if u.is_nan() { f32::NAN } else { 0.0 }])
                    .collect()
            }
            Profile::Advanced3d => {
                if r.points.len() != n {
                    return Err(MpcdiError::Format(format!(
                        "region {}: no 3-D points to write",
                        r.id
                    )));
                }
                r.points.iter().flat_map(|&p| to_archive_f32(p)).collect()
            }
        };
        let pfm = Pfm {
            width: r.width,
            height: r.height,
            channels: 3,
            data,
        };
        files.push((warp_name.clone(), pfm.to_bytes()));
        files.push((
            alpha_name.clone(),
            gray_png::encode(r.width, r.height, cal.bit_depth, &r.alpha)?,
        ));
        let _ = writeln!(x, r#"    <fileset region="{}">"#, escape(&r.id));
        let _ = write!(
            x,
            "      <geometryWarpFile><path>{}</path><interpolation>linear</interpolation>",
            escape(&warp_name)
        );
        // The reference library's reader requires geometricUnit, interpolation and
        // originOf3DData in every geometryWarpFile, whatever the profile.
        let _ = write!(
            x,
            "<geometricUnit>m</geometricUnit><originOf3DData>idealEyePoint</originOf3DData>"
        );
        let _ = writeln!(x, "</geometryWarpFile>");
        let _ = writeln!(
            x,
            "      <alphaMap><path>{}</path><componentDepth>1</componentDepth><bitDepth>{}</bitDepth>\
             <gammaEmbedded>{:?}</gammaEmbedded></alphaMap>",
            escape(&alpha_name),
            cal.bit_depth,
            cal.gamma
        );
        if let Some(beta) = &r.beta {
            files.push((
                beta_name.clone(),
                gray_png::encode(r.width, r.height, cal.bit_depth, beta)?,
            ));
            let _ = writeln!(
                x,
                "      <betaMap><path>{}</path><componentDepth>1</componentDepth><bitDepth>{}</bitDepth>\
                 <gammaEmbedded>1.0</gammaEmbedded></betaMap>",
                escape(&beta_name),
                cal.bit_depth
            );
        }
        let _ = writeln!(x, "    </fileset>");
    }
    let _ = writeln!(x, "  </files>");
    let _ = writeln!(x, "</MPCDI>");

    let zip_err = |e: zip::result::ZipError| MpcdiError::Zip(e.to_string());
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    z.start_file("mpcdi.xml", opts).map_err(zip_err)?;
    z.write_all(x.as_bytes())?;
    for (name, bytes) in files {
        z.start_file(name, opts).map_err(zip_err)?;
        z.write_all(&bytes)?;
    }
    Ok(z.finish().map_err(zip_err)?.into_inner())
}
