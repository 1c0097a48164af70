//! The DEM's part of a checkpoint ([`crate::checkpoint`]): everything of a [`DemSystem`] that
//! carries from one flow step to the next, so that a resumed run takes bitwise the same
//! sub-steps as an uninterrupted one: the bodies and their scratch (sleep and free-step
//! state, calm time), every element's kinematics, fluid samples (with the local coordinates
//! the next search starts from), drag sums and reaction slots, the obstacle and wall contact
//! history, the Verlet neighbour list as it is (its pair order is the order of the force
//! sums, and its springs are the element–element contact history), the chunks, the rate
//! supplies' random generators and counts, and the counters.
//!
//! Left out, because the scene rebuilds them or every use rewrites them first: parameters,
//! contact law, classes, shapes, obstacles, walls, the static grid, the time steps, the cell
//! list (built just before each neighbour-list build), the dry-cell scratch and the exit
//! predicate. `save` destructures every struct without `..`, so a field added to the DEM
//! state does not compile until it is saved here or marked as rebuilt. The plain structs
//! (all fields saved, in order) are listed once in `packed_struct!`, which writes both sides;
//! the rest is saved and read by hand below, in the order of the bytes.
use super::broad_phase::Pair;
use super::contact::{History, HISTORY_CAP};
use super::drag::{ElemDrag, ReactionAcc, REACTION_SLOTS};
use super::pipeline::Scratch;
use super::schedule::Chunks;
use super::state::{
    Body, BodyScratch, Contacts, ElemFluid, ElemKin, ElemStatic, Elements, LogState, Logs,
    PartnerConst, Reaction, RunState, Samples,
};
use super::system::{DemSystem, Setup};
use super::{DemTimings, Pose, Twist};
use crate::checkpoint::pack::{Pack, Unpack};
use crate::error::Result;

/// A value with a fixed layout in the checkpoint: `save` appends its bytes, `load` reads them
/// back in the same order.
trait Packed: Sized {
    fn save(&self, p: &mut Pack);
    fn load(u: &mut Unpack) -> Result<Self>;
}

macro_rules! packed_scalars {
    ($($t:ident),*) => {$(
        impl Packed for $t {
            fn save(&self, p: &mut Pack) {
                p.$t(*self);
            }
            fn load(u: &mut Unpack) -> Result<Self> {
                u.$t()
            }
        }
    )*};
}
packed_scalars!(f64, u8, u32, u64, usize, bool);

impl<const N: usize> Packed for [f64; N] {
    fn save(&self, p: &mut Pack) {
        for &x in self {
            p.f64(x);
        }
    }
    fn load(u: &mut Unpack) -> Result<Self> {
        let mut a = [0.0; N];
        for x in a.iter_mut() {
            *x = u.f64()?;
        }
        Ok(a)
    }
}

impl Packed for LogState {
    fn save(&self, p: &mut Pack) {
        p.u8(match self {
            LogState::Floating => 0,
            LogState::Grounded => 1,
            LogState::Passed => 2,
        });
    }
    fn load(u: &mut Unpack) -> Result<Self> {
        match u.u8()? {
            0 => Ok(LogState::Floating),
            1 => Ok(LogState::Grounded),
            2 => Ok(LogState::Passed),
            b => Err(u.error(format!("a log state is {b}"))),
        }
    }
}

/// [`Packed`] for a struct whose fields are saved one after the other in the order listed,
/// which must be all of them: `save` destructures without `..`, so a field added to the
/// struct does not compile until it is listed (or the struct is saved by hand).
macro_rules! packed_struct {
    ($($t:ident { $($f:ident),* $(,)? })*) => {$(
        impl Packed for $t {
            fn save(&self, p: &mut Pack) {
                let $t { $($f),* } = self;
                $($f.save(p);)*
            }
            fn load(u: &mut Unpack) -> Result<Self> {
                Ok($t { $($f: Packed::load(u)?),* })
            }
        }
    )*};
}

packed_struct! {
    Pose { x, y, theta }
    Twist { vx, vy, omega }
    Body { pose, twist, r, r_max, half_extent, class, state, first, n }
    PartnerConst { r, m_el, inv_mb, inv_ib }
    BodyScratch {
        old, cos, sin, q_star, bed_impulse, boundary_impulse, grounded, flags, free, asleep,
        island, held_by_bed, calm_s, damp_rate, list_pose,
    }
    ElemStatic { bx, by, log }
    ElemKin { x, y, ux, uy, ox, oy }
    ElemFluid { u, v, h, xi, eta, at, room2, cell, inside }
    ElemDrag { beta, imp, cell }
    Pair { spring, j, log }
    DemTimings {
        fluid_s, neighbours_s, contacts_s, bodies_s, other_s, reaction_s, substeps,
        element_substeps, free_steps, free_element_steps, element_samples,
    }
}

impl DemSystem {
    /// Appends the DEM state to `p` (module docs).
    pub(crate) fn save_state(&self, p: &mut Pack) {
        let DemSystem {
            setup:
                Setup {
                    params: _,
                    law: _,
                    classes: _,
                    shapes: _,
                    obstacles: _,
                    walls: _,
                    static_grid: _,
                    dt_dem,
                    dt_limit: _,
                    d_max: _,
                    exit_is_downstream: _,
                },
            logs:
                Logs {
                    bodies,
                    partner,
                    bscratch,
                },
            elements: Elements { stat, kin },
            samples:
                Samples {
                    fluid_cur,
                    fluid_next,
                    fluid_at_sleep,
                    sampled_upto,
                },
            contacts:
                Contacts {
                    nbr,
                    history,
                    hist_n,
                    last_contacts,
                },
            reaction: Reaction { drag, react },
            run:
                RunState {
                    time_s,
                    supplies,
                    n_passed_total,
                },
            scratch:
                Scratch {
                    cells: _,
                    cells_awake: _,
                    frozen: _,
                    near_static: _,
                    dry_scratch: _,
                    fluid_share: _,
                    passes: _,
                    network: _,
                },
            schedule: Chunks { chunks, simd: _ },
            timings: t,
        } = self;
        p.tag("dem");
        p.f64(*dt_dem);
        p.f64(*time_s);
        p.seq(bodies, |p, b| b.save(p));
        p.seq(partner, |p, c| c.save(p));
        p.seq(bscratch, |p, s| s.save(p));
        p.seq(stat, |p, s| s.save(p));
        p.seq(kin, |p, k| k.save(p));
        for f in [fluid_cur, fluid_next, fluid_at_sleep] {
            p.seq(f, |p, f| f.save(p));
        }
        p.seq(drag, |p, d| d.save(p));
        p.seq(history, |p, h| {
            let History { partner, spring } = h;
            for k in 0..HISTORY_CAP {
                p.u32(partner[k]);
                p.f64(spring[k]);
            }
        });
        p.seq(hist_n, |p, &n| p.u8(n));
        p.seq(react, |p, a| {
            let ReactionAcc { slot, n } = *a;
            for (cell, imp) in slot {
                p.usize(cell);
                p.f64(imp[0]);
                p.f64(imp[1]);
            }
            p.u8(n);
        });
        p.tag("neighbours");
        p.seq(&nbr.own_start, |p, &x| p.u32(x));
        p.seq(&nbr.own, |p, pair| pair.save(p));
        p.seq(&nbr.force, |p, f| {
            p.f64(f[0]);
            p.f64(f[1]);
        });
        p.seq(&nbr.mirror_start, |p, &x| p.u32(x));
        p.seq(&nbr.mirror, |p, &x| p.u32(x));
        p.seq(&nbr.owner, |p, o| {
            p.u32(o[0]);
            p.u32(o[1]);
        });
        p.f64(nbr.moved);
        p.bool(nbr.stale);
        p.seq(chunks, |p, c| {
            p.u32(c.0);
            p.u32(c.1);
        });
        p.usize(*sampled_upto);
        p.seq(supplies, |p, s| {
            for x in s.rng.s {
                p.u64(x);
            }
            p.usize(s.placed);
            p.usize(s.total);
        });
        p.usize(last_contacts.0);
        p.usize(last_contacts.1);
        p.usize(*n_passed_total);
        t.save(p);
    }

    /// Replaces the DEM state with the one [`DemSystem::save_state`] wrote, into a system
    /// built from the same scene (no log supplied yet).
    pub(crate) fn load_state(&mut self, u: &mut Unpack) -> Result<()> {
        u.tag("dem")?;
        let dt_dem = u.f64()?;
        if dt_dem.to_bits() != self.setup.dt_dem.to_bits() {
            return Err(u.error(format!(
                "its DEM sub-step is {dt_dem:e} s, the scene's {:e} s",
                self.setup.dt_dem
            )));
        }
        self.run.time_s = u.f64()?;
        self.logs.bodies = u.seq(60, Body::load)?;
        self.logs.partner = u.seq(32, PartnerConst::load)?;
        self.logs.bscratch = u.seq(100, BodyScratch::load)?;
        self.elements.stat = u.seq(20, ElemStatic::load)?;
        self.elements.kin = u.seq(48, ElemKin::load)?;
        self.samples.fluid_cur = u.seq(45, ElemFluid::load)?;
        self.samples.fluid_next = u.seq(45, ElemFluid::load)?;
        self.samples.fluid_at_sleep = u.seq(45, ElemFluid::load)?;
        self.reaction.drag = u.seq(32, ElemDrag::load)?;
        self.contacts.history = u.seq(12 * HISTORY_CAP, |u| {
            let mut h = History::default();
            for k in 0..HISTORY_CAP {
                h.partner[k] = u.u32()?;
                h.spring[k] = u.f64()?;
            }
            Ok(h)
        })?;
        self.contacts.hist_n = u.seq(1, |u| u.u8())?;
        self.reaction.react = u.seq(24 * REACTION_SLOTS + 1, |u| {
            let mut a = ReactionAcc::default();
            for s in a.slot.iter_mut() {
                *s = (u.usize()?, [u.f64()?, u.f64()?]);
            }
            a.n = u.u8()?;
            Ok(a)
        })?;
        u.tag("neighbours")?;
        let nbr = &mut self.contacts.nbr;
        nbr.own_start = u.seq(4, |u| u.u32())?;
        nbr.own = u.seq(16, Pair::load)?;
        nbr.force = u.seq(16, |u| Ok([u.f64()?, u.f64()?]))?;
        // written by the pair pass before the log pass reads it
        nbr.damp = vec![0.0; nbr.force.len()];
        nbr.mirror_start = u.seq(4, |u| u.u32())?;
        nbr.mirror = u.seq(4, |u| u.u32())?;
        nbr.owner = u.seq(8, |u| Ok([u.u32()?, u.u32()?]))?;
        nbr.moved = u.f64()?;
        nbr.stale = u.bool()?;
        // not saved: the next rebuild scans every element afresh (the same pairs; a
        // sleeping element's list in scan order), and the held runs are found again
        nbr.asleep_at_build.clear();
        nbr.held_stale = true;
        // nor the static candidates: the next contact sub-step finds them from the positions
        // (`DemSystem::build_statics`)
        nbr.static_start.clear();
        self.schedule.chunks = u.seq(8, |u| Ok((u.u32()?, u.u32()?)))?;
        self.samples.sampled_upto = u.usize()?;
        let n_supplies = u.usize()?;
        if n_supplies != self.run.supplies.len() {
            return Err(u.error(format!(
                "it has {n_supplies} rate supplies, the scene {}",
                self.run.supplies.len()
            )));
        }
        for s in self.run.supplies.iter_mut() {
            for x in s.rng.s.iter_mut() {
                *x = u.u64()?;
            }
            s.placed = u.usize()?;
            let total = u.usize()?;
            if total != s.total {
                return Err(u.error(format!(
                    "a rate supply delivers {total} logs in the checkpoint, {} in the scene",
                    s.total
                )));
            }
        }
        self.contacts.last_contacts = (u.usize()?, u.usize()?);
        self.run.n_passed_total = u.usize()?;
        self.timings = DemTimings::load(u)?;
        self.check_loaded().map_err(|m| u.error(m))
    }

    /// The sizes a loaded state must agree on, so that a damaged checkpoint is an error here
    /// and never an index out of bounds in a sub-step.
    fn check_loaded(&self) -> std::result::Result<(), String> {
        let (n_logs, n_el) = (self.logs.bodies.len(), self.elements.stat.len());
        let per_log = [self.logs.partner.len(), self.logs.bscratch.len()];
        let per_el = [
            self.elements.kin.len(),
            self.samples.fluid_cur.len(),
            self.samples.fluid_next.len(),
            self.samples.fluid_at_sleep.len(),
            self.reaction.drag.len(),
            self.contacts.history.len(),
            self.contacts.hist_n.len(),
            self.reaction.react.len(),
        ];
        if per_log.iter().any(|&n| n != n_logs) || per_el.iter().any(|&n| n != n_el) {
            return Err(format!(
                "its arrays disagree on the number of logs ({n_logs}) or elements ({n_el})"
            ));
        }
        let mut next = 0u32;
        for (k, b) in self.logs.bodies.iter().enumerate() {
            if b.first != next || b.class as usize >= self.setup.shapes.len() {
                return Err(format!("log {k} has a bad element range or class"));
            }
            next = b.first + b.n;
        }
        if next as usize != n_el
            || self.elements.stat.iter().any(|s| s.log as usize >= n_logs)
            || self.samples.sampled_upto > n_el
        {
            return Err("its elements do not match its logs".into());
        }
        let nb = &self.contacts.nbr;
        let n_own = nb.own.len().saturating_sub(1);
        let csr_ok = |start: &[u32], len: usize| {
            start.first() == Some(&0)
                && start.windows(2).all(|w| w[0] <= w[1])
                && start.last().map(|&l| l as usize) == Some(len)
        };
        // a list not built since logs were added is shorter (and stale)
        let lists_ok = (1..=n_el + 1).contains(&nb.own_start.len())
            && nb.mirror_start.len() == nb.own_start.len()
            && !nb.own.is_empty()
            && nb.force.len() == nb.own.len()
            && nb.owner.len() == n_own
            && csr_ok(&nb.own_start, n_own)
            && csr_ok(&nb.mirror_start, nb.mirror.len())
            && nb.own[..n_own].iter().all(|p| (p.j as usize) < n_el)
            && nb.mirror.iter().all(|&m| m as usize <= n_own)
            && nb.owner.iter().all(|o| (o[0] as usize) < n_el);
        if !lists_ok {
            return Err("its neighbour list does not match its elements".into());
        }
        if self.schedule.chunks.is_empty()
            || self
                .schedule
                .chunks
                .iter()
                .any(|c| c.0 as usize > n_logs || c.1 as usize > n_el)
        {
            return Err("its chunks do not match its logs".into());
        }
        if self
            .contacts
            .hist_n
            .iter()
            .any(|&n| n as usize > HISTORY_CAP)
            || self
                .reaction
                .react
                .iter()
                .any(|a| a.n as usize > REACTION_SLOTS)
        {
            return Err("a contact history or reaction count is out of range".into());
        }
        Ok(())
    }
}
