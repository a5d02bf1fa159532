//! Autonomous driver: path following on a track, and scripted manoeuvres
