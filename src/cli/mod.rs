//! The `rigsim` subcommands that belong to no single node crate.
pub mod bench_bus;
pub mod bench_e2e;
pub mod bench_gap;
pub mod bench_logger;
pub mod bench_loop;
pub mod bench_sweep;
pub mod certs;
pub mod demo;
pub mod driver_node;
pub mod mirror;
pub mod nodes;
pub mod router;
pub mod sweep;
pub mod sweep_remote;
pub mod synth;
pub mod tap;
pub mod worker;
