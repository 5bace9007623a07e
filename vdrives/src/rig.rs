//! The in-process rig: virtual drives on an [`InProcessBus`] in their own thread, and the
//! master's endpoint, so that `gmlmpc run`'s loop runs against the simulated plant in one
//! process (the host-side tests, and the collection of training runs, [`crate::collect`]).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use gmlmpc_adapter_linux::config::Config;
use gmlmpc_adapter_linux::transport::in_process::{Endpoint, InProcessBus};
use gmlmpc_sim::plant::{Environment, PlantConfig};

use crate::{Injection, VdriveError, VirtualDrives};

/// Virtual drives running in a thread, and the master's endpoint.
pub struct Rig {
    /// The bus the drives and the master share.
    pub bus: InProcessBus,
    master: Option<Endpoint>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<VirtualDrives<Endpoint>, VdriveError>>>,
}

impl Rig {
    /// Drives for `config` on the ideal plant in `environment`, starting at [`crate::READY`].
    pub fn new(config: &Config, environment: Environment, injections: &[Injection]) -> Rig {
        Self::with_plant(config, environment, injections, PlantConfig::default())
    }

    /// Drives for `config` on a plant with `plant`'s imperfections (friction, inertial
    /// mismatch; its control period is the configuration's) in `environment`.
    pub fn with_plant(
        config: &Config,
        environment: Environment,
        injections: &[Injection],
        plant: PlantConfig,
    ) -> Rig {
        let bus = InProcessBus::new();
        let master = bus.endpoint();
        let drives = bus.endpoint();
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s, inj) = (config.clone(), Arc::clone(&stop), injections.to_vec());
        let thread = std::thread::spawn(move || {
            let mut vd =
                VirtualDrives::with_plant(drives, &c, environment, crate::READY, &inj, plant)?;
            vd.run(&s)?;
            Ok(vd)
        });
        Rig {
            bus,
            master: Some(master),
            stop,
            thread: Some(thread),
        }
    }

    /// The master's endpoint (once).
    ///
    /// # Panics
    /// On a second call.
    pub fn endpoint(&mut self) -> Endpoint {
        self.master.take().expect("one master endpoint")
    }

    /// A flag that kills the drives (their thread ends and unplugs) when raised.
    pub fn kill_switch(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// Stops the drives and returns them, or why they stopped early.
    pub fn finish(mut self) -> Result<VirtualDrives<Endpoint>, VdriveError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(drives)) => drives,
            _ => Err(VdriveError::Panicked),
        }
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
