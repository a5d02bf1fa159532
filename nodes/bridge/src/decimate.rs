//! Decimation by topic, shared by the JSON mirror and the Foxglove bridge: each topic's newest
//! payload at most `--rate` times a second, with a cap on the number of topics.

use std::collections::HashMap;

/// At most this many distinct topics are passed on: a publisher of endless distinct keys under
/// `health/**` must not grow a bridge's memory (its zenoh publishers, its Foxglove channels)
/// without bound.
pub const MAX_TOPICS: usize = 1024;

/// Highest `--rate` [Hz]: the rig's fastest topics are 1 kHz, so more would pass on nothing more.
pub const MAX_RATE_HZ: f64 = 1000.0;

/// Why a `--rate` was refused.
pub fn check_rate(hz: f64) -> Result<(), String> {
    if hz > 0.0 && hz <= MAX_RATE_HZ {
        Ok(())
    } else {
        Err(format!(
            "--rate {hz}: expected a rate per topic in Hz, above 0 and at most {MAX_RATE_HZ}"
        ))
    }
}

/// Per topic, its newest payload and when it was last sent on.
#[derive(Default)]
struct Slot {
    newest: Option<Vec<u8>>,
    last_sent_ns: Option<i64>,
}

/// Decimation by topic: keeps only the newest payload of each topic (older ones are replaced,
/// never queued) and lets one out at most once per period. A topic slower than the rate goes
/// out as each message arrives; a faster one at the rate, always its newest message.
pub struct Decimator {
    period_ns: i64,
    slots: HashMap<String, Slot>,
    refused: u64,
}

impl Decimator {
    pub fn new(rate_hz: f64) -> Result<Self, String> {
        check_rate(rate_hz)?;
        Ok(Self {
            period_ns: (1e9 / rate_hz).round() as i64,
            slots: HashMap::new(),
            refused: 0,
        })
    }

    pub fn period_ns(&self) -> i64 {
        self.period_ns
    }

    /// Keeps `payload` as the newest of `key`. False (and counted) when `key` would be topic
    /// number [`MAX_TOPICS`] + 1.
    pub fn offer(&mut self, key: &str, payload: Vec<u8>) -> bool {
        if let Some(slot) = self.slots.get_mut(key) {
            slot.newest = Some(payload);
            return true;
        }
        if self.slots.len() >= MAX_TOPICS {
            self.refused += 1;
            return false;
        }
        self.slots.insert(
            key.to_string(),
            Slot {
                newest: Some(payload),
                last_sent_ns: None,
            },
        );
        true
    }

    /// The topics due at `now_ns` (a new payload, and a period since the last one went out),
    /// with their newest payloads, which count as sent at `now_ns`.
    pub fn take_due(&mut self, now_ns: i64) -> Vec<(String, Vec<u8>)> {
        let period = self.period_ns;
        let mut due = Vec::new();
        for (key, slot) in self.slots.iter_mut() {
            if slot.last_sent_ns.is_some_and(|t| now_ns - t < period) {
                continue;
            }
            if let Some(p) = slot.newest.take() {
                slot.last_sent_ns = Some(now_ns);
                due.push((key.clone(), p));
            }
        }
        due
    }

    /// When the next held payload is due [ns], if one is held.
    pub fn next_due_ns(&self) -> Option<i64> {
        self.slots
            .values()
            .filter(|s| s.newest.is_some())
            .map(|s| s.last_sent_ns.map_or(i64::MIN, |t| t + self.period_ns))
            .min()
    }

    /// Payloads refused because [`MAX_TOPICS`] topics were passed on already.
    pub fn refused(&self) -> u64 {
        self.refused
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_out_of_range_are_refused_with_the_range() {
        for bad in [0.0, -5.0, 1000.5, f64::NAN, f64::INFINITY] {
            let e = Decimator::new(bad).err().unwrap();
            assert!(e.contains("at most 1000"), "{e}");
        }
        assert_eq!(Decimator::new(50.0).unwrap().period_ns(), 20_000_000);
    }

    #[test]
    fn a_fast_topic_goes_out_at_the_rate_with_its_newest_payload() {
        let ms = 1_000_000;
        let mut d = Decimator::new(50.0).unwrap(); // 20 ms
        assert_eq!(d.next_due_ns(), None);
        d.offer("a", vec![1]);
        assert_eq!(d.take_due(0), vec![("a".to_string(), vec![1])]);
        // 1 kHz input: 19 more within the period are held, only the newest survives
        for i in 2..=20u8 {
            d.offer("a", vec![i]);
            assert!(d.take_due(i as i64 * ms - ms).is_empty());
        }
        assert_eq!(d.next_due_ns(), Some(20 * ms));
        assert_eq!(d.take_due(20 * ms), vec![("a".to_string(), vec![20])]);
        // nothing new: nothing goes out, however late
        assert!(d.take_due(100 * ms).is_empty());
        assert_eq!(d.next_due_ns(), None);
    }

    #[test]
    fn a_slow_topic_goes_out_as_it_arrives_and_topics_are_independent() {
        let ms = 1_000_000;
        let mut d = Decimator::new(50.0).unwrap();
        d.offer("fast", vec![1]);
        assert_eq!(d.take_due(0).len(), 1);
        d.offer("fast", vec![2]);
        d.offer("health", vec![9]);
        // health was never sent: it is due at once, fast only after its period
        assert_eq!(d.take_due(5 * ms), vec![("health".to_string(), vec![9])]);
        assert_eq!(d.take_due(20 * ms), vec![("fast".to_string(), vec![2])]);
        d.offer("health", vec![10]);
        assert_eq!(
            d.take_due(1000 * ms),
            vec![("health".to_string(), vec![10])]
        );
    }

    #[test]
    fn topics_beyond_the_cap_are_refused_and_counted() {
        let mut d = Decimator::new(10.0).unwrap();
        for i in 0..MAX_TOPICS {
            assert!(d.offer(&format!("health/n{i}"), vec![]));
        }
        assert!(!d.offer("health/one-too-many", vec![]));
        assert!(d.offer("health/n0", vec![1]), "a known topic still updates");
        assert_eq!(d.refused(), 1);
        assert_eq!(d.take_due(0).len(), MAX_TOPICS);
    }
}
