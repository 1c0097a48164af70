//! Figures decoded back from PNG: sizes, colours where they must be, and points where the
//! axes say they are.
use driftplot::chart::{self, Axis, LineChart, Series, SeriesStyle};
use driftplot::plan::{
    self, LogKind, LogShape, PlanPanel, PlanView, DRY_COLOUR, PIER_COLOUR, TREE_COLOUR,
};
use driftplot::Colormap;
use std::path::PathBuf;

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("driftplot_tests_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

struct Decoded {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Decoded {
    fn pixel(&self, x: i32, y: i32) -> (u8, u8, u8) {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        (self.rgb[k], self.rgb[k + 1], self.rgb[k + 2])
    }
    fn count(&self, c: (u8, u8, u8)) -> usize {
        self.rgb
            .chunks_exact(3)
            .filter(|p| (p[0], p[1], p[2]) == c)
            .count()
    }
    /// Centroid of the pixels of colour `c` inside the rectangle.
    fn centroid(&self, c: (u8, u8, u8), x0: i32, y0: i32, x1: i32, y1: i32) -> Option<(f64, f64)> {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for y in y0.max(0)..y1.min(self.height as i32) {
            for x in x0.max(0)..x1.min(self.width as i32) {
                if self.pixel(x, y) == c {
                    sx += x as f64;
                    sy += y as f64;
                    n += 1.0;
                }
            }
        }
        (n > 0.0).then(|| (sx / n, sy / n))
    }
}

fn decode(path: &std::path::Path) -> Decoded {
    let file = std::fs::File::open(path).unwrap();
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Decoded {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

const MARK: (u8, u8, u8) = (200, 0, 200);

#[test]
fn log_log_chart_puts_points_where_the_decades_are() {
    let path = temp_path("loglog.png");
    let mut c = LineChart::new(
        "work-precision",
        Axis::new("wall time", "s").log().range(1.0, 100.0),
        Axis::new("L1 error of h", "m").log().range(1e-4, 1.0),
    );
    c.legend = false;
    // One marker at the geometric middle of both axes, one a decade up and right.
    c.series.push(
        Series::line("mid", vec![10.0], vec![1e-2])
            .with_style(SeriesStyle::Markers)
            .with_colour(MARK),
    );
    let frame = chart::line_chart(&c, &path).unwrap();
    let img = decode(&path);
    assert_eq!((img.width, img.height), (1000, 650));
    let (l, t, r, b) = (frame.left, frame.top, frame.right, frame.bottom);
    assert!(r - l > 600 && b - t > 400, "plot area {l} {t} {r} {b}");
    let (cx, cy) = img.centroid(MARK, l, t, r, b).expect("the marker is drawn");
    // x = 10 on [1, 100] and y = 1e-2 on [1e-4, 1] are the middle of a log axis
    // (a linear axis would put them at 9 % and 1 % of the way).
    let (mx, my) = (0.5 * (l + r - 1) as f64, 0.5 * (t + b - 1) as f64);
    assert!(
        (cx - mx).abs() < 3.0 && (cy - my).abs() < 3.0,
        "marker at ({cx}, {cy}), middle ({mx}, {my})"
    );
    let (px, py) = frame.to_pixel(10.0, 1e-2);
    assert!((cx - px as f64).abs() < 2.0 && (cy - py as f64).abs() < 2.0);
}

#[test]
fn line_chart_draws_each_series_its_legend_and_error_bars() {
    let path = temp_path("lines.png");
    let mut c = LineChart::new(
        "accumulation",
        Axis::new("time", "s"),
        Axis::new("rate", "1"),
    );
    c.width = 800;
    c.height = 500;
    let t: Vec<f64> = (0..=30).map(|k| k as f64 * 10.0).collect();
    c.series.push(
        Series::line("run A", t.clone(), t.iter().map(|x| x / 300.0).collect())
            .with_colour((0, 0, 255)),
    );
    c.series.push(
        Series::line(
            "run B",
            t.clone(),
            t.iter().map(|x| 0.5 * x / 300.0).collect(),
        )
        .with_style(SeriesStyle::Dashed)
        .with_colour((0, 160, 0)),
    );
    c.series.push(
        Series::line("probability", vec![50.0, 150.0], vec![0.5, 0.25])
            .with_style(SeriesStyle::Markers)
            .with_errors(vec![(0.4, 0.6), (0.1, 0.4)])
            .with_colour(MARK),
    );
    let frame = chart::line_chart(&c, &path).unwrap();
    let img = decode(&path);
    assert_eq!((img.width, img.height), (800, 500));
    assert!(img.count((0, 0, 255)) > 200, "solid line drawn");
    assert!(img.count((0, 160, 0)) > 100, "dashed line drawn");
    // The error bar of the first point spans 0.4..0.6: its pixels reach both ends.
    let (x, y_top) = frame.to_pixel(50.0, 0.6);
    let (_, y_bottom) = frame.to_pixel(50.0, 0.4);
    for y in [y_top + 1, y_bottom - 1, (y_top + y_bottom) / 2 + 8] {
        let hit = (-2..=2).any(|dx| img.pixel(x + dx, y) == MARK);
        assert!(hit, "error bar pixel at ({x}, {y})");
    }
    // Legend entries sit in the upper right corner of the plot area.
    let legend = img.centroid(
        (0, 0, 255),
        (frame.left + frame.right) / 2,
        frame.top,
        frame.right,
        frame.top + 120,
    );
    assert!(legend.is_some(), "legend swatch of run A");
}

#[test]
fn chart_errors_are_reported_not_panics() {
    let mut c = LineChart::new("", Axis::new("x", "m").log(), Axis::new("y", "m"));
    c.series
        .push(Series::line("neg", vec![-1.0, 0.0], vec![1.0, 2.0]));
    let e = chart::render(&c).unwrap_err().to_string();
    assert!(e.contains("no finite positive value"), "{e}");
    c.series = vec![Series::line("bad", vec![1.0], vec![1.0, 2.0])];
    assert!(chart::render(&c)
        .unwrap_err()
        .to_string()
        .contains("1 x values but 2 y values"));
    let c = LineChart::new("", Axis::new("x", "m").range(1.0, 1.0), Axis::new("y", "m"));
    assert!(chart::render(&c)
        .unwrap_err()
        .to_string()
        .contains("needs lo < hi"));
}

/// A straight 100 m × 20 m channel, 20 × 4 cells.
fn straight_view() -> PlanView {
    let (ni, nj) = (20, 4);
    let (mut x, mut y) = (vec![], vec![]);
    for i in 0..=ni {
        for j in 0..=nj {
            x.push(5.0 * i as f64);
            y.push(5.0 * j as f64 - 10.0);
        }
    }
    PlanView::new(ni, nj, x, y)
}

#[test]
fn plan_view_has_colour_bar_ends_dry_cells_piers_and_logs_where_they_are() {
    let path = temp_path("plan.png");
    let mut v = straight_view();
    v.title = "test channel".into();
    v.width = 1000;
    // Depth rising downstream; the last column of cells dry.
    let values: Vec<f64> = (0..v.ni * v.nj)
        .map(|c| {
            if c / v.nj == v.ni - 1 {
                f64::NAN
            } else {
                0.1 * (c / v.nj) as f64
            }
        })
        .collect();
    v.piers
        .push([[60.0, -1.0], [62.0, -1.0], [62.0, 1.0], [60.0, 1.0]]);
    v.trees.push(([80.0, -5.0], 0.5));
    // Two kinds: black drawn first, red over it.
    let (black, red) = ((0, 0, 0), (230, 0, 40));
    v.log_kinds = vec![
        LogKind {
            name: "floating".into(),
            colour: black,
        },
        LogKind {
            name: "trapped".into(),
            colour: red,
        },
    ];
    let log = |x0: f64, kind| LogShape {
        elements: (0..20).map(|k| [x0 + 0.5 * k as f64, 5.0]).collect(),
        diameter_m: 0.3,
        kind,
    };
    v.panels.push(PlanPanel {
        title: "t = 10 s".into(),
        values: values.clone(),
        // A floating log under a trapped one at x 20..29.5: the trapped one shows.
        logs: vec![log(20.0, 1), log(20.0, 0)],
    });
    v.panels.push(PlanPanel {
        title: "t = 20 s".into(),
        values,
        logs: vec![log(30.0, 0)],
    });
    let frame = plan::plan_view(&v, &path).unwrap();
    let img = decode(&path);
    assert_eq!(img.width, 1000);
    assert_eq!(frame.panels.len(), 2);
    assert_eq!(frame.range, (0.0, 1.8));

    // Equal aspect: metres per pixel the same along x and y.
    let p = &frame.panels[0];
    let mx = (p.x.hi - p.x.lo) / (p.right - p.left) as f64;
    let my = (p.y.hi - p.y.lo) / (p.bottom - p.top) as f64;
    assert!((mx / my - 1.0).abs() < 0.02, "m/px x {mx} y {my}");

    // Colour bar: its extreme colours at its ends, and both occur in the image.
    let cmap = Colormap::default();
    let [lo, hi] = cmap.extremes();
    let (bl, bt, br, bb) = frame.colour_bar;
    let mid_y = (bt + bb) / 2;
    assert_eq!(img.pixel(bl, mid_y), lo);
    assert_eq!(img.pixel(br - 1, mid_y), hi);
    assert!(img.count(lo) > 20 && img.count(hi) >= 20);

    // A shallow cell (upstream end, depth 0) has the low colour; the dry column is grey.
    let (x, y) = p.to_pixel(2.5, -7.5);
    assert_eq!(img.pixel(x, y), lo);
    let (x, y) = p.to_pixel(97.5, -7.5);
    assert_eq!(img.pixel(x, y), DRY_COLOUR);
    // The pier.
    let (x, y) = p.to_pixel(61.0, 0.0);
    assert_eq!(img.pixel(x, y), PIER_COLOUR);
    // The tree (0.5 m radius at (80, -5)), and its key swatch.
    let (x, y) = p.to_pixel(80.0, -5.0);
    assert_eq!(img.pixel(x, y), TREE_COLOUR);
    assert!(img.count(TREE_COLOUR) > 2 * 40, "tree and key swatch");
    // The trapped log in panel 0 at x 20..29.5, y = 5, over the floating one there (listed
    // after it, drawn before it); nothing at x 40..49.5; in panel 1 the floating log at x
    // 30..39.5.
    let (x, y) = p.to_pixel(25.0, 5.0);
    assert_eq!(img.pixel(x, y), red);
    let (x, y) = p.to_pixel(45.0, 5.0);
    assert_ne!(img.pixel(x, y), black);
    assert_ne!(img.pixel(x, y), red);
    let q = &frame.panels[1];
    let (x, y) = q.to_pixel(35.0, 5.0);
    assert_eq!(img.pixel(x, y), black);
    assert!(q.top > p.bottom, "panels stacked");
    // No log pixel off the log: a cell away from all logs keeps its field colour.
    let (x, y) = q.to_pixel(35.0, -7.5);
    assert_eq!(img.pixel(x, y), cmap.map(0.1 * 7.0, 0.0, 1.8));
}

#[test]
fn plan_view_rejects_wrong_sizes() {
    let mut v = straight_view();
    v.panels.push(PlanPanel {
        title: "x".into(),
        values: vec![1.0; 3],
        logs: vec![],
    });
    let e = plan::render(&v).unwrap_err().to_string();
    assert!(e.contains("3 cell values, expected 80"), "{e}");
    v.panels.clear();
    assert!(plan::render(&v)
        .unwrap_err()
        .to_string()
        .contains("no panel"));
}

#[test]
fn a_failed_write_keeps_the_existing_figure() {
    let path = temp_path("keep.png");
    std::fs::write(&path, b"old figure").unwrap();
    let mut v = straight_view();
    v.panels.push(PlanPanel {
        title: "x".into(),
        values: vec![1.0; 3],
        logs: vec![],
    });
    assert!(plan::plan_view(&v, &path).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), b"old figure");
    // Writing into a directory that does not exist fails without a panic.
    let c = LineChart::new("", Axis::new("x", "m"), Axis::new("y", "m"));
    let mut c = c;
    c.series
        .push(Series::line("a", vec![0.0, 1.0], vec![0.0, 1.0]));
    let e = chart::line_chart(&c, &temp_path("no/such/dir.png")).unwrap_err();
    assert!(e.to_string().contains("no/such/dir.png"), "{e}");
}
