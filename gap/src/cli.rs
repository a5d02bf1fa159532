//! `rigsim gap ...`: the command-line side of the workflow (the root CLI wires [`GapCommand`]).
//! Thin: parse, call the library, print.

use crate::compare::{compare, CompareOptions};
use crate::import::{import, import_to_file, ImportOptions};
use crate::replay::{replay, Drive, Mode, Replay, ReplayOptions};
use crate::report::{render, ReportInput};
use crate::segment::Segment;
use crate::segment::{segment, SegmentOptions};
use crate::track_map::reconstruct;
use anyhow::Context;
use rigsim_physics::channels::Channels;
use rigsim_physics::{Model, Setup};
use std::path::PathBuf;

/// `rigsim gap MEASURED …` (identify the missing effect) or `rigsim gap <subcommand> …`.
#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct GapArgs {
    #[command(subcommand)]
    pub command: Option<GapCommand>,
    #[command(flatten)]
    pub identify: crate::cli_identify::IdentifyArgs,
}

/// `rigsim gap`: a subcommand, or the identification.
pub fn run_gap(a: GapArgs) -> anyhow::Result<()> {
    match a.command {
        Some(c) => run(c),
        None => crate::cli_identify::run(&a.identify),
    }
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum GapCommand {
    /// Read a measured or simulated session (standard-channels CSV, rigsim MCAP log, or a foreign
    /// CSV export through a channel map) and write standard channels on a regular grid.
    Import(ImportArgs),
    /// Split a session into corners, chicanes, weaves, braking zones and straights; print them
    /// (and optionally write the reconstructed track map).
    Segment(SegmentArgs),
    /// Replay a session's measured inputs through the model and write the simulated channels.
    Replay(ReplayArgs),
    /// Import, segment, replay and compare: where and how the model and the measurement
    /// disagree (per segment and channel, and the ranked disagreement map).
    Compare(CompareArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    #[command(flatten)]
    pub model: VehicleArgs,
    /// Output directory: report.html, summary.json and simulated.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Print the summary as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The vehicle and options a replay runs.
#[derive(Debug, Clone, clap::Args)]
pub struct VehicleArgs {
    /// Vehicle directory.
    #[arg(long, default_value = "vehicles/f312")]
    pub vehicle: PathBuf,
    /// Options file (default: <vehicle>/options.toml).
    #[arg(long)]
    pub options: Option<PathBuf>,
}

impl VehicleArgs {
    /// The options file: `--options`, else the vehicle's own.
    pub fn options_path(&self) -> PathBuf {
        self.options
            .clone()
            .unwrap_or_else(|| self.vehicle.join("options.toml"))
    }

    /// The setup: the vehicle directory with the options file.
    pub fn setup(&self) -> anyhow::Result<Setup> {
        let opts = self.options_path();
        Setup::load_with_options(&self.vehicle, &opts)
            .with_context(|| format!("loading {}", self.vehicle.display()))
    }
}

/// The session every gap command reads.
#[derive(Debug, Clone, clap::Args)]
pub struct SessionArgs {
    /// The session: a `rigsim sim` CSV, a logger .mcap, or a MoTeC/WinDARAB CSV (with --channel-map).
    pub file: PathBuf,
    /// Channel map (TOML) of a foreign CSV export: see gap/README.md.
    #[arg(long)]
    pub channel_map: Option<PathBuf>,
    /// Grid rate [Hz]; default: the file's median sample rate.
    #[arg(long)]
    pub rate: Option<f64>,
}

impl SessionArgs {
    fn options(&self) -> ImportOptions {
        ImportOptions { rate_hz: self.rate }
    }
}

#[derive(Debug, Clone, clap::Args)]
pub struct ImportArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Output standard-channels CSV (written only when the whole import succeeds).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Clone, clap::Args)]
pub struct SegmentArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    /// Mid-corner speed from which a corner is high-speed [km/h].
    #[arg(long, default_value_t = SegmentOptions::default().high_speed_kmh)]
    pub high_speed_kmh: f64,
    /// |ay| that starts a corner [g].
    #[arg(long, default_value_t = SegmentOptions::default().corner_on_g)]
    pub corner_on_g: f64,
    /// |ay| that ends a corner [g].
    #[arg(long, default_value_t = SegmentOptions::default().corner_off_g)]
    pub corner_off_g: f64,
    /// Write the reconstructed track map (t, x, y [m], segment number) to this CSV.
    #[arg(long)]
    pub map_out: Option<PathBuf>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    #[command(flatten)]
    pub session: SessionArgs,
    #[command(flatten)]
    pub model: VehicleArgs,
    /// Throttle and brake: follow the measured speed, or the measured pedals.
    #[arg(long, value_enum, default_value = "speed-following")]
    pub drive: Drive,
    /// The whole session in one run, or each segment from a fresh start.
    #[arg(long, value_enum, default_value = "whole")]
    pub mode: Mode,
    /// Output: simulated standard channels on the measured grid.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(cmd: GapCommand) -> anyhow::Result<()> {
    match cmd {
        GapCommand::Import(a) => {
            let s = &a.session;
            let ch = import_to_file(&s.file, s.channel_map.as_deref(), &s.options(), &a.out)?;
            let t = ch.column("t").unwrap_or(&[]);
            let span = t.last().zip(t.first()).map_or(0.0, |(b, a)| b - a);
            let rate = if t.len() > 1 {
                (t.len() - 1) as f64 / span
            } else {
                0.0
            };
            println!(
                "{}: {} samples at {rate:.1} Hz ({span:.3} s), channels: {}",
                a.out.display(),
                ch.len(),
                ch.names().join(", ")
            );
            Ok(())
        }
        GapCommand::Segment(a) => {
            let s = &a.session;
            let ch = import(&s.file, s.channel_map.as_deref(), &s.options())?;
            let o = SegmentOptions {
                high_speed_kmh: a.high_speed_kmh,
                corner_on_g: a.corner_on_g,
                corner_off_g: a.corner_off_g,
                ..SegmentOptions::default()
            };
            let segs = segment(&ch, &o)?;
            println!(
                "{:>3}  {:<18} {:>8} {:>8} {:>9} {:>9} {:>7} {:>9}  direction",
                "#", "kind", "start s", "end s", "mean km/h", "min km/h", "peak g", "radius m"
            );
            for g in &segs {
                let dir = match (g.direction, g.lobes) {
                    (Some(d), l) if l > 1 => format!("{} first, {l} lobes", d.name()),
                    (Some(d), _) => d.name().to_string(),
                    (None, _) => "-".into(),
                };
                println!(
                    "{:>3}  {:<18} {:>8.3} {:>8.3} {:>9.1} {:>9.1} {:>7.2} {:>9}  {dir}",
                    g.number,
                    g.kind.name(),
                    g.start_s,
                    g.end_s,
                    g.mean_speed_kmh,
                    g.min_speed_kmh,
                    g.peak_abs_ay_g,
                    g.radius_m.map_or("-".into(), |r| format!("{r:.1}")),
                );
            }
            if let Some(p) = &a.map_out {
                let map =
                    reconstruct(&ch).context("the track map needs speed and yaw_rate or ay")?;
                let mut out = rigsim_physics::channels::Channels::new(&[
                    ("t", "s"),
                    ("x", "m"),
                    ("y", "m"),
                    ("segment", "-"),
                ]);
                let t = ch.column("t").expect("imported");
                for g in &segs {
                    let (x, y) = (&map.x[g.first..=g.last], &map.y[g.first..=g.last]);
                    for ((t, x), y) in t[g.first..=g.last].iter().zip(x).zip(y) {
                        out.push_row(&[*t, *x, *y, g.number as f64]);
                    }
                }
                out.write(p)?;
                println!(
                    "track map ({}, {:.0} m, closes within {:.1} m): {}",
                    map.from,
                    map.length_m(),
                    map.closure_m(),
                    p.display()
                );
            }
            Ok(())
        }
        GapCommand::Replay(a) => {
            let s = &a.session;
            let measured = import(&s.file, s.channel_map.as_deref(), &s.options())?;
            let mut model = Model::new(a.model.setup()?)?;
            let segs = match a.mode {
                Mode::PerSegment => Some(segment(&measured, &SegmentOptions::default())?),
                Mode::Whole => None,
            };
            let o = ReplayOptions {
                drive: a.drive,
                mode: a.mode,
                ..ReplayOptions::default()
            };
            let wall = std::time::Instant::now();
            let r = replay(&mut model, &measured, segs.as_deref(), &o)?;
            let wall = wall.elapsed().as_secs_f64();
            r.channels.write(&a.out)?;
            println!(
                "{}: {} samples; {} model steps in {wall:.2} s ({:.0}x real time); speed RMS error {:.3} km/h",
                a.out.display(),
                r.channels.len(),
                r.ticks,
                r.ticks as f64 * rigsim_physics::DT / wall.max(1e-9),
                r.speed_rms_kmh
            );
            Ok(())
        }
        GapCommand::Compare(a) => run_compare(&a),
    }
}

fn run_compare(a: &CompareArgs) -> anyhow::Result<()> {
    let s = &a.session;
    let measured = import(&s.file, s.channel_map.as_deref(), &s.options())?;
    let setup = a.model.setup()?;
    let chain = setup.options.measurement.clone();
    let mut model = Model::new(setup)?;
    let segs = segment(&measured, &SegmentOptions::default())?;
    let o = ReplayOptions {
        mode: Mode::PerSegment,
        ..ReplayOptions::default()
    };
    let r = replay_with_progress(&mut model, &measured, &segs, &o)?;
    // the simulated side as its sensors would log it (the options' measurement chain)
    let t = measured.column("t").unwrap_or(&[]);
    let dt = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    } else {
        1e-3
    };
    let simulated =
        rigsim_physics::measurement::MeasurementChain::apply_to(&chain, &r.channels, dt, 0);
    let cmp = compare(&measured, &simulated, &segs, &CompareOptions::default());
    // everything is made before anything is written: a failure leaves no partial output
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "measured": s.file.display().to_string(),
        "speed_rms_error_kmh": r.speed_rms_kmh,
        "comparison": cmp,
    }))?;
    let map = reconstruct(&measured);
    let html = render(&ReportInput {
        name: &s.file.display().to_string(),
        measured: &measured,
        simulated: &simulated,
        segments: &segs,
        comparison: &cmp,
        map: map.as_ref(),
        speed_rms_kmh: r.speed_rms_kmh,
    })?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    simulated.write(&a.out.join("simulated.csv"))?;
    write_atomically(&a.out.join("summary.json"), &json)?;
    write_atomically(&a.out.join("report.html"), &html)?;
    if a.json {
        println!("{json}");
        return Ok(());
    }
    println!(
        "{}: {} segments, replayed per segment (speed RMS error {:.2} km/h)",
        s.file.display(),
        segs.len(),
        r.speed_rms_kmh
    );
    println!("per class, normalised RMS error (RMS error / channel scale):");
    for (class, channel, st) in &cmp.classes {
        println!(
            "  {class:<18} {channel:<15} nrmse {:>6.3}  bias {:>+9.4}  gain {:>6.3}  lag {:>+7.3} s",
            st.nrmse, st.bias, st.gain, st.lag_s
        );
    }
    if cmp.signatures.is_empty() {
        println!("disagreement map: nothing above the reporting threshold");
    } else {
        println!("disagreement map (largest first):");
        for g in cmp.signatures.iter().take(12) {
            println!(
                "  {:<15} {:<18} {:<10} size {:.3}  value {:+.4}",
                g.channel,
                g.class,
                serde_json::to_value(g.kind)?.as_str().unwrap_or(""),
                g.size,
                g.value
            );
        }
    }
    println!(
        "wrote {} and {}",
        a.out.join("summary.json").display(),
        a.out.join("report.html").display()
    );
    Ok(())
}

/// `text` to `path` through a temporary file in the same directory and a rename: a reader sees
/// the old file or the whole new one, never half of it.
fn write_atomically(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

/// The per-segment replay with a progress bar on stderr (hidden when stderr is not a terminal).
fn replay_with_progress(
    model: &mut Model,
    measured: &Channels,
    segs: &[Segment],
    o: &ReplayOptions,
) -> anyhow::Result<Replay> {
    use std::io::IsTerminal;
    let bar = if std::io::stderr().is_terminal() {
        // measured by samples: one long segment moves the bar as much as its length
        let n: usize = segs.iter().map(|s| s.last + 1 - s.first).sum();
        indicatif::ProgressBar::new(n as u64).with_style(indicatif::ProgressStyle::with_template(
            "replaying {pos}/{len} samples {wide_bar} {elapsed} (ETA {eta})",
        )?)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let r = replay_segment_by_segment(model, measured, segs, o, |samples| bar.inc(samples as u64))?;
    bar.finish_and_clear();
    Ok(r)
}

/// [`replay`] in [`Mode::PerSegment`], one segment per call, `done(its samples)` after each. Each
/// segment
/// starts from its own reset state, so this is the same as one call over all segments; the
/// segments' rows are merged onto the measured grid.
pub fn replay_segment_by_segment(
    model: &mut Model,
    measured: &Channels,
    segs: &[Segment],
    o: &ReplayOptions,
    mut done: impl FnMut(usize),
) -> anyhow::Result<Replay> {
    let names: Vec<(String, String)> = names_units(&Channels::standard());
    let mut rows: Vec<Vec<f64>> = vec![vec![0.0; names.len()]; measured.len()];
    let mut ticks = 0;
    for i in 0..segs.len() {
        let one = replay(model, measured, Some(&segs[i..=i]), o)?;
        ticks += one.ticks;
        let cols: Vec<&[f64]> = names
            .iter()
            .map(|(n, _)| one.channels.column(n).expect("standard channels"))
            .collect();
        let last = segs[i].last.min(measured.len().saturating_sub(1));
        for (k, row) in rows
            .iter_mut()
            .enumerate()
            .take(last + 1)
            .skip(segs[i].first)
        {
            for (v, c) in row.iter_mut().zip(&cols) {
                *v = c[k];
            }
        }
        done(last + 1 - segs[i].first);
    }
    let refs: Vec<(&str, &str)> = names
        .iter()
        .map(|(n, u)| (n.as_str(), u.as_str()))
        .collect();
    let mut channels = Channels::new(&refs);
    for r in &rows {
        channels.push_row(r);
    }
    let speed = channels.column("speed").unwrap_or(&[]);
    let measured_speed = measured.column("speed").unwrap_or(&[]);
    let se: f64 = speed
        .iter()
        .zip(measured_speed)
        .map(|(a, b)| (a - b).powi(2))
        .sum();
    Ok(Replay {
        channels,
        ticks,
        speed_rms_kmh: (se / measured.len().max(1) as f64).sqrt(),
    })
}

fn names_units(c: &Channels) -> Vec<(String, String)> {
    c.names()
        .iter()
        .zip(c.units())
        .map(|(n, u)| (n.clone(), u.clone()))
        .collect()
}
