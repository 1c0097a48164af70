//! Boundary-fitted structured grids.
//!
//! A grid has `ni × nj` quadrilateral cells and `(ni+1) × (nj+1)` nodes. Index `i` (ξ) runs
//! downstream, `j` (η) from the left bank (looking downstream) to the right bank. Cells are
//! flattened as `i * nj + j`, nodes as `i * (nj + 1) + j`.
//!
//! - [`curvilinear`]: the grid itself (nodes, cells, channel coordinates, bed);
//! - [`metrics`]: areas, face normals × lengths, ξ_x, ξ_y, η_x, η_y, J (computed once);
//! - [`generators`]: straight channel, sine-generated meander, Kinoshita curve, file;
//! - [`polyline`]: bank lines and centrelines from CSV or GeoJSON;
//! - [`fitted`]: grids fitted between bank lines or around a centreline (transfinite
//!   interpolation and elliptic smoothing);
//! - [`cgns`]: the grid, bed and roughness of an iRIC / Nays2DH CGNS file;
//! - [`quality`]: orthogonality, aspect ratio, growth ratio, cell areas;
//! - [`survey`]: beds from surveyed cross-sections and from GeoTIFF rasters;
//! - [`stretching`]: nodes clustered around stations (fine cells around resolved piers);
//! - [`bed`]: bed elevation = slope + transverse shape (point bar) + verification features;
//! - [`locate`]: point → cell and local coordinates, and interpolation of cell fields.
pub(crate) mod bed;
pub(crate) mod cgns;
pub(crate) mod curvilinear;
pub(crate) mod fitted;
pub mod generators;
pub(crate) mod locate;
pub(crate) mod metrics;
pub(crate) mod polyline;
pub(crate) mod quality;
pub(crate) mod stretching;
pub(crate) mod survey;

pub use bed::{BedFeature, BedSpec, PointBar};
pub use curvilinear::Grid;
pub use generators::{Centreline, Clustering, GridSpec};
pub use metrics::Metrics;
pub(crate) use quality::GridQuality;
