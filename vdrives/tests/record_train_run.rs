//! Training from the robot, end to end on the in-process bus: standard MPC carries five
//! payloads and pulls five carts on one floor, each run recorded (`gmlmpc run --record`'s
//! recorder, labelled with its task model and environment: two models, like two rows of
//! Table I); `models-gen train-bank --recordings` trains a bank on the ten recordings; the
//! bank's mixtures are built into the estimator (as the bake would) and gmL-MPC, run over the
//! bus on a payload and a cart it was not trained on, selects each task's own model.

mod common;

use std::path::{Path, PathBuf};

use common::serial;
use gmlmpc_adapter_linux::config::{Config, ControllerConfig};
use gmlmpc_adapter_linux::controller::CycleController;
use gmlmpc_adapter_linux::mpc::{Mpc, Source, TaskBank};
use gmlmpc_adapter_linux::reference::{Waypoints, load};
use gmlmpc_adapter_linux::run::Report;
use gmlmpc_codegen::gmm_file::{Factorised, GmmFile};
use gmlmpc_core::adapt::Task;
use gmlmpc_core::gmm::baked::{A_DIM, EX_DIM, KnownEnvironment, mobile_panda};
use gmlmpc_core::gmm::{Gmm, Gmr};
use gmlmpc_models_gen::gmm_fixture::{InverseForm, mixture_ref, regression_ref};
use gmlmpc_models_gen::train_bank::{TrainBankArgs, run as train_bank};
use gmlmpc_sim::plant::{Environment, PlantConfig};
use gmlmpc_sim::tasks::TaskKind;
use gmlmpc_vdrives::collect::{self, Episode, on_controller_stack, task_ticks};

/// The mixtures' components: one each, so the test builds them at a size known here.
const K: usize = 1;

const GML: &str = include_str!("../../configs/mobile_panda_gml.toml");

struct Case {
    model: &'static str,
    kind: TaskKind,
    reference: &'static str,
    metric: &'static str,
    /// The environments recorded, and the one run again (not among them).
    trained: [Environment; 5],
    unseen: Environment,
}

const fn cart(mass: f64) -> Environment {
    Environment::Cube { mass, mu: 0.05 }
}

const fn payload(mass: f64) -> Environment {
    Environment::Payload { mass }
}

const CASES: [Case; 2] = [
    Case {
        model: "carry",
        kind: TaskKind::Carry,
        reference: "mobile_panda_carry.csv",
        metric: "arm_position",
        trained: [
            payload(0.0),
            payload(1.5),
            payload(3.0),
            payload(4.5),
            payload(6.0),
        ],
        unseen: payload(2.0),
    },
    Case {
        model: "pull_mu0.05",
        kind: TaskKind::Push,
        reference: "mobile_panda_pull.csv",
        metric: "base_velocity",
        trained: [cart(5.0), cart(10.0), cart(20.0), cart(25.0), cart(30.0)],
        unseen: cart(15.0),
    },
];

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
}

/// The gml configuration following `case`'s reference.
fn config(case: &Case) -> Config {
    let text = GML
        .replacen(
            "heartbeat_timeout_ms = 20 ",
            "heartbeat_timeout_ms = 200 ",
            1,
        )
        .replacen("feedback_periods = 2 ", "feedback_periods = 10 ", 1)
        .replacen("\"arm_position\"", &format!("{:?}", case.metric), 1);
    let mut c = Config::from_toml(&text).unwrap();
    c.set_reference(&configs().join("references").join(case.reference))
        .unwrap();
    c
}

/// Runs `controller` over the bus for the task's length against `env`.
fn over_the_bus<C: CycleController<10>>(c: &Config, controller: C, env: Environment) -> Report {
    let _s = serial();
    collect::over_the_bus(c, controller, env, PlantConfig::default(), task_ticks(c)).unwrap()
}

fn waypoints(c: &Config) -> Waypoints {
    load(Path::new(c.reference().unwrap()), c.model().unwrap()).unwrap()
}

/// Records `case` in `environment` with standard MPC into `path`.
fn record(case: &Case, environment: Environment, path: &Path) {
    let c = config(case);
    let episode = Episode {
        kind: case.kind,
        model: case.model.into(),
        environment,
        plant: PlantConfig::default(),
    };
    let _s = serial();
    collect::record(
        &c,
        (&mobile_panda::PROFILE).into(),
        &episode,
        waypoints(&c),
        path,
    )
    .unwrap();
}

/// A trained bank's task models, built at run time as the bake builds them at compile time.
fn task_bank(out: &Path) -> TaskBank<Task<'static, EX_DIM, A_DIM>> {
    let mut tasks = Vec::new();
    for case in &CASES {
        let file = |role: &str| GmmFile::load(&out.join(format!("{}.{role}.json", case.model)));
        let (a, b) = (file("gmm_a").unwrap(), file("gmm_b").unwrap());
        let Factorised::Regression(r) = a.factorise().unwrap() else {
            panic!("GMM_A is a regression");
        };
        let Factorised::Mixture(g) = b.factorise().unwrap() else {
            panic!("GMM_B is a mixture");
        };
        let inverse = InverseForm::new(&r).unwrap();
        let gmr =
            Gmr::<EX_DIM, A_DIM, K>::from_regression_ref(&regression_ref(&r, &inverse).unwrap());
        let gmm = Gmm::<EX_DIM, K>::from_mixture_ref(&mixture_ref(&g).unwrap());
        tasks.push(Task {
            gmm_a: Box::leak(Box::new(gmr.unwrap())),
            gmm_b: Box::leak(Box::new(gmm.unwrap())),
            known: KnownEnvironment {
                damping: a.known.damping,
                stiffness: a.known.stiffness,
            },
            task: case.kind.name(),
        });
    }
    TaskBank {
        robot: "mobile_panda",
        tasks: Box::leak(tasks.into_boxed_slice()),
        names: CASES.iter().map(|c| c.model).collect(),
        profile: &mobile_panda::PROFILE,
    }
}

fn record_train_and_run() {
    let dir = std::env::temp_dir().join(format!("gmlmpc-record-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let models = dir.join("models");
    std::fs::create_dir_all(models.join("gmm/mobile_panda")).unwrap();
    let recipe =
        std::fs::read_to_string(configs().join("../models/gmm/mobile_panda/bank.toml")).unwrap();
    let k_line = |l: &str| l.split_whitespace().next() == Some("k");
    assert_eq!(recipe.lines().filter(|l| k_line(l)).count(), 1);
    let recipe: Vec<String> = recipe
        .lines()
        .map(|l| match k_line(l) {
            true => format!("k = \"{K}\""),
            false => l.to_string(),
        })
        .collect();
    let recipe = recipe.join("\n");
    std::fs::write(models.join("gmm/mobile_panda/bank.toml"), recipe).unwrap();
    let mut recordings = Vec::new();
    for case in &CASES {
        for (i, environment) in case.trained.iter().enumerate() {
            let path = dir.join(format!("{}-{i}.csv", case.model));
            record(case, *environment, &path);
            recordings.push(path);
        }
    }
    let out = dir.join("bank");
    train_bank(&TrainBankArgs {
        robot: "mobile_panda".into(),
        models,
        data: Some(dir.join("data")),
        no_collect: false,
        recordings,
        out: Some(out.clone()),
        sim: None,
    })
    .unwrap();
    let bank = task_bank(&out);
    for case in &CASES {
        let c = config(case);
        let ControllerConfig::Gml(g) = &c.controller else {
            panic!("gmL-MPC");
        };
        let source = Source::Path(waypoints(&c));
        let mpc = Mpc::gml(c.model().unwrap(), &bank, g, c.rate_hz, source).unwrap();
        let report = over_the_bus(&c, mpc, case.unseen);
        let estimate = report
            .controller
            .clone()
            .expect("gmL-MPC reports its estimate");
        println!("{}: {estimate}", case.model);
        assert_eq!(estimate.selected(), Some(case.model), "{estimate}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_recorded_run_trained_and_run_again_selects_its_own_task() {
    on_controller_stack(record_train_and_run);
}
