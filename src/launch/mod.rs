//! `rigsim launch`: start a rig's nodes from a launch file and look after them.
pub mod file;
pub mod supervisor;
