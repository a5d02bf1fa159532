//! Suspension kinematics solved from the hardpoints: corner geometry, Newton solver, derived
//! quantities, K&C tables, and the axle-level figures (roll centre, anti-dive/-squat, Ackermann).

pub mod axle;
pub mod geometry;
pub mod sample;
pub mod solver;
pub mod table;
