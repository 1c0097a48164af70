//! The element–element contacts of a sub-step (eqs. 3–5): the force of every listed pair,
//! once per pair, with its tangential spring (the law is `contact`'s).
use super::ContactLaw;
use crate::dem::broad_phase::{Pair, TOUCHING};
use crate::dem::params::ContactMass;
use crate::dem::pipeline::PassStats;
use crate::dem::state::{ElemKin, PartnerConst};

/// What the pair pass reads.
pub(crate) struct PairShared<'a> {
    pub(crate) kin: &'a [ElemKin],
    pub(crate) partner: &'a [PartnerConst],
    pub(crate) own_start: &'a [u32],
    /// `[i, log_i]` of each pair (`NeighbourList::owner`).
    pub(crate) owner: &'a [[u32; 2]],
    pub(crate) chunks: &'a [(u32, u32)],
    pub(crate) law: ContactLaw,
    pub(crate) mode: ContactMass,
    pub(crate) dt: f64,
    /// Which build of the kernels runs (`schedule`).
    pub(crate) simd: crate::simd::Simd,
    /// Per log: the dashpots' rate for `bounded` ([`damp_scale`]).
    pub(crate) bsc: &'a [crate::dem::state::BodyScratch],
    /// Whether any log sleeps: then a pair whose two logs sleep (held) is not evaluated again
    /// (nothing in it moves; its spring stays as held, its force zero).
    pub(crate) sleeping: bool,
    /// With `sleeping`: `NeighbourList::held_end`, up to date (where each held run ends).
    pub(crate) held_end: &'a [u32],
    /// With `sleeping`: `NeighbourList::held_touching`, up to date (the touching pairs from
    /// each held pair to its run's end).
    pub(crate) held_touching: &'a [u32],
    /// `dem.bounded_damping`: each pair's dashpots scaled by the scale of the less pressed of
    /// its two logs (`pipeline`).
    pub(crate) bounded: bool,
}

/// What the pair pass writes, for the pairs from pair `k0` on (the global index of the
/// first item of each slice): the pairs' springs and flags, their forces and dashpot rates.
pub(crate) struct PairMut<'a> {
    pub(crate) k0: usize,
    pub(crate) own: &'a mut [Pair],
    pub(crate) force: &'a mut [[f64; 2]],
    pub(crate) damp: &'a mut [f64],
}

/// The scale of the dashpots of a pair between logs `li` and `lj` (`dem.bounded_damping`,
/// `pipeline`): 1 unless both logs' contacts took more than their whole velocity in the last
/// sub-step; the same for both ends, so that the pair's forces stay opposite.
#[inline(always)]
fn damp_scale(sh: &PairShared<'_>, li: usize, lj: usize) -> f64 {
    if !sh.bounded {
        return 1.0;
    }
    let rate = sh.bsc[li].damp_rate.min(sh.bsc[lj].damp_rate);
    1.0 / (sh.dt * rate).max(crate::dem::params::BOUNDED_DAMPING_ABOVE)
}

/// Element–element contact of a listed pair (i, p.j), i < j, at the start of the
/// sub-step (eqs. 3–5): stores the force on i in `force` (j gets −f) and the √m* of its
/// damping in `damp` (0 when open), and updates the spring and the contact flag. Pure apart
/// from reading the shared state.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_force(
    me: &ElemKin,
    own: &PartnerConst,
    p: &mut Pair,
    force: &mut [f64; 2],
    damp: &mut f64,
    scale: f64,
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
        *damp = 0.0;
        return;
    }
    // Body damping mass: 1/m* = Σ (1/M + (r × n)²/I) = A + B/|d|² with r × d unnormalised,
    // so √m* = |d| / √(A|d|² + B): its square root runs alongside |d|'s, not after the normal.
    let sqrt_m_den = match sh.mode {
        ContactMass::Element => 0.0,
        ContactMass::Body => {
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
        ContactMass::Element => (own.m_el * bj.m_el / (own.m_el + bj.m_el)).sqrt(),
        ContactMass::Body if dist > 0.0 => dist / sqrt_m_den,
        ContactMass::Body => {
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
    let cf = sh
        .law
        .force_sqrt_m(delta, vn, vt, sqrt_m * scale, p.spring, sh.dt);
    *force = [-cf.f_n * nx + cf.f_s * ny, -cf.f_n * ny - cf.f_s * nx];
    *damp = sqrt_m;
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

/// An open pair (its elements apart): the history is dropped, no force, no dashpot.
#[inline(always)]
fn open_pair(p: &mut Pair, f: &mut [f64; 2], dm: &mut f64) {
    *p = Pair {
        spring: 0.0,
        j: p.j,
        log: p.log & !TOUCHING,
    };
    *f = [0.0, 0.0];
    *dm = 0.0;
}

/// Inputs of up to [`PAIR_BATCH`] listed pairs (i, j): i's offset from j, radii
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
    /// Scale of the dashpots ([`damp_scale`]).
    scale: [f64; PAIR_BATCH],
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
            scale: [1.0; B],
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
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run(
        &mut self,
        sh: &PairShared<'_>,
        first: usize,
        own: &mut [Pair],
        force: &mut [[f64; 2]],
        damp: &mut [f64],
        stats: &mut PassStats,
        best: &mut (f64, f64),
    ) {
        const B: usize = PAIR_BATCH;
        let body = sh.mode == ContactMass::Body;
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
                sqrt_m[b] * self.scale[b],
                self.spring[b],
                sh.dt,
            );
            fx[b] = -cf.f_n * nx + cf.f_s * ny;
            fy[b] = -cf.f_n * ny - cf.f_s * nx;
            es[b] = cf.spring;
        }
        for (b, ((p, f), dm)) in own
            .iter_mut()
            .zip(force.iter_mut())
            .zip(damp.iter_mut())
            .enumerate()
        {
            let log_j = p.log & !TOUCHING;
            if self.d2[b] >= self.rs[b] * self.rs[b] {
                open_pair(p, f, dm);
            } else if dist[b] > 0.0 {
                *p = Pair {
                    spring: es[b],
                    j: p.j,
                    log: log_j | TOUCHING,
                };
                *f = [fx[b], fy[b]];
                *dm = sqrt_m[b];
                stats.ee += 1;
                let delta = self.rs[b] - dist[b];
                if delta * best.1 > best.0 * self.rs[b] {
                    *best = (delta, self.rs[b]);
                }
            } else {
                // coincident centres: the scalar path picks a direction
                let [i, li] = sh.owner[first + b];
                let (i, li) = (i as usize, li as usize);
                let scale = self.scale[b];
                pair_force(&sh.kin[i], &sh.partner[li], p, f, dm, scale, sh, stats);
            }
        }
    }
}

/// The pair pass of one chunk: its pairs in batches of up to [`PAIR_BATCH`] consecutive
/// pairs that are not held, each run of held pairs (`NeighbourList::mark_held`) skipped in
/// one step. A pair's result does not depend on the batch it is in, so the cut into batches
/// (and chunks) changes no bits.
#[inline(always)]
pub(crate) fn pair_leaf(sh: &PairShared<'_>, m: PairMut<'_>) -> PassStats {
    let PairMut {
        k0,
        own,
        force,
        damp,
    } = m;
    let mut stats = PassStats::default();
    let body = sh.mode == ContactMass::Body;
    let mut batch = PairBatch::new();
    let mut best = (0.0f64, 1.0f64);
    // the chunks' pairs are one run of the flat list (pairs are listed by their lower
    // element, elements by log): walk it, each pair with its owner (passed logs have no
    // pairs: the list is rebuilt when a log passes)
    let n = own.len();
    let owner = &sh.owner[k0..k0 + n];
    let held = |k: usize| sh.sleeping && sh.held_end[k0 + k] as usize > k0 + k;
    let mut k = 0;
    while k < n {
        if held(k) {
            // held as they are (springs, contact flags, zero forces); still counted as contacts
            let end = (sh.held_end[k0 + k] as usize - k0).min(n);
            stats.ee += (sh.held_touching[k0 + k] - sh.held_touching[k0 + end]) as usize;
            k = end;
            continue;
        }
        let mut end = k + 1;
        while end < n && end - k < PAIR_BATCH && !held(end) {
            end += 1;
        }
        let (own_b, force_b, damp_b) = (&mut own[k..end], &mut force[k..end], &mut damp[k..end]);
        let owner_b = &owner[k..end];
        let first = k0 + k;
        k = end;
        // a batch whose pairs are all apart (most of the list's, which holds the pairs within
        // the skin) ends as `run` would end it, without its square roots, divisions and law:
        // the same test on the same numbers
        let apart = own_b.iter().zip(owner_b).all(|(p, &[i, li])| {
            let (me, pj) = (&sh.kin[i as usize], &sh.kin[p.j as usize]);
            let (dx, dy) = (pj.x - me.x, pj.y - me.y);
            let rs = sh.partner[li as usize].r + sh.partner[(p.log & !TOUCHING) as usize].r;
            dx * dx + dy * dy >= rs * rs
        });
        if apart {
            for ((p, f), dm) in own_b
                .iter_mut()
                .zip(force_b.iter_mut())
                .zip(damp_b.iter_mut())
            {
                open_pair(p, f, dm);
            }
            continue;
        }
        for (b, (p, &[i, li])) in own_b.iter().zip(owner_b).enumerate() {
            let bj = &sh.partner[(p.log & !TOUCHING) as usize];
            let (me, mine) = (&sh.kin[i as usize], &sh.partner[li as usize]);
            batch.set(b, p, me, mine, &sh.kin[p.j as usize], bj, body);
            let lj = (p.log & !TOUCHING) as usize;
            batch.scale[b] = damp_scale(sh, li as usize, lj);
        }
        batch.run(sh, first, own_b, force_b, damp_b, &mut stats, &mut best);
    }
    stats.max_ee = stats.max_ee.max(best.0 / best.1);
    stats
}
