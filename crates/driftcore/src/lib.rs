//! driftcore — Shimizu & Osada (2008): depth-averaged shallow-water flow on a boundary-fitted
//! grid, coupled both ways to driftwood logs simulated with the Distinct Element Method.
//!
//! Data flows downward: scene → model → (flow, dem, coupling) → grid.
pub mod analytic;
pub mod checkpoint;
pub mod coupling;
pub mod dem;
pub mod diagnostics;
pub mod ensemble;
pub mod error;
pub mod flow;
pub mod grid;
pub mod model;
pub mod output;
pub mod output_layout;
pub mod scene;
pub mod simd;
pub mod simulation;
pub mod verify;

pub use diagnostics::LogStatus;
pub use error::{Error, Result};
pub use model::Model;
pub use scene::Scene;
pub use simulation::{Progress, RunSummary, Simulation};
