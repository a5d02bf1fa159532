//! MPCDI export, import, compare: points bit-exact, warp u bit-exact and v within one f32
//! epsilon (the archive stores 1 − v, and 1 − (1 − v) rounds), alpha and beta exact, frustums
//! and the eye exact.

mod common;

use rigsim_render::mpcdi::{self, Profile};
use rigsim_render::Calibration;

fn bits3(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
    v.iter().map(|a| a.map(f32::to_bits)).collect()
}

#[test]
fn both_profiles_round_trip() {
    let mut room = common::room();
    room.blend.black_level_lift = true;
    let cal = Calibration::compute(&room).unwrap();
    assert!(cal.regions.iter().all(|r| r.beta.is_some()));
    for profile in [Profile::Simulation3d, Profile::Advanced3d] {
        let bytes = mpcdi::write(&cal, profile, "2026-01-01 00:00:00").unwrap();
        // Same calibration, same bytes (nothing depends on the clock).
        assert_eq!(
            bytes,
            mpcdi::write(&cal, profile, "2026-01-01 00:00:00").unwrap()
        );
        let back = mpcdi::read(&bytes).unwrap();
        assert_eq!(back.profile, profile);
        assert_eq!(back.date, "2026-01-01 00:00:00");
        let got = &back.calibration;
        assert_eq!(got.eye, cal.eye);
        assert_eq!(got.gamma, cal.gamma);
        assert_eq!(got.bit_depth, cal.bit_depth);
        assert_eq!(got.regions.len(), cal.regions.len());
        for (g, c) in got.regions.iter().zip(&cal.regions) {
            assert_eq!((&g.id, g.width, g.height), (&c.id, c.width, c.height));
            assert_eq!(g.frustum, c.frustum);
            assert_eq!(g.alpha, c.alpha);
            assert_eq!(g.beta, c.beta);
            match profile {
                Profile::Simulation3d => {
                    for (a, b) in g.warp.iter().zip(&c.warp) {
                        assert_eq!(a[0].to_bits(), b[0].to_bits());
                        assert!(
                            (a[1].is_nan() && b[1].is_nan()) || (a[1] - b[1]).abs() <= f32::EPSILON,
                            "{a:?} {b:?}"
                        );
                    }
                    assert_eq!(g.warp.len(), c.warp.len());
                    assert!(g.points.is_empty());
                }
                Profile::Advanced3d => {
                    assert_eq!(bits3(&g.points), bits3(&c.points));
                    assert!(g.warp.is_empty());
                }
            }
        }
    }
}

#[test]
fn the_archive_holds_what_a_warper_looks_for() {
    let cal = Calibration::compute(&common::room()).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Advanced3d, "2026-01-01 00:00:00").unwrap();
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).unwrap();
    let mut names: Vec<String> = z.file_names().map(String::from).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "centre_alpha.png",
            "centre_warp.pfm",
            "left_alpha.png",
            "left_warp.pfm",
            "mpcdi.xml",
            "right_alpha.png",
            "right_warp.pfm"
        ]
    );
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut z.by_name("mpcdi.xml").unwrap(), &mut xml).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("profile"), Some("a3"));
    let regions: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("region"))
        .collect();
    assert_eq!(regions.len(), 3);
    for r in &regions {
        assert_eq!(r.attribute("Xresolution"), Some("1280"));
        assert!(r.children().any(|c| c.has_tag_name("frustum")));
    }
    for tag in ["geometricUnit", "originOf3DData", "gammaEmbedded"] {
        assert!(root.descendants().any(|n| n.has_tag_name(tag)), "{tag}");
    }
    // The warp PFM is a little-endian 3-channel float map of 1280×800.
    let mut pfm = Vec::new();
    std::io::Read::read_to_end(&mut z.by_name("centre_warp.pfm").unwrap(), &mut pfm).unwrap();
    assert!(pfm.starts_with(b"PF\n1280 800\n-1.0\n"));
    assert_eq!(
        pfm.len(),
        b"PF\n1280 800\n-1.0\n".len() + 1280 * 800 * 3 * 4
    );
}

#[test]
fn broken_archives_are_refused() {
    assert!(mpcdi::read(b"not a zip").is_err());
    let cal = Calibration::compute(&common::room()).unwrap();
    let bytes = mpcdi::write(&cal, Profile::Simulation3d, "d").unwrap();
    // Drop the centre's alpha map: the reader names it.
    let mut src = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).unwrap();
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..src.len() {
        let f = src.by_index(i).unwrap();
        if f.name() != "centre_alpha.png" {
            out.raw_copy_file(f).unwrap();
        }
    }
    let broken = out.finish().unwrap().into_inner();
    let e = mpcdi::read(&broken).unwrap_err().to_string();
    assert!(e.contains("centre_alpha.png"), "{e}");
}
