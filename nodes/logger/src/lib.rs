//! Records every rigsim topic to MCAP
