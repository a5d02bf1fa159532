//! Steering-wheel force feedback: clip-aware scaling and hard safety limits
