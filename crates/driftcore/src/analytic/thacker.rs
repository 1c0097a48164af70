//! Thacker's (1981) frictionless oscillations with a moving wet/dry front: the planar
//! surface in a paraboloid (SWASHES "Planar surface in a paraboloid", [`ThackerPlanar`]),
//! the radially symmetric paraboloid ([`ThackerRadial`]) and the 1-D planar surface in a
//! parabola (SWASHES "Planar surface in a parabola without friction", [`ThackerParabola`]).

use std::f64::consts::PI;

/// Thacker's planar-surface solution in a paraboloid of revolution.
///
/// With centred coordinates X = x − L/2, Y = y − L/2, r² = X² + Y² and
/// ω = √(2 g h0)/a:
///
/// ```text
/// bed           z(x, y)    = −h0 (1 − r²/a²)
/// free surface  η_s(x,y,t) = η h0/a² (2 X cos ωt + 2 Y sin ωt − η)
/// depth         h          = max(0, η_s − z)
///                          = max(0, h0/a² (a² − (X − η cos ωt)² − (Y − η sin ωt)²))
/// velocity      u = −η ω sin ωt,   v = η ω cos ωt      (wet points; 0 where dry)
/// ```
///
/// The free surface is a tilted plane; the water occupies the disc of radius
/// a centred at (L/2 + η cos ωt, L/2 + η sin ωt), which orbits the basin
/// centre with period 2π/ω, so the volume π h0 a²/2 is constant. SWASHES:
/// a = 1 m, h0 = 0.1 m, η = 0.5 m, L = 4 m, domain [0, 4]².
///
/// The disc stays inside the domain only if η + a ≤ L/2 (not checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThackerPlanar {
    /// Radius (m) at which the bed crosses z = 0; also the radius of the wet disc.
    pub a: f64,
    /// r0 (m; 0.8 in SWASHES) belongs to the radially symmetric, curved-surface
    /// Thacker case (SWASHES "Radially symmetrical paraboloid"); it does not
    /// enter this planar solution and is carried only so the scene parameters
    /// pass through unchanged.
    pub r0: f64,
    /// Depth (m) at the basin centre when the water is at rest.
    pub h0: f64,
    /// Radius (m) of the orbit of the wet disc's centre (η in SWASHES).
    pub eta: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Side (m) of the square domain [0, L]²; the basin is centred at (L/2, L/2).
    pub l: f64,
}

impl ThackerPlanar {
    /// Case with basin radius `a` (m), `r0` (m, unused, see field), centre
    /// depth `h0` (m), orbit radius `eta` (m), gravity `g` (m/s²) and domain
    /// side `l` (m).
    pub fn new(a: f64, r0: f64, h0: f64, eta: f64, g: f64, l: f64) -> Self {
        ThackerPlanar {
            a,
            r0,
            h0,
            eta,
            g,
            l,
        }
    }

    /// The SWASHES parameters: a = 1, r0 = 0.8, h0 = 0.1, η = 0.5, L = 4 (m).
    pub fn default_swashes(g: f64) -> Self {
        Self::new(1.0, 0.8, 0.1, 0.5, g, 4.0)
    }

    /// Angular frequency ω = √(2 g h0)/a (rad/s).
    pub fn omega(&self) -> f64 {
        (2.0 * self.g * self.h0).sqrt() / self.a
    }

    /// Period T = 2π/ω (s).
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega()
    }

    /// Bed elevation z = −h0 (1 − r²/a²) (m), r measured from (L/2, L/2).
    pub fn bed(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = self.centred(x, y);
        -self.h0 * (1.0 - (dx * dx + dy * dy) / (self.a * self.a))
    }

    /// Planar free-surface elevation η_s (m) at time `t` (s). The water surface
    /// only where it lies above the bed ([`ThackerPlanar::state`] has h > 0).
    pub fn free_surface(&self, x: f64, y: f64, t: f64) -> f64 {
        let (dx, dy) = self.centred(x, y);
        let (sin, cos) = (self.omega() * t).sin_cos();
        self.eta * self.h0 / (self.a * self.a) * (2.0 * dx * cos + 2.0 * dy * sin - self.eta)
    }

    /// Exact (h, u, v) in (m, m/s, m/s) at (`x`, `y`) (m) and time `t` (s);
    /// formula on the type. Dry points (h = 0, including the shoreline itself)
    /// return (0, 0, 0).
    pub fn state(&self, x: f64, y: f64, t: f64) -> (f64, f64, f64) {
        let omega = self.omega();
        let (sin, cos) = (omega * t).sin_cos();
        let (dx, dy) = self.centred(x, y);
        let (ox, oy) = (dx - self.eta * cos, dy - self.eta * sin);
        // This form equals η_s − z exactly but has no cancellation near the
        // shoreline, where the two terms are nearly equal.
        let h = self.h0 / (self.a * self.a) * (self.a * self.a - ox * ox - oy * oy);
        if h > 0.0 {
            (h, -self.eta * omega * sin, self.eta * omega * cos)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// Wet region at time `t` (s): the disc `(centre_x, centre_y, radius)` in m,
    /// centre (L/2 + η cos ωt, L/2 + η sin ωt), radius a.
    pub fn wet_disc(&self, t: f64) -> (f64, f64, f64) {
        let (sin, cos) = (self.omega() * t).sin_cos();
        (
            0.5 * self.l + self.eta * cos,
            0.5 * self.l + self.eta * sin,
            self.a,
        )
    }

    /// Shoreline crossings along the line `y` at time `t`: the wet interval
    /// `(x_left, x_right)` in m, or `None` if the line misses the wet disc (or
    /// only touches it).
    #[cfg(test)]
    pub(crate) fn shoreline_x(&self, t: f64, y: f64) -> Option<(f64, f64)> {
        let (cx, cy, radius) = self.wet_disc(t);
        let half_chord_sq = radius * radius - (y - cy) * (y - cy);
        if half_chord_sq > 0.0 {
            let half_chord = half_chord_sq.sqrt();
            Some((cx - half_chord, cx + half_chord))
        } else {
            None
        }
    }

    /// Water volume π h0 a²/2 (m³), constant in time.
    pub fn volume(&self) -> f64 {
        0.5 * PI * self.h0 * self.a * self.a
    }

    fn centred(&self, x: f64, y: f64) -> (f64, f64) {
        (x - 0.5 * self.l, y - 0.5 * self.l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    fn midpoint_volume(case: &ThackerPlanar, t: f64, cells_per_side: usize) -> f64 {
        let dx = case.l / cells_per_side as f64;
        let mut volume = 0.0;
        for j in 0..cells_per_side {
            let y = (j as f64 + 0.5) * dx;
            for i in 0..cells_per_side {
                volume += case.state((i as f64 + 0.5) * dx, y, t).0;
            }
        }
        volume * dx * dx
    }

    #[test]
    fn volume_is_constant_in_time() {
        let case = ThackerPlanar::default_swashes(G);
        let period = case.period();
        for k in 0..6 {
            let t = k as f64 * period / 5.3;
            let volume = midpoint_volume(&case, t, 800);
            let relative = (volume - case.volume()) / case.volume();
            assert!(
                relative.abs() < 1e-4,
                "t={t}: volume {volume} vs {}",
                case.volume()
            );
        }
    }

    #[test]
    fn free_surface_is_planar_and_depth_consistent() {
        let case = ThackerPlanar::default_swashes(G);
        let t = 0.37 * case.period();
        let (cx, cy, _) = case.wet_disc(t);
        let points = [
            (0.1, 0.3),
            (0.6, -0.1),
            (-0.2, 0.5),
            (0.4, -0.7),
            (-0.75, 0.0),
        ]
        .map(|(dx, dy)| (cx + dx, cy + dy));
        for &(x, y) in &points {
            let (h, _, _) = case.state(x, y, t);
            assert!(h > 0.0, "({x},{y}) should be wet");
            let surface = h + case.bed(x, y);
            assert!((surface - case.free_surface(x, y, t)).abs() < 1e-14);
        }
        // A plane has zero second differences in every direction.
        let surface = |x: f64, y: f64| case.state(x, y, t).0 + case.bed(x, y);
        let d = 0.05;
        for &(x, y) in &points {
            let dxx = surface(x + d, y) - 2.0 * surface(x, y) + surface(x - d, y);
            let dxy = surface(x + d, y + d) - surface(x + d, y - d) - surface(x - d, y + d)
                + surface(x - d, y - d);
            let dyy = surface(x, y + d) - 2.0 * surface(x, y) + surface(x, y - d);
            assert!(dxx.abs() < 1e-14 && dxy.abs() < 1e-14 && dyy.abs() < 1e-14);
        }
    }

    #[test]
    fn state_satisfies_shallow_water_equations() {
        let case = ThackerPlanar::default_swashes(G);
        let d = 1e-4;
        let conserved = |x: f64, y: f64, t: f64| {
            let (h, u, v) = case.state(x, y, t);
            (h, h * u, h * v, u, v)
        };
        for &(dx, dy, t) in &[
            (0.1, 0.3, 0.4),
            (0.6, -0.1, 1.7),
            (-0.2, 0.5, 2.9),
            (0.0, 0.0, 3.3),
        ] {
            let (cx, cy, _) = case.wet_disc(t);
            let (x, y) = (cx + dx, cy + dy);
            let (h, _, _, u, v) = conserved(x, y, t);
            assert!(h > 0.01);
            let ddt = |f: &dyn Fn((f64, f64, f64, f64, f64)) -> f64| {
                (f(conserved(x, y, t + d)) - f(conserved(x, y, t - d))) / (2.0 * d)
            };
            let ddx = |f: &dyn Fn((f64, f64, f64, f64, f64)) -> f64| {
                (f(conserved(x + d, y, t)) - f(conserved(x - d, y, t))) / (2.0 * d)
            };
            let ddy = |f: &dyn Fn((f64, f64, f64, f64, f64)) -> f64| {
                (f(conserved(x, y + d, t)) - f(conserved(x, y - d, t))) / (2.0 * d)
            };
            let zx = (case.bed(x + d, y) - case.bed(x - d, y)) / (2.0 * d);
            let zy = (case.bed(x, y + d) - case.bed(x, y - d)) / (2.0 * d);
            let mass = ddt(&|s| s.0) + ddx(&|s| s.1) + ddy(&|s| s.2);
            let x_momentum = ddt(&|s| s.1)
                + ddx(&|s| s.1 * s.3 + 0.5 * G * s.0 * s.0)
                + ddy(&|s| s.1 * s.4)
                + G * h * zx;
            let y_momentum = ddt(&|s| s.2)
                + ddx(&|s| s.2 * s.3)
                + ddy(&|s| s.2 * s.4 + 0.5 * G * s.0 * s.0)
                + G * h * zy;
            let scale = case.omega() * case.h0;
            for residual in [
                mass,
                x_momentum / (u.abs() + v.abs()),
                y_momentum / (u.abs() + v.abs()),
            ] {
                assert!(
                    residual.abs() < 1e-6 * scale,
                    "residual {residual} at ({x},{y},{t})"
                );
            }
        }
    }

    #[test]
    fn wet_region_is_the_orbiting_disc() {
        let case = ThackerPlanar::default_swashes(G);
        let t = 0.2 * case.period();
        let (cx, cy, radius) = case.wet_disc(t);
        assert!((radius - 1.0).abs() < 1e-15);
        let y = cy + 0.3;
        let (x_left, x_right) = case.shoreline_x(t, y).unwrap();
        assert!((x_right - x_left - 2.0 * (1.0f64 - 0.09).sqrt()).abs() < 1e-14);
        assert!(
            case.state(x_left + 1e-6, y, t).0 > 0.0 && case.state(x_left - 1e-6, y, t).0 == 0.0
        );
        assert!(
            case.state(x_right - 1e-6, y, t).0 > 0.0 && case.state(x_right + 1e-6, y, t).0 == 0.0
        );
        assert_eq!(case.state(x_right + 1e-6, y, t), (0.0, 0.0, 0.0));
        assert!(case.shoreline_x(t, cy + 1.01).is_none());
        // Disc within the SWASHES domain at all times, and periodic.
        assert!(cx + radius < case.l && cx - radius > 0.0);
        let (h0, u0, v0) = case.state(2.2, 2.1, 0.3);
        let (h1, u1, v1) = case.state(2.2, 2.1, 0.3 + 2.0 * case.period());
        assert!((h0 - h1).abs() < 1e-13 && (u0 - u1).abs() < 1e-13 && (v0 - v1).abs() < 1e-13);
        // At t = 0 the disc is shifted by η along +x and the flow goes along +y.
        assert_eq!(case.wet_disc(0.0), (2.5, 2.0, 1.0));
        let (_, u, v) = case.state(2.5, 2.0, 0.0);
        assert!(u.abs() < 1e-15 && (v - 0.5 * case.omega()).abs() < 1e-15);
    }
}

/// Thacker's radially symmetric oscillation in the same paraboloid, with a curved free surface
/// (SWASHES §4.2.1 "Radially symmetrical paraboloid"), frictionless.
///
/// With r the distance from the basin centre, A = (a² − r0²)/(a² + r0²), ω = √(8 g h0)/a:
///
/// ```text
/// bed           z(r)    = −h0 (1 − r²/a²)
/// free surface  η(r, t) = h0 [√(1 − A²)/(1 − A cos ωt) − 1 − r²/a² ((1 − A²)/(1 − A cos ωt)² − 1)]
/// depth         h       = max(0, η − z)
/// velocity      u_r     = ω r A sin ωt / (2 (1 − A cos ωt))   (radial; wet points)
/// ```
///
/// At t = 0 the water is at rest under a paraboloidal surface η = η₀ + κ r², which the scene
/// sets as `initial.kind = "surface"` ([`ThackerRadial::initial_surface`]); the shoreline
/// breathes with period 2π/ω. SWASHES: a = 1 m, r0 = 0.8 m, h0 = 0.1 m, domain [0, 4]².
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ThackerRadial {
    /// Radius (m) at which the bed crosses z = 0.
    pub a: f64,
    /// Radius (m) of the shoreline when the surface is flat (η = 0).
    pub r0: f64,
    /// Depth (m) at the basin centre when the water is at rest.
    pub h0: f64,
    pub g: f64,
    /// Basin centre (m).
    pub centre: (f64, f64),
}

impl ThackerRadial {
    /// The SWASHES parameters: a = 1, r0 = 0.8, h0 = 0.1 (m), centred in [0, 4]².
    pub fn default_swashes(g: f64) -> Self {
        ThackerRadial {
            a: 1.0,
            r0: 0.8,
            h0: 0.1,
            g,
            centre: (2.0, 2.0),
        }
    }

    fn big_a(&self) -> f64 {
        (self.a * self.a - self.r0 * self.r0) / (self.a * self.a + self.r0 * self.r0)
    }

    /// ω [1/s].
    pub fn omega(&self) -> f64 {
        (8.0 * self.g * self.h0).sqrt() / self.a
    }

    /// Period 2π/ω [s].
    #[cfg(test)]
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega()
    }

    /// The surface at t = 0 as (η₀ [m], κ [1/m]): η = η₀ + κ r².
    #[cfg(test)]
    pub(crate) fn initial_surface(&self) -> (f64, f64) {
        let a = self.big_a();
        let level = self.h0 * ((1.0 - a * a).sqrt() / (1.0 - a) - 1.0);
        let k = -self.h0 / (self.a * self.a) * ((1.0 - a * a) / (1.0 - a).powi(2) - 1.0);
        (level, k)
    }

    /// (h, u, v) at (x, y) and time t.
    pub fn state(&self, x: f64, y: f64, t: f64) -> (f64, f64, f64) {
        let (dx, dy) = (x - self.centre.0, y - self.centre.1);
        let r2 = dx * dx + dy * dy;
        let (a, w) = (self.big_a(), self.omega());
        let den = 1.0 - a * (w * t).cos();
        let eta = self.h0
            * ((1.0 - a * a).sqrt() / den
                - 1.0
                - r2 / (self.a * self.a) * ((1.0 - a * a) / (den * den) - 1.0));
        let z = -self.h0 * (1.0 - r2 / (self.a * self.a));
        let h = (eta - z).max(0.0);
        if h == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        // u_r / r, times (dx, dy).
        let f = w * a * (w * t).sin() / (2.0 * den);
        (h, f * dx, f * dy)
    }
}

#[cfg(test)]
mod radial_tests {
    use super::*;

    #[test]
    fn the_radial_solution_keeps_its_volume_and_returns_after_a_period() {
        let th = ThackerRadial::default_swashes(9.81);
        let volume = |t: f64| {
            let n = 800;
            let d = 4.0 / n as f64;
            (0..n * n)
                .map(|k| {
                    let (x, y) = ((k / n) as f64 * d + 0.5 * d, (k % n) as f64 * d + 0.5 * d);
                    th.state(x, y, t).0 * d * d
                })
                .sum::<f64>()
        };
        let (v0, v1) = (volume(0.0), volume(0.3 * th.period()));
        assert!((v0 - v1).abs() < 1e-4 * v0, "{v0} {v1}");
        let (level, k) = th.initial_surface();
        let (h, u, _) = th.state(2.3, 2.0, 0.0);
        let z = -0.1 * (1.0 - 0.09);
        assert!((h - (level + k * 0.09 - z)).abs() < 1e-14 && u == 0.0);
        let p = th.state(2.3, 2.1, th.period());
        let q = th.state(2.3, 2.1, 0.0);
        assert!((p.0 - q.0).abs() < 1e-12 && p.1.abs() < 1e-12);
    }
}

/// Thacker's 1-D planar surface oscillating in a parabola, frictionless (SWASHES
/// "Planar surface in a parabola without friction"; §4.1.2 of the issue's numbering, §4.2.1
/// in the published paper, whose 4.1.x are the dam breaks).
///
/// With X = x − L/2, ω = √(2 g h0)/a and the excursion s(t) = (B/ω) cos ωt:
///
/// ```text
/// bed           z(x)    = h0 (X²/a² − 1)
/// free surface  η(x, t) = −(h0/a²) s (2X + s)
/// depth         h       = max(0, η − z) = max(0, h0/a² (a² − (X + s)²))
/// velocity      u       = B sin ωt           (uniform over the wet interval; 0 where dry)
/// shorelines    x₁,₂(t) = L/2 − s ∓ a
/// ```
///
/// Derivation: with u = u(t) and η planar in x, momentum u' + g ∂η/∂x = 0 and continuity
/// ∂h/∂t + u ∂h/∂x = 0 (∂u/∂x = 0) for h = η − z hold at every wet x iff ∂η/∂x = −2 h0 s/a²,
/// s' = −u and u'' = −(2 g h0/a²) u. The water is a parabolic lens of half width a that
/// slides rigidly with u and keeps the volume 4 a h0/3 per unit width. At t = 0 it is at rest
/// under the tilted plane η = −(h0/a²)(2 s0 X + s0²), s0 = B/ω
/// ([`ThackerParabola::initial_surface`]). SWASHES: a = 1 m, h0 = 0.5 m, L = 4 m,
/// B = √(2 g h0)/(2a) (so s0 = a/2), domain [0, 4]; period 2π/ω = 2.0061 s for g = 9.81.
///
/// The lens stays inside the domain only if s0 + a ≤ L/2 (not checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThackerParabola {
    /// Half width (m) of the bowl where the bed crosses z = 0; also the lens's half width.
    pub a: f64,
    /// Depth (m) of the bowl below z = 0 at its centre (the lens's depth at rest).
    pub h0: f64,
    /// Amplitude B (m/s) of the velocity u = B sin ωt.
    pub b: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Length (m) of the domain [0, L]; the bowl is centred at L/2.
    pub l: f64,
}

impl ThackerParabola {
    /// The SWASHES parameters: a = 1 m, h0 = 0.5 m, L = 4 m, B = √(2 g h0)/(2a).
    pub fn default_swashes(g: f64) -> Self {
        let (a, h0) = (1.0, 0.5);
        ThackerParabola {
            a,
            h0,
            b: (2.0 * g * h0).sqrt() / (2.0 * a),
            g,
            l: 4.0,
        }
    }

    /// Angular frequency ω = √(2 g h0)/a (rad/s).
    pub fn omega(&self) -> f64 {
        (2.0 * self.g * self.h0).sqrt() / self.a
    }

    /// Period T = 2π/ω (s).
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega()
    }

    /// Excursion s(t) = (B/ω) cos ωt (m): the lens's centre is at L/2 − s.
    fn excursion(&self, t: f64) -> f64 {
        self.b / self.omega() * (self.omega() * t).cos()
    }

    /// Bed elevation z = h0 (X²/a² − 1) (m), X = x − L/2.
    pub fn bed(&self, x: f64) -> f64 {
        let dx = x - 0.5 * self.l;
        self.h0 * (dx * dx / (self.a * self.a) - 1.0)
    }

    /// Planar free-surface elevation η (m) at time `t` (s); the water surface only where it
    /// lies above the bed (between [`ThackerParabola::shorelines`]).
    pub fn free_surface(&self, x: f64, t: f64) -> f64 {
        let s = self.excursion(t);
        -self.h0 / (self.a * self.a) * s * (2.0 * (x - 0.5 * self.l) + s)
    }

    /// Exact (h, u) in (m, m/s) at `x` (m) and time `t` (s); formula on the type. Dry points
    /// (h = 0, including the shorelines themselves) return (0, 0).
    pub fn state(&self, x: f64, t: f64) -> (f64, f64) {
        let offset = x - 0.5 * self.l + self.excursion(t);
        // Equal to η − z, without the cancellation of the two near the shorelines.
        let h = self.h0 / (self.a * self.a) * (self.a * self.a - offset * offset);
        if h > 0.0 {
            (h, self.b * (self.omega() * t).sin())
        } else {
            (0.0, 0.0)
        }
    }

    /// The wet interval `(x₁, x₂)` (m) at time `t` (s): L/2 − s(t) ∓ a.
    pub fn shorelines(&self, t: f64) -> (f64, f64) {
        let centre = 0.5 * self.l - self.excursion(t);
        (centre - self.a, centre + self.a)
    }

    /// Where the exact depth equals `depth` (m), 0 ≤ depth < h0, at time `t` (s): the pair of
    /// points `(x_left, x_right)` (m) inside the shorelines, L/2 − s ∓ a √(1 − depth/h0).
    pub fn depth_contour(&self, depth: f64, t: f64) -> (f64, f64) {
        let centre = 0.5 * self.l - self.excursion(t);
        let half = self.a * (1.0 - depth / self.h0).sqrt();
        (centre - half, centre + half)
    }

    /// Water volume per unit width 4 a h0/3 (m²), constant in time.
    #[cfg(test)]
    pub(crate) fn volume_per_width(&self) -> f64 {
        4.0 * self.a * self.h0 / 3.0
    }

    /// The surface at t = 0 (water at rest) as (η at x = 0 [m], ∂η/∂x [-]):
    /// η = −(h0/a²)(2 s0 X + s0²), s0 = B/ω.
    #[cfg(test)]
    pub(crate) fn initial_surface(&self) -> (f64, f64) {
        let s0 = self.excursion(0.0);
        let gradient = -2.0 * self.h0 * s0 / (self.a * self.a);
        (self.free_surface(0.0, 0.0), gradient)
    }
}

#[cfg(test)]
mod parabola_tests {
    use super::*;

    const G: f64 = 9.81;

    fn midpoint_volume(case: &ThackerParabola, t: f64, cells: usize) -> f64 {
        let dx = case.l / cells as f64;
        (0..cells)
            .map(|i| case.state((i as f64 + 0.5) * dx, t).0)
            .sum::<f64>()
            * dx
    }

    #[test]
    fn the_lens_keeps_its_volume_over_a_period() {
        let case = ThackerParabola::default_swashes(G);
        assert!((case.volume_per_width() - 2.0 / 3.0).abs() < 1e-15);
        for k in 0..=10 {
            let t = k as f64 * case.period() / 10.0;
            let volume = midpoint_volume(&case, t, 20_000);
            let relative = (volume - case.volume_per_width()) / case.volume_per_width();
            // Midpoint rule on a lens with a kink at each end: error O(dx²).
            assert!(relative.abs() < 1e-6, "t = {t}: volume {volume}");
        }
    }

    #[test]
    fn state_satisfies_the_1d_shallow_water_equations() {
        let case = ThackerParabola::default_swashes(G);
        let d = 1e-4;
        let at = |x: f64, t: f64| {
            let (h, u) = case.state(x, t);
            (h, h * u, h * u * u + 0.5 * G * h * h)
        };
        let scale = case.omega() * case.h0;
        for &(offset, t) in &[(0.0, 0.3), (0.5, 0.8), (-0.7, 1.1), (0.9, 1.7), (-0.3, 2.9)] {
            let (x1, x2) = case.shorelines(t);
            let x = 0.5 * (x1 + x2) + offset * case.a;
            let (h, _, _) = at(x, t);
            assert!(h > 0.05, "x = {x} t = {t} should be wet");
            let ddt =
                |f: fn((f64, f64, f64)) -> f64| (f(at(x, t + d)) - f(at(x, t - d))) / (2.0 * d);
            let ddx =
                |f: fn((f64, f64, f64)) -> f64| (f(at(x + d, t)) - f(at(x - d, t))) / (2.0 * d);
            let zx = (case.bed(x + d) - case.bed(x - d)) / (2.0 * d);
            let mass = ddt(|s| s.0) + ddx(|s| s.1);
            let momentum = ddt(|s| s.1) + ddx(|s| s.2) + G * h * zx;
            // Central differences of quadratics in x and of smooth functions of t: O(d²).
            for (name, residual) in [("mass", mass), ("momentum", momentum)] {
                assert!(
                    residual.abs() < 1e-6 * scale,
                    "{name} residual {residual:e} at x = {x}, t = {t}"
                );
            }
            // The surface is the plane of `free_surface`, its slope the same everywhere.
            assert!((h + case.bed(x) - case.free_surface(x, t)).abs() < 1e-14);
        }
    }

    #[test]
    fn depth_vanishes_at_the_shorelines_and_the_motion_is_periodic() {
        let case = ThackerParabola::default_swashes(G);
        let t = 0.37 * case.period();
        let (x1, x2) = case.shorelines(t);
        assert!((x2 - x1 - 2.0 * case.a).abs() < 1e-15);
        for x in [x1, x2] {
            let (h, _) = case.state(x, t);
            assert!(h.abs() < 1e-15, "h = {h} at the shoreline {x}");
            assert!((case.free_surface(x, t) - case.bed(x)).abs() < 1e-15);
        }
        assert!(case.state(x1 + 1e-6, t).0 > 0.0 && case.state(x1 - 1e-6, t) == (0.0, 0.0));
        assert!(case.state(x2 - 1e-6, t).0 > 0.0 && case.state(x2 + 1e-6, t) == (0.0, 0.0));
        let (c1, c2) = case.depth_contour(0.1, t);
        assert!((case.state(c1, t).0 - 0.1).abs() < 1e-14);
        assert!((case.state(c2, t).0 - 0.1).abs() < 1e-14);
        // At t = 0 the lens is at rest in [0.5, 2.5] m under η = 0.875 − 0.5 x (SWASHES).
        let (xa, xb) = case.shorelines(0.0);
        assert!((xa - 0.5).abs() < 1e-15 && (xb - 2.5).abs() < 1e-15);
        let (level, gradient) = case.initial_surface();
        assert!((level - 0.875).abs() < 1e-15 && (gradient + 0.5).abs() < 1e-15);
        assert_eq!(case.state(1.5, 0.0).1, 0.0);
        // Its extreme excursions stay in [0.5, 3.5] ⊂ [0, 4]; after T it is back.
        let (xa, xb) = case.shorelines(0.5 * case.period());
        assert!((xa - 1.5).abs() < 1e-14 && (xb - 3.5).abs() < 1e-14);
        let p = case.state(1.2, 0.3 + case.period());
        let q = case.state(1.2, 0.3);
        assert!((p.0 - q.0).abs() < 1e-13 && (p.1 - q.1).abs() < 1e-13);
        assert!((case.period() - 2.006_066_7).abs() < 1e-6);
    }
}
