//! The archive's content against what MPCDI readers expect. Expected values come from the
//! readers named in each test (public sources, cited), never from this crate's own output.

mod common;

use std::io::Read as _;

use rigsim_render::mpcdi::{self, pfm::Pfm, Profile};
use rigsim_render::Calibration;

fn member(bytes: &[u8], name: &str) -> Vec<u8> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut out = Vec::new();
    z.by_name(name).unwrap().read_to_end(&mut out).unwrap();
    out
}

fn xml(bytes: &[u8]) -> String {
    String::from_utf8(member(bytes, "mpcdi.xml")).unwrap()
}

/// Rewrites one member of an archive.
fn with_member(bytes: &[u8], name: &str, f: impl Fn(Vec<u8>) -> Vec<u8>) -> Vec<u8> {
    let mut src = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..src.len() {
        let mut m = src.by_index(i).unwrap();
        let n = m.name().to_string();
        let mut b = Vec::new();
        m.read_to_end(&mut b).unwrap();
        let b = if n == name { f(b) } else { b };
        out.start_file(n, zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut out, &b).unwrap();
    }
    out.finish().unwrap().into_inner()
}

fn edit_xml(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    with_member(bytes, "mpcdi.xml", |b| {
        let s = String::from_utf8(b).unwrap();
        assert!(s.contains(from), "{from}");
        s.replacen(from, to, 1).into_bytes()
    })
}

#[test]
fn level_is_3_for_a_per_pixel_warp_and_4_with_beta_maps() {
    // VESA reference library (github.com/scaredyfish/MPCDI, src/Creators/mpcdiCreateProfile.cpp,
    // UpdateLevel): a warp finer than a tenth of the region's resolution is "per pixel" →
    // level 3; per pixel and a beta map → level 4. src/Container/mpcdiProfile.cpp,
    // ValidateProfile: "A betaMap tag must exist if profiles level is set to 2 or 4".
    let mut room = common::room();
    let cal = Calibration::compute(&room).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    let x = xml(&bytes);
    let doc = roxmltree::Document::parse(&x).unwrap();
    assert_eq!(doc.root_element().attribute("level"), Some("3"));
    room.blend.black_level_lift = true;
    let cal = Calibration::compute(&room).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    let x = xml(&bytes);
    let doc = roxmltree::Document::parse(&x).unwrap();
    assert_eq!(doc.root_element().attribute("level"), Some("4"));
    // The reader refuses level 4 without beta maps, naming what is missing.
    let cal = Calibration::compute(&common::room()).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    let broken = edit_xml(&bytes, r#"level="3""#, r#"level="4""#);
    let e = mpcdi::read(&broken).unwrap_err().to_string();
    assert!(e.contains("betaMap") && e.contains("level 4"), "{e}");
    let broken = edit_xml(&bytes, r#"level="3""#, r#"level="7""#);
    let e = mpcdi::read(&broken).unwrap_err().to_string();
    assert!(
        e.contains("level") && e.contains("expected 1, 2, 3 or 4"),
        "{e}"
    );
}

#[test]
fn every_geometry_warp_file_has_what_the_reference_reader_requires() {
    // Reference library reader (github.com/scaredyfish/MPCDI, src/IO/mpcdiReaderIntern.cpp,
    // ReadGeometryWarpFile1_0) fails unless path, geometricUnit, interpolation and the 3-D
    // origin are all present — for every profile. The origin element is spelt originOf3DData
    // in the spec text quoted by the same library (mpcdiProfile.cpp) and in Christie's MPCDI
    // 2.0 files (github.com/ChristieDigital/mpcdi, project/theoretical.mpcdi.xml).
    let cal = Calibration::compute(&common::room()).unwrap();
    for profile in [Profile::Simulation3d, Profile::Advanced3d] {
        let bytes = mpcdi::write(&cal, profile, "d").unwrap();
        let x = xml(&bytes);
        let doc = roxmltree::Document::parse(&x).unwrap();
        let gws: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("geometryWarpFile"))
            .collect();
        assert_eq!(gws.len(), 3);
        for gw in gws {
            for tag in ["path", "geometricUnit", "interpolation", "originOf3DData"] {
                assert!(gw.children().any(|c| c.has_tag_name(tag)), "{tag}");
            }
            assert!(!gw.children().any(|c| c.has_tag_name("originOf2DData")));
        }
        // The reference reader requires these in alphaMap (ReadAlphaMap1_0) and betaMap.
        for am in doc.descendants().filter(|n| n.has_tag_name("alphaMap")) {
            for tag in ["path", "componentDepth", "bitDepth", "gammaEmbedded"] {
                assert!(am.children().any(|c| c.has_tag_name(tag)), "{tag}");
            }
        }
    }
}

#[test]
fn the_2d_warp_has_v_from_the_bottom_and_pfm_rows_bottom_first() {
    // PyMPCDI (github.com/drwrose/PyMPCDI, MpacsWarp2DShader.py: "flip the V axis", the media
    // is sampled at 1 − v) and ossia score (its MPCDI import: v is flipped unless
    // originOf2DData is topLeft) read 2-D warp data with v = 0 at the bottom of the image.
    // The reference library's PfmIO::Read (src/IO/mpcdiPfmIO.cpp) puts the file's first row
    // at y = height − 1: PFM rows run bottom to top.
    let cal = Calibration::compute(&common::room()).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    let pfm = Pfm::from_bytes(&member(&bytes, "centre_warp.pfm")).unwrap();
    let raw = &member(&bytes, "centre_warp.pfm");
    let header = b"PF\n1280 800\n-1.0\n".len();
    let stored = |i: usize| {
        let o = header + i * 4;
        f32::from_le_bytes([raw[o], raw[o + 1], raw[o + 2], raw[o + 3]])
    };
    let w = pfm.width as usize;
    let h = pfm.height as usize;
    // Mean stored v of the lit pixels of one stored row.
    let mean_v = |stored_row: usize| {
        let vs: Vec<f32> = (0..w)
            .map(|x| stored((stored_row * w + x) * 3 + 1))
            .filter(|v| v.is_finite())
            .collect();
        assert!(!vs.is_empty(), "row {stored_row} unlit");
        vs.iter().sum::<f32>() / vs.len() as f32
    };
    // The centre projector's framebuffer top rows light the screen's top (it lights rows
    // 8–627 from the top, README); compare the stored rows of framebuffer rows 20 and 600.
    let bottom_ish = mean_v(h - 1 - 600);
    let top_ish = mean_v(h - 1 - 20);
    assert!(top_ish > bottom_ish, "{top_ish} {bottom_ish}");
    assert!(top_ish > 0.5 && bottom_ish < 0.5, "{top_ish} {bottom_ish}");
    // Unused pixels are NaN in u and v (Unreal nDisplay's IsMPCDINodeValid and score drop
    // NaN nodes).
    let r = &cal.regions[1];
    let k = r.warp.iter().position(|uv| uv[0].is_nan()).unwrap();
    let (x, y) = (k % w, k / w);
    let si = ((h - 1 - y) * w + x) * 3;
    assert!(stored(si).is_nan() && stored(si + 1).is_nan());
}

#[test]
fn a3_points_are_x_right_y_up_z_back_from_the_eye() {
    // Unreal nDisplay (DisplayClusterWarpBlendLoader_WarpMap.cpp, GetMPCDI2UEConventionMatrix)
    // maps a3 points by file x → right, file y → up, file z → towards the viewer (Unreal
    // forward is −z), scaled by geometricUnit; origin the ideal eye point here.
    let cal = Calibration::compute(&common::room()).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Advanced3d, "d").unwrap();
    let get = |name: &str| Pfm::from_bytes(&member(&bytes, name)).unwrap();
    let lit = |p: &Pfm| -> Vec<[f32; 3]> {
        p.data
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .filter(|c| c[0].is_finite())
            .collect()
    };
    let centre = lit(&get("centre_warp.pfm"));
    assert!(
        centre.iter().all(|p| p[2] < -1.0),
        "the screen is in front: z < 0"
    );
    let mean_x = |v: &[[f32; 3]]| v.iter().map(|p| p[0]).sum::<f32>() / v.len() as f32;
    assert!(mean_x(&lit(&get("left_warp.pfm"))) < -0.5);
    assert!(mean_x(&lit(&get("right_warp.pfm"))) > 0.5);
    // The screen runs 0.28 m to 1.08 m above the floor; the eye is between: y spans both signs.
    assert!(centre.iter().any(|p| p[1] > 0.1) && centre.iter().any(|p| p[1] < -0.1));
    // The coordinate frame says so in MPCDI's airplane terms (yaw axis down, pitch axis right,
    // roll axis forward; github.com/ChristieDigital/mpcdi, MPCDI_explained.md, which gives
    // this very frame as the "Y is up, −Z is forward" example).
    let x = xml(&bytes);
    let doc = roxmltree::Document::parse(&x).unwrap();
    let cf = doc
        .descendants()
        .find(|n| n.has_tag_name("coordinateFrame"))
        .unwrap();
    let val = |t: &str| -> f64 {
        cf.children()
            .find(|c| c.has_tag_name(t))
            .unwrap()
            .text()
            .unwrap()
            .parse()
            .unwrap()
    };
    let axes: Vec<f64> = [
        "yawx", "yawy", "yawz", "pitchx", "pitchy", "pitchz", "rollx", "rolly", "rollz",
    ]
    .iter()
    .map(|t| val(t))
    .collect();
    assert_eq!(axes, [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
    assert_eq!(val("posy"), cal.eye.z, "eye height is +y");
    // The reader refuses units and origins it cannot handle, naming them.
    let mm = edit_xml(
        &bytes,
        "<geometricUnit>m</geometricUnit>",
        "<geometricUnit>mm</geometricUnit>",
    );
    let e = mpcdi::read(&mm).unwrap_err().to_string();
    assert!(e.contains("geometricUnit") && e.contains("\"mm\""), "{e}");
    let com = edit_xml(&bytes, ">idealEyePoint<", ">centerOfMass<");
    let e = mpcdi::read(&com).unwrap_err().to_string();
    assert!(
        e.contains("originOf3DData") && e.contains("centerOfMass"),
        "{e}"
    );
}

#[test]
fn beta_maps_are_linear_and_say_so() {
    // Unreal nDisplay loads beta maps at gamma 1 (MPCDIRegion.cpp: BetaMap.LoadBlendMap(betaMap,
    // 1)); the reference writer gives betaMap no gammaEmbedded (mpcdiWriterIntern.cpp,
    // WriteBetaMap1_0); PyMPCDI linearises with betaMap's gammaEmbedded (MpacsWarp2D.py).
    // So: linear codes, gammaEmbedded 1.
    let mut room = common::room();
    room.blend.black_level_lift = true;
    let cal = Calibration::compute(&room).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    let x = xml(&bytes);
    let doc = roxmltree::Document::parse(&x).unwrap();
    for bm in doc.descendants().filter(|n| n.has_tag_name("betaMap")) {
        let g = bm
            .children()
            .find(|c| c.has_tag_name("gammaEmbedded"))
            .unwrap();
        assert_eq!(g.text().unwrap().parse::<f64>().unwrap(), 1.0);
    }
    // The lift is the black missing where fewer projectors overlap: at most a few per cent of
    // full scale. Gamma-2.2 codes for that would sit near a fifth of full scale; linear ones
    // stay small.
    let max = (1u32 << cal.bit_depth) - 1;
    let top = cal
        .regions
        .iter()
        .flat_map(|r| r.beta.as_ref().unwrap())
        .max();
    assert!(u32::from(*top.unwrap()) < max / 10, "{top:?}");
    let broken = edit_xml(
        &bytes,
        "<gammaEmbedded>1.0</gammaEmbedded></betaMap>",
        "<gammaEmbedded>2.2</gammaEmbedded></betaMap>",
    );
    let e = mpcdi::read(&broken).unwrap_err().to_string();
    assert!(e.contains("betaMap") && e.contains("2.2"), "{e}");
}
