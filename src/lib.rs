//! The `rigsim` command-line front end as a library, so integration tests can use the same
//! code as the binary (launch files, the synthetic publisher's content, the JSON mirror).

pub mod cli;
pub mod launch;
pub mod mirror;
