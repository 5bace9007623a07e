//! `Problem`: a shooting problem of horizon `T` up to a capacity `H` — the first `T` of `H`
//! running nodes, a terminal node and the initial state `x0` (Crocoddyl's `ShootingProblem`),
//! with the models' scratch beside them.

use nalgebra::SVector;

use super::action::{ActionModel, TerminalModel};

/// Why a problem is not well posed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemError {
    /// The initial state has a NaN or infinite entry.
    NonFiniteInitialState,
    /// A running node's control bounds have `lower > upper` or a NaN.
    InvalidControlBounds {
        /// The offending node.
        node: usize,
    },
    /// The horizon is 0 or more than the capacity.
    Horizon(InvalidHorizon),
}

/// A horizon of 0 nodes or of more than the capacity `H` the workspaces are sized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidHorizon {
    /// The horizon asked for (running nodes).
    pub horizon: usize,
    /// The capacity (the const generic `H`).
    pub capacity: usize,
}

impl InvalidHorizon {
    /// `Ok(horizon)` if `1 ≤ horizon ≤ capacity`.
    pub const fn check(horizon: usize, capacity: usize) -> Result<usize, Self> {
        if horizon == 0 || horizon > capacity {
            Err(InvalidHorizon { horizon, capacity })
        } else {
            Ok(horizon)
        }
    }
}

impl core::fmt::Display for InvalidHorizon {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "horizon {} is not in 1..={} (the capacity)",
            self.horizon, self.capacity
        )
    }
}

impl core::fmt::Display for ProblemError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ProblemError::NonFiniteInitialState => {
                f.write_str("the initial state has a non-finite entry")
            }
            ProblemError::InvalidControlBounds { node } => {
                write!(
                    f,
                    "control bounds of node {node} have lower > upper or a NaN"
                )
            }
            ProblemError::Horizon(e) => e.fmt(f),
        }
    }
}

/// A shooting problem: `x0`, running nodes `0 … T−1` and a terminal node `T`, for a horizon
/// `T` chosen at run time, `1 ≤ T ≤ H` ([`set_horizon`](Self::set_horizon)).
///
/// The capacity `H` sizes the arrays (the `heapless` pattern: capacity in the type, length at
/// run time); the problem holds `H` running nodes, of which the first `T` are the problem and
/// the rest wait unused ([`running`](Self::running) shows the first `T`). Each node carries
/// its own model, so references may vary along the horizon; the scratch of every model is
/// created once here and reused by every solve.
pub struct Problem<M, T, const NX: usize, const NU: usize, const H: usize>
where
    M: ActionModel<NX, NU>,
    T: TerminalModel<NX>,
{
    x0: SVector<f64, NX>,
    pub(crate) running: [M; H],
    pub(crate) terminal: T,
    pub(crate) running_data: [M::Data; H],
    pub(crate) terminal_data: T::Data,
    horizon: usize,
}

impl<M, T, const NX: usize, const NU: usize, const H: usize> Problem<M, T, NX, NU, H>
where
    M: ActionModel<NX, NU>,
    T: TerminalModel<NX>,
{
    const NONEMPTY: () = assert!(H > 0, "a shooting problem needs at least one running node");

    /// A problem from its initial state and nodes, over the whole capacity (`T = H`); checks
    /// `x0` and the control bounds.
    pub fn new(x0: SVector<f64, NX>, running: [M; H], terminal: T) -> Result<Self, ProblemError> {
        let running_data = core::array::from_fn(|t| running[t].create_data());
        let terminal_data = terminal.create_data();
        let problem = Self::from_parts(x0, running, terminal, running_data, terminal_data);
        problem.validate()?;
        Ok(problem)
    }

    /// A problem from its initial state, nodes and the nodes' scratch (as
    /// [`create_data`](ActionModel::create_data) makes it), over the whole capacity
    /// (`T = H`), unchecked: `const`, so that a
    /// problem can be built at compile time (a `static` on a microcontroller). Every solve
    /// [`validate`](Self::validate)s the problem first.
    pub const fn from_parts(
        x0: SVector<f64, NX>,
        running: [M; H],
        terminal: T,
        running_data: [M::Data; H],
        terminal_data: T::Data,
    ) -> Self {
        let () = Self::NONEMPTY;
        Problem {
            x0,
            running,
            terminal,
            running_data,
            terminal_data,
            horizon: H,
        }
    }

    /// The horizon `T` (running nodes).
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// Sets the horizon to `T = horizon` running nodes; `Err` (the problem unchanged) unless
    /// `1 ≤ T ≤ H`. The nodes `T … H−1` are kept as they are and join the problem again when
    /// the horizon grows.
    pub fn set_horizon(&mut self, horizon: usize) -> Result<(), ProblemError> {
        self.horizon = InvalidHorizon::check(horizon, H).map_err(ProblemError::Horizon)?;
        Ok(())
    }

    /// Checks that `x0` is finite and that the control bounds of the horizon's nodes are
    /// ordered.
    pub fn validate(&self) -> Result<(), ProblemError> {
        if !self.x0.iter().all(|v| v.is_finite()) {
            return Err(ProblemError::NonFiniteInitialState);
        }
        for (node, m) in self.running().iter().enumerate() {
            if let Some(b) = m.control_bounds()
                && !b.is_valid()
            {
                return Err(ProblemError::InvalidControlBounds { node });
            }
        }
        Ok(())
    }

    /// The initial state.
    pub fn x0(&self) -> &SVector<f64, NX> {
        &self.x0
    }

    /// Replaces the initial state (e.g. the measured state of the next control tick).
    pub fn set_x0(&mut self, x0: SVector<f64, NX>) -> Result<(), ProblemError> {
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(ProblemError::NonFiniteInitialState);
        }
        self.x0 = x0;
        Ok(())
    }

    /// The running nodes of the horizon, `0 … T−1`.
    pub fn running(&self) -> &[M] {
        &self.running[..self.horizon]
    }

    /// The running nodes of the horizon, to update references (e.g. a moving target) between
    /// solves.
    pub fn running_mut(&mut self) -> &mut [M] {
        &mut self.running[..self.horizon]
    }

    /// The terminal node.
    pub fn terminal(&self) -> &T {
        &self.terminal
    }

    /// The terminal node, to update its reference between solves.
    pub fn terminal_mut(&mut self) -> &mut T {
        &mut self.terminal
    }
}
