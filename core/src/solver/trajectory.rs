//! `Trajectory`: states `x_0 … x_H` and controls `u_0 … u_{H−1}` of a horizon `H`.

use nalgebra::SVector;

/// A state–control trajectory of `H` running nodes and a terminal state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory<const NX: usize, const NU: usize, const H: usize> {
    /// States `x_0 … x_{H−1}` of the running nodes.
    pub xs: [SVector<f64, NX>; H],
    /// Terminal state `x_H`.
    pub x_terminal: SVector<f64, NX>,
    /// Controls `u_0 … u_{H−1}`.
    pub us: [SVector<f64, NU>; H],
}

impl<const NX: usize, const NU: usize, const H: usize> Trajectory<NX, NU, H> {
    /// Every state `x`, every control `u` (e.g. the robot at rest under gravity compensation);
    /// `const`.
    pub const fn constant(x: SVector<f64, NX>, u: SVector<f64, NU>) -> Self {
        Trajectory {
            xs: [x; H],
            x_terminal: x,
            us: [u; H],
        }
    }

    /// State `x_t` for `t ≤ H`, `None` beyond the horizon.
    pub fn state(&self, t: usize) -> Option<&SVector<f64, NX>> {
        if t == H {
            Some(&self.x_terminal)
        } else {
            self.xs.get(t)
        }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.xs
            .iter()
            .chain(core::iter::once(&self.x_terminal))
            .all(|x| x.iter().all(|v| v.is_finite()))
            && self.us.iter().all(|u| u.iter().all(|v| v.is_finite()))
    }

    /// Receding-horizon warm start: drops the first node and repeats the last one
    /// (`x_t ← x_{t+1}`, `u_t ← u_{t+1}`; the terminal state and the last control stay).
    pub fn shift(&mut self) {
        if let Some(&u_last) = self.us.last() {
            self.shift_with(u_last, self.x_terminal);
        }
    }

    /// Receding-horizon warm start with a new last node: drops the first node
    /// (`x_t ← x_{t+1}`, `u_t ← u_{t+1}`), so the old terminal state becomes the last running
    /// state, which gets the control `u_last`; the new terminal state is `x_terminal`.
    pub fn shift_with(&mut self, u_last: SVector<f64, NU>, x_terminal: SVector<f64, NX>) {
        if H == 0 {
            return;
        }
        self.xs.copy_within(1.., 0);
        self.xs[H - 1] = self.x_terminal;
        self.us.copy_within(1.., 0);
        self.us[H - 1] = u_last;
        self.x_terminal = x_terminal;
    }
}
