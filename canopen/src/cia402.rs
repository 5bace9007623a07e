//! The CiA 402 drive profile: modes of operation, the statusword, the controlword and the power
//! state machine, from the master's side (which controlword next) and from the drive's side
//! (which state after a controlword), so that a virtual drive and the master share one table.
//!
//! The commanded transitions (CiA 402 power state machine, numbered as there):
//!
//! | # | from | command (controlword) | to |
//! |---|---|---|---|
//! | 2 | switch on disabled | shutdown (0x06) | ready to switch on |
//! | 3 | ready to switch on | switch on (0x07) | switched on |
//! | 3 + 4 | ready to switch on | enable operation (0x0F) | operation enabled |
//! | 4 | switched on | enable operation (0x0F) | operation enabled |
//! | 5 | operation enabled | disable operation (0x07) | switched on |
//! | 6 | switched on | shutdown (0x06) | ready to switch on |
//! | 7 | ready to switch on | disable voltage (0x00) or quick stop (0x02) | switch on disabled |
//! | 8 | operation enabled | shutdown (0x06) | ready to switch on |
//! | 9 | operation enabled | disable voltage (0x00) | switch on disabled |
//! | 10 | switched on | disable voltage (0x00) or quick stop (0x02) | switch on disabled |
//! | 11 | operation enabled | quick stop (0x02) | quick stop active |
//! | 12 | quick stop active | disable voltage (0x00) | switch on disabled |
//! | 15 | fault | fault reset (rising edge of bit 7, 0x80) | switch on disabled |
//! | 16 | quick stop active | enable operation (0x0F) | operation enabled |
//!
//! The drive makes the others on its own: 0–1 not ready → switch on disabled after its
//! self-test, 13 any state → fault reaction active on an error, 14 → fault when the reaction ends.

use core::fmt;

use super::DecodeError;

/// Modes of operation (0x6060 / 0x6061), I8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mode {
    /// 1: profile position.
    ProfilePosition,
    /// 3: profile velocity.
    ProfileVelocity,
    /// 4: profile torque.
    ProfileTorque,
    /// 8: cyclic synchronous position.
    CyclicSynchronousPosition,
    /// 9: cyclic synchronous velocity (the wheeled base).
    CyclicSynchronousVelocity,
    /// 10: cyclic synchronous torque (the arm).
    CyclicSynchronousTorque,
}

impl Mode {
    /// The I8 value of 0x6060.
    pub const fn code(self) -> i8 {
        match self {
            Mode::ProfilePosition => 1,
            Mode::ProfileVelocity => 3,
            Mode::ProfileTorque => 4,
            Mode::CyclicSynchronousPosition => 8,
            Mode::CyclicSynchronousVelocity => 9,
            Mode::CyclicSynchronousTorque => 10,
        }
    }

    /// The mode of an I8 value of 0x6061.
    pub const fn from_code(code: i8) -> Result<Self, DecodeError> {
        match code {
            1 => Ok(Mode::ProfilePosition),
            3 => Ok(Mode::ProfileVelocity),
            4 => Ok(Mode::ProfileTorque),
            8 => Ok(Mode::CyclicSynchronousPosition),
            9 => Ok(Mode::CyclicSynchronousVelocity),
            10 => Ok(Mode::CyclicSynchronousTorque),
            other => Err(DecodeError::UnknownMode(other)),
        }
    }
}

/// A state of the power state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PowerState {
    /// Not ready to switch on (`x0xx 0000`).
    NotReadyToSwitchOn,
    /// Switch on disabled (`x1xx 0000`).
    SwitchOnDisabled,
    /// Ready to switch on (`x01x 0001`).
    ReadyToSwitchOn,
    /// Switched on (`x01x 0011`).
    SwitchedOn,
    /// Operation enabled (`x01x 0111`): the drive follows its set-points.
    OperationEnabled,
    /// Quick stop active (`x00x 0111`).
    QuickStopActive,
    /// Fault reaction active (`x0xx 1111`).
    FaultReactionActive,
    /// Fault (`x0xx 1000`).
    Fault,
}

impl PowerState {
    /// The statusword a drive reports in this state, with every other bit clear.
    pub const fn statusword(self) -> u16 {
        match self {
            PowerState::NotReadyToSwitchOn => 0x0000,
            PowerState::SwitchOnDisabled => 0x0040,
            PowerState::ReadyToSwitchOn => 0x0021,
            PowerState::SwitchedOn => 0x0023,
            PowerState::OperationEnabled => 0x0027,
            PowerState::QuickStopActive => 0x0007,
            PowerState::FaultReactionActive => 0x000F,
            PowerState::Fault => 0x0008,
        }
    }

    /// The drive's side: the state after `command` (commanded transitions only; the automatic
    /// ones, 0 → 1, 13 → 14 and the drive's own fault detection, are the drive's business).
    /// A command with no transition from this state leaves it unchanged.
    pub const fn after(self, command: Command) -> PowerState {
        use Command as C;
        use PowerState as S;
        match (self, command) {
            (S::SwitchOnDisabled, C::Shutdown) => S::ReadyToSwitchOn, // 2
            (S::ReadyToSwitchOn, C::SwitchOn) => S::SwitchedOn,       // 3
            (S::ReadyToSwitchOn, C::EnableOperation) => S::OperationEnabled, // 3 + 4
            (S::SwitchedOn, C::EnableOperation) => S::OperationEnabled, // 4
            (S::OperationEnabled, C::SwitchOn) => S::SwitchedOn,      // 5
            (S::SwitchedOn, C::Shutdown) => S::ReadyToSwitchOn,       // 6
            (S::ReadyToSwitchOn, C::DisableVoltage | C::QuickStop) => S::SwitchOnDisabled, // 7
            (S::OperationEnabled, C::Shutdown) => S::ReadyToSwitchOn, // 8
            (S::OperationEnabled, C::DisableVoltage) => S::SwitchOnDisabled, // 9
            (S::SwitchedOn, C::DisableVoltage | C::QuickStop) => S::SwitchOnDisabled, // 10
            (S::OperationEnabled, C::QuickStop) => S::QuickStopActive, // 11
            (S::QuickStopActive, C::DisableVoltage) => S::SwitchOnDisabled, // 12
            (S::Fault, C::FaultReset) => S::SwitchOnDisabled,         // 15
            (S::QuickStopActive, C::EnableOperation) => S::OperationEnabled, // 16
            (state, _) => state,
        }
    }
}

impl fmt::Display for PowerState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PowerState::NotReadyToSwitchOn => "not ready to switch on",
            PowerState::SwitchOnDisabled => "switch on disabled",
            PowerState::ReadyToSwitchOn => "ready to switch on",
            PowerState::SwitchedOn => "switched on",
            PowerState::OperationEnabled => "operation enabled",
            PowerState::QuickStopActive => "quick stop active",
            PowerState::FaultReactionActive => "fault reaction active",
            PowerState::Fault => "fault",
        })
    }
}

/// The statusword 0x6041.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Statusword(pub u16);

impl Statusword {
    /// The power state: bits 0–3, 5, 6 under the masks 0x4F / 0x6F.
    pub const fn state(self) -> Result<PowerState, DecodeError> {
        let sw = self.0;
        if sw & 0x4F == 0x00 {
            Ok(PowerState::NotReadyToSwitchOn)
        } else if sw & 0x4F == 0x40 {
            Ok(PowerState::SwitchOnDisabled)
        } else if sw & 0x6F == 0x21 {
            Ok(PowerState::ReadyToSwitchOn)
        } else if sw & 0x6F == 0x23 {
            Ok(PowerState::SwitchedOn)
        } else if sw & 0x6F == 0x27 {
            Ok(PowerState::OperationEnabled)
        } else if sw & 0x6F == 0x07 {
            Ok(PowerState::QuickStopActive)
        } else if sw & 0x4F == 0x0F {
            Ok(PowerState::FaultReactionActive)
        } else if sw & 0x4F == 0x08 {
            Ok(PowerState::Fault)
        } else {
            Err(DecodeError::UndefinedStatusword(sw))
        }
    }

    const fn bit(self, n: u8) -> bool {
        self.0 & (1 << n) != 0
    }

    /// Bit 4: voltage enabled.
    pub const fn voltage_enabled(self) -> bool {
        self.bit(4)
    }

    /// Bit 7: warning.
    pub const fn warning(self) -> bool {
        self.bit(7)
    }

    /// Bit 9: remote (the controlword is processed).
    pub const fn remote(self) -> bool {
        self.bit(9)
    }

    /// Bit 10: target reached.
    pub const fn target_reached(self) -> bool {
        self.bit(10)
    }

    /// Bit 11: internal limit active.
    pub const fn internal_limit(self) -> bool {
        self.bit(11)
    }

    /// Bit 12 in the cyclic synchronous modes: the drive follows the target value.
    pub const fn follows_target(self) -> bool {
        self.bit(12)
    }
}

/// A controlword command (bits 7 fault reset, 3 enable operation, 2 quick stop (active low),
/// 1 enable voltage, 0 switch on).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    /// 0x0006: transitions 2, 6, 8 → ready to switch on.
    Shutdown,
    /// 0x0007: transition 3 → switched on; also "disable operation" (5).
    SwitchOn,
    /// 0x000F: transitions 4 and 16 → operation enabled (3 + 4 from ready to switch on).
    EnableOperation,
    /// 0x0000: transitions 7, 9, 10, 12 → switch on disabled.
    DisableVoltage,
    /// 0x0002: transitions 7, 10, 11.
    QuickStop,
    /// 0x0080, effective on the rising edge of bit 7: transition 15 → switch on disabled.
    FaultReset,
}

impl Command {
    /// The controlword value.
    pub const fn controlword(self) -> u16 {
        match self {
            Command::Shutdown => 0x0006,
            Command::SwitchOn => 0x0007,
            Command::EnableOperation => 0x000F,
            Command::DisableVoltage => 0x0000,
            Command::QuickStop => 0x0002,
            Command::FaultReset => 0x0080,
        }
    }

    /// The drive's side: the command in controlword `cw` after `previous`. A rising edge of
    /// bit 7 is a fault reset; otherwise bits 0–3 decide, with the don't-care bits of the
    /// CiA 402 command table (bit 1 low: disable voltage; else bit 2 low: quick stop; else
    /// bit 0 low: shutdown; else bit 3 low: switch on; else enable operation).
    pub const fn decode(previous: u16, cw: u16) -> Command {
        if cw & 0x80 != 0 && previous & 0x80 == 0 {
            Command::FaultReset
        } else if cw & 0x02 == 0 {
            Command::DisableVoltage
        } else if cw & 0x04 == 0 {
            Command::QuickStop
        } else if cw & 0x01 == 0 {
            Command::Shutdown
        } else if cw & 0x08 == 0 {
            Command::SwitchOn
        } else {
            Command::EnableOperation
        }
    }
}

/// Where the master wants a drive's power state machine to go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// Operation enabled, resetting a fault on the way.
    OperationEnabled,
    /// Quick stop (brake to standstill under power); faults are left alone.
    QuickStop,
    /// Voltage disabled (torque off); faults are left alone.
    Disabled,
}

/// The master's side: the controlword to send to a drive in `state` on the way to `target`,
/// `last` being the controlword sent before. Towards operation enabled it steps 0x06 → 0x07 →
/// 0x0F, leaves quick stop through switch on disabled, and resets a fault by a rising edge of
/// bit 7 (0x00, then 0x80).
pub const fn next_controlword(state: PowerState, target: Target, last: u16) -> u16 {
    use PowerState as S;
    let command = match target {
        Target::QuickStop => Command::QuickStop,
        Target::Disabled => Command::DisableVoltage,
        Target::OperationEnabled => match state {
            S::SwitchOnDisabled => Command::Shutdown,
            S::ReadyToSwitchOn => Command::SwitchOn,
            S::SwitchedOn | S::OperationEnabled => Command::EnableOperation,
            S::Fault if last & 0x80 == 0 => Command::FaultReset,
            S::NotReadyToSwitchOn | S::QuickStopActive | S::FaultReactionActive | S::Fault => {
                Command::DisableVoltage
            }
        },
    };
    command.controlword()
}

/// Limits of a [`BringUp`], in steps (one step per statusword received).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BringUpLimits {
    /// The most steps the drive may stay in one state before it counts as stuck.
    pub steps_per_state: u32,
    /// The most fault resets (rising edges of bit 7) to try.
    pub fault_resets: u8,
}

/// What to do after a bring-up step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// Send this controlword and wait for the next statusword.
    Send(u16),
    /// The drive is in operation enabled; keep sending [`Command::EnableOperation`].
    Enabled,
}

/// Why a bring-up failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BringUpError {
    /// The statusword matches no power state.
    Statusword(DecodeError),
    /// The drive stayed in `state` for more than the allowed number of steps.
    Timeout {
        /// The state it is stuck in.
        state: PowerState,
        /// Steps spent in it.
        steps: u32,
    },
    /// The drive is still in fault after the allowed number of resets.
    FaultPersists {
        /// Resets sent.
        resets: u8,
    },
}

impl fmt::Display for BringUpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BringUpError::Statusword(e) => write!(f, "{e}"),
            BringUpError::Timeout { state, steps } => {
                write!(f, "drive stuck in '{state}' for {steps} steps")
            }
            BringUpError::FaultPersists { resets } => {
                write!(f, "drive still in fault after {resets} fault reset(s)")
            }
        }
    }
}

impl core::error::Error for BringUpError {}

/// The bring-up sequencer: fed each statusword, it answers the next controlword until the drive
/// is in operation enabled, counting steps so that the caller's period turns them into timeouts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BringUp {
    limits: BringUpLimits,
    last: u16,
    state: Option<PowerState>,
    steps: u32,
    steps_in_state: u32,
    fault_resets: u8,
}

impl BringUp {
    /// A sequencer that has sent nothing yet.
    pub const fn new(limits: BringUpLimits) -> Self {
        BringUp {
            limits,
            last: Command::DisableVoltage.controlword(),
            state: None,
            steps: 0,
            steps_in_state: 0,
            fault_resets: 0,
        }
    }

    /// One step: the drive reported `statusword`; what next?
    pub fn step(&mut self, statusword: u16) -> Result<Progress, BringUpError> {
        let state = Statusword(statusword)
            .state()
            .map_err(BringUpError::Statusword)?;
        self.steps = self.steps.saturating_add(1);
        if self.state == Some(state) {
            self.steps_in_state = self.steps_in_state.saturating_add(1);
        } else {
            self.state = Some(state);
            self.steps_in_state = 1;
        }
        if state == PowerState::OperationEnabled {
            self.last = Command::EnableOperation.controlword();
            return Ok(Progress::Enabled);
        }
        if self.steps_in_state > self.limits.steps_per_state {
            return Err(BringUpError::Timeout {
                state,
                steps: self.steps_in_state,
            });
        }
        let cw = next_controlword(state, Target::OperationEnabled, self.last);
        if cw & 0x80 != 0 && self.last & 0x80 == 0 {
            if self.fault_resets >= self.limits.fault_resets {
                return Err(BringUpError::FaultPersists {
                    resets: self.fault_resets,
                });
            }
            self.fault_resets += 1;
        }
        self.last = cw;
        Ok(Progress::Send(cw))
    }

    /// Steps taken (statuswords received).
    pub const fn steps(&self) -> u32 {
        self.steps
    }

    /// Steps spent in the current state.
    pub const fn steps_in_state(&self) -> u32 {
        self.steps_in_state
    }

    /// Fault resets sent.
    pub const fn fault_resets(&self) -> u8 {
        self.fault_resets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [PowerState; 8] = [
        PowerState::NotReadyToSwitchOn,
        PowerState::SwitchOnDisabled,
        PowerState::ReadyToSwitchOn,
        PowerState::SwitchedOn,
        PowerState::OperationEnabled,
        PowerState::QuickStopActive,
        PowerState::FaultReactionActive,
        PowerState::Fault,
    ];

    #[test]
    fn statusword_decodes_with_the_0x4f_0x6f_masks() {
        // CiA 402 statusword table (x = don't care).
        let cases = [
            (0x0000, PowerState::NotReadyToSwitchOn), // x0xx 0000
            (0x0040, PowerState::SwitchOnDisabled),   // x1xx 0000
            (0x0250, PowerState::SwitchOnDisabled),   // voltage, remote bits don't matter
            (0x0021, PowerState::ReadyToSwitchOn),    // x01x 0001
            (0x0231, PowerState::ReadyToSwitchOn),
            (0x0023, PowerState::SwitchedOn),          // x01x 0011
            (0x0027, PowerState::OperationEnabled),    // x01x 0111
            (0x1637, PowerState::OperationEnabled),    // + remote, target reached, follows
            (0x0007, PowerState::QuickStopActive),     // x00x 0111
            (0x000F, PowerState::FaultReactionActive), // x0xx 1111
            (0x002F, PowerState::FaultReactionActive),
            (0x0008, PowerState::Fault), // x0xx 1000
            (0x0288, PowerState::Fault), // + warning, remote
        ];
        for (sw, state) in cases {
            assert_eq!(Statusword(sw).state(), Ok(state), "{sw:#06x}");
        }
        for state in ALL {
            assert_eq!(Statusword(state.statusword()).state(), Ok(state));
        }
        // x1xx 0001 (switch on disabled bit with ready bit) matches nothing.
        assert_eq!(
            Statusword(0x0041).state(),
            Err(DecodeError::UndefinedStatusword(0x0041))
        );
        assert_eq!(
            Statusword(0x0001).state(),
            Err(DecodeError::UndefinedStatusword(0x0001))
        );
        let sw = Statusword(0x1E97);
        assert!(sw.voltage_enabled() && sw.warning() && sw.remote());
        assert!(sw.target_reached() && sw.internal_limit() && sw.follows_target());
        assert!(!Statusword(0).remote());
    }

    #[test]
    fn controlword_commands_follow_the_cia402_table() {
        // CiA 402 controlword command table.
        assert_eq!(Command::Shutdown.controlword(), 0x0006);
        assert_eq!(Command::SwitchOn.controlword(), 0x0007);
        assert_eq!(Command::EnableOperation.controlword(), 0x000F);
        assert_eq!(Command::DisableVoltage.controlword(), 0x0000);
        assert_eq!(Command::QuickStop.controlword(), 0x0002);
        assert_eq!(Command::FaultReset.controlword(), 0x0080);
        for c in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
            Command::DisableVoltage,
            Command::QuickStop,
        ] {
            assert_eq!(Command::decode(0, c.controlword()), c);
        }
        // Don't-care bits: shutdown is x110 regardless of bit 3; disable voltage xx0x.
        assert_eq!(Command::decode(0, 0x000E), Command::Shutdown);
        assert_eq!(Command::decode(0, 0x000D), Command::DisableVoltage);
        assert_eq!(Command::decode(0, 0x000B), Command::QuickStop);
        // Fault reset only on the rising edge of bit 7.
        assert_eq!(Command::decode(0x0000, 0x0080), Command::FaultReset);
        assert_eq!(Command::decode(0x0080, 0x0080), Command::DisableVoltage);
    }

    #[test]
    fn modes_of_operation_codes() {
        // CiA 402 0x6060: 1 PP, 3 PV, 4 PT, 8 CSP, 9 CSV, 10 CST.
        for (mode, code) in [
            (Mode::ProfilePosition, 1),
            (Mode::ProfileVelocity, 3),
            (Mode::ProfileTorque, 4),
            (Mode::CyclicSynchronousPosition, 8),
            (Mode::CyclicSynchronousVelocity, 9),
            (Mode::CyclicSynchronousTorque, 10),
        ] {
            assert_eq!(mode.code(), code);
            assert_eq!(Mode::from_code(code), Ok(mode));
        }
        assert_eq!(Mode::from_code(-1), Err(DecodeError::UnknownMode(-1)));
    }

    #[test]
    fn drive_side_transitions_follow_the_state_diagram() {
        use Command as C;
        use PowerState as S;
        let t = [
            (S::SwitchOnDisabled, C::Shutdown, S::ReadyToSwitchOn),
            (S::ReadyToSwitchOn, C::SwitchOn, S::SwitchedOn),
            (S::SwitchedOn, C::EnableOperation, S::OperationEnabled),
            (S::OperationEnabled, C::SwitchOn, S::SwitchedOn),
            (S::SwitchedOn, C::Shutdown, S::ReadyToSwitchOn),
            (S::ReadyToSwitchOn, C::QuickStop, S::SwitchOnDisabled),
            (S::OperationEnabled, C::Shutdown, S::ReadyToSwitchOn),
            (S::OperationEnabled, C::DisableVoltage, S::SwitchOnDisabled),
            (S::SwitchedOn, C::DisableVoltage, S::SwitchOnDisabled),
            (S::OperationEnabled, C::QuickStop, S::QuickStopActive),
            (S::QuickStopActive, C::DisableVoltage, S::SwitchOnDisabled),
            (S::Fault, C::FaultReset, S::SwitchOnDisabled),
            (S::QuickStopActive, C::EnableOperation, S::OperationEnabled),
            (S::Fault, C::EnableOperation, S::Fault),
            (S::SwitchOnDisabled, C::EnableOperation, S::SwitchOnDisabled),
        ];
        for (from, cmd, to) in t {
            assert_eq!(from.after(cmd), to, "{from:?} + {cmd:?}");
        }
    }

    #[test]
    fn master_side_steps_towards_each_target() {
        use PowerState as S;
        let op = |s| next_controlword(s, Target::OperationEnabled, 0);
        assert_eq!(op(S::SwitchOnDisabled), 0x0006);
        assert_eq!(op(S::ReadyToSwitchOn), 0x0007);
        assert_eq!(op(S::SwitchedOn), 0x000F);
        assert_eq!(op(S::OperationEnabled), 0x000F);
        assert_eq!(op(S::QuickStopActive), 0x0000);
        assert_eq!(op(S::NotReadyToSwitchOn), 0x0000);
        assert_eq!(op(S::FaultReactionActive), 0x0000);
        // Fault reset as a rising edge of bit 7: 0x80 after a low bit 7, 0x00 after a high one.
        assert_eq!(
            next_controlword(S::Fault, Target::OperationEnabled, 0x0006),
            0x0080
        );
        assert_eq!(
            next_controlword(S::Fault, Target::OperationEnabled, 0x0080),
            0x0000
        );
        for s in ALL {
            assert_eq!(next_controlword(s, Target::QuickStop, 0), 0x0002);
            assert_eq!(next_controlword(s, Target::Disabled, 0x80), 0x0000);
        }
    }

    /// Runs a bring-up against a drive that follows `PowerState::after` with `lag` steps of delay
    /// per transition, starting in `start`.
    fn run(start: PowerState, lag: u32, limits: BringUpLimits) -> Result<u32, BringUpError> {
        let mut state = start;
        let mut previous_cw = 0u16;
        let mut pending: Option<(PowerState, u32)> = None;
        let mut b = BringUp::new(limits);
        for _ in 0..100 {
            match b.step(state.statusword())? {
                Progress::Enabled => return Ok(b.steps()),
                Progress::Send(cw) => {
                    let target = state.after(Command::decode(previous_cw, cw));
                    previous_cw = cw;
                    if target != state && pending.is_none() {
                        pending = Some((target, lag));
                    }
                }
            }
            if let Some((target, left)) = pending {
                if left == 0 {
                    state = target;
                    pending = None;
                } else {
                    pending = Some((target, left - 1));
                }
            }
        }
        panic!("no result in 100 steps");
    }

    const LIMITS: BringUpLimits = BringUpLimits {
        steps_per_state: 5,
        fault_resets: 2,
    };

    #[test]
    fn bring_up_reaches_operation_enabled() {
        // Switch on disabled → 0x06 → ready → 0x07 → switched on → 0x0F → enabled: 4 steps.
        assert_eq!(run(PowerState::SwitchOnDisabled, 0, LIMITS), Ok(4));
        // From fault: 0x80 edge → switch on disabled, then the same: 5 steps.
        assert_eq!(run(PowerState::Fault, 0, LIMITS), Ok(5));
        // From quick stop: 0x00 → switch on disabled, then the same.
        assert_eq!(run(PowerState::QuickStopActive, 0, LIMITS), Ok(5));
        // A slow drive (two steps per transition) still makes it within the limits.
        assert_eq!(run(PowerState::SwitchOnDisabled, 2, LIMITS), Ok(10));
    }

    #[test]
    fn bring_up_times_out_and_gives_up_on_persistent_faults() {
        // A drive far slower than the limit allows.
        assert_eq!(
            run(PowerState::SwitchOnDisabled, 10, LIMITS),
            Err(BringUpError::Timeout {
                state: PowerState::SwitchOnDisabled,
                steps: 6
            })
        );
        // A drive that never leaves fault: 0x80, 0x00, 0x80, 0x00, then the third edge is refused.
        let mut b = BringUp::new(BringUpLimits {
            steps_per_state: 100,
            fault_resets: 2,
        });
        let sw = PowerState::Fault.statusword();
        assert_eq!(b.step(sw), Ok(Progress::Send(0x80)));
        assert_eq!(b.step(sw), Ok(Progress::Send(0x00)));
        assert_eq!(b.step(sw), Ok(Progress::Send(0x80)));
        assert_eq!(b.step(sw), Ok(Progress::Send(0x00)));
        assert_eq!(b.step(sw), Err(BringUpError::FaultPersists { resets: 2 }));
        assert_eq!((b.steps(), b.steps_in_state(), b.fault_resets()), (5, 5, 2));
        assert_eq!(
            b.step(0x0041),
            Err(BringUpError::Statusword(DecodeError::UndefinedStatusword(
                0x0041
            )))
        );
    }
}
