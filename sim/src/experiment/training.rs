//! Which task models Table I trains, and which of them each experiment's controllers get.
//!
//! gmL-MPC weighs damping and stiffness over its task models by eq. (7), so a model stands for
//! one known `(b, κ)`: each door row of Table I splits into one model per `(b, κ)` pair
//! (`door_b2_k0` …, and `doorf_b2_k0` … for the door with floor friction), trained over its
//! masses. The push row splits into one model per floor (`push_mu0.2` …), trained over its
//! masses, so that selection picks the most similar floor (the task weights of Fig. 4);
//! carrying is one model over its masses.
//!
//! Experiment 1 gets the models of carrying, pushing and the frictionless door; experiment 2
//! the push models for its push environments and the door-with-friction models for its doors
//! ("the models are trained only for the corresponding task"). lgmmMPC's single mixture
//! ([`single`]) is the all-task one in experiment 1 and the respective task's in experiment 2.
//!
//! ```
//! use gmlmpc_sim::experiment::Experiment;
//! use gmlmpc_sim::experiment::training::{bank, models};
//! use gmlmpc_sim::tasks::TaskKind;
//!
//! let all = models();
//! assert_eq!(all.len(), 1 + 5 + 8 + 8);
//! assert_eq!(all[1].name, "push_mu0.2");
//! assert_eq!(bank(Experiment::Exp1, TaskKind::Door).len(), 14);
//! assert!(bank(Experiment::Exp2, TaskKind::Door).iter().all(|m| m.starts_with("doorf_")));
//! ```

use std::sync::OnceLock;

use gmlmpc_codegen::bank_toml::{BankToml, Recipe, TaskSource};
use gmlmpc_core::adapt::Bounds;

use super::Experiment;
use super::collect::RESIDUAL_ALPHAS;
use super::tables::{EnvParams, TABLE_I};
use crate::plant::PlantConfig;
use crate::tasks::{Robot, Task, TaskKind};

/// One task model: its name (the `task` of its mixture files), its task, and the Table I
/// variations it is trained on.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// The model's name, e.g. `carry`, `push_mu0.4`, `door_b10_k3`, `doorf_b2_k15`.
    pub name: String,
    /// The task whose runs train it.
    pub task: TaskKind,
    /// The environments of those runs.
    pub variations: Vec<EnvParams>,
}

/// Every task model of Table I's simulation rows, in the table's order (see the module docs).
pub fn models() -> Vec<ModelSpec> {
    let mut out: Vec<ModelSpec> = Vec::new();
    for (row_index, row) in TABLE_I.iter().enumerate() {
        let friction = TABLE_I[..row_index].iter().any(|r| r.task == row.task);
        for v in row.variations() {
            let name = match row.task {
                TaskKind::Carry => "carry".to_string(),
                TaskKind::Push => format!("push_mu{}", v.mu),
                TaskKind::Door => format!(
                    "{}_b{}_k{}",
                    if friction { "doorf" } else { "door" },
                    v.damping,
                    v.stiffness
                ),
            };
            match out.iter_mut().find(|m| m.name == name) {
                Some(m) => m.variations.push(v),
                None => out.push(ModelSpec {
                    name,
                    task: row.task,
                    variations: vec![v],
                }),
            }
        }
    }
    out
}

/// The single mixture lgmmMPC gets in `experiment` for a run of `task` (the `task` of its
/// `single` file): `all`, over every task's data, in experiment 1; in experiment 2 the one
/// trained on the respective task only ("IgmmMPC is trained only for pushing or for door
/// opening"): `push`, or `doorf` for the door with floor friction (`carry` for a carry run).
pub fn single(experiment: Experiment, task: TaskKind) -> &'static str {
    match (experiment, task) {
        (Experiment::Exp1, _) => "all",
        (Experiment::Exp2, TaskKind::Carry) => "carry",
        (Experiment::Exp2, TaskKind::Push) => "push",
        (Experiment::Exp2, TaskKind::Door) => "doorf",
    }
}

/// The recipe of `robot`'s bank: the `[recipe]` of its `models/gmm/<robot>/bank.toml` (the
/// file committed with this source, which core's build has checked).
pub fn recipe(robot: Robot) -> &'static Recipe {
    static IIWA14: OnceLock<BankToml> = OnceLock::new();
    static PANDA: OnceLock<BankToml> = OnceLock::new();
    let (cell, text) = match robot {
        Robot::MobileIiwa14 => (
            &IIWA14,
            include_str!("../../../models/gmm/mobile_iiwa14/bank.toml"),
        ),
        Robot::MobilePanda => (
            &PANDA,
            include_str!("../../../models/gmm/mobile_panda/bank.toml"),
        ),
    };
    let bank = cell.get_or_init(|| {
        BankToml::parse(text, robot.name()).unwrap_or_else(|e| panic!("the baked bank.toml: {e}"))
    });
    &bank.recipe
}

/// The task models of `robot`, from its bank's [`recipe`]: [`models`] (Table I's rows) on
/// the iiwa14; on the Panda its `[[recipe.task]]` list, `carry` and `pull_mu<μ>` (the push
/// task, backwards), each over its masses on its floor.
pub fn models_for(robot: Robot) -> Vec<ModelSpec> {
    let recipe = recipe(robot);
    match recipe.tasks {
        TaskSource::TableI => models(),
        TaskSource::Listed => recipe
            .task
            .iter()
            .map(|t| ModelSpec {
                name: t.name.clone(),
                task: t
                    .task
                    .parse()
                    .unwrap_or_else(|e| panic!("bank.toml: recipe.task: {e}")),
                variations: t
                    .masses
                    .iter()
                    .map(|&m| EnvParams::mass_mu(m, t.mu))
                    .collect(),
            })
            .collect(),
    }
}

/// The names of the models the controllers get in `experiment` for a run of `task`.
pub fn bank(experiment: Experiment, task: TaskKind) -> Vec<String> {
    let keep = |name: &str| match experiment {
        Experiment::Exp1 => !name.starts_with("doorf_"),
        Experiment::Exp2 => match task {
            TaskKind::Push => name.starts_with("push_"),
            TaskKind::Door => name.starts_with("doorf_"),
            TaskKind::Carry => name == "carry",
        },
    };
    models()
        .into_iter()
        .map(|m| m.name)
        .filter(|n| keep(n))
        .collect()
}

/// The range of the environment the bank of `robot` was trained on, as [`Bounds`]: the largest
/// mass, inertia, damping, stiffness and |static force| of every task model's Table I
/// variations in the controller's terms ([`Task::truth`]), times, for a residual recipe, the
/// largest held fraction of the residual collection ([`RESIDUAL_ALPHAS`]: its runs visit
/// estimates up to that multiple of the truth), and a quarter more as margin. Computed once per
/// robot; the bank's profile bakes it (`[profile.monitor.trained]`, held equal by a test).
pub fn trained_range(robot: Robot) -> Bounds {
    static IIWA14: OnceLock<Bounds> = OnceLock::new();
    static PANDA: OnceLock<Bounds> = OnceLock::new();
    let cell = match robot {
        Robot::MobileIiwa14 => &IIWA14,
        Robot::MobilePanda => &PANDA,
    };
    *cell.get_or_init(|| range_of(robot))
}

fn range_of(robot: Robot) -> Bounds {
    let held = if recipe(robot).residual {
        RESIDUAL_ALPHAS.iter().copied().fold(1.0, f64::max)
    } else {
        1.0
    };
    let scale = held * 1.25;
    let mut max = [0.0_f64; 5];
    for spec in models_for(robot) {
        for v in &spec.variations {
            let task = Task::on_robot(
                robot,
                spec.task,
                v.environment(spec.task),
                robot.timing(spec.task),
                PlantConfig::default(),
            );
            let Ok(task) = task else { continue };
            let p = task.truth().params;
            let inertia = p.inertia.iter().copied().fold(0.0, f64::max);
            let force = p.static_force.iter().map(|f| f.abs()).fold(0.0, f64::max);
            for (m, x) in max
                .iter_mut()
                .zip([p.mass, inertia, p.damping, p.stiffness, force])
            {
                *m = m.max(x);
            }
        }
    }
    // A bound of zero (a parameter no variation has) would refuse every estimate: keep a floor.
    let bound = |x: f64| (x * scale).max(1e-3);
    Bounds {
        mass_max: bound(max[0]),
        inertia_max: bound(max[1]),
        damping_max: bound(max[2]),
        stiffness_max: bound(max[3]),
        static_force_max: bound(max[4]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variation_is_in_exactly_one_model() {
        let all = models();
        let total: usize = all.iter().map(|m| m.variations.len()).sum();
        let table: usize = TABLE_I.iter().map(|r| r.variations().count()).sum();
        assert_eq!(total, table);
        assert_eq!(total, 4 + 20 + 32 + 32);
        let by_name = |n: &str| all.iter().find(|m| m.name == n).unwrap();
        assert_eq!(by_name("carry").variations.len(), 4);
        assert_eq!(by_name("push_mu1").variations.len(), 4);
        let d = by_name("doorf_b10_k9");
        assert_eq!(d.variations.len(), 4);
        assert!(
            d.variations
                .iter()
                .all(|v| v.damping == 10.0 && v.stiffness == 9.0)
        );
        assert_eq!(d.variations[3].mass, 50.0);
        // One known (b, κ) per model: eq. (7) weighs them.
        for m in &all {
            let v0 = m.variations[0];
            assert!(
                m.variations
                    .iter()
                    .all(|v| (v.damping, v.stiffness, v.mu) == (v0.damping, v0.stiffness, v0.mu))
            );
        }
    }

    #[test]
    fn banks_hold_the_respective_tasks_only() {
        let exp1 = bank(Experiment::Exp1, TaskKind::Carry);
        assert_eq!(exp1.len(), 1 + 5 + 8);
        assert_eq!(exp1, bank(Experiment::Exp1, TaskKind::Push));
        assert_eq!(bank(Experiment::Exp2, TaskKind::Push).len(), 5);
        assert_eq!(bank(Experiment::Exp2, TaskKind::Door).len(), 8);
        assert!(
            bank(Experiment::Exp2, TaskKind::Push)
                .iter()
                .all(|n| n.starts_with("push_"))
        );
        assert!(exp1.len() <= gmlmpc_core::adapt::MAX_TASKS);
        // lgmmMPC's single mixture is trained on the same task as experiment 2's bank.
        for task in [TaskKind::Push, TaskKind::Door] {
            let models = bank(Experiment::Exp2, task);
            let single = single(Experiment::Exp2, task);
            assert!(
                models
                    .iter()
                    .all(|m| gmlmpc_core::adapt::task_of(m) == single)
            );
        }
        assert_eq!(single(Experiment::Exp1, TaskKind::Door), "all");
    }

    #[test]
    fn the_pandas_models_leave_its_hil_cases_unseen() {
        let panda = models_for(Robot::MobilePanda);
        let names: Vec<&str> = panda.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["carry", "pull_mu0.05", "pull_mu0.1"]);
        assert_eq!(panda[0].variations[0].mass, 0.0, "the zero-mass reference");
        let seen = |m: f64, mu: f64| {
            panda
                .iter()
                .flat_map(|s| &s.variations)
                .any(|v| v.mass == m && v.mu == mu)
        };
        assert!(!seen(1.23, 0.0) && !seen(15.0, 0.05));
        assert_eq!(models_for(Robot::MobileIiwa14), models());
    }

    /// The range each bank's profile bakes (`[profile.monitor.trained]` of its `bank.toml`, what
    /// the robot path's monitor checks) is the one its recipe's variations give.
    #[test]
    fn every_banks_baked_trained_range_is_its_recipes() {
        for robot in [Robot::MobileIiwa14, Robot::MobilePanda] {
            let b = trained_range(robot);
            assert_eq!(
                robot.profile().monitor.trained,
                Some(b),
                "models/gmm/{}/bank.toml's range is not its recipe's; it should read\n\
                 [profile.monitor.trained]\nmass_max = {:?}\ninertia_max = {:?}\n\
                 damping_max = {:?}\nstiffness_max = {:?}\nstatic_force_max = {:?}",
                robot.name(),
                b.mass_max,
                b.inertia_max,
                b.damping_max,
                b.stiffness_max,
                b.static_force_max,
            );
        }
    }
}
