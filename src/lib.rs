//! The `rigsim` command-line front end as a library, so integration tests can use the same
//! code as the binary (launch files, the synthetic publisher's content). The JSON mirror's and
//! the Foxglove bridge's pure parts are the `rigsim-bridge` crate.

pub mod cli;
pub mod launch;
