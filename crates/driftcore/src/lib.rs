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
pub(crate) mod roots;
pub mod scene;
pub(crate) mod simd;
pub mod simulation;
pub mod verify;

/// What the unit tests of several modules share.
#[cfg(test)]
pub(crate) mod test_util {
    /// Seeded uniform numbers in [0, 1) (a 64-bit LCG).
    pub(crate) fn lcg(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The next number in [0, 1) of the xorshift64 sequence of state `s`.
    pub(crate) fn xorshift_next(s: &mut u64) -> f64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The number the environment variable `name` holds, or `default` when it is unset or
    /// not a number (the tests' optional durations and counts).
    pub(crate) fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
        env_number(name).unwrap_or(default)
    }

    /// The number the environment variable `name` holds, if any.
    pub(crate) fn env_number<T: std::str::FromStr>(name: &str) -> Option<T> {
        std::env::var(name).ok().and_then(|s| s.parse().ok())
    }

    /// Seeded uniform numbers in [0, 1) (xorshift64).
    pub(crate) fn xorshift(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || xorshift_next(&mut s)
    }
}

pub use coupling::Driftwood;
pub use diagnostics::LogStatus;
pub use error::{Error, Result};
pub use model::Model;
pub use scene::Scene;
pub use simulation::{Progress, RunSummary, Simulation};
