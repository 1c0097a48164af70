//! Scenario tests of the whole DEM, by topic; the set-ups are built with one builder,
//! [`Setup`], and run in the synthetic flow fields below.
mod collisions;
mod drag;
mod errors;
mod forces;
mod grounding;
mod jams;
mod local_steps;
mod neighbours;
mod obstacles;
mod rigid_body;
mod supply_exit;
mod timings;

pub(super) use super::contact;
pub(super) use super::*;
pub(super) use crate::error::Error;

/// A synthetic flow field on the box `lo..hi` (None outside) with square cells of `cell` m
/// for the reaction; `f(x, y)` gives (u, v, depth).
pub(crate) struct Field<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    pub f: F,
    /// The forcing of every cell (`FluidField::forcing`); none by default.
    pub forcing: CellForcing,
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
}

impl<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> Field<F> {
    pub fn new(lo: [f64; 2], hi: [f64; 2], cell: f64, f: F) -> Self {
        let nx = ((hi[0] - lo[0]) / cell).ceil() as usize;
        let ny = ((hi[1] - lo[1]) / cell).ceil() as usize;
        Field {
            f,
            forcing: CellForcing::ZERO,
            lo,
            hi,
            cell,
            nx,
            ny,
        }
    }
}

impl<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> FluidField for Field<F> {
    fn sample(&self, x: f64, y: f64, _hint: usize) -> Option<FluidSample> {
        if !(x >= self.lo[0] && x < self.hi[0] && y >= self.lo[1] && y < self.hi[1]) {
            return None;
        }
        let i = (((x - self.lo[0]) / self.cell) as usize).min(self.nx - 1);
        let j = (((y - self.lo[1]) / self.cell) as usize).min(self.ny - 1);
        let (u, v, depth) = (self.f)(x, y);
        Some(FluidSample {
            u,
            v,
            depth,
            bed: -depth,
            cell: i * self.ny + j,
        })
    }
    fn n_cells(&self) -> usize {
        self.nx * self.ny
    }
    fn forcing(&self, _cell: usize) -> CellForcing {
        self.forcing
    }
}

pub(super) fn still(depth: f64) -> Field<impl Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    Field::new([-100.0, -100.0], [100.0, 100.0], 1.0, move |_, _| {
        (0.0, 0.0, depth)
    })
}

pub(super) fn run(
    dem: &mut DemSystem,
    field: &impl FluidField,
    dt_flow: f64,
    t_end: f64,
) -> StepReport {
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut worst = StepReport::default();
    while dem.time_s() < t_end - 1e-12 {
        let r = dem.advance(dt_flow, field, &mut reaction).unwrap();
        worst.max_overlap_ratio = worst.max_overlap_ratio.max(r.max_overlap_ratio);
        worst.max_boundary_overlap_ratio = worst
            .max_boundary_overlap_ratio
            .max(r.max_boundary_overlap_ratio);
        worst.contacts = r.contacts;
        worst.boundary_contacts = r.boundary_contacts;
        worst.passed = r.passed;
        worst.history_overflow += r.history_overflow;
    }
    worst
}

/// Advances `dem` by flow steps of `dt_flow` until it fails, which it must before `t_limit`
/// [s] (`why`, the message if not): the error, which must be about log `log` and contain
/// `says`.
pub(super) fn fails_on_log(
    dem: &mut DemSystem,
    field: &impl FluidField,
    dt_flow: f64,
    t_limit: f64,
    why: &str,
    log: usize,
    says: &str,
) {
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let err = loop {
        match dem.advance(dt_flow, field, &mut reaction) {
            Ok(_) => assert!(dem.time_s() < t_limit, "{why}"),
            Err(e) => break e,
        }
    };
    match err {
        Error::Driftwood {
            log: l, message, ..
        } if l == log => assert!(message.contains(says), "{message}"),
        other => panic!("unexpected error {other:?}"),
    }
}

/// The pose of a log: centre (x, y) \[m\], angle θ \[rad\].
pub(super) fn pose(x: f64, y: f64, theta: f64) -> Pose {
    Pose { x, y, theta }
}

/// The velocity of a log: (v_x, v_y) [m/s], ω [rad/s].
pub(super) fn moving(vx: f64, vy: f64, omega: f64) -> Twist {
    Twist { vx, vy, omega }
}

/// The one builder of the set-ups: parameters, log classes, obstacles, walls, the downstream
/// exit and the logs to add (in order), built into a [`DemSystem`]. The forces on the logs
/// are the paper's ([`LogForces::PAPER`], eqs. 1–2: the scenario tests check eqs. 1–10)
/// whatever `params` says, unless `forces` sets others.
pub(super) struct Setup {
    params: DemParams,
    forces: LogForces,
    classes: Vec<LogClass>,
    obstacles: Vec<Obstacle>,
    walls: Vec<Wall>,
    exit_x: Option<f64>,
    logs: Vec<(Pose, Twist)>,
}

impl Setup {
    /// Logs of class `class` (index 0), default parameters, no obstacle, wall or exit.
    pub(super) fn of(class: LogClass) -> Self {
        Setup {
            params: DemParams::default(),
            forces: LogForces::PAPER,
            classes: vec![class],
            obstacles: vec![],
            walls: vec![],
            exit_x: None,
            logs: vec![],
        }
    }
    pub(super) fn params(mut self, params: DemParams) -> Self {
        self.params = params;
        self
    }
    /// Default parameters but the contact stiffness k_n [N/m].
    pub(super) fn k_n(self, k_n: f64) -> Self {
        self.params(DemParams {
            k_n,
            ..DemParams::default()
        })
    }
    /// The forces on the logs beyond eqs. 1–2.
    pub(super) fn forces(mut self, forces: LogForces) -> Self {
        self.forces = forces;
        self
    }
    pub(super) fn obstacles(mut self, obstacles: Vec<Obstacle>) -> Self {
        self.obstacles = obstacles;
        self
    }
    pub(super) fn walls(mut self, walls: Vec<Wall>) -> Self {
        self.walls = walls;
        self
    }
    /// The downstream boundary is where x ≥ `x` (`DemSystem::set_downstream_exit`).
    pub(super) fn exit_at(mut self, x: f64) -> Self {
        self.exit_x = Some(x);
        self
    }
    /// A log of class 0 at `pose` moving with `twist`.
    pub(super) fn log(mut self, pose: Pose, twist: Twist) -> Self {
        self.logs.push((pose, twist));
        self
    }
    /// Two logs meeting head-on on the x axis: at x = ∓`x` with angles `theta`, moving at
    /// ±`v` towards each other.
    pub(super) fn head_on(self, x: f64, theta: [f64; 2], v: f64) -> Self {
        self.log(pose(-x, 0.0, theta[0]), moving(v, 0.0, 0.0))
            .log(pose(x, 0.0, theta[1]), moving(-v, 0.0, 0.0))
    }
    /// The model, or the error of `DemSystem::new`.
    pub(super) fn try_build(self) -> crate::error::Result<DemSystem> {
        let params = DemParams {
            forces: self.forces,
            ..self.params
        };
        let mut dem = DemSystem::new(params, self.classes, self.obstacles, self.walls)?;
        if let Some(x_exit) = self.exit_x {
            dem.set_downstream_exit(move |x, _| x >= x_exit);
        }
        for (p, t) in self.logs {
            dem.add_log(0, p, t)?;
        }
        Ok(dem)
    }
    pub(super) fn build(self) -> DemSystem {
        self.try_build().unwrap()
    }
}

/// A straight channel with a row of piers across it near its downstream end.
pub(super) struct Channel {
    pub(super) length: f64,
    pub(super) width: f64,
    pub(super) pier_x: f64,
}

/// 60 m × 10 m, the piers at x = 55 m.
pub(super) const CHANNEL: Channel = Channel {
    length: 60.0,
    width: 10.0,
    pier_x: 55.0,
};

/// Logs of 1 m × 0.2 m in `ch`: 11 piers across it (circles and rectangles), bank walls, the
/// downstream exit at its end.
pub(super) fn jam_scene(ch: &Channel, params: DemParams) -> DemSystem {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    // 11 piers of width 0.8 across a 10 m channel leave gaps of 0.1 m = d/2 (and at the walls)
    let n_piers = 11;
    let w = 0.8;
    let gap = (ch.width - n_piers as f64 * w) / (n_piers as f64 + 1.0);
    let mut piers = Vec::new();
    for k in 0..n_piers {
        let y = gap + 0.5 * w + k as f64 * (w + gap);
        if k % 2 == 0 {
            piers.push(Obstacle::circle([ch.pier_x, y], 0.5 * w));
        } else {
            piers.push(Obstacle::rectangle([ch.pier_x, y], 1.0, w, 0.0));
        }
    }
    let walls = bank_walls(
        &[[0.0, ch.width], [ch.length, ch.width]],
        &[[0.0, 0.0], [ch.length, 0.0]],
    );
    Setup::of(class)
        .params(params)
        .obstacles(piers)
        .walls(walls)
        .exit_at(ch.length)
        .build()
}

/// A uniform current `u` [m/s] 2 m deep over `ch`.
pub(super) fn jam_field(
    ch: &Channel,
    u: f64,
) -> Field<impl Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    Field::new([0.0, 0.0], [ch.length, ch.width], 1.0, move |_, _| {
        (u, 0.0, 2.0)
    })
}
