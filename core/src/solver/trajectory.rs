//! `Trajectory`: states `x_0 … x_T` and controls `u_0 … u_{T−1}` of a horizon `T` up to a
//! capacity `H`.

use nalgebra::SVector;

use crate::ocp::InvalidHorizon;

/// A state–control trajectory of `T` running nodes and a terminal state, `1 ≤ T ≤ H`: the
/// arrays hold the capacity `H`, the first `T` entries are the trajectory ([`xs`](Self::xs),
/// [`us`](Self::us)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory<const NX: usize, const NU: usize, const H: usize> {
    /// States `x_0 … x_{T−1}` of the running nodes, then unused entries.
    pub(super) xs: [SVector<f64, NX>; H],
    /// Terminal state `x_T`.
    pub x_terminal: SVector<f64, NX>,
    /// Controls `u_0 … u_{T−1}`, then unused entries.
    pub(super) us: [SVector<f64, NU>; H],
    /// `T`, `1 ≤ T ≤ H`.
    pub(super) horizon: usize,
}

impl<const NX: usize, const NU: usize, const H: usize> Trajectory<NX, NU, H> {
    /// Every state `x`, every control `u` (e.g. the robot at rest under gravity compensation),
    /// over the whole capacity (`T = H`); `const`.
    pub const fn constant(x: SVector<f64, NX>, u: SVector<f64, NU>) -> Self {
        const { assert!(H > 0, "a trajectory needs at least one running node") };
        Trajectory {
            xs: [x; H],
            x_terminal: x,
            us: [u; H],
            horizon: H,
        }
    }

    /// [`constant`](Self::constant) over `horizon` nodes; `Err` unless `1 ≤ horizon ≤ H`.
    pub const fn constant_over(
        horizon: usize,
        x: SVector<f64, NX>,
        u: SVector<f64, NU>,
    ) -> Result<Self, InvalidHorizon> {
        match InvalidHorizon::check(horizon, H) {
            Ok(horizon) => Ok(Trajectory {
                horizon,
                ..Self::constant(x, u)
            }),
            Err(e) => Err(e),
        }
    }

    /// The horizon `T` (running nodes).
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// States `x_0 … x_{T−1}` of the running nodes.
    pub fn xs(&self) -> &[SVector<f64, NX>] {
        &self.xs[..self.horizon]
    }

    /// The states of the running nodes, to edit a guess.
    pub fn xs_mut(&mut self) -> &mut [SVector<f64, NX>] {
        &mut self.xs[..self.horizon]
    }

    /// Controls `u_0 … u_{T−1}`.
    pub fn us(&self) -> &[SVector<f64, NU>] {
        &self.us[..self.horizon]
    }

    /// The controls, to edit a guess.
    pub fn us_mut(&mut self) -> &mut [SVector<f64, NU>] {
        &mut self.us[..self.horizon]
    }

    /// State `x_t` for `t ≤ T`, `None` beyond the horizon.
    pub fn state(&self, t: usize) -> Option<&SVector<f64, NX>> {
        if t == self.horizon {
            Some(&self.x_terminal)
        } else {
            self.xs().get(t)
        }
    }

    /// Whether every entry of the horizon is finite.
    pub fn is_finite(&self) -> bool {
        self.xs()
            .iter()
            .chain(core::iter::once(&self.x_terminal))
            .all(|x| x.iter().all(|v| v.is_finite()))
            && self.us().iter().all(|u| u.iter().all(|v| v.is_finite()))
    }

    /// Receding-horizon warm start: drops the first node and repeats the last one
    /// (`x_t ← x_{t+1}`, `u_t ← u_{t+1}`; the terminal state and the last control stay).
    pub fn shift(&mut self) {
        if let Some(&u_last) = self.us().last() {
            self.shift_with(u_last, self.x_terminal);
        }
    }

    /// Receding-horizon warm start with a new last node: drops the first node
    /// (`x_t ← x_{t+1}`, `u_t ← u_{t+1}`), so the old terminal state becomes the last running
    /// state, which gets the control `u_last`; the new terminal state is `x_terminal`.
    pub fn shift_with(&mut self, u_last: SVector<f64, NU>, x_terminal: SVector<f64, NX>) {
        // 1 ≤ T ≤ H: the ranges and the last index are within the arrays.
        let t = self.horizon;
        self.xs.copy_within(1..t, 0);
        self.xs[t - 1] = self.x_terminal;
        self.us.copy_within(1..t, 0);
        self.us[t - 1] = u_last;
        self.x_terminal = x_terminal;
    }

    /// Copies the horizon's entries of `other` (`self` takes its horizon).
    pub(super) fn copy_from(&mut self, other: &Self) {
        let t = other.horizon;
        self.xs[..t].copy_from_slice(other.xs());
        self.us[..t].copy_from_slice(other.us());
        self.x_terminal = other.x_terminal;
        self.horizon = t;
    }
}
