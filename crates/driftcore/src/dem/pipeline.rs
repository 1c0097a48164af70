//! Time stepping: the DEM sub-steps of one flow step, the rigid-body update (eqs. 6–10),
//! semi-implicit drag (eqs. 1–2), bed friction, the dry-cell rule, exits, and the reaction
//! handed back to the flow.
//!
//! One call of [`DemSystem::advance`] runs `n = ceil(dt_flow / dt_dem)` equal sub-steps of
//! `dt = dt_flow / n ≤ dt_dem` with the flow frozen, `dt_dem` kept within
//! `dem.contact_stability` of the stability limit of the contacts in force at the start of the
//! step (`contact::step_limit`). Each sub-step:
//!
//! 1. supplies the logs that are due (rate supplies), samples their elements;
//! 2. rebuilds the cell list and the neighbour list if the listed elements may have moved
//!    half the list's skin against one another since it was built (`list_spread`: logs
//!    drifting alike do not age it), and only the piers, trees and banks each element may
//!    touch if an element may have moved half the skin since they were listed
//!    (`broad_phase`; rare);
//! 3. **pairs**, in parallel over chunks of logs: the element–element contact force of
//!    every listed pair, once per pair, with its tangential spring (eqs. 3–5, `contact`);
//!    pairs are evaluated in batches so that their long dependent chains overlap. With
//!    `dem.bounded_damping` a pair's dashpots are scaled by `1/max(1, dt r)`, r the smaller
//!    of its two logs' damping rates `Σ 2η (1/M + r²/I)` of the last sub-step, so that the
//!    dashpots between logs pressed at dozens of elements take about their whole relative
//!    velocity in one sub-step and no more (the backward-Euler limit of an overdamped mode),
//!    while a log arriving at a jam collides with the law as it is (the smaller rate is its
//!    own: a collision of two of the paper's logs is at dt r ≈ 0.05). One scale per pair
//!    keeps its forces opposite, so momentum stays exact; against piers, trees and banks the
//!    log's own rate scales. (The larger rate of the two, which bounds every log's sum,
//!    raised the largest overlap in the paper meander's forming jam from 0.025 to 0.045 d;
//!    the smaller gives 0.033 d against 0.025 d for the explicit law at 7e-5 s.)
//! 4. **logs**, in parallel over the same chunks, each log on its own data only (reading the
//!    start-of-step state of the others, writing the next-step buffers):
//!    * its elements' contact forces: their pairs' forces (the lower element of a pair gets
//!      +f, the higher −f, so no atomics and no thread-dependent sums) and the obstacle and
//!      wall contacts;
//!    * the rigid-body velocity update with drag implicit, then bed friction for grounded
//!      logs, then the pose (`θ` integrated; symplectic Euler: positions from the new
//!      velocity);
//!    * its elements: drag impulse of the sub-step (kept per cell for the reaction),
//!      positions and velocities rebuilt from the pose (eq. 10 — no shape drift);
//!    * then, chunk by chunk after its logs, the fluid sampled at the new positions (this
//!      sample serves the next sub-step), a log's elements in batches through
//!      [`FluidField::sample_many`], each from its last cell and local coordinates
//!      ([`super::SampleHint`]);
//! 5. logs that stepped an element onto a dry cell, whose elements left the domain or whose
//!    pose is not finite are dealt with (sequentially, in log order; rare).
//!
//! Each pass is one fork–join tree over the chunks (at least 256 elements each of the logs
//! the pass advances, `schedule::chunk_active`; cut anew for each block, and by all logs
//! when logs were added): the few logs in contact of a drifting lump still share the
//! threads, and a pass that advances fewer than 512 elements runs sequentially.
//!
//! **Exit.** A log with an element outside the domain has its centre tested: when
//! `FluidField::sample` is `None` there, the exit predicate decides between the downstream
//! boundary (the log becomes Passed and leaves contact detection) and a bank
//! (`Error::Driftwood`). A log whose elements are all inside is taken to have its centre
//! inside.
use super::broad_phase::{CellList, TOUCHING};
use super::contact::boundary::element_contacts;
use super::contact::pairs::PairShared;
use super::contact::{ContactLaw, History, OBSTACLE_ID, WALL_ID};
use super::drag::{
    book_drag_impulse, book_fluid_impulse, drag_beta, hand_back_reaction, log_element_water,
    ElemDrag, ReactionAcc,
};
use super::grounding::{bed_friction_on_log, went_dry};
use super::log::LogShape;
use super::params::{ContactMass, BOUNDED_DAMPING_ABOVE};
use super::rigid_body::{advance_pose, element_on_body, rigid_velocity_update, BodyAccum};
use super::schedule::PassMode;
use super::state::{
    Body, BodyScratch, ElemFluid, ElemKin, ElemStatic, Elements, LogState, PartnerConst,
};
use super::system::DemSystem;
use super::FluidField;
use crate::error::{Error, Result};

const FLAG_DRY: u8 = 1;
const FLAG_OUTSIDE: u8 = 2;
const FLAG_BAD_FLUID: u8 = 4;
const FLAG_NONFINITE: u8 = 8;

/// The scratch of the pipeline, kept between sub-steps so that a step does not allocate.
#[derive(Debug)]
pub(crate) struct Scratch {
    /// The cell list the neighbour list is built from (`broad_phase`).
    pub(crate) cells: CellList,
    /// The cell list of the elements whose logs are not frozen (asleep since the last
    /// build), which frozen elements scan (`NeighbourList::build`).
    pub(crate) cells_awake: CellList,
    /// Per log: frozen for the rebuild (scratch of `rebuild_neighbours`).
    pub(crate) frozen: Vec<bool>,
    /// Per log: whether its elements may come near a pier, tree or bank before the next
    /// rebuild (scratch of `build_statics`).
    pub(crate) near_static: Vec<bool>,
    /// Scratch of the dry-cell rule: (element, offset, normal).
    pub(crate) dry_scratch: Vec<(usize, [f64; 2], [f64; 2])>,
    /// The fluid's share of the pass's time when it was last timed ([`TIMED_EVERY`]).
    pub(crate) fluid_share: f64,
    /// Passes run (which of them are timed).
    pub(crate) passes: usize,
    /// The contact network of `contact::step_limit`.
    pub(crate) network: super::contact::step_limit::Network,
}

/// What one call of [`DemSystem::advance`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Number of DEM sub-steps run (`ceil(dt_flow / dt_dem)`, or 0 when there is no log to
    /// move and none to come).
    pub substeps: usize,
    /// Length of each sub-step \[s\].
    pub dt_sub: f64,
    /// Element–element contact pairs after the last sub-step.
    pub contacts: usize,
    /// Element–obstacle and element–wall contacts after the last sub-step.
    pub boundary_contacts: usize,
    /// Largest element–element overlap over the sub-steps, over the mean diameter of the pair.
    pub max_overlap_ratio: f64,
    /// Largest element–obstacle/wall overlap over the sub-steps, over the element diameter.
    pub max_boundary_overlap_ratio: f64,
    /// Momentum the fluid gave the logs by drag [N s] (= the sum of `reaction`).
    pub drag_impulse: [f64; 2],
    /// Momentum obstacles and walls gave the logs [N s].
    pub boundary_impulse: [f64; 2],
    /// Momentum bed friction and the dry-cell rule gave the logs [N s].
    pub bed_impulse: [f64; 2],
    /// Logs floating, grounded, passed (all passed so far) after the step.
    pub floating: usize,
    /// See `floating`.
    pub grounded: usize,
    /// See `floating`.
    pub passed: usize,
    /// Logs that passed the downstream boundary during this step.
    pub newly_passed: usize,
    /// Logs supplied during this step.
    pub supplied: usize,
    /// Contacts that found no free history slot (sub-step × contact), see `HISTORY_CAP`.
    pub history_overflow: usize,
    /// Drag impulses merged into a neighbouring cell because an element crossed more than
    /// `REACTION_SLOTS` cells in one flow step.
    pub reaction_overflow: usize,
    /// Logs stopped by the dry-cell rule (sub-step × log).
    pub dry_stops: usize,
    /// Sub-steps that rebuilt the cell list and the neighbour list (`broad_phase`).
    pub neighbour_rebuilds: usize,
    /// Logs that took long steps instead of the contact sub-steps (`schedule`).
    pub free_logs: usize,
    /// Long steps they took.
    pub free_steps: usize,
    /// Logs asleep in islands at rest (`schedule`).
    pub asleep_logs: usize,
}

/// What a sub-step pass found, merged over chunks: only order-independent reductions
/// (integer sums, max, min, bit OR), so the result does not depend on the chunking or on the
/// number of threads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PassStats {
    /// Element–element contact pairs.
    pub(crate) ee: usize,
    /// Element–obstacle/wall contacts.
    pub(crate) eb: usize,
    /// Obstacle/wall contacts without a history slot.
    pub(crate) overflow: usize,
    pub(crate) max_ee: f64,
    pub(crate) max_eb: f64,
    pub(crate) reaction_overflow: usize,
    /// Bound of the largest displacement of an element in the sub-step \[m\].
    pub(crate) max_step: f64,
    /// OR of the log flags.
    pub(crate) flags: u8,
    /// Thread seconds of the log pass spent on the bodies and on sampling the fluid (for
    /// `DemTimings`; summed over chunks, never read by the physics).
    pub(crate) cpu_bodies: f64,
    pub(crate) cpu_fluid: f64,
    /// Elements advanced.
    pub(crate) elements: usize,
    /// Elements whose fluid was sampled anew (the others kept their sample).
    pub(crate) samples: usize,
}

impl Default for PassStats {
    fn default() -> Self {
        PassStats {
            ee: 0,
            eb: 0,
            overflow: 0,
            max_ee: 0.0,
            max_eb: 0.0,
            reaction_overflow: 0,
            max_step: 0.0,
            flags: 0,
            cpu_bodies: 0.0,
            cpu_fluid: 0.0,
            elements: 0,
            samples: 0,
        }
    }
}

impl PassStats {
    pub(crate) fn merge(a: Self, b: Self) -> Self {
        PassStats {
            ee: a.ee + b.ee,
            eb: a.eb + b.eb,
            overflow: a.overflow + b.overflow,
            max_ee: a.max_ee.max(b.max_ee),
            max_eb: a.max_eb.max(b.max_eb),
            reaction_overflow: a.reaction_overflow + b.reaction_overflow,
            max_step: a.max_step.max(b.max_step),
            flags: a.flags | b.flags,
            cpu_bodies: a.cpu_bodies + b.cpu_bodies,
            cpu_fluid: a.cpu_fluid + b.cpu_fluid,
            elements: a.elements + b.elements,
            samples: a.samples + b.samples,
        }
    }
}

/// What every log reads during the sub-step pass (nothing here is written by the pass).
pub(crate) struct Shared<'a, F: FluidField> {
    pub(crate) stat: &'a [ElemStatic],
    pub(crate) partner: &'a [PartnerConst],
    pub(crate) shapes: &'a [LogShape],
    pub(crate) fluid_cur: &'a [ElemFluid],
    pub(crate) own_start: &'a [u32],
    pub(crate) force: &'a [[f64; 2]],
    /// √m* of each pair's damping (`NeighbourList::damp`).
    pub(crate) damp: &'a [f64],
    /// `DemParams::bounded_damping`.
    pub(crate) bounded_damping: bool,
    pub(crate) mirror_start: &'a [u32],
    pub(crate) mirror: &'a [u32],
    pub(crate) chunks: &'a [(u32, u32)],
    pub(crate) grid: &'a super::obstacles::StaticGrid,
    /// Each element's obstacles and walls that may touch it (`NeighbourList::static_start`,
    /// `static_items`): read by the contact passes, which never query `grid`.
    pub(crate) static_start: &'a [u32],
    pub(crate) static_items: &'a [u32],
    /// Each element's `NeighbourList::lone`.
    pub(crate) lone: &'a [bool],
    pub(crate) obstacles: &'a [super::obstacles::Obstacle],
    pub(crate) walls: &'a [super::obstacles::Wall],
    pub(crate) fluid: &'a F,
    pub(crate) law: ContactLaw,
    pub(crate) mode: ContactMass,
    /// Which logs this pass advances (`schedule`).
    pub(crate) pass: PassMode,
    /// `dem.sleep_calm_logs`: awake logs may press on sleeping ones.
    pub(crate) calm_logs: bool,
    pub(crate) dt: f64,
    pub(crate) dry: f64,
    /// `DemParams::resample_cells`.
    pub(crate) resample: f64,
    pub(crate) mu_b: f64,
    /// `DemParams::forces`.
    pub(crate) forces: super::params::LogForces,
    /// Which build of the kernels runs (`schedule`).
    pub(crate) simd: crate::simd::Simd,
    /// Whether the chunks time their two parts (`DemTimings`' split of the pass; one
    /// sub-step in [`TIMED_EVERY`]).
    pub(crate) timed: bool,
}

/// One sub-step in this many has its pass's split between the bodies and the fluid timed
/// (the clock costs ~1 % of a sub-step); the others take the last measured split.
const TIMED_EVERY: usize = 16;

/// What the pass writes, for logs `log0..` and their elements `e0..` (global indices of the
/// first item of each slice).
pub(crate) struct PassMut<'a> {
    pub(crate) log0: usize,
    pub(crate) e0: usize,
    pub(crate) bodies: &'a mut [Body],
    pub(crate) bsc: &'a mut [BodyScratch],
    /// Kinematics of the elements, updated in place (the pair pass, the only reader of
    /// other logs' elements, is done).
    pub(crate) kin: &'a mut [ElemKin],
    pub(crate) fluid_next: &'a mut [ElemFluid],
    pub(crate) drag: &'a mut [ElemDrag],
    pub(crate) react: &'a mut [ReactionAcc],
    pub(crate) hist_n: &'a mut [u8],
    pub(crate) history: &'a mut [History],
}

/// What the sleeping logs hold (`DemSystem::held_contacts`).
#[derive(Clone, Copy, Debug, Default)]
struct HeldContacts {
    /// Touching element–element pairs between two sleeping logs.
    ee: usize,
    /// Element–obstacle/wall contacts of sleeping elements.
    eb: usize,
    /// Largest element–element overlap over the pair's summed radii.
    max_ee: f64,
    /// Largest element–obstacle/wall overlap over the element's diameter.
    max_eb: f64,
}

/// Elements per log whose water (velocity and force beyond eqs. 1–2) a sub-step keeps
/// between its force sums and its booking of the impulse on the flow (4 KiB on the stack).
const WATER_KEPT: usize = 128;

/// The sub-step of the logs of one chunk, then the fluid at their new element positions.
#[inline(always)]
pub(crate) fn pass_leaf<F: FluidField>(sh: &Shared<'_, F>, mut m: PassMut<'_>) -> PassStats {
    let mut stats = PassStats::default();
    let t0 = sh.timed.then(std::time::Instant::now);
    for l in 0..m.bodies.len() {
        step_log(sh, &mut m, l, &mut stats);
    }
    let t1 = sh.timed.then(std::time::Instant::now);
    for l in 0..m.bodies.len() {
        sample_log(sh, &mut m, l, &mut stats);
    }
    if let (Some(t0), Some(t1)) = (t0, t1) {
        stats.cpu_bodies = (t1 - t0).as_secs_f64();
        stats.cpu_fluid = t1.elapsed().as_secs_f64();
    }
    stats
}

/// One log's sub-step: the contact forces on its elements, the rigid-body velocity update
/// with implicit drag and bed friction, the pose; then its elements rebuilt from the pose
/// and their drag impulse added to the reaction (the fluid at the new positions is sampled
/// by [`sample_log`]). Reads only the start-of-step state of other logs, writes only its own.
#[inline(always)]
fn step_log<F: FluidField>(
    sh: &Shared<'_, F>,
    m: &mut PassMut<'_>,
    l: usize,
    stats: &mut PassStats,
) {
    let k = m.log0 + l;
    let b = &mut m.bodies[l];
    let sc = &mut m.bsc[l];
    let first = b.first as usize;
    let n = b.n as usize;
    let le = first - m.e0;
    sc.flags = 0;
    if b.state == LogState::Passed {
        // frozen where it left (both fluid buffers alike), out of contact detection
        m.fluid_next[le..le + n].copy_from_slice(&sh.fluid_cur[first..first + n]);
        m.hist_n[le..le + n].fill(0);
        return;
    }
    if sh.pass.skips(sc) {
        // sits this pass out, writing neither fluid buffer (`DemSystem::sync_skipped`)
        if sc.asleep && sh.calm_logs && sh.pass != PassMode::Free {
            // asleep, with awake logs allowed to press on it (`dem.sleep_calm_logs`; whole
            // islands wake before anything touches them): what the pair pass found on its
            // elements (their push; its island's own contacts cancel in the sums) is held by
            // the island's obstacles, walls or bed, like its drag (`schedule`)
            let mut f = [0.0f64; 2];
            for e in first..first + n {
                let own_pairs = sh.own_start[e] as usize..sh.own_start[e + 1] as usize;
                for p in &sh.force[own_pairs] {
                    f[0] += p[0];
                    f[1] += p[1];
                }
                let mirrored = sh.mirror_start[e] as usize..sh.mirror_start[e + 1] as usize;
                for &q in &sh.mirror[mirrored] {
                    let p = &sh.force[q as usize];
                    f[0] -= p[0];
                    f[1] -= p[1];
                }
            }
            let held = if sc.held_by_bed {
                &mut sc.bed_impulse
            } else {
                &mut sc.boundary_impulse
            };
            held[0] -= sh.dt * f[0];
            held[1] -= sh.dt * f[1];
        }
        if sc.asleep {
            // its contacts with piers, trees and banks, held with it, still count
            stats.eb += m.hist_n[le..le + n]
                .iter()
                .map(|&h| h as usize)
                .sum::<usize>();
        }
        return;
    }
    // a free log's pairs are out of reach: their forces are not read (the pair pass does
    // not run during the long steps)
    let pairs = sh.pass != PassMode::Free;
    // the dashpots of the log's contacts: scaled by the share they took last sub-step
    // (`dem.bounded_damping`, module docs); their rate summed for the next one
    let bounded = pairs && sh.bounded_damping;
    let damp_scale = if bounded {
        1.0 / (sh.dt * sc.damp_rate).max(BOUNDED_DAMPING_ABOVE)
    } else {
        1.0
    };
    let mut damp_rate = 0.0f64;
    stats.elements += n;
    let shape = &sh.shapes[b.class as usize];
    let own = &sh.partner[k];
    let (dt, dry) = (sh.dt, sh.dry);
    // contacts and the sums of the velocity update
    let mut acc = BodyAccum::default();
    let mut n_bed = 0.0;
    let mut boundary = [0.0f64; 2];
    // the piers, trees and banks that may touch an element: in the contact passes its list
    // of them (`NeighbourList::build_statics`); in the long steps a grid query per element,
    // unless one coarse look-up finds the whole log nowhere near one
    let near_static = !pairs && {
        let (lo, hi) = b.elements_box(sc.cos, sc.sin, 0.0);
        sh.grid.may_touch_box(lo, hi)
    };
    // this log's elements (slices of length n: no bounds checks inside the loops)
    let els = first..first + n;
    let kin = &mut m.kin[le..le + n];
    let fluid = &sh.fluid_cur[els.clone()];
    let drag = &mut m.drag[le..le + n];
    let (hist_n, history) = (&mut m.hist_n[le..le + n], &mut m.history[le..le + n]);
    // the forces beyond eqs. 1–2 (`drag`), with the log's angle at the start of the sub-step
    let beyond_paper = sh.forces.any();
    let cs0 = [sc.cos, sc.sin];
    // their water velocity and force per element, kept for the booking below (a log with
    // more elements than the buffer evaluates them again there, from the same inputs)
    let keep = beyond_paper && n <= WATER_KEPT;
    // (written only where it is kept: a 4 KiB memset per log and sub-step otherwise)
    let mut water_buf;
    let water: &mut [([f64; 2], [f64; 2])] = if keep {
        water_buf = [([0.0f64; 2], [0.0f64; 2]); WATER_KEPT];
        &mut water_buf[..n]
    } else {
        &mut []
    };
    // The loop over the elements, written once and expanded twice: for the contact passes
    // and for the long steps. `$contacts` (code of element `$i`, its kinematics `$me` and
    // history count `$h`; inline code, as a closure is not inlined into the AVX2 copy of
    // the pass) gives the element's own pairs, mirrored pairs and static candidates, or
    // `None` for an element with nothing within reach (half the element sub-steps of
    // meander_bar_trees), which adds nothing: its sums of `element_contacts` are of nothing,
    // and a zero added to these sums (which start at +0 and so are never −0) leaves them
    // as they are. In the contact passes it reads the neighbour list through slices of the
    // log's own length, which the compiler then indexes without bounds checks (−2.2 % of
    // the instructions of meander_bar_trees while the jam forms, against one loop for both).
    macro_rules! element_loop {
        ($i:ident, $me:ident, $h:ident => $contacts:expr) => {
            for i in 0..n {
                let me = &kin[i];
                let contacts = {
                    let ($i, $me, $h) = (i, me, hist_n[i]);
                    $contacts
                };
                if let Some((own_pairs, mirrored, statics)) = contacts {
                    let (f, fb, sqrt_m) = element_contacts(
                        own_pairs,
                        mirrored,
                        me,
                        own,
                        statics,
                        bounded,
                        damp_scale,
                        sh,
                        &mut hist_n[i],
                        &mut history[i],
                        stats,
                    );
                    if sqrt_m > 0.0 {
                        damp_rate +=
                            sqrt_m * (own.inv_mb + (me.ox * me.ox + me.oy * me.oy) * own.inv_ib);
                    }
                    boundary[0] += fb[0];
                    boundary[1] += fb[1];
                    acc.add_force([me.ox, me.oy], f);
                }
                let fl = &fluid[i];
                if beyond_paper {
                    let (beta, uf, f_ex) =
                        log_element_water(shape, i, cs0, fl, me, sh.fluid, &sh.forces, dry);
                    drag[i].beta = beta;
                    if keep {
                        water[i] = (uf, f_ex);
                    }
                    acc.add_force([me.ox, me.oy], f_ex);
                    if beta > 0.0 {
                        acc.add_drag([me.ox, me.oy], beta, uf);
                    }
                } else {
                    let beta = drag_beta(shape, fl, me, dry);
                    drag[i].beta = beta;
                    if beta > 0.0 {
                        acc.add_drag([me.ox, me.oy], beta, [fl.u, fl.v]);
                    }
                }
                if fl.inside {
                    n_bed += shape.bed_normal_force(fl.h);
                }
            }
        };
    }
    if pairs {
        let own_start = &sh.own_start[first..=first + n];
        let mirror_start = &sh.mirror_start[first..=first + n];
        let static_start = &sh.static_start[first..=first + n];
        let lone = &sh.lone[els.clone()];
        element_loop!(i, _me, h => if lone[i] && h == 0 {
            None
        } else {
            Some((
                own_start[i]..own_start[i + 1],
                mirror_start[i]..mirror_start[i + 1],
                &sh.static_items[static_start[i] as usize..static_start[i + 1] as usize],
            ))
        });
    } else {
        // (the neighbour list may not list these elements at all)
        element_loop!(_i, me, _h => {
            let statics: &[u32] = if near_static {
                sh.grid.query([me.x, me.y])
            } else {
                &[]
            };
            Some((0..0, 0..0, statics))
        });
    }
    sc.boundary_impulse[0] += dt * boundary[0];
    sc.boundary_impulse[1] += dt * boundary[1];
    if bounded {
        sc.damp_rate = sh.law.eta_n_per_sqrt_m * damp_rate;
    }
    // the body
    let q0 = [b.twist.vx, b.twist.vy, b.twist.omega];
    let q_star = rigid_velocity_update(q0, shape.body_mass, shape.inertia, &acc, dt);
    sc.q_star = q_star;
    let mut q = q_star;
    sc.grounded = n_bed > 0.0;
    if n_bed > 0.0 {
        q = bed_friction_on_log(shape, kin, fluid, q_star, sh.mu_b, dt, &mut sc.bed_impulse);
    }
    advance_pose(b, sc, q, dt);
    let (s, c) = (sc.sin, sc.cos);
    let mut flags = 0u8;
    if ![b.pose.x, b.pose.y, b.pose.theta, q[0], q[1], q[2]]
        .iter()
        .all(|v| v.is_finite())
    {
        flags |= FLAG_NONFINITE;
    }
    // no element moves further than the centre plus |Δθ| times its distance from it
    let (dxg, dyg) = (b.pose.x - sc.old.x, b.pose.y - sc.old.y);
    stats.max_step = stats
        .max_step
        .max((dxg * dxg + dyg * dyg).sqrt() + (b.pose.theta - sc.old.theta).abs() * b.r_max);
    // its elements (eq. 10), their drag impulse and the fluid at the new positions
    let (pose, t) = (b.pose, b.twist);
    let stat = &sh.stat[els];
    let react = &mut m.react[le..le + n];
    for i in 0..n {
        let st = &stat[i];
        let booked = if beyond_paper {
            // the water of the pass above
            let (uf, f_ex) = if keep {
                water[i]
            } else {
                let (_, uf, f_ex) =
                    log_element_water(shape, i, cs0, &fluid[i], &kin[i], sh.fluid, &sh.forces, dry);
                (uf, f_ex)
            };
            book_fluid_impulse(
                &mut drag[i],
                &fluid[i],
                uf,
                f_ex,
                &kin[i],
                q_star,
                dt,
                &mut react[i],
            )
        } else {
            book_drag_impulse(&mut drag[i], &fluid[i], &kin[i], q_star, dt, &mut react[i])
        };
        if !booked {
            stats.reaction_overflow += 1;
        }
        kin[i] = element_on_body(&pose, &t, [st.bx, st.by], c, s);
    }
    b.state = if sc.grounded {
        LogState::Grounded
    } else {
        LogState::Floating
    };
    sc.flags = flags;
    stats.flags |= flags;
}

/// The fluid at the new positions of log `l`'s elements (after [`step_log`]; this sample
/// serves the next sub-step), each searched from the element's last location, and the flags
/// it raises (went dry, outside, not finite).
#[inline(always)]
fn sample_log<F: FluidField>(
    sh: &Shared<'_, F>,
    m: &mut PassMut<'_>,
    l: usize,
    stats: &mut PassStats,
) {
    let b = &m.bodies[l];
    if b.state == LogState::Passed || sh.pass.skips(&m.bsc[l]) {
        return;
    }
    let first = b.first as usize;
    let n = b.n as usize;
    let le = first - m.e0;
    let dry = sh.dry;
    let mut flags = 0u8;
    const B: usize = super::SAMPLE_BATCH;
    let mut pts = [[0.0f64; 2]; B];
    let mut hints = [super::SampleHint::NONE; B];
    let mut out: [Option<super::FluidSample>; B] = [None; B];
    let kin = m.kin[le..le + n].chunks(B);
    let cur = sh.fluid_cur[first..first + n].chunks(B);
    let next = m.fluid_next[le..le + n].chunks_mut(B);
    let mut idx = [0usize; B];
    for ((kin, cur), next_b) in kin.zip(cur).zip(next) {
        // an element still within the room of its last sample keeps it (same cell, the flow
        // frozen: nothing in the flags below can change); the others are sampled
        let mut ns = 0;
        for k in 0..kin.len() {
            let (dx, dy) = (kin[k].x - cur[k].at[0], kin[k].y - cur[k].at[1]);
            if dx * dx + dy * dy < cur[k].room2 {
                next_b[k] = cur[k];
            } else {
                pts[ns] = [kin[k].x, kin[k].y];
                hints[ns] = cur[k].sample_hint();
                idx[ns] = k;
                ns += 1;
            }
        }
        stats.samples += ns;
        if ns == 0 {
            continue;
        }
        sh.fluid
            .sample_many(&pts[..ns], &mut hints[..ns], &mut out[..ns]);
        for s in 0..ns {
            let k = idx[s];
            let mut next = ElemFluid::from_sample(out[s], hints[s]);
            if went_dry(&cur[k], &next, dry) {
                flags |= FLAG_DRY;
            }
            if !next.inside {
                flags |= FLAG_OUTSIDE;
            } else if (next.u * 0.0 + next.v * 0.0 + next.h * 0.0) != 0.0 {
                // x · 0 is 0 for a finite x and NaN for ±∞ or NaN: all three finite in one test
                flags |= FLAG_BAD_FLUID;
            } else if sh.resample > 0.0 {
                let [edge, size] = sh.fluid.sample_room(pts[s][0], pts[s][1], &hints[s]);
                let room = edge.min(sh.resample * size);
                next.at = pts[s];
                next.room2 = if room > 0.0 { room * room } else { 0.0 };
            }
            next_b[k] = next;
        }
    }
    m.bsc[l].flags |= flags;
    stats.flags |= flags;
}

/// How far the elements of the listed logs (neither free nor passed) may have moved against
/// one another since the neighbour list was built \[m\]: the largest `|D − U| + |Δθ| r_max`
/// over those logs, with `D` a log's displacement since the build, `Δθ` its turn and `U` the
/// middle of the box of their displacements. Two elements that were further apart than
/// their radii and the skin at the build can touch only once their displacements differ by
/// the skin, so only after this has grown to half the skin: what moves all the listed logs
/// alike (a raft drifting down the river) does not age the list. The piers, trees and banks
/// do not drift with them: their lists age by the elements' own moves (`moved`).
fn list_spread(bodies: &[Body], bsc: &[BodyScratch]) -> f64 {
    let listed = || {
        bodies
            .iter()
            .zip(bsc)
            .filter(|(b, sc)| b.state != LogState::Passed && !sc.free)
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (b, sc) in listed() {
        let d = [b.pose.x - sc.list_pose.x, b.pose.y - sc.list_pose.y];
        for a in 0..2 {
            lo[a] = lo[a].min(d[a]);
            hi[a] = hi[a].max(d[a]);
        }
    }
    let u = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    listed().fold(0.0, |m: f64, (b, sc)| {
        let d = [
            b.pose.x - sc.list_pose.x - u[0],
            b.pose.y - sc.list_pose.y - u[1],
        ];
        m.max(
            (d[0] * d[0] + d[1] * d[1]).sqrt()
                + (b.pose.theta - sc.list_pose.theta).abs() * b.r_max,
        )
    })
}

/// The neighbour list's position of element `e` (centre, radius, log), `None` for the
/// elements it leaves out: those of passed logs and of free logs, which are out of every
/// contact's reach for the flow step (`schedule`) and join the list when they stop being
/// free, which marks it stale.
fn listed<'a>(
    elements: &'a Elements,
    bodies: &'a [Body],
    bsc: &'a [BodyScratch],
) -> impl Fn(usize) -> Option<(f64, f64, f64, u32)> + Sync + Copy + 'a {
    move |e: usize| {
        let s = &elements.stat[e];
        let b = &bodies[s.log as usize];
        if b.state == LogState::Passed || bsc[s.log as usize].free {
            None
        } else {
            Some((elements.kin[e].x, elements.kin[e].y, b.r, s.log))
        }
    }
}

impl DemSystem {
    /// Advances the logs by one flow step `dt_flow` \[s\] with the flow frozen (see the module
    /// docs), adding to `reaction[cell]` the drag impulse [N s] the fluid gave the logs in
    /// that cell (the reaction on the fluid is minus it). `reaction.len()` must equal
    /// `fluid.n_cells()`.
    pub fn advance(
        &mut self,
        dt_flow: f64,
        fluid: &impl FluidField,
        reaction: &mut [[f64; 2]],
    ) -> Result<StepReport> {
        if !(dt_flow.is_finite() && dt_flow > 0.0) {
            return Err(Error::arg("dt_flow", dt_flow, "a finite time step > 0 [s]"));
        }
        if reaction.len() != fluid.n_cells() {
            return Err(Error::arg(
                "reaction",
                format!("{} cells", reaction.len()),
                &format!("one entry per flow cell ({})", fluid.n_cells()),
            ));
        }
        // the whole step on a worker thread of the current rayon pool (`schedule`)
        let started = std::time::Instant::now();
        let before = self.timings;
        let result = super::schedule::in_pool(|| self.advance_in_pool(dt_flow, fluid, reaction));
        // what the phases did not measure: supplies, the dry-cell rule, exits, pool entry
        let measured = self.timings.total_s() - before.total_s();
        self.timings.other_s += (started.elapsed().as_secs_f64() - measured).max(0.0);
        result
    }

    fn advance_in_pool(
        &mut self,
        dt_flow: f64,
        fluid: &impl FluidField,
        reaction: &mut [[f64; 2]],
    ) -> Result<StepReport> {
        // the sub-step, within the stability limit of the contacts in force
        let mut dt_dem = self.setup.dt_dem;
        let fraction = self.setup.params.contact_stability;
        if fraction > 0.0 {
            dt_dem = dt_dem.min(fraction * self.contact_step_limit());
        }
        let n_sub = (dt_flow / dt_dem).ceil().max(1.0) as usize;
        let dt = dt_flow / n_sub as f64;
        let mut rep = StepReport {
            substeps: 0,
            dt_sub: dt,
            ..Default::default()
        };
        let t0 = self.run.time_s;
        // the flow step in blocks of whole sub-steps; in each, which logs take the contact
        // sub-steps and which take long steps (`schedule`)
        // a new flow: no sample of the last one serves again
        for f in self.samples.fluid_cur.iter_mut() {
            f.room2 = 0.0;
        }
        // logs added since the last step are sampled before they are split
        self.sample_new_elements(fluid);
        // islands at rest fall asleep, sleeping ones whose water changed wake
        self.update_islands(dt_flow, fluid);
        let n_blocks = self.blocks_for_step(dt_flow).min(n_sub);
        let mut s_done = 0;
        'blocks: for blk in 0..n_blocks {
            let s_end = (blk + 1) * n_sub / n_blocks;
            let dt_block = (s_end - s_done) as f64 * dt;
            let split = self.split_for_step(dt_block);
            let contact_pass = if split.free > 0 {
                PassMode::Contact
            } else {
                PassMode::All
            };
            rep.free_logs = rep.free_logs.max(split.free);
            rep.asleep_logs = rep.asleep_logs.max(split.asleep);
            if split.asleep > 0 {
                rep.reaction_overflow += self.sleeping_drag(dt_block, fluid);
            }
            if split.contact > 0 || split.supply_due {
                self.sync_skipped(contact_pass);
                self.chunk_for(contact_pass);
                for s in s_done..s_end {
                    rep.supplied += self.run_rate_supplies(fluid)?;
                    if self.run.n_passed_total == self.logs.bodies.len()
                        && self.run.supplies.iter().all(|s| s.done())
                    {
                        // nothing to move and nothing will come: a scene pays nothing for an
                        // empty DEM
                        break 'blocks;
                    }
                    self.sample_new_elements(fluid);
                    self.substep(dt, fluid, &mut rep, contact_pass)?;
                    rep.substeps += 1;
                    self.run.time_s = t0 + (s + 1) as f64 * dt;
                }
            }
            self.run.time_s = t0 + s_end as f64 * dt;
            if split.free > 0 {
                // the free logs' long steps, ending with the block's contact sub-steps
                self.sync_skipped(PassMode::Free);
                self.chunk_for(PassMode::Free);
                let dt_free = dt_block / split.free_steps as f64;
                for _ in 0..split.free_steps {
                    self.substep(dt_free, fluid, &mut rep, PassMode::Free)?;
                    rep.free_steps += 1;
                }
            }
            s_done = s_end;
        }
        self.run.time_s = t0 + dt_flow;
        let t_react = std::time::Instant::now();
        // reaction and momentum sums, in element order then time order
        let n_cells = reaction.len();
        let (drag, merged) =
            match hand_back_reaction(&mut self.reaction.react, &mut self.reaction.drag, reaction) {
                Ok(d) => d,
                Err((e, c)) => {
                    return Err(Error::Driftwood {
                        time_s: self.run.time_s,
                        log: self.elements.stat[e].log as usize,
                        message: format!(
                    "FluidField::sample gave cell {c} for element {e}, but n_cells() is {n_cells}"
                ),
                    })
                }
            };
        rep.reaction_overflow += merged;
        let mut bnd = [0.0, 0.0];
        let mut bed = [0.0, 0.0];
        for sc in self.logs.bscratch.iter_mut() {
            bed[0] += sc.bed_impulse[0];
            bed[1] += sc.bed_impulse[1];
            sc.bed_impulse = [0.0, 0.0];
            bnd[0] += sc.boundary_impulse[0];
            bnd[1] += sc.boundary_impulse[1];
            sc.boundary_impulse = [0.0, 0.0];
        }
        self.timings.reaction_s += t_react.elapsed().as_secs_f64();
        rep.drag_impulse = drag;
        rep.boundary_impulse = bnd;
        rep.bed_impulse = bed;
        if self.logs.bscratch.iter().any(|sc| sc.asleep) {
            let held = self.held_contacts();
            if rep.substeps == 0 {
                // no contact sub-step ran (every awake log free): the contacts are those the
                // sleeping logs hold
                self.contacts.last_contacts = (held.ee, held.eb);
            }
            rep.max_overlap_ratio = rep.max_overlap_ratio.max(held.max_ee);
            rep.max_boundary_overlap_ratio = rep.max_boundary_overlap_ratio.max(held.max_eb);
        } else if rep.substeps == 0 {
            self.contacts.last_contacts = (0, 0);
        }
        rep.contacts = self.contacts.last_contacts.0;
        rep.boundary_contacts = self.contacts.last_contacts.1;
        let (f, g, p) = self.counts();
        rep.floating = f;
        rep.grounded = g;
        rep.passed = p;
        Ok(rep)
    }

    fn substep(
        &mut self,
        dt: f64,
        fluid: &impl FluidField,
        rep: &mut StepReport,
        pass: PassMode,
    ) -> Result<()> {
        // 2. cell list and neighbour list, when the list may miss a contact (free logs,
        // out of every contact's reach, need neither)
        let t0 = std::time::Instant::now();
        let contacts = pass != PassMode::Free;
        if contacts
            && self.contacts.nbr.needs_rebuild(
                self.elements.stat.len(),
                list_spread(&self.logs.bodies, &self.logs.bscratch),
            )
        {
            self.rebuild_neighbours();
            rep.neighbour_rebuilds += 1;
        } else if contacts && self.contacts.nbr.statics_aged() {
            // the elements may have moved half the skin since their piers, trees and banks
            // were listed (whatever they did against one another)
            self.build_statics();
        } else if contacts && self.contacts.nbr.static_start.len() != self.elements.stat.len() + 1 {
            // a list restored from a checkpoint
            self.build_statics();
        }
        let t1 = std::time::Instant::now();
        self.timings.neighbours_s += (t1 - t0).as_secs_f64();
        // 3. pairs: element–element contact forces, once per pair
        let sleeping = self.logs.bscratch.iter().any(|sc| sc.asleep);
        if contacts && sleeping && self.contacts.nbr.held_stale {
            let bsc = &self.logs.bscratch;
            self.contacts.nbr.mark_held(|log| bsc[log].asleep);
        }
        let pair_stats = if !contacts {
            PassStats::default()
        } else {
            let sh = PairShared {
                kin: &self.elements.kin,
                partner: &self.logs.partner,
                own_start: &self.contacts.nbr.own_start,
                owner: &self.contacts.nbr.owner,
                chunks: &self.schedule.chunks,
                law: self.setup.law,
                mode: self.setup.params.damping_mass,
                dt,
                simd: self.schedule.simd,
                bsc: &self.logs.bscratch,
                sleeping,
                held_end: &self.contacts.nbr.held_end,
                held_touching: &self.contacts.nbr.held_touching,
                bounded: self.setup.params.bounded_damping,
            };
            let n_own = self.contacts.nbr.own.len() - 1;
            let m = super::contact::pairs::PairMut {
                k0: 0,
                own: &mut self.contacts.nbr.own[..n_own],
                force: &mut self.contacts.nbr.force[..n_own],
                damp: &mut self.contacts.nbr.damp[..n_own],
            };
            super::schedule::pair_chunks(&sh, 0, self.schedule.chunks.len() - 1, m)
        };
        let t2 = std::time::Instant::now();
        self.timings.contacts_s += (t2 - t1).as_secs_f64();
        // 4. logs: contact sums, bodies, elements
        let stats = {
            let sh = Shared {
                stat: &self.elements.stat,
                partner: &self.logs.partner,
                shapes: &self.setup.shapes,
                fluid_cur: &self.samples.fluid_cur,
                own_start: &self.contacts.nbr.own_start,
                force: &self.contacts.nbr.force,
                damp: &self.contacts.nbr.damp,
                bounded_damping: self.setup.params.bounded_damping,
                mirror_start: &self.contacts.nbr.mirror_start,
                mirror: &self.contacts.nbr.mirror,
                chunks: &self.schedule.chunks,
                grid: &self.setup.static_grid,
                static_start: &self.contacts.nbr.static_start,
                lone: &self.contacts.nbr.lone,
                static_items: &self.contacts.nbr.static_items,
                obstacles: &self.setup.obstacles,
                walls: &self.setup.walls,
                fluid,
                law: self.setup.law,
                mode: self.setup.params.damping_mass,
                pass,
                calm_logs: self.setup.params.sleep_calm_logs,
                dt,
                dry: self.setup.params.dry_depth,
                resample: self.setup.params.resample_cells,
                mu_b: self.setup.params.bed_friction,
                forces: self.setup.params.forces,
                simd: self.schedule.simd,
                timed: self.scratch.passes.is_multiple_of(TIMED_EVERY),
            };
            self.scratch.passes += 1;
            let m = PassMut {
                log0: 0,
                e0: 0,
                bodies: &mut self.logs.bodies,
                bsc: &mut self.logs.bscratch,
                kin: &mut self.elements.kin,
                fluid_next: &mut self.samples.fluid_next,
                drag: &mut self.reaction.drag,
                react: &mut self.reaction.react,
                hist_n: &mut self.contacts.hist_n,
                history: &mut self.contacts.history,
            };
            super::schedule::pass_chunks(&sh, 0, self.schedule.chunks.len() - 1, m)
        };
        // the pass's wall time, split by the chunks' own times of the two parts
        let wall = t2.elapsed().as_secs_f64();
        let cpu = stats.cpu_bodies + stats.cpu_fluid;
        if cpu > 0.0 {
            self.scratch.fluid_share = stats.cpu_fluid / cpu;
        }
        let fluid_share = self.scratch.fluid_share;
        self.timings.fluid_s += wall * fluid_share;
        self.timings.bodies_s += wall * (1.0 - fluid_share);
        self.timings.element_samples += stats.samples as u64;
        if contacts {
            self.timings.substeps += 1;
            self.timings.element_substeps += stats.elements as u64;
            self.contacts.last_contacts = (pair_stats.ee, stats.eb);
        } else {
            self.timings.free_steps += 1;
            self.timings.free_element_steps += stats.elements as u64;
        }
        if contacts {
            // free logs are not in the neighbour list: their long steps do not age it
            self.contacts.nbr.moved += stats.max_step;
        }
        rep.max_overlap_ratio = rep.max_overlap_ratio.max(pair_stats.max_ee);
        rep.max_boundary_overlap_ratio = rep.max_boundary_overlap_ratio.max(stats.max_eb);
        rep.history_overflow += stats.overflow;
        rep.reaction_overflow += stats.reaction_overflow;

        // 5. logs flagged by their elements or with a non-finite pose (rare), in log order
        if stats.flags != 0 {
            for k in 0..self.logs.bodies.len() {
                let flags = self.logs.bscratch[k].flags;
                if flags == 0 {
                    continue;
                }
                let b = self.logs.bodies[k];
                if flags & FLAG_NONFINITE != 0 {
                    let (p, t) = (b.pose, b.twist);
                    return Err(Error::Driftwood {
                        time_s: self.run.time_s + dt,
                        log: k,
                        message: format!("non-finite pose {p:?} or velocity {t:?} (check the fluid samples and dt_dem)"),
                    });
                }
                if flags & FLAG_BAD_FLUID != 0 {
                    let e = self.element_range(k).find(|&e| {
                        let f = &self.samples.fluid_next[e];
                        f.inside && !(f.u.is_finite() && f.v.is_finite() && f.h.is_finite())
                    });
                    let e = e.unwrap_or(b.first as usize);
                    let f = self.samples.fluid_next[e];
                    return Err(Error::Driftwood {
                        time_s: self.run.time_s + dt,
                        log: k,
                        message: format!(
                            "the fluid sample at element {e} ({:.3}, {:.3}) is not finite: u = {}, v = {}, depth = {}",
                            self.elements.kin[e].x, self.elements.kin[e].y, f.u, f.v, f.h
                        ),
                    });
                }
                if flags & FLAG_DRY != 0 {
                    if !self.fix_dry(k, dt, fluid) {
                        rep.dry_stops += 1;
                    }
                    // the log was moved outside the pass's displacement bound
                    self.contacts.nbr.stale = true;
                }
                if flags & FLAG_OUTSIDE != 0 {
                    self.check_exit(k, dt, fluid, rep)?;
                }
            }
        }
        std::mem::swap(&mut self.samples.fluid_cur, &mut self.samples.fluid_next);
        Ok(())
    }

    /// The contacts sleeping logs hold, which no sub-step measures while they sleep (they do
    /// not move): the touching pairs of the neighbour list between two of them and their
    /// static contacts, and the largest overlaps of each — element–element over the pair's
    /// summed radii, element–obstacle/wall over the element's diameter (`StepReport`).
    fn held_contacts(&self) -> HeldContacts {
        let bsc = &self.logs.bscratch;
        let nbr = &self.contacts.nbr;
        let mut held = HeldContacts::default();
        for e in 0..self.elements.stat.len() {
            let li = self.elements.stat[e].log as usize;
            if !bsc[li].asleep {
                continue;
            }
            let (me, ri) = (&self.elements.kin[e], self.logs.partner[li].r);
            if e + 1 < nbr.own_start.len() {
                for p in nbr.own_of(e) {
                    let lj = (p.log & !TOUCHING) as usize;
                    if bsc[lj].asleep {
                        held.ee += (p.log & TOUCHING != 0) as usize;
                        let o = &self.elements.kin[p.j as usize];
                        let rs = ri + self.logs.partner[lj].r;
                        let delta = rs - (o.x - me.x).hypot(o.y - me.y);
                        held.max_ee = held.max_ee.max(delta / rs);
                    }
                }
            }
            let n = self.contacts.hist_n[e] as usize;
            held.eb += n;
            for &id in &self.contacts.history[e].partner[..n] {
                let touch = if id >= WALL_ID {
                    self.setup.walls[(id - WALL_ID) as usize].contact([me.x, me.y], ri)
                } else {
                    self.setup.obstacles[(id - OBSTACLE_ID) as usize].contact([me.x, me.y], ri)
                };
                if let Some(t) = touch {
                    held.max_eb = held.max_eb.max(t.overlap / (2.0 * ri));
                }
            }
        }
        held
    }

    /// Cuts the chunks of the passes for `mode` (`schedule::chunk_active`), once the logs
    /// are final for the block (a rebuild of the neighbour list after logs were added cuts
    /// them anew by all logs).
    fn chunk_for(&mut self, mode: PassMode) {
        if self.schedule.chunks.last()
            == Some(&(
                self.logs.bodies.len() as u32,
                self.elements.stat.len() as u32,
            ))
        {
            super::schedule::chunk_active(
                &self.logs.bodies,
                &self.logs.bscratch,
                mode,
                &mut self.schedule.chunks,
            );
        }
    }

    /// Rebuilds the cell list and the neighbour list from the current positions (and the
    /// chunks of the parallel pass when logs were added).
    fn rebuild_neighbours(&mut self) {
        let (n_logs, n_el) = (self.logs.bodies.len(), self.elements.stat.len());
        for (b, sc) in self.logs.bodies.iter().zip(self.logs.bscratch.iter_mut()) {
            sc.list_pose = b.pose;
        }
        if self.schedule.chunks.last() != Some(&(n_logs as u32, n_el as u32))
            || self.schedule.chunks.len() < 2
        {
            super::schedule::chunk_logs(&self.logs.bodies, &mut self.schedule.chunks);
        }
        let bsc = &self.logs.bscratch;
        let pos = listed(&self.elements, &self.logs.bodies, bsc);
        self.scratch.cells.build(n_el, None, pos);
        // a sleeping island that slept at the last build has not moved: its pairs among
        // itself stand, and its elements look only for the others (`broad_phase`)
        let nbr = &mut self.contacts.nbr;
        nbr.asleep_at_build.resize(n_logs, false);
        let frozen = &mut self.scratch.frozen;
        frozen.clear();
        frozen.extend(
            bsc.iter()
                .zip(&nbr.asleep_at_build)
                .map(|(sc, &was)| sc.asleep && was),
        );
        let any_frozen = frozen.iter().any(|f| *f);
        if any_frozen {
            let frozen = &self.scratch.frozen;
            self.scratch
                .cells_awake
                .build(n_el, None, |e| pos(e).filter(|p| !frozen[p.3 as usize]));
        }
        let frozen = any_frozen.then_some((&self.scratch.cells_awake, &self.scratch.frozen[..]));
        nbr.build(&self.scratch.cells, n_el, pos, frozen);
        for (was, sc) in nbr.asleep_at_build.iter_mut().zip(bsc) {
            *was = sc.asleep;
        }
        self.build_statics();
    }

    /// The listed elements' obstacles and walls from their current positions
    /// (`NeighbourList::build_statics`, which starts `moved` again): after each rebuild, once
    /// an element may have moved `skin / 2` since they were listed, and when a restored
    /// checkpoint brought the list without them.
    fn build_statics(&mut self) {
        let (bodies, bsc) = (&self.logs.bodies, &self.logs.bscratch);
        let listed = listed(&self.elements, bodies, bsc);
        let setup = &self.setup;
        // one coarse look-up per log: a log nowhere near a pier, tree or bank lists none
        let skin = self.contacts.nbr.skin;
        let near = &mut self.scratch.near_static;
        near.clear();
        near.extend(bodies.iter().zip(bsc).map(|(b, sc)| {
            let (lo, hi) = b.elements_box(sc.cos, sc.sin, skin);
            setup.static_grid.may_touch_box(lo, hi)
        }));
        let near = &self.scratch.near_static;
        let pos = |e: usize| listed(e).filter(|p| near[p.3 as usize]);
        self.contacts.nbr.build_statics(
            self.elements.stat.len(),
            &setup.static_grid,
            &setup.obstacles,
            &setup.walls,
            pos,
        );
    }

    /// Exit test for log `k` (an element is outside the domain).
    fn check_exit(
        &mut self,
        k: usize,
        dt: f64,
        fluid: &impl FluidField,
        rep: &mut StepReport,
    ) -> Result<()> {
        let b = self.logs.bodies[k];
        let hint = self.samples.fluid_next[b.first as usize].hint();
        if fluid.sample(b.pose.x, b.pose.y, hint).is_some() {
            return Ok(());
        }
        let downstream = self
            .setup
            .exit_is_downstream
            .as_ref()
            .is_none_or(|f| f(b.pose.x, b.pose.y));
        if !downstream {
            return Err(Error::Driftwood {
                time_s: self.run.time_s + dt,
                log: k,
                message: format!(
                    "log left the domain through a bank at ({:.3}, {:.3}) m: the walls did not hold it \
                     (check that the bank walls follow the domain edge; stiffer k_n or a smaller dt_dem)",
                    b.pose.x, b.pose.y
                ),
            });
        }
        self.logs.bodies[k].state = LogState::Passed;
        // out of contact detection from the next sub-step on
        self.contacts.nbr.stale = true;
        self.run.n_passed_total += 1;
        rep.newly_passed += 1;
        Ok(())
    }
}
