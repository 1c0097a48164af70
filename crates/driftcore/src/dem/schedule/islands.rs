//! Sleeping islands: a contact island whose logs have all stayed slow for a while sleeps — no
//! sub-steps, its contact springs held, the drag of the water on it handed to the flow once
//! per flow step — and wakes as a whole when an awake log may reach it, the water at its
//! elements changes, a supply may land on it or it is moved (rapier's island manager).
use super::local_steps::{norm, segment_distance2, Capsule};
use crate::dem::state::{LogState, Twist};
use crate::dem::system::{DemSystem, NEIGHBOUR_SKIN};
use crate::dem::FluidField;

impl DemSystem {
    /// Wakes every log of island `id`: it takes steps again, at rest, with its contact
    /// springs as they were held.
    pub(crate) fn wake_island(&mut self, id: u32) {
        for (k, sc) in self.logs.bscratch.iter_mut().enumerate() {
            if sc.asleep && sc.island == id {
                sc.asleep = false;
                self.contacts.nbr.held_stale = true;
                // it may move before it sleeps again: its pairs are found afresh
                if let Some(was) = self.contacts.nbr.asleep_at_build.get_mut(k) {
                    *was = false;
                }
                sc.calm_s = 0.0;
            }
        }
    }

    /// Whether awake log `k` takes its contact sub-steps against a sleeping island it may
    /// reach instead of waking it: with `sleep_calm_logs`, a log slower than
    /// `wake_speed_ms` (it presses on the island's elements as on fixed ones, and the island
    /// holds the push).
    pub(super) fn presses_without_waking(&self, k: usize) -> bool {
        let p = &self.setup.params;
        let b = &self.logs.bodies[k];
        let t = b.twist;
        p.sleep_calm_logs && t.vx.hypot(t.vy) + t.omega.abs() * b.r_max < p.wake_speed_ms
    }

    /// With local steps off: a sleeping island that a log may reach within `dt` (any log
    /// moves at most `S dt`) wakes, unless the log is slow enough to press on it
    /// ([`DemSystem::presses_without_waking`]). `asleep` is updated.
    pub(super) fn wake_near_awake(&mut self, dt: f64, asleep: &mut [bool]) {
        if !asleep.iter().any(|a| *a) {
            return;
        }
        let reach = self.speed_bound() * dt + NEIGHBOUR_SKIN * self.setup.d_max;
        let n = self.logs.bodies.len();
        let caps: Vec<Option<Capsule>> = (0..n)
            .map(|k| (self.logs.bodies[k].state != LogState::Passed).then(|| self.capsule(k)))
            .collect();
        for a in 0..n {
            if !asleep[a] {
                continue;
            }
            let ca = caps[a].unwrap();
            let hit = (0..n).any(|o| {
                caps[o].is_some_and(|co| {
                    !asleep[o]
                        && !self.presses_without_waking(o)
                        && segment_distance2(ca.a, ca.b, co.a, co.b).sqrt() - ca.r - co.r <= reach
                })
            });
            if hit {
                self.wake_island(self.logs.bscratch[a].island);
                for (k, sc) in self.logs.bscratch.iter().enumerate() {
                    asleep[k] = sc.asleep;
                }
            }
        }
    }

    /// Once per flow step, before it is split (module docs): the fluid at the elements of
    /// sleeping logs is sampled anew, and an island where the water changed by more than
    /// `wake_flow_change` (or an element left the water) wakes; then the calm time of every
    /// awake log is updated, and each contact island held by an obstacle, a wall or the bed
    /// whose logs have all been calm for `sleep_after_s` falls asleep (velocities zeroed).
    pub(crate) fn update_islands(&mut self, dt_flow: f64, fluid: &impl FluidField) {
        if !self.setup.params.sleep {
            return;
        }
        let n = self.logs.bodies.len();
        let tol = self.setup.params.wake_flow_change;
        let dry = self.setup.params.dry_depth;
        let mut wake = vec![];
        for k in 0..n {
            if !self.logs.bscratch[k].asleep {
                continue;
            }
            let b = self.logs.bodies[k];
            let mut changed = false;
            for e in b.first as usize..(b.first + b.n) as usize {
                let f = self.samples.fluid_cur[e].resample(
                    fluid,
                    self.elements.kin[e].x,
                    self.elements.kin[e].y,
                );
                let f0 = self.samples.fluid_at_sleep[e];
                changed |= !f.inside
                    || !norm(f.u - f0.u, f.v - f0.v).le(&(tol * norm(f0.u, f0.v).max(0.1)))
                    || !(f.h - f0.h).abs().le(&(tol * f0.h.max(0.01)))
                    || (f.h >= dry) != (f0.h >= dry);
                self.samples.fluid_cur[e] = f;
                self.samples.fluid_next[e] = f;
            }
            if changed {
                wake.push(self.logs.bscratch[k].island);
            }
        }
        for id in wake {
            self.wake_island(id);
        }
        let v_rest = self.setup.params.sleep_speed_ms;
        for (b, sc) in self.logs.bodies.iter().zip(self.logs.bscratch.iter_mut()) {
            if sc.asleep || b.state == LogState::Passed {
                continue;
            }
            let t = b.twist;
            let speed = norm(t.vx, t.vy) + t.omega.abs() * b.r_max;
            sc.calm_s = if speed < v_rest {
                sc.calm_s + dt_flow
            } else {
                0.0
            };
        }
        // the clusters that may sleep: whole contact clusters, or (`sleep_calm_logs`) the
        // calm logs linked through calm logs, each held by a sleeping island it touches
        let after = self.setup.params.sleep_after_s;
        let (cl, held_by) = if self.setup.params.sleep_calm_logs {
            let bsc = &self.logs.bscratch;
            self.clusters_where(
                |k| !bsc[k].asleep && !bsc[k].free && bsc[k].calm_s >= after,
                |k| bsc[k].asleep.then_some(bsc[k].island),
            )
        } else {
            (self.contact_clusters(), vec![])
        };
        let n_cl = cl.size.len();
        // per cluster: every member awake and calm long enough, and whether all are grounded
        let mut ready = vec![true; n_cl];
        let mut grounded = vec![true; n_cl];
        for k in 0..n {
            let c = cl.cluster_of[k];
            if c == usize::MAX {
                continue;
            }
            let sc = &self.logs.bscratch[k];
            ready[c] &= !sc.asleep && !sc.free && sc.calm_s >= after;
            grounded[c] &= self.logs.bodies[k].state == LogState::Grounded;
        }
        let mut island_of = vec![u32::MAX; n_cl];
        for k in 0..n {
            let c = cl.cluster_of[k];
            if c == usize::MAX {
                continue;
            }
            let by_island = held_by.get(c).copied().unwrap_or(u32::MAX);
            let held = cl.touches_obstacle[c] || cl.touches_wall[c] || by_island != u32::MAX;
            if !(ready[c] && (held || grounded[c])) {
                continue;
            }
            if island_of[c] == u32::MAX {
                // calm logs held by a sleeping island join it: they wake with it
                island_of[c] = if by_island != u32::MAX {
                    by_island
                } else {
                    k as u32
                };
            }
            let sc = &mut self.logs.bscratch[k];
            sc.asleep = true;
            self.contacts.nbr.held_stale = true;
            sc.island = island_of[c];
            sc.held_by_bed = !held;
            let b = &mut self.logs.bodies[k];
            b.twist = Twist::default();
            for e in b.first as usize..(b.first + b.n) as usize {
                self.elements.kin[e].ux = 0.0;
                self.elements.kin[e].uy = 0.0;
                self.samples.fluid_at_sleep[e] = self.samples.fluid_cur[e];
                self.samples.fluid_next[e] = self.samples.fluid_cur[e];
            }
        }
    }

    /// The drag of the water on sleeping logs over `dt` \[s\] (at rest: `β u` at each
    /// element), handed to the flow like any drag impulse and booked as held by the
    /// island's obstacles, walls or bed. Returns the reaction slots that overflowed.
    pub(crate) fn sleeping_drag(&mut self, dt: f64, fluid: &impl FluidField) -> usize {
        let dry = self.setup.params.dry_depth;
        let mut overflow = 0;
        for k in 0..self.logs.bodies.len() {
            let sc = self.logs.bscratch[k];
            if !sc.asleep {
                continue;
            }
            let b = self.logs.bodies[k];
            let shape = &self.setup.shapes[b.class as usize];
            let mut held = [0.0f64; 2];
            let forces = self.setup.params.forces;
            for e in b.first as usize..(b.first + b.n) as usize {
                let fl = &self.samples.fluid_cur[e];
                let kin = &self.elements.kin[e];
                let (beta, (ix, iy)) = if forces.any() {
                    // the forces beyond eqs. 1–2 on the log at rest (`drag`)
                    let (beta, uf, f) = crate::dem::drag::log_element_water(
                        shape,
                        e - b.first as usize,
                        [sc.cos, sc.sin],
                        fl,
                        kin,
                        fluid,
                        &forces,
                        dry,
                    );
                    (
                        beta,
                        (dt * (beta * uf[0] + f[0]), dt * (beta * uf[1] + f[1])),
                    )
                } else {
                    let beta = crate::dem::drag::drag_beta(shape, fl, kin, dry);
                    (beta, (dt * beta * fl.u, dt * beta * fl.v))
                };
                if beta > 0.0 || (ix, iy) != (0.0, 0.0) {
                    if !self.reaction.drag[e].add(
                        fl.cell as usize,
                        ix,
                        iy,
                        &mut self.reaction.react[e],
                    ) {
                        overflow += 1;
                    }
                    held[0] -= ix;
                    held[1] -= iy;
                }
            }
            let out = &mut self.logs.bscratch[k];
            let acc = if sc.held_by_bed {
                &mut out.bed_impulse
            } else {
                &mut out.boundary_impulse
            };
            acc[0] += held[0];
            acc[1] += held[1];
        }
        overflow
    }
}
