//! The stage loop of the finite-volume shallow-water solver on the curvilinear grid
//! (eqs. 11–13): what a step does, in which order, over which cells. The pieces it calls live
//! where they belong: the face flux in [`super::face`] (hydrostatic reconstruction, rotation to
//! the face normal, HLLC, bed term), the slopes in [`super::reconstruction`], every boundary
//! face and boundary cell in [`super::boundary`] (ghost states), the drag and eddy terms in
//! [`super::sources`], the time step in [`super::cfl`].
//!
//! Why finite volumes with Cartesian discharges (M, N) are the paper's equations: integrating
//! the strong-conservation form of (11)–(13) over a cell of the (ξ, η) index space gives, per
//! face, the flux (M, N)·(ξ_x, ξ_y)/J on ξ-faces and (M, N)·(η_x, η_y)/J on η-faces, which is
//! (M, N)·n L with the face normal × length of [`crate::grid::Metrics`]. The terms of (12)–(13)
//! with derivatives of the metrics (M/J (U ∂ξ_x/∂ξ + V ∂ξ_x/∂η) and the like) are exactly what
//! appears when the contravariant Q^ξ = ξ_x M + ξ_y N is differentiated and converted back to
//! M, N; solving for M, N directly removes them. The discrete form satisfies the metric
//! identity Σ_f n_f L_f = 0 per cell, so a uniform flow on a distorted grid stays uniform to
//! round-off and momentum is conserved exactly (up to walls and the bed).
//!
//! Per face: MUSCL reconstruction (second order) → the face flux of [`super::face`]. Boundary
//! faces (inlet, outlet, banks, solid cells) take a ghost side from [`super::boundary`] and go
//! through the same flux; the inlet's mass flux is the prescribed discharge exactly (see
//! [`super::boundary`] for its momentum flux).
//!
//! Time: SSP-RK2 (Heun) or forward Euler (first order), the point-implicit drag terms after
//! each stage, so steady states do not depend on dt. Adaptive step ([`super::cfl`]).
//!
//! Implementation: a stage is one pass over the grid. The grid is cut into blocks of whole rows
//! (i constant). A block walks its rows downstream, keeping what it needs in small ring buffers
//! (the cell-centre states of three rows, the half-slopes of two, the eddy stresses of three,
//! the ξ-face fluxes west and east of the current row): for each row it finishes the η-faces,
//! sums the residual, and applies the Euler update, the point-implicit drag, the RK average and
//! the check before moving on, so every cell value is read from memory once per stage and no
//! per-cell intermediate is stored. A block recomputes the rows just upstream of its first row
//! (two rows of states, one of slopes and stresses, one row of ξ-faces) instead of waiting for
//! its neighbour; those are the same functions of the same input, so the result does not
//! depend on how the grid is cut, on the number of threads, or on which thread ran a block.
//! Reductions (the CFL minimum, the boundary discharges, the first bad cell) are exact in any
//! order or taken in block order. Faces are evaluated [`LANES`] at a time by branch-free
//! kernels, each lane exactly the arithmetic of a lone face. The stages write to scratch
//! states that are swapped with the caller's when the step succeeds: a failed step leaves the
//! state untouched, and nothing is copied. Small grids run on the calling thread.
use super::boundary::{
    self, inflow_unit_discharges, inlet_face_bed, outlet_face_bed, wall, BoundaryVolumes,
    Downstream, InflowDepth, Upstream,
};
use super::cfl;
use super::face::{face, faces, FaceRecord};
use super::params::{FlowParams, Order};
use super::reconstruction::{limited, FaceSide, Limiter};
use super::riemann::{lane_group, LANES};
use super::solid::SolidCells;
use super::sources::turbulence::Stress;
use super::sources::{
    apply_implicit_drag, desingularise_films, zero_dry, DragTerm, EddyViscosity, SourceWork,
};
use super::state::{invalid_state_error, step_error, FlowState};
use super::step::StepFaces;
use crate::error::Result;
use crate::grid::Grid;
use crate::simd::Simd;
use rayon::prelude::*;
use std::ops::Range;

/// Cells per row block, roughly: enough that what a block recomputes from its upstream
/// neighbour (two rows of cell states, one of slopes and stresses, one row of ξ-faces) is a few
/// per cent of its work, few enough that two threads share a 5,000-cell grid evenly.
const BLOCK_CELLS: usize = 1024;
/// At least this many rows per block, for the same reason on wide grids.
const MIN_BLOCK_ROWS: usize = 4;
/// At most this many blocks: each holds about 50 values per cell of a row as workspace, so this
/// bounds their memory on wide grids (64 × 50 × nj values).
const MAX_BLOCKS: usize = 64;
/// From this many cells on, a grid is cut into at least two blocks and its stages run them on
/// the rayon pool; below it a stage runs on the calling thread. A stage takes some 100 ns a
/// cell, a parallel loop of three blocks some 10 µs from outside the pool and 2–4 µs from
/// inside it (2-core host). The cut gives the same bits (the test below). On 2 threads,
/// against the stages on the calling thread (the same errors): `driftwood verify`, wall of a
/// case's run, MacDonald's jump at 200 cells 3.86 s against 4.46–4.67 s and at 400 cells
/// 8.0–8.9 s against 13.6 s, the transcritical bump at 400 cells 6.6–6.7 s against 10.3 s,
/// the 1,600-cell Thacker parabola 1.19 s against 1.89 s, the 2,000-cell uniform meander
/// 0.84 s against 1.32 s; `driftwood run`, the 1,000-cell `uniform_straight` 0.35–0.40 s
/// against 0.61 s and the 2,000-cell `uniform_meander` 1.06–1.22 s against 1.91–1.94 s.
const PARALLEL_MIN_CELLS: usize = 192;
/// Round-off can leave −1e-17 where a cell has just dried; depths above −this [m] are clipped
/// to 0 (a real negative depth is reported by the check). The corrector clips only its RK
/// average: its Euler part may dip below zero where a film sped up in the predictor (the step
/// limit is of q^n), while the average with q^n stays positive, and clipping the part would add
/// water (1.3e-11 of the volume in Thacker's radial bowl at 25², dry depth 1e-9 m).
const DEPTH_ROUNDOFF_M: f64 = 1e-10;

/// Reusable buffers: after construction a step does not allocate (STYLE §1).
#[derive(Debug)]
struct Scratch {
    /// Output of the first stage (Euler predictor), swapped into the state at first order.
    q1: FlowState,
    /// Output of the second stage (RK average), swapped into the state at second order. Sized
    /// (like every buffer here) whatever the scene uses, so that changing `params.order`,
    /// `drag` or `eddy` after construction needs no resizing.
    q2: FlowState,
    /// Inflow unit discharge per ξ-face of the inlet [m²/s], for the current stage.
    inflow_q: Vec<f64>,
    /// 1 / cell area [1/m²]: the updates and the CFL step multiply instead of dividing.
    inv_area: Vec<f64>,
    /// √(g |∇z_b| / ℓ) per cell [1/s], ℓ = A / Σ_f L_f: the inverse of the time in which the
    /// bed slope alone accelerates water across the cell (see [`FlowSolver::stable_dt`]).
    inv_dt_gravity: Vec<f64>,
    blocks: Vec<Block>,
    /// Rows per block (the last one may have fewer). More than one block: the stages and the
    /// CFL step run them on the rayon pool.
    block_rows: usize,
}

#[derive(Debug)]
pub struct FlowSolver {
    pub params: FlowParams,
    pub upstream: Upstream,
    pub downstream: Downstream,
    /// Drag terms present in the scene (empty: none is evaluated).
    pub drag: Vec<Box<dyn DragTerm>>,
    pub eddy: Option<EddyViscosity>,
    /// Solid cells of resolved piers ([`super::solid`]); None: every cell holds water.
    pub solid: Option<SolidCells>,
    /// Faces on bed steps, with the stationary-contact flux ([`super::step`]); None: no step
    /// or `flow.bed_steps = "hydrostatic"`.
    pub steps: Option<StepFaces>,
    pub volumes: BoundaryVolumes,
    /// Inflow and outflow volumes of a step computed by [`FlowSolver::step_from`] and not
    /// yet taken \[m³\].
    pending_volumes: Option<(f64, f64)>,
    /// What the optional terms did ([`SourceWork`]).
    pub work: SourceWork,
    /// Which build of the stage kernels runs ([`crate::simd`]; the same results).
    pub simd: Simd,
    scratch: Scratch,
}

/// The two stages of a step: which buffer each reads and writes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// state → q1: q* = q + dt L(q) (the whole step at first order).
    Predictor,
    /// q1 → q2: ½ (q + q* + dt L(q*)) (SSP-RK2).
    Corrector,
}

impl FlowSolver {
    pub fn new(
        grid: &Grid,
        params: FlowParams,
        upstream: Upstream,
        downstream: Downstream,
        mut drag: Vec<Box<dyn DragTerm>>,
        eddy: Option<EddyViscosity>,
    ) -> Self {
        for term in &mut drag {
            term.prepare();
        }
        let nc = grid.n_cells();
        let scratch = Scratch {
            q1: FlowState::zeros(nc),
            q2: FlowState::zeros(nc),
            inflow_q: vec![0.0; grid.nj],
            inv_area: grid.metrics.area.iter().map(|a| 1.0 / a).collect(),
            inv_dt_gravity: cfl::inverse_gravity_times(grid, params.g),
            blocks: vec![],
            block_rows: 0,
        };
        let mut solver = FlowSolver {
            params,
            upstream,
            downstream,
            drag,
            eddy,
            solid: None,
            steps: None,
            volumes: BoundaryVolumes::default(),
            pending_volumes: None,
            work: SourceWork::default(),
            simd: Simd::detect(),
            scratch,
        };
        let min_blocks = if nc >= PARALLEL_MIN_CELLS { 2 } else { 1 };
        let blocks = (nc.div_ceil(BLOCK_CELLS)).clamp(min_blocks, MAX_BLOCKS);
        solver.partition(grid, grid.ni.div_ceil(blocks).max(MIN_BLOCK_ROWS));
        solver
    }

    /// Cuts the grid into blocks of `rows` rows (the last may be shorter) with their workspaces.
    fn partition(&mut self, grid: &Grid, rows: usize) {
        let (ni, nj) = (grid.ni, grid.nj);
        self.scratch.block_rows = rows;
        self.scratch.blocks = (0..ni)
            .step_by(rows)
            .map(|r0| Block::new(r0..(r0 + rows).min(ni), nj))
            .collect();
    }

    /// Largest stable time step for the state at time `time_s` [s] (∞ for a domain without
    /// water and without inflow): the CFL limit of [`FlowParams::cfl_rule`], the diffusion
    /// limit and the gravity limit below.
    pub fn stable_dt(&self, grid: &Grid, state: &FlowState, time_s: f64) -> f64 {
        let (p, sc) = (&self.params, &self.scratch);
        let cells = cfl::CellRates {
            grid,
            state,
            inv_area: &sc.inv_area,
            inv_dt_gravity: &sc.inv_dt_gravity,
            rule: p.cfl_rule,
            g: p.g,
            dry: p.dry_depth,
            eddy: self.eddy.as_ref(),
        };
        let rates = |b: &Block| cells.of_rows(b.rows.clone());
        let cells_rates = if sc.blocks.len() > 1 {
            sc.blocks
                .par_iter()
                .map(rates)
                .reduce(cfl::Rates::default, cfl::Rates::max)
        } else {
            sc.blocks
                .iter()
                .map(rates)
                .fold(cfl::Rates::default(), cfl::Rates::max)
        };
        let inlet = boundary::dry_inlet_rate(
            &self.upstream,
            grid,
            state,
            time_s,
            p.g,
            p.dry_depth,
            &sc.inv_area,
        );
        let wave = cells_rates.wave.max(inlet);
        cfl::time_step(
            p.cfl,
            cfl::Rates {
                wave,
                ..cells_rates
            },
        )
    }

    /// Advances the state by `dt` from time `time_s` (boundary values are taken at the stage
    /// times). On a NaN, a negative depth or a runaway velocity it returns
    /// [`crate::Error::Numerical`] with the cell and time, leaving `state` as it was before the
    /// step.
    pub fn step(&mut self, grid: &Grid, state: &mut FlowState, dt: f64, time_s: f64) -> Result<()> {
        self.step_from(grid, state, dt, time_s)?;
        self.take_step(state);
        Ok(())
    }

    /// The step of [`FlowSolver::step`] from `state` into the solver's own buffers, `state`
    /// only read (the coupled step samples it for the logs meanwhile); [`FlowSolver::take_step`]
    /// then makes it the state.
    pub(crate) fn step_from(
        &mut self,
        grid: &Grid,
        state: &FlowState,
        dt: f64,
        time_s: f64,
    ) -> Result<()> {
        let (inflow, outflow) = match self.params.order {
            Order::First => {
                let r =
                    self.stage::<false>(grid, Stage::Predictor, state, dt, time_s, time_s + dt)?;
                (dt * r.0, dt * r.1)
            }
            Order::Second => {
                let r1 =
                    self.stage::<true>(grid, Stage::Predictor, state, dt, time_s, time_s + dt)?;
                let r2 = self.stage::<true>(
                    grid,
                    Stage::Corrector,
                    state,
                    dt,
                    time_s + dt,
                    time_s + dt,
                )?;
                (0.5 * dt * (r1.0 + r2.0), 0.5 * dt * (r1.1 + r2.1))
            }
        };
        self.pending_volumes = Some((inflow, outflow));
        Ok(())
    }

    /// Makes the step computed by [`FlowSolver::step_from`] the state (swapping buffers) and
    /// books its boundary volumes; without one pending it does nothing.
    pub(crate) fn take_step(&mut self, state: &mut FlowState) {
        let Some((inflow, outflow)) = self.pending_volumes.take() else {
            return;
        };
        let out = match self.params.order {
            Order::First => &mut self.scratch.q1,
            Order::Second => &mut self.scratch.q2,
        };
        std::mem::swap(state, out);
        self.volumes.inflow_m3 += inflow;
        self.volumes.outflow_m3 += outflow;
    }

    /// One stage over all blocks, with boundary values at `time_s`; `state` is q at the start
    /// of the step. Returns the (inflow, outflow) rates [m³/s] of the stage's input, or the
    /// first bad cell of its output (reported at `end_s`, the end of the step).
    #[allow(clippy::too_many_arguments)]
    fn stage<const SECOND: bool>(
        &mut self,
        grid: &Grid,
        stage: Stage,
        state: &FlowState,
        dt: f64,
        time_s: f64,
        end_s: f64,
    ) -> Result<(f64, f64)> {
        let nj = grid.nj;
        let Scratch {
            q1,
            q2,
            inflow_q,
            inv_area,
            blocks,
            block_rows,
            ..
        } = &mut self.scratch;
        let (input, base, out): (&FlowState, Option<&FlowState>, &mut FlowState) = match stage {
            Stage::Predictor => (state, None, q1),
            Stage::Corrector => (&*q1, Some(state), q2),
        };
        let inflow_q = match &self.upstream {
            Upstream::Wall => None,
            Upstream::Discharge {
                hydrograph,
                manning_n,
                ..
            } => {
                let (h, len) = (&input.h[..nj], &grid.metrics.xi_len[..nj]);
                let q_face = inflow_unit_discharges(hydrograph.at(time_s), *manning_n, h, len);
                for (w, q) in inflow_q.iter_mut().zip(q_face) {
                    *w = q;
                }
                Some(&inflow_q[..])
            }
        };
        let p = &self.params;
        let ctx = StageCtx {
            grid,
            g: p.g,
            dry: p.dry_depth,
            max_speed: p.max_speed,
            film: p.film_depth,
            limiter: p.limiter,
            jumps: p.first_order_at_jumps,
            depth_change: p.surface_slope_depth_change,
            open_up: inflow_q.is_some(),
            open_down: !matches!(self.downstream, Downstream::Wall),
            inflow_q,
            inflow_depth: match &self.upstream {
                Upstream::Discharge { depth, .. } => *depth,
                Upstream::Wall => None,
            },
            downstream: &self.downstream,
            drag: &self.drag,
            eddy: self.eddy.as_ref(),
            solid: self.solid.as_ref(),
            steps: self.steps.as_ref(),
            input,
            inv_area,
            base,
            dt,
            simd: self.simd,
        };
        let cells = *block_rows * nj;
        if blocks.len() > 1 {
            blocks
                .par_iter_mut()
                .zip(out.h.par_chunks_mut(cells))
                .zip(out.hu.par_chunks_mut(cells))
                .zip(out.hv.par_chunks_mut(cells))
                .for_each(|(((b, h), hu), hv)| b.advance::<SECOND>(&ctx, h, hu, hv));
        } else {
            blocks
                .iter_mut()
                .zip(out.h.chunks_mut(cells))
                .zip(out.hu.chunks_mut(cells))
                .zip(out.hv.chunks_mut(cells))
                .for_each(|(((b, h), hu), hv)| b.advance::<SECOND>(&ctx, h, hu, hv));
        }
        let work = &mut self.work;
        work.stages += 1;
        work.drag_cells.resize(self.drag.len(), 0);
        for b in blocks.iter() {
            work.eddy_cells += b.eddy_cells;
            for n in work.drag_cells.iter_mut() {
                *n += b.drag_cells;
            }
        }
        // The state the step started from: a NaN or a negative depth there did not come from
        // this solver (its own output is checked below before it is accepted) but from outside
        // it — a caller writing the state, or a source added after the step. Each block reports
        // the lowest bad cell of the rows it loaded, every row is loaded by its own block, so
        // the minimum is the lowest bad cell of the grid.
        if stage == Stage::Predictor {
            if let Some(c) = blocks.iter().filter_map(|b| b.bad_input).min() {
                return Err(invalid_state_error(input, c, nj, time_s));
            }
        }
        // Blocks are in row order and each reports its first bad cell: the first found is the
        // lowest index.
        if let Some(c) = blocks.iter().find_map(|b| b.first_bad) {
            return Err(step_error(out, c, nj, end_s, self.params.max_speed));
        }
        let last = blocks.len() - 1;
        Ok((blocks[0].inflow, blocks[last].outflow))
    }
}

/// What every block reads during a stage.
struct StageCtx<'a> {
    grid: &'a Grid,
    g: f64,
    dry: f64,
    max_speed: f64,
    /// `FlowParams::film_depth`.
    film: f64,
    limiter: Limiter,
    /// `FlowParams::first_order_at_jumps`.
    jumps: bool,
    /// `FlowParams::surface_slope_depth_change`.
    depth_change: f64,
    open_up: bool,
    open_down: bool,
    inflow_q: Option<&'a [f64]>,
    /// The inflow's given depth (supercritical inflow), if any.
    inflow_depth: Option<InflowDepth>,
    downstream: &'a Downstream,
    drag: &'a [Box<dyn DragTerm>],
    eddy: Option<&'a EddyViscosity>,
    solid: Option<&'a SolidCells>,
    steps: Option<&'a StepFaces>,
    /// The state the stage's fluxes are evaluated on.
    input: &'a FlowState,
    inv_area: &'a [f64],
    /// q at the start of the step, for the RK average of the corrector.
    base: Option<&'a FlowState>,
    dt: f64,
    simd: Simd,
}

/// A run of whole rows and the ring buffers it walks them with (see the module docs). Ring
/// slots are indexed by row modulo the ring length. Aligned to two cache lines: neighbouring
/// blocks run on different threads and swap their buffer handles every row.
#[derive(Debug)]
#[repr(align(128))]
struct Block {
    rows: Range<usize>,
    /// Cell-centre states (h, η, u, v) of three consecutive rows.
    centre: [Vec<FaceSide>; 3],
    /// Half the limited ξ-slopes [h, η, u, v] of two consecutive rows (second order).
    half_slope_i: [Vec<[f64; 4]>; 2],
    /// Half the limited η-slopes of the row being updated (second order).
    half_slope_j: Vec<[f64; 4]>,
    /// Eddy stresses of three consecutive rows (with eddy viscosity).
    stress: [Vec<Stress>; 3],
    /// ξ-face records west and east of the row being updated.
    west: Vec<FaceRecord>,
    east: Vec<FaceRecord>,
    /// η-face records of the row being updated (nj + 1, the banks included).
    eta_faces: Vec<FaceRecord>,
    /// A dq/dt of the row being updated.
    residual: Vec<[f64; 3]>,
    /// Drag coefficient of the row being updated (with drag terms).
    drag_k: Vec<f64>,
    /// Results of the last stage: first bad cell, boundary mass fluxes Σ_j F L [m³/s] (of the
    /// first and the last block).
    first_bad: Option<usize>,
    /// Lowest cell of the rows loaded in the stage whose input is NaN or has a negative depth.
    bad_input: Option<usize>,
    inflow: f64,
    outflow: f64,
    /// Cells of the last stage passed to the drag terms and whose eddy stresses were
    /// evaluated ([`SourceWork`]).
    drag_cells: u64,
    eddy_cells: u64,
}

impl Block {
    fn new(rows: Range<usize>, nj: usize) -> Block {
        Block {
            rows,
            centre: std::array::from_fn(|_| vec![FaceSide::default(); nj]),
            half_slope_i: std::array::from_fn(|_| vec![[0.0; 4]; nj]),
            half_slope_j: vec![[0.0; 4]; nj],
            stress: std::array::from_fn(|_| vec![[0.0; 3]; nj]),
            west: vec![[0.0; 5]; nj],
            east: vec![[0.0; 5]; nj],
            eta_faces: vec![[0.0; 5]; nj + 1],
            residual: vec![[0.0; 3]; nj],
            drag_k: vec![0.0; nj],
            first_bad: None,
            bad_input: None,
            inflow: 0.0,
            outflow: 0.0,
            drag_cells: 0,
            eddy_cells: 0,
        }
    }

    /// Advances the block's rows by one stage, writing them to `h`, `hu`, `hv` (the block's
    /// part of the output state).
    ///
    /// Walks the ξ-face rows f = r0 ..= r1. Face row f needs the cell states of rows f−1 and f
    /// and, at second order, their ξ-slopes, which need rows f−2 ..= f+1; with eddy viscosity
    /// the stresses of row f need rows f−1 ..= f+1. So at face row f the block loads row f+1,
    /// then computes the slopes and stresses of row f, the fluxes of face row f, and finishes
    /// row f−1, whose west and east faces are now known. Runs compiled with AVX2 where the
    /// CPU has it ([`crate::simd`]; the same bits).
    fn advance<const SECOND: bool>(
        &mut self,
        s: &StageCtx,
        h: &mut [f64],
        hu: &mut [f64],
        hv: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        if s.simd.wide() {
            // SAFETY: `Simd::wide` is true only where the CPU has AVX2.
            return unsafe { self.advance_avx2::<SECOND>(s, h, hu, hv) };
        }
        self.advance_body::<SECOND>(s, h, hu, hv)
    }

    /// [`Block::advance_body`] compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_avx2<const SECOND: bool>(
        &mut self,
        s: &StageCtx,
        h: &mut [f64],
        hu: &mut [f64],
        hv: &mut [f64],
    ) {
        self.advance_body::<SECOND>(s, h, hu, hv)
    }

    /// The stage pass of the block (see [`Block::advance`]); inlined into both entry points,
    /// with the helpers it calls.
    #[inline(always)]
    fn advance_body<const SECOND: bool>(
        &mut self,
        s: &StageCtx,
        h: &mut [f64],
        hu: &mut [f64],
        hv: &mut [f64],
    ) {
        let (ni, nj) = (s.grid.ni, s.grid.nj);
        let (r0, r1) = (self.rows.start, self.rows.end);
        let eddy = s.eddy.is_some();
        let wide = SECOND || eddy;
        self.first_bad = None;
        self.bad_input = None;
        self.inflow = 0.0;
        self.outflow = 0.0;
        self.drag_cells = 0;
        self.eddy_cells = 0;
        // The rows upstream of the block that its first face row needs (recomputed here rather
        // than shared: the same functions of the same input give the same bits).
        for r in r0.saturating_sub(if wide { 2 } else { 1 })..=r0 {
            self.load_centres(s, r);
        }
        if r0 > 0 {
            if SECOND {
                self.slope_row(s, r0 - 1);
            }
            if eddy {
                self.stress_row(s, r0 - 1);
            }
        }
        for f in r0..=r1 {
            if f + 1 < ni && (wide || f < r1) {
                self.load_centres(s, f + 1);
            }
            if f < ni {
                if SECOND {
                    self.slope_row(s, f);
                }
                if eddy {
                    self.stress_row(s, f);
                }
            }
            self.face_row::<SECOND>(s, f);
            if f == 0 {
                self.inflow = self.east.iter().map(|rec| rec[0]).sum();
            }
            if f == ni {
                self.outflow = self.east.iter().map(|rec| rec[0]).sum();
            }
            if f > r0 {
                let local = (f - 1 - r0) * nj..(f - r0) * nj;
                self.finish_row::<SECOND>(
                    s,
                    f - 1,
                    &mut h[local.clone()],
                    &mut hu[local.clone()],
                    &mut hv[local],
                );
            }
            std::mem::swap(&mut self.west, &mut self.east);
        }
    }

    /// Cell-centre states of row `r` (u = v = 0 in dry cells); notes the row's first cell with
    /// a NaN or a negative depth in `bad_input` (the values are read here anyway).
    #[inline(always)]
    fn load_centres(&mut self, s: &StageCtx, r: usize) {
        let nj = s.grid.nj;
        let q = s.input;
        let cells = r * nj..(r + 1) * nj;
        let cells_start = cells.start;
        let mut bad = false;
        let rows = q.h[cells.clone()]
            .iter()
            .zip(&q.hu[cells.clone()])
            .zip(&q.hv[cells.clone()])
            .zip(&s.grid.z_bed[cells]);
        for (p, (((&h, &hu), &hv), &z)) in self.centre[r % 3].iter_mut().zip(rows) {
            // `FlowState::is_valid`, on the values at hand (`!(h >= 0)` holds for a NaN too).
            bad |= !(h >= 0.0 && h < f64::INFINITY && hu.is_finite() && hv.is_finite());
            let (u, v) = if h > s.dry {
                let inv_h = 1.0 / h;
                (hu * inv_h, hv * inv_h)
            } else {
                (0.0, 0.0)
            };
            *p = FaceSide {
                h,
                eta: h + z,
                u,
                v,
            };
        }
        if bad {
            let first = (cells_start..cells_start + nj).find(|&c| !q.is_valid(c));
            self.bad_input = match (self.bad_input, first) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
    }

    /// Half the limited ξ-slopes of row `r`.
    #[inline(always)]
    fn slope_row(&mut self, s: &StageCtx, r: usize) {
        let (ni, nj) = (s.grid.ni, s.grid.nj);
        let (g, lim, z, m) = (s.g, s.limiter, &s.grid.z_bed, &s.grid.metrics);
        let q = &self.centre[r % 3];
        let out = &mut self.half_slope_i[r % 2];
        let half = |d: [f64; 4]| d.map(|x| 0.5 * x);
        if r > 0 && r + 1 < ni {
            let (a, b) = (&self.centre[(r - 1) % 3], &self.centre[(r + 1) % 3]);
            for j in 0..nj {
                let dir = [m.xi_nx[r * nj + j], m.xi_ny[r * nj + j]];
                out[j] = half(limited(
                    lim,
                    &a[j],
                    &q[j],
                    &b[j],
                    dir,
                    g,
                    s.dry,
                    s.jumps,
                    s.depth_change,
                ));
            }
        } else if ni > 1 && r == 0 && s.open_up {
            let nb = &self.centre[1];
            for j in 0..nj {
                let q_in = s.inflow_q.map_or(0.0, |v| v[j]);
                let (nx, ny) = (m.xi_nx[j], m.xi_ny[j]);
                let z_face = boundary::extrapolated_face_bed(z[j], Some(z[j + nj]));
                out[j] = half(boundary::inlet_slopes(
                    lim,
                    &q[j],
                    &nb[j],
                    q_in,
                    z_face,
                    s.inflow_depth,
                    nx,
                    ny,
                    g,
                ));
            }
        } else if ni > 1 && r + 1 == ni && s.open_down {
            let nb = &self.centre[(r - 1) % 3];
            for j in 0..nj {
                out[j] = half(boundary::outlet_slopes(&q[j], &nb[j]));
            }
        } else {
            out.fill([0.0; 4]);
        }
        if let Some(solid) = s.solid {
            for &j in &solid.flat_xi[r] {
                out[j] = [0.0; 4];
            }
        }
    }

    /// Eddy stresses of row `r`.
    #[inline(always)]
    fn stress_row(&mut self, s: &StageCtx, r: usize) {
        let ni = s.grid.ni;
        let eddy = s
            .eddy
            .expect("stresses are computed with eddy viscosity only");
        self.eddy_cells += s.grid.nj as u64;
        let west = if r > 0 {
            Some(&self.centre[(r - 1) % 3][..])
        } else {
            None
        };
        let east = if r + 1 < ni {
            Some(&self.centre[(r + 1) % 3][..])
        } else {
            None
        };
        eddy.stress_row(
            r,
            &s.inv_area[r * s.grid.nj..],
            west,
            &self.centre[r % 3],
            east,
            s.dry,
            &mut self.stress[r % 3],
        );
    }

    /// Fluxes of ξ-face row `f` into `self.east`.
    #[inline(always)]
    fn face_row<const SECOND: bool>(&mut self, s: &StageCtx, f: usize) {
        let (ni, nj, g) = (s.grid.ni, s.grid.nj, s.g);
        let m = &s.grid.metrics;
        let Block {
            centre,
            half_slope_i,
            east,
            ..
        } = self;
        // Every row cut to its length nj, so that indices below nj need no bounds check.
        let (centre, half_slope_i, east) = (
            centre.each_ref().map(|r| &r[..nj]),
            half_slope_i.each_ref().map(|r| &r[..nj]),
            &mut east[..nj],
        );
        // The east (+ξ) or west side of cell (r, j) at its ξ-faces.
        let side = |r: usize, j: usize, east_side: bool| -> FaceSide {
            let p = centre[r % 3][j];
            if !SECOND {
                return p;
            }
            p.towards(&half_slope_i[r % 2][j], east_side)
        };
        if f == 0 {
            for j in 0..nj {
                let (nx, ny, len) = (m.xi_nx[j], m.xi_ny[j], m.xi_len[j]);
                let (a, cell) = (side(0, j, false), &centre[0][j]);
                east[j] = match s.inflow_q {
                    None => wall::<SECOND>(&a, cell, true, nx, ny, len, g),
                    Some(q) => {
                        let z_face = inlet_face_bed(s.grid, j);
                        let depth = s.inflow_depth;
                        boundary::inlet_flux::<SECOND>(
                            &a, cell, q[j], z_face, depth, nx, ny, len, g,
                        )
                    }
                };
            }
        } else if f == ni {
            for j in 0..nj {
                let fi = ni * nj + j;
                let (nx, ny, len) = (m.xi_nx[fi], m.xi_ny[fi], m.xi_len[fi]);
                let (a, cell) = (side(ni - 1, j, true), &centre[(ni - 1) % 3][j]);
                let z_face = outlet_face_bed(s.grid, j);
                east[j] =
                    boundary::outlet_flux::<SECOND>(s.downstream, &a, cell, z_face, nx, ny, len, g);
            }
        } else {
            let (cl, cr) = (&centre[(f - 1) % 3], &centre[f % 3]);
            let (nx, ny, len) = (
                &m.xi_nx[f * nj..][..nj],
                &m.xi_ny[f * nj..][..nj],
                &m.xi_len[f * nj..][..nj],
            );
            for j in (0..nj).step_by(LANES) {
                let idx = lane_group(j, nj);
                let lanes = |v: &[f64]| idx.map(|j| v[j]);
                let (a, b) = (
                    // `from_fn` rather than `map`: the map's per-lane closure call stayed out
                    // of line (some 3 % of a step).
                    std::array::from_fn::<_, LANES, _>(|k| side(f - 1, idx[k], true)),
                    std::array::from_fn::<_, LANES, _>(|k| side(f, idx[k], false)),
                );
                let recs = faces::<SECOND, false>(
                    &a,
                    &b,
                    Some(&idx.map(|j| cl[j])),
                    Some(&idx.map(|j| cr[j])),
                    &lanes(nx),
                    &lanes(ny),
                    &lanes(len),
                    g,
                );
                for (k, rec) in recs.into_iter().enumerate().take(nj - j) {
                    east[j + k] = rec;
                }
            }
            if let Some(steps) = s.steps {
                for &j in &steps.xi_faces[f] {
                    east[j] = face::<SECOND, true>(
                        &side(f - 1, j, true),
                        &side(f, j, false),
                        Some(&cl[j]),
                        Some(&cr[j]),
                        nx[j],
                        ny[j],
                        len[j],
                        g,
                    );
                }
            }
            if let Some(solid) = s.solid {
                for &(j, wall_side) in &solid.xi_faces[f] {
                    east[j] = boundary::solid_wall::<SECOND>(
                        wall_side,
                        || (side(f - 1, j, true), cl[j]),
                        || (side(f, j, false), cr[j]),
                        nx[j],
                        ny[j],
                        len[j],
                        g,
                    );
                }
            }
        }
    }

    /// Row `r`: η-faces, residual, Euler update, drag, RK average and check, into the row's
    /// part of the output.
    #[inline(always)]
    fn finish_row<const SECOND: bool>(
        &mut self,
        s: &StageCtx,
        r: usize,
        h: &mut [f64],
        hu: &mut [f64],
        hv: &mut [f64],
    ) {
        let (ni, nj, g, dry, dt) = (s.grid.ni, s.grid.nj, s.g, s.dry, s.dt);
        let m = &s.grid.metrics;
        let Block {
            centre,
            half_slope_j,
            stress,
            west,
            east,
            eta_faces,
            residual,
            drag_k,
            first_bad,
            drag_cells,
            ..
        } = self;
        // Every row cut to its length, so that indices below it need no bounds check.
        let (p, half_slope_j, west, east) = (
            &centre[r % 3][..nj],
            &mut half_slope_j[..nj],
            &west[..nj],
            &east[..nj],
        );
        let (eta_faces, residual) = (&mut eta_faces[..nj + 1], &mut residual[..nj]);
        if SECOND {
            half_slope_j[0] = [0.0; 4];
            half_slope_j[nj - 1] = [0.0; 4];
            for j in 1..nj.saturating_sub(1) {
                let face = r * (nj + 1) + j;
                let dir = [m.eta_nx[face], m.eta_ny[face]];
                half_slope_j[j] = limited(
                    s.limiter,
                    &p[j - 1],
                    &p[j],
                    &p[j + 1],
                    dir,
                    g,
                    dry,
                    s.jumps,
                    s.depth_change,
                )
                .map(|x| 0.5 * x);
            }
            if let Some(solid) = s.solid {
                for &j in &solid.flat_eta[r] {
                    half_slope_j[j] = [0.0; 4];
                }
            }
        }
        // The side of cell (r, j) towards +η or −η.
        let side = |j: usize, north: bool| -> FaceSide {
            let c = p[j];
            if !SECOND {
                return c;
            }
            c.towards(&half_slope_j[j], north)
        };
        // η-faces of the row: walls at both banks, the interior ones in lane groups.
        let fr = r * (nj + 1);
        let (nx, ny, len) = (
            &m.eta_nx[fr..][..nj + 1],
            &m.eta_ny[fr..][..nj + 1],
            &m.eta_len[fr..][..nj + 1],
        );
        eta_faces[0] = wall::<SECOND>(&side(0, false), &p[0], true, nx[0], ny[0], len[0], g);
        eta_faces[nj] = wall::<SECOND>(
            &side(nj - 1, true),
            &p[nj - 1],
            false,
            nx[nj],
            ny[nj],
            len[nj],
            g,
        );
        // This lane-group loop and the step-face loop after it have the shape of the ξ-face
        // ones above and stay apart on purpose: the neighbours are (row f − 1, row f) there and
        // (cell j − 1, cell j) of one row here, and each is a hot loop kept whole for the
        // compiler; a shared generic over the indexing would hide which one runs.
        for j in (1..nj).step_by(LANES) {
            // Face j between cells j − 1 and j, for j = 1 .. nj − 1.
            let idx = lane_group(j - 1, nj - 1).map(|k| k + 1);
            let lanes = |v: &[f64]| idx.map(|j| v[j]);
            let (a, b) = (
                std::array::from_fn::<_, LANES, _>(|k| side(idx[k] - 1, true)),
                std::array::from_fn::<_, LANES, _>(|k| side(idx[k], false)),
            );
            let recs = faces::<SECOND, false>(
                &a,
                &b,
                Some(&idx.map(|j| p[j - 1])),
                Some(&idx.map(|j| p[j])),
                &lanes(nx),
                &lanes(ny),
                &lanes(len),
                g,
            );
            for (k, rec) in recs.into_iter().enumerate().take(nj - j) {
                eta_faces[j + k] = rec;
            }
        }
        if let Some(steps) = s.steps {
            for &j in &steps.eta_faces[r] {
                eta_faces[j] = face::<SECOND, true>(
                    &side(j - 1, true),
                    &side(j, false),
                    Some(&p[j - 1]),
                    Some(&p[j]),
                    nx[j],
                    ny[j],
                    len[j],
                    g,
                );
            }
        }
        if let Some(solid) = s.solid {
            for &(j, wall_side) in &solid.eta_faces[r] {
                eta_faces[j] = boundary::solid_wall::<SECOND>(
                    wall_side,
                    || (side(j - 1, true), p[j - 1]),
                    || (side(j, false), p[j]),
                    nx[j],
                    ny[j],
                    len[j],
                    g,
                );
            }
        }
        for j in 0..nj {
            let (w, e, south, north) = (&west[j], &east[j], &eta_faces[j], &eta_faces[j + 1]);
            residual[j] = [
                w[0] - e[0] + south[0] - north[0],
                w[3] + e[1] + south[3] + north[1],
                w[4] + e[2] + south[4] + north[2],
            ];
        }
        if let Some(eddy) = s.eddy {
            let west = if r > 0 {
                Some(&stress[(r - 1) % 3][..])
            } else {
                None
            };
            let east = if r + 1 < ni {
                Some(&stress[(r + 1) % 3][..])
            } else {
                None
            };
            eddy.add_divergence_row(r, west, &stress[r % 3], east, residual);
        }
        let cells = r * nj..(r + 1) * nj;
        let q = s.input;
        let (h0, hu0, hv0, inv_area) = (
            &q.h[cells.clone()],
            &q.hu[cells.clone()],
            &q.hv[cells.clone()],
            &s.inv_area[cells.clone()],
        );
        let base_none = s.base.is_none();
        for j in 0..nj {
            let (rate, dt_a) = (&residual[j], dt * inv_area[j]);
            let mut depth = h0[j] + dt_a * rate[0];
            // The predictor's output is the corrector's input, so it is clipped here; the
            // corrector's Euler part is only averaged with q^n, and its sum is clipped below.
            if base_none && depth < 0.0 && depth > -DEPTH_ROUNDOFF_M {
                depth = 0.0;
            }
            h[j] = depth;
            hu[j] = hu0[j] + dt_a * rate[1];
            hv[j] = hv0[j] + dt_a * rate[2];
        }
        if s.drag.is_empty() {
            zero_dry(h, hu, hv, dry);
        } else {
            drag_k.fill(0.0);
            *drag_cells += nj as u64;
            for term in s.drag {
                term.add_coefficient(cells.start, h, drag_k, s.simd);
            }
            apply_implicit_drag(drag_k, h, hu, hv, dt, dry);
        }
        if let Some(base) = s.base {
            let (hn, hun, hvn) = (
                &base.h[cells.clone()],
                &base.hu[cells.clone()],
                &base.hv[cells.clone()],
            );
            for j in 0..nj {
                h[j] = 0.5 * (h[j] + hn[j]);
                hu[j] = 0.5 * (hu[j] + hun[j]);
                hv[j] = 0.5 * (hv[j] + hvn[j]);
                if h[j] < 0.0 && h[j] > -DEPTH_ROUNDOFF_M {
                    h[j] = 0.0;
                }
            }
            zero_dry(h, hu, hv, dry);
        }
        desingularise_films(h, hu, hv, dry, s.film);
        if let Some(solid) = s.solid {
            // Their faces carry nothing into them; the banks and the eddy stresses may.
            for &j in &solid.solid_in_row[r] {
                (h[j], hu[j], hv[j]) = (0.0, 0.0, 0.0);
            }
        }
        if first_bad.is_none() {
            let vmax = s.max_speed;
            // |q| > vmax h compared squared: no `hypot` per cell.
            let bad = |j: usize| {
                let (h, qx, qy) = (h[j], hu[j], hv[j]);
                !(h.is_finite() && qx.is_finite() && qy.is_finite())
                    || h < 0.0
                    || (h > dry && qx * qx + qy * qy > (vmax * h) * (vmax * h))
            };
            *first_bad = (0..nj).find(|&j| bad(j)).map(|j| cells.start + j);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::{Error, Scene, Simulation};

    /// A small meander (2,304 cells) with every term a scene can switch on: Manning friction,
    /// eddy viscosity, riparian trees and piers; `ORDER` stands for the scheme order.
    pub(crate) const MEANDER: &str = r#"
[grid]
kind = "meander"
width_m = 50.0
cells_along = 96
cells_across = 24
theta0_deg = 30.0
wavelength_m = 500.0
bends = 2
straight_in_m = 100.0
straight_out_m = 100.0

[bed]
slope = 0.01

[flow]
manning_n = 0.04
order = ORDER
[flow.eddy_viscosity]
alpha = 0.07

[initial]
kind = "normal_depth"
spinup_s = 0.0

[boundaries.upstream]
kind = "discharge"
discharge_m3s = 200.0

[boundaries.downstream]
kind = "normal_depth"

[time]
end_s = 600.0

[output]
interval_s = 10.0

[[trees]]
s_from_m = 150.0
s_to_m = 400.0
n_from_m = 5.0
n_to_m = 25.0
stem_diameter_m = 0.2
density_per_m2 = 0.5

[[piers]]
s_m = 450.0
n_m = -5.0
width_m = 2.0
length_m = 5.0
"#;

    /// Runs 20 steps of the meander at `order` on a pool of `threads`, the stages cut into
    /// blocks of `block_rows` rows (more than one: run on the pool).
    fn run(order: u8, threads: usize, block_rows: usize) -> FlowState {
        run_with(order, threads, block_rows, Simd::detect())
    }

    /// [`run`] with the kernels of `simd`.
    fn run_with(order: u8, threads: usize, block_rows: usize, simd: Simd) -> FlowState {
        let text = MEANDER.replace("ORDER", &order.to_string());
        let scene = Scene::from_toml(&text, "<test meander>", std::path::Path::new(".")).unwrap();
        let mut sim = Simulation::new(scene).unwrap();
        let m = &mut sim.model;
        m.set_simd(simd);
        m.solver.partition(&m.grid, block_rows);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            for _ in 0..20 {
                let dt = m.stable_dt();
                m.step(dt).unwrap();
            }
        });
        m.state.clone()
    }

    fn assert_bitwise_equal(a: &FlowState, b: &FlowState, what: &str) {
        for (name, x, y) in [
            ("h", &a.h, &b.h),
            ("hu", &a.hu, &b.hu),
            ("hv", &a.hv, &b.hv),
        ] {
            assert_eq!(x.len(), y.len());
            let differ = x
                .iter()
                .zip(y)
                .filter(|(p, q)| p.to_bits() != q.to_bits())
                .count();
            assert_eq!(differ, 0, "{what}: {differ} cells of {name} differ");
        }
    }

    #[test]
    fn results_are_bitwise_identical_on_one_and_two_threads() {
        for order in [1, 2] {
            let one = run(order, 1, 5);
            let two = run(order, 2, 5);
            assert!(one.hu.iter().any(|&q| q != 0.0), "the flow must move");
            assert_bitwise_equal(&one, &two, &format!("order {order}, 1 vs 2 threads"));
        }
    }

    #[test]
    fn results_are_bitwise_identical_with_and_without_the_avx2_kernels() {
        // On a CPU without AVX2 both runs take the baseline kernels (and the helper checks
        // that the AVX2 ones are not chosen there).
        for order in [1, 2] {
            let (wide, narrow) =
                crate::simd::with_and_without_wide(|simd| run_with(order, 1, 5, simd));
            assert!(wide.hu.iter().any(|&q| q != 0.0), "the flow must move");
            assert_bitwise_equal(&wide, &narrow, &format!("order {order}, AVX2 vs baseline"));
        }
    }

    #[test]
    fn results_do_not_depend_on_how_the_grid_is_cut_into_blocks() {
        // One block (no recomputed rows), one row per block (every row recomputed by its
        // downstream neighbour) and an uneven cut.
        for order in [1, 2] {
            let whole = run(order, 2, 96);
            for rows in [1, 7] {
                assert_bitwise_equal(
                    &whole,
                    &run(order, 2, rows),
                    &format!("order {order}, blocks of {rows} rows"),
                );
            }
        }
    }

    #[test]
    fn the_eddy_viscosity_limits_the_first_step() {
        // A viscosity 10⁴ times the usual makes the diffusion limit the binding one. It is
        // that of the state the step starts from: the first step is limited too, and by the
        // same rule as every other (it was the limit of the last stage's input, ∞ before the
        // first step).
        let text = MEANDER
            .replace("ORDER", "2")
            .replace("alpha = 0.07", "alpha = 700.0");
        let scene = Scene::from_toml(&text, "<test meander>", std::path::Path::new(".")).unwrap();
        let mut sim = Simulation::new(scene).unwrap();
        let m = &mut sim.model;
        for _ in 0..3 {
            let dry = m.solver.params.dry_depth;
            let limit = m.solver.eddy.as_ref().unwrap().dt_limit(&m.state, dry);
            let dt = m.stable_dt();
            assert_eq!(dt, limit, "the diffusion limit binds");
            m.step(dt).unwrap();
        }
    }

    #[test]
    fn a_bad_state_written_from_outside_is_reported_with_its_cell_and_time() {
        let text = MEANDER.replace("ORDER", "2");
        let scene = Scene::from_toml(&text, "<test meander>", std::path::Path::new(".")).unwrap();
        let mut sim = Simulation::new(scene).unwrap();
        let m = &mut sim.model;
        let nj = m.grid.nj;
        for (i, j, h, hu) in [(40, 7, -0.01, 0.0), (3, 20, 1.0, f64::NAN)] {
            let c = i * nj + j;
            let kept = (m.state.h[c], m.state.hu[c]);
            (m.state.h[c], m.state.hu[c]) = (h, hu);
            let before = m.state.clone();
            let t = m.time_s;
            let err = m.step(1e-3).unwrap_err();
            match &err {
                Error::Numerical {
                    time_s,
                    i: ei,
                    j: ej,
                    message,
                } => {
                    assert_eq!((*ei, *ej), (i, j), "{err}");
                    assert_eq!(*time_s, t, "{err}");
                    assert!(message.contains("start of the step"), "{err}");
                }
                e => panic!("{e}"),
            }
            assert_eq!(m.state.h.len(), before.h.len());
            assert!(m.state.h[c] == h || h.is_nan());
            (m.state.h[c], m.state.hu[c]) = kept;
            m.step(1e-3).unwrap();
        }
    }

    #[test]
    fn failed_step_leaves_the_state_as_it_was() {
        let text = MEANDER.replace("ORDER", "2");
        let mut sim = Simulation::new(
            Scene::from_toml(&text, "<test meander>", std::path::Path::new(".")).unwrap(),
        )
        .unwrap();
        let m = &mut sim.model;
        let before = m.state.clone();
        // A speed limit below the flow's: the corrector's check rejects the step.
        let limit = m.solver.params.max_speed;
        m.solver.params.max_speed = 1e-3;
        let dt = m.stable_dt();
        let err = m.step(dt).unwrap_err();
        assert!(matches!(err, Error::Numerical { .. }), "{err}");
        assert_bitwise_equal(&before, &m.state, "state after a failed step");
        // And the solver still works from there.
        m.solver.params.max_speed = limit;
        let dt = m.stable_dt();
        m.step(dt).unwrap();
    }
}
