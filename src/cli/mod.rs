//! The `rigsim` subcommands that belong to no single node crate.
pub mod bench_bus;
pub mod demo;
pub mod nodes;
pub mod synth;
pub mod tap;
