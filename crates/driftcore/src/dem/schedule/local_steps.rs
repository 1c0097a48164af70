//! Local time stepping: which logs of a flow step need the contact sub-steps and which may
//! take long steps of their own.
//!
//! The contact law needs `dt_dem` ≈ 1/20 of a contact duration (~10⁻⁴ s), but a log that
//! touches nothing feels only drag, bed friction and the dry-cell rule, which the log update
//! integrates semi-implicitly at any step (`drag`, `grounding`). So at the start of each flow step
//! the logs are split:
//!
//! * a log is **free** for the flow step when, over the whole step, nothing can come within
//!   contact reach of it: its cover (the segments of its shape's hull — stem and each
//!   branch — with radius d/2, or for a shape without one its capsule, the segment along its
//!   axis through its body box with radius the box's half width; every element is inside)
//!   stays further than `2 S dt_flow + δ` from every other live log's cover (pairs are
//!   found by a sweep over the capsules' boxes and measured on the covers), its cover stays
//!   further than `(|v| + W) dt_flow + δ` (its own reach if it stays free: it then touches
//!   nothing, see W below) plus half an element diameter from every pier and tree and plus
//!   one diameter from every bank the static grid lists around it
//!   (`dem.split_exact_static`; off: its box enlarged by that reach overlaps no coarse
//!   block of the static grid that lists one), and it is not near a rate supply that may
//!   place a log during the step. `δ` is the split's margin,
//!   `DemParams::split_margin_diameters` element diameters. `W dt` bounds how far an element
//!   of a log that touches nothing departs from the straight line of the log's centre over
//!   a block `dt`: `W = |ω| r_max + ½ a dt + 0.02 m/s` with `a = (1 + M r_max²/I)
//!   (c w²/m + μ_b g + 0.1 g per optional force)` the largest acceleration of an element
//!   point (drag `c w²` on the element of mass `m`, at the log's end, through the
//!   body; `w` the largest slip at its elements plus a tenth of the largest water speed
//!   and 0.02 m/s; bed friction for a log grounded or within 0.1 m of its draft; 0.1 g
//!   each for the surface-slope and fluid-acceleration forces). `S` bounds the speed of every element
//!   during the step: twice the largest of the logs' speeds (|v| + |ω| r_max) and 1.25 times
//!   the fluid speed sampled at any element (drag relaxes a log towards the water, contacts
//!   redistribute momentum between logs; the factor 2 covers a light log struck by a heavy
//!   one). A pair of free logs, or a free log and any other, therefore cannot touch during
//!   the step, whatever the others do.
//! * the other logs take the `ceil(dt_flow / dt_dem)` contact sub-steps as before (the
//!   reference), while the free logs wait;
//! * then the free logs advance together in `m` equal steps of `dt_flow / m`, where `m` is
//!   the smallest count for which no free log moves more than `free_step_m` per step (a
//!   fraction of a flow cell: the fluid sample is the accuracy limit) and no step is longer
//!   than `free_step_drag_time` of the shortest drag time `m/β` of a free element (the
//!   backward-Euler drag is stable at any step but first-order accurate in `dt/τ`) — a few
//!   steps per flow step in the paper's scenes instead of ~950.
//!
//! Both groups end the flow step at the same time, so nothing needs bringing to a common
//! time. The split is a function of the state only (never of the threads), so results stay
//! bitwise identical for any number of threads. With `DemParams::local_steps` off every log
use super::PassMode;
pub(super) use crate::dem::obstacles::segment_distance2;
use crate::dem::obstacles::STATIC_WALL;
use crate::dem::state::{Body, LogState};
use crate::dem::system::DemSystem;

/// Depth above its draft below which a log is taken as one that may ground during a block
/// (bed friction in its bound W, module docs) \[m\].
const SHALLOW_MARGIN_M: f64 = 0.1;

/// |(x, y)| for the bounds of the split: speeds, far from overflow, so without `hypot`'s
/// guard (a libm call per element and block, 5 % of the drift of the paper's meander).
#[inline(always)]
pub(super) fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Most blocks a flow step is cut into.
const MAX_BLOCKS: usize = 64;

/// The split of one flow step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Split {
    /// Live logs that take the contact sub-steps.
    pub contact: usize,
    /// Logs that take long steps.
    pub free: usize,
    /// Long steps of the free logs in this flow step.
    pub free_steps: usize,
    /// Whether a rate supply may place a log during the step.
    pub supply_due: bool,
    /// Logs asleep in islands at rest.
    pub asleep: usize,
}

/// The smallest gap between two covers (segments with their radius; [`DemSystem::cover`]):
/// below it no element of one touches an element of the other.
fn cover_gap(a: &[Segment], b: &[Segment]) -> f64 {
    let mut gap = f64::INFINITY;
    for sa in a {
        for sb in b {
            gap = gap.min(segment_distance2(sa.0, sa.1, sb.0, sb.1).sqrt() - sa.2 - sb.2);
        }
    }
    gap
}

/// A segment's ends and the radius around it that a cover adds.
type Segment = ([f64; 2], [f64; 2], f64);

/// A log's capsule: segment ends and radius, and its axis-aligned box.
#[derive(Clone, Copy, Debug)]
pub(super) struct Capsule {
    pub(super) a: [f64; 2],
    pub(super) b: [f64; 2],
    pub(super) r: f64,
    pub(super) lo: [f64; 2],
    pub(super) hi: [f64; 2],
}

impl DemSystem {
    pub(super) fn capsule(&self, k: usize) -> Capsule {
        let b = &self.logs.bodies[k];
        let (s, c) = b.pose.theta.sin_cos();
        let [ha, hb] = b.half_extent;
        let (ax, ay) = (c * ha, s * ha);
        let (lo, hi) = b.elements_box(c, s, 0.0);
        Capsule {
            a: [b.pose.x - ax, b.pose.y - ay],
            b: [b.pose.x + ax, b.pose.y + ay],
            r: hb,
            lo,
            hi,
        }
    }

    /// Segments in world coordinates that with their radii cover every element of log `k`:
    /// its shape's hull ([`super::log::LogShape::hull`]) at the log's pose, radius `d/2` with a
    /// margin of `d` · 10⁻⁹, or its capsule `cap` when the shape has no hull.
    fn cover(&self, k: usize, cap: &Capsule) -> Vec<Segment> {
        let b = &self.logs.bodies[k];
        let shape = &self.setup.shapes[b.class as usize];
        if shape.hull.is_empty() {
            return vec![(cap.a, cap.b, cap.r)];
        }
        let (s, c) = b.pose.theta.sin_cos();
        let at = |o: [f64; 2]| {
            [
                b.pose.x + c * o[0] - s * o[1],
                b.pose.y + s * o[0] + c * o[1],
            ]
        };
        let r = 0.5 * shape.diameter_m * (1.0 + 2e-9);
        shape.hull.iter().map(|h| (at(h[0]), at(h[1]), r)).collect()
    }

    /// Whether an element covered by `cover` may come within contact of a pier, a tree or
    /// a bank after moving at most `reach` \[m\]: measured from the cover's segments to the
    /// items the static grid lists around them. An element centre lies within its segment's
    /// radius of the segment; it touches an obstacle from less than its radius (≤ d/2) and a
    /// one-sided wall from up to two radii (≤ d) on either side (`obstacles`).
    fn cover_near_static(&self, cover: &[Segment], reach: f64, items: &mut Vec<u32>) -> bool {
        let d = self.setup.d_max;
        let grow = reach + d;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &(a, b, r) in cover {
            for i in 0..2 {
                lo[i] = lo[i].min(a[i].min(b[i]) - r - grow);
                hi[i] = hi[i].max(a[i].max(b[i]) + r + grow);
            }
        }
        if !self.setup.static_grid.items_in_box(lo, hi, items) {
            return true;
        }
        items.iter().any(|&id| {
            cover.iter().any(|&(a, b, r)| {
                if id & STATIC_WALL != 0 {
                    let w = &self.setup.walls[(id & !STATIC_WALL) as usize];
                    !(segment_distance2(a, b, w.a, w.b).sqrt() > r + d + reach)
                } else {
                    let o = &self.setup.obstacles[id as usize];
                    !(o.segment_distance(a, b) > r + 0.5 * d + reach)
                }
            })
        })
    }

    /// Bound S of the speed of any element during a flow step (module docs) [m/s].
    pub(super) fn speed_bound(&self) -> f64 {
        let mut s = 0.0f64;
        for b in self
            .logs
            .bodies
            .iter()
            .filter(|b| b.state != LogState::Passed)
        {
            let t = b.twist;
            s = s.max(norm(t.vx, t.vy) + t.omega.abs() * b.r_max);
            for f in &self.samples.fluid_cur[b.first as usize..(b.first + b.n) as usize] {
                if f.inside {
                    s = s.max(1.25 * norm(f.u, f.v));
                }
            }
        }
        2.0 * s
    }

    /// Blocks a flow step is cut into, each split anew (module docs): as many as make the
    /// reach `S dt_block` at most `dem.split_reach_diameters` element diameters, at most
    /// [`MAX_BLOCKS`]; one with local steps off.
    pub(crate) fn blocks_for_step(&self, dt_flow: f64) -> usize {
        if !self.setup.params.local_steps {
            return 1;
        }
        let b = (self.speed_bound() * dt_flow
            / (self.setup.params.split_reach_diameters * self.setup.d_max))
            .ceil();
        if b.is_finite() {
            (b as usize).clamp(1, MAX_BLOCKS)
        } else {
            1
        }
    }

    /// Splits the live logs for the block `[time_s, time_s + dt_flow]` of a flow step (module docs): sets
    /// each log's `free` mark and returns the counts. With local steps off, every mark is
    /// cleared.
    pub(crate) fn split_for_step(&mut self, dt_flow: f64) -> Split {
        let n = self.logs.bodies.len();
        let live = |b: &Body| b.state != LogState::Passed;
        let t0 = self.run.time_s;
        let supply_due = self
            .run
            .supplies
            .iter()
            .any(|s| s.may_place_by(t0 + dt_flow));
        let mut split = Split {
            supply_due,
            ..Default::default()
        };
        let mut asleep: Vec<bool> = self.logs.bscratch.iter().map(|sc| sc.asleep).collect();
        let n_live = self.logs.bodies.iter().filter(|b| live(b)).count();
        if !self.setup.params.local_steps || n_live == 0 {
            self.mark_free(&vec![false; n]);
            self.wake_near_awake(dt_flow, &mut asleep);
            split.asleep = asleep.iter().filter(|a| **a).count();
            split.contact = n_live - split.asleep;
            return split;
        }
        let s_any = self.speed_bound();
        // per log: centre velocity, and the bound W (module docs) of how far any element may
        // depart from the centre's straight line, per second of the block, if the log touches
        // nothing; the bound S of any element's speed whatever happens
        let p = &self.setup.params;
        let g = p.gravity;
        let a_forces =
            0.1 * g * (p.forces.surface_slope as u8 + p.forces.fluid_acceleration as u8) as f64;
        let mut vel = vec![[0.0f64; 2]; n];
        let mut w_free = vec![0.0f64; n];
        for (k, b) in self.logs.bodies.iter().enumerate().filter(|(_, b)| live(b)) {
            let t = b.twist;
            vel[k] = [t.vx, t.vy];
            let shape = &self.setup.shapes[b.class as usize];
            let spin = t.omega.abs() * b.r_max;
            let (mut slip, mut u_max, mut shallow) =
                (0.0f64, 0.0f64, b.state == LogState::Grounded);
            let els = b.first as usize..(b.first + b.n) as usize;
            for (f, kin) in self.samples.fluid_cur[els.clone()]
                .iter()
                .zip(&self.elements.kin[els])
            {
                if f.inside {
                    slip = slip.max(norm(f.u - kin.ux, f.v - kin.uy));
                    u_max = u_max.max(norm(f.u, f.v));
                }
                shallow |= !(f.inside && f.h > shape.draft_m + SHALLOW_MARGIN_M);
            }
            // the slip the log may meet: its own, a tenth of the water's speed for the water
            // it moves into and the surface offset of bends, and 0.02 m/s
            let w = slip + 0.1 * u_max + 0.02;
            let a_bed = if shallow { p.bed_friction * g } else { 0.0 };
            let a_el = shape.drag_factor * w * w / shape.element_mass + a_bed + a_forces;
            // a force at one element moves an element at r_max by (1/M + r_max^2/I) F
            let amp = if shape.inertia > 0.0 {
                1.0 + shape.body_mass * b.r_max * b.r_max / shape.inertia
            } else {
                1.0
            };
            w_free[k] = spin + 0.5 * amp * a_el * dt_flow + 0.02;
        }
        if !(s_any.is_finite() && w_free.iter().all(|w| w.is_finite())) {
            self.mark_free(&vec![false; n]);
            for k in 0..n {
                if asleep[k] {
                    self.wake_island(self.logs.bscratch[k].island);
                }
            }
            split.contact = n_live;
            return split;
        }
        let skin = self.setup.params.split_margin_diameters * self.setup.d_max;
        // supply regions that may receive a log during the step, enlarged by the largest log
        let mut supply_boxes: Vec<([f64; 2], [f64; 2])> = vec![];
        if supply_due {
            let grow = self
                .setup
                .shapes
                .iter()
                .map(|s| {
                    s.offsets
                        .iter()
                        .map(|o| o[0].hypot(o[1]))
                        .fold(0.0, f64::max)
                        + s.diameter_m
                })
                .fold(0.0, f64::max)
                + 2.0 * s_any * dt_flow
                + skin;
            for s in self
                .run
                .supplies
                .iter()
                .filter(|s| s.may_place_by(t0 + dt_flow))
            {
                let (lo, hi) = s.region_bbox();
                supply_boxes.push(([lo[0] - grow, lo[1] - grow], [hi[0] + grow, hi[1] + grow]));
            }
        }
        let caps: Vec<Option<Capsule>> = (0..n)
            .map(|k| live(&self.logs.bodies[k]).then(|| self.capsule(k)))
            .collect();
        let covers: Vec<Vec<Segment>> = (0..n)
            .map(|k| caps[k].map_or(vec![], |c| self.cover(k, &c)))
            .collect();
        // static obstacles, walls and supplies: a log that may reach one takes the sub-steps.
        // A log that stays free touches nothing, so its elements move at most
        // (|v| + W) dt_flow (the pairs' rule below); one that does not takes the sub-steps
        // anyway. Supplies may place a log anywhere near: S.
        let reach_supply = s_any * dt_flow + skin;
        let mut free = vec![false; n];
        let mut items = vec![];
        for k in 0..n {
            let Some(c) = caps[k] else { continue };
            let reach_static = (norm(vel[k][0], vel[k][1]) + w_free[k]) * dt_flow + skin;
            let grown = |r: f64| ([c.lo[0] - r, c.lo[1] - r], [c.hi[0] + r, c.hi[1] + r]);
            let (lo, hi) = grown(reach_supply);
            let overlaps = |(slo, shi): &([f64; 2], [f64; 2])| {
                lo[0] <= shi[0] && slo[0] <= hi[0] && lo[1] <= shi[1] && slo[1] <= hi[1]
            };
            let (slo, shi) = grown(reach_static);
            let near = (self.setup.static_grid.may_touch_box(slo, shi)
                && (!self.setup.params.split_exact_static
                    || self.cover_near_static(&covers[k], reach_static, &mut items)))
                || supply_boxes.iter().any(overlaps);
            if asleep[k] && supply_boxes.iter().any(overlaps) {
                // a log may land on the island
                self.wake_island(self.logs.bscratch[k].island);
                asleep = self.logs.bscratch.iter().map(|sc| sc.asleep).collect();
            }
            free[k] = !near && !asleep[k];
        }

        // pairs of live logs that may come within reach of each other (sweep along x), with
        // their gap and relative velocity
        let w_max = w_free.iter().copied().fold(0.0, f64::max);
        let reach_max = 2.0 * (s_any + w_max) * dt_flow + skin;
        let mut order: Vec<usize> = (0..n).filter(|&k| caps[k].is_some()).collect();
        order.sort_by(|&a, &b| {
            let (ca, cb) = (caps[a].unwrap(), caps[b].unwrap());
            ca.lo[0].total_cmp(&cb.lo[0]).then(a.cmp(&b))
        });
        let mut near: Vec<(usize, usize, f64)> = vec![];
        for (p, &i) in order.iter().enumerate() {
            let ci = caps[i].unwrap();
            for &j in &order[p + 1..] {
                let cj = caps[j].unwrap();
                if cj.lo[0] > ci.hi[0] + reach_max {
                    break;
                }
                if cj.lo[1] > ci.hi[1] + reach_max || ci.lo[1] > cj.hi[1] + reach_max {
                    continue;
                }
                let gap = segment_distance2(ci.a, ci.b, cj.a, cj.b).sqrt() - ci.r - cj.r;
                if gap > reach_max {
                    continue;
                }
                // closer than the reach by the capsules: measure on the covers
                let gap = cover_gap(&covers[i], &covers[j]);
                if !(gap > reach_max) {
                    near.push((i, j, gap));
                }
            }
        }
        // a pair of free logs moves apart by at most |v_i − v_j| dt + (W_i + W_j) dt; a log
        // that takes the sub-steps may move anywhere within S dt. Logs that cannot stay
        // free make their neighbours' reach larger: repeat until nothing changes.
        loop {
            let mut changed = false;
            for &(i, j, gap) in &near {
                if asleep[i] || asleep[j] {
                    if asleep[i] && asleep[j] {
                        continue;
                    }
                    // an awake log that may reach a sleeping island wakes it: the island's
                    // logs take the contact sub-steps from this block on; a slow one
                    // (`sleep_calm_logs`) takes them against the island, which holds it
                    let (a, o) = if asleep[i] { (i, j) } else { (j, i) };
                    let wo = if free[o] { w_free[o] } else { s_any };
                    let reach = (norm(vel[o][0], vel[o][1]) + wo) * dt_flow + skin;
                    if !(gap > reach) {
                        if self.presses_without_waking(o) {
                            changed |= free[o];
                            free[o] = false;
                        } else {
                            self.wake_island(self.logs.bscratch[a].island);
                            for (k, sc) in self.logs.bscratch.iter().enumerate() {
                                asleep[k] = sc.asleep;
                            }
                            changed = true;
                        }
                    }
                    continue;
                }
                if !free[i] && !free[j] {
                    continue;
                }
                let dv = norm(vel[i][0] - vel[j][0], vel[i][1] - vel[j][1]);
                let wi = if free[i] { w_free[i] } else { s_any };
                let wj = if free[j] { w_free[j] } else { s_any };
                let reach = (dv + wi + wj) * dt_flow + skin;
                if !(gap > reach) {
                    changed |= free[i] || free[j];
                    free[i] = false;
                    free[j] = false;
                }
            }
            if !changed {
                break;
            }
        }
        // the long steps: no free log moves more than free_step_m per step, and none is
        // longer than free_step_drag_time of the shortest drag time m/β of a free element
        let mut s_free = 0.0f64;
        let mut inv_tau = 0.0f64;
        for k in (0..n).filter(|&k| free[k]) {
            let b = &self.logs.bodies[k];
            let t = b.twist;
            s_free = s_free.max(norm(t.vx, t.vy) + w_free[k]);
            let shape = &self.setup.shapes[b.class as usize];
            let els = b.first as usize..(b.first + b.n) as usize;
            for (f, kin) in self.samples.fluid_cur[els.clone()]
                .iter()
                .zip(&self.elements.kin[els])
            {
                if f.inside {
                    let w = norm(f.u - kin.ux, f.v - kin.uy);
                    inv_tau = inv_tau.max(shape.drag_factor * w / shape.element_mass);
                }
            }
        }
        self.mark_free(&free);
        for (k, f) in free.iter().enumerate() {
            if *f {
                split.free += 1;
            } else if asleep[k] {
                split.asleep += 1;
            } else if caps[k].is_some() {
                split.contact += 1;
            }
        }
        if split.free > 0 {
            let m = (s_free * dt_flow / self.setup.params.free_step_m)
                .max(inv_tau * dt_flow / self.setup.params.free_step_drag_time)
                .ceil();
            split.free_steps = if m.is_finite() {
                m.clamp(1.0, 1e6) as usize
            } else {
                1
            };
        }
        split
    }

    /// Sets each log's `free` mark. A log that was free is not in the neighbour list
    /// (`pipeline`): when one stops being free the list is marked stale.
    fn mark_free(&mut self, free: &[bool]) {
        for (sc, &f) in self.logs.bscratch.iter_mut().zip(free) {
            if sc.free && !f {
                self.contacts.nbr.stale = true;
            }
            sc.free = f;
        }
    }

    /// Makes the next-sub-step fluid buffer of every log that sits out the coming pass
    /// equal to its current one, so that the swap at the end of each sub-step leaves it as
    /// it is (a log that a pass skips writes neither buffer).
    pub(crate) fn sync_skipped(&mut self, mode: PassMode) {
        for (b, sc) in self.logs.bodies.iter().zip(self.logs.bscratch.iter()) {
            if mode.skips(sc) {
                let r = b.first as usize..(b.first + b.n) as usize;
                self.samples.fluid_next[r.clone()].copy_from_slice(&self.samples.fluid_cur[r]);
            }
        }
    }
}
