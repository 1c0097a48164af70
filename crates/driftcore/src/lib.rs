//! driftcore — Shimizu & Osada (2008): depth-averaged shallow-water flow on a boundary-fitted
//! grid, coupled both ways to driftwood logs simulated with the Distinct Element Method.
//!
//! Data flows downward: scene → model → (flow, dem, coupling) → grid.
//!
//! The public surface is what the CLI, driftpy, tests/ and benches/ use; the rest is
//! `pub(crate)`.
pub mod analytic;
pub(crate) mod checkpoint;
pub(crate) mod coupling;
pub mod dem;
pub mod diagnostics;
pub mod ensemble;
pub(crate) mod error;
pub mod flow;
pub mod grid;
pub mod model;
pub mod output;
pub mod output_layout;
pub mod scene;
pub(crate) mod simd;
pub mod simulation;
pub mod verify;

pub use coupling::Driftwood;
pub use diagnostics::LogStatus;
pub use error::{Error, Result};
pub use model::Model;
pub use scene::Scene;
pub use simulation::{Progress, RunSummary, Simulation};
