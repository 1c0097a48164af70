//! Stability suite (issue 6, item 2): scenes that are hard on the numerics — steep dry beds,
//! stiff friction, shocks, transcritical flow, sudden floods, stiff contacts, dense jams, dry
//! bars, logs leaving the domain, steps above the stability limit, and a state broken on
//! purpose. Each scene runs through `driftcore::Simulation` step by step, and after every
//! step the whole state is checked: no NaN, h ≥ 0 in every cell, the water volume balance
//! (V − V₀ − inflow + outflow, [`driftcore::Model::mass_error`]) within 1e-10 of the volume,
//! the speed of every wet cell below a physical bound stated per case, and for driftwood the
//! overlaps and the elements' positions. The measured numbers are printed (`--nocapture`).
//!
//! `STABILITY_JAM_SECONDS=120 cargo test --release --test stability jam -- --nocapture` runs
//! the 2,000-log jam for the full 120 s (the default is shorter, see the test).
//!
//! Each test writes its scene out in full, on purpose: the bound it asserts depends on those
//! values, and the reader sees them beside it.
mod common;

use driftcore::diagnostics::slot_statuses;
use driftcore::LogStatus;
use driftcore::{Error, Scene, Simulation};
use std::time::Instant;

const G: f64 = 9.81;
/// Water volume balance asserted after every step (relative to the larger of the initial
/// volume and the inflow so far).
const VOLUME_TOLERANCE: f64 = 1e-10;

fn scene(name: &str, text: &str) -> Scene {
    Scene::from_toml(
        text,
        &format!("<stability: {name}>"),
        std::path::Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn build(name: &str, text: &str) -> Simulation {
    Simulation::new(scene(name, text)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// What a run measured, over all its steps.
#[derive(Clone, Debug)]
struct Measured {
    max_speed: f64,
    /// Smallest depth of any cell, dry ones included [m].
    min_h: f64,
    /// Largest depth [m].
    max_h: f64,
    max_volume_error: f64,
    /// Largest element–element overlap over the DEM sub-steps, over d.
    max_overlap: f64,
    /// Largest element–pier/tree/wall overlap over the sub-steps, over d.
    max_boundary_overlap: f64,
    /// Sub-steps × logs stopped by the dry-cell rule.
    dry_stops: usize,
    steps: u64,
    wall_s: f64,
}

impl Measured {
    fn new() -> Measured {
        Measured {
            max_speed: 0.0,
            min_h: f64::INFINITY,
            max_h: 0.0,
            max_volume_error: 0.0,
            max_overlap: 0.0,
            max_boundary_overlap: 0.0,
            dry_stops: 0,
            steps: 0,
            wall_s: 0.0,
        }
    }

    fn print(&self, name: &str, bound: &str) {
        eprintln!(
            "stability | {name} | steps {} | wall {:.2} s | max |u| {:.3} m/s ({bound}) | min h {:.3e} m, max h {:.3} m | volume error {:.2e} | max overlap {:.2e} d (logs), {:.2e} d (piers/walls) | dry-cell stops {}",
            self.steps,
            self.wall_s,
            self.max_speed,
            self.min_h,
            self.max_h,
            self.max_volume_error,
            self.max_overlap,
            self.max_boundary_overlap,
            self.dry_stops
        );
    }

    /// Asserts that no element overlapped another log, a pier, a tree or a wall by `bound`
    /// of its diameter or more in any sub-step.
    fn assert_overlaps_below(&self, bound: f64) {
        assert!(
            self.max_overlap < bound && self.max_boundary_overlap < bound,
            "overlaps over the run {} (logs), {} (piers/walls) of d, bound {bound}",
            self.max_overlap,
            self.max_boundary_overlap
        );
    }
}

/// Checks the state after a step: finite, h ≥ 0, wet speeds ≤ `speed_bound`, the volume
/// balance, finite element positions; folds the numbers into `m`.
fn check_state(sim: &Simulation, speed_bound: f64, m: &mut Measured, name: &str) {
    let st = &sim.model.state;
    let dry = sim.model.solver.params.dry_depth;
    let t = sim.model.time_s;
    let nj = sim.model.grid.nj;
    for c in 0..st.h.len() {
        let (h, qx, qy) = (st.h[c], st.hu[c], st.hv[c]);
        assert!(
            h.is_finite() && qx.is_finite() && qy.is_finite(),
            "{name}: non-finite state in cell (i={}, j={}) at t = {t} s: h = {h}, hu = {qx}, hv = {qy}",
            c / nj,
            c % nj
        );
        assert!(
            h >= 0.0,
            "{name}: negative depth {h:e} m in cell (i={}, j={}) at t = {t} s",
            c / nj,
            c % nj
        );
        m.min_h = m.min_h.min(h);
        m.max_h = m.max_h.max(h);
        if h > dry {
            let speed = qx.hypot(qy) / h;
            assert!(
                speed <= speed_bound,
                "{name}: |u| = {speed:.3} m/s above the bound {speed_bound:.3} m/s in cell (i={}, j={}) at t = {t} s (h = {h:.3e} m)",
                c / nj,
                c % nj
            );
            m.max_speed = m.max_speed.max(speed);
        }
    }
    let e = sim.model.mass_error();
    assert!(
        e.abs() <= VOLUME_TOLERANCE,
        "{name}: water volume error {e:e} at t = {t} s"
    );
    m.max_volume_error = m.max_volume_error.max(e.abs());
    if let Some(d) = &sim.model.dem {
        let r = &d.last_report;
        m.max_overlap = m.max_overlap.max(r.max_overlap_ratio);
        m.max_boundary_overlap = m.max_boundary_overlap.max(r.max_boundary_overlap_ratio);
        m.dry_stops += r.dry_stops;
        let sys = &d.system;
        for e in 0..sys.n_elements() {
            let (p, v) = (sys.element_position(e), sys.element_velocity(e));
            assert!(
                p.iter().chain(&v).all(|x| x.is_finite()),
                "{name}: element {e} of log {} at {p:?} moving {v:?} at t = {t} s",
                sys.log_of_element(e)
            );
        }
    }
}

/// Runs `sim` to its end time, checking the state after every step against the speed bound
/// `bound` [m/s]. `each` sees the simulation after every checked step.
fn drive(sim: &mut Simulation, name: &str, bound: f64, each: impl FnMut(&Simulation)) -> Measured {
    drive_until(sim, name, f64::INFINITY, |_| bound, each)
}

/// As [`drive`], to its end time or `until`, whichever comes first, with the speed bound
/// `bound(t)` at time t.
fn drive_until(
    sim: &mut Simulation,
    name: &str,
    until: f64,
    bound: impl Fn(f64) -> f64,
    mut each: impl FnMut(&Simulation),
) -> Measured {
    let mut m = Measured::new();
    check_state(sim, bound(sim.model.time_s), &mut m, name);
    let started = Instant::now();
    let target = until.min(sim.end_s);
    while sim.model.time_s < target - 1e-12 * target.max(1.0) {
        sim.step()
            .unwrap_or_else(|e| panic!("{name}: step failed: {e}"));
        check_state(sim, bound(sim.model.time_s), &mut m, name);
        each(sim);
    }
    m.wall_s = started.elapsed().as_secs_f64();
    m.steps = sim.steps;
    m
}

/// Asserts the end state physical ([`common::assert_physical`]) and says its worst overlaps
/// over the diameter, `obstacles` naming what the logs touch besides each other.
fn end_overlaps(sim: &Simulation, obstacles: &str) -> String {
    let o = common::assert_physical(sim);
    format!(
        "overlaps at the end {:.2e} d (logs), {:.2e} d ({obstacles})",
        o.pair, o.obstacle
    )
}

fn diagnostic(sim: &Simulation, name: &str) -> f64 {
    sim.diagnostic(name)
        .unwrap_or_else(|| panic!("no diagnostic {name}"))
}

/// Section-mean depth and unit discharge (along the channel) of row `i`.
fn row_mean(sim: &Simulation, i: usize) -> (f64, f64) {
    let g = &sim.model.grid;
    let st = &sim.model.state;
    let (mut h, mut q) = (0.0, 0.0);
    for j in 0..g.nj {
        let c = g.cell(i, j);
        h += st.h[c];
        q += st.hu[c].hypot(st.hv[c]);
    }
    (h / g.nj as f64, q / g.nj as f64)
}

/// Manning normal depth of unit discharge q on slope s with roughness n [m].
fn normal_depth(q: f64, n: f64, s: f64) -> f64 {
    (n * q / s.sqrt()).powf(0.6)
}

#[test]
fn dam_break_onto_a_dry_bed_down_a_slope_of_one_in_ten() {
    // A reservoir 2 m deep at the dam (s = 40 m) wedged against the upstream wall, released
    // down a 1/10 bed that is dry below the dam and open at the outlet; with Manning n = 0.03
    // and without friction. Bound: along a C+ characteristic d(u + 2c)/dt = g S − friction, so
    // |u| ≤ 2 √(g h₀) + g S t.
    for n in [0.03, 0.0] {
        let text = format!(
            r#"
{channel}
[initial]
kind = "dam_break"
dam_s_m = 40.0
level_left_m = 18.0
level_right_m = -100.0
[boundaries.upstream]
kind = "wall"
[boundaries.downstream]
kind = "free"
[time]
end_s = 40.0
"#,
            channel = straight(200.0, 10.0, (200, 5), 0.1, n)
        );
        let name = format!("dam break, n = {n}");
        let mut sim = build(&name, &text);
        let (h0, slope) = (2.0, 0.1);
        let v0 = sim.model.initial_volume_m3;
        let m = drive_until(
            &mut sim,
            &name,
            f64::INFINITY,
            |t| 2.0 * (G * h0).sqrt() + G * slope * t,
            |_| {},
        );
        m.print(
            &format!("dam break onto a dry 1/10 slope, n = {n}, 200×5 cells, 40 s"),
            &format!(
                "bound 2√(g h₀) + g S t = {:.1} m/s at the end",
                2.0 * (G * h0).sqrt() + G * slope * 40.0
            ),
        );
        // The water went down the slope and out: the outflow is real, and booked.
        let out = sim.model.solver.volumes.outflow_m3;
        eprintln!("  {out:.1} of {v0:.1} m³ left through the outlet");
        assert!(
            out > 0.25 * v0,
            "only {out:.1} of {v0:.1} m³ left through the outlet"
        );
    }
}

#[test]
fn one_millimetre_film_on_a_one_in_ten_slope_with_manning_n_0_1() {
    // A 1 mm film at rest, fed with its normal discharge: friction relaxes it to the normal
    // velocity u_n = h^{2/3} √S / n = 3.2 cm/s within τ = u_n / (g S) ≈ 0.03 s, while the CFL
    // step is ~1 s — the point-implicit friction must take that stiffness without overshoot.
    let (h_n, n, s, w): (f64, f64, f64, f64) = (1e-3, 0.1, 0.1, 10.0);
    let u_n = h_n.powf(2.0 / 3.0) * s.sqrt() / n;
    let q = h_n * u_n * w;
    let text = format!(
        r#"
{channel}
[initial]
kind = "depth"
depth_m = {h_n:?}
[boundaries.upstream]
kind = "discharge"
discharge_m3s = {q:e}
[boundaries.downstream]
kind = "normal_depth"
[time]
end_s = 600.0
"#,
        channel = straight(100.0, w, (100, 5), s, n)
    );
    let mut sim = build("film", &text);
    // A film of depth ≤ h_max cannot run faster than its terminal (normal) velocity; allow 2×.
    let m = drive(&mut sim, "film", 2.0 * u_n, |_| {});
    m.print(
        "1 mm film, slope 1/10, n = 0.1, 100×5 cells, 600 s",
        &format!("bound 2 u_n = {:.4} m/s", 2.0 * u_n),
    );
    // The steady state is the normal flow.
    let ni = sim.model.grid.ni;
    for i in [ni / 4, ni / 2, 3 * ni / 4] {
        let (h, qx) = row_mean(&sim, i);
        eprintln!(
            "  row {i}: h = {h:.6e} m (normal {h_n:e}), u = {:.6e} m/s (normal {u_n:.6e})",
            qx / h
        );
        assert!((h / h_n - 1.0).abs() < 0.01, "row {i}: depth {h} m");
        assert!(
            (qx / h / u_n - 1.0).abs() < 0.01,
            "row {i}: velocity {}",
            qx / h
        );
    }
    assert!(m.max_h < 1.5 * h_n, "film rose to {} m", m.max_h);
}

#[test]
fn supercritical_inflow_forms_a_hydraulic_jump_with_the_belanger_depth_ratio() {
    // q = 2 m²/s enters a dry bed on a 1/500 slope, smooth (n = 0.005: normal depth 0.41 m,
    // Froude 2.4), and runs into water held at level 1.8 m by the outlet: a standing jump forms
    // where the conjugate depth meets the backwater (the slope is mild enough that the weight
    // of the roller and the depth gradient downstream change the Bélanger ratio by ~2 %).
    // Bound: u ≤ u_b + 2 c_b + √(2 g Δz), with u_b, c_b of the inflow ghost on the dry bed
    // and Δz = 0.8 m the total drop of the bed.
    let (q, w, slope, drop) = (2.0, 5.0, 0.002, 0.8);
    let text = format!(
        r#"
{channel}
[initial]
kind = "dam_break"
dam_s_m = 100.0
level_left_m = -100.0
level_right_m = 1.8
[boundaries.upstream]
kind = "discharge"
discharge_m3s = {:?}
[boundaries.downstream]
kind = "stage"
level_m = 1.8
[time]
end_s = 600.0
"#,
        q * w,
        channel = straight(400.0, w, (400, 2), slope, 0.005),
    );
    let h_b = (q * q / (4.0 * G)).cbrt();
    let bound = q / h_b + 2.0 * (G * h_b).sqrt() + (2.0 * G * drop).sqrt();
    let mut sim = build("jump", &text);
    let m = drive(&mut sim, "jump", bound, |_| {});
    m.print(
        "hydraulic jump, 400×2 cells, 600 s",
        &format!("bound {bound:.2} m/s"),
    );
    let ni = sim.model.grid.ni;
    let rows: Vec<(f64, f64)> = (0..ni).map(|i| row_mean(&sim, i)).collect();
    // The jump: the steepest rise of the depth along the channel.
    let jump = (1..ni)
        .max_by(|&a, &b| {
            let da = rows[a].0 - rows[a - 1].0;
            let db = rows[b].0 - rows[b - 1].0;
            da.total_cmp(&db)
        })
        .unwrap();
    // Upstream and downstream states 3 and 4 cells away from the steepest face (the scheme
    // spreads the jump over 2–3 cells).
    let (h1, q1) = rows[jump - 4];
    let (h2, q2) = rows[jump + 3];
    let fr1 = q1 / (h1 * (G * h1).sqrt());
    let fr2 = q2 / (h2 * (G * h2).sqrt());
    let belanger = 0.5 * ((1.0 + 8.0 * fr1 * fr1).sqrt() - 1.0);
    let ratio = h2 / h1;
    eprintln!(
        "  jump at s = {:.1} m: h1 = {h1:.4} m (Fr {fr1:.3}), h2 = {h2:.4} m (Fr {fr2:.3}); h2/h1 = {ratio:.4}, Bélanger {belanger:.4} ({:+.2} %)",
        sim.model.grid.cell_sn(sim.model.grid.cell(jump, 0)).0,
        100.0 * (ratio / belanger - 1.0)
    );
    assert!(
        fr1 > 1.5,
        "no supercritical flow upstream of the jump: Fr {fr1}"
    );
    assert!(
        fr2 < 1.0,
        "no subcritical flow downstream of the jump: Fr {fr2}"
    );
    assert!(
        (jump > 10) && (jump + 10 < ni),
        "the jump sits at row {jump}, at an end of the channel"
    );
    assert!(
        (ratio / belanger - 1.0).abs() < 0.05,
        "h2/h1 = {ratio} against Bélanger {belanger}"
    );
    // Nearly steady: both sides carry the inflow (within 3 %; the jump still creeps).
    assert!(
        (q1 / q - 1.0).abs() < 0.03 && (q2 / q - 1.0).abs() < 0.03,
        "unit discharge {q1} m²/s upstream and {q2} m²/s downstream of the jump, inflow {q}"
    );
}

#[test]
fn discharge_into_a_dry_channel() {
    // 10 m³/s onto a dry 1/100 bed: the first step must be a CFL step of the inflow, although
    // the domain has no wet cell yet (a step bounded by the wet cells alone is unbounded: the
    // whole run in one step).
    let text = format!(
        r#"
{channel}
[initial]
kind = "depth"
depth_m = 0.0
[boundaries.upstream]
kind = "discharge"
discharge_m3s = 10.0
[boundaries.downstream]
kind = "free"
[time]
end_s = 120.0
"#,
        channel = straight(200.0, 10.0, (100, 5), 0.01, 0.03)
    );
    let mut sim = build("dry channel inflow", &text);
    let first = sim.model.stable_dt();
    // The inflow ghost on a dry bed: h_b = (q²/4g)^{1/3}, u_b = 2 c_b.
    let q = 1.0;
    let h_b = (q * q / (4.0 * G)).cbrt();
    let cfl_dt = 0.45 * 2.0 / (q / h_b + (G * h_b).sqrt());
    assert!(
        first.is_finite() && first <= cfl_dt * (1.0 + 1e-9),
        "first step {first} s, the inflow's CFL step is {cfl_dt} s"
    );
    // Bound: the inflow's u_b + 2 c_b plus the drop of the bed in free fall, √(2 g Δz).
    let bound = 3.0 * (G * h_b).sqrt() + (2.0 * G * 2.0).sqrt();
    let m = drive(&mut sim, "dry channel inflow", bound, |_| {});
    m.print(
        "10 m³/s into a dry 1/100 channel, 100×5 cells, 120 s",
        &format!("bound {bound:.2} m/s"),
    );
    // The front reached the outlet: water left the domain.
    assert!(sim.model.solver.volumes.outflow_m3 > 0.0);
}

/// The head of a scene of a straight channel: `[grid]`, `length_m` × `width_m` on `cells` =
/// (along, across), `[bed]` with its `slope` and `[flow]` with Manning's `n`; the caller adds
/// the other keys of `[flow]` first.
fn straight(length_m: f64, width_m: f64, cells: (usize, usize), slope: f64, n: f64) -> String {
    let (along, across) = cells;
    format!(
        "[grid]\nkind = \"straight\"\nlength_m = {length_m:?}\nwidth_m = {width_m:?}\n\
         cells_along = {along}\ncells_across = {across}\n[bed]\nslope = {slope:?}\n\
         [flow]\nmanning_n = {n:?}\n"
    )
}

/// `[initial]` at the normal depth (spun up for `spinup_s` when given, else the default), the
/// `inflow` line of the upstream discharge (`discharge_m3s = …` or `hydrograph = …`), the
/// normal depth downstream and `[time]` to `end_s`.
fn normal_flow(inflow: &str, spinup_s: Option<f64>, end_s: f64) -> String {
    let spinup = spinup_s.map_or(String::new(), |t| format!("spinup_s = {t:?}\n"));
    format!(
        "[initial]\nkind = \"normal_depth\"\n{spinup}[boundaries.upstream]\nkind = \"discharge\"\n\
         {inflow}\n[boundaries.downstream]\nkind = \"normal_depth\"\n[time]\nend_s = {end_s:?}\n"
    )
}

/// The `[driftwood]` of a scene with `seed`: `count` stems of (length, diameter) `size` [m]
/// supplied over s = `s.0` … `s.1` and n = `n.0` … `n.1` [m], along the flow or (false) at the
/// supply's default orientation.
fn stems(
    seed: u64,
    size: (f64, f64),
    count: usize,
    s: (f64, f64),
    n: (f64, f64),
    along_flow: bool,
) -> String {
    let ((length, diameter), (s_from, s_to), (n_from, n_to)) = (size, s, n);
    let orientation = if along_flow {
        "orientation = \"along_flow\"\n"
    } else {
        ""
    };
    format!(
        "[driftwood]\nseed = {seed}\n[[driftwood.classes]]\nname = \"stem\"\nlength_m = {length:?}\n\
         diameter_m = {diameter:?}\n[[driftwood.supply]]\nclass = \"stem\"\ncount = {count}\n\
         s_from_m = {s_from:?}\ns_to_m = {s_to:?}\nn_from_m = {n_from:?}\nn_to_m = {n_to:?}\n{orientation}"
    )
}

/// The paper's straight channel reduced to 300 m (W = 50 m, S = 1/100, 60 × 10 cells).
fn straight_channel(n: f64, hydrograph: &str, extra: &str, end_s: f64) -> String {
    format!(
        r#"
{channel}
[flow.eddy_viscosity]
alpha = 0.07
{flow}
{extra}
"#,
        channel = straight(300.0, 50.0, (60, 10), 0.01, n),
        flow = normal_flow(hydrograph, None, end_s),
    )
}

#[test]
fn transcritical_flow_between_piers() {
    // Q = 200 m³/s with n = 0.03: the normal flow is just supercritical (h_n = 1.12 m, Froude
    // 1.08); four piers 3 m wide choke it, so the flow turns subcritical upstream of them and
    // supercritical between and below them. Bound: u_n + 2 c_n (a stream cannot outrun its
    // own characteristics out of a contraction), c_n = √(g h_n).
    let (q, n, s) = (4.0, 0.03, 0.01);
    let h_n = normal_depth(q, n, s);
    let u_n = q / h_n;
    let piers: String = [-15.0, -5.0, 5.0, 15.0]
        .iter()
        .map(|y| format!("[[piers]]\ns_m = 150.0\nn_m = {y:?}\nwidth_m = 3.0\nlength_m = 5.0\n"))
        .collect();
    let text = straight_channel(n, "discharge_m3s = 200.0", &piers, 300.0);
    let mut sim = build("piers", &text);
    let bound = u_n + 2.0 * (G * h_n).sqrt();
    let m = drive(&mut sim, "piers", bound, |_| {});
    m.print(
        "transcritical flow between piers, 60×10 cells, 300 s",
        &format!("bound u_n + 2 c_n = {bound:.2} m/s"),
    );
    // Froude numbers of the rows from 30 m upstream to 30 m downstream of the piers.
    let g = &sim.model.grid;
    let st = &sim.model.state;
    let (mut fr_min, mut fr_max) = (f64::INFINITY, 0.0f64);
    for c in 0..g.n_cells() {
        let s_c = g.cell_sn(c).0;
        if (120.0..180.0).contains(&s_c) && st.h[c] > 1e-3 {
            let fr = st.hu[c].hypot(st.hv[c]) / st.h[c] / (G * st.h[c]).sqrt();
            fr_min = fr_min.min(fr);
            fr_max = fr_max.max(fr);
        }
    }
    eprintln!(
        "  normal depth {h_n:.3} m, Froude {:.3}; around the piers Froude {fr_min:.3} … {fr_max:.3}",
        u_n / (G * h_n).sqrt()
    );
    assert!(
        fr_min < 1.0 && fr_max > 1.0,
        "not transcritical: Froude {fr_min} … {fr_max}"
    );
}

#[test]
fn sudden_hydrograph_rise_from_20_to_400_m3s() {
    // The paper's channel (n = 0.04) at the normal flow of 20 m³/s, then the inflow rises to
    // 400 m³/s within 10 s; by 200 s the flood has passed the 300 m reach and the outflow is
    // 400 m³/s at the normal depth. Bound: u_n + 2 c_n of the 400 m³/s normal flow.
    let (n, s) = (0.04, 0.01);
    let h_400 = normal_depth(8.0, n, s);
    let bound = 8.0 / h_400 + 2.0 * (G * h_400).sqrt();
    let text = straight_channel(n, "hydrograph = [[0.0, 20.0], [10.0, 400.0]]", "", 200.0);
    let mut sim = build("hydrograph", &text);
    let mut last = (0.0, 0.0);
    let mut q_out = 0.0;
    let m = drive(&mut sim, "hydrograph", bound, |sim| {
        let (t, v) = (sim.model.time_s, sim.model.solver.volumes.outflow_m3);
        q_out = (v - last.1) / (t - last.0);
        last = (t, v);
    });
    m.print(
        "hydrograph 20 → 400 m³/s in 10 s, 60×10 cells, 200 s",
        &format!("bound {bound:.2} m/s"),
    );
    let ni = sim.model.grid.ni;
    let (h_mid, _) = row_mean(&sim, ni / 2);
    eprintln!("  outflow {q_out:.2} m³/s, depth at mid-reach {h_mid:.4} m (normal {h_400:.4} m)");
    assert!((q_out / 400.0 - 1.0).abs() < 0.01, "outflow {q_out} m³/s");
    assert!((h_mid / h_400 - 1.0).abs() < 0.01, "depth {h_mid} m");
}

/// A straight 20 m channel with logs of `length` × 0.2 m supplied over s = `from` … `to` at
/// the normal flow of Q = 40 m³/s (h = 1.19 m, 1.7 m/s), piers 1 m wide at s = 60 m across it
/// (n = −6, −2, 2, 6: gaps of 3 m), `dem` the `[dem]` keys.
fn log_channel(count: usize, length: f64, from: f64, to: f64, dem: &str, end_s: f64) -> String {
    format!(
        r#"
{channel}
{flow}
[[piers]]
s_m = 60.0
n_m = -6.0
[[piers]]
s_m = 60.0
n_m = -2.0
[[piers]]
s_m = 60.0
n_m = 2.0
[[piers]]
s_m = 60.0
n_m = 6.0
{stems}
[dem]
{dem}
"#,
        channel = straight(100.0, 20.0, (50, 10), 0.002, 0.03),
        flow = normal_flow("discharge_m3s = 40.0", None, end_s),
        stems = stems(3, (length, 0.2), count, (from, to), (-9.0, 9.0), true),
    )
}

#[test]
fn contact_stiffness_1e9_with_automatic_dt_dem() {
    // k_n = 1e9 N/m, 100 × the default, with the automatic sub-step: dt_dem must scale as
    // √(m*/k_n) (1/10 of the default's) and be dt_fraction × the contact duration
    // π / (ω₀ √(1 − ζ²)), ω₀ = √(k_n/m*), m* = half the least effective mass of a log
    // (`dem.step_mass = "body"`), capped at a quarter of the element pair's stability
    // limit; and the logs hitting the piers must then overlap far less than with the
    // default stiffness.
    let soft = build(
        "k 1e7",
        &log_channel(12, 4.0, 48.0, 56.0, "normal_stiffness_n_per_m = 1e7", 2.5),
    );
    let mut stiff = build(
        "k 1e9",
        &log_channel(12, 4.0, 48.0, 56.0, "normal_stiffness_n_per_m = 1e9", 2.5),
    );
    let sys = &stiff.model.dem.as_ref().unwrap().system;
    let dt_soft = soft.model.dem.as_ref().unwrap().system.dt_dem();
    let dt = sys.dt_dem();
    let m_star = 0.5 * sys.shapes()[0].least_effective_mass();
    let zeta = sys.damping_ratio();
    let t_c = std::f64::consts::PI / ((1e9 / m_star).sqrt() * (1.0 - zeta * zeta).sqrt());
    let fraction = sys.params().dt_fraction;
    let want = (fraction * t_c).min(0.25 * sys.dt_limit());
    eprintln!(
        "  dt_dem {dt:.4e} s at k_n = 1e9 (limit {:.4e} s), {dt_soft:.4e} s at 1e7: ratio {:.6}; dt_fraction × t_c = {:.4e} s",
        sys.dt_limit(),
        dt / dt_soft,
        fraction * t_c
    );
    assert!((dt / dt_soft - 0.1).abs() < 1e-9, "ratio {}", dt / dt_soft);
    assert!((dt / want - 1.0).abs() < 1e-9, "dt_dem {dt} vs {want}");
    assert!(dt < sys.dt_limit());
    // Bound: the approach flow runs at 1.7 m/s and the piers only slow it; 3 m/s allows the
    // acceleration through the gaps (the contraction of 4 m of 20 m) twice over.
    let bound = 3.0;
    let m = drive(&mut stiff, "k 1e9", bound, |_| {});
    m.print(
        "contact stiffness 1e9 N/m, 12 logs against piers, 2.5 s",
        &format!("bound {bound} m/s"),
    );
    let d = stiff.model.dem.as_ref().unwrap();
    let sub = d.last_report.substeps;
    let overlaps = end_overlaps(&stiff, "piers");
    eprintln!("  {sub} DEM sub-steps per flow step; {overlaps}");
    // The piers were hit: there were contacts with them.
    assert!(
        m.max_boundary_overlap > 0.0,
        "no log touched a pier or wall"
    );
    // Overlap ~ v √(m*/k): below 1 % of d at 1e9 (about 3 % at the default 1e7 for 1.7 m/s).
    m.assert_overlaps_below(0.01);
}

/// Live (supplied, not passed) DEM logs.
fn live_logs(sim: &Simulation) -> Vec<usize> {
    sim.model.dem.as_ref().unwrap().live_logs().collect()
}

/// No element of a live log on a cell at or below the dry depth; returns how many elements
/// were checked.
fn assert_no_log_on_dry_cells(sim: &Simulation, name: &str) -> usize {
    let d = sim.model.dem.as_ref().unwrap();
    let dry = sim.model.solver.params.dry_depth;
    let mut n = 0;
    for k in live_logs(sim) {
        for e in d.system.element_range(k) {
            let c = d.system.element_cell(e);
            assert!(
                sim.model.state.h[c] > dry,
                "{name}: log {k} element {e} on dry cell {c} (h = {:.2e} m) at t = {} s",
                sim.model.state.h[c],
                sim.model.time_s
            );
            n += 1;
        }
    }
    n
}

#[test]
fn logs_supplied_over_a_dry_bar() {
    // The reduced meander of the paper scenes with a point bar 6 m high on the inner bank of
    // each bend, so that the bar stands out of the water (normal depth 1.3 m). Twenty 5 m logs are
    // supplied over the whole width of the first bend, bar included: the supply may only
    // place them on wet cells (dem/supply.rs), and the dry-cell rule (dem/mod.rs) must keep
    // every element off dry cells afterwards, however the logs drift along the bar's shore.
    let mut o = common::reduced_meander();
    o.extend(common::supply_until(20, (100.0, 240.0), 30.0));
    o.extend::<[(&str, String); 5]>([
        ("bed.point_bar", "{ height_m = 6.0, extent = 0.5 }".into()),
        ("initial.spinup_s", "300.0".into()),
        ("driftwood.classes[0].length_m", "5.0".into()),
        ("driftwood.supply[0].n_from_m", "-24.0".into()),
        ("driftwood.supply[0].n_to_m", "24.0".into()),
    ]);
    let mut s = common::scene("paper/meander_piers.toml", &o);
    s.file.piers.clear();
    let mut sim = Simulation::new(s).unwrap_or_else(|e| panic!("dry bar: {e}"));
    // The supply region has dry cells (else the test would prove nothing).
    let g = &sim.model.grid;
    let dry = sim.model.solver.params.dry_depth;
    let dry_in_region = (0..g.n_cells())
        .filter(|&c| {
            let (s, n) = g.cell_sn(c);
            (100.0..240.0).contains(&s) && (-24.0..24.0).contains(&n) && sim.model.state.h[c] <= dry
        })
        .count();
    assert!(
        dry_in_region > 10,
        "only {dry_in_region} dry cells in the supply region"
    );
    let placed = assert_no_log_on_dry_cells(&sim, "dry bar, at supply");
    let bound = 3.0 * (G * 3.0).sqrt();
    let mut checked = 0;
    let m = drive(&mut sim, "dry bar", bound, |sim| {
        checked += assert_no_log_on_dry_cells(sim, "dry bar");
    });
    m.print(
        "20 logs supplied over a dry point bar, meander 110×10 cells, 30 s",
        &format!("bound 3 √(g · 3 m) = {bound:.1} m/s"),
    );
    let overlaps = end_overlaps(&sim, "obstacles");
    eprintln!(
        "  {dry_in_region} dry cells in the supply region; {placed} elements placed, all on wet cells; {checked} element-steps checked; dry-cell stops {}; {overlaps}",
        m.dry_stops
    );
}

#[test]
fn logs_leave_through_the_outflow_boundary() {
    // Thirty 4 m logs supplied 10–35 m above the outlet of a 100 m channel (1.7 m/s): every
    // one must leave, be counted as passed, and nothing may stay stuck at the outlet.
    let text = log_channel(30, 4.0, 65.0, 90.0, "", 30.0).replace("s_m = 60.0", "s_m = 20.0");
    let mut sim = build("outflow", &text);
    let supplied = diagnostic(&sim, "logs_supplied");
    assert_eq!(supplied, 30.0);
    // Bound: the normal flow's 1.7 m/s, with room for the outlet's drawdown (3 m/s).
    let m = drive(&mut sim, "outflow", 3.0, |_| {});
    m.print(
        "30 logs leaving through the outlet, 50×10 cells, 30 s",
        "bound 3 m/s",
    );
    let passed = diagnostic(&sim, "logs_passed");
    let left = live_logs(&sim);
    eprintln!(
        "  supplied {supplied}, passed {passed}, still in the domain {}",
        left.len()
    );
    assert_eq!(passed, 30.0, "logs passed");
    assert!(left.is_empty(), "logs stuck in the domain: {left:?}");
    let d = sim.model.dem.as_ref().unwrap();
    assert!(slot_statuses(d).iter().all(|&s| s == LogStatus::Passed));
}

/// Asserts that the scene `text` is refused when the simulation is built, with a scene value
/// error whose message holds each of `parts`.
fn refused_naming(text: &str, parts: &[&str]) {
    let err = Simulation::new(scene(parts[0], text)).unwrap_err();
    let msg = err.to_string();
    eprintln!("  {}: {msg}", parts[0]);
    assert!(matches!(err, Error::SceneValue { .. }), "{err:?}");
    for part in parts {
        assert!(msg.contains(part), "{msg} must contain {part:?}");
    }
}

#[test]
fn a_step_above_the_stability_limit_is_a_scene_error() {
    // time.fixed_dt_s far above the CFL limit: refused when the simulation is built (before
    // any output), naming the key, the value and the limit.
    let base = straight_channel(0.04, "discharge_m3s = 200.0", "", 10.0);
    let text = base.replace("end_s = 10.0", "end_s = 10.0\nfixed_dt_s = 5.0");
    refused_naming(&text, &["time.fixed_dt_s", "= 5", "at most the CFL limit"]);
    // A fixed step below the limit runs (the check is not stricter than the limit).
    let stable = build("adaptive", &base).model.stable_dt();
    let ok = base.replace(
        "end_s = 10.0",
        &format!("end_s = 10.0\nfixed_dt_s = {:?}", 0.5 * stable),
    );
    let mut sim = build("fixed dt ok", &ok);
    let m = drive_until(&mut sim, "fixed dt ok", 2.0, |_| 10.0, |_| {});
    assert!(m.steps > 0);
    // dem.dt_s above the explicit limit for k_n = 1e9: refused with the limit.
    let text = log_channel(
        5,
        4.0,
        30.0,
        50.0,
        "normal_stiffness_n_per_m = 1e9\ndt_s = 1e-3",
        1.0,
    );
    refused_naming(&text, &["dem.dt_s", "0.001", "at most the stability limit"]);
}

#[test]
fn a_state_broken_on_purpose_stops_with_cell_and_time_and_the_output_stays_readable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.h5");
    let text = straight_channel(
        0.04,
        "discharge_m3s = 200.0",
        "[output]\ninterval_s = 0.5",
        10.0,
    );
    let mut sim = build("broken", &text);
    sim.open_output(&path).unwrap();
    sim.run_until(2.0, |_| true).unwrap();
    let saved = sim.saved_steps;
    let (i, j) = (17, 4);
    let c = sim.model.grid.cell(i, j);
    let t_break = sim.model.time_s;
    sim.model.state.h[c] = -0.25;
    let err = sim.run(|_| true).unwrap_err();
    let msg = err.to_string();
    eprintln!("  h = -0.25 m forced into cell (i={i}, j={j}) at t = {t_break} s: {msg}");
    match &err {
        Error::Numerical {
            time_s,
            i: ei,
            j: ej,
            ..
        } => {
            assert_eq!((*ei, *ej), (i, j), "{msg}");
            assert_eq!(*time_s, t_break, "{msg}");
        }
        e => panic!("not a numerical failure: {e}"),
    }
    assert!(
        msg.contains("negative depth") && msg.contains("(i=17, j=4)"),
        "{msg}"
    );
    assert_eq!(sim.saved_steps, saved, "nothing saved after the failure");
    drop(sim);
    let f = driftcore::output::RunFile::open(&path).expect("the output stays readable");
    let times = f.flow_times().to_vec();
    eprintln!("  {} saved steps readable: {times:?}", times.len());
    assert_eq!(times.len(), saved);
    assert!((times[times.len() - 1] - 2.0).abs() < 1e-9, "{times:?}");
    for k in 0..times.len() {
        let fr = f.flow_frame(k).unwrap();
        assert!(fr.depth.iter().all(|h| h.is_finite() && *h >= 0.0));
    }
}

#[test]
fn two_thousand_logs_jam_against_piers() {
    // 2,000 logs 3 m × 0.3 m (10 elements each, 20,000 elements, 35 % of the area) supplied
    // over s = 20 … 195 m of a 30 m channel (h_n = 1.47 m, 1.36 m/s), eleven piers 1 m wide
    // at s = 200 m with gaps of 1.5 m, the default contact stiffness 1e7 N/m. The full case is
    // 120 s (STABILITY_JAM_SECONDS=120, long), in which the whole supply packs into one jam against
    // the piers; by default 4 s, in which its front packs against them. (With k_n = 1e6 N/m,
    // a third of the sub-steps, the full jam compressed to overlaps of 19 % of d between logs
    // and 9.6 % at the piers: too soft a spring for the drag of 2,000 logs.)
    let seconds: f64 = common::env_or("STABILITY_JAM_SECONDS", 4.0);
    let piers: String = (0..11)
        .map(|k| {
            format!(
                "[[piers]]\ns_m = 200.0\nn_m = {:?}\nwidth_m = 1.0\nlength_m = 1.0\n",
                -12.5 + 2.5 * k as f64
            )
        })
        .collect();
    let text = format!(
        r#"
{channel}
{flow}
{piers}
{stems}
"#,
        channel = straight(300.0, 30.0, (150, 15), 0.001, 0.03),
        flow = normal_flow("discharge_m3s = 60.0", Some(200.0), seconds),
        stems = stems(11, (3.0, 0.3), 2000, (20.0, 195.0), (-14.5, 14.5), false),
    );
    let started = Instant::now();
    let mut sim = build("jam", &text);
    let build_s = started.elapsed().as_secs_f64();
    let d = sim.model.dem.as_ref().unwrap();
    assert_eq!(d.system.n_logs(), 2000);
    eprintln!(
        "  jam: running {seconds} s (STABILITY_JAM_SECONDS; full case 120 s); {} elements, dt_dem {:.3e} s; built and spun up in {build_s:.1} s",
        d.system.n_elements(),
        d.system.dt_dem()
    );
    // Bound: the approach flow runs at 1.36 m/s and the jam only slows it; 3 m/s is more than
    // twice that (room for the acceleration through the gaps between the piers).
    let bound = 3.0;
    let m = drive(&mut sim, "jam", bound, |_| {});
    m.print(
        &format!("2,000 logs jammed against piers, 150×15 cells, {seconds} s"),
        &format!("bound {bound} m/s"),
    );
    let d = sim.model.dem.as_ref().unwrap();
    let jam = diagnostic(&sim, "largest_jam");
    eprintln!(
        "  trapped {}, passed {}, largest jam {jam} logs, contacts {}; backwater rise {:.3} m",
        diagnostic(&sim, "logs_trapped"),
        diagnostic(&sim, "logs_passed"),
        d.last_report.contacts,
        diagnostic(&sim, "backwater_rise")
    );
    eprintln!("  {}", end_overlaps(&sim, "piers"));
    // In the full case the supply ends up as one jam (1,992 of 2,000 logs, 8 passed, largest
    // overlap 2.5 % of d); in the short default only its front has reached the piers.
    let need = if seconds >= 60.0 { 1000.0 } else { 3.0 };
    assert!(
        jam >= need,
        "largest jam at the piers only {jam} logs after {seconds} s"
    );
    m.assert_overlaps_below(0.05);
}

#[test]
fn logs_driven_onto_an_island_stop_at_its_shore() {
    // An island (a Gaussian hill 3 m high, radius 6 m, in water 1 m deep) in the middle of a
    // straight 30 m channel, and 15 logs supplied right upstream of it, aimed at it along the
    // flow: they reach the shore, where the water thins below their draft (grounding) and the
    // cells are dry. The dry-cell rule (dem/mod.rs) must hold every element on wet cells.
    let text = format!(
        r#"
{channel}
[[bed.features]]
kind = "gaussian_hill"
s_m = 70.0
n_m = 0.0
radius_m = 6.0
height_m = 3.0
{flow}
{stems}
"#,
        channel = straight(120.0, 30.0, (60, 15), 0.002, 0.03),
        flow = normal_flow("discharge_m3s = 45.0", Some(300.0), 20.0),
        stems = stems(5, (4.0, 0.2), 15, (35.0, 58.0), (-4.0, 4.0), true),
    );
    let mut sim = build("island", &text);
    let dry = sim.model.solver.params.dry_depth;
    let island = (0..sim.model.grid.n_cells())
        .filter(|&c| sim.model.state.h[c] <= dry)
        .count();
    assert!(island >= 4, "the island has only {island} dry cells");
    assert_no_log_on_dry_cells(&sim, "island, at supply");
    let mut grounded = 0.0f64;
    // Bound: u_n + 2 c_n of the approach flow (h_n = 1.0 m, u_n = 1.5 m/s): the water that
    // runs off the island's flanks is faster than the stream but cannot outrun that.
    let h_n = normal_depth(1.5, 0.03, 0.002);
    let bound = 1.5 / h_n + 2.0 * (G * h_n).sqrt();
    let m = drive(&mut sim, "island", bound, |sim| {
        assert_no_log_on_dry_cells(sim, "island");
        grounded = grounded.max(diagnostic(sim, "logs_grounded"));
    });
    m.print(
        "15 logs driven onto an island, 60×15 cells, 20 s",
        &format!("bound u_n + 2 c_n = {bound:.2} m/s"),
    );
    let overlaps = end_overlaps(&sim, "obstacles");
    eprintln!(
        "  {island} dry cells; at most {grounded} logs grounded at once; dry-cell stops {}; {overlaps}",
        m.dry_stops
    );
    assert!(
        m.dry_stops > 0 || grounded > 0.0,
        "no log reached the island's shore"
    );
}
