//! The contact forces on one element (eqs. 3–5): the sum of its pairs' forces, and the
//! contacts with obstacles (piers, trees) and walls (banks) with their tangential springs.
use super::{History, OBSTACLE_ID, WALL_ID};
use crate::dem::obstacles::STATIC_WALL;
use crate::dem::params::ContactMass;
use crate::dem::pipeline::{PassStats, Shared};
use crate::dem::state::{ElemKin, PartnerConst};
use crate::dem::FluidField;

/// Contact forces on an element at the start of the sub-step: its pairs' forces (the pairs
/// `own_pairs` it lists, then the pairs `mirrored` its partners list, those with the sign
/// reversed, in list order), then the obstacles and walls `items` that may touch it, in
/// the static grid's order (history in `hist`). Returns (total force, obstacle/wall part).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn element_contacts(
    own_pairs: std::ops::Range<u32>,
    mirrored: std::ops::Range<u32>,
    me: &ElemKin,
    own: &PartnerConst,
    items: &[u32],
    damping: bool,
    damp_scale: f64,
    sh: &Shared<'_, impl FluidField>,
    hist_n: &mut u8,
    hist: &mut History,
    stats: &mut PassStats,
) -> ([f64; 2], [f64; 2], f64) {
    if own_pairs.is_empty() && mirrored.is_empty() && items.is_empty() && *hist_n == 0 {
        // nothing to sum (a free log's long step away from piers, trees and banks; the
        // contact passes skip their lone elements before this)
        return ([0.0, 0.0], [0.0, 0.0], 0.0);
    }
    // with `damping`: Σ w √m* of its contacts, w = 2 for a pair (the partner moves too), 1
    // against a pier, a tree or a bank (`dem.bounded_damping`, `pipeline`); its pairs' part
    // summed beside their forces, own pairs then mirrored ones
    let (mut fx, mut fy) = (0.0f64, 0.0f64);
    let (mut d_own, mut d_mirrored) = (0.0f64, 0.0f64);
    let own_pairs = own_pairs.start as usize..own_pairs.end as usize;
    for (f, d) in sh.force[own_pairs.clone()].iter().zip(&sh.damp[own_pairs]) {
        fx += f[0];
        fy += f[1];
        d_own += d;
    }
    let mirrored = &sh.mirror[mirrored.start as usize..mirrored.end as usize];
    for &k in mirrored {
        let f = &sh.force[k as usize];
        fx -= f[0];
        fy -= f[1];
        d_mirrored += sh.damp[k as usize];
    }
    let sqrt_m = if damping {
        2.0 * (d_own + d_mirrored)
    } else {
        0.0
    };
    if items.is_empty() && *hist_n == 0 {
        return ([fx, fy], [0.0, 0.0], sqrt_m);
    }
    let ([bx, by], s) = static_contacts(items, me, own, damp_scale, sh, hist_n, hist, stats);
    let s = if damping { s } else { 0.0 };
    ([fx + bx, fy + by], [bx, by], sqrt_m + s)
}

/// The obstacle and wall part of [`element_contacts`]: the force of the `items` touching
/// the element, with the tangential springs of its history (rebuilt in the order found).
/// Few elements get here: kept out of line so that the hot loop over the elements stays
/// small (fewer spilled registers).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn static_contacts(
    items: &[u32],
    me: &ElemKin,
    own: &PartnerConst,
    damp_scale: f64,
    sh: &Shared<'_, impl FluidField>,
    hist_n: &mut u8,
    hist: &mut History,
    stats: &mut PassStats,
) -> ([f64; 2], f64) {
    let law = sh.law;
    let dt = sh.dt;
    let a_self = |nx: f64, ny: f64| -> f64 {
        let c = me.ox * ny - me.oy * nx;
        own.inv_mb + c * c * own.inv_ib
    };
    let (mut bx, mut by) = (0.0f64, 0.0f64);
    let mut sum_sqrt_m = 0.0f64;
    let n_old = *hist_n as usize;
    // the old history is read in place; the new one is built here and written back at the end
    let mut np = [0u32; super::HISTORY_CAP];
    let mut ns = [0.0f64; super::HISTORY_CAP];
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
            ContactMass::Element => own.m_el.sqrt(),
            ContactMass::Body => 1.0 / a_self(nx, ny).sqrt(),
        };
        let cf = law.force_sqrt_m(
            t.overlap,
            vn,
            vt,
            sqrt_m * damp_scale,
            hist.spring_of(n_old, pid),
            dt,
        );
        sum_sqrt_m += sqrt_m;
        bx += -cf.f_n * nx + cf.f_s * ny;
        by += -cf.f_n * ny - cf.f_s * nx;
        if nn < super::HISTORY_CAP {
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
    ([bx, by], sum_sqrt_m)
}
