//! The render node as a process (issue 20 §2): `rigsim node render --headless` on a rig whose
//! vehicle state this test publishes writes each projector's output, the views and the eye's
//! view as PNG files, and its summary; bad arguments are refused with what was expected. The
//! renderer's own correctness (GPU against the CPU reference, a marker at a known direction)
//! is `nodes/render/tests/gpu_*.rs`; here: the node's wiring, on Mesa's lavapipe in CI.

mod common;
use common::*;
use std::path::Path;
use std::time::Duration;

/// Width, height and RGBA pixels of a PNG the node wrote.
fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn headless_frames_of_the_published_state_are_written_with_the_summary() {
    let rig = unique_rig("render");
    let hub = hub(&rig);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    let publisher = StatePublisher::start(&hub, car_on_the_start_line());
    let mut cmd = rigsim();
    cmd.args([
        "node",
        "render",
        "--headless",
        "--frames",
        "2",
        "--rate",
        "20",
        "--out",
    ])
    .arg(&out)
    .args(child_bus_args(&hub));
    let mut node = Proc::spawn(cmd);
    let status = node
        .wait_exit(Duration::from_secs(120))
        .expect("the render node stops after its frames");
    drop(publisher);
    assert!(status.success(), "render node: {status}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("render-summary.json")).unwrap())
            .unwrap();
    assert!(
        summary["frames_rendered"].as_u64().unwrap() >= 2,
        "{summary}"
    );
    assert!(!summary["adapter"].as_str().unwrap().is_empty());
    assert_eq!(
        summary["files"].as_array().unwrap().len(),
        2 * 5,
        "{summary}"
    );
    for k in 0..2 {
        // each projector's output at its resolution (the screen file: 1280 × 800), the three
        // views side by side, the eye's view
        for p in ["left", "centre", "right"] {
            let (w, h, _) = read_png(&out.join(format!("frame-{k}-{p}.png")));
            assert_eq!((w, h), (1280, 800), "frame {k} {p}");
        }
        assert_eq!(
            read_png(&out.join(format!("frame-{k}-views.png"))).0,
            3 * 1280
        );
        assert_eq!(read_png(&out.join(format!("frame-{k}-eye.png"))).0, 1600);
    }
    // What the centre projector shows: sky straight ahead near the top, where only it lights
    // the screen (alpha 1), in the sky's colour γ-encoded (hand: 0.30^(1/2.2)·255 = 147.5 →
    // 148, 0.51 → 188, 0.83 → 234); and the car's nose, blue, low in the middle.
    let (w, _, px) = read_png(&out.join("frame-1-centre.png"));
    let at = |x: u32, y: u32| {
        let i = ((y * w + x) * 4) as usize;
        [px[i], px[i + 1], px[i + 2]]
    };
    let sky = sky_codes();
    let got = at(640, 60);
    for c in 0..3 {
        assert!(got[c].abs_diff(sky[c]) <= 1, "sky at (640, 60): {got:?}");
    }
    let nose = rigsim_render::scene::car::BODY_LINEAR;
    let blue = px
        .chunks_exact(4)
        .filter(|p| {
            p[2] > 100
                && u16::from(p[2]) > 2 * u16::from(p[0])
                && u16::from(p[2]) > u16::from(p[1]) + 30
        })
        .count();
    assert!(
        blue > 10_000,
        "nose-coloured (linear {nose:?}) pixels in the centre output: {blue}"
    );
}

#[test]
fn bad_arguments_are_refused_with_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    for (args, expected) in [
        (
            vec!["--rate", "0"],
            "--rate 0: expected a display rate in Hz",
        ),
        (vec!["--view-size", "1280"], "expected W,H in pixels"),
        (vec!["--screen", "rig/nothing.toml"], "rig/nothing.toml"),
        (vec!["--vehicle", "vehicles/nothing"], "vehicles/nothing"),
    ] {
        let out = rigsim()
            .args(["node", "render", "--headless", "--out"])
            .arg(dir.path())
            .args(&args)
            .args(["--rig", &unique_rig("render-bad"), "--connect", "none"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    // window options that contradict each other, or a bad --outputs
    for (args, expected) in [
        (
            vec!["--headless", "--preview"],
            "--preview, --no-projectors and --outputs are for windows: drop --headless",
        ),
        (vec!["--no-projectors"], "add --preview"),
        (
            vec!["--outputs", "left:DP-1"],
            "expected PROJECTOR=MONITOR pairs separated by commas",
        ),
        // without a window system (no DISPLAY) windows cannot open, and it says what to do
        (vec![], "no window system for the render node's windows"),
    ] {
        let out = rigsim()
            .args(["node", "render", "--out"])
            .arg(dir.path())
            .args(&args)
            .args(["--rig", &unique_rig("render-bad"), "--connect", "none"])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}
