//! Eq. (6)'s convergence rule: when to commit to a task, and when to change one's mind.
//!
//! Each tick the rule reads every task's eq. (6) score `S_g` (the windowed mean
//! log-likelihood, nats). The *leader* is the task of highest score and its *lead* the
//! log-likelihood ratio over the runner-up, `S_leader − S_second` (a runner-up at −∞, or none,
//! is an infinite lead). The rule is a sequential test on the lead:
//!
//! - **commit**: with no task selected, the leader is selected once it has led by at least
//!   [`Selection::margin`] for [`Selection::consecutive`] ticks in a row, with full windows;
//! - **switch**: with task `g` selected, another leader `h` replaces it once it has led by at
//!   least [`Switch::margin`] for [`Switch::consecutive`] ticks in a row, with full windows,
//!   while `g` itself scores below [`Switch::held_below`] — a held task that still explains
//!   the errors is kept, however well another explains them too (an adapted task's errors
//!   vanish, and vanishing errors are what every task's rest looks like) ([`Switch::NEVER`]:
//!   `g` is held, the paper's "performed until convergence to a specific task is achieved"; a
//!   selection is then only dropped by the estimator, when every model scores −∞).
//!
//! The margins are set from held-out episodes (`gmlmpc-sim calibrate`): the commit margin
//! above the largest lead a wrong task sustains for `consecutive` ticks on held-out standard
//! MPC episodes (before commitment the controller is standard MPC), the switch margin above
//! the largest lead a wrong task sustains for the switch's ticks on held-out episodes adapted
//! toward the right task.

use super::{Error, MAX_TASKS};

/// The rule that replaces a selected task (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    /// Lead over the runner-up a challenger needs on each tick (nats, ≥ 0; ∞: never).
    pub margin: f64,
    /// Consecutive ticks the challenger must lead so (≥ 1).
    pub consecutive: u32,
    /// Whether a switch restarts the estimate from standard MPC's (the estimate built under
    /// the replaced task is no estimate under the new one) or carries it over.
    pub restart: bool,
    /// The held task can be replaced only while its own score is below this (nats, not NaN;
    /// ∞: whatever it scores).
    pub held_below: f64,
}

impl Switch {
    /// A selected task is held.
    pub const NEVER: Self = Switch {
        margin: f64::INFINITY,
        consecutive: 1,
        restart: false,
        held_below: f64::INFINITY,
    };

    fn is_valid(&self) -> bool {
        self.consecutive > 0 && self.margin >= 0.0 && !self.held_below.is_nan()
    }
}

/// The convergence rule of the task selection (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    /// Consecutive ticks a task must lead before it is selected (≥ 1).
    pub consecutive: u32,
    /// Lead over the runner-up task's score required on each of those ticks (nats, finite,
    /// ≥ 0).
    pub margin: f64,
    /// Whether eq. (6) selects among *tasks* — the models grouped by
    /// [`TaskModel::task`](super::TaskModel::task), a task scoring its best model, eq. (8)
    /// from the selected task's most likely model each tick — or among the models themselves
    /// (`false`: every model is a task of its own, and eq. (8) uses the selected model).
    ///
    /// [`GmlMpcConfig::DEFAULT`](super::GmlMpcConfig::DEFAULT) selects models,
    /// [`GmlMpcConfig::RESIDUAL`](super::GmlMpcConfig::RESIDUAL) tasks. A bank with several
    /// near-identical variations of one task (the door's hinges) has no model that leads its
    /// siblings by the margin, so selecting models may never select that task; selecting
    /// tasks only asks the task to lead the others.
    pub by_task: bool,
    /// When a selected task is replaced.
    pub switch: Switch,
}

impl Selection {
    /// [`Error::InvalidConfig`] for a zero streak or a negative, NaN or infinite commit margin.
    pub fn validate(&self) -> Result<(), Error> {
        let commit = self.consecutive > 0 && self.margin.is_finite() && self.margin >= 0.0;
        if commit && self.switch.is_valid() {
            Ok(())
        } else {
            Err(Error::InvalidConfig)
        }
    }

    /// A switch with this rule's own margin and streak, carrying the estimate over: a selected
    /// task stays selected until another passes the commit test.
    pub const fn switch_as_commit(self) -> Switch {
        Switch {
            margin: self.margin,
            consecutive: self.consecutive,
            restart: false,
            held_below: f64::INFINITY,
        }
    }
}

/// What the rule did on a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transition {
    /// The selection is as it was.
    Stay,
    /// Task `g` (a group id) is selected, none was.
    Commit(usize),
    /// Task `to` replaced `from`.
    Switch {
        /// The task replaced.
        from: usize,
        /// The task selected.
        to: usize,
    },
}

/// The leader of `scores` and its lead over the runner-up (`None` when every score is −∞).
pub fn leader(scores: &[f64; MAX_TASKS]) -> Option<(usize, f64)> {
    let (mut best, mut best_s, mut second) = (0, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (g, &s) in scores.iter().enumerate() {
        if s > best_s {
            (best, best_s, second) = (g, s, best_s);
        } else if s > second {
            second = s;
        }
    }
    (best_s > f64::NEG_INFINITY).then_some((best, best_s - second))
}

/// The state of the rule: the selected task and the challenger's streak.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Selector {
    selected: Option<usize>,
    candidate: Option<usize>,
    streak: u32,
}

impl Selector {
    /// Nothing selected.
    pub const fn new() -> Self {
        Selector {
            selected: None,
            candidate: None,
            streak: 0,
        }
    }

    /// Task `g` selected, as after its commit.
    pub const fn holding(g: usize) -> Self {
        Selector {
            selected: Some(g),
            candidate: None,
            streak: 0,
        }
    }

    /// The selected task (a group id).
    pub const fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// Drops the selection (and the challenger's streak).
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// One tick of the rule on the tasks' scores (at their group ids, −∞ elsewhere); `ready(g)`
    /// when task `g`'s window is full.
    pub fn step(
        &mut self,
        rule: &Selection,
        scores: &[f64; MAX_TASKS],
        ready: impl Fn(usize) -> bool,
    ) -> Transition {
        let Some((best, lead)) = leader(scores) else {
            (self.candidate, self.streak) = (None, 0);
            return Transition::Stay;
        };
        let (margin, needed) = match self.selected {
            None => (rule.margin, rule.consecutive),
            Some(_) => (rule.switch.margin, rule.switch.consecutive),
        };
        let held_explains = self
            .selected
            .is_some_and(|g| scores[g] >= rule.switch.held_below);
        if !ready(best) || lead < margin || self.selected == Some(best) || held_explains {
            (self.candidate, self.streak) = (None, 0);
            return Transition::Stay;
        }
        if self.candidate == Some(best) {
            self.streak = self.streak.saturating_add(1);
        } else {
            (self.candidate, self.streak) = (Some(best), 1);
        }
        if self.streak < needed {
            return Transition::Stay;
        }
        let from = self.selected.replace(best);
        (self.candidate, self.streak) = (None, 0);
        match from {
            None => Transition::Commit(best),
            Some(from) => Transition::Switch { from, to: best },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULE: Selection = Selection {
        consecutive: 3,
        margin: 1.0,
        by_task: true,
        switch: Switch {
            margin: 4.0,
            consecutive: 5,
            restart: true,
            held_below: f64::INFINITY,
        },
    };

    fn scores(s: &[f64]) -> [f64; MAX_TASKS] {
        core::array::from_fn(|g| s.get(g).copied().unwrap_or(f64::NEG_INFINITY))
    }

    /// The transitions of `ticks` identical ticks.
    fn run(sel: &mut Selector, s: &[f64], ticks: usize) -> [Transition; 8] {
        let mut out = [Transition::Stay; 8];
        for t in out.iter_mut().take(ticks) {
            *t = sel.step(&RULE, &scores(s), |_| true);
        }
        out
    }

    #[test]
    fn the_leader_and_its_log_likelihood_ratio() {
        assert_eq!(leader(&scores(&[-3.0, -1.0, -2.5])), Some((1, 1.5)));
        assert_eq!(leader(&scores(&[-3.0])), Some((0, f64::INFINITY)));
        assert_eq!(leader(&scores(&[])), None);
    }

    #[test]
    fn commits_after_the_streak_at_the_margin_and_not_below_it() {
        let mut sel = Selector::new();
        // A lead of 0.9 < 1 nat: never.
        run(&mut sel, &[0.0, -0.9], 8);
        assert_eq!(sel.selected(), None);
        let t = run(&mut sel, &[0.0, -1.0], 3);
        assert_eq!(
            t[..3],
            [Transition::Stay, Transition::Stay, Transition::Commit(0)]
        );
        // Not before the windows are full.
        let mut sel = Selector::new();
        for _ in 0..5 {
            sel.step(&RULE, &scores(&[0.0, -2.0]), |_| false);
        }
        assert_eq!(sel.selected(), None);
    }

    #[test]
    fn switches_only_on_a_sustained_lead_above_the_switch_margin() {
        let mut sel = Selector::new();
        run(&mut sel, &[0.0, -2.0], 3);
        assert_eq!(sel.selected(), Some(0));
        // Task 1 leads by 3 < 4 nats: the commit margin, not the switch's.
        run(&mut sel, &[-3.0, 0.0], 8);
        assert_eq!(sel.selected(), Some(0));
        // By 4 nats for 4 ticks, then a tick below: the streak starts over.
        run(&mut sel, &[-4.0, 0.0], 4);
        run(&mut sel, &[-3.9, 0.0], 1);
        run(&mut sel, &[-4.0, 0.0], 4);
        assert_eq!(sel.selected(), Some(0));
        let t = run(&mut sel, &[-4.0, 0.0], 1);
        assert_eq!(t[0], Transition::Switch { from: 0, to: 1 });
        assert_eq!(sel.selected(), Some(1));
    }

    #[test]
    fn a_held_task_that_still_explains_the_errors_is_kept() {
        let rule = Selection {
            switch: Switch {
                held_below: 10.0,
                ..RULE.switch
            },
            ..RULE
        };
        let mut sel = Selector::new();
        for _ in 0..3 {
            sel.step(&rule, &scores(&[20.0, 0.0]), |_| true);
        }
        // Task 1 leads by 10 nats, but task 0 scores 20 ≥ 10: held however long.
        for _ in 0..100 {
            assert_eq!(
                sel.step(&rule, &scores(&[20.0, 30.0]), |_| true),
                Transition::Stay
            );
        }
        // Below 10, the lead sustained for the switch's ticks replaces it.
        let mut last = Transition::Stay;
        for _ in 0..RULE.switch.consecutive {
            last = sel.step(&rule, &scores(&[9.0, 30.0]), |_| true);
        }
        assert_eq!(last, Transition::Switch { from: 0, to: 1 });
    }

    #[test]
    fn a_held_task_is_never_switched() {
        let rule = Selection {
            switch: Switch::NEVER,
            ..RULE
        };
        let mut sel = Selector::new();
        for _ in 0..3 {
            sel.step(&rule, &scores(&[0.0, -2.0]), |_| true);
        }
        for _ in 0..100 {
            assert_eq!(
                sel.step(&rule, &scores(&[-1e9, 0.0]), |_| true),
                Transition::Stay
            );
        }
        assert_eq!(sel.selected(), Some(0));
    }

    #[test]
    fn bad_rules_are_refused() {
        assert!(RULE.validate().is_ok());
        let bad = [
            Selection {
                consecutive: 0,
                ..RULE
            },
            Selection {
                margin: f64::INFINITY,
                ..RULE
            },
            Selection {
                margin: -1.0,
                ..RULE
            },
            Selection {
                switch: Switch {
                    margin: f64::NAN,
                    ..RULE.switch
                },
                ..RULE
            },
            Selection {
                switch: Switch {
                    consecutive: 0,
                    ..RULE.switch
                },
                ..RULE
            },
            Selection {
                switch: Switch {
                    held_below: f64::NAN,
                    ..RULE.switch
                },
                ..RULE
            },
        ];
        for rule in bad {
            assert_eq!(rule.validate(), Err(Error::InvalidConfig), "{rule:?}");
        }
    }
}
