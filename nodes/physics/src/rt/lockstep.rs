//! When a lockstep physics node may advance: one tick per granted tick request
//! (`SimControl::Step { ticks }`) or per `DriverInputs` stamped with the next tick. Nothing
//! here looks at a clock, so lockstep runs as fast or as slow as its peers answer.

/// Lockstep bookkeeping.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Lockstep {
    /// Ticks requested by `Step` and not yet run.
    granted: u64,
    /// Inputs for the next tick arrived.
    inputs_ready: bool,
}

impl Lockstep {
    pub fn new() -> Self {
        Self::default()
    }

    /// `SimControl::Step { ticks }` arrived.
    pub fn grant(&mut self, ticks: u64) {
        self.granted = self.granted.saturating_add(ticks);
    }

    /// `DriverInputs` stamped `tick` arrived while the model is at `current_tick`: it asks for
    /// the next tick exactly when `tick == current_tick + 1`; anything else (late duplicates,
    /// inputs from before a reset) is ignored. Returns whether they were accepted.
    pub fn offer_inputs(&mut self, tick: u64, current_tick: u64) -> bool {
        let ok = tick == current_tick + 1;
        if ok {
            self.inputs_ready = true;
        }
        ok
    }

    /// Whether to advance one tick now; consumes the permission.
    pub fn take(&mut self) -> bool {
        if self.inputs_ready {
            self.inputs_ready = false;
            true
        } else if self.granted > 0 {
            self.granted -= 1;
            true
        } else {
            false
        }
    }

    /// Forget pending permissions (reset to grid).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_tick_per_request_or_matching_inputs() {
        let mut l = Lockstep::new();
        assert!(!l.take());
        l.grant(2);
        assert!(l.take() && l.take() && !l.take());
        // At tick 5, only inputs for tick 6 count.
        assert!(!l.offer_inputs(5, 5));
        assert!(!l.offer_inputs(7, 5));
        assert!(!l.take());
        assert!(l.offer_inputs(6, 5));
        // Two copies of the same inputs still give one tick.
        assert!(l.offer_inputs(6, 5));
        assert!(l.take() && !l.take());
        l.grant(3);
        l.clear();
        assert!(!l.take());
    }
}
