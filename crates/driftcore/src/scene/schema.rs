//! A scene is a TOML file, one table per concern: the grid, the bed, the flow, the initial
//! state, the boundaries, the time, the output, piers, riparian trees, driftwood and the DEM.
//! The doc comments of the schema, `crates/driftcore/src/scene/schema.rs`, are this
//! reference: `docs/scenes.md` is generated from them by `tests/scene_reference.rs`
//! (`DRIFTWOOD_BLESS=1 cargo test --release --test scene_reference`), which fails when the
//! two differ. Each key states its unit, its meaning and its default (in the code, or a
//! sentence `Default: ...` of its doc comment), or that it is required.
//!
//! Units are SI, and a key's name ends in its unit: `_m` metres, `_s` seconds, `_ms` m/s,
//! `_m3s` m³/s, `_m2s` m²/s, `_deg` degrees. Channel coordinates: `s` along the centreline
//! from the upstream end, `n` across it, positive towards the left bank (looking downstream).
//! Paths of files are relative to the scene file.
//!
//! Unknown keys are errors (`deny_unknown_fields`) that name the key and the nearest allowed
//! one. Values are checked when the scene is built (`driftwood check` does it without running),
//! and an error names the file, the line, the key, the value and what is allowed
//! (docs/limits.md). On the command line (`driftwood run --set KEY=VALUE`) and in Python
//! (`Scene.with_override`) a key is dotted, with an index into an array of tables:
//! `grid.cells_along`, `piers[0].width_m`, `driftwood.classes[0].branches[1].angle_deg`.
use serde::{Deserialize, Deserializer};

/// A `[a, b]` pair that refuses arrays of any other length (serde's fixed-size arrays ignore
/// extra elements).
fn exact_pair<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    pair_of(&v).map_err(serde::de::Error::custom)
}

fn pair_of(v: &[f64]) -> Result<[f64; 2], String> {
    match v {
        [a, b] => Ok([*a, *b]),
        _ => Err(format!(
            "expected an array of exactly 2 numbers, found {} of them",
            v.len()
        )),
    }
}

/// A list of `[a, b]` rows, each exactly two numbers: [time_s, discharge_m3s].
fn exact_pairs<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    pairs_of(d, "[time_s, discharge_m3s]")
}

/// [`exact_pairs`] of [station_m, width_m].
fn station_widths<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    pairs_of(d, "[station_m, width_m]")
}

fn pairs_of<'de, D: Deserializer<'de>>(
    d: D,
    row_form: &str,
) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    let rows = Option::<Vec<Vec<f64>>>::deserialize(d)?;
    rows.map(|rows| {
        rows.iter()
            .enumerate()
            .map(|(k, r)| {
                pair_of(r).map_err(|e| {
                    serde::de::Error::custom(format!("row {} (from 1): {e}: {row_form}", k + 1))
                })
            })
            .collect()
    })
    .transpose()
}

fn d_width() -> f64 {
    50.0
}
fn d_cells_along() -> usize {
    200
}
fn d_cells_across() -> usize {
    20
}
fn d_theta0() -> f64 {
    30.0
}
fn d_wavelength() -> f64 {
    500.0
}
fn d_bends() -> usize {
    4
}
fn d_g() -> f64 {
    9.81
}
fn d_rho() -> f64 {
    1000.0
}
fn d_order() -> u8 {
    2
}
fn d_cfl() -> f64 {
    0.45
}
fn d_dry() -> f64 {
    1e-9
}
fn d_film() -> f64 {
    1e-7
}
fn d_max_speed() -> f64 {
    1000.0
}
fn d_alpha() -> f64 {
    0.07
}
fn d_interval() -> f64 {
    10.0
}
fn d_spinup_tol() -> f64 {
    1e-5
}
fn d_pier_cd() -> f64 {
    1.2
}
fn d_tree_cd() -> f64 {
    1.0
}
fn d_one() -> f64 {
    1.0
}
fn d_thacker_a() -> f64 {
    1.0
}
fn d_thacker_h0() -> f64 {
    0.1
}
fn d_thacker_eta() -> f64 {
    0.5
}
fn d_thacker_l() -> f64 {
    4.0
}

/// The whole scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Free text shown by `driftwood check` and stored in the output.
    #[serde(default)]
    pub title: String,
    /// The planform and its cells.
    pub grid: GridSection,
    /// The bed: slope, point bars, verification features, or a surveyed bed.
    #[serde(default)]
    pub bed: BedSection,
    /// Physics and numerics of the water.
    #[serde(default)]
    pub flow: FlowSection,
    /// The water at t = 0, and the spin-up to a steady flow.
    pub initial: InitialSection,
    /// Inflow and outflow; the banks are slip walls.
    pub boundaries: BoundariesSection,
    /// Duration and flow time step.
    pub time: TimeSection,
    /// What the output file holds and how often.
    #[serde(default)]
    pub output: OutputSection,
    /// Bridge piers: drag on the flow (eq. 19–20) and obstacles for the logs.
    #[serde(default)]
    pub piers: Vec<PierSection>,
    /// Riparian tree zones: vegetation drag (eq. 19–20) and fixed circles for the logs.
    #[serde(default)]
    pub trees: Vec<TreeSection>,
    /// Driftwood: log classes and their supply. Absent: no DEM, no reaction term.
    pub driftwood: Option<DriftwoodSection>,
    /// Contact model and time step of the DEM (defaults documented on each key).
    #[serde(default)]
    pub dem: DemSection,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GridKind {
    /// A straight channel of `length_m` (+ `straight_in_m` + `straight_out_m`).
    Straight,
    /// A sine-generated meander, θ(s) = θ₀ sin(2πs/λ) (Langbein & Leopold), `bends` half
    /// wavelengths between straight reaches.
    Meander,
    /// A Kinoshita curve: the meander with skewness J_s and flatness J_f.
    Kinoshita,
    /// Nodes and bed from a text file (`path`): first data line `ni nj`, then (ni+1)(nj+1)
    /// lines `x y z_b`, i-major (i downstream, j from the left bank); `#` starts a comment.
    File,
    /// Fitted between two bank lines (`left_bank`, `right_bank`; GeoJSON or CSV).
    Banks,
    /// Fitted around a centreline (`path`) with a width (`width_m`, `widths_m` or a third
    /// CSV column).
    Centreline,
    /// The grid of an iRIC / Nays2DH project file (`path`, CGNS/HDF5):
    /// `/iRIC/iRICZone/GridCoordinates/CoordinateX, CoordinateY`, `GridConditions/Elevation`
    /// (bed at the nodes) and, where present, `GridConditions/roughness` (Manning n per node or
    /// cell, which then replaces `flow.manning_n`; the boundaries take its mean); j is reversed
    /// when the file's runs from the right bank.
    Cgns,
}

impl GridKind {
    /// Whether the grid is generated from the section's numbers alone (no file to read).
    pub(crate) fn is_generated(self) -> bool {
        matches!(
            self,
            GridKind::Straight | GridKind::Meander | GridKind::Kinoshita
        )
    }
}

/// `[grid]`: the planform and its cells: generated (straight, meander, Kinoshita), read from
/// a node file or an iRIC project, or fitted between bank lines or around a centreline
/// (docs/reach.md).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    /// How the grid is made.
    pub kind: GridKind,
    /// Straight channel: centreline length [m], not counting `straight_in_m` and
    /// `straight_out_m`; refused for the other kinds. Required for `kind = "straight"`.
    pub length_m: Option<f64>,
    /// Channel width [m]; 50 (the paper).
    #[serde(default = "d_width")]
    pub width_m: f64,
    /// Cells along the channel (i); 200.
    #[serde(default = "d_cells_along")]
    pub cells_along: usize,
    /// Cells across the channel (j); 20.
    #[serde(default = "d_cells_across")]
    pub cells_across: usize,
    /// Meander / Kinoshita: maximum angle θ₀ between centreline and valley axis [deg]; 30.
    #[serde(default = "d_theta0")]
    pub theta0_deg: f64,
    /// Meander / Kinoshita: wavelength λ along the centreline [m]; 500.
    #[serde(default = "d_wavelength")]
    pub wavelength_m: f64,
    /// Meander / Kinoshita: number of bends (half wavelengths); 4.
    #[serde(default = "d_bends")]
    pub bends: usize,
    /// Kinoshita skewness J_s [-]; 0.
    #[serde(default)]
    pub skewness: f64,
    /// Kinoshita flatness J_f [-]; 0.
    #[serde(default)]
    pub flatness: f64,
    /// Straight reach before the bends [m]; 0.
    #[serde(default)]
    pub straight_in_m: f64,
    /// Straight reach after the bends [m]; 0.
    #[serde(default)]
    pub straight_out_m: f64,
    /// Interior node distortion, fraction of a cell [-]; 0 (verification: results must not
    /// depend on it).
    #[serde(default)]
    pub distortion: f64,
    /// World position of the upstream end of the centreline [m]; [0, 0].
    #[serde(default, deserialize_with = "exact_pair")]
    pub origin_m: [f64; 2],
    /// `file`: the node file (format under `kind`); `centreline`: the centreline, GeoJSON or
    /// CSV `x,y` or `x,y,width_m`, from upstream to downstream; `cgns`: the iRIC project file.
    /// Relative to the scene file. Required for `kind = "file"`, `"centreline"` and `"cgns"`.
    pub path: Option<String>,
    /// `banks`: the left bank line (looking downstream), from upstream to downstream: GeoJSON
    /// (a LineString, a Feature, or a FeatureCollection whose features carry
    /// `properties.bank = "left"` / `"right"`, so one file can hold both banks) or CSV `x,y`.
    /// Relative to the scene file. Required for `kind = "banks"`.
    pub left_bank: Option<String>,
    /// `banks`: the right bank line, as `left_bank` (it may be the same GeoJSON file).
    /// Required for `kind = "banks"`.
    pub right_bank: Option<String>,
    /// `centreline`: the width per station, [[station_m, width_m], ...] along the centreline,
    /// linear in between. Default: `width_m` everywhere (or the CSV's third column).
    #[serde(default, deserialize_with = "station_widths")]
    pub widths_m: Option<Vec<[f64; 2]>>,
    /// `banks` / `centreline`: target cell side [m] instead of `cells_along` / `cells_across`
    /// (giving both is an error). Default: the cell counts.
    pub cell_size_m: Option<f64>,
    /// `banks` / `centreline`: most sweeps of the elliptic (Winslow) smoothing of the
    /// transfinite grid, which stop earlier when no node moves 1e-6 of the smallest side;
    /// 0 keeps the transfinite interpolation; 2000.
    #[serde(default = "d_smoothing")]
    pub smoothing_iterations: usize,
    /// Nodes clustered along the centreline around stations s [m] (generated and fitted grids;
    /// for fitted grids s along the midline of the banks); uniform when absent.
    pub cluster_along: Option<ClusterSection>,
    /// Nodes clustered across the channel around stations n [m] (+ = left bank; for fitted
    /// grids n across the mean width); uniform when absent.
    pub cluster_across: Option<ClusterSection>,
}

/// `[grid.cluster_along]` / `[grid.cluster_across]`: fine cells around stations, growing by a
/// smooth ratio away from them; the cell count stays `cells_along` / `cells_across`
/// (`grid::stretching`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusterSection {
    /// Stations where the cells are finest [m]: s along the centreline, or n across (+ = left
    /// bank).
    pub stations_m: Vec<f64>,
    /// Cell size at the stations [m].
    pub cell_m: f64,
    /// Ratio of neighbouring cell sizes away from the fine zones [-]; 1.1 (a smooth grid keeps
    /// the second-order scheme second order).
    #[serde(default = "d_growth")]
    pub growth: f64,
    /// Half-width of the zone of uniform fine cells around each station [m]; 0.
    #[serde(default)]
    pub uniform_m: f64,
}
fn d_growth() -> f64 {
    1.1
}
fn d_smoothing() -> usize {
    2000
}

/// `[bed]`: slope, point bar, features, or a surveyed bed.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSection {
    /// Longitudinal bed slope along the centreline [-]; 0. The paper: 1/100.
    #[serde(default)]
    pub slope: f64,
    /// Bed elevation at the outlet [m]; 0.
    #[serde(default)]
    pub outlet_elevation_m: f64,
    /// A point bar on the inner bank of each bend.
    pub point_bar: Option<PointBarSection>,
    /// Bed shapes added to the plane bed (the verification cases).
    #[serde(default)]
    pub features: Vec<BedFeatureSection>,
    /// A bed from surveyed cross-sections (`grid::survey`); replaces the plane bed, so
    /// `slope` and `outlet_elevation_m` stay 0.
    pub cross_sections: Option<CrossSectionsSection>,
    /// A bed from a GeoTIFF raster (`grid::survey`); replaces the plane bed, so `slope` and
    /// `outlet_elevation_m` stay 0.
    pub raster: Option<RasterSection>,
}

/// `[bed.cross_sections]`: surveyed sections, interpolated along the thalweg between them
/// (`grid::survey`; exact for a prismatic channel).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSectionsSection {
    /// CSV of `station_m, offset_m, elevation_m` rows (s along the centreline, n + = left),
    /// sections from upstream to downstream. Relative to the scene file. Required.
    pub path: String,
}

/// `[bed.raster]`: a bed elevation raster, sampled bilinearly at the cell centroids; a cell
/// outside the raster or on no-data is an error.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RasterSection {
    /// A single-band GeoTIFF of bed elevation [m] (float or integer samples; uncompressed,
    /// deflate or LZW). Relative to the scene file.
    pub path: String,
    /// The projected CRS of the raster and of the grid's coordinates, "EPSG:code" (metres)
    /// or "local"; a CRS in degrees, or a raster in another CRS, is refused.
    pub crs: String,
}

/// `[bed.point_bar]`: a bar on the inner bank of each bend, its height proportional to the
/// local curvature of the centreline and falling linearly from the inner bank to zero at
/// `extent` × the width.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointBarSection {
    /// Height at the inner bank of the sharpest bend [m].
    pub height_m: f64,
    /// Fraction of the width covered from the inner bank (0, 1]; 0.4.
    #[serde(default = "d_bar_extent")]
    pub extent: f64,
}
fn d_bar_extent() -> f64 {
    0.4
}

/// `[[bed.features]]`: bed shapes added to the plane bed, for the verification cases; `kind`
/// says which.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BedFeatureSection {
    /// The bump of the SWASHES bump cases (Delestre et al. 2013: centre 10 m, half width 2 m,
    /// height 0.2 m): z += max(0, height (1 − ((s − centre)/half_width)²)).
    ParabolicBump {
        /// Centre of the bump along the centreline [m].
        centre_s_m: f64,
        /// Half its length [m].
        half_width_m: f64,
        /// Height at the centre [m].
        height_m: f64,
    },
    /// A parabola along the channel, open upwards for a positive rise: z += rise_m ((s −
    /// centre_s_m)/over_m)², so the bed rises by `rise_m` at `over_m` either side of the vertex
    /// and keeps rising beyond (the bed of Thacker's 1-D parabola, SWASHES: z = h0 ((x − 2)²/a²
    /// − 1) is `centre_s_m = 2`, `rise_m = h0`, `over_m = a` with `bed.outlet_elevation_m = −h0`).
    Parabola {
        /// Position of the vertex along the centreline [m].
        centre_s_m: f64,
        /// Rise of the bed at `over_m` from the vertex [m]; negative for a parabola open
        /// downwards.
        rise_m: f64,
        /// Distance from the vertex along the centreline over which the bed rises by `rise_m`
        /// [m]; > 0.
        over_m: f64,
    },
    /// A Gaussian hill z += height exp(−r²/radius²) around a point (s, n), r measured in
    /// channel coordinates: an island, as in the lake-at-rest case.
    GaussianHill {
        /// Position along the centreline [m].
        s_m: f64,
        /// Position across [m] (+ = left bank).
        n_m: f64,
        /// Radius [m] of the Gaussian.
        radius_m: f64,
        /// Height at the centre [m]; negative for a hollow.
        height_m: f64,
    },
    /// The bed of MacDonald's steady flows with Manning friction (SWASHES 3.1.1), whose exact
    /// depth `initial.kind = "macdonald"` starts from; it takes the role of the slope (set
    /// `bed.slope = 0`).
    Macdonald {
        /// Length of the channel of the solution [m].
        length_m: f64,
        /// Unit discharge q [m²/s] of the solution.
        unit_discharge_m2s: f64,
        /// Manning n [s m^-1/3] of the solution (set `flow.manning_n` to the same).
        manning_n: f64,
        /// Depth scale s of h(x) (1 = SWASHES); see `analytic::MacDonald::with_depth_scale`.
        #[serde(default = "d_one")]
        depth_scale: f64,
        /// Which member of the family: subcritical (1000 m SWASHES), supercritical (100 m),
        /// sub_super_sub_jump (100 m, a jump at 2/3 L). Default: subcritical.
        #[serde(default)]
        profile: Option<crate::analytic::MacDonaldProfile>,
    },
    /// A step in the bed: z += height_m for s ≥ s_m along the centreline, on the face nearest
    /// to s_m (`flow.bed_steps`).
    Step {
        /// Position of the step along the centreline [m].
        s_m: f64,
        /// Height of the step [m]; negative for a drop.
        height_m: f64,
    },
    /// Thacker's paraboloid bowl z += −h0 (1 − r²/a²) around (x, y), in world coordinates.
    Paraboloid {
        /// Centre x [m].
        x_m: f64,
        /// Centre y [m].
        y_m: f64,
        /// Radius a [m] where the bowl reaches z = 0.
        a_m: f64,
        /// Depth h0 [m] of the bowl at its centre.
        h0_m: f64,
    },
}

/// `[flow]`: physics and numerics of the water.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSection {
    /// Manning roughness n [s m^-1/3]; 0 turns bed friction off. 0.03 is a gravel-bed river.
    #[serde(default)]
    pub manning_n: f64,
    /// Gravity [m/s²]; 9.81.
    #[serde(default = "d_g")]
    pub gravity_ms2: f64,
    /// Water density ρ [kg/m³]; 1000.
    #[serde(default = "d_rho")]
    pub density_kgm3: f64,
    /// 1 (first order, Euler) or 2 (MUSCL + SSP-RK2); 2.
    #[serde(default = "d_order")]
    pub order: u8,
    /// Slope limiter of the second-order scheme (docs/validation.md compares them):
    /// `minmod` is the most diffusive; `van_leer` gives sharper wetting fronts and keeps
    /// smooth profiles (a cell inside a standing hydraulic jump takes zero slopes under any
    /// limiter, so steady states with a jump settle); `van_albada`
    /// is like van Leer on smooth profiles with a gentler slope where one difference goes to
    /// zero; `mc` (monotonised central) is sharper; `superbee` is the sharpest, for dam breaks
    /// and fronts, and steepens smooth profiles. Default: van_leer.
    #[serde(default)]
    pub limiter: Option<crate::flow::Limiter>,
    /// Courant number (0, 1]; 0.45.
    #[serde(default = "d_cfl")]
    pub cfl: f64,
    /// How the faces' wave speeds make the step limit: `directions` (per grid direction the
    /// faster of its two faces, so `cfl` is the Courant number of each direction) or `faces`
    /// (the sum over all four faces, about twice as strict; the paper scenes). Default:
    /// directions.
    #[serde(default)]
    pub cfl_rule: Option<crate::flow::CflRule>,
    /// Dry-cell depth threshold [m]: below it a cell is dry and its momentum is zeroed; 1e-9
    /// (docs/validation.md on choosing it and `film_depth_m`).
    #[serde(default = "d_dry")]
    pub dry_depth_m: f64,
    /// Thin-film depth ε [m]: after each stage a cell shallower than this keeps the
    /// desingularised velocity u = √2 h q / √(h⁴ + ε⁴) (Kurganov & Petrova 2007), so films at a
    /// moving shoreline do not race and set the time step; deeper cells are untouched; 1e-7.
    /// 0 turns it off (then films thinner than a few dry depths may race: raise `dry_depth_m`).
    #[serde(default = "d_film")]
    pub film_depth_m: f64,
    /// A velocity above this stops the run as a blow-up [m/s]; 1000.
    #[serde(default = "d_max_speed")]
    pub max_speed_ms: f64,
    /// Flux at faces on a step of the bed: `energy` (the stationary contact that conserves
    /// discharge and energy, `flow::step`) or `hydrostatic` (Audusse et al. 2004, as at every
    /// other face). Only beds with steps have such faces. Default: energy.
    #[serde(default)]
    pub bed_steps: Option<crate::flow::BedSteps>,
    /// Whether a cell inside a standing hydraulic jump takes zero slopes (first order across
    /// the jump), so that a steady state with a jump settles under any limiter; true. false:
    /// the limiter's slopes there too (under van Leer a steady jump may keep a limit cycle);
    /// `paper/meander_bar_trees.toml` sets false, the scheme its results were measured with.
    #[serde(default = "d_true")]
    pub first_order_at_jumps: bool,
    /// On a sloping bed, where the depth changes across a cell (|h_{k+1} − h_{k−1}|) no faster
    /// than the bed and by at most this fraction of its depth (linearly less up to twice it, or
    /// twice the bed's change), the depth's slope is the surface's minus the bed's, so both
    /// sides of each face see one bed (as where the depth changes little against the bed,
    /// `flow::reconstruction`); 0.03. 0: only the change against the bed decides (the SWASHES
    /// supercritical profile, both ends at Froude 1, then settles to a state 2 % too deep in two
    /// cells, docs/validation.md).
    #[serde(default = "d_surface_slope_depth_change")]
    pub surface_slope_depth_change: f64,
    /// Eddy viscosity (eq. 21), on when the section is present.
    pub eddy_viscosity: Option<EddyViscositySection>,
}

impl Default for FlowSection {
    fn default() -> Self {
        toml::from_str("").expect("every [flow] key has a default")
    }
}

/// `[flow.eddy_viscosity]`: eddy viscosity ν_t = α h u* with k = 2.07 u*² (eq. 21); present =
/// on, absent = no diffusion pass.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EddyViscositySection {
    /// α in ν_t = α h u* [-]; 0.07.
    #[serde(default = "d_alpha")]
    pub alpha: f64,
}

/// `[initial]`: the state at t = 0.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// How the initial state is given.
    pub kind: InitialKind,
    /// `depth`: uniform depth [m]. Required for `kind = "depth"`.
    pub depth_m: Option<f64>,
    /// `level` / `surface`: uniform water level [m] (dry where the bed is higher). Required
    /// for `kind = "level"` and `"surface"`.
    pub level_m: Option<f64>,
    /// `depth` / `level`: uniform velocity [m/s]; [0, 0].
    #[serde(default, deserialize_with = "exact_pair")]
    pub velocity_ms: [f64; 2],
    /// `dam_break`: dam position along the centreline [m]. Required for `kind = "dam_break"`.
    pub dam_s_m: Option<f64>,
    /// `dam_break`: water level upstream of the dam [m]. Required for `kind = "dam_break"`.
    pub level_left_m: Option<f64>,
    /// `dam_break`: water level downstream of the dam [m]. Required for
    /// `kind = "dam_break"`.
    pub level_right_m: Option<f64>,
    /// `thacker_planar`: basin radius a [m]; 1 (SWASHES).
    #[serde(default = "d_thacker_a")]
    pub a_m: f64,
    /// `thacker_planar`: depth h0 at the centre [m]; 0.1 (SWASHES).
    #[serde(default = "d_thacker_h0")]
    pub h0_m: f64,
    /// `thacker_planar`: radius η of the orbit of the planar surface's centre [m]; 0.5
    /// (SWASHES).
    #[serde(default = "d_thacker_eta")]
    pub eta_m: f64,
    /// `thacker_planar`: side L of the square domain [m]; 4 (SWASHES).
    #[serde(default = "d_thacker_l")]
    pub domain_m: f64,
    /// `file`: the per-cell state, relative to the scene: first data line `ni nj`, then
    /// ni × nj lines `h u v` [m, m/s, m/s], i-major (i downstream, j from the left bank);
    /// `#` starts a comment. A wrong size or line, a negative depth or a speed above
    /// `flow.max_speed_ms` is an error naming the line. Required for `kind = "file"`.
    pub path: Option<String>,
    /// `surface`: the water level is η = `level_m` + g·(x, y) + κ |(x, y) − `centre_m`|²,
    /// dry where the bed is higher, velocity `velocity_ms`; this is the gradient
    /// g = [∂η/∂x, ∂η/∂y] [-]; [0, 0].
    #[serde(default, deserialize_with = "exact_pair")]
    pub level_gradient: [f64; 2],
    /// `surface`: curvature κ of the water level [1/m]; 0.
    #[serde(default)]
    pub level_curvature_per_m: f64,
    /// `surface`: centre of the curvature, world (x, y) [m]; [0, 0].
    #[serde(default, deserialize_with = "exact_pair")]
    pub centre_m: [f64; 2],
    /// Spin-up of the flow alone before t = 0 ("the flow field is calculated as the initial
    /// condition"): at most this long [s]; 0 = none.
    #[serde(default)]
    pub spinup_s: f64,
    /// Spin-up ends when max |∂h/∂t| < this [m/s] and |Q_out − Q_in| < 0.1 % of Q_in; 1e-5.
    #[serde(default = "d_spinup_tol")]
    pub spinup_tolerance_ms: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InitialKind {
    /// A uniform depth `depth_m`, velocity `velocity_ms`.
    Depth,
    /// A flat water level `level_m`, velocity `velocity_ms`.
    Level,
    /// Uniform flow at the Manning normal depth of the inflow discharge on `bed.slope` (needs
    /// an upstream discharge, a slope and `flow.manning_n` > 0).
    NormalDepth,
    /// Two levels either side of a dam at `dam_s_m` (Stoker, Ritter).
    DamBreak,
    /// Thacker's planar solution in a paraboloid bowl (SWASHES): `a_m`, `h0_m`, `eta_m`,
    /// `domain_m`.
    ThackerPlanar,
    /// The exact steady state of the scene's MacDonald bed feature (h(s) and q along the
    /// channel), which the spin-up then takes to the discrete steady state.
    Macdonald,
    /// h, u, v per cell from `initial.path`.
    File,
    /// A tilted or curved water surface (`level_m`, `level_gradient`, `level_curvature_per_m`,
    /// `centre_m`).
    Surface,
}

/// `[boundaries]`: the inflow (upstream, i = 0) and outflow (downstream) sections; the banks
/// are slip walls. A boundary takes as many conditions as characteristics enter there, and a
/// scene that gives too many or too few is refused (docs/validation.md).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundariesSection {
    /// The upstream end.
    pub upstream: UpstreamSection,
    /// The downstream end.
    pub downstream: DownstreamSection,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum UpstreamKind {
    /// A closed end (slip wall).
    Wall,
    /// A discharge (constant or a hydrograph), spread across the section by conveyance
    /// ∝ h^(5/3)/n.
    Discharge,
}

/// `[boundaries.upstream]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpstreamSection {
    /// What the upstream end is.
    pub kind: UpstreamKind,
    /// Constant discharge [m³/s]. Required for `kind = "discharge"` unless `hydrograph` is
    /// given (not both).
    pub discharge_m3s: Option<f64>,
    /// Hydrograph: [[time_s, discharge_m3s], ...], linear in between. Required for
    /// `kind = "discharge"` unless `discharge_m3s` is given.
    #[serde(default, deserialize_with = "exact_pairs")]
    pub hydrograph: Option<Vec<[f64; 2]>>,
    /// Supercritical inflow: the depth at the inflow face [m], the second condition with the
    /// discharge (docs/validation.md); refused at a subcritical inflow. Default: for a
    /// supercritical inflow that is wet at t = 0 the normal depth (with `bed.slope` and
    /// `flow.manning_n` > 0, else an error); a dry inlet takes the discharge alone.
    pub depth_m: Option<f64>,
    /// Supercritical inflow: the water level at the inflow face [m], instead of `depth_m`.
    /// Default: see `depth_m`.
    pub level_m: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DownstreamKind {
    /// A closed end (slip wall).
    Wall,
    /// Transmissive (zero gradient): for supercritical outflow, and dam breaks whose waves
    /// must leave; it does not control the level of a subcritical outflow.
    Free,
    /// A fixed water level `level_m` (subcritical outflow).
    Stage,
    /// The Manning normal depth on the energy slope `slope`; at a supercritical outflow it is
    /// accepted and not imposed.
    NormalDepth,
    /// Critical depth of the outgoing flow (a free overfall, a weir crest).
    Critical,
}

/// `[boundaries.downstream]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DownstreamSection {
    /// What the downstream end is.
    pub kind: DownstreamKind,
    /// `stage`: water level [m]. Required for `kind = "stage"`.
    pub level_m: Option<f64>,
    /// `normal_depth`: energy slope [-] (needed with a surveyed bed, whose `bed.slope` is 0).
    /// Default: `bed.slope`.
    pub slope: Option<f64>,
}

/// `[time]`: the run from t = 0 (after the spin-up) to `end_s`, in flow steps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// Simulated duration [s] after the spin-up.
    pub end_s: f64,
    /// Upper bound on the flow step [s]. Default: none, the CFL step alone.
    pub max_dt_s: Option<f64>,
    /// Fixed flow step [s] instead of the adaptive CFL step; a step above the CFL limit is an
    /// error that gives the limit. Default: none, the adaptive step.
    pub fixed_dt_s: Option<f64>,
}

/// `[output]`: the HDF5 file of a run (docs/output.md).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Interval between saved steps [s]; 10.
    #[serde(default = "d_interval")]
    pub interval_s: f64,
    /// With driftwood: also run the same scene without logs, flow only, in step, and record
    /// the backwater rise against it (`backwater_rise`, `centreline_level_reference`); true.
    #[serde(default = "d_true")]
    pub backwater_reference: bool,
    /// Wall time between two checkpoints of the run's state in its output [min]; 10. The state
    /// is also saved when the output is opened and when the run finishes; 0 saves it after
    /// every flow step. `driftwood run --resume` continues from the latest one.
    #[serde(default = "d_checkpoint_interval")]
    pub checkpoint_interval_min: f64,
}
fn d_checkpoint_interval() -> f64 {
    10.0
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            interval_s: d_interval(),
            backwater_reference: true,
            checkpoint_interval_min: d_checkpoint_interval(),
        }
    }
}

/// `[[piers]]`: a pier at channel coordinates (s along the centreline, n across, + = left).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PierSection {
    /// Centre along the centreline [m].
    pub s_m: f64,
    /// Centre across the channel [m] (+ = left bank).
    pub n_m: f64,
    /// Width across the flow [m]; 1 (the paper).
    #[serde(default = "d_one")]
    pub width_m: f64,
    /// Length along the flow [m]; 1.
    #[serde(default = "d_one")]
    pub length_m: f64,
    /// Drag coefficient C_Db [-] of the drag model; 1.2 (the paper's piers). Bridge hydraulics
    /// uses 2.0 for a square nose and 1.33 for a round nose (HEC-RAS).
    #[serde(default = "d_pier_cd")]
    pub drag_coefficient: f64,
    /// How the flow sees the pier: "drag" (eq. 19–20, a drag term in the cells it covers; the
    /// paper's, for grids coarser than the pier) or "resolved" (its cells solid, slip walls on
    /// its faces; needs a grid on which it spans at least two cells each way, e.g. with
    /// `grid.cluster_along` / `cluster_across`); "drag". docs/piers.md compares them.
    #[serde(default)]
    pub model: PierModel,
    /// Plan shape: "rectangular" or "round_nosed" (semicircular nose and tail of diameter
    /// width_m); "rectangular". The resolved model cuts the cells by it; the drag model and
    /// the logs see the pier's rectangle.
    #[serde(default)]
    pub shape: PierShape,
}

/// `piers[k].model`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PierModel {
    #[default]
    Drag,
    Resolved,
}

/// `piers[k].shape`.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PierShape {
    #[default]
    Rectangular,
    RoundNosed,
}

impl PierModel {
    /// The scene's name of the model (`piers[k].model`).
    pub fn name(self) -> &'static str {
        match self {
            PierModel::Drag => "drag",
            PierModel::Resolved => "resolved",
        }
    }
}

impl PierShape {
    /// The scene's name of the shape (`piers[k].shape`).
    pub fn name(self) -> &'static str {
        match self {
            PierShape::Rectangular => "rectangular",
            PierShape::RoundNosed => "round_nosed",
        }
    }
}

/// `[[trees]]`: a zone of riparian trees between s_from..s_to and n_from..n_to [m]: drag
/// ½ C_Dv λ h u|u| on the flow (eqs. 19–20), and, with `driftwood.trees_are_obstacles`,
/// fixed circles for the logs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeSection {
    /// Upstream end of the zone along the centreline [m].
    pub s_from_m: f64,
    /// Downstream end of the zone along the centreline [m].
    pub s_to_m: f64,
    /// One side of the zone across the channel [m] (+ = left bank).
    pub n_from_m: f64,
    /// The other side of the zone across the channel [m].
    pub n_to_m: f64,
    /// Stem diameter [m].
    pub stem_diameter_m: f64,
    /// Stems per square metre [1/m²]; λ = density × diameter.
    pub density_per_m2: f64,
    /// Drag coefficient C_Dv [-]; 1.0 (a rigid cylinder).
    #[serde(default = "d_tree_cd")]
    pub drag_coefficient: f64,
}

fn d_density_ratio() -> f64 {
    0.7
}
fn d_cd_log() -> f64 {
    1.0
}
fn d_cm_log() -> f64 {
    0.5
}
fn d_trapped_speed() -> f64 {
    0.05
}
fn d_trapped_after() -> f64 {
    10.0
}
fn d_seed() -> u64 {
    1
}
fn d_kn() -> f64 {
    1.0e7
}
fn d_ks_ratio() -> f64 {
    1.0 / 2.6
}
fn d_restitution() -> f64 {
    0.5
}
fn d_friction() -> f64 {
    0.4
}
fn d_bed_friction() -> f64 {
    0.5
}
fn d_dt_fraction() -> f64 {
    0.05
}
fn d_resample_cells() -> f64 {
    0.01
}
fn d_free_step_cells() -> f64 {
    0.1
}
fn d_sleep_speed() -> f64 {
    0.01
}
fn d_sleep_after() -> f64 {
    2.0
}
fn d_orientation() -> String {
    "random".into()
}
fn d_tree_dem_cap() -> usize {
    20_000
}

/// `[driftwood]`: what logs there are and how they come in.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftwoodSection {
    /// Base seed of the supply RNGs; 1. Supply k uses seed + k unless it sets its own.
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// A log is trapped when its contact cluster touches an obstacle (pier, tree) and it moves
    /// slower than this [m/s]; 0.05.
    #[serde(default = "d_trapped_speed")]
    pub trapped_speed_ms: f64,
    /// ... for at least this long [s], judged at every flow step (speed and spin |ω| r_max
    /// below `trapped_speed_ms`); 10. 0: held at the output instant.
    #[serde(default = "d_trapped_after")]
    pub trapped_after_s: f64,
    /// Trees of the `[[trees]]` zones become fixed circles for the logs (true), or act on the
    /// flow only (false); true.
    #[serde(default = "d_true")]
    pub trees_are_obstacles: bool,
    /// Largest number of tree circles placed for the DEM; 20000.
    #[serde(default = "d_tree_dem_cap")]
    pub max_tree_obstacles: usize,
    /// The kinds of log.
    pub classes: Vec<LogClassSection>,
    /// Where and when logs of each class come in.
    #[serde(default)]
    pub supply: Vec<SupplySection>,
}
fn d_surface_slope_depth_change() -> f64 {
    0.03
}
fn d_true() -> bool {
    true
}

/// `[[driftwood.classes]]`: one kind of log, a rigid chain of spherical elements of one
/// diameter (paper: 10 m × 0.2 m, σ/ρ = 0.7), with branches and a root wad if given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogClassSection {
    /// Name that `[[driftwood.supply]]` refers to.
    pub name: String,
    /// Stem length L [m].
    pub length_m: f64,
    /// Element (stem) diameter d [m].
    pub diameter_m: f64,
    /// Distance between the centres of neighbouring elements [m]. Default: `diameter_m`.
    pub spacing_m: Option<f64>,
    /// σ/ρ [-]; 0.7 (the paper).
    #[serde(default = "d_density_ratio")]
    pub density_ratio: f64,
    /// Drag coefficient C_D of an element [-]; 1.0.
    #[serde(default = "d_cd_log")]
    pub drag_coefficient: f64,
    /// Added-mass coefficient C_M [-]; 0.5 (a sphere).
    #[serde(default = "d_cm_log")]
    pub added_mass_coefficient: f64,
    /// A₂ [-]: an element's projected area is A₂ d² (eq. 1). Default: π/4 (a sphere).
    pub a2: Option<f64>,
    /// A₃ [-]: an element's volume is A₃ d³ (eq. 2). Default: π/6 (a sphere).
    pub a3: Option<f64>,
    /// Branches: extra chains of elements leaving the stem.
    #[serde(default)]
    pub branches: Vec<BranchSection>,
    /// A root wad at the base of the stem.
    pub root_wad: Option<RootWadSection>,
}

/// `[[driftwood.classes.branches]]`: a straight branch, a chain of elements of the stem's
/// diameter and spacing.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSection {
    /// Where it leaves the stem: fraction from the base (0) to the tip (1).
    pub position: f64,
    /// Angle from the stem's tip direction [deg], counter-clockwise positive.
    pub angle_deg: f64,
    /// Branch length [m].
    pub length_m: f64,
}

/// `[driftwood.classes.root_wad]`: elements around the base of the stem.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootWadSection {
    /// Radius of the outer ring [m].
    pub radius_m: f64,
    /// "disc" (concentric rings of elements out to the radius, a filled disc in plan) or
    /// "ring" (one ring at the radius). Default: "disc".
    #[serde(default)]
    pub shape: Option<String>,
}

/// `[[driftwood.supply]]`: logs of one class, all at once (`count`) or at a rate.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplySection {
    /// Name of a class in `[[driftwood.classes]]`.
    pub class: String,
    /// Logs supplied at once at t = 0, after the spin-up (the paper: 100 at the upstream
    /// boundary), placed without overlap. Required unless `rate_per_s` is given (not both).
    pub count: Option<usize>,
    /// Or: logs per second from `from_s` to `until_s`, each placed where it does not overlap.
    /// Required unless `count` is given.
    pub rate_per_s: Option<f64>,
    /// `rate_per_s`: start of the supply [s]; 0.
    #[serde(default)]
    pub from_s: f64,
    /// `rate_per_s`: end of the supply [s]. Required with `rate_per_s`.
    pub until_s: Option<f64>,
    /// Region of the log centres: upstream end along the centreline [m].
    pub s_from_m: f64,
    /// Region of the log centres: downstream end along the centreline [m].
    pub s_to_m: f64,
    /// Region of the log centres: one side across the channel [m] (+ = left bank).
    pub n_from_m: f64,
    /// Region of the log centres: the other side across the channel [m].
    pub n_to_m: f64,
    /// "random", "along_flow", or an angle in degrees from x given as a number; "random".
    #[serde(default = "d_orientation")]
    pub orientation: String,
    /// This supply's seed. Default: `driftwood.seed` + the supply's index.
    pub seed: Option<u64>,
}

/// `[dem]`: the contact law (eqs. 3–5), the time step of the DEM, the savings that skip work
/// that does not change the answer (docs/performance.md) and the forces on logs beyond
/// eqs. 1–2 (docs/logs.md). `local_steps = false`, `sleep = false`, `resample_cells = 0` and
/// `step_mass = "element"` give the uniform sub-step reference; the paper scenes set `surface_slope_force = false`,
/// `fluid_acceleration_force = false`, `drag = "isotropic"` and
/// `floating_velocity = "depth_averaged"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSection {
    /// Normal contact stiffness k_n [N/m]; 1e7.
    #[serde(default = "d_kn")]
    pub normal_stiffness_n_per_m: f64,
    /// k_s / k_n [-]; 0.385.
    #[serde(default = "d_ks_ratio")]
    pub stiffness_ratio: f64,
    /// Coefficient of restitution e ∈ (0, 1]; 0.5.
    #[serde(default = "d_restitution")]
    pub restitution: f64,
    /// Coulomb friction μ between logs and against obstacles [-]; 0.4.
    #[serde(default = "d_friction")]
    pub friction: f64,
    /// Bed friction μ_b of grounded logs [-]; 0.5.
    #[serde(default = "d_bed_friction")]
    pub bed_friction: f64,
    /// DEM sub-step [s]; a value above the stability limit is an error that gives the limit.
    /// Default: automatic, `dt_fraction` × the contact duration of the lightest pair.
    pub dt_s: Option<f64>,
    /// Fraction of the contact duration used as the automatic sub-step; 0.05 (1/20).
    #[serde(default = "d_dt_fraction")]
    pub dt_fraction: f64,
    /// Whose contact duration sets the automatic sub-step: "body" (the lightest pair of logs
    /// struck at their most mobile points, the shortest impact rigid logs have; capped at a
    /// quarter of the element pair's stability limit) or "element" (the lightest pair of
    /// elements, the uniform reference: 2.6× more sub-steps for logs of 50 elements);
    /// "body".
    #[serde(default = "d_step_mass")]
    pub step_mass: String,
    /// Local time stepping: a log out of every contact's reach for a whole flow step takes a
    /// few long steps instead of the contact sub-steps; true. false = every log takes every
    /// sub-step (the uniform reference).
    #[serde(default = "d_true")]
    pub local_steps: bool,
    /// Whether a log near a pier, tree or bank is judged by the distance from its shape to
    /// them (true), or by any of them within about 8 element diameters of its box (false,
    /// more logs take the contact sub-steps); true.
    #[serde(default = "d_true")]
    pub split_exact_static: bool,
    /// Furthest a free log moves in one long step, in cells (√ of the smallest cell area);
    /// 0.1.
    #[serde(default = "d_free_step_cells")]
    pub free_step_cells: f64,
    /// An element keeps its fluid sample while it stays within this fraction of its cell's
    /// size of where it was sampled, in the same cell (the flow is frozen during a flow
    /// step); 0.01. 0 = every element sampled at every sub-step (the reference).
    #[serde(default = "d_resample_cells")]
    pub resample_cells: f64,
    /// Sleeping islands: a contact cluster held by piers, trees, banks or the bed whose logs
    /// all stay below `sleep_speed_ms` for `sleep_after_s` takes no step until a log comes
    /// near, the water at it changes by 5 % or a supply lands near it; true.
    #[serde(default = "d_true")]
    pub sleep: bool,
    /// Speed |v| + |ω| r_max below which a log is at rest [m/s]; 0.01.
    #[serde(default = "d_sleep_speed")]
    pub sleep_speed_ms: f64,
    /// Time an island stays at rest before it sleeps [s]; 2.
    #[serde(default = "d_sleep_after")]
    pub sleep_after_s: f64,
    /// Calm logs sleep without their whole cluster: those calm for `sleep_after_s` and held
    /// through calm logs by a pier, tree, bank, the bed or a sleeping island sleep while the
    /// rest of the jam stays awake and presses on them as on fixed elements; false (only
    /// whole clusters sleep): in a jam of 485 stems it trapped 355 logs instead of 485 and
    /// backed the water up 4.7 % less than the reference (docs/performance.md).
    #[serde(default)]
    pub sleep_calm_logs: bool,
    /// Speed |v| + |ω| r_max above which a log that may reach a sleeping island wakes it
    /// (with `sleep_calm_logs`; slower logs, such as one rattling in the jam, press on it)
    /// [m/s]; 0.3.
    #[serde(default = "d_wake_speed")]
    pub wake_speed_ms: f64,
    /// Sampling without searching: each cell's velocity is cached once per flow step as
    /// bilinear forms, and an element that stays in its cell evaluates its form instead of
    /// interpolating from the four cell centres (equal up to round-off); false.
    #[serde(default)]
    pub cell_forms: bool,
    /// The sub-step is also kept within this fraction of the explicit stability limit of the
    /// contacts in force, judged once per flow step from the largest eigenvalues of the
    /// contact network's springs and dashpots (a log pressed by a jam along its length
    /// carries dozens of contacts; with `bounded_damping` the springs alone); 0.9, 0 = off
    /// (`dt_s` / `dt_fraction` alone).
    #[serde(default = "d_contact_stability")]
    pub contact_stability: f64,
    /// Where the contacts' dashpots of both logs of a pair would take more than their whole
    /// velocity in one sub-step (logs pressed by a jam along their length), the pair's are
    /// scaled so that they take about just that (the backward-Euler limit of an overdamped
    /// mode), and the sub-step is limited by the contacts' springs, not by their dashpots;
    /// every collision of a log with fewer contacts keeps the law as it is; true (false: the
    /// law everywhere, the reference).
    #[serde(default = "d_true")]
    pub bounded_damping: bool,
    /// The water-surface-slope (Froude–Krylov) force −ρ g V_sub ∇η on the submerged volume
    /// of each element; true (the paper: false).
    #[serde(default = "d_true")]
    pub surface_slope_force: bool,
    /// The fluid-acceleration part of the added mass, C_M ρ A₃d³ Du/Dt of the water; true
    /// (the paper: false).
    #[serde(default = "d_true")]
    pub fluid_acceleration_force: bool,
    /// "normal_axial" (a cylinder: C_D across the log, `axial_drag_ratio` × C_D along it) or
    /// "isotropic" (the paper: the same drag in every direction); "normal_axial".
    #[serde(default = "d_drag_model")]
    pub drag: String,
    /// Axial over normal drag coefficient of `drag = "normal_axial"` [-]; 0.1.
    #[serde(default = "d_axial_drag_ratio")]
    pub axial_drag_ratio: f64,
    /// The water velocity floating elements see: "surface" (the depth-averaged velocity
    /// plus the helical flow of bends, a secondary-flow model) or "depth_averaged" (the
    /// paper); "surface".
    #[serde(default = "d_floating_velocity")]
    pub floating_velocity: String,
}

fn d_drag_model() -> String {
    "normal_axial".into()
}
fn d_axial_drag_ratio() -> f64 {
    0.1
}
fn d_wake_speed() -> f64 {
    0.3
}
fn d_contact_stability() -> f64 {
    0.9
}
fn d_step_mass() -> String {
    "body".into()
}
fn d_floating_velocity() -> String {
    "surface".into()
}

impl Default for DemSection {
    fn default() -> Self {
        toml::from_str("").expect("every [dem] key has a default")
    }
}
