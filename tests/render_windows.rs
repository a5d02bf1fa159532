//! The render node's windows on a real X server (issue 20 §2): three borderless fullscreen
//! projector windows, each on its monitor, showing the warped view (checked pixel by pixel in a
//! screenshot of the root window); the desk preview showing the unwarped views; and the
//! refusals: too few monitors, an unknown `--outputs` name, a monitor in the wrong mode.
//!
//! Why Xorg's dummy driver and not Xvfb: winit's X11 backend lists one monitor per active
//! RandR CRTC, and Xvfb has one CRTC per screen (with `+xinerama` and several `-screen`s RandR
//! still shows only the first; `xrandr --setmonitor` makes RandR 1.5 monitors, which winit does
//! not read). Xorg with `xserver-xorg-video-dummy` has sixteen outputs (DUMMY0–15), each with
//! its CRTC, which `xrandr` turns on at any mode and position: three 1280×800 monitors side by
//! side, as on the render PC. No window manager runs, so the node's own placement is tested.
//!
//! Without Xorg, the dummy driver, xrandr or xwd the tests say SKIPPED and pass, unless
//! RIGSIM_REQUIRE_XSERVER=1 (CI sets it), when they fail.

mod common;
use common::*;
use std::io::BufRead;
use std::os::fd::FromRawFd;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const XORG: &str = "/usr/bin/Xorg";
const DUMMY_DRIVER: &str = "/usr/lib/xorg/modules/drivers/dummy_drv.so";

/// An Xorg server with the dummy driver on a free display, killed when dropped (a panicking
/// test included).
struct XServer {
    child: Child,
    display: String,
    _dir: tempfile::TempDir,
}

impl XServer {
    /// Starts a server whose monitors DUMMY0, DUMMY1, … have the given modes and positions
    /// `(width, height, x)`, all at y = 0. None (after saying SKIPPED) when the tools are
    /// missing and RIGSIM_REQUIRE_XSERVER is not 1.
    fn start(monitors: &[(u32, u32, i32)]) -> Option<XServer> {
        let missing: Vec<&str> = [XORG, DUMMY_DRIVER, "/usr/bin/xrandr", "/usr/bin/xwd"]
            .into_iter()
            .filter(|p| !Path::new(p).exists())
            .collect();
        if !missing.is_empty() {
            let what = format!(
                "missing {missing:?}: apt-get install xserver-xorg-core xserver-xorg-video-dummy \
                 x11-xserver-utils x11-apps"
            );
            if std::env::var("RIGSIM_REQUIRE_XSERVER").as_deref() == Ok("1") {
                panic!("RIGSIM_REQUIRE_XSERVER=1 but {what}");
            }
            eprintln!(
                "\n!!!!!!!! SKIPPED: the render windows test needs an X server: {what} !!!!!!!!\n"
            );
            return None;
        }
        let dir = tempfile::tempdir().unwrap();
        let width: i64 = monitors
            .iter()
            .map(|m| i64::from(m.0) + i64::from(m.2))
            .max()
            .unwrap_or(1280);
        // Virtual: the X screen's largest size; VideoRam [kB] must hold it at 32 bpp.
        let conf = format!(
            r#"Section "ServerFlags"
    Option "AutoAddDevices" "false"
    Option "AutoEnableDevices" "false"
EndSection
Section "Device"
    Identifier "dummy"
    Driver "dummy"
    VideoRam 131072
EndSection
Section "Monitor"
    Identifier "monitor"
    HorizSync 5.0 - 1000.0
    VertRefresh 5.0 - 200.0
EndSection
Section "Screen"
    Identifier "screen"
    Device "dummy"
    Monitor "monitor"
    DefaultDepth 24
    SubSection "Display"
        Depth 24
        Virtual {} 1200
    EndSubSection
EndSection
"#,
            width.max(1280)
        );
        std::fs::write(dir.path().join("xorg.conf"), conf).unwrap();
        // -displayfd: the server picks a free display and writes its number and a newline to
        // the pipe. Both ends close on exec (the other tests' children must not hold the write
        // end), except the write end in Xorg itself.
        let mut fds = [0; 2];
        assert_eq!(
            unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) },
            0,
            "pipe"
        );
        let write_fd = fds[1];
        let mut cmd = Command::new(XORG);
        // SAFETY: only fcntl, async-signal-safe, between fork and exec
        unsafe {
            cmd.pre_exec(move || {
                if libc::fcntl(write_fd, libc::F_SETFD, 0) == 0 {
                    Ok(())
                } else {
                    Err(std::io::Error::last_os_error())
                }
            });
        }
        let child = cmd
            .args([
                "-displayfd",
                &fds[1].to_string(),
                "-noreset",
                "-nolisten",
                "tcp",
            ])
            .arg("-logfile")
            .arg(dir.path().join("xorg.log"))
            .arg("-config")
            .arg(dir.path().join("xorg.conf"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting Xorg");
        unsafe { libc::close(fds[1]) };
        let mut server = XServer {
            child,
            display: String::new(),
            _dir: dir,
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let read_fd = fds[0];
        std::thread::spawn(move || {
            let f = unsafe { std::fs::File::from_raw_fd(read_fd) };
            let mut s = String::new();
            let _ = std::io::BufReader::new(f).read_line(&mut s);
            let _ = tx.send(s);
        });
        let number = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("Xorg did not say its display within 30 s");
        let number = number.trim();
        assert!(
            !number.is_empty(),
            "Xorg exited without a display; its log: {}",
            std::fs::read_to_string(server._dir.path().join("xorg.log")).unwrap_or_default()
        );
        server.display = format!(":{number}");
        let mut layout = Vec::new();
        for (i, (w, h, x)) in monitors.iter().enumerate() {
            let (output, mode) = (format!("DUMMY{i}"), format!("{w}x{h}"));
            // the mode is in the server's list; give it to the output (the first one already
            // has them all: a second --addmode would be an error there)
            if i > 0 {
                server.xrandr(&["--addmode", &output, &mode]);
            }
            layout.extend(["--output".into(), output, "--mode".into(), mode]);
            layout.extend(["--pos".into(), format!("{x}x0")]);
        }
        let layout: Vec<&str> = layout.iter().map(String::as_str).collect();
        server.xrandr(&layout);
        Some(server)
    }

    fn xrandr(&self, args: &[&str]) {
        let out = Command::new("xrandr")
            .args(["-display", &self.display])
            .args(args)
            .output()
            .expect("xrandr");
        assert!(
            out.status.success(),
            "xrandr {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    /// The whole X screen as (width, height, RGB per pixel).
    fn screenshot(&self) -> Screen {
        let out = Command::new("xwd")
            .args(["-root", "-silent", "-display", &self.display])
            .output()
            .expect("xwd");
        assert!(
            out.status.success(),
            "xwd: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        Screen::from_xwd(&out.stdout)
    }

    /// The node, windowed on this server.
    fn node(&self, hub: &rigsim_bus::Node, out: &Path, args: &[&str]) -> Command {
        let mut cmd = rigsim();
        cmd.args(["node", "render", "--rate", "30", "--out"])
            .arg(out)
            .args(args)
            .args(child_bus_args(hub))
            .env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY");
        cmd
    }
}

impl Drop for XServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A screenshot, RGB.
struct Screen {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

impl Screen {
    /// Decodes X's window dump format (XWDFile.h, version 7): a header of 25 big-endian CARD32
    /// fields (then the window name, to `header_size`), `ncolors` 12-byte colour entries, then
    /// the pixels, `bytes_per_line` per row; a 24-bit TrueColor screen stores 32 bits per pixel
    /// in the dump's byte order, its channels found with the red, green and blue masks.
    fn from_xwd(b: &[u8]) -> Screen {
        let field = |i: usize| u32::from_be_bytes(b[i * 4..i * 4 + 4].try_into().unwrap());
        let (header_size, version) = (field(0) as usize, field(1));
        assert_eq!(version, 7, "XWD file version");
        let (width, height) = (field(4), field(5));
        let (byte_order, bpp, bytes_per_line) = (field(7), field(11), field(12) as usize);
        let masks = [field(14), field(15), field(16)];
        let ncolors = field(19) as usize;
        assert_eq!(bpp, 32, "bits per pixel");
        let data = &b[header_size + 12 * ncolors..];
        let mut rgb = Vec::with_capacity((width * height) as usize);
        for y in 0..height as usize {
            for x in 0..width as usize {
                let p: [u8; 4] = data[y * bytes_per_line + 4 * x..][..4].try_into().unwrap();
                let v = if byte_order == 0 {
                    u32::from_le_bytes(p)
                } else {
                    u32::from_be_bytes(p)
                };
                rgb.push(masks.map(|m| ((v & m) >> m.trailing_zeros()) as u8));
            }
        }
        Screen { width, height, rgb }
    }

    fn at(&self, x: u32, y: u32) -> [u8; 3] {
        self.rgb[(y * self.width + x) as usize]
    }

    /// Saved as `<name>.png` in $RIGSIM_SCREENSHOT_DIR, if set (to look at).
    fn save(&self, name: &str) {
        let Ok(dir) = std::env::var("RIGSIM_SCREENSHOT_DIR") else {
            return;
        };
        let path = Path::new(&dir).join(format!("{name}.png"));
        let file = std::fs::File::create(path).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let flat: Vec<u8> = self.rgb.iter().flatten().copied().collect();
        enc.write_header().unwrap().write_image_data(&flat).unwrap();
    }
}

fn near(got: [u8; 3], want: [u8; 3]) -> bool {
    (0..3).all(|c| got[c].abs_diff(want[c]) <= 1)
}

/// Takes screenshots until `ok` holds for one (the node's first frames take a few seconds on
/// lavapipe), for at most 60 s; the last one is returned either way.
fn wait_for_screen(x: &XServer, node: &mut Proc, ok: impl Fn(&Screen) -> bool) -> (Screen, bool) {
    let until = Instant::now() + Duration::from_secs(60);
    loop {
        let s = x.screenshot();
        if ok(&s) {
            return (s, true);
        }
        if let Ok(Some(status)) = node.child.try_wait() {
            panic!("the render node exited early: {status}");
        }
        if Instant::now() > until {
            return (s, false);
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Stops the node as the launcher does (SIGTERM) and returns its summary.
fn stop(mut node: Proc, out: &Path) -> serde_json::Value {
    node.signal(libc::SIGTERM);
    let status = node
        .wait_exit(Duration::from_secs(30))
        .expect("the render node stops on SIGTERM");
    assert!(status.success(), "render node: {status}");
    serde_json::from_str(&std::fs::read_to_string(out.join("render-summary.json")).unwrap())
        .unwrap()
}

#[test]
fn three_projector_windows_show_the_warped_view_each_on_its_monitor() {
    let Some(x) = XServer::start(&[(1280, 800, 0), (1280, 800, 1280), (1280, 800, 2560)]) else {
        return;
    };
    let hub = hub(&unique_rig("render-win"));
    let _states = StatePublisher::start(&hub, car_on_the_start_line());
    let dir = tempfile::tempdir().unwrap();
    let mut node = Proc::spawn(x.node(&hub, dir.path(), &[]));
    let sky = sky_codes();
    // The centre projector's output pixel (640, 60) is sky straight ahead, where only it
    // lights the screen (alpha 1; as tests/render_node.rs checks in its PNG); its monitor
    // DUMMY1 starts at x = 1280, so the pixel is (1920, 60) on the X screen.
    let (screen, ok) = wait_for_screen(&x, &mut node, |s| near(s.at(1280 + 640, 60), sky));
    screen.save("render-windows-projectors");
    assert!(ok, "sky at (1920, 60): {:?}", screen.at(1920, 60));
    assert_eq!((screen.width, screen.height), (3840, 800), "the X screen");
    // Black where a projector lights no screen: the side projectors' outer columns (the screen
    // file: they light azimuths to 70°, the screen ends at 58.5°), i.e. the left output's
    // first columns on DUMMY0 and the right output's last columns on DUMMY2.
    for (px, py) in [(5, 400), (3834, 400)] {
        assert_eq!(screen.at(px, py), [0, 0, 0], "({px}, {py}) off the screen");
    }
    // The side projectors show sky too, near their inner top (lit, not black): their windows
    // are on their monitors, not stacked on one.
    for px in [1280 - 200, 2560 + 200] {
        let got = screen.at(px, 60);
        assert!(
            got[2] > 150 && got[2] > got[0],
            "sky-ish at ({px}, 60): {got:?}"
        );
    }
    let summary = stop(node, dir.path());
    assert!(
        summary["frames_rendered"].as_u64().unwrap() >= 1,
        "{summary}"
    );
    let want = |p: &str, m: &str, x| (p.to_string(), m.to_string(), x, 0, 1280, 800);
    assert_eq!(
        placed(&summary),
        vec![
            want("left", "DUMMY0", 0),
            want("centre", "DUMMY1", 1280),
            want("right", "DUMMY2", 2560)
        ],
        "{summary}"
    );
    eprintln!(
        "windows: {:.1} Hz, frame p50 {:.0} ms, state to present p50 {:.0} ms, {} skipped",
        summary["rate_hz"].as_f64().unwrap(),
        summary["frame_ms_p50"].as_f64().unwrap(),
        summary["state_to_frame_ms_p50"].as_f64().unwrap(),
        summary["frames_skipped"]
    );

    // --outputs overrides the order: the centre projector on DUMMY0, so its sky is at (640, 60)
    let args = ["--outputs", "left=DUMMY2,centre=DUMMY0,right=DUMMY1"];
    let mut node = Proc::spawn(x.node(&hub, dir.path(), &args));
    let (screen, ok) = wait_for_screen(&x, &mut node, |s| near(s.at(640, 60), sky));
    assert!(ok, "sky at (640, 60): {:?}", screen.at(640, 60));
    // the right projector's outer (last) columns, black, are now at DUMMY1's right edge
    assert_eq!(
        screen.at(2560 - 5, 400),
        [0, 0, 0],
        "(2555, 400) off the screen"
    );
    let summary = stop(node, dir.path());
    assert_eq!(
        placed(&summary),
        vec![
            want("left", "DUMMY2", 2560),
            want("centre", "DUMMY0", 0),
            want("right", "DUMMY1", 1280)
        ],
        "{summary}"
    );
}

/// (shows, monitor, x, y, width, height) of each window in a summary.
fn placed(summary: &serde_json::Value) -> Vec<(String, String, i64, i64, u64, u64)> {
    summary["windows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            (
                w["shows"].as_str().unwrap().to_string(),
                w["monitor"].as_str().unwrap_or("").to_string(),
                w["x"].as_i64().unwrap(),
                w["y"].as_i64().unwrap(),
                w["width"].as_u64().unwrap(),
                w["height"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn the_preview_shows_the_unwarped_views_side_by_side() {
    let Some(x) = XServer::start(&[(1280, 800, 0)]) else {
        return;
    };
    let hub = hub(&unique_rig("render-preview"));
    let _states = StatePublisher::start(&hub, car_on_the_start_line());
    let dir = tempfile::tempdir().unwrap();
    let mut node = Proc::spawn(x.node(&hub, dir.path(), &["--preview", "--no-projectors"]));
    let sky = sky_codes();
    // The preview opens at 1200 px wide for three 1280 × 800 views: each 400 × 250 (hand),
    // at the screen's top left (no window manager moves it). Unwarped, each view's top corners
    // are sky — where the warped left output is black (its outer columns light no screen).
    let (screen, ok) = wait_for_screen(&x, &mut node, |s| {
        near(s.at(600, 10), sky) && near(s.at(3, 3), sky)
    });
    screen.save("render-windows-preview");
    assert!(
        ok,
        "sky at (600, 10) {:?} and (3, 3) {:?}",
        screen.at(600, 10),
        screen.at(3, 3)
    );
    // and the desktop beyond the window is not drawn on
    assert_ne!(screen.at(1250, 700), sky, "outside the preview window");
    let summary = stop(node, dir.path());
    let windows = summary["windows"].as_array().unwrap();
    assert_eq!(windows.len(), 1, "{summary}");
    assert_eq!(windows[0]["shows"], "preview");
    assert_eq!(
        (windows[0]["width"].as_u64(), windows[0]["height"].as_u64()),
        (Some(1200), Some(250))
    );
}

/// Runs the node expecting it to refuse; returns its stderr.
fn refused(x: &XServer, args: &[&str]) -> String {
    let hub = hub(&unique_rig("render-refused"));
    let dir = tempfile::tempdir().unwrap();
    let out = x.node(&hub, dir.path(), args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} ran: {err}");
    err
}

#[test]
fn too_few_monitors_an_unknown_name_or_a_wrong_mode_are_refused_listing_the_monitors() {
    let Some(one) = XServer::start(&[(1280, 800, 0)]) else {
        return;
    };
    let err = refused(&one, &[]);
    assert!(
        err.contains("3 projectors (left, centre, right) need 3 monitors, 1 found"),
        "{err}"
    );
    assert!(
        err.contains("monitors found:\n  DUMMY0 at (0, 0), 1280×800"),
        "{err}"
    );
    drop(one);

    let Some(three) = XServer::start(&[(1280, 800, 0), (1280, 800, 1280), (1024, 768, 2560)])
    else {
        return;
    };
    let err = refused(
        &three,
        &["--outputs", "left=DUMMY0,centre=HDMI-9,right=DUMMY2"],
    );
    assert!(
        err.contains("--outputs centre=HDMI-9: no monitor named \"HDMI-9\""),
        "{err}"
    );
    assert!(err.contains("\n  DUMMY2 at (2560, 0), 1024×768"), "{err}");
    let err = refused(&three, &[]);
    assert!(
        err.contains("monitor DUMMY2 for projector \"right\" runs at 1024×768, the projector's resolution is 1280×800"),
        "{err}"
    );
}
