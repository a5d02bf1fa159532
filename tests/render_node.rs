//! The render node as a process (issue 20 §2): `rigsim node render --headless` on a rig whose
//! vehicle state this test publishes writes each projector's output, the views and the eye's
//! view as PNG files, and its summary; bad arguments are refused with what was expected. The
//! renderer's own correctness (GPU against the CPU reference, a marker at a known direction)
//! is `nodes/render/tests/gpu_*.rs`; here: the node's wiring, on Mesa's lavapipe in CI.

mod common;
use common::*;
use rigsim_schemas::VehicleState;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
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

/// γ-2.2 code of a linear value, as the renderer encodes (the screen file's gamma).
fn code(linear: f32) -> u8 {
    (f64::from(linear).powf(1.0 / 2.2) * 255.0).round() as u8
}

#[test]
fn headless_frames_of_the_published_state_are_written_with_the_summary() {
    let rig = unique_rig("render");
    let hub = hub(&rig);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    // the car at rest on the start line, facing along the straight (the track's +x)
    let stop = Arc::new(AtomicBool::new(false));
    let publisher = {
        let p = hub.publisher::<VehicleState>().unwrap();
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut n = 0;
            while !stop.load(Ordering::Relaxed) {
                let mut s = VehicleState {
                    position_m: [0.0, 0.0, 0.3],
                    ..Default::default()
                };
                s.header.tick = n;
                p.put(&mut s).unwrap();
                n += 1;
                std::thread::sleep(Duration::from_millis(10));
            }
        })
    };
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
    stop.store(true, Ordering::Relaxed);
    publisher.join().unwrap();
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
    let sky = rigsim_render::scene::SKY_LINEAR.map(code);
    assert_eq!(sky, [148, 188, 234], "hand-computed codes");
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
    // without --headless: windows are not built, and it says so
    let out = rigsim()
        .args([
            "node",
            "render",
            "--rig",
            &unique_rig("render-bad"),
            "--connect",
            "none",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("only --headless"));
}
