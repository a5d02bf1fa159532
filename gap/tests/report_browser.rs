//! The report in a real headless browser (issue 18 §5): Debian's Chromium loads report.html
//! from a file without console errors, its plots are SVG elements in the DOM, and its
//! screenshot holds the plots' line colours (the lines were drawn, not only the frames).
//!
//! Needs /usr/bin/chromium (or `$CHROMIUM`): `.ci/run` installs it; without it this test fails
//! and says so. `REPORT_SCREENSHOT=path.png` keeps the screenshot for a person to look at.

use rigsim_gap::compare::{compare, CompareOptions};
use rigsim_gap::replay::{replay, Mode, ReplayOptions};
use rigsim_gap::report::plots::{kind_colour, MEASURED, SIMULATED};
use rigsim_gap::report::{render, ReportInput};
use rigsim_gap::segment::{segment, Kind, SegmentOptions};
use rigsim_gap::track_map::reconstruct;
use rigsim_physics::manoeuvre::{run, Manoeuvre, RunSpec};
use rigsim_physics::{Model, Setup};
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

fn chromium() -> PathBuf {
    let p = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    assert!(
        p.exists(),
        "{} not found: this test needs Debian's Chromium (apt-get install -y chromium; .ci/run \
         installs it), or CHROMIUM=/path/to/chromium",
        p.display()
    );
    p
}

/// A report of a short `rigsim sim`-style session (a weave at 120 km/h, logged at 100 Hz) with
/// a 1.2 gain on the measured steer torque, so both sides' lines and fits differ. Returns the
/// page and the number of channels compared (one trace plot each).
fn report_html() -> (String, usize) {
    let dir = common::vehicle_dir();
    let mut m = Model::new(Setup::load(&dir).unwrap()).unwrap();
    let sim = run(
        &mut m,
        &RunSpec {
            manoeuvre: Manoeuvre::Weave {
                amplitude_deg: 20.0,
                freq_hz: 0.4,
            },
            speed_kmh: 120.0,
            duration_s: 14.0,
            log_hz: 100.0,
        },
    );
    let measured = common::with(&sim, "steer_torque", |c| {
        c.iter().map(|v| 1.2 * v).collect()
    });
    let segs = segment(&measured, &SegmentOptions::default()).unwrap();
    let r = replay(
        &mut common::model(),
        &measured,
        Some(&segs),
        &ReplayOptions {
            mode: Mode::PerSegment,
            ..ReplayOptions::default()
        },
    )
    .unwrap();
    let cmp = compare(&measured, &r.channels, &segs, &CompareOptions::default());
    let map = reconstruct(&measured);
    let html = render(&ReportInput {
        name: "weave.csv",
        measured: &measured,
        simulated: &r.channels,
        segments: &segs,
        comparison: &cmp,
        map: map.as_ref(),
        speed_rms_kmh: r.speed_rms_kmh,
    })
    .unwrap();
    (html, cmp.scales.len())
}

fn chromium_cmd(browser: &Path, page: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--no-first-run",
        "--enable-logging=stderr",
        "--v=0",
    ]);
    c.env("HOME", page.parent().unwrap());
    c
}

/// Longest a Chromium run may take [s]: a hung browser fails the test instead of holding CI.
const BROWSER_TIMEOUT_S: u64 = 120;

/// Run `cmd` with stdout and stderr into files in `dir` (a dumped DOM is larger than a pipe's
/// buffer), killing it after [`BROWSER_TIMEOUT_S`].
fn run_bounded(cmd: &mut Command, dir: &Path) -> std::process::Output {
    let (out_path, err_path) = (dir.join("chromium.out"), dir.join("chromium.err"));
    let mut child = cmd
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("chromium starts");
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed().as_secs() > BROWSER_TIMEOUT_S {
            child.kill().ok();
            child.wait().ok();
            panic!(
                "chromium did not finish in {BROWSER_TIMEOUT_S} s: {}",
                std::fs::read_to_string(&err_path).unwrap_or_default()
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    std::process::Output {
        status,
        stdout: std::fs::read(&out_path).unwrap(),
        stderr: std::fs::read(&err_path).unwrap(),
    }
}

/// Pixels of `png` within ±12 per channel of `c`.
fn count_colour(rgba: &[u8], channels: usize, c: (u8, u8, u8)) -> usize {
    rgba.chunks(channels)
        .filter(|p| {
            (p[0] as i32 - c.0 as i32).abs() <= 12
                && (p[1] as i32 - c.1 as i32).abs() <= 12
                && (p[2] as i32 - c.2 as i32).abs() <= 12
        })
        .count()
}

#[test]
fn the_report_loads_in_chromium_and_its_plots_are_drawn() {
    let browser = chromium();
    let (html, traces) = report_html();
    assert!(traces >= 5, "{traces} channels compared");
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("report.html");
    std::fs::write(&page, &html).unwrap();
    // self-contained: nothing is fetched (no http(s) resources, no scripts)
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(!html.contains("<script"));
    let url = format!("file://{}", page.display());

    // (1) the DOM as the browser built it: every plot is an SVG with drawn paths and text
    let out = run_bounded(
        chromium_cmd(&browser, &page).args(["--dump-dom", &url]),
        dir.path(),
    );
    let dom = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "chromium --dump-dom failed: {stderr}");
    let console: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    // the map, 2 scatters for the weave class, and a trace per compared channel
    let svgs = dom.matches("<svg").count();
    let expected = 1 + 2 + traces;
    assert!(
        svgs >= expected,
        "{svgs} SVG elements in the DOM, expected ≥ {expected}"
    );
    assert!(dom.matches("<polyline").count() + dom.matches("<path").count() >= svgs);
    assert!(dom.contains("steer_torque [Nm]") && dom.contains("Track map"));

    // (2) the screenshot: the plots' lines are there in their colours
    let shot = dir.path().join("report.png");
    let out = run_bounded(
        chromium_cmd(&browser, &page)
            .arg(format!("--screenshot={}", shot.display()))
            .args(["--hide-scrollbars", "--window-size=1400,9000", &url]),
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && shot.exists(),
        "no screenshot: {stderr}"
    );
    let console: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    if let Some(keep) = std::env::var_os("REPORT_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgba = &buf[..info.buffer_size()];
    let (b, r, g) = (MEASURED, SIMULATED, kind_colour(Kind::Weave));
    let (blue, red, green) = (
        count_colour(rgba, channels, (b.0, b.1, b.2)),
        count_colour(rgba, channels, (r.0, r.1, r.2)),
        count_colour(rgba, channels, (g.0, g.1, g.2)),
    );
    // A 1200 px wide trace drawn across the plot is > 1000 pixels of its colour by itself;
    // five traces and the scatters' fitted lines give several thousand of each side's colour.
    assert!(
        blue > 5000 && red > 5000,
        "measured {blue}, simulated {red} pixels"
    );
    // the weave's part of the track map: 3 px wide over a path of several hundred pixels
    assert!(green > 500, "track map weave segment: {green} pixels");
    // and it is a page, not one colour: mostly white, not only white
    let white = count_colour(rgba, channels, (255, 255, 255));
    let total = rgba.len() / channels;
    assert!(
        white < total && white > total / 2,
        "{white} of {total} white"
    );
}
