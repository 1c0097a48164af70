//! The model: the physics and its state — flow, obstacles and (when the scene has them) the
//! driftwood — and one step of the whole of it. Run control lives in [`crate::simulation`].
use crate::coupling::Driftwood;
use crate::error::{Error, Result};
use crate::flow::{FlowSolver, FlowState};
use crate::grid::Grid;
use std::time::Instant;

/// A bridge pier (an oriented rectangle) in world and channel coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Pier {
    pub x: f64,
    pub y: f64,
    /// Direction of the pier's long axis (the local channel direction) [rad].
    pub angle_rad: f64,
    pub width_m: f64,
    pub length_m: f64,
    pub s_m: f64,
    pub n_m: f64,
}

/// A riparian tree zone and the cells it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeZone {
    pub s_from_m: f64,
    pub s_to_m: f64,
    pub n_from_m: f64,
    pub n_to_m: f64,
    pub stem_diameter_m: f64,
    pub density_per_m2: f64,
    pub cells: Vec<usize>,
}

/// Flow fields derived from the state, for output and bindings.
#[derive(Clone, Debug, Default)]
pub struct DerivedFields {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub level: Vec<f64>,
    /// Contravariant velocities U = ξ_x u + ξ_y v, V = η_x u + η_y v (eq. 14) [cells/s].
    pub u_contra: Vec<f64>,
    pub v_contra: Vec<f64>,
}

/// Wall-clock seconds spent in each part of [`Model::step`] since the model was built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTiming {
    /// The flow solver (all stages, sources, boundaries).
    pub flow_s: f64,
    /// The DEM sub-steps of the driftwood, drag sampling included.
    pub dem_s: f64,
    /// Handing the drag impulses back to the flow.
    pub reaction_s: f64,
}

#[derive(Debug)]
pub struct Model {
    pub grid: Grid,
    pub state: FlowState,
    pub solver: FlowSolver,
    /// Simulated time [s].
    pub time_s: f64,
    /// Water density ρ [kg/m³].
    pub rho: f64,
    /// Manning n [s m^-1/3] (0 = no friction).
    pub manning_n: f64,
    pub piers: Vec<Pier>,
    pub trees: Vec<TreeZone>,
    /// Water volume at t = 0 [m³], for the mass budget.
    pub initial_volume_m3: f64,
    /// The driftwood, when the scene has logs (None: no DEM, no reaction term).
    pub dem: Option<Driftwood>,
    /// Where [`Model::step`] spent its time.
    pub timing: StepTiming,
}

impl Model {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grid: Grid,
        state: FlowState,
        solver: FlowSolver,
        rho: f64,
        manning_n: f64,
        piers: Vec<Pier>,
        trees: Vec<TreeZone>,
        dem: Option<Driftwood>,
    ) -> Model {
        let initial_volume_m3 = state.volume(&grid.metrics.area);
        Model {
            grid,
            state,
            solver,
            time_s: 0.0,
            rho,
            manning_n,
            piers,
            trees,
            initial_volume_m3,
            dem,
            timing: StepTiming::default(),
        }
    }

    /// Largest stable flow step now [s].
    pub fn stable_dt(&self) -> f64 {
        self.solver.stable_dt(&self.grid, &self.state)
    }

    /// Advances the whole physics by `dt` [s].
    pub fn step(&mut self, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::arg("dt", dt, "a finite step > 0 s"));
        }
        let dry = self.solver.params.dry_depth;
        if let Some(d) = self.dem.as_mut() {
            let t0 = Instant::now();
            d.advance(&self.grid, &self.state, dt, dry)?;
            self.timing.dem_s += t0.elapsed().as_secs_f64();
        }
        let t0 = Instant::now();
        self.solver
            .step(&self.grid, &mut self.state, dt, self.time_s)?;
        self.timing.flow_s += t0.elapsed().as_secs_f64();
        if let Some(d) = self.dem.as_mut() {
            let t0 = Instant::now();
            d.apply_reaction(&self.grid, &mut self.state, self.rho, dry);
            self.timing.reaction_s += t0.elapsed().as_secs_f64();
        }
        self.time_s += dt;
        Ok(())
    }

    /// Advances the flow alone (spin-up: the logs come after it).
    pub fn step_flow(&mut self, dt: f64) -> Result<()> {
        let t0 = Instant::now();
        self.solver
            .step(&self.grid, &mut self.state, dt, self.time_s)?;
        self.timing.flow_s += t0.elapsed().as_secs_f64();
        self.time_s += dt;
        Ok(())
    }

    /// Supplies the logs that come at once, into the current flow, and aligns the DEM clock.
    pub fn supply_initial_logs(&mut self) -> Result<()> {
        let dry = self.solver.params.dry_depth;
        if let Some(d) = self.dem.as_mut() {
            d.system.set_time(self.time_s);
            d.supply_initial(&self.grid, &self.state, dry)?;
        }
        Ok(())
    }

    /// Restarts the clock and the budgets (after a spin-up).
    pub fn reset_clock(&mut self) {
        self.time_s = 0.0;
        self.timing = StepTiming::default();
        self.solver.volumes = Default::default();
        self.initial_volume_m3 = self.state.volume(&self.grid.metrics.area);
    }

    /// Relative water-volume error: (V − V₀ − in + out) / max(V₀, in, tiny).
    pub fn mass_error(&self) -> f64 {
        let v = self.state.volume(&self.grid.metrics.area);
        let b = self.solver.volumes;
        let scale = self.initial_volume_m3.max(b.inflow_m3).max(1e-300);
        (v - self.initial_volume_m3 - b.inflow_m3 + b.outflow_m3) / scale
    }

    /// u, v, water level and contravariant U, V per cell.
    pub fn derived(&self, out: &mut DerivedFields) {
        let nc = self.grid.n_cells();
        let dry = self.solver.params.dry_depth;
        let m = &self.grid.metrics;
        for v in [
            &mut out.u,
            &mut out.v,
            &mut out.level,
            &mut out.u_contra,
            &mut out.v_contra,
        ] {
            v.resize(nc, 0.0);
        }
        for c in 0..nc {
            let (u, v) = self.state.velocity(c, dry);
            out.u[c] = u;
            out.v[c] = v;
            out.level[c] = self.state.h[c] + self.grid.z_bed[c];
            out.u_contra[c] = m.xi_x[c] * u + m.xi_y[c] * v;
            out.v_contra[c] = m.eta_x[c] * u + m.eta_y[c] * v;
        }
    }

    /// Names of the physics terms that this model evaluates each step.
    pub fn active_terms(&self) -> Vec<String> {
        let mut t = vec![format!(
            "shallow water ({} order, HLLC + hydrostatic reconstruction)",
            if self.solver.params.order == crate::flow::Order::Second {
                "second"
            } else {
                "first"
            }
        )];
        t.extend(self.solver.drag.iter().map(|d| d.name().to_string()));
        if self.solver.eddy.is_some() {
            t.push("eddy viscosity (eq. 21)".into());
        }
        if let Some(d) = &self.dem {
            let sys = &d.system;
            t.push(format!(
                "driftwood DEM (eqs. 1-10): {} log classes, {} logs to supply, {} obstacles, {} wall segments, dt_dem {:.3e} s (limit {:.3e} s)",
                sys.classes().len(),
                d.slot_class.len(),
                sys.obstacles().len(),
                sys.walls().len(),
                sys.dt_dem(),
                sys.dt_limit()
            ));
            for (c, shape) in sys.classes().iter().zip(sys.shapes()) {
                t.push(format!(
                    "  log class \"{}\": L = {} m, d = {} m, {} elements, σ/ρ = {}, mass {:.1} kg, draft {:.3} m, C_D = {}",
                    c.name, c.length_m, c.diameter_m, shape.n_elements, c.density_ratio, shape.body_mass, shape.draft_m, c.drag_coefficient
                ));
            }
            t.push("driftwood reaction on the flow (eqs. 18-20, first term)".into());
        }
        t
    }
}
