//! The DEM cases, in a prescribed flow field (no flow solver): a head-on collision of two
//! single-element logs (restitution and contact duration of the spring–dashpot, eqs. 3–5,
//! against the input e and the analytic duration, halving dt_dem), a log released in uniform
//! flow (velocity against the solution of the drag ODE, halving dt_dem) and a rotating
//! branched log (its shape, exact to round-off).
use super::{Case, CaseKind, CaseRow, LevelOutcome};
use crate::dem::{
    contact, BranchPosition, ContactMass, DemParams, DemSystem, FluidField, FluidSample, LogClass,
    LogForces, Pose, RootWadShape, Twist,
};
use crate::error::Result;
use std::time::Instant;

/// Uniform water (u, v, depth) on the box `lo..hi`, one reaction cell.
struct Uniform {
    u: f64,
    v: f64,
    depth: f64,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl FluidField for Uniform {
    fn sample(&self, x: f64, y: f64, _hint: usize) -> Option<FluidSample> {
        (x >= self.lo[0] && x < self.hi[0] && y >= self.lo[1] && y < self.hi[1]).then_some(
            FluidSample {
                u: self.u,
                v: self.v,
                depth: self.depth,
                bed: -self.depth,
                cell: 0,
            },
        )
    }
    fn n_cells(&self) -> usize {
        1
    }
}

fn still_water(depth: f64) -> Uniform {
    Uniform {
        u: 0.0,
        v: 0.0,
        depth,
        lo: [-100.0, -100.0],
        hi: [100.0, 100.0],
    }
}

// ----- head-on collision ----------------------------------------------------------------------

/// Input restitution of the collision case [-].
pub(crate) const COLLISION_RESTITUTION: f64 = 0.5;
/// Normal stiffness of the collision case [N/m].
pub(crate) const COLLISION_K_N: f64 = 1e6;

/// A measured head-on collision.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Collision {
    /// Measured restitution −v_after/v_before [-].
    pub restitution: f64,
    /// Measured contact duration [s].
    pub duration_s: f64,
    /// Analytic contact duration of the damped spring with the no-tension clip [s].
    pub duration_exact_s: f64,
    /// DEM sub-steps run.
    pub steps: u64,
    pub elements: usize,
    pub wall_s: f64,
}

impl Collision {
    /// Relative error of the restitution |e/e_input − 1| [-].
    fn restitution_error(&self) -> f64 {
        (self.restitution / COLLISION_RESTITUTION - 1.0).abs()
    }

    /// Relative error of the contact duration |t/t_c − 1| [-].
    fn duration_error(&self) -> f64 {
        (self.duration_s / self.duration_exact_s - 1.0).abs()
    }

    /// The outcome of this collision with `err` as L1 and L∞ (one number).
    fn outcome(&self, err: f64, extra: Vec<(&'static str, f64)>) -> LevelOutcome {
        LevelOutcome {
            cells_or_elements: self.elements,
            steps: self.steps,
            wall_s: self.wall_s,
            l1: err,
            linf: err,
            extra,
        }
    }
}

/// Two single-element logs (d = 0.2 m, no drag) meet head-on at 0.5 m/s each, element-mass
/// damping so that the input e is exact; dt_dem = t_c / `steps_per_contact`. The contact
/// begins and ends where the interpolated overlap changes sign (positions move linearly
/// within a sub-step).
pub(crate) fn collision(steps_per_contact: usize) -> Result<Collision> {
    let started = Instant::now();
    let e = COLLISION_RESTITUTION;
    let class = LogClass::stem("ball", 0.2, 0.2, 0.7).with_drag_coefficient(0.0);
    let m = class.build(1000.0, 9.81)?.element_mass;
    let m_star = 0.5 * m;
    let zeta = contact::damping_ratio_for_restitution(e);
    let t_c = contact::contact_duration(COLLISION_K_N, m_star, zeta);
    let params = DemParams {
        k_n: COLLISION_K_N,
        restitution: e,
        damping_mass: ContactMass::Element,
        friction: 0.0,
        dt_dem: Some(t_c / steps_per_contact as f64),
        // the analytic solutions are those of eqs. 1–10 alone
        forces: LogForces::PAPER,
        ..DemParams::default()
    };
    let mut dem = DemSystem::new(params, vec![class], vec![], vec![])?;
    // 5 mm apart: the contact starts after 5 ms.
    for (x, vx) in [(-0.1025, 0.5), (0.1025, -0.5)] {
        dem.add_log(
            0,
            Pose {
                x,
                y: 0.0,
                theta: 0.0,
            },
            Twist {
                vx,
                ..Default::default()
            },
        )?;
    }
    let overlap = |d: &DemSystem| {
        let p = d.element_position(0);
        let q = d.element_position(1);
        0.5 * (d.element_diameter(0) + d.element_diameter(1))
            - ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    };
    let approach = |d: &DemSystem| d.twist(0).vx - d.twist(1).vx;
    let field = still_water(5.0);
    let dt = dem.dt_dem();
    let mut reaction = vec![[0.0; 2]; 1];
    let v0 = approach(&dem);
    let mut prev = overlap(&dem);
    let (mut t_on, mut t_off) = (f64::NAN, f64::NAN);
    let mut steps = 0u64;
    let limit = 100 * steps_per_contact as u64 + 1_000_000;
    while steps < limit {
        dem.advance(dt, &field, &mut reaction)?;
        steps += 1;
        let d = overlap(&dem);
        let t = steps as f64 * dt;
        if t_on.is_nan() && prev <= 0.0 && d > 0.0 {
            t_on = t - dt * d / (d - prev);
        }
        if !t_on.is_nan() && prev > 0.0 && d <= 0.0 {
            t_off = t - dt * d / (d - prev);
            break;
        }
        prev = d;
    }
    // a few more sub-steps to be sure the bodies are free
    for _ in 0..10 {
        dem.advance(dt, &field, &mut reaction)?;
        steps += 1;
    }
    Ok(Collision {
        restitution: -approach(&dem) / v0,
        duration_s: t_off - t_on,
        duration_exact_s: contact::contact_duration(COLLISION_K_N, m_star, dem.damping_ratio()),
        steps,
        elements: dem.n_elements(),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Relative error of the restitution |e/e_input − 1| (L1 = L∞, one number); extras
/// `restitution` and `duration_error`.
pub fn collision_restitution(steps_per_contact: usize) -> Result<LevelOutcome> {
    let c = collision(steps_per_contact)?;
    let extra = vec![
        ("restitution", c.restitution),
        ("duration_error", c.duration_error()),
    ];
    Ok(c.outcome(c.restitution_error(), extra))
}

/// Relative error of the contact duration |t/t_c − 1|; extras `duration_s` and
/// `restitution_error`.
pub(crate) fn collision_duration(steps_per_contact: usize) -> Result<LevelOutcome> {
    let c = collision(steps_per_contact)?;
    let extra = vec![
        ("duration_s", c.duration_s),
        ("restitution_error", c.restitution_error()),
    ];
    Ok(c.outcome(c.duration_error(), extra))
}

/// A DEM of one log of `class` at `pose` moving at `twist`, under `params` with the forces of
/// eqs. 1–10 alone (those of the analytic solutions).
fn one_log(params: DemParams, class: LogClass, pose: Pose, twist: Twist) -> Result<DemSystem> {
    let params = DemParams {
        forces: LogForces::PAPER,
        ..params
    };
    let mut dem = DemSystem::new(params, vec![class], vec![], vec![])?;
    dem.add_log(0, pose, twist)?;
    Ok(dem)
}

// ----- drag relaxation ------------------------------------------------------------------------

/// Flow velocity of the drag case [m/s].
pub(crate) const DRAG_U: f64 = 1.5;

/// A 2 m log (d = 0.2 m, σ/ρ = 0.7) released at rest, oblique, in uniform flow U: each element
/// obeys m dv/dt = c (U − v)², so v(t) = U − U / (1 + U k t), k = c/m; dt_dem = τ / `per_tau`
/// with τ = 1/(kU), one sub-step per call, run to 5τ. L1 = mean and L∞ = max over the
/// sub-steps of |v − v_exact| / U [-].
///
/// The semi-implicit drag (linearised in the relative velocity w = U − v, DEM module docs)
/// integrates this ODE exactly: `w' = w / (1 + k w dt)` is `1/w' = 1/w + k dt`, which is the
/// exact solution sampled at the sub-steps. So the error is round-off at any dt, and the case
/// has no order: it checks the drag law and its update, not a rate.
pub fn drag_relaxation(per_tau: usize) -> Result<LevelOutcome> {
    let started = Instant::now();
    let field = Uniform {
        u: DRAG_U,
        v: 0.0,
        depth: 2.0,
        lo: [-10.0, -10.0],
        hi: [50.0, 10.0],
    };
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let shape = class.build(1000.0, 9.81)?;
    let k = shape.drag_factor / shape.element_mass;
    let tau = 1.0 / (k * DRAG_U);
    let dt = tau / per_tau as f64;
    // No contact can happen; a soft spring lifts the stability limit above dt.
    let params = DemParams {
        k_n: 1.0,
        dt_dem: Some(dt),
        ..DemParams::default()
    };
    let pose = Pose {
        x: 0.0,
        y: 0.0,
        theta: 0.5,
    };
    let mut dem = one_log(params, class, pose, Twist::default())?;
    let mut reaction = vec![[0.0; 2]; 1];
    let n_steps = 5 * per_tau;
    let (mut sum, mut worst) = (0.0, 0.0f64);
    for _ in 0..n_steps {
        dem.advance(dt, &field, &mut reaction)?;
        let t = dem.time_s();
        let exact = DRAG_U - DRAG_U / (1.0 + DRAG_U * k * t);
        let tw = dem.twist(0);
        let err = (tw.vx - exact).hypot(tw.vy) / DRAG_U;
        sum += err;
        worst = worst.max(err);
    }
    Ok(LevelOutcome {
        cells_or_elements: dem.n_elements(),
        steps: n_steps as u64,
        wall_s: started.elapsed().as_secs_f64(),
        l1: sum / n_steps as f64,
        linf: worst,
        extra: vec![("tau_s", tau)],
    })
}

// ----- rigid rotation -------------------------------------------------------------------------

/// A branched tree with a root wad (4 m stem, two branches), spinning at 3 rad/s while
/// drifting in still water for 2 s, dt_dem = t_c / `per_contact` (t_c of the default contact):
/// relative change of the distances between its elements, L1 = mean over the checks (every
/// 100 sub-steps) of the worst pair, L∞ = worst [-]; exact to round-off at any dt. Extra
/// `turned_rad`.
pub fn rigid_rotation(per_contact: usize) -> Result<LevelOutcome> {
    let started = Instant::now();
    let class = LogClass::stem("tree", 4.0, 0.2, 0.7)
        .with_branch(BranchPosition::Fraction(0.8), 35.0, 1.2)
        .with_branch(BranchPosition::Fraction(0.6), -50.0, 0.8)
        .with_root_wad(0.5, RootWadShape::Disc);
    let shape = class.build(1000.0, 9.81)?;
    let params = DemParams {
        dt_fraction: 1.0 / per_contact as f64,
        ..DemParams::default()
    };
    let pose = Pose {
        x: 1.0,
        y: -2.0,
        theta: 0.3,
    };
    let twist = Twist {
        vx: 0.2,
        vy: -0.1,
        omega: 3.0,
    };
    let mut dem = one_log(params, class, pose, twist)?;
    let field = still_water(3.0);
    let n = shape.n_elements;
    let body_dist = |i: usize, j: usize| {
        (shape.offsets[i][0] - shape.offsets[j][0]).hypot(shape.offsets[i][1] - shape.offsets[j][1])
    };
    let mut reaction = vec![[0.0; 2]; 1];
    let slice = 100.0 * dem.dt_dem();
    let checks = (2.0 / slice).ceil() as usize;
    let (mut sum, mut worst_all) = (0.0, 0.0f64);
    for _ in 0..checks {
        dem.advance(slice, &field, &mut reaction)?;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in (i + 1)..n {
                let p = dem.element_position(i);
                let q = dem.element_position(j);
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                worst = worst.max((d / body_dist(i, j) - 1.0).abs());
            }
        }
        sum += worst;
        worst_all = worst_all.max(worst);
    }
    Ok(LevelOutcome {
        cells_or_elements: n,
        steps: 100 * checks as u64,
        wall_s: started.elapsed().as_secs_f64(),
        l1: sum / checks as f64,
        linf: worst_all,
        extra: vec![("turned_rad", dem.pose(0).theta - 0.3)],
    })
}

/// The DEM cases of the table, one row per case.
pub fn cases() -> Vec<Case> {
    #[rustfmt::skip]
    let rows: &[CaseRow] = &[
        ("collision_restitution", "dt halving", "t_c/dt", &[10, 20, 40, 80, 160, 320, 640], &[10, 20, 40, 80], true, collision_restitution, "relative error of the restitution of a head-on collision [-]"),
        ("collision_duration", "dt halving", "t_c/dt", &[10, 20, 40, 80, 160, 320, 640], &[10, 20, 40, 80], true, collision_duration, "relative error of the contact duration of a head-on collision [-]"),
        ("drag_relaxation", "dt halving", "tau/dt", &[4, 8, 16, 32], &[4, 8], false, drag_relaxation, "log velocity against the drag ODE, relative to U (exact update: round-off) [-]"),
        ("rigid_rotation", "dt halving", "t_c/dt", &[20, 40], &[20], false, rigid_rotation, "relative change of element distances of a spinning tree (round-off) [-]"),
    ];
    Case::table(CaseKind::Dem, rows)
}
