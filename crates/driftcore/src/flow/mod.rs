//! Depth-averaged shallow-water flow (eqs. 11–21) on the boundary-fitted grid.
//!
//! - [`state`]: h, hu, hv per cell (plain data);
//! - [`params`]: the solver's numerical parameters;
//! - [`riemann`]: the HLLC flux (pure);
//! - [`reconstruction`]: MUSCL limiters and the hydrostatic reconstruction;
//! - [`face`]: the flux through one face (reconstruction, rotation, HLLC, bed term; pure);
//! - [`boundary`]: inflow, outflow and wall conditions as ghost states;
//! - [`sources`]: friction, vegetation, piers, eddy viscosity, external momentum;
//! - [`solid`]: solid cells (resolved piers) and the wall faces around them;
//! - [`step`]: the faces on bed steps and the stationary contact there;
//! - [`cfl`]: the time step;
//! - [`solver`]: the stage loop and its scratch buffers.
pub mod boundary;
pub mod cfl;
pub mod face;
pub mod params;
pub mod reconstruction;
pub(crate) mod riemann;
pub mod solid;
pub mod solver;
pub mod sources;
pub mod state;
pub mod step;

pub(crate) use boundary::Regime;
pub use boundary::{BoundaryVolumes, Downstream, Hydrograph, InflowDepth, Upstream};
pub use cfl::CflRule;
pub use params::{FlowParams, Order};
pub use reconstruction::Limiter;
pub use solid::SolidCells;
pub use solver::FlowSolver;
pub use sources::SourceWork;
pub use state::FlowState;
pub use step::{BedSteps, StepFaces};
