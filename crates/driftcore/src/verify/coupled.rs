//! The coupled case: water and logs in a closed frictionless basin (`scenes/tests/
//! closed_basin_logs.toml`, compiled in). Six logs are thrown through still water; drag moves
//! momentum from the logs to the water (eqs. 19–20) and the walls are not reached in the 5 s,
//! so the total momentum of water + logs is conserved: its relative drift is round-off.
use super::{Case, CaseKind, CaseRow, LevelOutcome};
use crate::dem::Twist;
use crate::error::Result;
use crate::{Scene, Simulation};
use std::path::Path;
use std::time::Instant;

const CLOSED_BASIN_LOGS: &str = include_str!("../../../../scenes/tests/closed_basin_logs.toml");

/// The closed basin with logs at `n` cells along and 0.6 n across (the scene: 80 × 48).
pub(crate) fn closed_basin_scene(n: usize) -> Result<Scene> {
    Scene::from_toml(
        CLOSED_BASIN_LOGS,
        "scenes/tests/closed_basin_logs.toml",
        Path::new("scenes/tests"),
    )?
    .with_override("grid.cells_along", &n.to_string())?
    .with_override("grid.cells_across", &(3 * n / 5).to_string())
}

fn total_momentum(sim: &Simulation) -> ([f64; 2], [f64; 2]) {
    let m = &sim.model;
    let water = m.state.momentum(&m.grid.metrics.area, m.rho);
    let logs = m.dem.as_ref().map_or([0.0; 2], |d| d.system.momentum());
    (water, logs)
}

/// Sets every log moving through the water (log k at (1.5, −0.5 + 0.2 k) m/s, 0.1 rad/s): logs
/// thrown through still water drag it along.
pub fn throw_logs(sim: &mut Simulation) {
    if let Some(d) = sim.model.dem.as_mut() {
        for k in 0..d.system.n_logs() {
            d.system.set_twist(
                k,
                Twist {
                    vx: 1.5,
                    vy: -0.5 + 0.2 * k as f64,
                    omega: 0.1,
                },
            );
        }
    }
}

/// Relative drift of the momentum of water + logs, |P(t_end) − P(0)| / |P_logs(0)| per
/// component: L1 = mean of the two components, L∞ = max [-]. Extras `log_momentum_ratio`
/// (x momentum of the logs at the end over the start: drag slowed them), `water_uptake` (x
/// momentum of the water at the end over that of the logs at the start) and
/// `rejected_impulse` (|impulse the water could not give|, N s; 0 expected), `logs` and
/// `elements`. The work column counts the flow cells.
pub(crate) fn momentum_balance(n: usize) -> Result<LevelOutcome> {
    let started = Instant::now();
    let mut sim = Simulation::new(closed_basin_scene(n)?)?;
    let n_logs = sim.model.dem.as_ref().map_or(0, |d| d.system.n_logs());
    throw_logs(&mut sim);
    let (w0, l0) = total_momentum(&sim);
    let p0 = [w0[0] + l0[0], w0[1] + l0[1]];
    let scale = l0[0].hypot(l0[1]);
    sim.run(|_| true)?;
    let wall_s = started.elapsed().as_secs_f64();
    let (w, l) = total_momentum(&sim);
    let drift = [
        (w[0] + l[0] - p0[0]).abs() / scale,
        (w[1] + l[1] - p0[1]).abs() / scale,
    ];
    let d = sim.model.dem.as_ref();
    let rejected = d.map_or(0.0, |d| d.rejected_impulse[0].hypot(d.rejected_impulse[1]));
    let elements = d.map_or(0, |d| d.system.n_elements());
    Ok(LevelOutcome {
        cells_or_elements: sim.model.grid.n_cells(),
        steps: sim.steps,
        wall_s,
        l1: 0.5 * (drift[0] + drift[1]),
        linf: drift[0].max(drift[1]),
        extra: vec![
            ("log_momentum_ratio", l[0] / l0[0]),
            ("water_uptake", w[0] / l0[0]),
            ("rejected_impulse", rejected),
            ("logs", n_logs as f64),
            ("elements", elements as f64),
        ],
    })
}

/// The coupled cases of the table.
pub fn cases() -> Vec<Case> {
    #[rustfmt::skip]
    let rows: &[CaseRow] = &[
        ("coupled_momentum", "order 2", "cells along", &[80, 160], &[80], false, momentum_balance, "relative drift of water + logs momentum in a closed basin (round-off) [-]"),
    ];
    Case::table(CaseKind::Coupled, rows)
}
