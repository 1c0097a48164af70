//! Drag of the water on the elements (eqs. 1–2) and the reaction handed back to the flow
//! (the first term of eqs. 19–20).
//!
//! **Semi-implicit.** Explicit drag `F = c|w|w` (c = ½ρC_D A₂d², w = u − u_p) is unstable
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
//! **Beyond eqs. 1–2** ([`LogForces`], each a switch; the paper has none of them). With the
//! water's forcing in the element's cell ([`CellForcing`], from the frozen flow):
//! * *surface slope* (Froude–Krylov): `F = −ρ g V_sub ∇η`, with `V_sub` the element's
//!   submerged volume (`σ/ρ · A₃d³` afloat). The pressure gradient that drives the water
//!   acts on the water the log displaces; the log is not held back by the bed shear that
//!   balances it in the water, so on a slope S it runs faster than the water, by
//!   `√(σ g A₃d³ S / c)` with `c` the drag factor of its direction of motion.
//! * *fluid acceleration*: `F = C_M ρ A₃d³ Du/Dt`, the part of the added-mass force that
//!   the water's own acceleration gives (the other part, `−C_M ρ A₃d³ du_p/dt`, is the added
//!   mass in the element mass). Taken with the same volume as the added mass of the element
//!   mass, so that with the surface slope a floating log in a frictionless accelerating
//!   flow (`Du/Dt = −g∇η`) accelerates exactly with the water: Morison's `ρV(1 + C_M) Du/Dt`
//!   for a body of the water's density. Grounded elements take it in proportion to their
//!   submerged volume.
//! * *normal/axial drag* ([`DragModel::NormalAxial`]): with `t` the element's chain axis and
//!   `w = w_a t + w_n`, `F = c|w_n| w_n + r c|w_a| w_a t`. Semi-implicitly: `β = max(c|w_n|,
//!   r c|w_a|)` is implicit as before, and the difference in each direction explicit,
//!   `F = β (u − u_p') − (β − β_n) w_n − (β − β_a) w_a t` with `w` of the start of the
//!   sub-step. Each direction then relaxes by `(m + dt(β − β_x))/(m + dt β) ∈ (0, 1]` per
//!   step: as unconditionally stable as the isotropic drag, and without overshoot.
//! * *surface velocity*: a floating element (depth at least its draft) sees the
//!   depth-averaged velocity plus the cell's surface offset (the helical flow of bends).
//!
//! Every one of them is booked into the reaction with the drag, in the element's cell: the
//! water loses exactly what the logs gain.
use super::log::LogShape;
use super::params::{DragModel, LogForces};
use super::state::{ElemFluid, ElemKin};
use super::{CellForcing, FluidField};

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

/// Books the drag impulse of the sub-step of one element (module docs), `J = dt β (u − u_p*)`
/// with the element velocity `u_p*` of the post-solve body velocity `q_star` at the element's
/// offset in `kin`, in the cell of its sample `f`. Returns false if it had to be merged into
/// the last slot of `react`.
#[inline(always)]
pub(crate) fn book_drag_impulse(
    drag: &mut ElemDrag,
    f: &ElemFluid,
    kin: &ElemKin,
    q_star: [f64; 3],
    dt: f64,
    react: &mut ReactionAcc,
) -> bool {
    let old = kin;
    let beta = drag.beta;
    if beta > 0.0 {
        let ux = q_star[0] - q_star[2] * old.oy;
        let uy = q_star[1] + q_star[2] * old.ox;
        return drag.add(
            f.cell as usize,
            dt * beta * (f.u - ux),
            dt * beta * (f.v - uy),
            react,
        );
    }
    true
}

/// [`book_drag_impulse`] with the forces of [`LogForces`]: the drag towards the water
/// velocity `uf` the element saw, plus the explicit force `f_ex` \[N\] of the sub-step
/// ([`element_water`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn book_fluid_impulse(
    drag: &mut ElemDrag,
    f: &ElemFluid,
    uf: [f64; 2],
    f_ex: [f64; 2],
    kin: &ElemKin,
    q_star: [f64; 3],
    dt: f64,
    react: &mut ReactionAcc,
) -> bool {
    let (ux, uy) = (
        q_star[0] - q_star[2] * kin.oy,
        q_star[1] + q_star[2] * kin.ox,
    );
    let j = [
        dt * (drag.beta * (uf[0] - ux) + f_ex[0]),
        dt * (drag.beta * (uf[1] - uy) + f_ex[1]),
    ];
    j == [0.0, 0.0] || drag.add(f.cell as usize, j[0], j[1], react)
}

/// At the end of a flow step: adds every element's drag impulses to `reaction[cell]`, in
/// element order then time order, and clears them. Returns their sum [N s] and the number of
/// running sums that had to be merged, or (element, cell) of a cell outside `reaction`.
pub(crate) fn hand_back_reaction(
    react: &mut [ReactionAcc],
    drag: &mut [ElemDrag],
    reaction: &mut [[f64; 2]],
) -> Result<([f64; 2], usize), (usize, usize)> {
    let mut sum = [0.0, 0.0];
    let mut merged = 0;
    let n_cells = reaction.len();
    for (e, acc) in react.iter_mut().enumerate() {
        if !drag[e].flush(acc) {
            merged += 1;
        }
        for &(c, imp) in &acc.slot[..acc.n as usize] {
            if c >= n_cells {
                return Err((e, c));
            }
            reaction[c][0] += imp[0];
            reaction[c][1] += imp[1];
            sum[0] += imp[0];
            sum[1] += imp[1];
        }
        *acc = ReactionAcc::default();
    }
    Ok((sum, merged))
}

/// The water on one element with the forces of [`LogForces`] on: the implicit drag
/// coefficient β [kg/s], the velocity of the water the element sees [m/s] and the explicit
/// force of the sub-step \[N\] (surface slope, fluid acceleration, the explicit part of
/// normal/axial drag; module docs). `axis` is the element's chain axis in the world frame
/// (zero: isotropic). Outside, below the dry depth or NaN: nothing.
#[inline(always)]
pub(crate) fn element_water(
    shape: &LogShape,
    fl: &ElemFluid,
    kin: &ElemKin,
    axis: [f64; 2],
    forcing: &CellForcing,
    forces: &LogForces,
    dry: f64,
) -> (f64, [f64; 2], [f64; 2]) {
    if !wet(fl, dry) {
        return (0.0, [fl.u, fl.v], [0.0, 0.0]);
    }
    let afloat = fl.h >= shape.draft_m;
    let mut uf = [fl.u, fl.v];
    if forces.surface_velocity && afloat {
        uf[0] += forcing.surface_offset[0];
        uf[1] += forcing.surface_offset[1];
    }
    let (wx, wy) = (uf[0] - kin.ux, uf[1] - kin.uy);
    let c = shape.drag_factor * shape.drag_depth_factor(fl.h);
    let mut f = [0.0, 0.0];
    let beta = match forces.drag {
        DragModel::NormalAxial { axial_ratio } if axis != [0.0, 0.0] => {
            let wa = wx * axis[0] + wy * axis[1];
            let (wnx, wny) = (wx - wa * axis[0], wy - wa * axis[1]);
            let beta_n = c * (wnx * wnx + wny * wny).sqrt();
            let beta_a = axial_ratio * c * wa.abs();
            let beta = beta_n.max(beta_a);
            let (dn, da) = (beta - beta_n, (beta - beta_a) * wa);
            f[0] -= dn * wnx + da * axis[0];
            f[1] -= dn * wny + da * axis[1];
            beta
        }
        _ => c * (wx * wx + wy * wy).sqrt(),
    };
    let v_sub = shape.submerged_volume(fl.h);
    if forces.surface_slope {
        let k = shape.rho * shape.gravity * v_sub;
        f[0] -= k * forcing.grad_level[0];
        f[1] -= k * forcing.grad_level[1];
    }
    if forces.fluid_acceleration {
        let v_float = shape.element_volume * shape.wood_density / shape.rho;
        let k = shape.added_mass() * (v_sub / v_float).min(1.0);
        f[0] += k * forcing.accel[0];
        f[1] += k * forcing.accel[1];
    }
    (beta, uf, f)
}

/// [`element_water`] of element `i` of a log (shape axis rotated by the log's `cos`, `sin`),
/// with the forcing of its cell.
#[inline(always)]
pub(crate) fn log_element_water(
    shape: &LogShape,
    i: usize,
    cs: [f64; 2],
    fl: &ElemFluid,
    kin: &ElemKin,
    fluid: &impl FluidField,
    forces: &LogForces,
    dry: f64,
) -> (f64, [f64; 2], [f64; 2]) {
    let a = shape.axes[i];
    let axis = [cs[0] * a[0] - cs[1] * a[1], cs[1] * a[0] + cs[0] * a[1]];
    let forcing = if forces.needs_forcing() && fl.inside {
        fluid.forcing(fl.cell as usize)
    } else {
        CellForcing::ZERO
    };
    element_water(shape, fl, kin, axis, &forcing, forces, dry)
}

#[inline(always)]
pub(crate) fn drag_beta(shape: &LogShape, fl: &ElemFluid, kin: &ElemKin, dry: f64) -> f64 {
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
pub(crate) fn wet(f: &ElemFluid, dry: f64) -> bool {
    f.inside && f.h >= dry
}
