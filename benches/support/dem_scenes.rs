//! Shared by the benches (`#[path]`-included; not a bench target itself): the synthetic DEM
//! scenes of `benches/dem.rs` (free drifting logs and a jam against piers in a uniform
//! current), the thread pools the benches compare, and the process's CPU time and resident
//! memory.
#![allow(dead_code)]
use driftcore::dem::{
    bank_walls, DemParams, DemSystem, FluidField, FluidSample, LogClass, LogForces, Obstacle, Pose,
    Twist,
};

/// Thread pools of 1 and 2 threads, each with its size.
pub fn pools() -> Vec<(usize, rayon::ThreadPool)> {
    [1usize, 2]
        .iter()
        .map(|&n| {
            (
                n,
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .expect("thread pool"),
            )
        })
        .collect()
}

/// The default parameters with the paper's forces (eqs. 1–2), so that the rates measure the
/// same work as before the forces beyond the paper existed.
pub fn paper_params() -> DemParams {
    DemParams {
        forces: LogForces::PAPER,
        ..DemParams::default()
    }
}

/// Uniform current (u, 0) of depth `depth` on the box `lo..hi`, cut into square cells of
/// `cell` m for the reaction (None outside the box).
pub struct UniformFlow {
    u: f64,
    depth: f64,
    lo: [f64; 2],
    hi: [f64; 2],
    inv_cell: f64,
    nx: usize,
    ny: usize,
}

impl UniformFlow {
    pub fn new(u: f64, depth: f64, lo: [f64; 2], hi: [f64; 2], cell: f64) -> Self {
        let nx = ((hi[0] - lo[0]) / cell).ceil() as usize;
        let ny = ((hi[1] - lo[1]) / cell).ceil() as usize;
        UniformFlow {
            u,
            depth,
            lo,
            hi,
            inv_cell: 1.0 / cell,
            nx,
            ny,
        }
    }
}

impl FluidField for UniformFlow {
    fn sample(&self, x: f64, y: f64, _hint: usize) -> Option<FluidSample> {
        if !(x >= self.lo[0] && x < self.hi[0] && y >= self.lo[1] && y < self.hi[1]) {
            return None;
        }
        let i = (((x - self.lo[0]) * self.inv_cell) as usize).min(self.nx - 1);
        let j = (((y - self.lo[1]) * self.inv_cell) as usize).min(self.ny - 1);
        Some(FluidSample {
            u: self.u,
            v: 0.0,
            depth: self.depth,
            bed: -self.depth,
            cell: i * self.ny + j,
        })
    }
    fn n_cells(&self) -> usize {
        self.nx * self.ny
    }
}

/// splitmix64 in [−0.5, 0.5).
pub fn jitter(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

pub fn paper_log() -> LogClass {
    LogClass::stem("stem", 10.0, 0.2, 0.7)
}

/// Logs spread out in a uniform 2 m/s current, no walls.
pub fn free_drifting(n_logs: usize) -> (DemSystem, UniformFlow) {
    let cols = (n_logs as f64).sqrt().ceil() as usize;
    let rows = n_logs.div_ceil(cols);
    let (dx, dy) = (12.0, 1.0);
    let mut dem =
        DemSystem::new(paper_params(), vec![paper_log()], vec![], vec![]).expect("free scene");
    let field = UniformFlow::new(
        2.0,
        2.0,
        [-50.0, -50.0],
        [rows as f64 * dx + 2000.0, cols as f64 * dy + 50.0],
        5.0,
    );
    let mut s = 2008u64;
    for k in 0..n_logs {
        let (i, j) = (k / cols, k % cols);
        // |θ| ≤ 0.07: neighbours 1 m apart stay ≥ 0.3 m apart at their tips
        let pose = Pose {
            x: 10.0 + i as f64 * dx,
            y: 1.5 + j as f64 * dy,
            theta: 0.14 * jitter(&mut s),
        };
        let twist = Twist {
            vx: 2.0 + 0.4 * jitter(&mut s),
            vy: 0.4 * jitter(&mut s),
            omega: 0.2 * jitter(&mut s),
        };
        dem.add_log(0, pose, twist).expect("log");
    }
    (dem, field)
}

/// Logs broadside in staggered rows against a row of piers between bank walls, 1.5 m/s.
pub fn jammed(n_logs: usize) -> (DemSystem, UniformFlow) {
    let cols = ((n_logs as f64 / 20.0).sqrt().round() as usize).max(1);
    let rows = n_logs.div_ceil(cols);
    let log_pitch = 10.05;
    let width = cols as f64 * log_pitch + 0.4;
    // hexagonal rows at a 0.1 m offset, neighbours overlapping by 10 µm: in contact at once
    let row_pitch = ((0.2f64 - 1e-5).powi(2) - 0.01).sqrt();
    let pier_x = rows as f64 * row_pitch + 20.0;
    let pier_r = 0.25;
    let n_piers = (width / 1.0).floor() as usize;
    let piers = (0..n_piers)
        .map(|k| Obstacle::circle([pier_x, 0.5 + k as f64], pier_r))
        .collect();
    let length = pier_x + 50.0;
    let walls = bank_walls(
        &[[-50.0, width], [length, width]],
        &[[-50.0, 0.0], [length, 0.0]],
    );
    let mut dem =
        DemSystem::new(paper_params(), vec![paper_log()], piers, walls).expect("jam scene");
    let field = UniformFlow::new(1.5, 2.0, [-50.0, 0.0], [length, width], 5.0);
    for k in 0..n_logs {
        let (r, c) = (k / cols, k % cols);
        let x = pier_x - pier_r - 0.1 + 1e-5 - r as f64 * row_pitch;
        let y = 0.15 + 5.0 + c as f64 * log_pitch + if r % 2 == 1 { 0.1 } else { 0.0 };
        dem.add_log(
            0,
            Pose {
                x,
                y,
                theta: std::f64::consts::FRAC_PI_2,
            },
            Twist::default(),
        )
        .expect("log");
    }
    (dem, field)
}

/// (user, system) CPU seconds of this process, all threads (`getrusage`, microseconds).
pub fn process_cpu_seconds() -> (f64, f64) {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return (0.0, 0.0);
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    (s(u.ru_utime), s(u.ru_stime))
}

/// Resident set size of this process now \[bytes\] (VmRSS of /proc/self/status; 0 elsewhere).
pub fn rss_bytes() -> u64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}
