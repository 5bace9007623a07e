//! The per-tick time series of a [`RunRecord`] as CSV.

use std::io::{self, Write};

use gmlmpc_core::controller::E_X_NAMES;

use super::RunRecord;
use crate::tasks::NV;

impl RunRecord {
    /// Writes one header line and one line per [`Sample`](super::Sample): `t`, `error`, the
    /// e_x columns (`E_X_NAMES`), `selected_task` and `selected_model` (bank indices, empty for none), `w_0 … w_{n−1}` (the bank's
    /// weights), the estimates (`mass`, `ixx`, `iyy`, `izz`, `damping`, `stiffness`, `fs_x`,
    /// `fs_y`, `fs_z`), `solver_iterations`, `solver_cost` (empty when the solve did not
    /// run), `fault` (empty for none), `torque_limited` (0/1), `fallback` (the monitor's reason,
    /// empty for none), `evidence` (the estimator's best eq. (6) score, empty for none),
    /// `tau_0 … tau_9`.
    pub fn write_csv(&self, mut out: impl Write) -> io::Result<()> {
        let bank = self.samples.first().map_or(0, |s| s.weights.len());
        let mut header: Vec<String> = ["t", "error"].iter().map(|s| s.to_string()).collect();
        header.extend(E_X_NAMES.iter().map(|s| s.to_string()));
        header.push("selected_task".into());
        header.push("selected_model".into());
        header.extend((0..bank).map(|i| format!("w_{i}")));
        for name in [
            "mass",
            "ixx",
            "iyy",
            "izz",
            "damping",
            "stiffness",
            "fs_x",
            "fs_y",
            "fs_z",
            "solver_iterations",
            "solver_cost",
            "fault",
            "torque_limited",
            "fallback",
            "evidence",
        ] {
            header.push(name.into());
        }
        header.extend((0..NV).map(|i| format!("tau_{i}")));
        writeln!(out, "{}", header.join(","))?;
        for s in &self.samples {
            let mut row: Vec<String> = vec![s.t.to_string(), s.error.to_string()];
            row.extend(s.e_x.iter().map(|x| x.to_string()));
            row.push(s.selected_task.map(|j| j.to_string()).unwrap_or_default());
            row.push(s.selected_model.map(|j| j.to_string()).unwrap_or_default());
            row.extend(s.weights.iter().map(|x| x.to_string()));
            let e = &s.estimates;
            row.extend(
                [e.mass]
                    .iter()
                    .chain(&e.inertia)
                    .chain(&[e.damping, e.stiffness])
                    .chain(&e.static_force)
                    .map(|x| x.to_string()),
            );
            match &s.solver {
                Some(st) => {
                    row.push(st.iterations.to_string());
                    row.push(st.cost.to_string());
                }
                None => row.extend([String::new(), String::new()]),
            }
            // Fault messages are plain words; keep commas out of the field.
            row.push(s.fault.as_deref().unwrap_or("").replace(',', ";"));
            row.push(u8::from(s.torque_limited).to_string());
            row.push(s.fallback.unwrap_or("").to_string());
            row.push(s.evidence.map(|x| x.to_string()).unwrap_or_default());
            row.extend(s.tau.iter().map(|x| x.to_string()));
            writeln!(out, "{}", row.join(","))?;
        }
        Ok(())
    }
}
