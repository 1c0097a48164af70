//! Bed elevation z_b [m] at cell centroids.
//!
//! z_b = z_outlet + S (s_end − s) + point bar(s, n) + Σ features(x, y, s), where s is the
//! distance along the channel centreline and n the signed distance from it (positive towards
//! the left bank). The longitudinal slope S is measured along the centreline, so a meander has
//! the same bed slope along its axis as a straight channel (its valley slope is S / sinuosity).
//! The features are the beds of the verification cases (a parabolic bump, a parabola, a
//! Gaussian hill, the MacDonald bed, a step, Thacker's paraboloid); they make analytic cases
//! scenes like any other.
use crate::analytic;

/// A point bar on the inner bank of each bend (DESIGN §2): the `[bed.point_bar]` of the
/// scene as parsed (one type, documented in the schema), checked by `scene::build`.
///
/// Its height scales with the local curvature |κ(s)| / κ_max and falls linearly from the
/// inner bank to zero at `extent × width` from it. On a straight reach (κ = 0) there is no bar.
pub use crate::scene::schema::PointBarSection as PointBar;

/// A bed feature added to the plane bed: the `[[bed.features]]` of the scene as parsed (one
/// type, documented in the schema), checked by `scene::build`.
pub use crate::scene::schema::BedFeatureSection as BedFeature;

impl BedFeature {
    /// The MacDonald solution whose bed a `macdonald` feature is (its profile subcritical
    /// unless the scene says otherwise); `None` for the other kinds.
    pub(crate) fn macdonald(&self, g: f64) -> Option<analytic::MacDonald> {
        match *self {
            BedFeature::Macdonald {
                length_m,
                unit_discharge_m2s,
                manning_n,
                depth_scale,
                profile,
            } => Some(analytic::MacDonald::with_profile(
                length_m,
                unit_discharge_m2s,
                manning_n,
                g,
                depth_scale,
                profile.unwrap_or(analytic::MacDonaldProfile::Subcritical),
            )),
            _ => None,
        }
    }
}

/// Everything that defines the bed.
#[derive(Clone, Debug, PartialEq)]
pub struct BedSpec {
    /// Longitudinal slope along the centreline [-]; 1/100 in the paper.
    pub slope: f64,
    /// Bed elevation at the outlet centreline [m].
    pub outlet_elevation_m: f64,
    pub point_bar: Option<PointBar>,
    pub features: Vec<BedFeature>,
    /// A surveyed bed (cross-sections or a raster), added to the rest (whose slope and outlet
    /// elevation are then 0).
    pub surface: Option<super::survey::BedSurface>,
}

impl Default for BedSpec {
    fn default() -> Self {
        BedSpec {
            slope: 0.0,
            outlet_elevation_m: 0.0,
            point_bar: None,
            features: vec![],
            surface: None,
        }
    }
}

/// Where a cell centre is, in both frames, plus the local centreline curvature.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BedPoint {
    pub x: f64,
    pub y: f64,
    pub s: f64,
    pub n: f64,
    /// Centreline curvature dθ/ds at s [1/m], positive when the channel turns left.
    pub curvature: f64,
}

impl BedSpec {
    /// Bed elevation at each point. `s_end` is the centreline length, `half_width` the half
    /// width, `kappa_max` the largest |curvature| of the reach (scales the bar), `g` gravity
    /// (the MacDonald bed depends on it).
    pub(crate) fn evaluate(
        &self,
        points: &[BedPoint],
        s_end: f64,
        half_width: f64,
        kappa_max: f64,
        g: f64,
    ) -> Vec<f64> {
        // Built once: the MacDonald bed is a quadrature table.
        let macdonald: Vec<Option<analytic::MacDonald>> =
            self.features.iter().map(|f| f.macdonald(g)).collect();
        points
            .iter()
            .map(|p| {
                let mut z = self.outlet_elevation_m + self.slope * (s_end - p.s);
                if let Some(bar) = &self.point_bar {
                    if kappa_max > 0.0 && p.curvature != 0.0 {
                        // The inner bank is on the side the channel turns to: left (n > 0) for κ > 0.
                        let dist_from_inner = half_width - p.curvature.signum() * p.n;
                        let reach = bar.extent * 2.0 * half_width;
                        let ramp = (1.0 - dist_from_inner / reach).max(0.0);
                        z += bar.height_m * (p.curvature.abs() / kappa_max) * ramp;
                    }
                }
                for (f, mac) in self.features.iter().zip(&macdonald) {
                    z += match *f {
                        BedFeature::ParabolicBump {
                            centre_s_m,
                            half_width_m,
                            height_m,
                        } => {
                            let r = (p.s - centre_s_m) / half_width_m;
                            (height_m * (1.0 - r * r)).max(0.0)
                        }
                        BedFeature::Parabola {
                            centre_s_m,
                            rise_m,
                            over_m,
                        } => {
                            let r = (p.s - centre_s_m) / over_m;
                            rise_m * r * r
                        }
                        BedFeature::GaussianHill {
                            s_m,
                            n_m,
                            radius_m,
                            height_m,
                        } => {
                            let r2 =
                                ((p.s - s_m).powi(2) + (p.n - n_m).powi(2)) / (radius_m * radius_m);
                            height_m * (-r2).exp()
                        }
                        BedFeature::Macdonald { .. } => mac.as_ref().map_or(0.0, |m| m.bed(p.s)),
                        BedFeature::Step { s_m, height_m } => {
                            if p.s >= s_m {
                                height_m
                            } else {
                                0.0
                            }
                        }
                        BedFeature::Paraboloid {
                            x_m,
                            y_m,
                            a_m,
                            h0_m,
                        } => {
                            let r2 = (p.x - x_m).powi(2) + (p.y - y_m).powi(2);
                            -h0_m * (1.0 - r2 / (a_m * a_m))
                        }
                    };
                }
                z
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::schema::BedSection;

    fn on_centreline(s: f64) -> BedPoint {
        BedPoint {
            x: s,
            y: 0.0,
            s,
            n: 0.0,
            curvature: 0.0,
        }
    }

    #[test]
    fn parabola_feature_is_rise_times_the_squared_distance_over_its_length() {
        // Thacker's 1-D bed z = h0 ((x − 2)²/a² − 1), h0 = 0.5 m, a = 1 m, plus a second
        // parabola open downwards to check the scales.
        let bed = BedSpec {
            outlet_elevation_m: -0.5,
            features: vec![
                BedFeature::Parabola {
                    centre_s_m: 2.0,
                    rise_m: 0.5,
                    over_m: 1.0,
                },
                BedFeature::Parabola {
                    centre_s_m: 1.0,
                    rise_m: -0.3,
                    over_m: 4.0,
                },
            ],
            ..BedSpec::default()
        };
        let stations = [0.0, 0.5, 1.23, 2.0, 2.7, 4.0];
        let points: Vec<BedPoint> = stations.iter().map(|&s| on_centreline(s)).collect();
        let z = bed.evaluate(&points, 4.0, 0.1, 0.0, 9.81);
        for (&s, &z) in stations.iter().zip(&z) {
            let exact = 0.5 * ((s - 2.0).powi(2) - 1.0) - 0.3 * ((s - 1.0) / 4.0).powi(2);
            assert!(
                (z - exact).abs() <= 1e-15,
                "s = {s}: z = {z}, exact {exact}"
            );
        }
        // At the vertex the first parabola adds nothing: the outlet elevation −h0 and the second.
        assert_eq!(z[3], -0.5 - 0.3 / 16.0);
    }

    #[test]
    fn parabola_feature_with_a_bad_value_is_an_error_naming_the_key() {
        let with = |centre: f64, rise: f64, over: f64| BedSection {
            features: vec![BedFeature::Parabola {
                centre_s_m: centre,
                rise_m: rise,
                over_m: over,
            }],
            ..BedSection::default()
        };
        assert!(crate::scene::build::bed_spec(&with(2.0, 0.5, 1.0)).is_ok());
        for (section, key, value) in [
            (with(2.0, 0.5, 0.0), "bed.features[0].over_m", "0"),
            (with(2.0, 0.5, -1.0), "bed.features[0].over_m", "-1"),
            (with(2.0, f64::NAN, 1.0), "bed.features[0].rise_m", "NaN"),
            (
                with(f64::INFINITY, 0.5, 1.0),
                "bed.features[0].centre_s_m",
                "inf",
            ),
        ] {
            let e = crate::scene::build::bed_spec(&section).unwrap_err();
            let m = e.to_string();
            assert!(
                m.contains(key) && m.contains(value) && m.contains("a finite number"),
                "{m}"
            );
        }
    }
}
