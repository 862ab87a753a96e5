//! Lease service times: how long a lease query that found a task free waited for its
//! answer, kept (the first [`MAX_LATENCIES`]) for the summary's percentiles. Its own lock,
//! taken alone.

use std::sync::Mutex;
use std::time::Duration;

/// Lease service times kept for the summary's percentiles.
const MAX_LATENCIES: usize = 1 << 20;

/// Lease service times (µs).
#[derive(Default)]
pub struct Latencies(Mutex<Vec<u32>>);

impl Latencies {
    /// A lease query was answered with a task `d` after it arrived (not held).
    pub fn served(&self, d: Duration) {
        let mut l = self.0.lock().expect("latencies");
        if l.len() < MAX_LATENCIES {
            l.push(d.as_micros().min(u32::MAX as u128) as u32);
        }
    }

    /// The median and 99th percentile (µs), if any.
    pub fn percentiles(&self) -> Option<(u32, u32)> {
        let mut l = self.0.lock().expect("latencies").clone();
        if l.is_empty() {
            return None;
        }
        l.sort_unstable();
        let at = |q: f64| l[((l.len() - 1) as f64 * q).round() as usize];
        Some((at(0.5), at(0.99)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_the_times_kept() {
        let l = Latencies::default();
        assert_eq!(l.percentiles(), None);
        for us in (1..=100).rev() {
            l.served(Duration::from_micros(us));
        }
        assert_eq!(l.percentiles(), Some((51, 99)));
    }
}
