//! The rigsim vehicle model and the 1 kHz physics node
