//! An absolute-deadline periodic clock: cycle `k` starts at `t₀ + k·T`, so that a late cycle
//! does not shift the ones after it (no drift, unlike sleeping for `T` after each cycle).

use std::time::{Duration, Instant};

/// The last stretch before a deadline is spun rather than slept (the OS wakes late by tens of
/// microseconds).
pub const SPIN: Duration = Duration::from_micros(80);

/// Sleeps until `deadline`, spinning over the last [`SPIN`]; returns at once if it has passed.
pub fn sleep_until(deadline: Instant) {
    loop {
        let now = Instant::now();
        if now >= deadline {
            return;
        }
        let left = deadline - now;
        if left > SPIN {
            std::thread::sleep(left - SPIN);
        } else {
            std::hint::spin_loop();
        }
    }
}

/// A periodic clock of period `T` started at `t₀`.
#[derive(Clone, Copy, Debug)]
pub struct PeriodicClock {
    start: Instant,
    period: Duration,
    cycle: u64,
}

impl PeriodicClock {
    /// A clock whose cycle 0 starts now.
    pub fn start(period: Duration) -> Self {
        PeriodicClock {
            start: Instant::now(),
            period,
            cycle: 0,
        }
    }

    /// The period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// The number of the current cycle.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// When cycle `k` starts.
    pub fn deadline(&self, k: u64) -> Instant {
        self.start + self.period.mul_f64(k as f64)
    }

    /// The start of the current cycle.
    pub fn now_deadline(&self) -> Instant {
        self.deadline(self.cycle)
    }

    /// Seconds from the clock's start to the current cycle's start.
    pub fn time(&self) -> f64 {
        self.period.as_secs_f64() * self.cycle as f64
    }

    /// Advances to the next cycle and returns when it starts (the caller waits for it, e.g.
    /// with [`sleep_until`]). A late caller gets a deadline in the past: cycles keep their
    /// absolute times, and the lateness shows up as a missed deadline.
    pub fn advance(&mut self) -> Instant {
        self.cycle += 1;
        self.deadline(self.cycle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycles_start_on_absolute_deadlines() {
        let mut c = PeriodicClock::start(Duration::from_millis(2));
        let t0 = c.now_deadline();
        std::thread::sleep(Duration::from_millis(3)); // a late cycle
        let d1 = c.advance();
        assert!(Instant::now() > d1, "late: the deadline is already past");
        sleep_until(c.advance());
        assert_eq!(c.cycle(), 2);
        assert!(Instant::now() >= t0 + Duration::from_millis(4));
        assert_eq!(c.deadline(2) - t0, Duration::from_millis(4));
        assert!((c.time() - 0.004).abs() < 1e-12);
    }
}
