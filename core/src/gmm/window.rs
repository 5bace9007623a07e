//! The windowed mean log-likelihood of eq. (6).

use super::GmmError;
use heapless::Deque;

/// The mean of the last (up to) N log-likelihoods, (1/N) Σ ln p(e_x,k | GMM_B,j), the score of
/// eq. (6) — a mean of logs, not the log of a mean likelihood.
///
/// Each [`push`](Self::push) is O(1): a running sum with Neumaier compensation, recomputed from
/// the stored values after every N evictions so that rounding cannot drift over long runs (even
/// when tail values of −1e6 pass through beside values near +100).
#[derive(Clone, Debug)]
pub struct LoglikWindow<const N: usize> {
    values: Deque<f64, N>,
    sum: f64,
    compensation: f64,
    evictions: usize,
}

impl<const N: usize> Default for LoglikWindow<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> LoglikWindow<N> {
    /// An empty window.
    pub const fn new() -> Self {
        const { assert!(N > 0, "a window holds at least one sample") };
        Self {
            values: Deque::new(),
            sum: 0.0,
            compensation: 0.0,
            evictions: 0,
        }
    }

    /// Appends a log-likelihood, dropping the oldest when N are held; `Err(NonFinite)` (and the
    /// window unchanged) for NaN or ±∞.
    pub fn push(&mut self, loglik: f64) -> Result<(), GmmError> {
        if !loglik.is_finite() {
            return Err(GmmError::NonFinite);
        }
        if self.values.is_full()
            && let Some(old) = self.values.pop_front()
        {
            self.add(-old);
            self.evictions += 1;
        }
        // Cannot fail: a value was just removed if the window was full.
        let _ = self.values.push_back(loglik);
        self.add(loglik);
        if self.evictions >= N {
            self.recompute();
        }
        Ok(())
    }

    /// The mean of the held values, `None` when empty.
    pub fn mean(&self) -> Option<f64> {
        let n = self.values.len();
        (n > 0).then(|| (self.sum + self.compensation) / n as f64)
    }

    /// Number of values held (≤ N).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether no value is held.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Whether N values are held.
    pub fn is_full(&self) -> bool {
        self.values.is_full()
    }

    /// Forgets every value.
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    fn add(&mut self, v: f64) {
        let t = self.sum + v;
        self.compensation += if self.sum.abs() >= v.abs() {
            (self.sum - t) + v
        } else {
            (v - t) + self.sum
        };
        self.sum = t;
    }

    fn recompute(&mut self) {
        self.sum = 0.0;
        self.compensation = 0.0;
        self.evictions = 0;
        let values = self.values.clone();
        values.iter().for_each(|&v| self.add(v));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_of_the_last_n() {
        let mut w = LoglikWindow::<3>::new();
        assert_eq!(w.mean(), None);
        for v in [1.0, 2.0, 3.0, 10.0] {
            w.push(v).unwrap();
        }
        assert_eq!(w.len(), 3);
        assert_eq!(w.mean(), Some(5.0));
        assert_eq!(w.push(f64::NAN), Err(GmmError::NonFinite));
        assert_eq!(w.mean(), Some(5.0));
    }

    #[test]
    fn no_drift_after_huge_values_pass_through() {
        let mut w = LoglikWindow::<4>::new();
        for i in 0..10_000 {
            w.push(if i % 7 == 0 {
                -1.0e6 - 0.123 * i as f64
            } else {
                100.0 + 1e-3 * i as f64
            })
            .unwrap();
        }
        for v in [100.1, 100.2, 100.3, 100.4] {
            w.push(v).unwrap();
        }
        let exact = (100.1 + 100.2 + 100.3 + 100.4) / 4.0;
        assert!((w.mean().unwrap() - exact).abs() < 1e-12);
    }
}
