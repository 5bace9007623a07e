//! Standard MPC following a setpoint stream over the in-process bus: the setpoint sent
//! before the loop is followed; an out-of-order datagram sent after it (an older sequence
//! number) is dropped; when the stream falls silent the last setpoint stays held, not
//! extrapolated.

mod common;

use std::net::UdpSocket;

use common::serial;
use gmlmpc_adapter_linux::config::{Config, ControllerConfig, NV};
use gmlmpc_adapter_linux::cyclic::Ending;
use gmlmpc_adapter_linux::mpc::{Mpc, Source};
use gmlmpc_adapter_linux::run::run;
use gmlmpc_adapter_linux::stream::{Setpoint, UdpSetpoints};
use gmlmpc_sim::plant::Environment;
use gmlmpc_vdrives::READY;
use gmlmpc_vdrives::rig::Rig;
use nalgebra::SVector;

const JOINT: usize = 3; // panda_joint1
const STEP: f64 = 0.2;

fn follow_the_stream() {
    let text = include_str!("../../configs/mobile_panda_mpc.toml")
        .replace("heartbeat_timeout_ms = 20 ", "heartbeat_timeout_ms = 200 ");
    let c = Config::from_toml(&text).unwrap();
    let ControllerConfig::Mpc(m) = &c.controller else {
        panic!("the MPC configuration");
    };
    let stream = UdpSetpoints::bind("127.0.0.1:0".parse().unwrap(), m.stream_stale_s).unwrap();
    let to = stream.local_addr().unwrap();
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut q = SVector::<f64, NV>::from(READY);
    q[JOINT] += STEP;
    let wanted = Setpoint {
        sequence: 10,
        timestamp: 1.0,
        q,
    };
    let mut stale = wanted;
    stale.sequence = 9;
    stale.timestamp = 2.0;
    stale.q[JOINT] = READY[JOINT] - 0.5;
    tx.send_to(&wanted.encode(), to).unwrap();
    tx.send_to(&stale.encode(), to).unwrap();
    let source = Source::Stream(Box::new(stream));
    let mpc = Mpc::standard(c.model().unwrap(), m, 1.0 / c.rate_hz, Some(source)).unwrap();
    let mut rig = Rig::new(&c, Environment::None, &[]);
    // 3 s at 100 Hz: the stream is stale from 0.1 s on.
    let report = run(
        rig.endpoint(),
        &c,
        mpc,
        Some(300),
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(report.ending, Ending::Stopped, "{report}");
    let vd = rig.finish().unwrap();
    let reached = vd.plant().state().q[JOINT];
    assert!(
        (reached - q[JOINT]).abs() < 0.02,
        "joint {JOINT} at {reached}, the setpoint {} held\n{report}",
        q[JOINT]
    );
}

#[test]
fn standard_mpc_follows_holds_and_drops_streamed_setpoints_over_the_bus() {
    let _s = serial();
    gmlmpc_vdrives::collect::on_controller_stack(follow_the_stream);
}
