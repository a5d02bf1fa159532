//! Dallara F312 vehicle data and suspension kinematics solved from the hardpoints
