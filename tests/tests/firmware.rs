//! `gmlmpc-firmware` runs what the simulator runs: the mobile Panda's settings and bank, the
//! recording it replays is the one its command writes today, and on the host it commands,
//! tick for tick and bit for bit, the torques the simulator's closed loop commanded.

use std::sync::OnceLock;

use gmlmpc_core::gmm::baked::mobile_panda;
use gmlmpc_core::robots::MOBILE_PANDA;
use gmlmpc_core::solver::NoClock;
use gmlmpc_firmware::{BANK, COLUMNS, Firmware, GML, H, PERIOD, WINDOW, config, replay, run};
use gmlmpc_sim::closed_loop::{GML_WINDOW, MixtureBank, RunConfig};
use gmlmpc_sim::tasks::{Robot, TaskKind};
use gmlmpc_tests::firmware_replay::{COMMAND, PATH, Recording};

/// The recording, made once (a closed-loop run of 4 s).
fn recording() -> &'static Recording {
    static RECORDING: OnceLock<Recording> = OnceLock::new();
    RECORDING.get_or_init(|| Recording::new().expect("the Panda's closed loop runs"))
}

#[test]
fn the_firmware_has_the_simulators_panda_settings_and_bank() {
    let robot = Robot::MobilePanda;
    let sim = RunConfig::for_robot(robot, TaskKind::Push);
    assert_eq!(config(), sim.controller_config(&MOBILE_PANDA, COLUMNS));
    let bank = MixtureBank::baked_full_layout_for(robot).expect("the Panda's bank is baked");
    assert_eq!((GML, COLUMNS), (bank.gml, bank.columns));
    assert_eq!((H, PERIOD, WINDOW), (sim.horizon, sim.period, GML_WINDOW));
    let names = |b: &[gmlmpc_core::gmm::baked::TaskModels]| -> Vec<&str> {
        b.iter().map(|t| t.task).collect()
    };
    assert_eq!(names(BANK), names(mobile_panda::TASKS));
    assert!(!BANK.is_empty());
}

#[test]
fn the_committed_replay_is_what_its_command_writes() {
    let committed = std::fs::read_to_string(format!("{}/../{PATH}", env!("CARGO_MANIFEST_DIR")))
        .expect("the replay is committed");
    assert!(
        committed == recording().source(),
        "{PATH} is stale: regenerate it with `{COMMAND}`"
    );
}

#[test]
fn on_the_host_the_firmware_commands_the_simulators_torques_bit_for_bit() {
    let record = &recording().record;
    let mut fw = Box::new(Firmware::BLANK);
    let mut out = String::new();
    run(&mut fw, &mut out, &NoClock, false).expect("the replay runs");
    let ticks: Vec<&str> = out.lines().filter(|l| l.starts_with("tick ")).collect();
    assert_eq!(ticks.len(), replay::TICKS);
    assert_eq!(ticks.len(), record.samples.len());
    for (line, sample) in ticks.iter().zip(&record.samples) {
        let tau: Vec<String> = sample
            .tau
            .iter()
            .map(|x| format!("{:016x}", x.to_bits()))
            .collect();
        let printed = line.split(" fault ").next().expect("a tick line");
        assert!(
            printed.ends_with(&tau.join(" ")),
            "{line}\nsimulated {tau:?}"
        );
    }
}
