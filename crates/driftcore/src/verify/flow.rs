//! The flow cases: the scenes of `scenes/verification/` (compiled in, so the command works from
//! any directory), the overrides of each level, and the measurement of each against its exact
//! solution from [`crate::analytic`] (SWASHES: Delestre et al. 2013).
//!
//! The set-ups are public so that `tests/flow_validation.rs` runs exactly these levels and
//! asserts its bounds on what they measure.
use super::{Case, CaseKind, CaseRow, LevelOutcome};
use crate::analytic;
use crate::error::Result;
use crate::{Scene, Simulation};
use std::path::Path;
use std::time::Instant;

/// Gravity of the verification scenes [m/s²] (the scene default).
pub const G: f64 = 9.81;

/// The verification scenes, compiled in: (file name, text).
macro_rules! scenes {
    ($($file:literal),* $(,)?) => {
        &[$(($file, include_str!(concat!("../../../../scenes/verification/", $file)))),*]
    };
}
const SCENES: &[(&str, &str)] = scenes![
    "lake_at_rest.toml",
    "stoker.toml",
    "ritter.toml",
    "bump_subcritical.toml",
    "bump_transcritical.toml",
    "macdonald.toml",
    "macdonald_supercritical.toml",
    "macdonald_jump.toml",
    "macdonald_near_critical.toml",
    "dam_break_step.toml",
    "thacker.toml",
    "thacker_1d.toml",
    "thacker_radial.toml",
    "uniform_straight.toml",
    "uniform_meander.toml",
];

/// The verification scene `file` (e.g. `stoker.toml`) with `key = value` overrides.
///
/// # Panics
/// If `file` is not one of the compiled-in scenes (a programming error).
pub fn scene(file: &str, overrides: &[(&str, String)]) -> Result<Scene> {
    let text = SCENES
        .iter()
        .find(|(name, _)| *name == file)
        .map(|(_, text)| *text)
        .unwrap_or_else(|| panic!("no verification scene {file}"));
    let mut s = Scene::from_toml(
        text,
        &format!("scenes/verification/{file}"),
        Path::new("scenes/verification"),
    )?;
    for (k, v) in overrides {
        s = s.with_override(k, v)?;
    }
    Ok(s)
}

/// A built and finished run with its total wall time (spin-up included) and steps.
pub struct Run {
    pub sim: Simulation,
    pub wall_s: f64,
    pub steps: u64,
}

impl Run {
    /// The outcome of this run (its cells, steps and wall time) with the measured errors.
    fn outcome(&self, l1: f64, linf: f64, extra: Vec<(&'static str, f64)>) -> LevelOutcome {
        LevelOutcome {
            cells_or_elements: self.sim.model.grid.n_cells(),
            steps: self.steps,
            wall_s: self.wall_s,
            l1,
            linf,
            extra,
        }
    }

    /// The extras `converged` (1 if the spin-up met its tolerance) and `residual_ms` (max
    /// |∂h/∂t| at the end of the spin-up).
    fn spinup_extras(&self) -> [(&'static str, f64); 2] {
        let converged = self.sim.spinup.is_some_and(|s| s.converged);
        let residual = self.sim.spinup.map_or(f64::NAN, |s| s.max_dhdt_ms);
        [
            ("converged", f64::from(u8::from(converged))),
            ("residual_ms", residual),
        ]
    }
}

/// The override of a level of `n` cells along the channel.
fn along(n: usize) -> (&'static str, String) {
    ("grid.cells_along", n.to_string())
}

/// [`run_scene`] with the level's `overrides` followed by the caller's `extra` ones.
fn run_scene_with<'a>(
    file: &str,
    mut overrides: Vec<(&'a str, String)>,
    extra: &[(&'a str, String)],
) -> Result<Run> {
    overrides.extend_from_slice(extra);
    run_scene(file, &overrides)
}

/// Builds (and spins up) the scene and runs it to its end time.
pub(crate) fn run_scene(file: &str, overrides: &[(&str, String)]) -> Result<Run> {
    let started = Instant::now();
    let mut sim = Simulation::new(scene(file, overrides)?)?;
    sim.run(|_| true)?;
    let steps = sim.steps + sim.spinup.map_or(0, |s| s.steps);
    Ok(Run {
        sim,
        wall_s: started.elapsed().as_secs_f64(),
        steps,
    })
}

/// Area-weighted L1 and L∞ of numeric − exact over the cells where `mask` holds.
pub(crate) fn l1_linf(
    numeric: &[f64],
    exact: &[f64],
    area: &[f64],
    mask: impl Fn(usize) -> bool,
) -> (f64, f64) {
    let w: Vec<f64> = (0..area.len())
        .map(|c| if mask(c) { area[c] } else { 0.0 })
        .collect();
    analytic::norms(numeric, exact, &w)
}

/// L1 and L∞ over every cell of the depth of `m` against `exact_h(x, y)` at the cell centres [m].
fn depth_norms(m: &crate::Model, exact_h: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    let metrics = &m.grid.metrics;
    let he: Vec<f64> = (0..m.grid.n_cells())
        .map(|c| exact_h(metrics.xc[c], metrics.yc[c]))
        .collect();
    l1_linf(&m.state.h, &he, &metrics.area, |_| true)
}

/// The downstream-most place where the depth `h` falls through `level` (h[c] ≥ level >
/// h[c + 1]), linearly interpolated between the cell centres `xc` [m]; NaN if nowhere.
fn last_falling_crossing(h: &[f64], xc: &[f64], level: f64) -> f64 {
    (0..h.len() - 1)
        .rev()
        .find(|&c| h[c] >= level && h[c + 1] < level)
        .map(|c| {
            let (a, b) = (h[c], h[c + 1]);
            xc[c] + (a - level) / (a - b) * (xc[c + 1] - xc[c])
        })
        .unwrap_or(f64::NAN)
}

// ----- lake at rest -------------------------------------------------------------------------

/// The free-surface level h + z_b of every cell [m].
fn free_surface(m: &crate::Model) -> Vec<f64> {
    (0..m.grid.n_cells())
        .map(|c| m.state.h[c] + m.grid.z_bed[c])
        .collect()
}

/// Flow steps of the lake at rest.
pub const LAKE_STEPS: usize = 1000;

/// Lake at rest around an emerged island on a distorted meander grid (well-balancing), `n`
/// cells along and n/5 across, [`LAKE_STEPS`] steps: L1 (over wet cells) and L∞ of the change
/// of the free-surface level [m]; extras `max_speed_ms` and `dry_cells` (of the initial state).
pub fn lake_at_rest(n: usize) -> Result<LevelOutcome> {
    let started = Instant::now();
    let mut sim = Simulation::new(scene(
        "lake_at_rest.toml",
        &[along(n), ("grid.cells_across", (n / 5).to_string())],
    )?)?;
    let m = &sim.model;
    let dry_cells = (0..m.grid.n_cells())
        .filter(|&c| m.state.h[c] == 0.0)
        .count();
    let level0 = free_surface(m);
    for _ in 0..LAKE_STEPS {
        sim.step()?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let m = &sim.model;
    let dry = m.solver.params.dry_depth;
    let level = free_surface(m);
    let (l1, linf) = l1_linf(&level, &level0, &m.grid.metrics.area, |c| {
        m.state.h[c] > 0.0
    });
    let max_speed = (0..m.grid.n_cells())
        .map(|c| {
            let (u, v) = m.state.velocity(c, dry);
            u.hypot(v)
        })
        .fold(0.0, f64::max);
    Ok(LevelOutcome {
        cells_or_elements: m.grid.n_cells(),
        steps: sim.steps,
        wall_s,
        l1,
        linf,
        extra: vec![("max_speed_ms", max_speed), ("dry_cells", dry_cells as f64)],
    })
}

// ----- dam breaks ---------------------------------------------------------------------------

/// Depths of the dam breaks [m]: left, and right (Stoker; Ritter's is 0), dam at 5 m in 10 m.
pub(crate) const DAM_H_LEFT: f64 = 0.005;
pub const STOKER_H_RIGHT: f64 = 0.001;
const DAM_X: f64 = 5.0;
const DAM_LENGTH: f64 = 10.0;

/// A dam break (`stoker.toml` with `h_right > 0`, else `ritter.toml`) at `n` cells, t = 6 s:
/// L1 and L∞ of the depth [m]; extra `front_cells`, the distance of the front (the shock at
/// the mean of h_m and h_r; the dry front at 1 % of h_l) from the exact one, in cells.
pub fn dam_break(n: usize, h_right: f64) -> Result<LevelOutcome> {
    dam_break_with(n, h_right, &[])
}

/// [`dam_break`] with further scene overrides.
pub fn dam_break_with(n: usize, h_right: f64, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let file = if h_right > 0.0 {
        "stoker.toml"
    } else {
        "ritter.toml"
    };
    let run = run_scene_with(file, vec![along(n)], extra)?;
    let m = &run.sim.model;
    let t = m.time_s;
    let h_left = DAM_H_LEFT;
    let exact_h = |x: f64| {
        if h_right > 0.0 {
            analytic::stoker(x, t, DAM_X, h_left, h_right, G).0
        } else {
            analytic::ritter(x, t, DAM_X, h_left, G).0
        }
    };
    let (l1, linf) = depth_norms(m, |x, _| exact_h(x));
    let dx = DAM_LENGTH / n as f64;
    let threshold = if h_right > 0.0 {
        0.5 * (analytic::stoker_state(h_left, h_right, G).h_m + h_right)
    } else {
        1e-2 * h_left
    };
    let front = last_falling_crossing(&m.state.h, &m.grid.metrics.xc, threshold);
    // The exact crossing on a fine sampling of the analytic profile.
    let fine = 100_000;
    let mut exact_front = f64::NAN;
    for k in 0..fine {
        let xa = DAM_LENGTH * k as f64 / fine as f64;
        let xb = DAM_LENGTH * (k + 1) as f64 / fine as f64;
        if exact_h(xa) >= threshold && exact_h(xb) < threshold {
            exact_front = xa;
        }
    }
    Ok(run.outcome(
        l1,
        linf,
        vec![("front_cells", (front - exact_front).abs() / dx)],
    ))
}

/// The dam break over a step of `dam_break_step.toml`: still water at level 1 m over z = 0 left
/// of x = 10 m, at level 0.6 m over the 0.1 m step right of it.
pub fn step_dam_break_solution() -> analytic::StepDamBreak {
    analytic::StepDamBreak::new(1.0, 0.0, 0.5, 0.1, G)
}

/// Position of the step and the dam of `dam_break_step.toml` [m].
pub(crate) const STEP_X: f64 = 10.0;

/// The dam break over a step at `n` cells, t = 1.5 s, with the step faces' flux `bed_steps`
/// (`flow.bed_steps`: "energy" or "hydrostatic"): L1 and L∞ of the depth [m]; extras
/// `h1_error`, `h2_error` (the depths of the cells 2 cells either side of the step against the
/// exact states 1 and 2 [m]) and `shock_cells` (distance of the shock, where the depth crosses
/// the mean of h₂ and h_R, from the exact one, in cells).
pub fn step_dam_break(n: usize, bed_steps: &str) -> Result<LevelOutcome> {
    step_dam_break_with(n, bed_steps, &[])
}

/// [`step_dam_break`] with further scene overrides.
pub fn step_dam_break_with(
    n: usize,
    bed_steps: &str,
    extra: &[(&str, String)],
) -> Result<LevelOutcome> {
    let ex = step_dam_break_solution();
    let run = run_scene_with(
        "dam_break_step.toml",
        vec![along(n), ("flow.bed_steps", format!("\"{bed_steps}\""))],
        extra,
    )?;
    let m = &run.sim.model;
    let t = m.time_s;
    let xc = &m.grid.metrics.xc;
    let (l1, linf) = depth_norms(m, |x, _| ex.sample(x, t, STEP_X).0);
    let dx = 20.0 / n as f64;
    // The cells a few cells either side of the step (the states are constant there).
    let left = xc.iter().position(|&x| x > STEP_X - 2.5 * dx).unwrap_or(0);
    let right = xc.iter().position(|&x| x > STEP_X + 2.0 * dx).unwrap_or(0);
    let mid = 0.5 * (ex.h2 + ex.h_right);
    let shock = last_falling_crossing(&m.state.h, xc, mid);
    let exact_shock = STEP_X + ex.shock_speed * t;
    Ok(run.outcome(
        l1,
        linf,
        vec![
            ("h1_error", m.state.h[left] - ex.h1),
            ("h2_error", m.state.h[right] - ex.h2),
            ("shock_cells", (shock - exact_shock).abs() / dx),
        ],
    ))
}

// ----- steady cases -------------------------------------------------------------------------

/// Unit discharges of the steady cases [m²/s].
pub const SUBCRITICAL_Q: f64 = 4.42;
pub(crate) const SUBCRITICAL_H_OUT: f64 = 2.0;
pub const MACDONALD_Q: f64 = 2.0;

/// The MacDonald case of `macdonald.toml`: L = 1000 m, q = 2 m²/s, n = 0.033, depth × 1.5.
pub(crate) fn macdonald_solution() -> analytic::MacDonald {
    analytic::MacDonald::with_depth_scale(1000.0, MACDONALD_Q, 0.033, G, 1.5)
}

/// A steady case spun up to its steady state at `n` cells with the given scheme order: L1 and
/// L∞ of the depth [m] against `exact_h(x)`; extras `l1_q` (L1 of the unit discharge against
/// `q` [m²/s]) and `converged` (1 if the spin-up met its tolerance).
pub fn steady(
    file: &str,
    n: usize,
    order: u8,
    exact_h: impl Fn(f64) -> f64,
    q: f64,
) -> Result<LevelOutcome> {
    steady_with(file, n, order, exact_h, q, &[])
}

/// [`steady`] with further scene overrides.
pub fn steady_with(
    file: &str,
    n: usize,
    order: u8,
    exact_h: impl Fn(f64) -> f64,
    q: f64,
    extra: &[(&str, String)],
) -> Result<LevelOutcome> {
    let run = run_scene_with(
        file,
        vec![along(n), ("flow.order", order.to_string())],
        extra,
    )?;
    let m = &run.sim.model;
    let (l1, linf) = depth_norms(m, |x, _| exact_h(x));
    let (l1q, _) = l1_linf(
        &m.state.hu,
        &vec![q; m.grid.n_cells()],
        &m.grid.metrics.area,
        |_| true,
    );
    let mut extras = vec![("l1_q", l1q)];
    extras.extend(run.spinup_extras());
    Ok(run.outcome(l1, linf, extras))
}

/// The supercritical MacDonald case of `macdonald_supercritical.toml`: L = 100 m, q = 2 m²/s,
/// n = 0.033, the SWASHES short-domain profile with the depth × 0.8 (Froude 1.40 to 1.95).
pub fn macdonald_supercritical_solution() -> analytic::MacDonald {
    supercritical_profile(0.8)
}

/// The SWASHES short-domain supercritical profile (L = 100 m, q = 2 m²/s, n = 0.033) with its
/// depth × `depth_scale`.
fn supercritical_profile(depth_scale: f64) -> analytic::MacDonald {
    analytic::MacDonald::with_profile(
        100.0,
        MACDONALD_Q,
        0.033,
        G,
        depth_scale,
        analytic::MacDonaldProfile::Supercritical,
    )
}

/// The MacDonald case with a jump of `macdonald_jump.toml`: L = 100 m, q = 2 m²/s,
/// n = 0.0328, jump at 200/3 m.
pub(crate) fn macdonald_jump_solution() -> analytic::MacDonald {
    analytic::MacDonald::with_profile(
        100.0,
        MACDONALD_Q,
        0.0328,
        G,
        1.0,
        analytic::MacDonaldProfile::SubSuperSubJump,
    )
}

/// The SWASHES long channel itself (depth scale 1, both ends at Froude 0.987).
pub(crate) fn macdonald_near_critical_solution() -> analytic::MacDonald {
    analytic::MacDonald::new(1000.0, MACDONALD_Q, 0.033, G)
}

/// Supercritical MacDonald flow (discharge and depth in, free outflow), scheme order 2.
pub fn macdonald_supercritical(n: usize) -> Result<LevelOutcome> {
    steady_macdonald(
        "macdonald_supercritical.toml",
        &macdonald_supercritical_solution(),
        n,
        2,
    )
}

/// The SWASHES supercritical profile itself (depth scale 1, Froude 1.00004 at both ends).
pub(crate) fn macdonald_steep_solution() -> analytic::MacDonald {
    supercritical_profile(1.0)
}

/// `macdonald_supercritical.toml` at depth scale 1 ([`macdonald_steep_solution`]), spun up
/// for 600 s from the uniform inflow state h(0) everywhere (discharge and h(0) given at the
/// inflow), scheme order 2, with further scene overrides `extra`.
pub(crate) fn macdonald_steep_with(n: usize, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let mac = macdonald_steep_solution();
    let h0 = mac.depth(0.0);
    let mut overrides = vec![
        ("bed.features[0].depth_scale", "1.0".to_string()),
        ("initial.depth_m", format!("{h0:e}")),
        (
            "initial.velocity_ms",
            format!("[{:e}, 0.0]", MACDONALD_Q / h0),
        ),
        ("boundaries.upstream.depth_m", format!("{h0:e}")),
        ("initial.spinup_s", "600.0".to_string()),
    ];
    overrides.extend_from_slice(extra);
    steady_with(
        "macdonald_supercritical.toml",
        n,
        2,
        |x| mac.depth(x),
        MACDONALD_Q,
        &overrides,
    )
}

/// [`macdonald_steep_with`] without further overrides.
pub fn macdonald_steep(n: usize) -> Result<LevelOutcome> {
    macdonald_steep_with(n, &[])
}

/// MacDonald flow with both ends at Froude 0.987, scheme order 2.
pub fn macdonald_near_critical(n: usize) -> Result<LevelOutcome> {
    steady_macdonald(
        "macdonald_near_critical.toml",
        &macdonald_near_critical_solution(),
        n,
        2,
    )
}

/// [`steady`] for a MacDonald case: the depth of `mac` at the discharge [`MACDONALD_Q`].
fn steady_macdonald(
    file: &str,
    mac: &analytic::MacDonald,
    n: usize,
    order: u8,
) -> Result<LevelOutcome> {
    steady(file, n, order, |x| mac.depth(x), MACDONALD_Q)
}

/// The steady jump of `macdonald_jump.toml` at `n` cells: L1 and L∞ of the depth [m] more than
/// 3 cells from the jump; extras `l1_all`, `l1_q_away`, `jump_cells` (distance of the numerical
/// jump — where the depth crosses the mean of the two conjugate depths — from the exact one, in
/// cells), `converged` and `residual_ms` (max |∂h/∂t| at the end of the spin-up).
pub fn macdonald_jump(n: usize) -> Result<LevelOutcome> {
    let mac = macdonald_jump_solution();
    let xs = mac.jump_position().expect("the jump profile has a jump");
    let (h1, h2) = (mac.depth(xs), mac.depth(xs + 1e-9));
    let run = run_scene("macdonald_jump.toml", &[along(n)])?;
    let mid = 0.5 * (h1 + h2);
    let dx = mac.length_m() / n as f64;
    // The crossing nearest to the exact jump.
    jump_outcome(
        &run,
        dx,
        xs,
        MACDONALD_Q,
        |x| mac.depth(x),
        |h, xc| {
            (0..h.len() - 1)
                .filter(|&c| h[c] < mid && h[c + 1] >= mid)
                .map(|c| {
                    let (a, b) = (h[c], h[c + 1]);
                    xc[c] + (mid - a) / (b - a) * (xc[c + 1] - xc[c])
                })
                .min_by(|a, b| (a - xs).abs().total_cmp(&(b - xs).abs()))
                .unwrap_or(f64::NAN)
        },
    )
}

/// Measures a steady run on cells of length `dx` [m] with an exact jump at `xs` [m] against
/// `exact_h` and the unit discharge `q`, the numerical jump placed by `locate_jump(h, xc)`:
/// see [`macdonald_jump`] and [`transcritical_bump`].
fn jump_outcome(
    run: &Run,
    dx: f64,
    xs: f64,
    q: f64,
    exact_h: impl Fn(f64) -> f64,
    locate_jump: impl FnOnce(&[f64], &[f64]) -> f64,
) -> Result<LevelOutcome> {
    let m = &run.sim.model;
    let xc = &m.grid.metrics.xc;
    let he: Vec<f64> = xc.iter().map(|&x| exact_h(x)).collect();
    let away = |c: usize| (xc[c] - xs).abs() > 3.0 * dx;
    let (l1_all, _) = l1_linf(&m.state.h, &he, &m.grid.metrics.area, |_| true);
    let (l1, linf) = l1_linf(&m.state.h, &he, &m.grid.metrics.area, away);
    let (l1q, _) = l1_linf(&m.state.hu, &vec![q; he.len()], &m.grid.metrics.area, away);
    let jump = locate_jump(&m.state.h, xc);
    let mut extras = vec![
        ("l1_all", l1_all),
        ("l1_q_away", l1q),
        ("jump_cells", (jump - xs).abs() / dx),
    ];
    extras.extend(run.spinup_extras());
    Ok(run.outcome(l1, linf, extras))
}

/// Subcritical flow over a bump (SWASHES 3.1.3), second order.
pub fn subcritical_bump(n: usize) -> Result<LevelOutcome> {
    steady(
        "bump_subcritical.toml",
        n,
        2,
        |x| analytic::subcritical_bump(x, SUBCRITICAL_Q, SUBCRITICAL_H_OUT, G),
        SUBCRITICAL_Q,
    )
}

/// MacDonald's steady flow with Manning friction, scheme order 2.
pub fn macdonald_2(n: usize) -> Result<LevelOutcome> {
    steady_macdonald("macdonald.toml", &macdonald_solution(), n, 2)
}

/// The same, first order.
pub fn macdonald_1(n: usize) -> Result<LevelOutcome> {
    steady_macdonald("macdonald.toml", &macdonald_solution(), n, 1)
}

/// Unit discharge and outlet depth of the transcritical bump [m²/s, m].
pub const TRANSCRITICAL_Q: f64 = 0.18;
pub(crate) const TRANSCRITICAL_H_OUT: f64 = 0.33;

/// Transcritical flow over a bump with a shock (SWASHES 3.1.3) at `n` cells. The error of a
/// shock concentrates in the cell that straddles it and does not converge in L1; so L1 and L∞
/// of the depth [m] are taken *away from the jump* (more than 3 cells from it); extras
/// `l1_all` (L1 over every cell), `l1_q_away` (L1 of q away from the jump) and `jump_cells`
/// (distance of the jump from the exact one, in cells).
pub fn transcritical_bump(n: usize) -> Result<LevelOutcome> {
    transcritical_bump_with(n, &[])
}

/// [`transcritical_bump`] with further scene overrides.
pub(crate) fn transcritical_bump_with(n: usize, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let tb = analytic::TranscriticalBump::new(TRANSCRITICAL_Q, TRANSCRITICAL_H_OUT, G);
    let xs = tb.jump_position();
    let (h1, h2) = tb.jump_depths();
    let run = run_scene_with("bump_transcritical.toml", vec![along(n)], extra)?;
    let dx = analytic::BUMP_CHANNEL_LENGTH_M / n as f64;
    let mid = 0.5 * (h1 + h2);
    // The first crossing downstream of the bump's crest region (x > 10 m).
    jump_outcome(
        &run,
        dx,
        xs,
        TRANSCRITICAL_Q,
        |x| tb.depth(x),
        |h, xc| {
            (0..h.len() - 1)
                .find(|&c| xc[c] > 10.0 && h[c] < mid && h[c + 1] >= mid)
                .map(|c| {
                    let (a, b) = (h[c], h[c + 1]);
                    xc[c] + (mid - a) / (b - a) * dx
                })
                .unwrap_or(f64::NAN)
        },
    )
}

// ----- Thacker --------------------------------------------------------------------------------

/// Thacker's planar surface in a paraboloid (SWASHES 4.2.2) on n × n cells after one period:
/// L1 and L∞ of the depth [m]; extra `mass_error` (relative volume error of the closed basin).
pub fn thacker(n: usize) -> Result<LevelOutcome> {
    thacker_with(n, &[])
}

/// [`thacker`] with further scene overrides.
pub fn thacker_with(n: usize, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let th = analytic::ThackerPlanar::default_swashes(G);
    bowl("thacker.toml", n, extra, |x, y, t| th.state(x, y, t).0)
}

/// Thacker's radially symmetric paraboloid (SWASHES 4.2.1, curved surface, `initial.kind =
/// "surface"`) on n × n cells after one period: L1 and L∞ of the depth [m]; extra
/// `mass_error`.
pub fn thacker_radial(n: usize) -> Result<LevelOutcome> {
    thacker_radial_with(n, &[])
}

/// [`thacker_radial`] with further scene overrides.
pub(crate) fn thacker_radial_with(n: usize, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let th = analytic::ThackerRadial::default_swashes(G);
    bowl("thacker_radial.toml", n, extra, |x, y, t| {
        th.state(x, y, t).0
    })
}

/// Where the depth `depth` is reached along the first row of cells, interpolated between cell
/// centres: the x of the first rise through it from the left and of the last fall through it
/// (NaN where there is none).
pub fn depth_contours(grid: &crate::grid::Grid, h: &[f64], depth: f64) -> (f64, f64) {
    let (xc, nj) = (&grid.metrics.xc, grid.nj);
    let row: Vec<(f64, f64)> = (0..grid.ni).map(|i| (xc[i * nj], h[i * nj])).collect();
    let crossing = |w: &[(f64, f64)]| {
        let ((xa, ha), (xb, hb)) = (w[0], w[1]);
        xa + (depth - ha) / (hb - ha) * (xb - xa)
    };
    let left = row
        .windows(2)
        .find(|w| w[0].1 < depth && w[1].1 >= depth)
        .map_or(f64::NAN, crossing);
    let right = row
        .windows(2)
        .rev()
        .find(|w| w[0].1 >= depth && w[1].1 < depth)
        .map_or(f64::NAN, crossing);
    (left, right)
}

/// Thacker's planar surface in a 1-D parabola (SWASHES, `thacker_1d.toml`) at `n` cells along
/// after one period: L1 and L∞ of the depth [m] against [`analytic::ThackerParabola`]; extras
/// `mass_error` (relative volume error of the closed basin) and `contour_cells` (the larger
/// distance of the left and right 1 %-of-h0 contours of the first row from the exact ones, in
/// cells; the positions of the moving shorelines).
pub fn thacker_1d(n: usize) -> Result<LevelOutcome> {
    thacker_1d_with(n, &[])
}

/// [`thacker_1d`] with further scene overrides.
pub(crate) fn thacker_1d_with(n: usize, extra: &[(&str, String)]) -> Result<LevelOutcome> {
    let run = run_scene_with("thacker_1d.toml", vec![along(n)], extra)?;
    let th = analytic::ThackerParabola::default_swashes(G);
    let m = &run.sim.model;
    let t = m.time_s;
    let (l1, linf) = depth_norms(m, |x, _| th.state(x, t).0);
    let depth = 0.01 * th.h0;
    let (left, right) = depth_contours(&m.grid, &m.state.h, depth);
    let (left_exact, right_exact) = th.depth_contour(depth, t);
    let dx = th.l / n as f64;
    let contour = ((left - left_exact).abs().max((right - right_exact).abs())) / dx;
    Ok(run.outcome(
        l1,
        linf,
        vec![("mass_error", m.mass_error()), ("contour_cells", contour)],
    ))
}

/// A Thacker bowl `file` on n × n cells with `extra` overrides, against the exact depth
/// `exact_h(x, y, t)` at its end time.
fn bowl(
    file: &str,
    n: usize,
    extra: &[(&str, String)],
    exact_h: impl Fn(f64, f64, f64) -> f64,
) -> Result<LevelOutcome> {
    let run = run_scene_with(
        file,
        vec![along(n), ("grid.cells_across", n.to_string())],
        extra,
    )?;
    let m = &run.sim.model;
    let t = m.time_s;
    let (l1, linf) = depth_norms(m, |x, y| exact_h(x, y, t));
    Ok(run.outcome(l1, linf, vec![("mass_error", m.mass_error())]))
}

// ----- uniform flow ---------------------------------------------------------------------------

/// Normal depth of the uniform-flow scenes [m]: Q = 200 m³/s, W = 50 m, S = 0.01, n = 0.04,
/// wide-channel Manning.
pub fn uniform_normal_depth() -> f64 {
    analytic::normal_depth_rectangular(200.0, 50.0, 0.01, 0.04, true)
}

/// Uniform flow at normal depth (`uniform_straight.toml` or `uniform_meander.toml`), `n` cells
/// along and n/10 across (n/20 in the meander): relative deviation of the section-mean depth
/// from the normal depth over the rows of the middle 60 % of the channel, L1 = mean over the
/// rows, L∞ = worst row [-]; extra `mass_error`.
pub fn uniform_flow(file: &str, n: usize, across: usize) -> Result<LevelOutcome> {
    let run = run_scene(file, &[along(n), ("grid.cells_across", across.to_string())])?;
    let m = &run.sim.model;
    let hn = uniform_normal_depth();
    let (ni, nj) = (m.grid.ni, m.grid.nj);
    let (mut worst, mut sum, mut rows): (f64, f64, usize) = (0.0, 0.0, 0);
    for i in ni / 5..ni - ni / 5 {
        let (mut a, mut ha) = (0.0, 0.0);
        for j in 0..nj {
            let c = i * nj + j;
            a += m.grid.metrics.area[c];
            ha += m.grid.metrics.area[c] * m.state.h[c];
        }
        let dev = (ha / a - hn).abs() / hn;
        worst = worst.max(dev);
        sum += dev;
        rows += 1;
    }
    Ok(run.outcome(
        sum / rows as f64,
        worst,
        vec![("mass_error", m.mass_error())],
    ))
}

/// The flow cases of the table: one row per case (cases of one family share their levels).
pub fn cases() -> Vec<Case> {
    #[rustfmt::skip]
    let rows: &[CaseRow] = &[
        ("lake_at_rest", "order 2", "cells along", &[80, 160], &[80], false, lake_at_rest, "change of the free-surface level after 1000 steps [m], wet cells (round-off)"),
        ("stoker", "order 2", "cells along", &[100, 200, 400, 800], &[100, 200, 400], true, |n| dam_break(n, STOKER_H_RIGHT), "depth at t = 6 s [m]"),
        ("ritter", "order 2", "cells along", &[100, 200, 400, 800], &[100, 200, 400], true, |n| dam_break(n, 0.0), "depth at t = 6 s [m]"),
        ("bump_subcritical", "order 2", "cells along", &[50, 100, 200], &[25, 50, 100], true, subcritical_bump, "steady depth [m]"),
        ("bump_transcritical", "order 2", "cells along", &[50, 100, 200, 400], &[50, 100, 200], true, transcritical_bump, "steady depth more than 3 cells from the jump [m]"),
        ("macdonald", "order 1", "cells along", &[25, 50, 100, 200], &[25, 50, 100], true, macdonald_1, "steady depth [m]"),
        ("macdonald", "order 2", "cells along", &[25, 50, 100, 200], &[25, 50, 100], true, macdonald_2, "steady depth [m]"),
        ("macdonald_supercritical", "order 2", "cells along", &[50, 100, 200, 400], &[50, 100, 200], true, macdonald_supercritical, "steady depth [m] (supercritical, depth and discharge in, free out)"),
        ("macdonald_near_critical", "order 2", "cells along", &[50, 100, 200, 400], &[50, 100, 200], true, macdonald_near_critical, "steady depth [m] (both ends at Froude 0.987, stage out)"),
        ("macdonald_froude_one", "order 2", "cells along", &[100, 200, 400], &[100, 200], true, macdonald_steep, "steady depth [m] (the SWASHES supercritical profile, Froude 1.00004 at both ends, spun up from its inflow state)"),
        ("macdonald_jump", "order 2", "cells along", &[100, 200, 400], &[50, 100], true, macdonald_jump, "steady depth more than 3 cells from the jump [m] (sub, super, jump, sub)"),
        ("dam_break_step", "order 2", "cells along", &[100, 200, 400, 800], &[100, 200, 400], true, |n| step_dam_break(n, "energy"), "depth at t = 1.5 s [m] (dam break over a 0.1 m step, energy contact at the step)"),
        ("dam_break_step", "order 2, bed_steps hydrostatic", "cells along", &[100, 200, 400, 800], &[100, 200, 400], true, |n| step_dam_break(n, "hydrostatic"), "depth at t = 1.5 s [m] (dam break over a 0.1 m step, hydrostatic reconstruction)"),
        ("thacker", "order 2", "cells along (and across)", &[25, 50, 100], &[25, 50], true, thacker, "depth after one period [m]"),
        ("thacker_1d", "order 2", "cells along", &[100, 200, 400, 800], &[50, 100, 200], true, thacker_1d, "depth after one period [m] (1-D parabola, moving shorelines)"),
        ("thacker_radial", "order 2", "cells along (and across)", &[25, 50, 100], &[25, 50], true, thacker_radial, "depth after one period [m] (curved surface, initial.kind = surface)"),
        ("uniform_straight", "order 2", "cells along", &[100, 200], &[50], false, |n| uniform_flow("uniform_straight.toml", n, n / 10), "relative deviation of section-mean depth from normal depth [-]"),
        ("uniform_meander", "order 2", "cells along", &[200, 400], &[100], false, |n| uniform_flow("uniform_meander.toml", n, n / 20), "relative deviation of section-mean depth from normal depth [-]"),
    ];
    Case::table(CaseKind::Flow, rows)
}
