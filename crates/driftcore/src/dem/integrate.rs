//! Time stepping: the DEM sub-steps of one flow step, the rigid-body update (eqs. 6–10),
//! semi-implicit drag (eqs. 1–2), bed friction, the dry-cell rule, exits, and the reaction
//! handed back to the flow.
//!
//! One call of [`DemSystem::advance`] runs `n = ceil(dt_flow / dt_dem)` equal sub-steps of
//! `dt = dt_flow / n ≤ dt_dem` with the flow frozen. Each sub-step:
//!
//! 1. supplies the logs that are due (rate supplies), samples their elements;
//! 2. rebuilds the cell list and the neighbour list if some element may have moved half
//!    the list's skin since it was built (`broad_phase`; rare);
//! 3. **pairs**, in parallel over fixed chunks of logs: the element–element contact force of
//!    every listed pair, once per pair, with its tangential spring (eqs. 3–5, `contact`);
//!    pairs are evaluated in batches so that their long dependent chains overlap;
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
//! Each pass is one fork–join tree over the chunks (about 512 elements each, fixed by the
//! logs): a scene of a few thousand elements forks a handful of times per sub-step, and a
//! scene below 1 024 elements runs sequentially.
//!
//! **Rigid body (eqs. 6–10).** With equal element masses m, the paper's correction of the
//! freely moved elements (Koshizuka et al. 1998) is rigid-body dynamics of point masses. If
//! every element is first advanced by its own force, `u_i' = u_i + dt F_i/m` with
//! `u_i = T + ω × r_i` (r_i = r_ki − r_gk), then eq. (6) gives `T' = T + dt ΣF_i/(N m)`, and the
//! angular velocity that eq. (10) needs is `ω' = Σ r_i × u_i' / Σ|r_i|² = ω + dt Σ r_i × F_i / I`
//! with `I = m Σ|r_i|²`. The exact correspondence with the printed equations: eq. (9)
//! defines `I_k` as the *mean* of |r − r_g|², so eq. (7) must read as a mean too,
//! `R_k = (1/I_k)(1/N_k) Σ u_ki × (r_ki − r_gk)`; as printed (a sum over a mean) R is N times
//! too large. Both cross products of eqs. (7) and (10) are in the reversed order
//! (`u × r`, `r × R`), so `R_k = −ω ẑ` and eq. (10) `u = T + r × R` is `u = T + ω ẑ × r`: the
//! reversals cancel. This closed form is what we integrate; a test keeps the literal
//! element-by-element form and checks they agree to round-off. Positions are then rebuilt
//! from the pose (`x_i = x_g + R(θ) b_i`), so element distances stay exact; the literal
//! form moves each element by `u_i dt` and drifts the shape by O((ω dt)²) per step.
//!
//! **Drag, semi-implicit.** Explicit drag `F = c|w|w` (c = ½ρC_D A₂d², w = u − u_p) is unstable
//! for `dt > m/(c|w|)`. We linearise it in the relative velocity: `F ≈ β (u − u_p^{n+1})` with
//! `β = c φ(h) |w^n|`, and solve the body's 3 × 3 system
//! `(diag(M, M, I) + dt Σβ_i G_iᵀG_i) q' = diag(M, M, I) q + dt Σ G_iᵀ(F_c,i + β_i u_i)` for
//! `q = (T_x, T_y, ω)`, `G_i q = T + ω × r_i`. Backward Euler in the relaxation: it cannot
//! overshoot the fluid velocity and is stable for any dt; it is first-order accurate in
//! dt/τ with the drag time τ = m/(c|w|) (τ ~ 0.2–1 s against dt ~ 10⁻⁴ s). `φ(h)` is 1 for a
//! floating element and the wetted-frontal-area fraction for a grounded one (`log`).
//!
//! **Reaction on the flow.** For each element the drag impulse of the sub-step
//! `J_i = dt β_i (u_i − u_p,i*)` (with the post-solve velocity, exactly the momentum the drag
//! gave the element) is added to the cell where it was sampled. At the end of `advance`,
//! `reaction[cell] += Σ J_i` in element order, then time order: **`reaction` receives the
//! impulse [N·s] the fluid gave the logs; the force on the fluid is `−reaction / dt_flow`.**
//! The array is added to, not cleared (the caller zeroes it per flow step).
//!
//! **Grounding.** An element whose sampled depth `h` is below the draft rests on the bed
//! with its submerged weight `N_i = g A₃d³ (σ − ρ f(h/d)) ≥ 0` (weight minus the buoyancy of
//! the part below the surface; the full weight on a dry cell). A log with any such element is
//! Grounded. Bed friction opposes the motion with at most `μ_b N_i` per element (Coulomb):
//! with the friction direction of every element taken from the trial velocity, the largest
//! fraction `λ ≤ 1` of the full friction impulse that does not *increase* the kinetic energy
//! is applied, and the remaining capacity is spent again in the new directions (up to 32
//! times). When the motion is brought to rest within the capacity (kinetic energy ≤ 10⁻¹²
//! of the trial), the log is stopped exactly: the static regime, so a grounded log that the
//! current cannot push stays put instead of jittering. Drag keeps acting on the wet
//! elements; a log floats off when every element's depth exceeds the draft again.
//!
//! **Dry cells.** No element may step from a wet cell (depth ≥ `dry_depth`) onto a dry one.
//! After the pose update the new positions are sampled anyway; if an element of a log went
//! from wet to dry, the log is put back to its old pose and the velocity component of that
//! element towards the dry side is removed by an impulse at the element (normal from the
//! depth gradient estimated from 16 samples on a circle of radius d/2, falling back to the
//! element's direction of motion), so the
//! log slides and pivots along the shoreline; repeated up to four times, and if an element
//! still goes dry the log is stopped for this sub-step. Elements already on a dry cell
//! (stranded when the water left) may move, subject to bed friction with their full weight.
//!
//! **Exit.** A log with an element outside the domain has its centre tested: when
//! `FluidField::sample` is `None` there, the exit predicate decides between the downstream
//! boundary (the log becomes Passed and leaves contact detection) and a bank
//! (`Error::Driftwood`). A log whose elements are all inside is taken to have its centre
//! inside.
use super::broad_phase::{Pair, TOUCHING};
use super::contact::{self, ContactLaw, History, OBSTACLE_ID, WALL_ID};
use super::log::LogShape;
use super::obstacles::STATIC_WALL;
use super::params::DampingMass;
use super::schedule::PassMode;
use super::system::{
    chunk_logs, Body, BodyScratch, DemSystem, ElemDrag, ElemFluid, ElemKin, ElemStatic, LogState,
    PartnerConst, Pose, ReactionAcc, Twist,
};
use super::FluidField;
use crate::error::{Error, Result};

/// (cos, sin) of 16 directions, for the depth-gradient estimate of the dry-cell rule.
static DIRECTIONS_16: [(f64, f64); 16] = {
    // cos and sin of k·π/8, k = 0..16
    const C: [f64; 5] = [
        1.0,
        0.923_879_532_511_286_7,
        std::f64::consts::FRAC_1_SQRT_2,
        0.382_683_432_365_089_8,
        0.0,
    ];
    let mut out = [(0.0, 0.0); 16];
    let mut k = 0;
    while k < 16 {
        // quadrant folding of cos(kπ/8), sin(kπ/8)
        let q = k / 4;
        let r = k % 4;
        let (c, s) = (C[r], C[4 - r]);
        out[k] = match q {
            0 => (c, s),
            1 => (-s, c),
            2 => (-c, -s),
            _ => (s, -c),
        };
        k += 1;
    }
    out
};
const FLAG_DRY: u8 = 1;
const FLAG_OUTSIDE: u8 = 2;
const FLAG_BAD_FLUID: u8 = 4;
const FLAG_NONFINITE: u8 = 8;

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
struct PassStats {
    /// Element–element contact pairs.
    ee: usize,
    /// Element–obstacle/wall contacts.
    eb: usize,
    /// Obstacle/wall contacts without a history slot.
    overflow: usize,
    max_ee: f64,
    max_eb: f64,
    reaction_overflow: usize,
    /// Bound of the largest displacement of an element in the sub-step \[m\].
    max_step: f64,
    /// OR of the log flags.
    flags: u8,
    /// Thread seconds of the log pass spent on the bodies and on sampling the fluid (for
    /// `DemTimings`; summed over chunks, never read by the physics).
    cpu_bodies: f64,
    cpu_fluid: f64,
    /// Elements advanced.
    elements: usize,
    /// Elements whose fluid was sampled anew (the others kept their sample).
    samples: usize,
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
    fn merge(a: Self, b: Self) -> Self {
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

/// Sums for the velocity update of one log: generalized force `f = Σ G_iᵀ F_i` (Fx, Fy, torque)
/// and the implicit-drag moments Σβ, Σβ r, Σβ|r|².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyAccum {
    /// Σ F_x, Σ F_y, Σ r × F (explicit forces plus β u_fluid).
    pub f: [f64; 3],
    /// Σ β_i [kg/s].
    pub sb: f64,
    /// Σ β_i r_i [kg m/s].
    pub sbr: [f64; 2],
    /// Σ β_i |r_i|² [kg m²/s].
    pub sbrr: f64,
}

impl BodyAccum {
    /// Adds an explicit force `F` \[N\] at offset `r` \[m\] from the centre of mass.
    #[inline]
    pub fn add_force(&mut self, r: [f64; 2], f: [f64; 2]) {
        self.f[0] += f[0];
        self.f[1] += f[1];
        self.f[2] += r[0] * f[1] - r[1] * f[0];
    }
    /// Adds an implicit drag `β (u_fluid − u_element')` at offset `r`.
    #[inline]
    pub fn add_drag(&mut self, r: [f64; 2], beta: f64, u_fluid: [f64; 2]) {
        self.add_force(r, [beta * u_fluid[0], beta * u_fluid[1]]);
        self.sb += beta;
        self.sbr[0] += beta * r[0];
        self.sbr[1] += beta * r[1];
        self.sbrr += beta * (r[0] * r[0] + r[1] * r[1]);
    }
}

/// The rigid-body velocity update of eqs. (6)–(10) in closed form, with the implicit drag:
/// solves `(diag(M, M, I) + dt Σβ GᵀG) q' = diag(M, M, I) q + dt f`. With no drag (Σβ = 0) it
/// is `T' = T + dt ΣF/M`, `ω' = ω + dt Σ r×F / I`. A single-element body (`I = 0`) does not
/// rotate. Pure function.
#[inline(always)]
pub fn rigid_velocity_update(
    q: [f64; 3],
    mass: f64,
    inertia: f64,
    acc: &BodyAccum,
    dt: f64,
) -> [f64; 3] {
    let a = mass + dt * acc.sb;
    let b1 = mass * q[0] + dt * acc.f[0];
    let b2 = mass * q[1] + dt * acc.f[1];
    if inertia <= 0.0 {
        return [b1 / a, b2 / a, 0.0];
    }
    let a13 = -dt * acc.sbr[1];
    let a23 = dt * acc.sbr[0];
    let a33 = inertia + dt * acc.sbrr;
    let b3 = inertia * q[2] + dt * acc.f[2];
    // eliminate T: (a33 − (a13² + a23²)/a) ω = b3 − (a13 b1 + a23 b2)/a
    let w = (b3 - (a13 * b1 + a23 * b2) / a) / (a33 - (a13 * a13 + a23 * a23) / a);
    [(b1 - a13 * w) / a, (b2 - a23 * w) / a, w]
}

/// Bed friction on one body (Coulomb with a static regime, see the module docs).
/// `elems(i)` gives the offset r_i and the bed normal force N_i of element i < n.
/// Returns the new velocity.
#[inline(always)]
pub fn bed_friction_update(
    q: [f64; 3],
    mass: f64,
    inertia: f64,
    n: usize,
    elems: impl Fn(usize) -> ([f64; 2], f64),
    mu_b: f64,
    dt: f64,
) -> [f64; 3] {
    let ke = |q: &[f64; 3]| 0.5 * (mass * (q[0] * q[0] + q[1] * q[1]) + inertia * q[2] * q[2]);
    let ke0 = ke(&q);
    if ke0 == 0.0 || mu_b == 0.0 {
        return q;
    }
    let inv_i = if inertia > 0.0 { 1.0 / inertia } else { 0.0 };
    let mut q = q;
    let mut capacity = 1.0;
    for _ in 0..32 {
        // full friction impulse a (generalized) along the current element velocities
        let mut a = [0.0f64; 3];
        for i in 0..n {
            let (r, nf) = elems(i);
            if nf <= 0.0 {
                continue;
            }
            let ux = q[0] - q[2] * r[1];
            let uy = q[1] + q[2] * r[0];
            let s = (ux * ux + uy * uy).sqrt();
            if s == 0.0 {
                continue;
            }
            let j = mu_b * nf * dt / s;
            let fx = -j * ux;
            let fy = -j * uy;
            a[0] += fx;
            a[1] += fy;
            a[2] += r[0] * fy - r[1] * fx;
        }
        let q_dot_a = q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
        let a_minv_a = (a[0] * a[0] + a[1] * a[1]) / mass + a[2] * a[2] * inv_i;
        if a_minv_a == 0.0 || q_dot_a >= 0.0 {
            break;
        }
        let lambda_opt = -q_dot_a / a_minv_a;
        let lambda = lambda_opt.min(capacity);
        q[0] += lambda * a[0] / mass;
        q[1] += lambda * a[1] / mass;
        q[2] += lambda * a[2] * inv_i;
        capacity -= lambda;
        if ke(&q) <= 1e-12 * ke0 {
            return [0.0, 0.0, 0.0];
        }
        if capacity <= 0.0 {
            break;
        }
    }
    q
}

#[inline(always)]
pub(super) fn drag_beta(shape: &LogShape, fl: &ElemFluid, kin: &ElemKin, dry: f64) -> f64 {
    // outside, below the dry depth or NaN: no drag
    if !wet(fl, dry) {
        return 0.0;
    }
    let wx = fl.u - kin.ux;
    let wy = fl.v - kin.uy;
    let phi = shape.drag_depth_factor(fl.h);
    shape.drag_factor * phi * (wx * wx + wy * wy).sqrt()
}

#[inline(always)]
fn wet(f: &ElemFluid, dry: f64) -> bool {
    f.inside && f.h >= dry
}

#[inline(always)]
fn went_dry(cur: &ElemFluid, next: &ElemFluid, dry: f64) -> bool {
    // inside but not wet: a NaN depth counts as dry (the comparison in `wet` is false)
    wet(cur, dry) && next.inside && !wet(next, dry)
}

/// What the pair pass reads.
struct PairShared<'a> {
    kin: &'a [ElemKin],
    partner: &'a [PartnerConst],
    own_start: &'a [u32],
    /// `[i, log_i]` of each pair (`NeighbourList::owner`).
    owner: &'a [[u32; 2]],
    chunks: &'a [(u32, u32)],
    law: ContactLaw,
    mode: DampingMass,
    dt: f64,
}

/// Element–element contact of a listed pair (i, p.j), i < j, at the start of the
/// sub-step (eqs. 3–5): stores the force on i in `force` (j gets −f) and updates the spring
/// and the contact flag. Pure apart from reading the shared state.
#[inline(always)]
fn pair_force(
    me: &ElemKin,
    own: &PartnerConst,
    p: &mut Pair,
    force: &mut [f64; 2],
    sh: &PairShared<'_>,
    stats: &mut PassStats,
) {
    let j = p.j as usize;
    let log_j = (p.log & !TOUCHING) as usize;
    let pj = &sh.kin[j];
    let bj = &sh.partner[log_j];
    let dx = pj.x - me.x;
    let dy = pj.y - me.y;
    let rs = own.r + bj.r;
    let d2 = dx * dx + dy * dy;
    if d2 >= rs * rs {
        // open: the history is dropped
        *p = Pair {
            spring: 0.0,
            j: p.j,
            log: log_j as u32,
        };
        *force = [0.0, 0.0];
        return;
    }
    // Body damping mass: 1/m* = Σ (1/M + (r × n)²/I) = A + B/|d|² with r × d unnormalised,
    // so √m* = |d| / √(A|d|² + B): its square root runs alongside |d|'s, not after the normal.
    let sqrt_m_den = match sh.mode {
        DampingMass::Element => 0.0,
        DampingMass::Body => {
            let ci = me.ox * dy - me.oy * dx;
            let cj = pj.ox * dy - pj.oy * dx;
            ((own.inv_mb + bj.inv_mb) * d2 + (own.inv_ib * ci * ci + bj.inv_ib * cj * cj)).sqrt()
        }
    };
    let dist = d2.sqrt();
    // coincident centres: any fixed direction (the pair is evaluated once)
    let (nx, ny) = if dist > 0.0 {
        (dx / dist, dy / dist)
    } else {
        (1.0, 0.0)
    };
    let sqrt_m = match sh.mode {
        DampingMass::Element => (own.m_el * bj.m_el / (own.m_el + bj.m_el)).sqrt(),
        DampingMass::Body if dist > 0.0 => dist / sqrt_m_den,
        DampingMass::Body => {
            let c = me.ox * ny - me.oy * nx;
            let ai = own.inv_mb + c * c * own.inv_ib;
            let c = pj.ox * ny - pj.oy * nx;
            let aj = bj.inv_mb + c * c * bj.inv_ib;
            1.0 / (ai + aj).sqrt()
        }
    };
    let delta = rs - dist;
    let vx = me.ux - pj.ux;
    let vy = me.uy - pj.uy;
    let vn = vx * nx + vy * ny;
    let vt = -vx * ny + vy * nx;
    let cf = sh.law.force_sqrt_m(delta, vn, vt, sqrt_m, p.spring, sh.dt);
    *force = [-cf.f_n * nx + cf.f_s * ny, -cf.f_n * ny - cf.f_s * nx];
    p.spring = cf.spring;
    p.log = log_j as u32 | TOUCHING;
    stats.ee += 1;
    stats.max_ee = stats.max_ee.max(delta / rs);
}

/// Pairs evaluated together: a [`PairBatch`] gathers the inputs of its pairs, then the
/// stages of [`PairBatch::run`] are loops over the batch, so the long dependent chain of one
/// contact (distance, square root, normal, square root of the damping mass, law) overlaps
/// with the others' instead of stalling on it (and the square roots and divisions go two by
/// two in SIMD registers).
const PAIR_BATCH: usize = 8;

/// Inputs of up to [`PAIR_BATCH`] consecutive listed pairs (i, j): i's offset from j, radii
/// sum, relative velocity, spring, damping-mass terms.
struct PairBatch {
    dx: [f64; PAIR_BATCH],
    dy: [f64; PAIR_BATCH],
    d2: [f64; PAIR_BATCH],
    rs: [f64; PAIR_BATCH],
    vx: [f64; PAIR_BATCH],
    vy: [f64; PAIR_BATCH],
    spring: [f64; PAIR_BATCH],
    /// Body mode: A|d|² + B (see [`pair_force`]); element mode: √m*.
    mass: [f64; PAIR_BATCH],
}

impl PairBatch {
    fn new() -> Self {
        const B: usize = PAIR_BATCH;
        // padding lanes are far apart (not touching) and have no zero to divide by
        PairBatch {
            dx: [1.0; B],
            dy: [0.0; B],
            d2: [1.0; B],
            rs: [0.0; B],
            vx: [0.0; B],
            vy: [0.0; B],
            spring: [0.0; B],
            mass: [1.0; B],
        }
    }

    /// Sets lane `b` to pair `p` (element `me` of log constants `mine`, partner `pj` of `bj`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        b: usize,
        p: &Pair,
        me: &ElemKin,
        mine: &PartnerConst,
        pj: &ElemKin,
        bj: &PartnerConst,
        body: bool,
    ) {
        let dx = pj.x - me.x;
        let dy = pj.y - me.y;
        let d2 = dx * dx + dy * dy;
        self.dx[b] = dx;
        self.dy[b] = dy;
        self.d2[b] = d2;
        self.rs[b] = mine.r + bj.r;
        self.vx[b] = me.ux - pj.ux;
        self.vy[b] = me.uy - pj.uy;
        self.spring[b] = p.spring;
        self.mass[b] = if body {
            let ci = me.ox * dy - me.oy * dx;
            let cj = pj.ox * dy - pj.oy * dx;
            (mine.inv_mb + bj.inv_mb) * d2 + (mine.inv_ib * ci * ci + bj.inv_ib * cj * cj)
        } else {
            (mine.m_el * bj.m_el / (mine.m_el + bj.m_el)).sqrt()
        };
    }

    /// Evaluates the first `own.len()` lanes, pairs `first..` of the list (`own` and `force`
    /// are theirs, one per lane), as [`pair_force`] would pair by pair (up to the rounding of
    /// the normal and of √m*, see below). Pairs with coincident centres (never in practice)
    /// go through [`pair_force`]. The largest overlap ratio δ/(r_i + r_j) of the touching
    /// pairs is tracked as the pair (δ, r_i + r_j) in `best`, compared by cross
    /// multiplication, so that no lane divides for a statistic.
    #[inline(always)]
    fn run(
        &mut self,
        sh: &PairShared<'_>,
        first: usize,
        own: &mut [Pair],
        force: &mut [[f64; 2]],
        stats: &mut PassStats,
        best: &mut (f64, f64),
    ) {
        const B: usize = PAIR_BATCH;
        let body = sh.mode == DampingMass::Body;
        let n = own.len();
        // padding lanes of a partial batch: far apart (not touching), no zero to divide by
        for b in n..B {
            self.dx[b] = 1.0;
            self.dy[b] = 0.0;
            self.d2[b] = 1.0;
            self.rs[b] = 0.0;
            self.vx[b] = 0.0;
            self.vy[b] = 0.0;
            self.spring[b] = 0.0;
            self.mass[b] = 1.0;
        }
        let mut dist = [0.0f64; B];
        let mut inv_dist = [0.0f64; B];
        let mut sqrt_m = [0.0f64; B];
        for b in 0..B {
            let d = self.d2[b].sqrt();
            dist[b] = d;
            if body {
                // one division for both 1/|d| and √m* = |d| / √(A|d|² + B):
                // q = 1 / (|d| √(A|d|² + B)), 1/|d| = √(A|d|² + B) q, √m* = |d|² q
                let s = self.mass[b].sqrt();
                let q = 1.0 / (d * s);
                inv_dist[b] = s * q;
                sqrt_m[b] = self.d2[b] * q;
            } else {
                inv_dist[b] = 1.0 / d;
                sqrt_m[b] = self.mass[b];
            }
        }
        let (mut fx, mut fy, mut es) = ([0.0f64; B], [0.0f64; B], [0.0f64; B]);
        let law = sh.law;
        for b in 0..B {
            let nx = self.dx[b] * inv_dist[b];
            let ny = self.dy[b] * inv_dist[b];
            let vn = self.vx[b] * nx + self.vy[b] * ny;
            let vt = -self.vx[b] * ny + self.vy[b] * nx;
            let cf = law.force_sqrt_m(
                self.rs[b] - dist[b],
                vn,
                vt,
                sqrt_m[b],
                self.spring[b],
                sh.dt,
            );
            fx[b] = -cf.f_n * nx + cf.f_s * ny;
            fy[b] = -cf.f_n * ny - cf.f_s * nx;
            es[b] = cf.spring;
        }
        for (b, (p, f)) in own.iter_mut().zip(force.iter_mut()).enumerate() {
            let log_j = p.log & !TOUCHING;
            if self.d2[b] >= self.rs[b] * self.rs[b] {
                // open: the history is dropped
                *p = Pair {
                    spring: 0.0,
                    j: p.j,
                    log: log_j,
                };
                *f = [0.0, 0.0];
            } else if dist[b] > 0.0 {
                *p = Pair {
                    spring: es[b],
                    j: p.j,
                    log: log_j | TOUCHING,
                };
                *f = [fx[b], fy[b]];
                stats.ee += 1;
                let delta = self.rs[b] - dist[b];
                if delta * best.1 > best.0 * self.rs[b] {
                    *best = (delta, self.rs[b]);
                }
            } else {
                // coincident centres: the scalar path picks a direction
                let [i, li] = sh.owner[first + b];
                let (i, li) = (i as usize, li as usize);
                pair_force(&sh.kin[i], &sh.partner[li], p, f, sh, stats);
            }
        }
    }
}

/// The pair pass over chunks `c0..c1` (their pairs start at pair `k0`), forked in halves
/// like [`pass_chunks`].
fn pair_chunks(
    sh: &PairShared<'_>,
    c0: usize,
    c1: usize,
    k0: usize,
    own: &mut [Pair],
    force: &mut [[f64; 2]],
) -> PassStats {
    if c1 - c0 <= 1 {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide` has checked that the CPU has AVX2.
            return unsafe { pair_leaf_avx2(sh, k0, own, force) };
        }
        return pair_leaf(sh, k0, own, force);
    }
    let mid = (c0 + c1) / 2;
    let km = sh.own_start[sh.chunks[mid].1 as usize] as usize;
    let (left, right) = own.split_at_mut(km - k0);
    let (fl, fr) = force.split_at_mut(km - k0);
    let (a, b) = rayon::join(
        || pair_chunks(sh, c0, mid, k0, left, fl),
        || pair_chunks(sh, mid, c1, km, right, fr),
    );
    PassStats::merge(a, b)
}

/// [`pair_leaf`] compiled with AVX2 ([`crate::simd`]; the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pair_leaf_avx2(
    sh: &PairShared<'_>,
    k0: usize,
    own: &mut [Pair],
    force: &mut [[f64; 2]],
) -> PassStats {
    pair_leaf(sh, k0, own, force)
}

/// The pair pass of one chunk, whose pairs start at pair `k0`.
#[inline(always)]
fn pair_leaf(
    sh: &PairShared<'_>,
    k0: usize,
    own: &mut [Pair],
    force: &mut [[f64; 2]],
) -> PassStats {
    let mut stats = PassStats::default();
    let body = sh.mode == DampingMass::Body;
    let mut batch = PairBatch::new();
    let mut best = (0.0f64, 1.0f64);
    // the chunks' pairs are one run of the flat list (pairs are listed by their lower
    // element, elements by log): walk it in batches of consecutive pairs, each pair with
    // its owner (passed logs have no pairs: the list is rebuilt when a log passes)
    let owner = &sh.owner[k0..k0 + own.len()];
    let batches = own
        .chunks_mut(PAIR_BATCH)
        .zip(force.chunks_mut(PAIR_BATCH))
        .zip(owner.chunks(PAIR_BATCH));
    for (k, ((own_b, force_b), owner_b)) in batches.enumerate() {
        for (b, (p, &[i, li])) in own_b.iter().zip(owner_b).enumerate() {
            let bj = &sh.partner[(p.log & !TOUCHING) as usize];
            let (me, mine) = (&sh.kin[i as usize], &sh.partner[li as usize]);
            batch.set(b, p, me, mine, &sh.kin[p.j as usize], bj, body);
        }
        let first = k0 + k * PAIR_BATCH;
        batch.run(sh, first, own_b, force_b, &mut stats, &mut best);
    }
    stats.max_ee = stats.max_ee.max(best.0 / best.1);
    stats
}

/// Contact forces on an element at the start of the sub-step: its pairs' forces (the pairs
/// `own_pairs` it lists, then the pairs `mirrored` its partners list, those with the sign
/// reversed, in list order), then obstacles and walls from the static grid (history in
/// `hist`). Returns (total force, obstacle/wall part).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn element_contacts(
    own_pairs: std::ops::Range<u32>,
    mirrored: std::ops::Range<u32>,
    me: &ElemKin,
    own: &PartnerConst,
    near_static: bool,
    sh: &Shared<'_, impl FluidField>,
    hist_n: &mut u8,
    hist: &mut History,
    stats: &mut PassStats,
) -> ([f64; 2], [f64; 2]) {
    let (mut fx, mut fy) = (0.0f64, 0.0f64);
    for f in &sh.force[own_pairs.start as usize..own_pairs.end as usize] {
        fx += f[0];
        fy += f[1];
    }
    for &k in &sh.mirror[mirrored.start as usize..mirrored.end as usize] {
        let f = &sh.force[k as usize];
        fx -= f[0];
        fy -= f[1];
    }
    let items = if near_static {
        sh.grid.query([me.x, me.y])
    } else {
        &[]
    };
    if items.is_empty() && *hist_n == 0 {
        return ([fx, fy], [0.0, 0.0]);
    }
    let [bx, by] = static_contacts(items, me, own, sh, hist_n, hist, stats);
    ([fx + bx, fy + by], [bx, by])
}

/// The obstacle and wall part of [`element_contacts`]: the force of the `items` touching
/// the element, with the tangential springs of its history (rebuilt in the order found).
/// Few elements get here: kept out of line so that the hot loop over the elements stays
/// small (fewer spilled registers).
#[inline(never)]
fn static_contacts(
    items: &[u32],
    me: &ElemKin,
    own: &PartnerConst,
    sh: &Shared<'_, impl FluidField>,
    hist_n: &mut u8,
    hist: &mut History,
    stats: &mut PassStats,
) -> [f64; 2] {
    let law = sh.law;
    let dt = sh.dt;
    let a_self = |nx: f64, ny: f64| -> f64 {
        let c = me.ox * ny - me.oy * nx;
        own.inv_mb + c * c * own.inv_ib
    };
    let (mut bx, mut by) = (0.0f64, 0.0f64);
    let n_old = *hist_n as usize;
    // the old history is read in place; the new one is built here and written back at the end
    let mut np = [0u32; contact::HISTORY_CAP];
    let mut ns = [0.0f64; contact::HISTORY_CAP];
    let mut nn = 0usize;
    for &id in items {
        let (touch, pid) = if id & STATIC_WALL != 0 {
            let k = (id & !STATIC_WALL) as usize;
            (sh.walls[k].contact([me.x, me.y], own.r), WALL_ID + k as u32)
        } else {
            (
                sh.obstacles[id as usize].contact([me.x, me.y], own.r),
                OBSTACLE_ID + id,
            )
        };
        let Some(t) = touch else { continue };
        let (nx, ny) = (t.n[0], t.n[1]);
        let vn = me.ux * nx + me.uy * ny;
        let vt = -me.ux * ny + me.uy * nx;
        let sqrt_m = match sh.mode {
            DampingMass::Element => own.m_el.sqrt(),
            DampingMass::Body => 1.0 / a_self(nx, ny).sqrt(),
        };
        let cf = law.force_sqrt_m(t.overlap, vn, vt, sqrt_m, hist.spring_of(n_old, pid), dt);
        bx += -cf.f_n * nx + cf.f_s * ny;
        by += -cf.f_n * ny - cf.f_s * nx;
        if nn < contact::HISTORY_CAP {
            np[nn] = pid;
            ns[nn] = cf.spring;
            nn += 1;
        } else {
            stats.overflow += 1;
        }
        stats.eb += 1;
        stats.max_eb = stats.max_eb.max(t.overlap / (2.0 * own.r));
    }
    hist.partner[..nn].copy_from_slice(&np[..nn]);
    hist.spring[..nn].copy_from_slice(&ns[..nn]);
    *hist_n = nn as u8;
    [bx, by]
}

/// What every log reads during the sub-step pass (nothing here is written by the pass).
struct Shared<'a, F: FluidField> {
    stat: &'a [ElemStatic],
    partner: &'a [PartnerConst],
    shapes: &'a [LogShape],
    fluid_cur: &'a [ElemFluid],
    own_start: &'a [u32],
    force: &'a [[f64; 2]],
    mirror_start: &'a [u32],
    mirror: &'a [u32],
    chunks: &'a [(u32, u32)],
    grid: &'a super::obstacles::StaticGrid,
    obstacles: &'a [super::obstacles::Obstacle],
    walls: &'a [super::obstacles::Wall],
    fluid: &'a F,
    law: ContactLaw,
    mode: DampingMass,
    /// Which logs this pass advances (`schedule`).
    pass: PassMode,
    dt: f64,
    dry: f64,
    /// `DemParams::resample_cells`.
    resample: f64,
    mu_b: f64,
}

/// What the pass writes, for logs `log0..` and their elements `e0..` (global indices of the
/// first item of each slice).
struct PassMut<'a> {
    log0: usize,
    e0: usize,
    bodies: &'a mut [Body],
    bsc: &'a mut [BodyScratch],
    /// Kinematics of the elements, updated in place (the pair pass, the only reader of
    /// other logs' elements, is done).
    kin: &'a mut [ElemKin],
    fluid_next: &'a mut [ElemFluid],
    drag: &'a mut [ElemDrag],
    react: &'a mut [ReactionAcc],
    hist_n: &'a mut [u8],
    history: &'a mut [History],
}

impl<'a> PassMut<'a> {
    /// Splits before global log `log` and element `e`.
    fn split(self, log: usize, e: usize) -> (PassMut<'a>, PassMut<'a>) {
        let (l, e_) = (log - self.log0, e - self.e0);
        let (b0, b1) = self.bodies.split_at_mut(l);
        let (s0, s1) = self.bsc.split_at_mut(l);
        let (kn0, kn1) = self.kin.split_at_mut(e_);
        let (f0, f1) = self.fluid_next.split_at_mut(e_);
        let (be0, be1) = self.drag.split_at_mut(e_);
        let (r0, r1) = self.react.split_at_mut(e_);
        let (h0, h1) = self.hist_n.split_at_mut(e_);
        let (hi0, hi1) = self.history.split_at_mut(e_);
        (
            PassMut {
                log0: self.log0,
                e0: self.e0,
                bodies: b0,
                bsc: s0,
                kin: kn0,
                fluid_next: f0,
                drag: be0,
                react: r0,
                hist_n: h0,
                history: hi0,
            },
            PassMut {
                log0: log,
                e0: e,
                bodies: b1,
                bsc: s1,
                kin: kn1,
                fluid_next: f1,
                drag: be1,
                react: r1,
                hist_n: h1,
                history: hi1,
            },
        )
    }
}

/// The sub-step of chunks `c0..c1`: forks in halves down to single chunks (a fixed tree, so
/// the work of each log and the reductions are the same for any number of threads).
fn pass_chunks<F: FluidField>(
    sh: &Shared<'_, F>,
    c0: usize,
    c1: usize,
    m: PassMut<'_>,
) -> PassStats {
    if c1 - c0 <= 1 {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide` has checked that the CPU has AVX2.
            return unsafe { pass_leaf_avx2(sh, m) };
        }
        return pass_leaf(sh, m);
    }
    let mid = (c0 + c1) / 2;
    let (log, e) = sh.chunks[mid];
    let (left, right) = m.split(log as usize, e as usize);
    let (a, b) = rayon::join(
        || pass_chunks(sh, c0, mid, left),
        || pass_chunks(sh, mid, c1, right),
    );
    PassStats::merge(a, b)
}

/// [`pass_leaf`] compiled with AVX2 ([`crate::simd`]; the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pass_leaf_avx2<F: FluidField>(sh: &Shared<'_, F>, m: PassMut<'_>) -> PassStats {
    pass_leaf(sh, m)
}

/// The sub-step of the logs of one chunk, then the fluid at their new element positions.
#[inline(always)]
fn pass_leaf<F: FluidField>(sh: &Shared<'_, F>, mut m: PassMut<'_>) -> PassStats {
    let mut stats = PassStats::default();
    let t0 = std::time::Instant::now();
    for l in 0..m.bodies.len() {
        step_log(sh, &mut m, l, &mut stats);
    }
    let t1 = std::time::Instant::now();
    for l in 0..m.bodies.len() {
        sample_log(sh, &mut m, l, &mut stats);
    }
    stats.cpu_bodies = (t1 - t0).as_secs_f64();
    stats.cpu_fluid = t1.elapsed().as_secs_f64();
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
        return;
    }
    // a free log's pairs are out of reach: their forces are not read (the pair pass does
    // not run during the long steps)
    let pairs = sh.pass != PassMode::Free;
    stats.elements += n;
    let shape = &sh.shapes[b.class as usize];
    let own = &sh.partner[k];
    let (dt, dry) = (sh.dt, sh.dry);
    // contacts and the sums of the velocity update
    let mut acc = BodyAccum::default();
    let mut n_bed = 0.0;
    let mut boundary = [0.0f64; 2];
    // one coarse look-up for the whole log instead of a grid query per element when it is
    // nowhere near a pier, tree or bank
    let (c, s) = (sc.cos.abs(), sc.sin.abs());
    let hx = c * b.half_extent[0] + s * b.half_extent[1];
    let hy = s * b.half_extent[0] + c * b.half_extent[1];
    let near_static = sh.grid.may_touch_box(
        [b.pose.x - hx, b.pose.y - hy],
        [b.pose.x + hx, b.pose.y + hy],
    );
    // this log's elements (slices of length n: no bounds checks inside the loops)
    let els = first..first + n;
    let kin = &mut m.kin[le..le + n];
    let fluid = &sh.fluid_cur[els.clone()];
    let drag = &mut m.drag[le..le + n];
    let (hist_n, history) = (&mut m.hist_n[le..le + n], &mut m.history[le..le + n]);
    // (during the long steps the neighbour list may not list these elements at all)
    let (own_start, mirror_start): (&[u32], &[u32]) = if pairs {
        (
            &sh.own_start[first..=first + n],
            &sh.mirror_start[first..=first + n],
        )
    } else {
        (&[], &[])
    };
    for i in 0..n {
        let me = &kin[i];
        let (own_pairs, mirrored) = if pairs {
            (
                own_start[i]..own_start[i + 1],
                mirror_start[i]..mirror_start[i + 1],
            )
        } else {
            (0..0, 0..0)
        };
        let (f, fb) = element_contacts(
            own_pairs,
            mirrored,
            me,
            own,
            near_static,
            sh,
            &mut hist_n[i],
            &mut history[i],
            stats,
        );
        boundary[0] += fb[0];
        boundary[1] += fb[1];
        acc.add_force([me.ox, me.oy], f);
        let fl = &fluid[i];
        let beta = drag_beta(shape, fl, me, dry);
        drag[i].beta = beta;
        if beta > 0.0 {
            acc.add_drag([me.ox, me.oy], beta, [fl.u, fl.v]);
        }
        if fl.inside {
            n_bed += shape.bed_normal_force(fl.h);
        }
    }
    sc.boundary_impulse[0] += dt * boundary[0];
    sc.boundary_impulse[1] += dt * boundary[1];
    // the body
    let q0 = [b.twist.vx, b.twist.vy, b.twist.omega];
    let q_star = rigid_velocity_update(q0, shape.body_mass, shape.inertia, &acc, dt);
    sc.q_star = q_star;
    let mut q = q_star;
    sc.grounded = n_bed > 0.0;
    if n_bed > 0.0 {
        let (kin, fl) = (&*kin, fluid);
        q = bed_friction_update(
            q_star,
            shape.body_mass,
            shape.inertia,
            n,
            |i| {
                let f = &fl[i];
                (
                    [kin[i].ox, kin[i].oy],
                    if f.inside {
                        shape.bed_normal_force(f.h)
                    } else {
                        0.0
                    },
                )
            },
            sh.mu_b,
            dt,
        );
        sc.bed_impulse[0] += shape.body_mass * (q[0] - q_star[0]);
        sc.bed_impulse[1] += shape.body_mass * (q[1] - q_star[1]);
    }
    b.twist = Twist {
        vx: q[0],
        vy: q[1],
        omega: q[2],
    };
    sc.old = b.pose;
    b.pose.x += dt * q[0];
    b.pose.y += dt * q[1];
    b.pose.theta += dt * q[2];
    let (s, c) = b.pose.theta.sin_cos();
    sc.sin = s;
    sc.cos = c;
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
        let old = kin[i];
        let f = &fluid[i];
        let drag = &mut drag[i];
        let beta = drag.beta;
        if beta > 0.0 {
            let ux = q_star[0] - q_star[2] * old.oy;
            let uy = q_star[1] + q_star[2] * old.ox;
            if !drag.add(
                f.cell as usize,
                dt * beta * (f.u - ux),
                dt * beta * (f.v - uy),
                &mut react[i],
            ) {
                stats.reaction_overflow += 1;
            }
        }
        let ox = c * st.bx - s * st.by;
        let oy = s * st.bx + c * st.by;
        let new = ElemKin {
            x: pose.x + ox,
            y: pose.y + oy,
            ux: t.vx - t.omega * oy,
            uy: t.vy + t.omega * ox,
            ox,
            oy,
        };
        kin[i] = new;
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
        // Run the whole step on a worker thread of the current rayon pool: the parallel loops
        // below are then forked from inside the pool, instead of each one being injected from
        // the caller's thread and waited for with a lock (two context switches per loop).
        let started = std::time::Instant::now();
        let before = self.timings;
        let result = rayon::scope(|_| self.advance_in_pool(dt_flow, fluid, reaction));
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
        let n_sub = (dt_flow / self.dt_dem).ceil().max(1.0) as usize;
        let dt = dt_flow / n_sub as f64;
        let mut rep = StepReport {
            substeps: 0,
            dt_sub: dt,
            ..Default::default()
        };
        let t0 = self.time_s;
        // the flow step in blocks of whole sub-steps; in each, which logs take the contact
        // sub-steps and which take long steps (`schedule`)
        // a new flow: no sample of the last one serves again
        for f in self.fluid_cur.iter_mut() {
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
                rep.reaction_overflow += self.sleeping_drag(dt_block);
            }
            if split.contact > 0 || split.supply_due {
                self.sync_skipped(contact_pass);
                for s in s_done..s_end {
                    rep.supplied += self.run_rate_supplies(fluid)?;
                    if self.n_passed_total == self.bodies.len()
                        && self.supplies.iter().all(|s| s.done())
                    {
                        // nothing to move and nothing will come: a scene pays nothing for an
                        // empty DEM
                        break 'blocks;
                    }
                    self.sample_new_elements(fluid);
                    self.substep(dt, fluid, &mut rep, contact_pass)?;
                    rep.substeps += 1;
                    self.time_s = t0 + (s + 1) as f64 * dt;
                }
            }
            self.time_s = t0 + s_end as f64 * dt;
            if split.free > 0 {
                // the free logs' long steps, ending with the block's contact sub-steps
                self.sync_skipped(PassMode::Free);
                let dt_free = dt_block / split.free_steps as f64;
                for _ in 0..split.free_steps {
                    self.substep(dt_free, fluid, &mut rep, PassMode::Free)?;
                    rep.free_steps += 1;
                }
            }
            s_done = s_end;
        }
        self.time_s = t0 + dt_flow;
        let t_react = std::time::Instant::now();
        // reaction and momentum sums, in element order then time order
        let mut drag = [0.0, 0.0];
        let mut bnd = [0.0, 0.0];
        let n_cells = reaction.len();
        for (e, acc) in self.react.iter_mut().enumerate() {
            if !self.drag[e].flush(acc) {
                rep.reaction_overflow += 1;
            }
            for &(c, imp) in &acc.slot[..acc.n as usize] {
                if c >= n_cells {
                    return Err(Error::Driftwood {
                        time_s: self.time_s,
                        log: self.stat[e].log as usize,
                        message: format!("FluidField::sample gave cell {c} for element {e}, but n_cells() is {n_cells}"),
                    });
                }
                reaction[c][0] += imp[0];
                reaction[c][1] += imp[1];
                drag[0] += imp[0];
                drag[1] += imp[1];
            }
            *acc = ReactionAcc::default();
        }
        let mut bed = [0.0, 0.0];
        for sc in self.bscratch.iter_mut() {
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
        rep.contacts = self.last_contacts.0;
        rep.boundary_contacts = self.last_contacts.1;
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
        if contacts && self.nbr.needs_rebuild(self.stat.len()) {
            self.rebuild_neighbours();
            rep.neighbour_rebuilds += 1;
        }
        let t1 = std::time::Instant::now();
        self.timings.neighbours_s += (t1 - t0).as_secs_f64();
        // 3. pairs: element–element contact forces, once per pair
        let pair_stats = if !contacts {
            PassStats::default()
        } else {
            let sh = PairShared {
                kin: &self.kin,
                partner: &self.partner,
                own_start: &self.nbr.own_start,
                owner: &self.nbr.owner,
                chunks: &self.chunks,
                law: self.law,
                mode: self.params.damping_mass,
                dt,
            };
            let n_own = self.nbr.own.len() - 1;
            pair_chunks(
                &sh,
                0,
                self.chunks.len() - 1,
                0,
                &mut self.nbr.own[..n_own],
                &mut self.nbr.force[..n_own],
            )
        };
        let t2 = std::time::Instant::now();
        self.timings.contacts_s += (t2 - t1).as_secs_f64();
        // 4. logs: contact sums, bodies, elements
        let stats = {
            let sh = Shared {
                stat: &self.stat,
                partner: &self.partner,
                shapes: &self.shapes,
                fluid_cur: &self.fluid_cur,
                own_start: &self.nbr.own_start,
                force: &self.nbr.force,
                mirror_start: &self.nbr.mirror_start,
                mirror: &self.nbr.mirror,
                chunks: &self.chunks,
                grid: &self.static_grid,
                obstacles: &self.obstacles,
                walls: &self.walls,
                fluid,
                law: self.law,
                mode: self.params.damping_mass,
                pass,
                dt,
                dry: self.params.dry_depth,
                resample: self.params.resample_cells,
                mu_b: self.params.bed_friction,
            };
            let m = PassMut {
                log0: 0,
                e0: 0,
                bodies: &mut self.bodies,
                bsc: &mut self.bscratch,
                kin: &mut self.kin,
                fluid_next: &mut self.fluid_next,
                drag: &mut self.drag,
                react: &mut self.react,
                hist_n: &mut self.hist_n,
                history: &mut self.history,
            };
            pass_chunks(&sh, 0, self.chunks.len() - 1, m)
        };
        // the pass's wall time, split by the chunks' own times of the two parts
        let wall = t2.elapsed().as_secs_f64();
        let cpu = stats.cpu_bodies + stats.cpu_fluid;
        let fluid_share = if cpu > 0.0 {
            stats.cpu_fluid / cpu
        } else {
            0.0
        };
        self.timings.fluid_s += wall * fluid_share;
        self.timings.bodies_s += wall * (1.0 - fluid_share);
        self.timings.element_samples += stats.samples as u64;
        if contacts {
            self.timings.substeps += 1;
            self.timings.element_substeps += stats.elements as u64;
            self.last_contacts = (pair_stats.ee, stats.eb);
        } else {
            self.timings.free_steps += 1;
            self.timings.free_element_steps += stats.elements as u64;
        }
        if contacts {
            // free logs are not in the neighbour list: their long steps do not age it
            self.nbr.moved += stats.max_step;
        }
        rep.max_overlap_ratio = rep.max_overlap_ratio.max(pair_stats.max_ee);
        rep.max_boundary_overlap_ratio = rep.max_boundary_overlap_ratio.max(stats.max_eb);
        rep.history_overflow += stats.overflow;
        rep.reaction_overflow += stats.reaction_overflow;

        // 5. logs flagged by their elements or with a non-finite pose (rare), in log order
        if stats.flags != 0 {
            for k in 0..self.bodies.len() {
                let flags = self.bscratch[k].flags;
                if flags == 0 {
                    continue;
                }
                let b = self.bodies[k];
                if flags & FLAG_NONFINITE != 0 {
                    let (p, t) = (b.pose, b.twist);
                    return Err(Error::Driftwood {
                        time_s: self.time_s + dt,
                        log: k,
                        message: format!("non-finite pose {p:?} or velocity {t:?} (check the fluid samples and dt_dem)"),
                    });
                }
                if flags & FLAG_BAD_FLUID != 0 {
                    let e = self.element_range(k).find(|&e| {
                        let f = &self.fluid_next[e];
                        f.inside && !(f.u.is_finite() && f.v.is_finite() && f.h.is_finite())
                    });
                    let e = e.unwrap_or(b.first as usize);
                    let f = self.fluid_next[e];
                    return Err(Error::Driftwood {
                        time_s: self.time_s + dt,
                        log: k,
                        message: format!(
                            "the fluid sample at element {e} ({:.3}, {:.3}) is not finite: u = {}, v = {}, depth = {}",
                            self.kin[e].x, self.kin[e].y, f.u, f.v, f.h
                        ),
                    });
                }
                if flags & FLAG_DRY != 0 {
                    if !self.fix_dry(k, dt, fluid) {
                        rep.dry_stops += 1;
                    }
                    // the log was moved outside the pass's displacement bound
                    self.nbr.stale = true;
                }
                if flags & FLAG_OUTSIDE != 0 {
                    self.check_exit(k, dt, fluid, rep)?;
                }
            }
        }
        std::mem::swap(&mut self.fluid_cur, &mut self.fluid_next);
        Ok(())
    }

    /// Rebuilds the cell list and the neighbour list from the current positions (and the
    /// chunks of the parallel pass when logs were added).
    fn rebuild_neighbours(&mut self) {
        let (n_logs, n_el) = (self.bodies.len(), self.stat.len());
        if self.chunks.last() != Some(&(n_logs as u32, n_el as u32)) || self.chunks.len() < 2 {
            self.chunks = chunk_logs(&self.bodies, n_el);
        }
        let stat = &self.stat;
        let kin = &self.kin;
        let bodies = &self.bodies;
        let bsc = &self.bscratch;
        // free logs are out of every contact's reach for the flow step (`schedule`): they
        // join the list when they stop being free, which marks it stale
        let pos = |e: usize| {
            let s = &stat[e];
            let b = &bodies[s.log as usize];
            if b.state == LogState::Passed || bsc[s.log as usize].free {
                None
            } else {
                Some((kin[e].x, kin[e].y, b.r, s.log))
            }
        };
        self.cells.build(n_el, None, pos);
        self.nbr.build(&self.cells, n_el, pos);
    }

    /// Rebuilds the elements of log `k` from its pose and twist and samples them.
    fn rebuild_log(&mut self, k: usize, fluid: &impl FluidField) {
        let b = self.bodies[k];
        let (s, c) = b.pose.theta.sin_cos();
        self.bscratch[k].sin = s;
        self.bscratch[k].cos = c;
        for e in b.first as usize..(b.first + b.n) as usize {
            let st = &self.stat[e];
            let ox = c * st.bx - s * st.by;
            let oy = s * st.bx + c * st.by;
            let t = &b.twist;
            self.kin[e] = ElemKin {
                x: b.pose.x + ox,
                y: b.pose.y + oy,
                ux: t.vx - t.omega * oy,
                uy: t.vy + t.omega * ox,
                ox,
                oy,
            };
            self.fluid_next[e] = self.fluid_cur[e].resample(fluid, self.kin[e].x, self.kin[e].y);
        }
    }

    /// The dry-cell rule for log `k` (module docs). Returns false if the log had to be stopped.
    fn fix_dry(&mut self, k: usize, dt: f64, fluid: &impl FluidField) -> bool {
        let dry = self.params.dry_depth;
        let b0 = self.bodies[k];
        let old: Pose = self.bscratch[k].old;
        let shape = &self.shapes[b0.class as usize];
        let (mass, inertia) = (shape.body_mass, shape.inertia);
        let inv_i = if inertia > 0.0 { 1.0 / inertia } else { 0.0 };
        let half_d = 0.5 * shape.diameter_m;
        let range = b0.first as usize..(b0.first + b0.n) as usize;
        let (so, co) = old.theta.sin_cos();
        let mut q = [b0.twist.vx, b0.twist.vy, b0.twist.omega];
        let q_in = q;
        let mut normals = std::mem::take(&mut self.dry_scratch);
        for _attempt in 0..4 {
            normals.clear();
            for e in range.clone() {
                if !went_dry(&self.fluid_cur[e], &self.fluid_next[e], dry) {
                    continue;
                }
                let st = &self.stat[e];
                let r = [co * st.bx - so * st.by, so * st.bx + co * st.by];
                let p = [old.x + r[0], old.y + r[1]];
                let disp = [self.kin[e].x - p[0], self.kin[e].y - p[1]];
                let hint = self.fluid_cur[e].hint();
                // depth gradient direction from 16 samples on a circle of radius d/2
                let mut g = [0.0f64; 2];
                for (c, s) in DIRECTIONS_16.iter() {
                    let h = fluid
                        .sample(p[0] + half_d * c, p[1] + half_d * s, hint)
                        .map_or(0.0, |f| f.depth.max(0.0));
                    g[0] += h * c;
                    g[1] += h * s;
                }
                let gl = (g[0] * g[0] + g[1] * g[1]).sqrt();
                let dl = (disp[0] * disp[0] + disp[1] * disp[1]).sqrt();
                let mut n = if gl > 0.0 {
                    [-g[0] / gl, -g[1] / gl]
                } else {
                    [0.0, 0.0]
                };
                if gl == 0.0 || n[0] * disp[0] + n[1] * disp[1] <= 0.0 {
                    if dl == 0.0 {
                        continue;
                    }
                    n = [disp[0] / dl, disp[1] / dl];
                }
                normals.push((e, r, n));
            }
            if normals.is_empty() {
                break;
            }
            for _sweep in 0..4 {
                for &(_, r, n) in &normals {
                    let ux = q[0] - q[2] * r[1];
                    let uy = q[1] + q[2] * r[0];
                    let un = ux * n[0] + uy * n[1];
                    if un <= 0.0 {
                        continue;
                    }
                    let c = r[0] * n[1] - r[1] * n[0];
                    let p = un / (1.0 / mass + c * c * inv_i);
                    q[0] -= p * n[0] / mass;
                    q[1] -= p * n[1] / mass;
                    q[2] -= p * c * inv_i;
                }
            }
            let b = &mut self.bodies[k];
            b.twist = Twist {
                vx: q[0],
                vy: q[1],
                omega: q[2],
            };
            b.pose = Pose {
                x: old.x + dt * q[0],
                y: old.y + dt * q[1],
                theta: old.theta + dt * q[2],
            };
            self.rebuild_log(k, fluid);
        }
        let still_dry = range
            .clone()
            .any(|e| went_dry(&self.fluid_cur[e], &self.fluid_next[e], dry));
        let stopped = still_dry;
        if still_dry {
            q = [0.0, 0.0, 0.0];
            let b = &mut self.bodies[k];
            b.twist = Twist::default();
            b.pose = old;
            self.rebuild_log(k, fluid);
        }
        let sc = &mut self.bscratch[k];
        sc.bed_impulse[0] += mass * (q[0] - q_in[0]);
        sc.bed_impulse[1] += mass * (q[1] - q_in[1]);
        self.dry_scratch = normals;
        !stopped
    }

    /// Exit test for log `k` (an element is outside the domain).
    fn check_exit(
        &mut self,
        k: usize,
        dt: f64,
        fluid: &impl FluidField,
        rep: &mut StepReport,
    ) -> Result<()> {
        let b = self.bodies[k];
        let hint = self.fluid_next[b.first as usize].hint();
        if fluid.sample(b.pose.x, b.pose.y, hint).is_some() {
            return Ok(());
        }
        let downstream = self
            .exit_is_downstream
            .as_ref()
            .is_none_or(|f| f(b.pose.x, b.pose.y));
        if !downstream {
            return Err(Error::Driftwood {
                time_s: self.time_s + dt,
                log: k,
                message: format!(
                    "log left the domain through a bank at ({:.3}, {:.3}) m: the walls did not hold it \
                     (check that the bank walls follow the domain edge; stiffer k_n or a smaller dt_dem)",
                    b.pose.x, b.pose.y
                ),
            });
        }
        self.bodies[k].state = LogState::Passed;
        // out of contact detection from the next sub-step on
        self.nbr.stale = true;
        self.n_passed_total += 1;
        rep.newly_passed += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rnd(s: &mut u64) -> f64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        (*s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// Eqs. (6)–(10) applied literally: every element advanced by its own force, then the
    /// translational velocity (6), rotational velocity (7) with I_k of eq. (9), and the rigid
    /// velocities (10), with the paper's cross-product order and means.
    fn literal_eqs_6_to_10(
        pos: &[[f64; 2]],
        vel: &[[f64; 2]],
        force: &[[f64; 2]],
        m: f64,
        dt: f64,
    ) -> (Vec<[f64; 2]>, [f64; 2], f64) {
        let n = pos.len() as f64;
        let u1: Vec<[f64; 2]> = vel
            .iter()
            .zip(force)
            .map(|(u, f)| [u[0] + dt * f[0] / m, u[1] + dt * f[1] / m])
            .collect();
        // eq. 8
        let rg = pos
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        // eq. 9 (mean)
        let ik = pos
            .iter()
            .map(|p| (p[0] - rg[0]).powi(2) + (p[1] - rg[1]).powi(2))
            .sum::<f64>()
            / n;
        // eq. 6
        let t = u1
            .iter()
            .fold([0.0, 0.0], |a, u| [a[0] + u[0] / n, a[1] + u[1] / n]);
        // eq. 7 read as a mean: R_z = (1/I_k)(1/N) Σ (u × r)_z
        let rz = u1
            .iter()
            .zip(pos)
            .map(|(u, p)| u[0] * (p[1] - rg[1]) - u[1] * (p[0] - rg[0]))
            .sum::<f64>()
            / n
            / ik;
        // eq. 10: u = T + r × R, (r × R ẑ) = R (r_y, −r_x)
        let out = pos
            .iter()
            .map(|p| [t[0] + rz * (p[1] - rg[1]), t[1] - rz * (p[0] - rg[0])])
            .collect();
        (out, t, -rz)
    }

    #[test]
    fn closed_form_matches_literal_eqs_6_to_10() {
        let mut s = 0x1234_5678_9abc_def1u64;
        for case in 0..50 {
            let n = 2 + (case % 13);
            let mut offs: Vec<[f64; 2]> = (0..n)
                .map(|_| [3.0 * rnd(&mut s), 1.0 * rnd(&mut s)])
                .collect();
            let c = offs.iter().fold([0.0, 0.0], |a, p| {
                [a[0] + p[0] / n as f64, a[1] + p[1] / n as f64]
            });
            for o in offs.iter_mut() {
                o[0] -= c[0];
                o[1] -= c[1];
            }
            let m = 3.7;
            let mass = m * n as f64;
            let inertia = m * offs.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>();
            let q = [rnd(&mut s), rnd(&mut s), 2.0 * rnd(&mut s)];
            let centre = [10.0 * rnd(&mut s), 10.0 * rnd(&mut s)];
            let pos: Vec<[f64; 2]> = offs
                .iter()
                .map(|r| [centre[0] + r[0], centre[1] + r[1]])
                .collect();
            let vel: Vec<[f64; 2]> = offs
                .iter()
                .map(|r| [q[0] - q[2] * r[1], q[1] + q[2] * r[0]])
                .collect();
            let force: Vec<[f64; 2]> = (0..n)
                .map(|_| [100.0 * rnd(&mut s), 100.0 * rnd(&mut s)])
                .collect();
            let dt = 1e-3;
            let (u_lit, t_lit, w_lit) = literal_eqs_6_to_10(&pos, &vel, &force, m, dt);
            let mut acc = BodyAccum::default();
            for (r, f) in offs.iter().zip(&force) {
                acc.add_force(*r, *f);
            }
            let q1 = rigid_velocity_update(q, mass, inertia, &acc, dt);
            let scale = 1.0 + q1.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(
                (q1[0] - t_lit[0]).abs() < 1e-12 * scale,
                "case {case}: Tx {} vs {}",
                q1[0],
                t_lit[0]
            );
            assert!((q1[1] - t_lit[1]).abs() < 1e-12 * scale);
            assert!(
                (q1[2] - w_lit).abs() < 1e-12 * scale,
                "case {case}: ω {} vs {}",
                q1[2],
                w_lit
            );
            for (r, u) in offs.iter().zip(&u_lit) {
                let ux = q1[0] - q1[2] * r[1];
                let uy = q1[1] + q1[2] * r[0];
                assert!((ux - u[0]).abs() < 1e-12 * scale && (uy - u[1]).abs() < 1e-12 * scale);
            }
        }
    }

    #[test]
    fn printed_eq_7_without_the_mean_is_n_times_too_fast() {
        // documents the correspondence: Σ (not mean) over I_k of eq. 9 overestimates ω by N
        let offs = [[-1.0, 0.0], [0.0, 0.0], [1.0, 0.0]];
        let omega = 0.3;
        let vel: Vec<[f64; 2]> = offs.iter().map(|r| [-omega * r[1], omega * r[0]]).collect();
        let ik = offs.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>() / 3.0;
        let r_printed: f64 = vel
            .iter()
            .zip(offs)
            .map(|(u, r)| u[0] * r[1] - u[1] * r[0])
            .sum::<f64>()
            / ik;
        assert!((-r_printed - 3.0 * omega).abs() < 1e-15);
    }

    #[test]
    fn implicit_drag_relaxes_without_overshoot_for_huge_steps() {
        let mut acc = BodyAccum::default();
        let offs = [[-0.5, 0.0], [0.5, 0.0]];
        for r in offs {
            acc.add_drag(r, 50.0, [2.0, 1.0]);
        }
        let q = rigid_velocity_update([0.0, 0.0, 0.0], 1.0, 0.5, &acc, 1e6);
        assert!(
            (q[0] - 2.0).abs() < 1e-6 && (q[1] - 1.0).abs() < 1e-6 && q[2].abs() < 1e-9,
            "{q:?}"
        );
        // rotation is damped, not reversed
        let mut acc = BodyAccum::default();
        for r in offs {
            acc.add_drag(r, 50.0, [0.0, 0.0]);
        }
        let q = rigid_velocity_update([0.0, 0.0, 3.0], 1.0, 0.5, &acc, 10.0);
        // backward Euler: ω' = I ω / (I + dt Σβ r²)
        assert!(
            (q[2] - 0.5 * 3.0 / (0.5 + 10.0 * 25.0)).abs() < 1e-15,
            "{q:?}"
        );
    }

    #[test]
    fn bed_friction_stops_or_slows_and_never_reverses() {
        let offs: Vec<[f64; 2]> = (0..5).map(|i| [i as f64 * 0.2 - 0.4, 0.0]).collect();
        let (m, inertia) = (25.0, 5.0 * 0.04 * 2.5);
        // capacity μ N dt per element = 0.5·20·1e-3 = 0.01 N s; 5 elements → 0.05 N s vs p = 25·0.001
        let q = bed_friction_update(
            [0.001, 0.0, 0.0],
            m,
            inertia,
            5,
            |i| (offs[i], 20.0),
            0.5,
            1e-3,
        );
        assert_eq!(q, [0.0, 0.0, 0.0]);
        // fast: slowed by exactly the capacity
        let q = bed_friction_update(
            [1.0, 0.0, 0.0],
            m,
            inertia,
            5,
            |i| (offs[i], 20.0),
            0.5,
            1e-3,
        );
        assert!(
            (q[0] - (1.0 - 0.05 / 25.0)).abs() < 1e-14 && q[1] == 0.0,
            "{q:?}"
        );
        // a spinning and sliding log that friction can hold stops exactly
        let q = bed_friction_update(
            [0.0005, 0.0002, 0.004],
            m,
            inertia,
            5,
            |i| (offs[i], 20.0),
            0.5,
            1e-3,
        );
        assert_eq!(q, [0.0, 0.0, 0.0]);
        // unequal support: the motion is reduced and energy never grows
        let q0 = [0.3, -0.2, 1.5];
        let q = bed_friction_update(
            q0,
            m,
            inertia,
            5,
            |i| (offs[i], if i == 0 { 200.0 } else { 1.0 }),
            0.5,
            1e-3,
        );
        let ke = |q: [f64; 3]| m * (q[0] * q[0] + q[1] * q[1]) + inertia * q[2] * q[2];
        assert!(ke(q) < ke(q0));
    }
}
