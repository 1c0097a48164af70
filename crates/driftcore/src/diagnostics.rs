//! Diagnostics written every output step (DESIGN §4): the water budget and the step size;
//! the driftwood counts join them when a scene has logs, and the backwater rise when the run
//! carries a reference model (the same scene without logs, see
//! [`crate::simulation::Simulation`]).
//!
//! The status of each log ([`LogStatus`]) is judged here too: what the DEM says (floating,
//! grounded, passed), and "trapped" (DESIGN §4), from the contact clusters and how long the
//! log has been held ([`Trapping`], [`TrappedRule`]).
use crate::coupling::Driftwood;
use crate::dem::{Clusters, DemSystem, LogState};
use crate::model::Model;

/// What a log is doing, as the output, the diagnostics and Python see it. The codes are
/// those of `/logs/state` in the output (and of `Simulation.log_state` in Python), the names
/// its `flag_meanings` (and Python's `LOG_STATES`), both here only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum LogStatus {
    /// In the channel, not grounded, not trapped.
    Floating = 0,
    /// Resting on the bed somewhere (depth below its draft), not trapped.
    Grounded = 1,
    /// Held in a contact cluster that touches an obstacle ([`TrappedRule`]).
    Trapped = 2,
    /// Left the domain through the downstream boundary.
    Passed = 3,
    /// An output slot whose log has not been supplied yet.
    NotSupplied = 4,
}

impl LogStatus {
    /// Every status, by code.
    pub(crate) const ALL: [LogStatus; 5] = [
        LogStatus::Floating,
        LogStatus::Grounded,
        LogStatus::Trapped,
        LogStatus::Passed,
        LogStatus::NotSupplied,
    ];

    /// The names of the statuses, by code (`/logs/state` `flag_meanings`).
    pub const NAMES: [&'static str; 5] = {
        let mut names = [""; 5];
        let mut k = 0;
        while k < 5 {
            names[k] = LogStatus::ALL[k].name();
            k += 1;
        }
        names
    };

    /// The name of the status: `floating`, `grounded`, `trapped`, `passed`, `not_supplied`.
    pub const fn name(self) -> &'static str {
        match self {
            LogStatus::Floating => "floating",
            LogStatus::Grounded => "grounded",
            LogStatus::Trapped => "trapped",
            LogStatus::Passed => "passed",
            LogStatus::NotSupplied => "not_supplied",
        }
    }

    /// The stored code (0 ..= 4).
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The status of a stored code; None for a code that is not one.
    pub(crate) fn from_code(code: u8) -> Option<LogStatus> {
        LogStatus::ALL.get(code as usize).copied()
    }
}

impl std::fmt::Display for LogStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// When a log counts as trapped (DESIGN §4): its contact cluster touches an obstacle (pier,
/// tree) and it has been held — speed |v| and spin |ω| r_max (r_max: its farthest element
/// from the centre of mass) both below `speed_ms` — for at least `after_s` seconds, judged
/// at every flow step. `after_s = 0` is the paper's rule (the scenes in `scenes/paper/` set
/// it): speed |v| below `speed_ms` at the moment it is looked at, spin not judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrappedRule {
    /// [m/s].
    pub speed_ms: f64,
    /// \[s\].
    pub after_s: f64,
}

/// The trapped judgement: the rule and how long each log has been held.
#[derive(Clone, Debug, PartialEq)]
pub struct Trapping {
    pub rule: TrappedRule,
    /// How long each DEM log has been held (speed and spin below `rule.speed_ms`) at the end
    /// of the last flow step \[s\]: 0 from the step it was first seen held, negative when it
    /// is not held.
    pub held_s: Vec<f64>,
}

impl Trapping {
    pub(crate) fn new(rule: TrappedRule) -> Trapping {
        Trapping {
            rule,
            held_s: vec![],
        }
    }

    /// Whether each log of `system` is held after a flow step of `dt` \[s\], and for how
    /// long ([`TrappedRule`]).
    pub(crate) fn update(&mut self, system: &DemSystem, dt: f64) {
        let v_held = self.rule.speed_ms;
        self.held_s.resize(system.n_logs(), -1.0);
        for (k, held) in self.held_s.iter_mut().enumerate() {
            let t = system.twist(k);
            let spin_ok = self.rule.after_s == 0.0 || t.omega.abs() * system.reach(k) < v_held;
            let still = t.vx.hypot(t.vy) < v_held && spin_ok;
            *held = match (still, *held >= 0.0) {
                (false, _) => -1.0,
                (true, false) => 0.0,
                (true, true) => *held + dt,
            };
        }
    }

    /// Whether DEM log `k` (not passed) is trapped, given the contact clusters
    /// ([`TrappedRule`]): the one place that judges it.
    pub(crate) fn is_trapped(&self, k: usize, clusters: &Clusters) -> bool {
        let cl = clusters.cluster_of[k];
        let held = self.held_s.get(k).copied().unwrap_or(-1.0);
        cl != usize::MAX && clusters.touches_obstacle[cl] && held >= self.rule.after_s
    }
}

/// The status of each DEM log, in DEM order (the order the logs were supplied in; see
/// [`slot_statuses`] for the output's order).
pub fn dem_log_statuses(d: &Driftwood) -> Vec<LogStatus> {
    let clusters = d.system.contact_clusters();
    (0..d.system.n_logs())
        .map(|k| match d.system.state(k) {
            LogState::Passed => LogStatus::Passed,
            s => {
                if d.trapping.is_trapped(k, &clusters) {
                    LogStatus::Trapped
                } else if s == LogState::Grounded {
                    LogStatus::Grounded
                } else {
                    LogStatus::Floating
                }
            }
        })
        .collect()
}

/// The status of every output slot of the driftwood ([`crate::output_layout::LogSlots`]).
pub fn slot_statuses(d: &Driftwood) -> Vec<LogStatus> {
    let mut out = vec![LogStatus::NotSupplied; d.slots.len()];
    for (k, status) in dem_log_statuses(d).into_iter().enumerate() {
        if let Some(slot) = d.slots.slot_of(k) {
            out[slot] = status;
        }
    }
    out
}

/// How many logs have each status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogCounts {
    pub floating: usize,
    pub grounded: usize,
    pub trapped: usize,
    pub passed: usize,
    /// Supplied so far (every status but not supplied).
    pub supplied: usize,
}

impl LogCounts {
    pub fn of(statuses: &[LogStatus]) -> LogCounts {
        let mut c = LogCounts::default();
        for s in statuses {
            match s {
                LogStatus::Floating => c.floating += 1,
                LogStatus::Grounded => c.grounded += 1,
                LogStatus::Trapped => c.trapped += 1,
                LogStatus::Passed => c.passed += 1,
                LogStatus::NotSupplied => continue,
            }
            c.supplied += 1;
        }
        c
    }
}

/// One diagnostic: a time series of `/diagnostics` (and a column of the CSV), and its value
/// now. Name, unit and value are made together in [`record`], so they cannot drift apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostic {
    /// `/diagnostics/<name>`, the CSV column, the Python column.
    pub name: &'static str,
    /// UDUNITS spelling, as in the `units` attribute.
    pub unit: &'static str,
    pub value: f64,
}

impl Diagnostic {
    pub const fn new(name: &'static str, unit: &'static str, value: f64) -> Diagnostic {
        Diagnostic { name, unit, value }
    }
}

use Diagnostic as D;

/// Names and units of every series the model (and its reference, if any) records: those of
/// [`record`].
pub(crate) fn series(
    model: &Model,
    reference: Option<&Model>,
) -> Vec<(&'static str, &'static str)> {
    record(model, reference, 0.0)
        .iter()
        .map(|d| (d.name, d.unit))
        .collect()
}

/// The diagnostics now: the flow's; with driftwood the log counts and the DEM's step report;
/// with a reference model without driftwood the backwater rise over it ([`backwater`]: the
/// largest rise of the centreline water level, and the centreline distance s where it is).
pub(crate) fn record(model: &Model, reference: Option<&Model>, last_dt: f64) -> Vec<Diagnostic> {
    let mut row = flow_record(model, last_dt);
    if let Some(d) = &model.dem {
        let LogCounts {
            floating,
            grounded,
            trapped,
            passed,
            supplied,
        } = LogCounts::of(&slot_statuses(d));
        let clusters = d.system.contact_clusters();
        let jam = clusters
            .size
            .iter()
            .zip(&clusters.touches_obstacle)
            .filter(|(_, &t)| t)
            .map(|(&s, _)| s)
            .max()
            .unwrap_or(0);
        let r = &d.last_report;
        let p = d.system.momentum();
        let accumulation_rate = if supplied > 0 {
            trapped as f64 / supplied as f64
        } else {
            0.0
        };
        row.extend_from_slice(&[
            D::new("logs_supplied", "1", supplied as f64),
            D::new("logs_floating", "1", floating as f64),
            D::new("logs_grounded", "1", grounded as f64),
            D::new("logs_trapped", "1", trapped as f64),
            D::new("logs_passed", "1", passed as f64),
            D::new("accumulation_rate", "1", accumulation_rate),
            D::new("largest_jam", "1", jam as f64),
            D::new("contacts", "1", r.contacts as f64),
            D::new("boundary_contacts", "1", r.boundary_contacts as f64),
            // the sub-step the last flow step took (within the contacts' stability limit)
            D::new(
                "dt_dem",
                "s",
                if r.dt_sub > 0.0 {
                    r.dt_sub
                } else {
                    d.system.dt_dem()
                },
            ),
            D::new("dem_substeps", "1", r.substeps as f64),
            D::new("max_overlap_ratio", "1", r.max_overlap_ratio),
            // over the element's diameter: how far the contact stiffness lets a jam into a pier
            D::new(
                "max_boundary_overlap_ratio",
                "1",
                r.max_boundary_overlap_ratio,
            ),
            D::new("drag_impulse_x", "N s", d.drag_impulse_total[0]),
            D::new("drag_impulse_y", "N s", d.drag_impulse_total[1]),
            D::new("log_momentum_x", "kg m s-1", p[0]),
            D::new("log_momentum_y", "kg m s-1", p[1]),
        ]);
    }
    if let Some(r) = reference {
        let (rise, s) = backwater(model, r);
        row.extend_from_slice(&[
            D::new("backwater_rise", "m", rise),
            D::new("backwater_rise_s", "m", s),
        ]);
    }
    row
}

/// Backwater against a reference run on the same grid: the largest rise of the centreline
/// water level of `model` over that of `reference`, max over rows of (z_s − z_s,ref), where
/// both are wet [m], and the centreline distance s of that row [m]. A jam raises the level
/// upstream of itself and lowers it downstream, so the maximum sits upstream of the jam.
/// (0, NaN) when no row is wet in both.
pub(crate) fn backwater(model: &Model, reference: &Model) -> (f64, f64) {
    let (s, level) = centreline_profile(model);
    let (_, level_ref) = centreline_profile(reference);
    let mut best = (f64::NEG_INFINITY, f64::NAN);
    for ((&s, &a), &b) in s.iter().zip(&level).zip(&level_ref) {
        if a.is_finite() && b.is_finite() && a - b > best.0 {
            best = (a - b, s);
        }
    }
    if best.0.is_finite() {
        best
    } else {
        (0.0, f64::NAN)
    }
}

fn flow_record(model: &Model, last_dt: f64) -> Vec<Diagnostic> {
    let area = &model.grid.metrics.area;
    let b = model.solver.volumes;
    let dry = model.solver.params.dry_depth;
    let (mut vmax, mut wet) = (0.0f64, 0usize);
    for c in 0..model.grid.n_cells() {
        if model.state.h[c] > dry {
            wet += 1;
            let (u, v) = model.state.velocity(c, dry);
            vmax = vmax.max(u.hypot(v));
        }
    }
    let q_in = match &model.solver.upstream {
        crate::flow::Upstream::Discharge { hydrograph, .. } => hydrograph.at(model.time_s),
        crate::flow::Upstream::Wall => 0.0,
    };
    vec![
        D::new("dt", "s", last_dt),
        D::new("volume", "m3", model.state.volume(area)),
        D::new("inflow_volume", "m3", b.inflow_m3),
        D::new("outflow_volume", "m3", b.outflow_m3),
        D::new("mass_error", "1", model.mass_error()),
        D::new("inflow_discharge", "m3 s-1", q_in),
        D::new("max_speed", "m s-1", vmax),
        D::new("wet_cells", "1", wet as f64),
    ]
}

/// Water level along the centreline: for each row i, (s [m], mean level of the wet cells of
/// the middle column(s) [m]). NaN where the centre is dry.
pub fn centreline_profile(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let g = &model.grid;
    let dry = model.solver.params.dry_depth;
    let cols: Vec<usize> = if g.nj % 2 == 0 {
        vec![g.nj / 2 - 1, g.nj / 2]
    } else {
        vec![g.nj / 2]
    };
    let mut s = Vec::with_capacity(g.ni);
    let mut level = Vec::with_capacity(g.ni);
    for i in 0..g.ni {
        s.push(0.5 * (g.s_rows[i] + g.s_rows[i + 1]));
        let wet: Vec<f64> = cols
            .iter()
            .map(|&j| g.cell(i, j))
            .filter(|&c| model.state.h[c] > dry)
            .map(|c| model.state.h[c] + g.z_bed[c])
            .collect();
        level.push(if wet.is_empty() {
            f64::NAN
        } else {
            wet.iter().sum::<f64>() / wet.len() as f64
        });
    }
    (s, level)
}
