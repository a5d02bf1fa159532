//! Tyre models: Magic Formula 5.2/6.1/6.2 from TNO .tir files, transient relaxation, rFactor TBC
