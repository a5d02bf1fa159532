//! `rigsim`: the command-line front end of the simulator.
//!
//! Every node also runs as `rigsim node <name> ...` (the same code as its own `rigsim-<name>`
//! binary), so one executable is enough to start a whole rig: the launcher and `rigsim demo`
//! start nodes that way.

use anyhow::Result;
use clap::{Parser, Subcommand};
use rigsim::{cli, launch};
use std::path::PathBuf;

/// The logger's messages are allocated on zenoh's receive thread and freed on its writer thread:
/// see the README's "Allocator".
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "rigsim",
    version,
    about = "rigsim: a real-time, driver-in-the-loop race-car simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Start the nodes of a launch file as processes; restart those that die; Ctrl-C stops all.
    Launch {
        /// Launch file (TOML), e.g. launch/desk.toml.
        file: PathBuf,
        /// Only validate the file.
        #[arg(long)]
        check: bool,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        /// In a room file: start this PC's share (its `[[host]]` name).
        #[arg(long)]
        host: Option<String>,
        #[command(flatten)]
        bus: rigsim_bus::BusArgs,
    },
    /// A zenoh router (the room's edge): listens on explicit endpoints, routes between the
    /// room's hosts and remote engineers.
    Router(cli::router::RouterArgs),
    /// The room's certificate authority and certificates for the edge's TLS.
    #[command(subcommand)]
    Certs(cli::certs::CertsCommand),
    /// List the live nodes of the rig.
    Nodes(cli::nodes::NodesArgs),
    /// Print decoded messages live (or their rates).
    Tap(cli::tap::TapArgs),
    /// Tyre models: curves, evaluation, the MFeval reference check.
    #[command(subcommand)]
    Tyre(rigsim_tyre::cli::TyreCommand),
    /// Vehicle data: static kinematics and loads, rFactor PM export.
    #[command(subcommand)]
    Vehicle(rigsim_vehicle::cli::VehicleCommand),
    /// Run a manoeuvre offline (faster than real time) and write a standard-channels CSV.
    Sim(rigsim_physics::cli::SimArgs),
    /// Steering metrics (sensitivity, torque gradient) of a standard-channels CSV.
    Metrics(rigsim_physics::cli::MetricsArgs),
    /// The disagreement workflow: `rigsim gap MEASURED` names the effect the model is missing;
    /// the subcommands import, segment, replay and compare.
    Gap(rigsim_gap::cli::GapArgs),
    /// Studies: `rigsim study thesis --out DIR` runs the thesis's three cases with rigsim's
    /// model variants beside the thesis's values (tables as its 6.1–6.6, plots, report.html).
    #[command(subcommand)]
    Study(rigsim_gap::study::cli::StudyCommand),
    /// Hidden-effect data: the model with a "truth" options file, driven by a manoeuvre or the
    /// autonomous driver, logged through the truth's measurement chain.
    Synth(rigsim_gap::cli_synth::SynthArgs),
    /// Force feedback tools: calibrate the gain from a recorded session.
    #[command(subcommand)]
    Ffb(rigsim_ffb::cli::FfbCommand),
    /// Pedal tools: interactive calibration, live monitor.
    #[command(subcommand)]
    Inputs(rigsim_inputs::cli::InputsCommand),
    /// MCAP log tools: info, export to CSV, recover a crashed file, replay.
    #[command(subcommand)]
    Log(rigsim_logger::cli::LogCommand),
    /// Setup sweep: every run of a sweep file, in parallel here or on `rigsim worker`s, as a
    /// table like the thesis's Table 6.7 (success / spin) with a plot.
    Sweep(cli::sweep::SweepArgs),
    /// Answer sweep jobs from `rigsim sweep --remote` on the bus (one per PC of a room).
    Worker(cli::worker::WorkerArgs),
    /// Run the whole rig on this PC with no hardware, then print a summary.
    Demo(cli::demo::DemoArgs),
    /// Run one node in this process.
    #[command(subcommand)]
    Node(NodeCommand),
    /// Bridges of the rig's telemetry to an engineer's tools.
    #[command(subcommand)]
    Bridge(BridgeCommand),
    /// Benchmarks that print figures.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// (internal) the sending side of `rigsim bench bus`.
    #[command(hide = true)]
    BenchSource(cli::bench_bus::BenchSourceArgs),
}

#[derive(Subcommand)]
enum NodeCommand {
    /// Synthetic rig-rate traffic (transport tests, tools without physics).
    Synth(cli::synth::SynthArgs),
    /// The vehicle model stepped at 1 kHz (or in lockstep).
    Physics(rigsim_physics::node::NodeArgs),
    /// The autonomous driver: laps the track or runs a manoeuvre.
    Driver(cli::driver_node::DriverNodeArgs),
    /// Force feedback to a wheel (real HID or `--mock`).
    Ffb(rigsim_ffb::node::NodeArgs),
    /// Pedals (real HID, `--mock PROFILE` or `--replay FILE`).
    Inputs(rigsim_inputs::node::NodeArgs),
    /// Records every topic to MCAP.
    Logger(rigsim_logger::node::NodeArgs),
    /// The telemetry as JSON on `rigsim/<rig>/json/...`, decimated (Python clients).
    Mirror(cli::mirror::MirrorArgs),
    /// The driver's view, warped and blended for the room's projectors (headless: to PNG).
    Render(rigsim_render::node::NodeArgs),
}

#[derive(Subcommand)]
enum BridgeCommand {
    /// The telemetry live in Foxglove: a Foxglove WebSocket server (read-only), one channel per
    /// topic with its JSON Schema, decimated.
    Foxglove(cli::foxglove::FoxgloveArgs),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Bus one-hop latency and maximum rate against raw UDP.
    Bus(cli::bench_bus::BenchBusArgs),
    /// Physics loop timing at 1 kHz against a bare loop.
    Loop(cli::bench_loop::BenchLoopArgs),
    /// MCAP logger: sustained messages/s, CPU share at rig load, write latency.
    Logger(cli::bench_logger::BenchLoggerArgs),
    /// The disagreement workflow: a 10-minute session identified with every candidate.
    Gap(cli::bench_gap::BenchGapArgs),
    /// Setup sweeps: runs per second in-process and with 1 and 2 local workers over zenoh.
    Sweep(cli::bench_sweep::BenchSweepArgs),
    /// The render node: CPU and GPU warp, whole frames, and the physics loop with and without it.
    Render(cli::bench_render::BenchRenderArgs),
}

fn main() -> Result<()> {
    // Before any zenoh session (and any thread) starts: see the function.
    rigsim_bus::zenoh_receive_on_one_thread();
    rigsim_bus::init_logging();
    match Cli::parse().command {
        Command::Launch {
            file,
            check,
            seconds,
            host,
            bus,
        } => launch::supervisor::launch(&file, &bus, host.as_deref(), check, seconds),
        Command::Router(a) => cli::router::run(a),
        Command::Certs(c) => cli::certs::run(c),
        Command::Nodes(a) => cli::nodes::run(a),
        Command::Tyre(c) => rigsim_tyre::cli::run(c),
        Command::Vehicle(c) => rigsim_vehicle::cli::run(c),
        Command::Tap(a) => cli::tap::run(a),
        Command::Sim(a) => rigsim_physics::cli::run_sim(&a),
        Command::Metrics(a) => rigsim_physics::cli::run_metrics(&a),
        Command::Gap(a) => rigsim_gap::cli::run_gap(a),
        Command::Study(c) => rigsim_gap::study::cli::run(c),
        Command::Synth(a) => rigsim_gap::cli_synth::run(&a),
        Command::Ffb(c) => rigsim_ffb::cli::run(c),
        Command::Inputs(c) => rigsim_inputs::cli::run(c),
        Command::Log(c) => rigsim_logger::cli::run(c),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Worker(a) => cli::worker::run(a),
        Command::Demo(a) => cli::demo::run(a),
        Command::Node(NodeCommand::Synth(a)) => cli::synth::run(a),
        Command::Node(NodeCommand::Physics(a)) => rigsim_physics::node::run(a),
        Command::Node(NodeCommand::Driver(a)) => cli::driver_node::run(a),
        Command::Node(NodeCommand::Ffb(a)) => rigsim_ffb::node::run(a),
        Command::Node(NodeCommand::Inputs(a)) => rigsim_inputs::node::run(a),
        Command::Node(NodeCommand::Logger(a)) => rigsim_logger::node::run(a),
        Command::Node(NodeCommand::Mirror(a)) => cli::mirror::run(a),
        Command::Node(NodeCommand::Render(a)) => rigsim_render::node::run(a),
        Command::Bridge(BridgeCommand::Foxglove(a)) => cli::foxglove::run(a),
        Command::Bench(BenchCommand::Bus(a)) => cli::bench_bus::run(a),
        Command::Bench(BenchCommand::Loop(a)) => cli::bench_loop::run(a),
        Command::Bench(BenchCommand::Logger(a)) => cli::bench_logger::run(a),
        Command::Bench(BenchCommand::Gap(a)) => cli::bench_gap::run(a),
        Command::Bench(BenchCommand::Sweep(a)) => cli::bench_sweep::run(a),
        Command::Bench(BenchCommand::Render(a)) => cli::bench_render::run(a),
        Command::BenchSource(a) => cli::bench_bus::run_source(a),
    }
}
