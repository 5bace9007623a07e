//! Plant simulator, tasks and experiments of gmL-MPC (issues 5 and 6): not built yet; this crate only reserves its place in the workspace.
