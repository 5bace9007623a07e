//! The paper's environment tables as data: Table I (the training variations, simulation rows),
//! experiment 1's three environments (section III-A) and Table II (the unseen environments of
//! experiment 2, section III-B).
//!
//! Units are the paper's: mass `m` in kg, damping `b` in kg/s, stiffness `κ` in kg/s², the
//! friction coefficient `μ` dimensionless. The door's `b` and `κ` act on the hinge angle, so
//! the plant reads them per radian (N·m·s/rad and N·m/rad; see
//! [`Environment::Door`](crate::plant::Environment::Door)).
//!
//! ```
//! use gmlmpc_sim::experiment::tables::{TABLE_I, TABLE_II_DOOR};
//! use gmlmpc_sim::tasks::TaskKind;
//!
//! let door: Vec<_> = TABLE_I.iter().filter(|row| row.task == TaskKind::Door).collect();
//! assert_eq!(door.len(), 2); // without and with floor friction
//! assert_eq!(door[0].variations().count(), 2 * 4 * 4);
//! assert_eq!(TABLE_II_DOOR[0].params.mass, 42.0);
//! ```

use serde::{Deserialize, Serialize};

use crate::plant::Environment;
use crate::tasks::TaskKind;

/// One environment in the paper's parameters and units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvParams {
    /// Mass `m` of the payload, cube or door leaf (kg).
    #[serde(rename = "m")]
    pub mass: f64,
    /// Floor friction coefficient `μ`.
    pub mu: f64,
    /// Damping `b` (kg/s; the door's hinge).
    #[serde(rename = "b")]
    pub damping: f64,
    /// Stiffness `κ` (kg/s²; the door's hinge).
    #[serde(rename = "kappa")]
    pub stiffness: f64,
}

impl EnvParams {
    /// A payload or cube of `mass` on a floor of friction `mu`, with no damping or stiffness.
    pub const fn mass_mu(mass: f64, mu: f64) -> Self {
        EnvParams {
            mass,
            mu,
            damping: 0.0,
            stiffness: 0.0,
        }
    }

    /// A door leaf of `mass` with hinge damping `damping`, spring `stiffness` and floor
    /// friction `mu`.
    pub const fn door(mass: f64, damping: f64, stiffness: f64, mu: f64) -> Self {
        EnvParams {
            mass,
            mu,
            damping,
            stiffness,
        }
    }
}

/// The mass the plant simulates for Table I's zero-mass door ("the reference behavior"), whose
/// hinge still has its damping and spring, and which the plant cannot integrate massless (kg).
/// 0.5 kg keeps the stiff coupling of [`Coupling`](crate::plant::Coupling) inside the
/// stability region of the plant's step: the door's effective mass at the handle,
/// `m (W²/3 + T²/12) / r²` ≈ 0.2 kg, gives `d·dt/m` ≈ 1.5 < 2.
pub const REFERENCE_MASS: f64 = 0.5;

impl EnvParams {
    /// The plant's environment for `task` with these parameters. A zero-mass payload or cube
    /// is none (the robot alone), a zero-mass door one of [`REFERENCE_MASS`].
    pub fn environment(&self, task: TaskKind) -> Environment {
        match task {
            TaskKind::Carry | TaskKind::Push if self.mass == 0.0 => Environment::None,
            TaskKind::Carry => Environment::Payload { mass: self.mass },
            TaskKind::Push => Environment::Cube {
                mass: self.mass,
                mu: self.mu,
            },
            TaskKind::Door => Environment::Door {
                mass: if self.mass > 0.0 {
                    self.mass
                } else {
                    REFERENCE_MASS
                },
                damping: self.damping,
                stiffness: self.stiffness,
                mu: self.mu,
            },
        }
    }
}

impl std::fmt::Display for EnvParams {
    /// The paper's notation, e.g. `m=5 b=2.5 κ=12 μ=0`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "m={} b={} κ={} μ={}",
            self.mass, self.damping, self.stiffness, self.mu
        )
    }
}

/// One row of Table I: the sets of values whose Cartesian product a task is trained on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainingRow {
    /// The row's label in the table.
    pub label: &'static str,
    /// The task the row trains.
    pub task: TaskKind,
    /// Damping values `b` (kg/s).
    pub damping: &'static [f64],
    /// Stiffness values `κ` (kg/s²).
    pub stiffness: &'static [f64],
    /// Mass values `m` (kg).
    pub mass: &'static [f64],
    /// Friction coefficients `μ`.
    pub mu: &'static [f64],
}

impl TrainingRow {
    /// Every combination of the row's values (the Cartesian product, `b` slowest and `μ`
    /// fastest, as the table's columns read).
    pub fn variations(&self) -> impl Iterator<Item = EnvParams> + '_ {
        self.damping.iter().flat_map(move |&damping| {
            self.stiffness.iter().flat_map(move |&stiffness| {
                self.mass.iter().flat_map(move |&mass| {
                    self.mu.iter().map(move |&mu| EnvParams {
                        mass,
                        mu,
                        damping,
                        stiffness,
                    })
                })
            })
        })
    }
}

/// Table I, simulation rows: the variations of the environment parameters used for training
/// gmL-MPC and lgmmMPC. "The zero mass case represents the reference behavior for each task."
pub const TABLE_I: [TrainingRow; 4] = [
    TrainingRow {
        label: "Carrying",
        task: TaskKind::Carry,
        damping: &[0.0],
        stiffness: &[0.0],
        mass: &[0.0, 1.0, 3.0, 6.0],
        mu: &[0.0],
    },
    TrainingRow {
        label: "Push/Pull",
        task: TaskKind::Push,
        damping: &[0.0],
        stiffness: &[0.0],
        mass: &[0.0, 1.0, 3.0, 6.0],
        mu: &[0.2, 0.4, 0.6, 0.8, 1.0],
    },
    TrainingRow {
        label: "Door Opening",
        task: TaskKind::Door,
        damping: &[2.0, 10.0],
        stiffness: &[0.0, 3.0, 9.0, 15.0],
        mass: &[0.0, 1.0, 3.0, 6.0],
        mu: &[0.0],
    },
    TrainingRow {
        label: "Door Opening w/ friction",
        task: TaskKind::Door,
        damping: &[2.0, 10.0],
        stiffness: &[0.0, 3.0, 9.0, 15.0],
        mass: &[0.0, 10.0, 30.0, 50.0],
        mu: &[1.0],
    },
];

/// One named test environment of a task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestEnvironment {
    /// The environment's name (`E1` … `E5` in Table II; the task's name in experiment 1).
    pub name: &'static str,
    /// The task performed in it.
    pub task: TaskKind,
    /// Its parameters, unknown to the controller.
    pub params: EnvParams,
}

/// Experiment 1 (section III-A, Fig. 3): carry a 12 kg cube; push a 12 kg cube on a floor with
/// μ = 0.5; open a frictionless door with m = 5 kg, b = 2.5 kg/s, κ = 12 kg/s².
pub const EXP1: [TestEnvironment; 3] = [
    TestEnvironment {
        name: "carry",
        task: TaskKind::Carry,
        params: EnvParams::mass_mu(12.0, 0.0),
    },
    TestEnvironment {
        name: "push",
        task: TaskKind::Push,
        params: EnvParams::mass_mu(12.0, 0.5),
    },
    TestEnvironment {
        name: "door",
        task: TaskKind::Door,
        params: EnvParams::door(5.0, 2.5, 12.0, 0.0),
    },
];

/// Table II, push row: the five unseen push environments of experiment 2.
pub const TABLE_II_PUSH: [TestEnvironment; 5] = [
    push("E1", 17.0, 0.25),
    push("E2", 8.0, 0.37),
    push("E3", 12.0, 0.52),
    push("E4", 10.0, 0.7),
    push("E5", 5.0, 0.9),
];

/// Table II, door row: the five unseen door environments of experiment 2 (all with floor
/// friction μ = 1).
pub const TABLE_II_DOOR: [TestEnvironment; 5] = [
    door("E1", 42.0, 3.0, 2.0),
    door("E2", 33.0, 6.0, 5.0),
    door("E3", 25.0, 8.0, 7.0),
    door("E4", 20.0, 9.0, 12.0),
    door("E5", 15.0, 11.0, 14.0),
];

const fn push(name: &'static str, mass: f64, mu: f64) -> TestEnvironment {
    TestEnvironment {
        name,
        task: TaskKind::Push,
        params: EnvParams::mass_mu(mass, mu),
    }
}

const fn door(name: &'static str, mass: f64, damping: f64, stiffness: f64) -> TestEnvironment {
    TestEnvironment {
        name,
        task: TaskKind::Door,
        params: EnvParams::door(mass, damping, stiffness, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table I's rows against the paper's text: four mass values per row, five friction values
    /// for push/pull, two dampings and four stiffnesses for the door rows; the zero mass case
    /// ("the reference behavior") in every row.
    #[test]
    fn table_i_counts_match_the_paper() {
        let count = |label: &str| {
            TABLE_I
                .iter()
                .find(|row| row.label == label)
                .map(|row| row.variations().count())
        };
        assert_eq!(count("Carrying"), Some(4));
        assert_eq!(count("Push/Pull"), Some(4 * 5));
        assert_eq!(count("Door Opening"), Some(2 * 4 * 4));
        assert_eq!(count("Door Opening w/ friction"), Some(2 * 4 * 4));
        assert!(TABLE_I.iter().all(|row| row.mass.contains(&0.0)));
        let per_task = |task| {
            TABLE_I
                .iter()
                .filter(|row| row.task == task)
                .map(|row| row.variations().count())
                .sum::<usize>()
        };
        assert_eq!(
            TaskKind::ALL.map(per_task),
            [4, 20, 64],
            "carry, push, door variations"
        );
    }

    #[test]
    fn variations_are_distinct_and_in_column_order() {
        let row = &TABLE_I[3];
        let all: Vec<EnvParams> = row.variations().collect();
        for (n, a) in all.iter().enumerate() {
            assert!(all[..n].iter().all(|b| b != a), "{a} repeated");
        }
        assert_eq!(all[0], EnvParams::door(0.0, 2.0, 0.0, 1.0));
        assert_eq!(all[1], EnvParams::door(10.0, 2.0, 0.0, 1.0));
        assert_eq!(all[31], EnvParams::door(50.0, 10.0, 15.0, 1.0));
    }

    /// Experiment 1 and Table II against the paper's text: three tasks, each adding one unknown;
    /// five push and five door environments, every door with μ = 1, none of them a training
    /// variation (they are unseen).
    #[test]
    fn test_environments_match_the_paper() {
        assert_eq!(EXP1.map(|e| e.task), TaskKind::ALL);
        assert_eq!(EXP1[0].params, EnvParams::mass_mu(12.0, 0.0));
        assert_eq!(EXP1[1].params, EnvParams::mass_mu(12.0, 0.5));
        assert_eq!(EXP1[2].params, EnvParams::door(5.0, 2.5, 12.0, 0.0));
        assert_eq!(
            TABLE_II_PUSH.map(|e| e.name),
            ["E1", "E2", "E3", "E4", "E5"]
        );
        assert_eq!(TABLE_II_DOOR.map(|e| e.name), TABLE_II_PUSH.map(|e| e.name));
        assert!(TABLE_II_PUSH.iter().all(|e| e.task == TaskKind::Push));
        assert!(
            TABLE_II_DOOR
                .iter()
                .all(|e| e.task == TaskKind::Door && e.params.mu == 1.0)
        );
        let trained: Vec<EnvParams> = TABLE_I.iter().flat_map(|r| r.variations()).collect();
        for e in EXP1.iter().chain(&TABLE_II_PUSH).chain(&TABLE_II_DOOR) {
            assert!(
                !trained.contains(&e.params),
                "{} {} was trained on",
                e.task,
                e.params
            );
        }
    }

    #[test]
    fn env_params_serialise_with_the_papers_symbols() {
        let json = serde_json::to_value(EXP1[2].params).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"m": 5.0, "mu": 0.0, "b": 2.5, "kappa": 12.0})
        );
        assert_eq!(EXP1[2].params.to_string(), "m=5 b=2.5 κ=12 μ=0");
    }
}
