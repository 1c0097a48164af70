//! driftplot — PNG figures of driftwood runs, drawn with `plotters` into an RGB buffer and
//! encoded with the pure-Rust `png` crate. Text uses a font compiled into the binary
//! ([`font`]), so no system font, fontconfig or other system library is needed.
//!
//! The crate knows nothing of HDF5 or the solver: callers hand it plain vectors.
//! - [`chart::line_chart`]: named series against x, linear or log axes, legend, error bars
//!   (accumulation rate against time, work-precision diagrams, probabilities with
//!   confidence intervals);
//! - [`plan::plan_view`]: the curvilinear grid's cells filled by a field, with a colour
//!   bar, equal aspect ratio, dry cells grey, piers, and logs drawn as their element circles
//!   coloured by state; several panels (times) stacked in one figure.
//!
//! Every figure is returned as an [`Image`]; [`Image::save_png`] writes it atomically.
pub mod axis;
mod canvas;
pub mod chart;
pub mod colormap;
mod error;
pub mod font;
mod image;
pub mod plan;

pub use chart::{line_chart, Axis, LineChart, Series, SeriesStyle};
pub use colormap::Colormap;
pub use error::{Error, Result};
pub use image::Image;
pub use plan::{plan_view, LogKind, LogShape, PlanPanel, PlanView};

/// Default colours of series, in order (the Tableau 10 palette).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// `"name [unit]"`, or just the name for a dimensionless unit (`""` or `"1"`).
pub fn label_with_unit(name: &str, unit: &str) -> String {
    match unit.trim() {
        "" | "1" | "-" => name.to_string(),
        u => format!("{name} [{u}]"),
    }
}
