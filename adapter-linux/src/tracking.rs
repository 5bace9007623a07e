//! The tracking error of a run, as its report gives it: the metric at the last tick and its
//! RMS over the last [`RECENT_S`] seconds, kept in a ring of squares allocated once (the
//! loop does not allocate).

/// Length of the window of the recent RMS (s): the hold at the end of a task.
pub const RECENT_S: f64 = 1.0;

/// The tracking metric's last value and its recent squares.
#[derive(Clone, Debug)]
pub struct TrackingLog {
    last: Option<(f64, f64)>,
    squares: Vec<f64>,
    next: usize,
    filled: usize,
}

impl TrackingLog {
    /// An empty log for a loop of `period` seconds: its window holds `RECENT_S / period`
    /// ticks (at least one).
    pub fn new(period: f64) -> Self {
        let ticks = (RECENT_S / period).round();
        let ticks = if ticks.is_finite() && ticks >= 1.0 {
            ticks as usize
        } else {
            1
        };
        TrackingLog {
            last: None,
            squares: vec![0.0; ticks],
            next: 0,
            filled: 0,
        }
    }

    /// Logs the metric `e` at loop time `t`; a non-finite `e` is skipped.
    pub fn push(&mut self, t: f64, e: f64) {
        if !e.is_finite() {
            return;
        }
        self.last = Some((t, e));
        self.squares[self.next] = e * e;
        self.next = (self.next + 1) % self.squares.len();
        self.filled = (self.filled + 1).min(self.squares.len());
    }

    /// The loop time and the metric of the last logged tick.
    pub fn last(&self) -> Option<(f64, f64)> {
        self.last
    }

    /// The RMS of the metric over the window's logged ticks, `None` before the first.
    pub fn recent_rms(&self) -> Option<f64> {
        (self.filled > 0).then(|| {
            let sum: f64 = self.squares.iter().take(self.filled).sum();
            (sum / self.filled as f64).sqrt()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recent_rms_is_over_the_last_window_only() {
        let mut log = TrackingLog::new(0.25); // four ticks
        assert_eq!(log.recent_rms(), None);
        for (i, e) in [10.0, 10.0, 3.0, 3.0, 3.0, 3.0].into_iter().enumerate() {
            log.push(i as f64 * 0.25, e);
        }
        log.push(2.0, f64::NAN);
        assert_eq!(log.last(), Some((1.25, 3.0)));
        assert!((log.recent_rms().unwrap() - 3.0).abs() < 1e-12);
        let mut short = TrackingLog::new(0.5);
        short.push(0.0, 3.0);
        short.push(0.5, 4.0);
        assert!((short.recent_rms().unwrap() - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(TrackingLog::new(f64::NAN).squares.len(), 1);
    }
}
