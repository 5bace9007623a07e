//! Cycle-latency statistics without allocation per sample: a histogram of 1 µs bins up to
//! [`RANGE_US`] (allocated once), the exact maximum, and deadline-miss counts.

use std::fmt;
use std::time::Duration;

/// Latencies up to this many microseconds are binned exactly; longer ones go in the last bin
/// (the maximum is kept exactly).
pub const RANGE_US: usize = 100_000;

/// The distribution of one latency.
pub struct LatencyStats {
    bins: Box<[u32]>,
    count: u64,
    max: Duration,
    misses: u64,
    streak: u32,
}

impl Default for LatencyStats {
    fn default() -> Self {
        Self::new()
    }
}

impl LatencyStats {
    /// Empty statistics.
    pub fn new() -> Self {
        LatencyStats {
            bins: vec![0; RANGE_US + 1].into_boxed_slice(),
            count: 0,
            max: Duration::ZERO,
            misses: 0,
            streak: 0,
        }
    }

    /// Records one sample; `missed` marks a missed deadline. Returns the current run of
    /// consecutive misses.
    pub fn record(&mut self, latency: Duration, missed: bool) -> u32 {
        let us = latency.as_micros().min(RANGE_US as u128) as usize;
        self.bins[us] = self.bins[us].saturating_add(1);
        self.count += 1;
        self.max = self.max.max(latency);
        if missed {
            self.misses += 1;
            self.streak += 1;
        } else {
            self.streak = 0;
        }
        self.streak
    }

    /// Samples recorded.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Missed deadlines.
    pub fn misses(&self) -> u64 {
        self.misses
    }

    /// The largest sample.
    pub fn max(&self) -> Duration {
        self.max
    }

    /// The `p`-quantile (0..=1) to the microsecond (upper edge of its bin).
    pub fn quantile(&self, p: f64) -> Duration {
        if self.count == 0 {
            return Duration::ZERO;
        }
        let rank = ((p.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (us, &n) in self.bins.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                if us == RANGE_US {
                    return self.max;
                }
                return Duration::from_micros(us as u64).min(self.max);
            }
        }
        self.max
    }
}

impl fmt::Display for LatencyStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        write!(
            f,
            "p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs over {} cycles, {} deadline misses",
            us(self.quantile(0.5)),
            us(self.quantile(0.99)),
            us(self.max),
            self.count,
            self.misses
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_sample() {
        let mut s = LatencyStats::new();
        for us in 1..=100u64 {
            s.record(Duration::from_micros(us), us > 98);
        }
        assert_eq!(s.quantile(0.5), Duration::from_micros(50));
        assert_eq!(s.quantile(0.99), Duration::from_micros(99));
        assert_eq!(s.max(), Duration::from_micros(100));
        assert_eq!((s.count(), s.misses()), (100, 2));
        assert_eq!(s.record(Duration::from_secs(1), true), 3);
        assert_eq!(s.max(), Duration::from_secs(1));
        assert_eq!(s.quantile(1.0), Duration::from_secs(1));
        assert_eq!(LatencyStats::new().quantile(0.5), Duration::ZERO);
    }
}
