//! The DEM model: log classes, obstacles, walls, parameters, the state of every log and
//! element, and the scratch space of the sub-steps (plain data; the step functions live in
//! `integrate`).
//!
//! Layout. Logs are few and each is visited once per sub-step: one `Body` struct per log
//! (pose, velocity, state, written only by the log's own update), and apart from it the
//! per-log constants a contact partner needs (`PartnerConst`: radius, element mass, 1/M,
//! 1/I), a small read-only array that stays in cache. Elements are many and are read at
//! random by their contact partners: one small struct per element and concern (static
//! offsets, kinematics, fluid sample, drag scratch, cold reaction slots), so that a
//! partner's position and velocity come in one cache line. A sub-step is two passes
//! (`integrate`): the pair pass reads every element's kinematics and writes one force per
//! listed pair (`broad_phase`, which also keeps the pair's tangential spring); the log pass
//! reads only its own log's elements and their pairs' forces, and updates the kinematics in
//! place. Obstacle and wall contacts keep their spring in a small per-element history split
//! into a one-byte count and the slots, so an element away from piers and banks does not
//! touch its slots. The elements of a log are contiguous, in log order; logs are never
//! removed (a passed log keeps its index and is skipped), so indices are stable for output.
use super::broad_phase::{CellList, NeighbourList, TOUCHING};
use super::contact::{self, ContactLaw, History, OBSTACLE_ID, WALL_ID};
use super::log::{LogClass, LogShape};
use super::obstacles::{Obstacle, StaticGrid, Wall};
use super::params::DemParams;
use super::supply::RateState;
use super::FluidField;
use crate::error::{Error, Result};

/// What a log is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LogState {
    /// Every element floats (the local depth is at least the draft everywhere).
    Floating,
    /// At least one element rests on the bed (depth below the draft): bed friction acts.
    Grounded,
    /// Left the domain through the downstream boundary; no longer simulated.
    Passed,
}

/// Position of a log's centre of mass \[m\] and its angle \[rad\] (body x axis = stem axis
/// towards the tip, from the world x axis; not wrapped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// x of the centre of mass \[m\].
    pub x: f64,
    /// y of the centre of mass \[m\].
    pub y: f64,
    /// Angle θ \[rad\].
    pub theta: f64,
}

/// Velocity of a log: centre of mass [m/s] and angular velocity [rad/s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Translational velocity, x [m/s].
    pub vx: f64,
    /// Translational velocity, y [m/s].
    pub vy: f64,
    /// Angular velocity ω [rad/s], counter-clockwise positive.
    pub omega: f64,
}

/// Per-log state (written only by the log's own update; the constants a contact partner
/// reads are in [`PartnerConst`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Body {
    pub pose: Pose,
    pub twist: Twist,
    /// Element radius d/2 \[m\].
    pub r: f64,
    /// Largest distance of an element centre from the centre of mass \[m\].
    pub r_max: f64,
    /// Half-extents \[m\] of the body-frame box holding every element centre, enlarged by
    /// half an element diameter: the elements' box at angle θ is `pose ± (|cos| a + |sin| b,
    /// |sin| a + |cos| b)`, a cheap test for the static grid.
    pub half_extent: [f64; 2],
    pub class: u32,
    pub state: LogState,
    pub first: u32,
    pub n: u32,
}

/// Per-log constants read by contact partners (never written after the log is added).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PartnerConst {
    /// Element radius d/2 \[m\].
    pub r: f64,
    /// Element mass \[kg\].
    pub m_el: f64,
    /// 1/M [1/kg].
    pub inv_mb: f64,
    /// 1/I [1/(kg m²)], 0 for a single element.
    pub inv_ib: f64,
}

/// Per-log scratch of one sub-step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BodyScratch {
    pub old: Pose,
    pub cos: f64,
    pub sin: f64,
    /// Velocity after the (implicit) drag and contact update, before bed friction.
    pub q_star: [f64; 3],
    /// Bed-friction and dry-bank impulse of this flow step [N s] (accumulated).
    pub bed_impulse: [f64; 2],
    /// Impulse obstacles and walls gave the log in this flow step [N s] (accumulated).
    pub boundary_impulse: [f64; 2],
    pub grounded: bool,
    /// Element flags of the sub-step OR-ed (`integrate`: went dry, outside, bad fluid
    /// sample, non-finite pose).
    pub flags: u8,
    /// Free for the current flow step: out of every contact's reach, it takes long steps
    /// instead of the contact sub-steps (`schedule`).
    pub free: bool,
    /// Asleep: part of a contact island at rest, it takes no step until the island wakes
    /// (`schedule`).
    pub asleep: bool,
    /// Id of its island while asleep (the island's lowest log index).
    pub island: u32,
    /// Held by the bed (grounded island touching no obstacle or wall) rather than by
    /// obstacles and walls, while asleep: where its drag impulse is booked.
    pub held_by_bed: bool,
    /// Time it has stayed below the sleep speed \[s\].
    pub calm_s: f64,
}

/// Per-element data that does not change.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElemStatic {
    /// Body-frame offset from the centre of mass \[m\].
    pub bx: f64,
    pub by: f64,
    pub log: u32,
}

/// Per-element kinematics: world position, velocity, world offset from the centre of mass.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ElemKin {
    pub x: f64,
    pub y: f64,
    pub ux: f64,
    pub uy: f64,
    pub ox: f64,
    pub oy: f64,
}

/// The fluid seen by an element at its position (48 bytes). `cell` is the last known cell
/// (the search hint; `NO_CELL32` if none), meaningful for the reaction only when `inside`;
/// `xi`, `eta` are the local coordinates the field gave with it (the start of the next search,
/// see [`super::SampleHint`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElemFluid {
    pub u: f64,
    pub v: f64,
    pub h: f64,
    pub xi: f64,
    pub eta: f64,
    /// Where the sample was taken, and the square of the radius around it within which it
    /// serves the element unchanged (`dem.resample_cells`; 0: sample at every sub-step).
    pub at: [f64; 2],
    pub room2: f64,
    pub cell: u32,
    pub inside: bool,
}

/// `ElemFluid::cell` of an element never located.
pub(crate) const NO_CELL32: u32 = u32::MAX;

impl ElemFluid {
    /// From a sample (`None`: outside the domain, keeping the hint). A cell index that does
    /// not fit 32 bits (4·10⁹ cells) is kept as `u32::MAX − 1` and fails the reaction's
    /// index check at the end of the flow step.
    #[inline]
    pub fn from_sample(s: Option<super::FluidSample>, hint: super::SampleHint) -> Self {
        match s {
            Some(s) => ElemFluid {
                u: s.u,
                v: s.v,
                h: s.depth,
                xi: hint.xi,
                eta: hint.eta,
                at: [0.0, 0.0],
                room2: 0.0,
                cell: u32::try_from(s.cell)
                    .unwrap_or(NO_CELL32 - 1)
                    .min(NO_CELL32 - 1),
                inside: true,
            },
            None => ElemFluid {
                u: 0.0,
                v: 0.0,
                h: 0.0,
                xi: hint.xi,
                eta: hint.eta,
                at: [0.0, 0.0],
                room2: 0.0,
                cell: if hint.cell == usize::MAX {
                    NO_CELL32
                } else {
                    u32::try_from(hint.cell)
                        .unwrap_or(NO_CELL32 - 1)
                        .min(NO_CELL32 - 1)
                },
                inside: false,
            },
        }
    }
    /// The cell as the search hint of `FluidField::sample` (usize::MAX if none).
    #[inline]
    pub fn hint(&self) -> usize {
        if self.cell == NO_CELL32 {
            usize::MAX
        } else {
            self.cell as usize
        }
    }
    /// This element's last location as the start of the next search.
    #[inline]
    pub fn sample_hint(&self) -> super::SampleHint {
        super::SampleHint {
            cell: self.hint(),
            xi: self.xi,
            eta: self.eta,
        }
    }
    /// The fluid at (x, y) sampled from this element's last location (`FluidField::sample_from`).
    #[inline]
    pub fn resample(&self, fluid: &impl FluidField, x: f64, y: f64) -> Self {
        let mut hint = self.sample_hint();
        let s = fluid.sample_from(x, y, &mut hint);
        ElemFluid::from_sample(s, hint)
    }
}

impl Default for ElemFluid {
    fn default() -> Self {
        ElemFluid {
            u: 0.0,
            v: 0.0,
            h: 0.0,
            xi: 0.5,
            eta: 0.5,
            at: [0.0, 0.0],
            room2: 0.0,
            cell: NO_CELL32,
            inside: false,
        }
    }
}

/// Number of distinct cells an element's drag impulse is kept apart for during one flow
/// step; an element crossing more cells than this in one flow step (the flow CFL allows
/// about one) has the excess added to its last cell (momentum still conserved).
pub(crate) const REACTION_SLOTS: usize = 4;

/// Drag impulse of one element in this flow step, per cell, in time order: slot k < n holds
/// (cell, impulse x, impulse y); a sub-step touches only the last slot's 24 bytes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ReactionAcc {
    pub slot: [(usize, [f64; 2]); REACTION_SLOTS],
    pub n: u8,
}

impl ReactionAcc {
    /// Adds an impulse in `cell`; returns false if it had to be merged into the last slot.
    #[inline]
    pub fn add(&mut self, cell: usize, ix: f64, iy: f64) -> bool {
        let n = self.n as usize;
        if n > 0 && self.slot[n - 1].0 == cell {
            self.slot[n - 1].1[0] += ix;
            self.slot[n - 1].1[1] += iy;
            true
        } else if n < REACTION_SLOTS {
            self.slot[n] = (cell, [ix, iy]);
            self.n += 1;
            true
        } else {
            self.slot[n - 1].1[0] += ix;
            self.slot[n - 1].1[1] += iy;
            false
        }
    }
}

/// Skin of the neighbour list as a fraction of the largest element diameter: pairs closer
/// than r_i + r_j + skin are listed, and the list serves until some element may have moved
/// skin/2. d/5 lets drifting logs (~2 m/s, dt_dem ~ 10⁻⁴ s) keep a list ~100 sub-steps,
/// while a packed jam lists only its touching neighbours (the next shell of a hexagonal
/// packing is at 1.73 d).
pub(crate) const NEIGHBOUR_SKIN: f64 = 0.2;

/// Elements per chunk of the parallel sub-step: ~25 µs of work, so that a fork costs
/// little, and enough chunks for two threads to balance on the paper's 5 000 elements.
pub(crate) const CHUNK_ELEMENTS: usize = 512;

/// At most this many chunks: beyond it, chunks grow (fewer forks per sub-step).
const MAX_CHUNKS: usize = 256;

/// Cuts the logs into consecutive chunks of about equal element counts (whole logs):
/// (first log, first element) of each chunk, then (n_logs, n_elements).
pub(crate) fn chunk_logs(bodies: &[Body], n_elements: usize) -> Vec<(u32, u32)> {
    let n_chunks = (n_elements / CHUNK_ELEMENTS).clamp(1, MAX_CHUNKS);
    let target = n_elements.div_ceil(n_chunks).max(1);
    let mut out = vec![(0u32, 0u32)];
    let mut filled = 0usize;
    for (k, b) in bodies.iter().enumerate() {
        if filled >= target {
            out.push((k as u32, b.first));
            filled = 0;
        }
        filled += b.n as usize;
    }
    out.push((bodies.len() as u32, n_elements as u32));
    out
}

/// Per-element drag scratch, hot in every sub-step (32 bytes): the implicit drag coefficient
/// β of the sub-step [kg/s], and the drag impulse [N s] summed since the element entered
/// flow cell `cell` (`NO_CELL`: none). When the element's cell changes the sum is moved
/// into its [`ReactionAcc`] (cold: touched a few times per flow step).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElemDrag {
    pub beta: f64,
    pub imp: [f64; 2],
    pub cell: usize,
}

pub(crate) const NO_CELL: usize = usize::MAX;

impl Default for ElemDrag {
    fn default() -> Self {
        ElemDrag {
            beta: 0.0,
            imp: [0.0, 0.0],
            cell: NO_CELL,
        }
    }
}

impl ElemDrag {
    /// Adds a drag impulse in `cell`; returns false if an impulse had to be merged into the
    /// last slot of `acc`.
    #[inline]
    pub fn add(&mut self, cell: usize, ix: f64, iy: f64, acc: &mut ReactionAcc) -> bool {
        if self.cell == cell {
            self.imp[0] += ix;
            self.imp[1] += iy;
            true
        } else {
            let ok = self.flush(acc);
            self.cell = cell;
            self.imp = [ix, iy];
            ok
        }
    }
    /// Moves the running sum into `acc`; returns false if it had to be merged.
    #[inline]
    pub fn flush(&mut self, acc: &mut ReactionAcc) -> bool {
        if self.cell == NO_CELL {
            return true;
        }
        let ok = acc.add(self.cell, self.imp[0], self.imp[1]);
        self.cell = NO_CELL;
        ok
    }
}

/// Decides whether a point where the flow domain ends is the downstream boundary.
pub type ExitPredicate = Box<dyn Fn(f64, f64) -> bool + Send + Sync>;

/// The DEM model of driftwood.
pub struct DemSystem {
    pub(crate) params: DemParams,
    pub(crate) law: ContactLaw,
    pub(crate) classes: Vec<LogClass>,
    pub(crate) shapes: Vec<LogShape>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) walls: Vec<Wall>,
    pub(crate) static_grid: StaticGrid,
    pub(crate) dt_dem: f64,
    pub(crate) dt_limit: f64,
    pub(crate) d_max: f64,
    pub(crate) time_s: f64,
    pub(crate) bodies: Vec<Body>,
    pub(crate) partner: Vec<PartnerConst>,
    pub(crate) bscratch: Vec<BodyScratch>,
    pub(crate) stat: Vec<ElemStatic>,
    /// Kinematics (read by every contact in the pair pass, updated in place by each log).
    pub(crate) kin: Vec<ElemKin>,
    pub(crate) fluid_cur: Vec<ElemFluid>,
    pub(crate) fluid_next: Vec<ElemFluid>,
    /// The fluid at each element when its log fell asleep (`schedule`: the island wakes when
    /// the water there changes).
    pub(crate) fluid_at_sleep: Vec<ElemFluid>,
    /// Drag scratch of each element (β, running impulse of the current cell).
    pub(crate) drag: Vec<ElemDrag>,
    /// Obstacle and wall contacts of each element (element–element springs live in `nbr`).
    pub(crate) history: Vec<History>,
    /// Live entries of each element's history.
    pub(crate) hist_n: Vec<u8>,
    pub(crate) react: Vec<ReactionAcc>,
    pub(crate) cells: CellList,
    pub(crate) nbr: NeighbourList,
    /// The logs cut into fixed chunks of about `CHUNK_ELEMENTS` elements for the parallel
    /// sub-step: (first log, first element) of each chunk, then (n_logs, n_elements). A
    /// function of the logs only, never of the number of threads.
    pub(crate) chunks: Vec<(u32, u32)>,
    /// Elements from this index on have not been sampled yet.
    pub(crate) sampled_upto: usize,
    pub(crate) supplies: Vec<RateState>,
    pub(crate) exit_is_downstream: Option<ExitPredicate>,
    pub(crate) last_contacts: (usize, usize),
    /// Scratch of the dry-cell rule: (element, offset, normal).
    pub(crate) dry_scratch: Vec<(usize, [f64; 2], [f64; 2])>,
    pub(crate) n_passed_total: usize,
    /// Wall time per phase (`timing`).
    pub(crate) timings: super::DemTimings,
}

impl std::fmt::Debug for DemSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DemSystem")
            .field("time_s", &self.time_s)
            .field("logs", &self.bodies.len())
            .field("elements", &self.stat.len())
            .field("dt_dem", &self.dt_dem)
            .finish()
    }
}

impl DemSystem {
    /// Builds the model, checking every parameter, class, obstacle and wall once.
    ///
    /// The time step is `params.dt_dem` if given (an error if above the stability limit),
    /// else `dt_fraction` × the contact duration of the lightest element pair, capped at a
    /// quarter of the stability limit.
    pub fn new(
        params: DemParams,
        classes: Vec<LogClass>,
        obstacles: Vec<Obstacle>,
        walls: Vec<Wall>,
    ) -> Result<Self> {
        params.validate()?;
        if classes.is_empty() {
            return Err(Error::arg("log_classes", "[]", "at least one log class"));
        }
        let shapes = classes
            .iter()
            .map(|c| c.build(params.rho, params.gravity))
            .collect::<Result<Vec<_>>>()?;
        for (k, o) in obstacles.iter().enumerate() {
            o.validate(k)?;
        }
        for (k, w) in walls.iter().enumerate() {
            w.validate(k)?;
        }
        if obstacles.len() >= (WALL_ID - OBSTACLE_ID) as usize
            || walls.len() >= (u32::MAX - WALL_ID) as usize
        {
            return Err(Error::arg(
                "obstacles",
                obstacles.len(),
                "fewer than 2^30 obstacles and walls",
            ));
        }
        let law = ContactLaw::new(
            params.k_n,
            params.k_s_ratio,
            params.restitution,
            params.friction,
        );
        let m_min = shapes
            .iter()
            .map(|s| s.element_mass)
            .fold(f64::INFINITY, f64::min);
        let d_max = shapes.iter().map(|s| s.diameter_m).fold(0.0, f64::max);
        let m_star = 0.5 * m_min;
        let t_c = contact::contact_duration(params.k_n, m_star, law.zeta);
        let dt_limit = contact::stability_limit(params.k_n, m_star, law.zeta);
        let dt_auto = (params.dt_fraction * t_c).min(0.25 * dt_limit);
        let dt_dem = match params.dt_dem {
            Some(dt) if dt > dt_limit => {
                return Err(Error::arg(
                    "dem.dt_s",
                    dt,
                    &format!(
                        "at most the explicit stability limit 2(√(1+ζ²)−ζ)·√(m*/k_n) = {dt_limit:.4e} s \
                         (lightest element pair m* = {m_star:.4} kg, k_n = {:.4e} N/m, ζ = {:.4}); \
                         the automatic value would be {dt_auto:.4e} s",
                        params.k_n, law.zeta
                    ),
                ))
            }
            Some(dt) => dt,
            None => dt_auto,
        };
        let skin = 0.01 * d_max;
        let static_grid = StaticGrid::build(&obstacles, &walls, d_max + skin, 2.0 * d_max);
        let list_skin = NEIGHBOUR_SKIN * d_max;
        Ok(DemSystem {
            params,
            law,
            classes,
            shapes,
            obstacles,
            walls,
            static_grid,
            dt_dem,
            dt_limit,
            d_max,
            time_s: 0.0,
            bodies: Vec::new(),
            partner: Vec::new(),
            bscratch: Vec::new(),
            stat: Vec::new(),
            kin: Vec::new(),
            fluid_cur: Vec::new(),
            fluid_next: Vec::new(),
            fluid_at_sleep: Vec::new(),
            drag: Vec::new(),
            history: Vec::new(),
            hist_n: Vec::new(),
            react: Vec::new(),
            cells: CellList::new(d_max + list_skin),
            nbr: NeighbourList::new(list_skin),
            chunks: vec![(0, 0)],
            sampled_upto: 0,
            supplies: Vec::new(),
            exit_is_downstream: None,
            last_contacts: (0, 0),
            dry_scratch: Vec::new(),
            n_passed_total: 0,
            timings: Default::default(),
        })
    }

    /// Sets the test for "this point, where the flow domain ends, is the downstream
    /// boundary". A log whose centre leaves the domain where it returns `true` is Passed;
    /// elsewhere (through a bank) it is an error. Without it every exit counts as downstream.
    pub fn set_downstream_exit(
        &mut self,
        is_downstream: impl Fn(f64, f64) -> bool + Send + Sync + 'static,
    ) {
        self.exit_is_downstream = Some(Box::new(is_downstream));
    }

    /// Adds one log of class `class` at `pose` with velocity `twist`, without any overlap
    /// check (use `supply_now` for placement). Returns its index.
    pub fn add_log(&mut self, class: usize, pose: Pose, twist: Twist) -> Result<usize> {
        if class >= self.shapes.len() {
            return Err(Error::arg(
                "class",
                class,
                &format!("a class index below {}", self.shapes.len()),
            ));
        }
        let fin = [pose.x, pose.y, pose.theta, twist.vx, twist.vy, twist.omega]
            .iter()
            .all(|v| v.is_finite());
        if !fin {
            return Err(Error::arg(
                "pose",
                format!("{pose:?} {twist:?}"),
                "finite pose and velocity",
            ));
        }
        let shape = &self.shapes[class];
        if self.stat.len() + shape.n_elements >= OBSTACLE_ID as usize {
            return Err(Error::arg(
                "logs",
                self.bodies.len(),
                "fewer than 2^31 elements in all",
            ));
        }
        let k = self.bodies.len();
        let first = self.stat.len() as u32;
        let inv_mb = 1.0 / shape.body_mass;
        let inv_ib = if shape.inertia > 0.0 {
            1.0 / shape.inertia
        } else {
            0.0
        };
        let (s, c) = pose.theta.sin_cos();
        for off in &shape.offsets {
            self.stat.push(ElemStatic {
                bx: off[0],
                by: off[1],
                log: k as u32,
            });
            let ox = c * off[0] - s * off[1];
            let oy = s * off[0] + c * off[1];
            let kin = ElemKin {
                x: pose.x + ox,
                y: pose.y + oy,
                ux: twist.vx - twist.omega * oy,
                uy: twist.vy + twist.omega * ox,
                ox,
                oy,
            };
            self.kin.push(kin);
            self.fluid_cur.push(ElemFluid::default());
            self.fluid_next.push(ElemFluid::default());
            self.fluid_at_sleep.push(ElemFluid::default());
            self.drag.push(ElemDrag::default());
            self.history.push(History::default());
            self.hist_n.push(0);
            self.react.push(ReactionAcc::default());
        }
        self.nbr.stale = true;
        self.bodies.push(Body {
            pose,
            twist,
            r: 0.5 * shape.diameter_m,
            r_max: shape
                .offsets
                .iter()
                .map(|o| o[0].hypot(o[1]))
                .fold(0.0, f64::max),
            half_extent: [
                shape.offsets.iter().map(|o| o[0].abs()).fold(0.0, f64::max)
                    + 0.5 * shape.diameter_m,
                shape.offsets.iter().map(|o| o[1].abs()).fold(0.0, f64::max)
                    + 0.5 * shape.diameter_m,
            ],

            class: class as u32,
            state: LogState::Floating,
            first,
            n: shape.n_elements as u32,
        });
        self.partner.push(PartnerConst {
            r: 0.5 * shape.diameter_m,
            m_el: shape.element_mass,
            inv_mb,
            inv_ib,
        });
        self.bscratch.push(BodyScratch {
            old: pose,
            cos: c,
            sin: s,
            ..Default::default()
        });
        Ok(k)
    }

    /// Samples the fluid at elements not yet sampled (new logs).
    pub(crate) fn sample_new_elements(&mut self, fluid: &impl FluidField) {
        if self.sampled_upto == self.stat.len() {
            return;
        }
        for e in self.sampled_upto..self.stat.len() {
            let k = &self.kin[e];
            let f = ElemFluid::default().resample(fluid, k.x, k.y);
            self.fluid_cur[e] = f;
            self.fluid_next[e] = f;
        }
        self.sampled_upto = self.stat.len();
        self.refresh_states();
    }

    /// Floating / grounded from the current samples (after placement).
    pub(crate) fn refresh_states(&mut self) {
        for (b, sc) in self.bodies.iter_mut().zip(self.bscratch.iter_mut()) {
            if b.state == LogState::Passed {
                continue;
            }
            let shape = &self.shapes[b.class as usize];
            let r = b.first as usize..(b.first + b.n) as usize;
            let grounded = self.fluid_cur[r]
                .iter()
                .any(|f| f.inside && shape.bed_normal_force(f.h) > 0.0);
            sc.grounded = grounded;
            b.state = if grounded {
                LogState::Grounded
            } else {
                LogState::Floating
            };
        }
    }

    // ----- accessors -------------------------------------------------------------------

    /// Parameters.
    pub fn params(&self) -> &DemParams {
        &self.params
    }
    /// Log classes, in the order given.
    pub fn classes(&self) -> &[LogClass] {
        &self.classes
    }
    /// Derived shapes of the classes.
    pub fn shapes(&self) -> &[LogShape] {
        &self.shapes
    }
    /// Obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// The DEM sub-step \[s\] in use (a flow step of `dt` runs `ceil(dt/dt_dem)` equal sub-steps).
    pub fn dt_dem(&self) -> f64 {
        self.dt_dem
    }
    /// The explicit stability limit of the sub-step \[s\].
    pub fn dt_limit(&self) -> f64 {
        self.dt_limit
    }
    /// Damping ratio ζ of the contacts (from the restitution).
    pub fn damping_ratio(&self) -> f64 {
        self.law.zeta
    }
    /// Simulated time \[s\].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Sets the simulated time \[s\] (e.g. to match the flow clock at start).
    pub fn set_time(&mut self, t: f64) {
        self.time_s = t;
    }
    /// Number of logs ever added (passed ones included).
    pub fn n_logs(&self) -> usize {
        self.bodies.len()
    }
    /// Number of elements of all logs.
    pub fn n_elements(&self) -> usize {
        self.stat.len()
    }
    /// Pose of log `k`.
    pub fn pose(&self, k: usize) -> Pose {
        self.bodies[k].pose
    }
    /// Velocity of log `k`.
    pub fn twist(&self, k: usize) -> Twist {
        self.bodies[k].twist
    }
    /// State of log `k`.
    pub fn state(&self, k: usize) -> LogState {
        self.bodies[k].state
    }
    /// Class index of log `k`.
    pub fn class_of(&self, k: usize) -> usize {
        self.bodies[k].class as usize
    }
    /// Element index range of log `k`.
    pub fn element_range(&self, k: usize) -> std::ops::Range<usize> {
        let b = &self.bodies[k];
        b.first as usize..(b.first + b.n) as usize
    }
    /// Log of element `e`.
    pub fn log_of_element(&self, e: usize) -> usize {
        self.stat[e].log as usize
    }
    /// Poses of all logs.
    pub fn poses(&self) -> impl ExactSizeIterator<Item = Pose> + '_ {
        self.bodies.iter().map(|b| b.pose)
    }
    /// Position \[m\] of element `e`.
    pub fn element_position(&self, e: usize) -> [f64; 2] {
        [self.kin[e].x, self.kin[e].y]
    }
    /// Velocity [m/s] of element `e`.
    pub fn element_velocity(&self, e: usize) -> [f64; 2] {
        [self.kin[e].ux, self.kin[e].uy]
    }
    /// Positions of all elements, in element order.
    pub fn element_positions(&self) -> impl ExactSizeIterator<Item = [f64; 2]> + '_ {
        self.kin.iter().map(|k| [k.x, k.y])
    }
    /// Element diameter \[m\] of element `e`.
    pub fn element_diameter(&self, e: usize) -> f64 {
        2.0 * self.bodies[self.stat[e].log as usize].r
    }
    /// Water depth \[m\] last sampled at element `e` (`None` outside the domain).
    pub fn element_depth(&self, e: usize) -> Option<f64> {
        let f = &self.fluid_cur[e];
        f.inside.then_some(f.h)
    }
    /// Last known flow cell of element `e` (`usize::MAX` if never inside).
    pub fn element_cell(&self, e: usize) -> usize {
        self.fluid_cur[e].hint()
    }
    /// Wall seconds spent per phase since the system was built, and the work done
    /// ([`super::DemTimings`]).
    pub fn timings(&self) -> super::DemTimings {
        self.timings
    }
    /// Element–element contact pairs and element–obstacle/wall contacts after the last sub-step.
    pub fn contact_count(&self) -> (usize, usize) {
        self.last_contacts
    }
    /// Counts of floating, grounded and passed logs.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for b in &self.bodies {
            match b.state {
                LogState::Floating => c.0 += 1,
                LogState::Grounded => c.1 += 1,
                LogState::Passed => c.2 += 1,
            }
        }
        c
    }
    /// Total momentum of the logs that are still simulated [kg m/s] (added mass included).
    pub fn momentum(&self) -> [f64; 2] {
        let mut p = [0.0, 0.0];
        for b in &self.bodies {
            if b.state != LogState::Passed {
                let m = self.shapes[b.class as usize].body_mass;
                p[0] += m * b.twist.vx;
                p[1] += m * b.twist.vy;
            }
        }
        p
    }
    /// Sets the velocity of log `k`; element velocities follow (eq. 10).
    pub fn set_twist(&mut self, k: usize, twist: Twist) {
        if self.bscratch[k].asleep {
            self.wake_island(self.bscratch[k].island);
        }
        self.bodies[k].twist = twist;
        let r = self.element_range(k);
        for e in r {
            let kin = &mut self.kin[e];
            kin.ux = twist.vx - twist.omega * kin.oy;
            kin.uy = twist.vy + twist.omega * kin.ox;
        }
    }

    /// Clusters of logs linked by contacts after the last sub-step (union–find over the
    /// element–element contacts of the neighbour list), and which clusters touch an
    /// obstacle or a wall. Diagnostics call a log *trapped* when its cluster touches an
    /// obstacle and it is slow. Cluster ids are numbered in order of their lowest log index.
    pub fn contact_clusters(&self) -> Clusters {
        let n = self.bodies.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        let mut touches_obstacle = vec![false; n];
        let mut touches_wall = vec![false; n];
        for (e, h) in self.history.iter().enumerate() {
            let a = self.stat[e].log as usize;
            if self.bodies[a].state == LogState::Passed {
                continue;
            }
            for (partner, _) in h.iter(self.hist_n[e] as usize) {
                if partner >= WALL_ID {
                    touches_wall[a] = true;
                } else if partner >= OBSTACLE_ID {
                    touches_obstacle[a] = true;
                }
            }
            if e + 1 >= self.nbr.own_start.len() {
                continue;
            }
            for entry in self.nbr.own_of(e) {
                if entry.log & TOUCHING != 0 {
                    let b = (entry.log & !TOUCHING) as usize;
                    if self.bodies[b].state == LogState::Passed {
                        continue;
                    }
                    let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                    if ra != rb {
                        // the lower index becomes the root: ids follow the lowest log index
                        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                        parent[hi] = lo;
                    }
                }
            }
        }
        let mut cluster_of = vec![usize::MAX; n];
        let mut root_id = vec![usize::MAX; n];
        let mut out = Clusters {
            cluster_of: Vec::new(),
            size: Vec::new(),
            touches_obstacle: Vec::new(),
            touches_wall: Vec::new(),
        };
        for k in 0..n {
            if self.bodies[k].state == LogState::Passed {
                continue;
            }
            let r = find(&mut parent, k);
            if root_id[r] == usize::MAX {
                root_id[r] = out.size.len();
                out.size.push(0);
                out.touches_obstacle.push(false);
                out.touches_wall.push(false);
            }
            let c = root_id[r];
            cluster_of[k] = c;
            out.size[c] += 1;
            out.touches_obstacle[c] |= touches_obstacle[k];
            out.touches_wall[c] |= touches_wall[k];
        }
        out.cluster_of = cluster_of;
        out
    }
}

/// Contact clusters of logs (see [`DemSystem::contact_clusters`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Clusters {
    /// Cluster id of each log; `usize::MAX` for passed logs.
    pub cluster_of: Vec<usize>,
    /// Number of logs in each cluster.
    pub size: Vec<usize>,
    /// Whether some log of the cluster touches an obstacle (pier, tree).
    pub touches_obstacle: Vec<bool>,
    /// Whether some log of the cluster touches a wall (bank).
    pub touches_wall: Vec<bool>,
}
