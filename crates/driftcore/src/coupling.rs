//! Two-way coupling of the flow and the driftwood (eqs. 1–2 and 18–20): the only module that
//! knows both `flow` and `dem`.
//!
//! - Flow → logs: [`FlowField`] shows the DEM the water at any point: the containing cell
//!   (located from the element's last cell), its depth and bed, and the velocity interpolated
//!   bilinearly between the four surrounding cell centres, leaving out dry cells.
//! - Logs → flow: during a flow step the DEM sums, per cell, the drag impulse the water gave
//!   the elements in it; the flow loses exactly that momentum (eqs. 19–20, first term, as an
//!   impulse: F_x dt A_f / ρ summed over the elements of the cell), so water and logs exchange
//!   equal and opposite momentum to round-off. Impulse falling on a dry cell cannot be taken
//!   from water; it is kept in `rejected_impulse` so the budget stays closed.
//! - Order within a step: the DEM sub-steps run with the flow frozen at the start of the step
//!   (the paper's procedure (b)), then the flow step (c), then the reaction is applied.
//! - The frozen flow is packed once per flow step into a per-cell table (velocity and dry
//!   mask folded together, depth) that [`FrozenFlow`] reads at every element and sub-step,
//!   searching from the element's last cell and local coordinates; it gives the samples of
//!   [`FlowField`] up to round-off in the local coordinates, and with them the room around
//!   each point within which it stays in the same cell (`FluidField::sample_room`: the DEM
//!   reuses a sample there, `dem.resample_cells`).
mod forcing;
pub use forcing::WaterForcing;

use crate::dem::{
    CellForcing, DemSystem, DemTimings, FluidField, FluidSample, LogState, SampleHint, StepReport,
};
use crate::diagnostics::{TrappedRule, Trapping};
use crate::error::Result;
use crate::flow::sources::apply_impulses;
use crate::flow::FlowState;
#[cfg(test)]
use crate::grid::locate::interpolate_cells;
use crate::grid::locate::{
    eval_quadrant_form, interpolate_masked_pair, quadrant_forms, LOCATE_BATCH,
};
use crate::grid::Grid;
use crate::output_layout::LogSlots;
use std::time::Instant;

/// The flow as the DEM sees it, sampled point by point: the reference the tests hold
/// [`FrozenFlow`] to.
#[cfg(test)]
pub(crate) struct FlowField<'a> {
    pub grid: &'a Grid,
    pub depth: &'a [f64],
    pub u: &'a [f64],
    pub v: &'a [f64],
    pub dry_depth: f64,
}

#[cfg(test)]
impl FluidField for FlowField<'_> {
    fn sample(&self, x: f64, y: f64, hint: usize) -> Option<FluidSample> {
        let (c, a, b) = self.grid.locate(x, y, hint)?;
        let wet = |k: usize| self.depth[k] > self.dry_depth;
        let u = interpolate_cells(self.grid, c, a, b, self.u, wet).unwrap_or(0.0);
        let v = interpolate_cells(self.grid, c, a, b, self.v, wet).unwrap_or(0.0);
        Some(FluidSample {
            u,
            v,
            depth: self.depth[c],
            bed: self.grid.z_bed[c],
            cell: c,
        })
    }

    fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }
}

/// One cell of the frozen flow: `[m u, m v, m, h]` with m = 1 on a wet cell (depth above the
/// dry depth) and 0 on a dry one, u and v the cell's velocity (0 when dry), h its depth.
pub(crate) type CellFlow = [f64; 4];

/// Packs the flow into `table` (one [`CellFlow`] per cell).
pub(crate) fn pack_flow(state: &FlowState, dry: f64, table: &mut Vec<CellFlow>) {
    table.clear();
    table.extend((0..state.h.len()).map(|c| {
        let h = state.h[c];
        let (u, v) = state.velocity(c, dry);
        if h > dry {
            [u, v, 1.0, h]
        } else {
            [0.0, 0.0, 0.0, h]
        }
    }));
}

/// The velocity of one cell's four quadrants as bilinear forms in the local coordinates
/// ([`quadrant_forms`]).
pub(crate) type CellForms = [[f64; 8]; 4];

/// Packs the cached velocity forms of every cell from the packed flow `cells` into `forms`
/// (`dem.cell_forms`).
pub(crate) fn pack_forms(grid: &Grid, cells: &[CellFlow], forms: &mut Vec<CellForms>) {
    forms.clear();
    forms.extend((0..cells.len()).map(|c| quadrant_forms(grid, c, cells)));
}

/// The flow frozen for the DEM sub-steps of a flow step: the same samples as [`FlowField`]
/// (up to round-off), from a packed per-cell table and with the element's last local
/// coordinates as the start of the point location.
pub(crate) struct FrozenFlow<'a> {
    pub grid: &'a Grid,
    /// One entry per cell ([`pack_flow`]).
    pub cells: &'a [CellFlow],
    /// The cached velocity forms of each cell ([`pack_forms`]), or empty: then the velocity
    /// is interpolated from `cells` at every sample. With them, an element that stays in its
    /// cell (the point location's first try) evaluates its quadrant's form; next to a dry
    /// cell the interpolation renormalises as without them.
    pub forms: &'a [CellForms],
    /// The forcing of each cell ([`WaterForcing`]), or empty: none.
    pub forcing: &'a [CellForcing],
}

impl FrozenFlow<'_> {
    #[inline(always)]
    fn at(&self, c: usize, a: f64, b: f64) -> FluidSample {
        let cached = match self.forms.get(c) {
            Some(f) => eval_quadrant_form(f, a, b),
            None => None,
        };
        let (u, v) = match cached {
            Some(uv) => uv,
            None => interpolate_masked_pair(self.grid, c, a, b, self.cells).unwrap_or((0.0, 0.0)),
        };
        FluidSample {
            u,
            v,
            depth: self.cells[c][3],
            bed: self.grid.z_bed[c],
            cell: c,
        }
    }
}

impl FluidField for FrozenFlow<'_> {
    fn sample(&self, x: f64, y: f64, hint: usize) -> Option<FluidSample> {
        let (c, a, b) = self.grid.locate(x, y, hint)?;
        Some(self.at(c, a, b))
    }

    #[inline]
    fn sample_from(&self, x: f64, y: f64, hint: &mut SampleHint) -> Option<FluidSample> {
        let g = self.grid;
        let (c, a, b) = g
            .locator
            .locate_from(g, x, y, hint.cell, hint.xi, hint.eta)?;
        *hint = SampleHint {
            cell: c,
            xi: a,
            eta: b,
        };
        Some(self.at(c, a, b))
    }

    #[inline]
    fn sample_room(&self, x: f64, y: f64, hint: &SampleHint) -> [f64; 2] {
        let g = self.grid;
        match g.metrics.area.get(hint.cell) {
            Some(area) => [g.locator.room(hint.cell, x, y), area.sqrt()],
            None => [0.0, 0.0],
        }
    }

    fn sample_many(
        &self,
        pts: &[[f64; 2]],
        hints: &mut [SampleHint],
        out: &mut [Option<FluidSample>],
    ) {
        const B: usize = LOCATE_BATCH;
        let g = self.grid;
        for ((p, h), o) in pts
            .chunks(B)
            .zip(hints.chunks_mut(B))
            .zip(out.chunks_mut(B))
        {
            let n = p.len();
            let mut loc = [(0usize, 0.0f64, 0.0f64); B];
            let mut found = [false; B];
            for k in 0..n {
                loc[k] = (h[k].cell, h[k].xi, h[k].eta);
            }
            g.locator
                .locate_from_many(g, p, &mut loc[..n], &mut found[..n]);
            for k in 0..n {
                o[k] = if found[k] {
                    let (c, a, b) = loc[k];
                    h[k] = SampleHint {
                        cell: c,
                        xi: a,
                        eta: b,
                    };
                    Some(self.at(c, a, b))
                } else {
                    None
                };
            }
        }
    }

    fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }

    #[inline]
    fn forcing(&self, cell: usize) -> CellForcing {
        self.forcing.get(cell).copied().unwrap_or(CellForcing::ZERO)
    }
}

/// The driftwood part of a model: the DEM, its coupling buffers and its budget.
pub struct Driftwood {
    pub system: DemSystem,
    /// Drag impulse the water gave the logs in each cell during the last step [N s].
    pub reaction: Vec<[f64; 2]>,
    /// The frozen flow of the current step ([`pack_flow`]).
    pub(crate) table: Vec<CellFlow>,
    /// Its cached velocity forms ([`pack_forms`]; empty unless `dem.cell_forms`; packed anew
    /// from `table` before every DEM step).
    pub(crate) forms: Vec<CellForms>,
    /// Wall time of the coupling done here: packing the flow, taking the reaction out of it.
    pub(crate) pack_s: f64,
    pub(crate) apply_s: f64,
    pub last_report: StepReport,
    /// Σ drag impulse water → logs since t = 0 [N s].
    pub drag_impulse_total: [f64; 2],
    /// Part of it that fell on dry cells and was not taken from the water [N s].
    pub rejected_impulse: [f64; 2],
    /// The trapped judgement: its rule and how long each log has been held.
    pub trapping: Trapping,
    /// The forcing of the frozen flow for the forces beyond eqs. 1–2 ([`WaterForcing`]).
    pub water: WaterForcing,
    /// The output slot of each DEM log (logs appear in the DEM as they are supplied).
    pub slots: LogSlots,
    /// Logs supplied at once after the spin-up: (placement, count, seed).
    pub initial_supply: Vec<(crate::dem::Placement, usize, u64)>,
}

impl std::fmt::Debug for Driftwood {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Driftwood({} logs, {} elements)",
            self.system.n_logs(),
            self.system.n_elements()
        )
    }
}

impl Driftwood {
    pub(crate) fn new(
        system: DemSystem,
        n_cells: usize,
        trapped: TrappedRule,
        slots: LogSlots,
        initial_supply: Vec<(crate::dem::Placement, usize, u64)>,
        water: WaterForcing,
    ) -> Driftwood {
        Driftwood {
            system,
            reaction: vec![[0.0; 2]; n_cells],
            table: Vec::with_capacity(n_cells),
            forms: Vec::new(),
            pack_s: 0.0,
            apply_s: 0.0,
            last_report: StepReport::default(),
            drag_impulse_total: [0.0; 2],
            rejected_impulse: [0.0; 2],
            trapping: Trapping::new(trapped),
            water,
            slots,
            initial_supply,
        }
    }

    fn refresh_table(&mut self, grid: &Grid, state: &FlowState, dry: f64) {
        let t0 = Instant::now();
        pack_flow(state, dry, &mut self.table);
        if self.system.params().cell_forms {
            pack_forms(grid, &self.table, &mut self.forms);
        }
        self.water.refresh(grid, &self.table, self.system.time_s());
        self.pack_s += t0.elapsed().as_secs_f64();
    }

    /// Supplies the logs that come at once (after the spin-up, into the spun-up flow).
    pub(crate) fn supply_initial(
        &mut self,
        grid: &Grid,
        state: &FlowState,
        dry: f64,
    ) -> Result<()> {
        self.refresh_table(grid, state, dry);
        let field = FrozenFlow {
            grid,
            cells: &self.table,
            forms: &self.forms,
            forcing: &self.water.cells,
        };
        let supplies = std::mem::take(&mut self.initial_supply);
        for (placement, count, seed) in &supplies {
            self.system.supply_now(placement, *count, *seed, &field)?;
        }
        self.initial_supply = supplies;
        self.assign_slots();
        Ok(())
    }

    /// Wall seconds per DEM phase since the model was built ([`DemTimings`]): the DEM's own,
    /// with the packing of the frozen flow counted as fluid sampling and
    /// [`Driftwood::apply_reaction`] as reaction.
    pub fn timings(&self) -> DemTimings {
        let mut t = self.system.timings();
        t.fluid_s += self.pack_s;
        t.reaction_s += self.apply_s;
        t
    }

    /// Gives each new DEM log the first free output slot of its class.
    fn assign_slots(&mut self) {
        self.slots.assign(&self.system);
    }

    /// Restores the slots of the DEM logs ([`LogSlots::restore`]; checkpoints).
    pub(crate) fn restore_slots(&mut self, slot_of: Vec<Option<usize>>) -> Option<()> {
        self.slots.restore(slot_of)
    }

    /// The DEM logs in the channel (supplied into an output slot, not passed), in DEM order.
    pub fn live_logs(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.system.n_logs()).filter(|&k| {
            self.slots.slot_of(k).is_some() && self.system.state(k) != LogState::Passed
        })
    }

    /// The DEM sub-steps of one flow step, with the flow of `state` frozen.
    pub(crate) fn advance(
        &mut self,
        grid: &Grid,
        state: &FlowState,
        dt: f64,
        dry: f64,
    ) -> Result<()> {
        self.refresh_table(grid, state, dry);
        self.reaction.iter_mut().for_each(|r| *r = [0.0; 2]);
        let field = FrozenFlow {
            grid,
            cells: &self.table,
            forms: &self.forms,
            forcing: &self.water.cells,
        };
        self.last_report = self.system.advance(dt, &field, &mut self.reaction)?;
        self.assign_slots();
        self.trapping.update(&self.system, dt);
        Ok(())
    }

    /// Takes the momentum the logs got from the water out of the water.
    pub(crate) fn apply_reaction(
        &mut self,
        grid: &Grid,
        state: &mut FlowState,
        rho: f64,
        dry: f64,
    ) {
        let t0 = Instant::now();
        let rejected = apply_impulses(
            &self.reaction,
            &grid.metrics.area,
            &state.h,
            &mut state.hu,
            &mut state.hv,
            rho,
            dry,
        );
        let r = self.last_report.drag_impulse;
        self.drag_impulse_total[0] += r[0];
        self.drag_impulse_total[1] += r[1];
        self.rejected_impulse[0] += rejected[0];
        self.rejected_impulse[1] += rejected[1];
        self.apply_s += t0.elapsed().as_secs_f64();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::generators::Planform;
    use crate::grid::{BedSpec, GridSpec};

    /// The paper scene's planform, with interior nodes distorted (skewed, non-parallelogram
    /// cells) and smaller cells across.
    fn meander_grid(distortion: f64) -> Grid {
        let spec = GridSpec::Channel {
            planform: Planform::Meander {
                theta0_rad: 30f64.to_radians(),
                wavelength_m: 500.0,
                bends: 2,
            },
            straight_in_m: 50.0,
            straight_out_m: 50.0,
            width_m: 50.0,
            cells_along: 140,
            cells_across: 20,
            distortion,
            clustering: Default::default(),
            origin_m: [0.0, 0.0],
        };
        Grid::build(&spec, &BedSpec::default(), 9.81).unwrap()
    }

    /// A smooth flow with some dry cells (a band along the left bank, scattered cells).
    fn flow(g: &Grid, dry: f64) -> FlowState {
        let mut st = FlowState::zeros(g.n_cells());
        for c in 0..g.n_cells() {
            let (x, y) = (g.metrics.xc[c], g.metrics.yc[c]);
            let (i, j) = (c / g.nj, c % g.nj);
            let h = if j == 0 || (i * 7 + j * 3) % 23 == 0 {
                0.5 * dry
            } else {
                1.0 + 0.3 * (0.02 * x).sin() * (0.03 * y).cos()
            };
            st.h[c] = h;
            st.hu[c] = h * (1.5 + 0.4 * (0.05 * y).sin());
            st.hv[c] = h * (0.3 * (0.04 * x).cos() - 0.1);
        }
        st
    }

    use crate::test_util::xorshift_next as rnd;

    /// The test flow on `g` (dry depth 1 mm) packed as the DEM's table.
    fn packed_flow(g: &Grid) -> (FlowState, Vec<CellFlow>) {
        let st = flow(g, 1e-3);
        let mut table = Vec::new();
        pack_flow(&st, 1e-3, &mut table);
        (st, table)
    }

    /// The frozen flow of `table` and `forms`, without forcing.
    fn frozen<'a>(g: &'a Grid, table: &'a [CellFlow], forms: &'a [CellForms]) -> FrozenFlow<'a> {
        FrozenFlow {
            grid: g,
            cells: table,
            forms,
            forcing: &[],
        }
    }

    /// `n` points at cell centres spread over `g`: point k in cell (k·a + b) mod the cells.
    fn cell_points(g: &Grid, n: usize, a: usize, b: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let c = (k * a + b) % g.n_cells();
                [g.metrics.xc[c], g.metrics.yc[c]]
            })
            .collect()
    }

    /// Moves every point a random step: mostly DEM-sized, every 97th step a jump of a cell or
    /// more.
    fn random_step(pts: &mut [[f64; 2]], step: usize, seed: &mut u64) {
        let scale = if step % 97 == 0 { 10.0 } else { 0.05 };
        for p in pts.iter_mut() {
            p[0] += scale * (rnd(seed) - 0.45);
            p[1] += scale * (rnd(seed) - 0.5);
        }
    }

    /// The velocity components of every cell of `st`.
    fn velocities(st: &FlowState, dry: f64) -> (Vec<f64>, Vec<f64>) {
        (0..st.h.len()).map(|c| st.velocity(c, dry)).unzip()
    }

    /// The full-search field of the flow `st` with its velocities `uv` ([`velocities`]).
    fn full_search<'a>(
        g: &'a Grid,
        st: &'a FlowState,
        uv: &'a (Vec<f64>, Vec<f64>),
        dry: f64,
    ) -> FlowField<'a> {
        FlowField {
            grid: g,
            depth: &st.h,
            u: &uv.0,
            v: &uv.1,
            dry_depth: dry,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    fn assert_same(p: [f64; 2], fast: Option<FluidSample>, full: Option<FluidSample>) {
        match (fast, full) {
            (None, None) => {}
            (Some(f), Some(r)) => {
                assert_eq!(f.cell, r.cell, "cell at {p:?}");
                assert!(
                    close(f.u, r.u) && close(f.v, r.v),
                    "velocity at {p:?}: {f:?} vs {r:?}"
                );
                assert_eq!(f.depth, r.depth);
                assert_eq!(f.bed, r.bed);
            }
            _ => panic!("inside/outside differ at {p:?}: {fast:?} vs {full:?}"),
        }
    }

    /// Points walked through the grid in small random steps (as DEM elements move: crossing
    /// cell edges, dry cells, and leaving through the banks and the ends), each sampled from
    /// its last location by the frozen flow, one by one and in batches, against the full
    /// search of `FlowField`; the local coordinates against `Grid::locate`.
    /// Sampling without searching: the cached velocity forms of each cell give the samples of
    /// the interpolation from the four cell centres (same cell, depth and bed; velocity within
    /// 1e-12 relative), for points walked through the grid as DEM elements move; most samples
    /// take the cached form, the ones next to dry cells the renormalised interpolation.
    #[test]
    fn cached_cell_forms_give_the_interpolated_velocity_to_round_off() {
        for distortion in [0.0, 0.25] {
            let g = meander_grid(distortion);
            let (_, table) = packed_flow(&g);
            let mut forms = Vec::new();
            pack_forms(&g, &table, &mut forms);
            let plain = frozen(&g, &table, &[]);
            let cached = frozen(&g, &table, &forms);
            let mut seed = 0x2545_f491_4f6c_dd1du64;
            let n = 40;
            let mut pts = cell_points(&g, n, 89, 7);
            let mut hints = vec![SampleHint::NONE; n];
            let (mut by_form, mut worst) = (0usize, 0.0f64);
            for step in 0..3000 {
                random_step(&mut pts, step, &mut seed);
                for k in 0..n {
                    let p = pts[k];
                    let mut h = hints[k];
                    let a = plain.sample_from(p[0], p[1], &mut h);
                    let b = cached.sample_from(p[0], p[1], &mut hints[k]);
                    assert_eq!(h, hints[k]);
                    assert_same(p, b, a);
                    match (a, b) {
                        (Some(a), Some(b)) => {
                            let f = &forms[b.cell];
                            by_form += usize::from(
                                eval_quadrant_form(f, hints[k].xi, hints[k].eta).is_some(),
                            );
                            let scale = 1.0 + a.u.abs().max(a.v.abs());
                            worst = worst.max((a.u - b.u).abs().max((a.v - b.v).abs()) / scale);
                        }
                        _ => {
                            let c = (k * 31 + step) % g.n_cells();
                            pts[k] = [g.metrics.xc[c], g.metrics.yc[c]];
                            hints[k] = SampleHint::NONE;
                        }
                    }
                }
            }
            eprintln!(
                "distortion {distortion}: {by_form} of {} samples from the cached forms, largest velocity difference {worst:.2e} (relative)",
                3000 * n
            );
            assert!(
                by_form > 3000 * n / 2,
                "only {by_form} samples used the forms"
            );
            assert!(worst < 1e-12, "velocity difference {worst:e}");
        }
    }

    #[test]
    fn frozen_flow_samples_equal_the_full_search() {
        for distortion in [0.0, 0.25] {
            let g = meander_grid(distortion);
            let dry = 1e-3;
            let (st, table) = packed_flow(&g);
            let uv = velocities(&st, dry);
            let full = full_search(&g, &st, &uv, dry);
            let fast = frozen(&g, &table, &[]);
            let mut seed = 0x9e37_79b9_7f4a_7c15u64;
            let n = 40;
            let mut pts = cell_points(&g, n, 97, 13);
            let mut hints = vec![SampleHint::NONE; n];
            let mut hints_b = vec![SampleHint::NONE; n];
            let (mut crossings, mut outside, mut steps) = (0, 0, 0);
            for step in 0..3000 {
                random_step(&mut pts, step, &mut seed);
                let mut out_b = vec![None; n];
                for k0 in (0..n).step_by(16) {
                    let r = k0..n.min(k0 + 16);
                    fast.sample_many(&pts[r.clone()], &mut hints_b[r.clone()], &mut out_b[r]);
                }
                for k in 0..n {
                    let p = pts[k];
                    let hint_before = hints[k];
                    let before = hint_before.cell;
                    let f = fast.sample_from(p[0], p[1], &mut hints[k]);
                    let r = full.sample(p[0], p[1], before);
                    assert_same(p, f, r);
                    assert_same(p, out_b[k], r);
                    assert_eq!(hints[k], hints_b[k]);
                    steps += 1;
                    match f {
                        Some(s) => {
                            crossings +=
                                usize::from(hint_before.known_cell().is_some_and(|c| c != s.cell));
                            let (c, a, b) = g.locate(p[0], p[1], before).unwrap();
                            assert_eq!(hints[k].cell, c);
                            assert!(
                                (hints[k].xi - a).abs() < 1e-12 && (hints[k].eta - b).abs() < 1e-12,
                                "local coordinates at {p:?}: {:?} vs {a}, {b}",
                                hints[k]
                            );
                        }
                        None => {
                            outside += 1;
                            // lost: start again from a cell centre
                            let c = (k * 31 + step) % g.n_cells();
                            pts[k] = [g.metrics.xc[c], g.metrics.yc[c]];
                        }
                    }
                }
            }
            assert!(
                crossings > 500 && outside > 10,
                "{crossings} crossings, {outside} outside in {steps}"
            );
        }
    }

    /// `steps` sub-steps of the points drifting 1.6·10⁻⁴ m along x, sampled from `flow` 16 at
    /// a time: the wall time [s] and the sum of sample 17's u (kept so that nothing is
    /// optimised away).
    fn timed_walk(
        flow: &FrozenFlow,
        pts: &mut [[f64; 2]],
        hints: &mut [SampleHint],
        out: &mut [Option<FluidSample>],
        steps: usize,
    ) -> (f64, f64) {
        let n = pts.len();
        let t0 = Instant::now();
        let mut acc = 0.0;
        for _ in 0..steps {
            for p in pts.iter_mut() {
                p[0] += 1.6e-4;
            }
            for k0 in (0..n).step_by(16) {
                let r = k0..n.min(k0 + 16);
                flow.sample_many(&pts[r.clone()], &mut hints[r.clone()], &mut out[r]);
            }
            acc += out[17].map_or(0.0, |s| s.u);
        }
        (t0.elapsed().as_secs_f64(), acc)
    }

    /// Throughput of the sampling alone: 5 000 points drifting 1.6·10⁻⁴ m per sub-step, as
    /// the paper scene's elements (`cargo test --release -p driftcore -- --ignored
    /// sampling_throughput --nocapture`).
    #[test]
    #[ignore]
    fn sampling_throughput() {
        let g = meander_grid(0.0);
        let dry = 1e-3;
        let (st, table) = packed_flow(&g);
        let fast = frozen(&g, &table, &[]);
        let n = 5000;
        let mut pts = cell_points(&g, n, 7, 0);
        let mut hints = vec![SampleHint::NONE; n];
        let mut out = vec![None; n];
        let steps = 2000;
        let (dt, mut acc) = timed_walk(&fast, &mut pts, &mut hints, &mut out, steps);
        println!("{:.1} ns per sample ({acc})", 1e9 * dt / (steps * n) as f64);
        // the same walk with the cached cell forms (`dem.cell_forms`)
        let mut forms = Vec::new();
        pack_forms(&g, &table, &mut forms);
        let cached = FrozenFlow {
            forms: &forms,
            ..fast
        };
        let (mut pts_c, mut hints_c) = (pts.clone(), hints.clone());
        let (dt, acc_c) = timed_walk(&cached, &mut pts_c, &mut hints_c, &mut out, steps);
        acc += acc_c;
        println!(
            "{:.1} ns per sample with the cached cell forms ({acc})",
            1e9 * dt / (steps * n) as f64
        );
        // the reference: full search from the last cell, two interpolations
        let uv = velocities(&st, dry);
        let full = full_search(&g, &st, &uv, dry);
        let mut cells: Vec<usize> = hints.iter().map(|h| h.cell).collect();
        let t0 = Instant::now();
        for _ in 0..steps / 4 {
            for p in pts.iter_mut() {
                p[0] += 1.6e-4;
            }
            for k in 0..n {
                let s = full.sample(pts[k][0], pts[k][1], cells[k]);
                cells[k] = s.map_or(cells[k], |s| s.cell);
                out[k] = s;
            }
            acc += out[17].map_or(0.0, |s| s.u);
        }
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "{:.1} ns per sample of FlowField ({acc})",
            1e9 * dt / (steps / 4 * n) as f64
        );
        for k in 0..n {
            hints[k].cell = cells[k];
        }
        // the location alone
        let mut loc: Vec<(usize, f64, f64)> = hints.iter().map(|h| (h.cell, h.xi, h.eta)).collect();
        let mut found = vec![false; n];
        let t0 = Instant::now();
        for _ in 0..steps {
            for p in pts.iter_mut() {
                p[0] += 1.6e-4;
            }
            for k0 in (0..n).step_by(8) {
                let r = k0..n.min(k0 + 8);
                g.locator
                    .locate_from_many(&g, &pts[r.clone()], &mut loc[r.clone()], &mut found[r]);
            }
            acc += loc[17].1;
        }
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "{:.1} ns per location ({acc})",
            1e9 * dt / (steps * n) as f64
        );
        let t0 = Instant::now();
        for _ in 0..steps {
            for k in 0..n {
                let (c, a, b) = loc[k];
                out[k] = Some(fast.at(c, a, b));
            }
            acc += out[17].map_or(0.0, |s| s.u);
        }
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "{:.1} ns per interpolation ({acc})",
            1e9 * dt / (steps * n) as f64
        );
    }
}
