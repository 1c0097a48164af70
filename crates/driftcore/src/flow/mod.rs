//! Depth-averaged shallow-water flow (eqs. 11–21) on the boundary-fitted grid.
//!
//! - [`state`]: h, hu, hv per cell (plain data);
//! - [`riemann`]: the HLLC flux (pure);
//! - [`reconstruction`]: MUSCL limiters and the hydrostatic reconstruction;
//! - [`boundary`]: inflow, outflow and wall conditions;
//! - [`sources`]: friction, vegetation, piers, eddy viscosity, external momentum;
//! - [`solid`]: solid cells (resolved piers) and the wall faces around them;
//! - [`step`]: the faces on bed steps and the stationary contact there;
//! - [`solver`]: stages, CFL, scratch buffers.
pub mod boundary;
pub mod reconstruction;
pub mod riemann;
pub mod solid;
pub mod solver;
pub mod sources;
pub mod state;
pub mod step;

pub use boundary::{Downstream, Hydrograph, InflowDepth, Regime, Upstream};
pub use reconstruction::Limiter;
pub use solid::SolidCells;
pub use solver::{BoundaryVolumes, CflRule, FlowParams, FlowSolver, Order, SourceWork};
pub use state::FlowState;
pub use step::{BedSteps, StepFaces};
