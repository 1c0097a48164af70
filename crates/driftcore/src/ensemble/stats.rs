//! Statistics over the runs of an ensemble: mean and spread of a quantity, and the trapping
//! probability of a log with a Wilson score interval, per parameter point.
use super::RunOutcome;
use crate::error::{Error, Result};

/// Mean, sample standard deviation and range of the finite values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator); NaN for n < 2.
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Spread {
        let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n >= 2 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        Spread {
            n,
            mean,
            sd,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// Half-width of the 95 % confidence interval of the mean, t₀.₉₇₅(n − 1) sd / √n (Student's
    /// t: the runs are independent draws with an unknown spread); NaN for n < 2.
    pub(crate) fn ci95_half(&self) -> f64 {
        if self.n < 2 {
            return f64::NAN;
        }
        student_t_975(self.n - 1) * self.sd / (self.n as f64).sqrt()
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom: tabulated to df = 10, the
/// Cornish-Fisher expansion about the normal quantile beyond (error < 2e-4 at df = 11).
pub(crate) fn student_t_975(df: usize) -> f64 {
    const TABLE: [f64; 10] = [
        12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
    ];
    if df == 0 {
        return f64::NAN;
    }
    if df <= TABLE.len() {
        return TABLE[df - 1];
    }
    let (z, v) = (normal_quantile(0.975), df as f64);
    z + (z.powi(3) + z) / (4.0 * v)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
        + (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / (384.0 * v.powi(3))
}

/// The ratio of two means a / b with the half-width of its 95 % interval by the delta method,
/// r · z₀.₉₇₅ √(sd_a² / (n_a a²) + sd_b² / (n_b b²)) (NaN with fewer than two runs on a side).
/// A first-order interval: when b's standard error is a large part of b it is too narrow
/// above and can reach below zero (a bootstrap over the runs is then the better interval).
pub fn ratio_of_means(a: &Spread, b: &Spread) -> (f64, f64) {
    let r = a.mean / b.mean;
    let rel2 = |s: &Spread| {
        if s.n < 2 {
            f64::NAN
        } else {
            s.sd * s.sd / (s.n as f64 * s.mean * s.mean)
        }
    };
    (
        r,
        r.abs() * normal_quantile(0.975) * (rel2(a) + rel2(b)).sqrt(),
    )
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = f.precision().unwrap_or(3);
        write!(
            f,
            "{:.p$} ± {:.p$} (mean's 95 % interval {:.p$} .. {:.p$}, range {:.p$} .. {:.p$}, n = {})",
            self.mean,
            self.sd,
            self.mean - self.ci95_half(),
            self.mean + self.ci95_half(),
            self.min,
            self.max,
            self.n
        )
    }
}

/// The standard normal quantile Φ⁻¹(p), 0 < p < 1 (Acklam's rational approximation, relative
/// error < 1.2e-9).
pub(crate) fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The Wilson score interval of a proportion: `k` successes in `n` trials, two-sided at
/// `confidence` (e.g. 0.95). Unlike the normal (Wald) interval it stays inside [0, 1] and is
/// not empty at k = 0 or k = n.
pub fn wilson(k: f64, n: f64, confidence: f64) -> Result<(f64, f64)> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(Error::arg(
            "confidence",
            confidence,
            "a number in (0, 1), e.g. 0.95",
        ));
    }
    if !(n > 0.0 && n.is_finite() && k >= 0.0 && k <= n) {
        return Err(Error::arg(
            "trials",
            format!("{k} of {n}"),
            "0 <= successes <= trials, trials > 0",
        ));
    }
    let z = normal_quantile(0.5 + confidence / 2.0);
    let p = k / n;
    let z2n = z * z / n;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / n + z2n / (4.0 * n)).sqrt();
    // At k = 0 (k = n) the bound is 0 (1) exactly; the formula leaves round-off there.
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Ok((lo, hi))
}

/// One parameter point of an ensemble, over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSummary {
    /// The scene keys set at this point.
    pub overrides: Vec<(String, String)>,
    pub runs: usize,
    pub failed: usize,
    /// Logs supplied and trapped at the end, summed over the completed runs.
    pub logs_supplied: f64,
    pub logs_trapped: f64,
    /// Trapped / supplied: the probability that a log is trapped. Logs of one run are not
    /// independent (a jam traps the next log), so with several logs per run the interval is
    /// narrower than the truth; with one log per run it is exact in its assumptions.
    pub trap_probability: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    pub confidence: f64,
    pub accumulation_rate: Spread,
    pub backwater_rise_m: Spread,
    pub wall_s: Spread,
}

/// Groups the outcomes by their overrides (in the order the points first appear) and
/// summarises each group; failed runs are counted, not used.
pub fn summarise(outcomes: &[RunOutcome], confidence: f64) -> Result<Vec<PointSummary>> {
    wilson(0.0, 1.0, confidence)?;
    let mut groups: Vec<(Vec<(String, String)>, Vec<&RunOutcome>)> = Vec::new();
    for o in outcomes {
        match groups.iter_mut().find(|(k, _)| *k == o.overrides) {
            Some((_, g)) => g.push(o),
            None => groups.push((o.overrides.clone(), vec![o])),
        }
    }
    groups
        .into_iter()
        .map(|(overrides, runs)| {
            let ok: Vec<&RunOutcome> = runs.iter().copied().filter(|o| o.error.is_none()).collect();
            // Counted from +0 (an f64 `sum` starts at -0, which prints "-0" for a point
            // whose runs all failed).
            let supplied = ok.iter().fold(0.0, |a, o| a + o.logs_supplied);
            let trapped = ok.iter().fold(0.0, |a, o| a + o.logs_trapped);
            let (p, (lo, hi)) = if supplied > 0.0 {
                (trapped / supplied, wilson(trapped, supplied, confidence)?)
            } else {
                (f64::NAN, (f64::NAN, f64::NAN))
            };
            Ok(PointSummary {
                overrides,
                runs: runs.len(),
                failed: runs.len() - ok.len(),
                logs_supplied: supplied,
                logs_trapped: trapped,
                trap_probability: p,
                ci_low: lo,
                ci_high: hi,
                confidence,
                accumulation_rate: Spread::of(ok.iter().map(|o| o.accumulation_rate)),
                backwater_rise_m: Spread::of(ok.iter().map(|o| o.backwater_rise_m)),
                wall_s: Spread::of(ok.iter().map(|o| o.wall_s)),
            })
        })
        .collect()
}

/// Trapping probability against one swept parameter: one curve per combination of the other
/// swept keys (named after them), points in increasing x.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub name: String,
    pub x: Vec<f64>,
    pub p: Vec<f64>,
    pub ci_low: Vec<f64>,
    pub ci_high: Vec<f64>,
}

/// The curves of [`Curve`] with `x_key` on the x axis; `swept` are the keys that vary
/// between points. Points without a probability (every run failed) are left out.
pub fn probability_curves(
    points: &[PointSummary],
    x_key: &str,
    swept: &[&str],
) -> Result<Vec<Curve>> {
    let mut curves: Vec<Curve> = Vec::new();
    for pt in points {
        let Some((_, xv)) = pt.overrides.iter().find(|(k, _)| k == x_key) else {
            return Err(Error::arg(
                "--x",
                x_key,
                &format!("one of the swept keys: {}", swept.join(", ")),
            ));
        };
        let x: f64 = xv.trim().parse().map_err(|_| {
            Error::arg(
                x_key,
                xv,
                "a number, to be drawn on the x axis of the probability plot",
            )
        })?;
        if !pt.trap_probability.is_finite() {
            continue;
        }
        let others: Vec<String> = pt
            .overrides
            .iter()
            .filter(|(k, _)| k != x_key && swept.contains(&k.as_str()))
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        let name = if others.is_empty() {
            format!("{:.0} % Wilson interval", 100.0 * pt.confidence)
        } else {
            others.join(", ")
        };
        let c = match curves.iter_mut().position(|c| c.name == name) {
            Some(k) => &mut curves[k],
            None => {
                curves.push(Curve {
                    name,
                    x: vec![],
                    p: vec![],
                    ci_low: vec![],
                    ci_high: vec![],
                });
                curves.last_mut().expect("pushed")
            }
        };
        c.x.push(x);
        c.p.push(pt.trap_probability);
        c.ci_low.push(pt.ci_low);
        c.ci_high.push(pt.ci_high);
    }
    for c in &mut curves {
        let mut order: Vec<usize> = (0..c.x.len()).collect();
        order.sort_by(|&a, &b| c.x[a].total_cmp(&c.x[b]));
        let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        (c.x, c.p, c.ci_low, c.ci_high) =
            (pick(&c.x), pick(&c.p), pick(&c.ci_low), pick(&c.ci_high));
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against R's qt(0.975, df): the table's end, the expansion's start, and far out.
    #[test]
    fn student_t_quantile_matches_the_tables() {
        for (df, t) in [
            (1, 12.7062),
            (9, 2.2622),
            (11, 2.2010),
            (20, 2.0860),
            (30, 2.0423),
        ] {
            assert!(
                (student_t_975(df) - t).abs() < 2e-4,
                "df {df}: {}",
                student_t_975(df)
            );
        }
        assert!((student_t_975(100_000) - 1.95996).abs() < 1e-4);
    }

    /// The delta-method interval of a ratio: exact spreads give the sum of squared relative
    /// standard errors.
    #[test]
    fn ratio_of_means_with_its_interval() {
        let a = Spread::of([0.8, 1.0, 1.2]); // mean 1, sd 0.2
        let b = Spread::of([0.4, 0.5, 0.6]); // mean 0.5, sd 0.1
        let (r, half) = ratio_of_means(&a, &b);
        assert!((r - 2.0).abs() < 1e-12);
        let rel = (0.04 / 3.0 + 0.04 / 3.0f64).sqrt();
        assert!(
            (half - 2.0 * 1.959_963_984_540_054 * rel).abs() < 1e-9,
            "{half}"
        );
        assert!(ratio_of_means(&Spread::of([1.0]), &b).1.is_nan());
    }

    #[test]
    fn spread_of_known_values() {
        let s = Spread::of([1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!((s.min, s.max), (1.0, 4.0));
        assert!(Spread::of([7.0]).sd.is_nan());
        assert!(Spread::of([7.0]).ci95_half().is_nan());
        // 1, 2, 3, 4: sd √(5/3), t₀.₉₇₅(3) = 3.1824.
        assert!((s.ci95_half() - 3.1824 * (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-12);
    }

    #[test]
    fn normal_quantiles_match_tables() {
        // Φ⁻¹ to 9 digits (Abramowitz & Stegun table 26.5 / scipy.stats.norm.ppf).
        for (p, z) in [
            (0.975, 1.959963985),
            (0.95, 1.644853627),
            (0.995, 2.575829304),
            (0.5, 0.0),
            (0.01, -2.326347874),
            (1e-6, -4.753424309),
        ] {
            assert!(
                (normal_quantile(p) - z).abs() < 1e-8,
                "p {p}: {}",
                normal_quantile(p)
            );
        }
    }

    #[test]
    fn wilson_interval_matches_the_formula_values() {
        // Wilson (1927) 95 %: 0 of 10 -> [0, 0.2775]; 5 of 10 -> [0.2366, 0.7634];
        // 10 of 10 -> [0.7225, 1]; 8 of 50 -> [0.0834, 0.2852] (R: prop.test(correct = FALSE)).
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4;
        assert!(close(wilson(0.0, 10.0, 0.95).unwrap(), (0.0, 0.2775)));
        assert!(close(wilson(5.0, 10.0, 0.95).unwrap(), (0.2366, 0.7634)));
        assert!(close(wilson(10.0, 10.0, 0.95).unwrap(), (0.7225, 1.0)));
        assert!(close(wilson(8.0, 50.0, 0.95).unwrap(), (0.0834, 0.2852)));
        for n in 1..200 {
            let n = n as f64;
            assert_eq!(wilson(0.0, n, 0.9).unwrap().0, 0.0, "0 of {n}");
            assert_eq!(wilson(n, n, 0.9).unwrap().1, 1.0, "{n} of {n}");
        }
        let wide = wilson(5.0, 10.0, 0.99).unwrap();
        assert!(wide.0 < 0.2366 && wide.1 > 0.7634);
        assert!(wilson(1.0, 2.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("confidence"));
        assert!(wilson(3.0, 2.0, 0.95).is_err());
    }

    fn outcome(seed: u64, point: &str, trapped: f64, error: bool) -> RunOutcome {
        RunOutcome {
            seed,
            overrides: vec![("k".into(), point.into())],
            accumulation_rate: trapped,
            logs_supplied: 1.0,
            logs_trapped: trapped,
            logs_passed: 1.0 - trapped,
            backwater_rise_m: 0.0,
            backwater_rise_s_m: 0.0,
            largest_jam: 0.0,
            simulated_s: 1.0,
            wall_s: 1.0,
            spinup_wall_s: 0.0,
            error: error.then(|| "bad".to_string()),
        }
    }

    #[test]
    fn summary_groups_by_point_and_skips_failed_runs() {
        let runs = [
            outcome(1, "a", 1.0, false),
            outcome(1, "b", 0.0, false),
            outcome(2, "a", 0.0, false),
            outcome(2, "b", f64::NAN, true),
            outcome(3, "a", 1.0, false),
        ];
        let s = summarise(&runs, 0.95).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].overrides[0].1, "a");
        assert_eq!((s[0].runs, s[0].failed, s[0].logs_trapped), (3, 0, 2.0));
        assert!((s[0].trap_probability - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!((s[0].ci_low, s[0].ci_high), wilson(2.0, 3.0, 0.95).unwrap());
        assert_eq!((s[1].runs, s[1].failed, s[1].logs_supplied), (2, 1, 1.0));
        assert_eq!(s[1].trap_probability, 0.0);
        // A point whose every run failed counts +0 logs (printed "0", not "-0").
        let failed = summarise(&[outcome(1, "c", f64::NAN, true)], 0.95).unwrap();
        let (supplied, trapped) = (failed[0].logs_supplied, failed[0].logs_trapped);
        assert!(supplied == 0.0 && supplied.is_sign_positive(), "{supplied}");
        assert_eq!(format!("{supplied}/{trapped}"), "0/0");
        assert!(failed[0].trap_probability.is_nan());
    }

    #[test]
    fn curves_follow_the_swept_key_and_refuse_a_word_on_the_x_axis() {
        let pt = |l: &str, q: &str, p: f64| PointSummary {
            overrides: vec![
                ("l".into(), l.into()),
                ("q".into(), q.into()),
                ("fixed".into(), "1".into()),
            ],
            runs: 10,
            failed: 0,
            logs_supplied: 10.0,
            logs_trapped: 10.0 * p,
            trap_probability: p,
            ci_low: p / 2.0,
            ci_high: p.max(0.5),
            confidence: 0.95,
            accumulation_rate: Spread::of([p]),
            backwater_rise_m: Spread::of([]),
            wall_s: Spread::of([1.0]),
        };
        let pts = [
            pt("4.0", "10", 0.5),
            pt("2", "10", 0.1),
            pt("4.0", "20", 0.7),
        ];
        let c = probability_curves(&pts, "l", &["l", "q"]).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].name, "q = 10");
        assert_eq!(
            (c[0].x.clone(), c[0].p.clone()),
            (vec![2.0, 4.0], vec![0.1, 0.5])
        );
        assert_eq!(c[0].ci_low, vec![0.05, 0.25]);
        assert_eq!(c[1].x, vec![4.0]);
        let e = probability_curves(&pts, "nope", &["l", "q"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("nope") && e.contains("l, q"), "{e}");
        let words = [pt("long", "10", 0.5)];
        let e = probability_curves(&words, "l", &["l"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("long"), "{e}");
    }
}
