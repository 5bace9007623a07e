//! `gmlmpc monitor`: every frame on the bus decoded, like `candump`, with PDO values in joint
//! units (rad, m, rad/s, N·m) from the configuration's scalings.

use std::fmt::Write as _;
use std::time::Instant;

use embedded_can::Frame;
use gmlmpc_canopen::cia402::Statusword;
use gmlmpc_canopen::{CanFrame, Message, NodeId};

use crate::config::{Config, ConfigError, Drive, NV};

/// Decodes frames with a configuration's names and scalings.
pub struct Monitor {
    drives: [Drive; NV],
    names: [String; NV],
}

impl Monitor {
    /// A monitor for `config`'s joints.
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        Ok(Monitor {
            drives: config.drives()?,
            names: std::array::from_fn(|i| config.joints[i].name.clone()),
        })
    }

    fn joint(&self, node: NodeId) -> Option<(&str, &Drive)> {
        self.drives
            .iter()
            .position(|d| d.node == node)
            .map(|j| (self.names[j].as_str(), &self.drives[j]))
    }

    /// One line for `frame`: raw identifier and bytes, then the decoded message.
    pub fn describe(&self, frame: &CanFrame) -> String {
        let mut line = String::new();
        let id = match frame.id() {
            embedded_can::Id::Standard(id) => u32::from(id.as_raw()),
            embedded_can::Id::Extended(id) => id.as_raw(),
        };
        let _ = write!(line, "{id:03X} [{}]", frame.dlc());
        for b in frame.data() {
            let _ = write!(line, " {b:02X}");
        }
        line.push_str("  ");
        let name = |n: NodeId| {
            self.joint(n)
                .map_or_else(|| format!("node {}", n.get()), |(name, _)| name.to_string())
        };
        let _ = match Message::decode(frame) {
            Err(e) => write!(line, "?? {e}"),
            Ok(Message::Nmt(n)) => write!(
                line,
                "NMT {:?} {}",
                n.command,
                n.node.map_or("all".into(), name)
            ),
            Ok(Message::Sync(s)) => write!(
                line,
                "SYNC {}",
                s.counter.map_or(String::new(), |c| c.to_string())
            ),
            Ok(Message::Heartbeat(h)) => write!(line, "heartbeat {} {:?}", name(h.node), h.state),
            Ok(Message::Emergency(e)) => write!(
                line,
                "EMCY {} code {:#06x} register {:#04x}",
                name(e.node),
                e.code,
                e.register.0
            ),
            Ok(Message::SdoRequest(n, r)) => write!(line, "SDO -> {} {r:?}", name(n)),
            Ok(Message::SdoResponse(n, r)) => write!(line, "SDO <- {} {r:?}", name(n)),
            Ok(Message::CstSetpoint(n, sp)) => match self.joint(n) {
                Some((j, d)) => write!(
                    line,
                    "RPDO1 {j} cw {:#06x} target {:.3} N·m",
                    sp.controlword,
                    d.scaling.torque(sp.target_torque)
                ),
                None => write!(
                    line,
                    "RPDO1 node {} cw {:#06x} target {} ‰",
                    n.get(),
                    sp.controlword,
                    sp.target_torque
                ),
            },
            Ok(Message::CsvSetpoint(n, sp)) => match self.joint(n) {
                Some((j, d)) => write!(
                    line,
                    "RPDO1 {j} cw {:#06x} target {:.4} /s",
                    sp.controlword,
                    d.scaling.velocity(sp.target_velocity)
                ),
                None => write!(
                    line,
                    "RPDO1 node {} cw {:#06x} target {}",
                    n.get(),
                    sp.controlword,
                    sp.target_velocity
                ),
            },
            Ok(Message::StatusPosition(n, p)) => {
                let state = Statusword(p.statusword)
                    .state()
                    .map_or("undefined".into(), |s| s.to_string());
                match self.joint(n) {
                    Some((j, d)) => write!(
                        line,
                        "TPDO1 {j} {state} q {:.5}",
                        d.scaling.position(p.position)
                    ),
                    None => write!(
                        line,
                        "TPDO1 node {} {state} position {}",
                        n.get(),
                        p.position
                    ),
                }
            }
            Ok(Message::VelocityTorque(n, p)) => match self.joint(n) {
                Some((j, d)) => write!(
                    line,
                    "TPDO2 {j} v {:.5} tau {:.3}",
                    d.scaling.velocity(p.velocity),
                    d.scaling.torque(p.torque)
                ),
                None => write!(
                    line,
                    "TPDO2 node {} velocity {} torque {} ‰",
                    n.get(),
                    p.velocity,
                    p.torque
                ),
            },
            Ok(Message::UnmappedPdo(f, n)) => write!(line, "unmapped PDO {f:?} {}", name(n)),
        };
        line
    }
}

/// A timestamp prefix: seconds since `start`.
pub fn stamp(start: Instant) -> String {
    format!("({:10.6})", start.elapsed().as_secs_f64())
}

#[cfg(test)]
mod tests {
    use super::*;
    use gmlmpc_canopen::pdo::{PdoMessage, StatusPosition};

    #[test]
    fn tpdo_in_joint_units() {
        let c = Config::from_toml(include_str!("../../configs/mobile_panda.toml")).unwrap();
        let m = Monitor::new(&c).unwrap();
        let d = c.drives().unwrap()[3];
        let inc = d.scaling.increments(0.25).unwrap();
        let f = StatusPosition {
            statusword: 0x1237,
            position: inc,
        }
        .encode(d.node);
        let line = m.describe(&f);
        assert!(line.starts_with("184 [6] 37 12"), "{line}");
        assert!(
            line.ends_with("TPDO1 panda_joint1 operation enabled q 0.25000"),
            "{line}"
        );
        let junk = CanFrame::new(embedded_can::StandardId::new(0x7FF).unwrap(), &[1]).unwrap();
        assert!(
            m.describe(&junk).contains("?? identifier 0x7ff"),
            "{}",
            m.describe(&junk)
        );
    }
}
