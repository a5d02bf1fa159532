//! The screen file: the room's file loads; bad files give errors naming file, key, unit and
//! what was expected.

mod common;

use rigsim_render::screen_file::parse;

fn room_text() -> String {
    std::fs::read_to_string(common::room_file()).unwrap()
}

fn error_for(text: &str) -> String {
    let e = parse(std::path::Path::new("rig/bad-screen.toml"), text).unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with("rig/bad-screen.toml"), "{s}");
    s
}

#[test]
fn the_room_file_loads_with_the_thesis_values() {
    let room = common::room();
    // Thesis §2.2.4–2.2.5: radius 1.60 m, 0.80 m high from 0.28 m, 117°, three projectors at
    // 1.24 m, upside down, 1280×800.
    assert_eq!(room.screen.radius, 1.60);
    assert_eq!(room.screen.z_bottom, 0.28);
    assert!((room.screen.z_top - 1.08).abs() < 1e-12);
    assert!((room.field_of_view.to_degrees() - 117.0).abs() < 1e-12);
    assert_eq!(room.projectors.len(), 3);
    for p in &room.projectors {
        assert_eq!(p.position.z, 1.24);
        assert_eq!(p.mount, rigsim_render::Mount::Inverted);
        assert_eq!((p.width, p.height), (1280, 800));
    }
}

#[test]
fn negative_radius_is_refused_with_key_unit_and_expectation() {
    let e = error_for(&room_text().replace("radius_m = 1.60", "radius_m = -1.60"));
    assert!(
        e.contains("key `screen.radius_m`")
            && e.contains("-1.6 m")
            && e.contains("expected a cylinder radius > 0 m"),
        "{e}"
    );
    // It points at the line.
    let line = room_text()
        .lines()
        .position(|l| l.starts_with("radius_m"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!(":{line}:")), "{e}");
}

#[test]
fn nan_is_refused() {
    let e = error_for(&room_text().replace("throw_ratio = 0.5\nlens_offset_v_image_heights = 0.645\nlens_offset_h_image_widths = 0.0\nmount = \"inverted\"\nceiling_mode = true\n\n[[projector]]\nname = \"centre\"", "throw_ratio = nan\nlens_offset_v_image_heights = 0.645\nlens_offset_h_image_widths = 0.0\nmount = \"inverted\"\nceiling_mode = true\n\n[[projector]]\nname = \"centre\""));
    assert!(
        e.contains("key `projector[0].throw_ratio`")
            && e.contains("NaN")
            && e.contains("expected a throw ratio"),
        "{e}"
    );
    let e = error_for(&room_text().replace(
        "position_m = [0.0, 0.0, 0.70]",
        "position_m = [0.0, nan, 0.70]",
    ));
    assert!(
        e.contains("key `eye.position_m`") && e.contains("expected finite numbers"),
        "{e}"
    );
}

#[test]
fn missing_and_unknown_fields_are_named() {
    let e = error_for(&room_text().replace("height_m = 0.80\n", ""));
    assert!(e.contains("missing field `height_m`"), "{e}");
    let e =
        error_for(&room_text().replace("height_m = 0.80\n", "height_m = 0.80\nheight_cm = 80\n"));
    assert!(e.contains("height_cm"), "{e}");
}

#[test]
fn a_gap_in_coverage_is_refused_with_its_place() {
    // Turn the left projector 10° further left: its image then starts at 30°, leaving
    // 25°..30° unlit.
    let e = error_for(&room_text().replace("yaw_deg = 45.0", "yaw_deg = 55.0"));
    assert!(
        e.contains("key `projector`") && e.contains("gap in the field of view"),
        "{e}"
    );
    let az: f64 = e
        .split("azimuth ")
        .nth(1)
        .unwrap()
        .split('°')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((25.0..=30.0).contains(&az), "{e}");
    // Lowering the projectors by 0.2 m lowers the images' top edges by 0.2 m, from 1.09 m
    // (middle column) and 1.117 m (side columns) to 0.89..0.917 m: the screen above is unlit.
    let e = error_for(&room_text().replace(", 1.24]", ", 1.04]"));
    assert!(e.contains("gap in the field of view"), "{e}");
    let z: f64 = e
        .split("° from the eye (positive left), ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(z > 0.88 && z <= 0.92, "{e}");
}

#[test]
fn a_field_wider_than_the_screen_is_refused() {
    let e =
        error_for(&room_text().replace("field_of_view_deg = 117.0", "field_of_view_deg = 130.0"));
    assert!(
        e.contains("key `screen.arc_deg`") && e.contains("beyond the screen's arc"),
        "{e}"
    );
}
