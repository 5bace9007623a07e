//! # gmlmpc-adapter-linux
//!
//! The hardware link of gmL-MPC (issue 7): a CiA 402 master on SocketCAN that brings the
//! mobile manipulator's drives to operation enabled, runs the controller once per period
//! against their feedback, supervises the drives and the bus, and stops them safely; a bus
//! monitor, and the `gmlmpc` command line. The virtual drives to test it against, which need
//! the simulated plant, are the crate `gmlmpc-vdrives`.
//!
//! | module | what |
//! |---|---|
//! | [`config`] | the TOML robot configuration |
//! | [`transport`] | the frame seam: SocketCAN and an in-process bus |
//! | [`master`] | the drives as seen from the bus, bring-up and shutdown |
//! | [`cyclic`] | the real-time loop |
//! | [`supervision`] | faults, their detection and reactions, exit statuses |
//! | [`controller`] | the controller seam and a posture hold |
//! | [`mpc`] | `core::controller`'s MPC as the loop's controller |
//! | [`reference`] | the user's reference: timed joint waypoints from a CSV file |
//! | [`stream`] | a streamed reference: joint setpoints over UDP, held |
//! | [`record`] | `run --record`: a labelled row per tick, training data from the robot |
//! | [`admittance`] | base torques → base velocities |
//! | [`clock`] | the absolute-deadline clock |
//! | [`timing`] | cycle-latency statistics |
//! | [`rt`] | SCHED_FIFO and mlockall |
//! | [`monitor`] | the bus decoded in joint units |
//! | [`run`] | `gmlmpc run`: bring-up, loop, shutdown, outcome |
//! | [`cli`] | the `gmlmpc` command line: `run`, `monitor`, `noise` |

pub mod admittance;
pub mod cli;
pub mod clock;
pub mod config;
pub mod controller;
pub mod cyclic;
pub mod master;
pub mod monitor;
pub mod mpc;
pub mod record;
pub mod reference;
pub mod rt;
pub mod run;
pub mod stream;
pub mod supervision;
pub mod timing;
pub mod tracking;
pub mod transport;
