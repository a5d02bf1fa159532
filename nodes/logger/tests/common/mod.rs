//! Set-up shared by the logger's bus tests.

use rigsim_bus::{BusArgs, Node};

/// A node in the test process that is the rig's hub: listens on a free loopback port, connects
/// nowhere. Returns it with its TCP locator, for the processes the test starts.
pub fn hub(name: &str, rig: &str) -> (Node, String) {
    let args = BusArgs {
        rig: rig.to_string(),
        listen: vec!["tcp/127.0.0.1:0".into()],
        connect: vec!["none".into()],
        ..Default::default()
    };
    let node = Node::start(name, &args).unwrap();
    let endpoint = node
        .locators()
        .into_iter()
        .find(|l| l.starts_with("tcp/"))
        .expect("a tcp locator");
    (node, endpoint)
}

/// A `rigsim-logger` process connected to a test's hub, recording into a directory. Stopped
/// (SIGKILL) and reaped when dropped, so a failing test leaves no logger running to disturb
/// later tests; [`LoggerProcess::stop`] is the clean end (SIGTERM, its file written).
#[allow(dead_code)] // each test binary uses what it needs of the shared module
pub struct LoggerProcess {
    child: std::process::Child,
    lines: std::io::Lines<std::io::BufReader<std::process::ChildStdout>>,
}

#[allow(dead_code)]
impl LoggerProcess {
    /// Starts the logger (`--connect endpoint`, a free loopback listener) and returns once it
    /// says it is recording.
    pub fn start(rig: &str, endpoint: &str, out_dir: &std::path::Path) -> Self {
        use std::io::BufRead;
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rigsim-logger"))
            .args(["--rig", rig, "--connect", endpoint])
            .args(["--listen", "tcp/127.0.0.1:0", "--out-dir"])
            .arg(out_dir)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("rigsim-logger starts");
        let stdout = child.stdout.take().expect("piped stdout");
        let mut p = LoggerProcess {
            child,
            lines: std::io::BufReader::new(stdout).lines(),
        };
        loop {
            let line = p
                .lines
                .next()
                .expect("logger exited before recording")
                .expect("logger's stdout");
            if line.starts_with("recording ") {
                return p;
            }
        }
    }

    /// SIGTERM, then the rest of its output (each line printed) until it exits; asserts a clean
    /// exit and returns the file it names in its `wrote PATH (...)` line.
    pub fn stop(mut self) -> std::path::PathBuf {
        // SAFETY: kill() with the pid of our own, not yet reaped, child and a standard signal.
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        let mut path = None;
        for line in self.lines.by_ref() {
            let line = line.expect("logger's stdout");
            println!("logger: {line}");
            if let Some(rest) = line.strip_prefix("wrote ") {
                path = Some(rest.split(" (").next().unwrap_or(rest).to_string());
            }
        }
        let status = self.child.wait().expect("reaping the logger");
        assert!(status.success(), "logger exited with {status}");
        path.expect("the logger names the file it wrote").into()
    }
}

impl Drop for LoggerProcess {
    fn drop(&mut self) {
        // Already reaped after `stop`: both calls then fail harmlessly.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The logger's latest health counters of `topic`, waiting up to `timeout` for one that
/// satisfies `done`.
#[allow(dead_code)] // each test binary uses what it needs of the shared module
pub fn wait_health(
    q: &rigsim_bus::Queue<rigsim_schemas::NodeHealth>,
    topic: &str,
    timeout: std::time::Duration,
    mut done: impl FnMut(&rigsim_schemas::TopicCounters) -> bool,
) -> Option<rigsim_schemas::TopicCounters> {
    let until = std::time::Instant::now() + timeout;
    while std::time::Instant::now() < until {
        if let Some(h) = q.recv_timeout(std::time::Duration::from_millis(200)) {
            if let Some(c) = h.msg.topics.iter().find(|c| c.topic == topic) {
                if done(c) {
                    return Some(c.clone());
                }
            }
        }
    }
    None
}
