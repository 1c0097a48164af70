//! Log shapes: a rigid body of equal spheres (paper §2.1, Fig. 1).
//!
//! A [`LogClass`] is what a scene describes (stem length, element diameter, density ratio,
//! coefficients, branches, root wad); [`LogClass::build`] turns it into a [`LogShape`]: the
//! body-frame element offsets relative to the centre of mass and the derived masses.
//!
//! * Element mass, the left-hand side of eqs. (1)–(2): `m = ρ (σ/ρ + C_M) A₃ d³`.
//! * Body mass `M = N m`; centre of mass = mean of the offsets (equal masses, eq. 8);
//!   rotational inertia about it `I = m Σ |r_i − r_g|²` (eq. 9 times `N m`, see `rigid_body`).
//! * Draft: a floating sphere of density ratio `s = σ/ρ` sinks until the submerged volume
//!   fraction equals `s`. The fraction of a sphere of diameter `d` submerged to depth `h` is
//!   `f(x) = x² (3 − 2x)`, `x = h/d` (spherical cap `π h² (3R − h)/3` over `π d³/6`); the draft
//!   is `d·x*` with `x*` the root of `x² (3 − 2x) = s` in `[0, 1]`, found by safeguarded
//!   Newton iteration ([`sphere_draft_fraction`]). For `s = 0.7` (the paper's wood)
//!   `x* = 0.6368`, i.e. a draft of 0.127 m for `d = 0.2 m`. A log whose `σ/ρ ≥ 1` does not
//!   float: its draft is `+∞` and it is grounded wherever it is.
//!
//! Decisions the paper leaves open, and why:
//! * `C_D = 1.0` by default: the paper gives no value. The elements are spheres (C_D ≈ 0.45
//!   at these Reynolds numbers) but they stand for a cylinder, whose cross-flow C_D is
//!   1.0–1.2 for Re = 10⁴–10⁵; with `A₂ = π/4` a broadside chain of spheres already has π/4 of
//!   the cylinder's frontal area. 1.0 is the round value between the two, and the drag
//!   response time of the log does not depend on the number of elements.
//! * `C_M = 0.5`: the potential-flow added mass of a sphere (half the displaced mass), which
//!   is exactly what `A₃ d³` with `A₃ = π/6` measures.
//! * `A₂ = π/4`, `A₃ = π/6`: projected area and volume of a sphere over `d²`, `d³`.
//! * Element spacing defaults to `d` (touching spheres, as in Fig. 1) and may be smaller (a
//!   smoother, less "bumpy" log). Mass and drag stay per element as in eq. (1): with spacing
//!   `d/2` a 10 m log has twice the mass *and* twice the drag, so its response to the flow is
//!   unchanged but its reaction on the flow doubles. Spacing above `d` is refused: gaps would
//!   let other logs pass through.
//! * Branches are straight chains of elements of the same `d`, starting one spacing away from
//!   an attachment point on the stem axis; a root wad is a ring or a disc of concentric rings
//!   of elements centred on the base end of the stem.
use crate::error::{Error, Result};

/// Where a branch leaves the stem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BranchPosition {
    /// Fraction of the stem from the base (0, the root end) to the tip (1), measured along
    /// the chain of element centres.
    Fraction(f64),
    /// Signed distance \[m\] from the stem centre along the stem, positive towards the tip.
    FromCentre(f64),
}

/// A straight side branch made of elements of the stem's diameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Attachment point on the stem.
    pub position: BranchPosition,
    /// Angle \[deg\] between the branch and the stem's tip direction, counter-clockwise
    /// positive in the body frame (30° is a branch pointing forward and to the left).
    pub angle_deg: f64,
    /// Branch length \[m\]; the branch has `max(1, round(length / spacing))` elements.
    pub length_m: f64,
}

/// How the elements of a root wad are arranged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootWadShape {
    /// One ring of elements at the wad radius.
    Ring,
    /// Concentric rings out to the wad radius (a filled disc in plan view).
    Disc,
}

/// A cluster of extra elements centred on the base end of the stem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootWad {
    /// Radius \[m\] of the outer ring of element centres.
    pub radius_m: f64,
    /// Ring or disc.
    pub shape: RootWadShape,
}

/// A kind of driftwood, as a scene describes it. Build it with [`LogClass::stem`] and the
/// `with_*` methods; every coefficient has the default documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct LogClass {
    /// Name used in messages and output.
    pub name: String,
    /// Stem length L \[m\]; the stem has `max(1, round(L / spacing))` elements.
    pub length_m: f64,
    /// Element diameter d \[m\] (paper: 0.2 m).
    pub diameter_m: f64,
    /// Distance between neighbouring element centres \[m\]; `None` = `d` (touching spheres).
    pub spacing_m: Option<f64>,
    /// σ/ρ, wood density over water density (paper: 0.7).
    pub density_ratio: f64,
    /// Drag coefficient C_D [-]; default 1.0 (see the module docs).
    pub drag_coefficient: f64,
    /// Added-mass coefficient C_M [-]; default 0.5 (sphere).
    pub added_mass_coefficient: f64,
    /// Two-dimensional geometric coefficient A₂ [-] (projected area / d²); default π/4.
    pub a2: f64,
    /// Three-dimensional geometric coefficient A₃ [-] (volume / d³); default π/6.
    pub a3: f64,
    /// Side branches (paper Fig. 5: two branches).
    pub branches: Vec<Branch>,
    /// Optional root wad at the base end.
    pub root_wad: Option<RootWad>,
}

impl LogClass {
    /// A straight stem with the default coefficients.
    pub fn stem(name: &str, length_m: f64, diameter_m: f64, density_ratio: f64) -> Self {
        LogClass {
            name: name.to_string(),
            length_m,
            diameter_m,
            spacing_m: None,
            density_ratio,
            drag_coefficient: 1.0,
            added_mass_coefficient: 0.5,
            a2: std::f64::consts::FRAC_PI_4,
            a3: std::f64::consts::PI / 6.0,
            branches: Vec::new(),
            root_wad: None,
        }
    }
    /// Sets the element spacing \[m\].
    pub(crate) fn with_spacing(mut self, spacing_m: f64) -> Self {
        self.spacing_m = Some(spacing_m);
        self
    }
    /// Sets C_D.
    pub(crate) fn with_drag_coefficient(mut self, c_d: f64) -> Self {
        self.drag_coefficient = c_d;
        self
    }
    /// Sets C_M.
    pub(crate) fn with_added_mass_coefficient(mut self, c_m: f64) -> Self {
        self.added_mass_coefficient = c_m;
        self
    }
    /// Adds a branch.
    pub(crate) fn with_branch(
        mut self,
        position: BranchPosition,
        angle_deg: f64,
        length_m: f64,
    ) -> Self {
        self.branches.push(Branch {
            position,
            angle_deg,
            length_m,
        });
        self
    }
    /// Adds a root wad at the base end.
    pub(crate) fn with_root_wad(mut self, radius_m: f64, shape: RootWadShape) -> Self {
        self.root_wad = Some(RootWad { radius_m, shape });
        self
    }

    /// Element spacing actually used \[m\].
    pub fn spacing(&self) -> f64 {
        self.spacing_m.unwrap_or(self.diameter_m)
    }

    fn key(&self, field: &str) -> String {
        format!("log_class[{}].{}", self.name, field)
    }

    /// Checks every field and names the first bad one.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::arg(&self.key(name), v, "a finite number > 0"))
            }
        };
        let nonneg = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::arg(&self.key(name), v, "a finite number >= 0"))
            }
        };
        pos("length_m", self.length_m)?;
        pos("diameter_m", self.diameter_m)?;
        let s = self.spacing();
        if !(s.is_finite() && s > 0.0 && s <= self.diameter_m) {
            return Err(Error::arg(
                &self.key("spacing_m"),
                s,
                &format!(
                    "0 < spacing <= diameter ({} m); larger gaps would let logs pass through each other",
                    self.diameter_m
                ),
            ));
        }
        pos("density_ratio", self.density_ratio)?;
        nonneg("drag_coefficient", self.drag_coefficient)?;
        nonneg("added_mass_coefficient", self.added_mass_coefficient)?;
        pos("a2", self.a2)?;
        pos("a3", self.a3)?;
        for (b, br) in self.branches.iter().enumerate() {
            match br.position {
                BranchPosition::Fraction(f) => {
                    if !(f.is_finite() && (0.0..=1.0).contains(&f)) {
                        return Err(Error::arg(
                            &self.key(&format!("branches[{b}].position")),
                            f,
                            "a fraction in [0, 1]",
                        ));
                    }
                }
                BranchPosition::FromCentre(x) => {
                    if !(x.is_finite() && x.abs() <= 0.5 * self.length_m) {
                        return Err(Error::arg(
                            &self.key(&format!("branches[{b}].position_m")),
                            x,
                            &format!(
                                "metres from the stem centre within ±L/2 = ±{}",
                                0.5 * self.length_m
                            ),
                        ));
                    }
                }
            }
            if !br.angle_deg.is_finite() {
                return Err(Error::arg(
                    &self.key(&format!("branches[{b}].angle_deg")),
                    br.angle_deg,
                    "a finite angle in degrees",
                ));
            }
            if !(br.length_m.is_finite() && br.length_m > 0.0) {
                return Err(Error::arg(
                    &self.key(&format!("branches[{b}].length_m")),
                    br.length_m,
                    "a finite length > 0",
                ));
            }
        }
        if let Some(w) = &self.root_wad {
            if !(w.radius_m.is_finite() && w.radius_m > 0.0) {
                return Err(Error::arg(
                    &self.key("root_wad.radius_m"),
                    w.radius_m,
                    "a finite radius > 0",
                ));
            }
        }
        // Counted in f64 before any element is placed, so a huge length or a tiny spacing is
        // this error, not a capacity overflow.
        let estimate = crate::scene::limits::elements_per_log(
            self.length_m,
            s,
            self.branches.iter().map(|b| b.length_m),
            self.root_wad
                .as_ref()
                .map(|w| (w.radius_m, w.shape == RootWadShape::Ring)),
        );
        if !(estimate <= 2.0 * MAX_ELEMENTS_PER_LOG as f64) {
            return Err(Error::arg(
                &self.key("length_m"),
                self.length_m,
                &format!("a shape of at most {MAX_ELEMENTS_PER_LOG} elements (this one needs about {estimate:.3e}); use a larger spacing or shorter parts"),
            ));
        }
        let n = self.element_offsets_raw().len();
        if n > MAX_ELEMENTS_PER_LOG {
            return Err(Error::arg(
                &self.key("length_m"),
                self.length_m,
                &format!("a shape of at most {MAX_ELEMENTS_PER_LOG} elements (this one has {n}); use a larger spacing"),
            ));
        }
        Ok(())
    }

    /// Element centres in the stem frame (origin at the stem centre, x along the stem towards
    /// the tip), before re-centring on the centre of mass, each with the unit axis of the
    /// chain it belongs to (the stem's, a branch's; zero for a root wad's elements and a
    /// one-element stem, which have none).
    fn element_offsets_raw(&self) -> Vec<([f64; 2], [f64; 2])> {
        let s = self.spacing();
        let n_stem = ((self.length_m / s).round() as usize).max(1);
        let half = 0.5 * (n_stem as f64 - 1.0) * s;
        let stem_axis = if n_stem > 1 { [1.0, 0.0] } else { [0.0, 0.0] };
        let mut out: Vec<([f64; 2], [f64; 2])> = (0..n_stem)
            .map(|i| ([-half + i as f64 * s, 0.0], stem_axis))
            .collect();
        for br in &self.branches {
            let x0 = match br.position {
                BranchPosition::Fraction(f) => -half + f * 2.0 * half,
                BranchPosition::FromCentre(x) => x,
            };
            let (sn, cs) = br.angle_deg.to_radians().sin_cos();
            let n = ((br.length_m / s).round() as usize).max(1);
            for k in 1..=n {
                let r = k as f64 * s;
                out.push(([x0 + r * cs, r * sn], [cs, sn]));
            }
        }
        if let Some(w) = &self.root_wad {
            let rings: Vec<f64> = match w.shape {
                RootWadShape::Ring => vec![w.radius_m],
                RootWadShape::Disc => {
                    let n_r = ((w.radius_m / s).round() as usize).max(1);
                    (1..=n_r)
                        .map(|j| w.radius_m * j as f64 / n_r as f64)
                        .collect()
                }
            };
            for r in rings {
                let n = ((2.0 * std::f64::consts::PI * r / s).round() as usize).max(3);
                for k in 0..n {
                    let (sn, cs) = (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos();
                    out.push(([-half + r * cs, r * sn], [0.0, 0.0]));
                }
            }
        }
        out
    }

    /// Validates the class and derives its rigid-body data. `rho` [kg/m³] is the water
    /// density and `g` [m/s²] gravity.
    pub fn build(&self, rho: f64, g: f64) -> Result<LogShape> {
        self.validate()?;
        let d = self.diameter_m;
        let (raw, axes): (Vec<[f64; 2]>, Vec<[f64; 2]>) =
            self.element_offsets_raw().into_iter().unzip();
        let n = raw.len();
        // Centre of mass of equal masses = mean of the offsets (eq. 8); summed in order.
        let (mut sx, mut sy) = (0.0, 0.0);
        for p in &raw {
            sx += p[0];
            sy += p[1];
        }
        let centre = [sx / n as f64, sy / n as f64];
        let offsets: Vec<[f64; 2]> = raw
            .iter()
            .map(|p| [p[0] - centre[0], p[1] - centre[1]])
            .collect();
        let sum_r2: f64 = offsets.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum();
        let volume = self.a3 * d * d * d;
        let element_mass = rho * (self.density_ratio + self.added_mass_coefficient) * volume;
        let s = self.density_ratio;
        let draft_m = if s >= 1.0 {
            f64::INFINITY
        } else {
            d * sphere_draft_fraction(s)
        };
        let hull = hull_segments(&offsets, d);
        Ok(LogShape {
            n_elements: n,
            hull,
            offsets,
            axes,
            stem_centre: [-centre[0], -centre[1]],
            diameter_m: d,
            element_mass,
            body_mass: n as f64 * element_mass,
            inertia: element_mass * sum_r2,
            draft_m,
            drag_factor: 0.5 * rho * self.drag_coefficient * self.a2 * d * d,
            element_volume: volume,
            wood_density: s * rho,
            rho,
            gravity: g,
        })
    }
}

/// Most segments of a [`LogShape::hull`]: a shape with more straight runs (a root wad's
/// rings) is covered by one segment through its box instead.
pub(crate) const MAX_HULL_SEGMENTS: usize = 8;

/// Segments through the element centres `offsets` that, with radius `d/2`, cover every
/// element: consecutive elements less than 1.5 d apart with the same step between them form
/// one segment from the first centre of the run to the last (each centre lies on it up to
/// round-off; users add a margin of `d` · 10⁻⁹); any other element is a segment of its own.
/// Empty when there are more than [`MAX_HULL_SEGMENTS`] (a root wad's rings): the users
/// take the capsule of the body box then.
pub(crate) fn hull_segments(offsets: &[[f64; 2]], d: f64) -> Vec<[[f64; 2]; 2]> {
    let n = offsets.len();
    let mut segs: Vec<[[f64; 2]; 2]> = vec![];
    let tol = 1e-9 * d;
    let mut i = 0;
    while i < n {
        let mut j = i;
        if i + 1 < n {
            let step = [
                offsets[i + 1][0] - offsets[i][0],
                offsets[i + 1][1] - offsets[i][1],
            ];
            if step[0].hypot(step[1]) <= 1.5 * d {
                j = i + 1;
                while j + 1 < n {
                    let next = [
                        offsets[j + 1][0] - offsets[j][0],
                        offsets[j + 1][1] - offsets[j][1],
                    ];
                    if (next[0] - step[0]).abs() > tol || (next[1] - step[1]).abs() > tol {
                        break;
                    }
                    j += 1;
                }
            }
        }
        segs.push([offsets[i], offsets[j]]);
        if segs.len() > MAX_HULL_SEGMENTS {
            return vec![];
        }
        i = j + 1;
    }
    segs
}

/// Refuse shapes above this many elements: a sign of a unit error (mm for m).
pub(crate) const MAX_ELEMENTS_PER_LOG: usize = 100_000;

/// Derived rigid-body data of a [`LogClass`]. Offsets are relative to the centre of mass, in
/// the body frame (x along the stem towards the tip).
#[derive(Clone, Debug, PartialEq)]
pub struct LogShape {
    /// Number of elements N.
    pub n_elements: usize,
    /// Body-frame offsets `r_i − r_g` \[m\].
    pub offsets: Vec<[f64; 2]>,
    /// Body-frame unit axis of the chain of each element (one per offset; zero for elements
    /// without one), for normal/axial drag.
    pub axes: Vec<[f64; 2]>,
    /// Body-frame segments that, with radius `d/2`, cover every element: one per straight
    /// run of equally spaced elements (the stem, each branch), single elements as points
    /// (see [`hull_segments`]). The split of local time steps measures gaps between logs on
    /// them.
    pub hull: Vec<[[f64; 2]; 2]>,
    /// Where the stem centre lies relative to the centre of mass \[m\] (zero for a plain stem).
    pub stem_centre: [f64; 2],
    /// Element diameter d \[m\].
    pub diameter_m: f64,
    /// Element mass m = ρ(σ/ρ + C_M)A₃d³ \[kg\] (includes the added mass).
    pub element_mass: f64,
    /// Body mass M = N m \[kg\].
    pub body_mass: f64,
    /// Rotational inertia about the centre of mass I = m Σ|r_i − r_g|² [kg m²] (0 for one element).
    pub inertia: f64,
    /// Draft of a floating element \[m\]; `+∞` when σ/ρ ≥ 1.
    pub draft_m: f64,
    /// ½ρ C_D A₂ d² [kg/m]: drag force = drag_factor · |w| w.
    pub drag_factor: f64,
    /// Element volume A₃d³ \[m³\].
    pub element_volume: f64,
    /// Wood density σ [kg/m³].
    pub wood_density: f64,
    /// Water density ρ [kg/m³] used to build this shape.
    pub rho: f64,
    /// Gravity g [m/s²] used to build this shape.
    pub gravity: f64,
}

impl LogShape {
    /// Least effective mass of the body at an element centre along any direction \[kg\]:
    /// `1/m_eff = 1/M + r_max²/I` with r_max the furthest element centre from the centre of
    /// mass (M for a one-element log). A force through an element centre at offset r along
    /// n accelerates the contact point as a mass `1/(1/M + (r × n)²/I)` would, never less.
    pub fn least_effective_mass(&self) -> f64 {
        if self.inertia <= 0.0 {
            return self.body_mass;
        }
        let r2 = self
            .offsets
            .iter()
            .map(|o| o[0] * o[0] + o[1] * o[1])
            .fold(0.0, f64::max);
        1.0 / (1.0 / self.body_mass + r2 / self.inertia)
    }

    /// Bed normal force \[N\] on one element standing in water of depth `h` (its submerged
    /// weight, weight minus the buoyancy of the part below the water surface), zero when the
    /// element floats (`h ≥ draft`). `h ≤ 0` gives the full weight.
    #[inline]
    pub(crate) fn bed_normal_force(&self, h: f64) -> f64 {
        if h >= self.draft_m {
            return 0.0;
        }
        let f = submerged_volume_fraction(h / self.diameter_m);
        (self.gravity * self.element_volume * (self.wood_density - self.rho * f)).max(0.0)
    }

    /// Submerged volume \[m³\] of an element in water of depth `h`: `σ/ρ · A₃d³` when it
    /// floats (Archimedes), the volume below the surface `f(h/d) A₃d³` when it rests on the
    /// bed, 0 for `h ≤ 0`.
    #[inline]
    pub(crate) fn submerged_volume(&self, h: f64) -> f64 {
        if h >= self.draft_m {
            self.element_volume * self.wood_density / self.rho
        } else {
            self.element_volume * submerged_volume_fraction(h / self.diameter_m)
        }
    }

    /// Added mass of an element, `C_M ρ A₃d³` \[kg\] (the part of `element_mass` that is
    /// not wood).
    #[inline]
    pub(crate) fn added_mass(&self) -> f64 {
        self.element_mass - self.wood_density * self.element_volume
    }

    /// Factor [0, 1] on the drag of an element in water of depth `h`: 1 when it floats, and
    /// for a grounded element the wetted frontal area at depth `h` over the one at its
    /// floating draft (a circular segment), so the drag vanishes continuously as the water
    /// leaves. (The paper applies A₂d² to every element; it has no grounded logs.)
    #[inline]
    pub(crate) fn drag_depth_factor(&self, h: f64) -> f64 {
        // h ≥ min(draft, d), without the NaN-aware min on this path of every element
        if h >= self.draft_m || h >= self.diameter_m {
            return 1.0;
        }
        let h_ref = self.draft_m.min(self.diameter_m);
        if h <= 0.0 {
            return 0.0;
        }
        circle_segment_fraction(h / self.diameter_m)
            / circle_segment_fraction(h_ref / self.diameter_m)
    }
}

/// Fraction of a sphere's volume below a plane at height `x·d` above its bottom:
/// `x² (3 − 2x)`, clamped to `[0, 1]`.
pub(crate) fn submerged_volume_fraction(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Fraction of a circle's area (diameter 1) below a chord at height `x` above its bottom.
pub(crate) fn circle_segment_fraction(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    let r = 0.5;
    let a = r * r * ((r - x) / r).clamp(-1.0, 1.0).acos()
        - (r - x) * (2.0 * r * x - x * x).max(0.0).sqrt();
    a / (std::f64::consts::PI * r * r)
}

/// Draft over diameter of a floating sphere of density ratio `s` ∈ (0, 1): the root `x` of
/// `x² (3 − 2x) = s` in `[0, 1]`. Newton's method from `x = 0.5`, kept inside a bisection
/// bracket; converges to round-off in a few iterations.
pub(crate) fn sphere_draft_fraction(s: f64) -> f64 {
    if s <= 0.0 {
        return 0.0;
    }
    if s >= 1.0 {
        return 1.0;
    }
    // On [0, 1] the slope 6x(1 − x) is ≥ 0: the root's bracket rises.
    crate::roots::bracketed_newton(
        |x| (x * x * (3.0 - 2.0 * x) - s, 6.0 * x * (1.0 - x)),
        false,
        0.0,
        1.0,
        |_| 1e-15,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draft_solves_the_cubic() {
        for &s in &[0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99] {
            let x = sphere_draft_fraction(s);
            assert!(
                (submerged_volume_fraction(x) - s).abs() < 1e-14,
                "s={s} x={x}"
            );
        }
        assert!((sphere_draft_fraction(0.5) - 0.5).abs() < 1e-15);
        let x = sphere_draft_fraction(0.7);
        assert!((x - 0.6368).abs() < 1e-4, "{x}");
    }

    #[test]
    fn stem_masses_and_inertia() {
        let c = LogClass::stem("s", 10.0, 0.2, 0.7);
        let s = c.build(1000.0, 9.81).unwrap();
        assert_eq!(s.n_elements, 50);
        let m = 1000.0 * (0.7 + 0.5) * std::f64::consts::PI / 6.0 * 0.008;
        assert!((s.element_mass - m).abs() < 1e-12 * m);
        assert!((s.body_mass - 50.0 * m).abs() < 1e-10);
        // I = m Σ x_i², x_i = (i − 24.5)·0.2
        let sum: f64 = (0..50).map(|i| ((i as f64 - 24.5) * 0.2).powi(2)).sum();
        assert!((s.inertia - m * sum).abs() < 1e-9 * s.inertia);
        assert!((s.draft_m - 0.2 * sphere_draft_fraction(0.7)).abs() < 1e-15);
        let mean: [f64; 2] = s
            .offsets
            .iter()
            .fold([0.0, 0.0], |a, r| [a[0] + r[0], a[1] + r[1]]);
        assert!(mean[0].abs() < 1e-12 && mean[1].abs() < 1e-12);
    }

    #[test]
    fn branches_and_root_wad_recentre() {
        let c = LogClass::stem("b", 4.0, 0.2, 0.7)
            .with_branch(BranchPosition::Fraction(0.75), 30.0, 1.0)
            .with_branch(BranchPosition::FromCentre(-0.5), -45.0, 0.6)
            .with_root_wad(0.4, RootWadShape::Disc);
        let s = c.build(1000.0, 9.81).unwrap();
        // stem 20 + 5 + 3 + rings at 0.2 (6) and 0.4 (13)
        assert_eq!(s.n_elements, 20 + 5 + 3 + 6 + 13);
        let n = s.n_elements as f64;
        let mean = s
            .offsets
            .iter()
            .fold([0.0, 0.0], |a, r| [a[0] + r[0] / n, a[1] + r[1] / n]);
        assert!(mean[0].abs() < 1e-12 && mean[1].abs() < 1e-12);
        // the root wad pulls the centre of mass towards the base (stem centre is at +x)
        assert!(s.stem_centre[0] > 0.0);
    }

    #[test]
    fn hull_covers_every_element_with_one_segment_per_straight_run() {
        let dist = |p: [f64; 2], s: &[[f64; 2]; 2]| {
            let (ex, ey) = (s[1][0] - s[0][0], s[1][1] - s[0][1]);
            let l2 = ex * ex + ey * ey;
            let t = if l2 > 0.0 {
                (((p[0] - s[0][0]) * ex + (p[1] - s[0][1]) * ey) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (s[0][0] + t * ex - p[0]).hypot(s[0][1] + t * ey - p[1])
        };
        let stem = LogClass::stem("s", 10.0, 0.2, 0.7)
            .build(1000.0, 9.81)
            .unwrap();
        assert_eq!(stem.hull.len(), 1);
        let branched = LogClass::stem("b", 10.0, 0.2, 0.7)
            .with_branch(BranchPosition::Fraction(0.4), 35.0, 3.0)
            .with_branch(BranchPosition::Fraction(0.7), -35.0, 3.0)
            .build(1000.0, 9.81)
            .unwrap();
        assert_eq!(branched.hull.len(), 3, "stem and two branches");
        for s in [&stem, &branched] {
            for p in &s.offsets {
                let near = s.hull.iter().map(|h| dist(*p, h)).fold(f64::MAX, f64::min);
                assert!(
                    near <= 1e-9 * s.diameter_m,
                    "element {p:?} is {near} m off the hull"
                );
            }
        }
        // a root wad's rings: too many runs, no hull (the body box's capsule is used)
        let wad = LogClass::stem("w", 4.0, 0.2, 0.7)
            .with_root_wad(0.4, RootWadShape::Disc)
            .build(1000.0, 9.81)
            .unwrap();
        assert!(wad.hull.is_empty(), "{} segments", wad.hull.len());
    }

    #[test]
    fn bed_force_and_drag_factor() {
        let s = LogClass::stem("s", 1.0, 0.2, 0.7)
            .build(1000.0, 9.81)
            .unwrap();
        let w = 9.81 * s.element_volume * 700.0;
        assert!((s.bed_normal_force(0.0) - w).abs() < 1e-9);
        assert_eq!(s.bed_normal_force(s.draft_m), 0.0);
        assert!(s.bed_normal_force(0.5 * s.draft_m) > 0.0);
        assert!(s.bed_normal_force(0.999999 * s.draft_m) < 1e-4 * w);
        assert_eq!(s.drag_depth_factor(1.0), 1.0);
        assert_eq!(s.drag_depth_factor(0.0), 0.0);
        assert!((s.drag_depth_factor(0.9999999 * s.draft_m) - 1.0).abs() < 1e-5);
        assert!((circle_segment_fraction(0.5) - 0.5).abs() < 1e-15);
        assert!((circle_segment_fraction(1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_classes_name_the_field() {
        let bad = [
            LogClass::stem("x", 0.0, 0.2, 0.7),
            LogClass::stem("x", 1.0, -0.2, 0.7),
            LogClass::stem("x", 1.0, 0.2, f64::NAN),
            LogClass::stem("x", 1.0, 0.2, 0.7).with_spacing(0.3),
            LogClass::stem("x", 1.0, 0.2, 0.7).with_drag_coefficient(-1.0),
            LogClass::stem("x", 1.0, 0.2, 0.7).with_branch(BranchPosition::Fraction(1.5), 0.0, 1.0),
            LogClass::stem("x", 1.0, 0.2, 0.7).with_root_wad(0.0, RootWadShape::Ring),
        ];
        let names = [
            "length_m",
            "diameter_m",
            "density_ratio",
            "spacing_m",
            "drag_coefficient",
            "branches[0].position",
            "root_wad.radius_m",
        ];
        for (c, name) in bad.iter().zip(names) {
            match c.build(1000.0, 9.81) {
                Err(Error::InvalidArgument { name: n, .. }) => {
                    assert_eq!(n, format!("log_class[x].{name}"))
                }
                other => panic!("expected an error for {name}, got {other:?}"),
            }
        }
    }
}
