//! The DEM model: log classes, obstacles, walls, parameters and the state of every log and
//! element, grouped by stage as plain data (`state`), built and read here; the sub-steps are
//! run by `pipeline`, scheduled by `schedule`.
use super::broad_phase::{CellList, NeighbourList, TOUCHING};
use super::contact::{self, ContactLaw, History, OBSTACLE_ID, WALL_ID};
use super::drag::{ElemDrag, ReactionAcc};
use super::log::{LogClass, LogShape};
use super::obstacles::{Obstacle, StaticGrid, Wall};
use super::params::{ContactMass, DemParams};
use super::pipeline::Scratch;
use super::rigid_body::element_on_body;
use super::schedule::Chunks;
use super::state::{
    Body, BodyScratch, Contacts, ElemFluid, ElemStatic, Elements, LogState, Logs, PartnerConst,
    Pose, Reaction, RunState, Samples, Twist,
};
use super::FluidField;
use crate::error::{Error, Result};

/// Margin of waking islands with local steps off, as a fraction of the largest element
/// diameter: a sleeping island further than any log's reach plus this margin from every awake
/// log sleeps on (`schedule::islands`; the split of local steps has its own,
/// `DemParams::split_margin_diameters`).
pub(crate) const NEIGHBOUR_SKIN: f64 = 0.2;

/// Skin of the neighbour list itself, as a fraction of the largest element diameter. 2d/5 still lists no
/// second neighbour in a packed jam (the diagonal of a square packing is at 1.41 d, the
/// next shell of a hexagonal one at 1.73 d) and halves the rebuilds of d/5: the paper
/// meander's 360 s ran in 50.3 s against 57.0 s (0.6 d: 57.4 s), the same host and program.
pub(crate) const LIST_SKIN: f64 = 0.4;

/// Decides whether a point where the flow domain ends is the downstream boundary.
pub(crate) type ExitPredicate = Box<dyn Fn(f64, f64) -> bool + Send + Sync>;

/// What the model is built from, and what is derived from it once (never written by a step;
/// the exit predicate may be set after construction).
pub(crate) struct Setup {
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
    pub(crate) exit_is_downstream: Option<ExitPredicate>,
}

/// The DEM model of driftwood: plain data grouped by stage (`state`), the set-up it was built
/// from, the scratch of the pipeline and the chunks of the schedule.
pub struct DemSystem {
    pub(crate) setup: Setup,
    pub(crate) logs: Logs,
    pub(crate) elements: Elements,
    pub(crate) samples: Samples,
    pub(crate) contacts: Contacts,
    pub(crate) reaction: Reaction,
    pub(crate) run: RunState,
    pub(crate) scratch: Scratch,
    pub(crate) schedule: Chunks,
    /// Wall time per phase (`timing`).
    pub(crate) timings: super::DemTimings,
}

impl std::fmt::Debug for DemSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DemSystem")
            .field("time_s", &self.run.time_s)
            .field("logs", &self.logs.bodies.len())
            .field("elements", &self.elements.stat.len())
            .field("dt_dem", &self.setup.dt_dem)
            .finish()
    }
}

impl DemSystem {
    /// Builds the model, checking every parameter, class, obstacle and wall once.
    ///
    /// The time step is `params.dt_dem` if given (an error if above the stability limit),
    /// else `dt_fraction` × the contact duration of the lightest pair (of bodies or elements,
    /// [`DemParams::step_mass`]), capped at a quarter of the lightest element pair's
    /// stability limit.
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
        let dt_limit = contact::stability_limit(params.k_n, m_star, law.zeta);
        let m_star_step = match params.step_mass {
            ContactMass::Element => m_star,
            ContactMass::Body => {
                0.5 * shapes
                    .iter()
                    .map(LogShape::least_effective_mass)
                    .fold(f64::INFINITY, f64::min)
            }
        };
        let t_c = contact::contact_duration(params.k_n, m_star_step, law.zeta);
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
        let list_skin = LIST_SKIN * d_max;
        Ok(DemSystem {
            setup: Setup {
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
                exit_is_downstream: None,
            },
            logs: Logs::default(),
            elements: Elements::default(),
            samples: Samples::default(),
            contacts: Contacts {
                nbr: NeighbourList::new(list_skin),
                history: Vec::new(),
                hist_n: Vec::new(),
                last_contacts: (0, 0),
            },
            reaction: Reaction::default(),
            run: RunState::default(),
            scratch: Scratch {
                cells: CellList::new(d_max + list_skin),
                cells_awake: CellList::new(d_max + list_skin),
                frozen: Vec::new(),
                near_static: Vec::new(),
                dry_scratch: Vec::new(),
                fluid_share: 0.0,
                passes: 0,
                network: Default::default(),
            },
            schedule: Chunks::default(),
            timings: Default::default(),
        })
    }

    /// Sets the test for "this point, where the flow domain ends, is the downstream
    /// boundary". A log whose centre leaves the domain where it returns `true` is Passed;
    /// elsewhere (through a bank) it is an error. Without it every exit counts as downstream.
    pub(crate) fn set_downstream_exit(
        &mut self,
        is_downstream: impl Fn(f64, f64) -> bool + Send + Sync + 'static,
    ) {
        self.setup.exit_is_downstream = Some(Box::new(is_downstream));
    }

    /// Adds one log of class `class` at `pose` with velocity `twist`, without any overlap
    /// check (use `supply_now` for placement). Returns its index.
    pub fn add_log(&mut self, class: usize, pose: Pose, twist: Twist) -> Result<usize> {
        if class >= self.setup.shapes.len() {
            return Err(Error::arg(
                "class",
                class,
                &format!("a class index below {}", self.setup.shapes.len()),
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
        let shape = &self.setup.shapes[class];
        if self.elements.stat.len() + shape.n_elements >= OBSTACLE_ID as usize {
            return Err(Error::arg(
                "logs",
                self.logs.bodies.len(),
                "fewer than 2^31 elements in all",
            ));
        }
        let k = self.logs.bodies.len();
        let first = self.elements.stat.len() as u32;
        let inv_mb = 1.0 / shape.body_mass;
        let inv_ib = if shape.inertia > 0.0 {
            1.0 / shape.inertia
        } else {
            0.0
        };
        let (s, c) = pose.theta.sin_cos();
        for off in &shape.offsets {
            self.elements.stat.push(ElemStatic {
                bx: off[0],
                by: off[1],
                log: k as u32,
            });
            let kin = element_on_body(&pose, &twist, *off, c, s);
            self.elements.kin.push(kin);
            self.samples.fluid_cur.push(ElemFluid::default());
            self.samples.fluid_next.push(ElemFluid::default());
            self.samples.fluid_at_sleep.push(ElemFluid::default());
            self.reaction.drag.push(ElemDrag::default());
            self.contacts.history.push(History::default());
            self.contacts.hist_n.push(0);
            self.reaction.react.push(ReactionAcc::default());
        }
        self.contacts.nbr.stale = true;
        self.logs.bodies.push(Body {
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
        self.logs.partner.push(PartnerConst {
            r: 0.5 * shape.diameter_m,
            m_el: shape.element_mass,
            inv_mb,
            inv_ib,
        });
        self.logs.bscratch.push(BodyScratch {
            old: pose,
            cos: c,
            sin: s,
            ..Default::default()
        });
        Ok(k)
    }

    /// Samples the fluid at elements not yet sampled (new logs).
    pub(crate) fn sample_new_elements(&mut self, fluid: &impl FluidField) {
        if self.samples.sampled_upto == self.elements.stat.len() {
            return;
        }
        for e in self.samples.sampled_upto..self.elements.stat.len() {
            let k = &self.elements.kin[e];
            let f = ElemFluid::default().resample(fluid, k.x, k.y);
            self.samples.fluid_cur[e] = f;
            self.samples.fluid_next[e] = f;
        }
        self.samples.sampled_upto = self.elements.stat.len();
        self.refresh_states();
    }

    /// Floating / grounded from the current samples (after placement).
    pub(crate) fn refresh_states(&mut self) {
        for (b, sc) in self
            .logs
            .bodies
            .iter_mut()
            .zip(self.logs.bscratch.iter_mut())
        {
            if b.state == LogState::Passed {
                continue;
            }
            let shape = &self.setup.shapes[b.class as usize];
            let r = b.first as usize..(b.first + b.n) as usize;
            let grounded = self.samples.fluid_cur[r]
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
        &self.setup.params
    }
    /// Log classes, in the order given.
    pub fn classes(&self) -> &[LogClass] {
        &self.setup.classes
    }
    /// Derived shapes of the classes.
    pub fn shapes(&self) -> &[LogShape] {
        &self.setup.shapes
    }
    /// Obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.setup.obstacles
    }
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.setup.walls
    }
    /// Which build of the sub-step kernels runs ([`crate::simd`]; the same results): by
    /// default the widest the CPU has.
    #[cfg(test)]
    pub(crate) fn set_simd(&mut self, simd: crate::simd::Simd) {
        self.schedule.simd = simd;
    }

    /// The DEM sub-step \[s\] in use (a flow step of `dt` runs `ceil(dt/dt_dem)` equal sub-steps).
    pub fn dt_dem(&self) -> f64 {
        self.setup.dt_dem
    }
    /// The explicit stability limit of the sub-step \[s\].
    pub fn dt_limit(&self) -> f64 {
        self.setup.dt_limit
    }
    /// Damping ratio ζ of the contacts (from the restitution).
    pub fn damping_ratio(&self) -> f64 {
        self.setup.law.zeta
    }
    /// Simulated time \[s\].
    pub fn time_s(&self) -> f64 {
        self.run.time_s
    }
    /// Sets the simulated time \[s\] (e.g. to match the flow clock at start).
    pub(crate) fn set_time(&mut self, t: f64) {
        self.run.time_s = t;
    }
    /// Number of logs ever added (passed ones included).
    pub fn n_logs(&self) -> usize {
        self.logs.bodies.len()
    }
    /// Number of elements of all logs.
    pub fn n_elements(&self) -> usize {
        self.elements.stat.len()
    }
    /// Pose of log `k`.
    pub fn pose(&self, k: usize) -> Pose {
        self.logs.bodies[k].pose
    }
    /// Velocity of log `k`.
    pub fn twist(&self, k: usize) -> Twist {
        self.logs.bodies[k].twist
    }
    /// State of log `k`.
    pub fn state(&self, k: usize) -> LogState {
        self.logs.bodies[k].state
    }
    /// Distance \[m\] of log `k`'s farthest element centre from its centre of mass (its
    /// spin |ω| times this is the fastest an element turns about the centre).
    pub fn reach(&self, k: usize) -> f64 {
        self.logs.bodies[k].r_max
    }
    /// Class index of log `k`.
    pub(crate) fn class_of(&self, k: usize) -> usize {
        self.logs.bodies[k].class as usize
    }
    /// Element index range of log `k`.
    pub fn element_range(&self, k: usize) -> std::ops::Range<usize> {
        let b = &self.logs.bodies[k];
        b.first as usize..(b.first + b.n) as usize
    }
    /// Log of element `e`.
    pub fn log_of_element(&self, e: usize) -> usize {
        self.elements.stat[e].log as usize
    }
    /// Poses of all logs.
    pub fn poses(&self) -> impl ExactSizeIterator<Item = Pose> + '_ {
        self.logs.bodies.iter().map(|b| b.pose)
    }
    /// Position \[m\] of element `e`.
    pub fn element_position(&self, e: usize) -> [f64; 2] {
        [self.elements.kin[e].x, self.elements.kin[e].y]
    }
    /// Velocity [m/s] of element `e`.
    pub fn element_velocity(&self, e: usize) -> [f64; 2] {
        [self.elements.kin[e].ux, self.elements.kin[e].uy]
    }
    /// Positions of all elements, in element order.
    #[cfg(test)]
    pub(crate) fn element_positions(&self) -> impl ExactSizeIterator<Item = [f64; 2]> + '_ {
        self.elements.kin.iter().map(|k| [k.x, k.y])
    }
    /// Element diameter \[m\] of element `e`.
    pub fn element_diameter(&self, e: usize) -> f64 {
        2.0 * self.logs.bodies[self.elements.stat[e].log as usize].r
    }
    /// Water depth \[m\] last sampled at element `e` (`None` outside the domain).
    #[cfg(test)]
    pub(crate) fn element_depth(&self, e: usize) -> Option<f64> {
        let f = &self.samples.fluid_cur[e];
        f.inside.then_some(f.h)
    }
    /// Last known flow cell of element `e` (`usize::MAX` if never inside).
    pub fn element_cell(&self, e: usize) -> usize {
        self.samples.fluid_cur[e].hint()
    }
    /// Wall seconds spent per phase since the system was built, and the work done
    /// ([`super::DemTimings`]).
    pub fn timings(&self) -> super::DemTimings {
        self.timings
    }
    /// Element–element contact pairs and element–obstacle/wall contacts after the last sub-step.
    pub fn contact_count(&self) -> (usize, usize) {
        self.contacts.last_contacts
    }
    /// Counts of floating, grounded and passed logs.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for b in &self.logs.bodies {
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
        for b in &self.logs.bodies {
            if b.state != LogState::Passed {
                let m = self.setup.shapes[b.class as usize].body_mass;
                p[0] += m * b.twist.vx;
                p[1] += m * b.twist.vy;
            }
        }
        p
    }
    /// Sets the velocity of log `k`; element velocities follow (eq. 10).
    pub fn set_twist(&mut self, k: usize, twist: Twist) {
        if self.logs.bscratch[k].asleep {
            self.wake_island(self.logs.bscratch[k].island);
        }
        self.logs.bodies[k].twist = twist;
        let r = self.element_range(k);
        for e in r {
            let kin = &mut self.elements.kin[e];
            kin.ux = twist.vx - twist.omega * kin.oy;
            kin.uy = twist.vy + twist.omega * kin.ox;
        }
    }

    /// Clusters of logs linked by contacts after the last sub-step (union–find over the
    /// element–element contacts of the neighbour list), and which clusters touch an
    /// obstacle or a wall. Diagnostics call a log *trapped* when its cluster touches an
    /// obstacle and it is slow. Cluster ids are numbered in order of their lowest log index.
    pub(crate) fn contact_clusters(&self) -> Clusters {
        self.clusters_where(|_| true, |_| None).0
    }

    /// [`DemSystem::contact_clusters`] through the logs that `link` accepts only (a log it
    /// refuses is a cluster of its own), and per cluster the lowest `island` id of the logs
    /// outside it that its logs touch (`u32::MAX`: none): the sleeping islands holding it.
    pub(crate) fn clusters_where(
        &self,
        link: impl Fn(usize) -> bool,
        island: impl Fn(usize) -> Option<u32>,
    ) -> (Clusters, Vec<u32>) {
        let n = self.logs.bodies.len();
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
        let mut held_by = vec![u32::MAX; n];
        for (e, h) in self.contacts.history.iter().enumerate() {
            let a = self.elements.stat[e].log as usize;
            if self.logs.bodies[a].state == LogState::Passed {
                continue;
            }
            for (partner, _) in h.iter(self.contacts.hist_n[e] as usize) {
                if partner >= WALL_ID {
                    touches_wall[a] = true;
                } else if partner >= OBSTACLE_ID {
                    touches_obstacle[a] = true;
                }
            }
            if e + 1 >= self.contacts.nbr.own_start.len() {
                continue;
            }
            for entry in self.contacts.nbr.own_of(e) {
                if entry.log & TOUCHING != 0 {
                    let b = (entry.log & !TOUCHING) as usize;
                    if self.logs.bodies[b].state == LogState::Passed {
                        continue;
                    }
                    if !(link(a) && link(b)) {
                        for (x, y) in [(a, b), (b, a)] {
                            if let (true, Some(id)) = (link(x), island(y)) {
                                held_by[x] = held_by[x].min(id);
                            }
                        }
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
        let mut held = Vec::new();
        for k in 0..n {
            if self.logs.bodies[k].state == LogState::Passed {
                continue;
            }
            let r = find(&mut parent, k);
            if root_id[r] == usize::MAX {
                root_id[r] = out.size.len();
                out.size.push(0);
                out.touches_obstacle.push(false);
                out.touches_wall.push(false);
                held.push(u32::MAX);
            }
            let c = root_id[r];
            cluster_of[k] = c;
            out.size[c] += 1;
            out.touches_obstacle[c] |= touches_obstacle[k];
            out.touches_wall[c] |= touches_wall[k];
            held[c] = held[c].min(held_by[k]);
        }
        out.cluster_of = cluster_of;
        (out, held)
    }
}

/// Contact clusters of logs (see [`DemSystem::contact_clusters`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Clusters {
    /// Cluster id of each log; `usize::MAX` for passed logs.
    pub cluster_of: Vec<usize>,
    /// Number of logs in each cluster.
    pub size: Vec<usize>,
    /// Whether some log of the cluster touches an obstacle (pier, tree).
    pub touches_obstacle: Vec<bool>,
    /// Whether some log of the cluster touches a wall (bank).
    pub touches_wall: Vec<bool>,
}
