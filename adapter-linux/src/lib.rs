//! SocketCAN / CiA 402 adapter of gmL-MPC (issue 7): not built yet; this crate only reserves its place in the workspace.
