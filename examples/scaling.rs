//! How the cost grows: time and peak memory of a whole job (the fast
//! method's workspace, then summary.json and nodes.parquet written as
//! `hyrecro workspace` writes them) against the number of nodes, for 2D
//! slices 100²…800², 3D volumes 50³…200³ and orientation stacks of
//! 18…144 layers (Example 1, robot alone), each job in a fresh process so
//! that its peak resident memory is its own; a least-squares fit of
//! log(cost) against log(nodes) gives each family's exponent.
//!
//!     cargo run --release --example scaling                  # table, and docs/scaling.svg
//!     cargo run --release --example scaling -- --svg OUT.svg
//!
//! The plot is an SVG written by hand (log–log axes, one colour per family).

use std::process::Command;
use std::time::Instant;

use hyrecro::workspace::{Axis, Sweep, Tables, write_all};
use hyrecro::{Options, Robot, Scene, compute};

/// One job: a family and its size parameter.
#[derive(Debug, Clone, Copy)]
enum Job {
    /// Example 1's plane, N×N.
    Plane(usize),
    /// Example 1 as a volume, N³, p_z ∈ [−40, 40].
    Volume(usize),
    /// Example 1 swept about z over a full turn, 200×200×L.
    Stack(usize),
}

impl Job {
    fn family(&self) -> &'static str {
        match self {
            Job::Plane(_) => "2D plane",
            Job::Volume(_) => "3D volume",
            Job::Stack(_) => "stack 200×200×L",
        }
    }

    fn arg(&self) -> String {
        match self {
            Job::Plane(n) => format!("plane:{n}"),
            Job::Volume(n) => format!("volume:{n}"),
            Job::Stack(l) => format!("stack:{l}"),
        }
    }

    fn parse(s: &str) -> Option<Job> {
        let (kind, n) = s.split_once(':')?;
        let n: usize = n.parse().ok()?;
        match kind {
            "plane" => Some(Job::Plane(n)),
            "volume" => Some(Job::Volume(n)),
            "stack" => Some(Job::Stack(n)),
            _ => None,
        }
    }

    fn scene(&self) -> Scene {
        let mut scene = Scene::example(1).expect("embedded scene");
        scene.slice = scene.slice.without_structure();
        let axes = &mut scene.slice.grid.axes;
        match *self {
            Job::Plane(n) => (axes[0].n, axes[1].n) = (n, n),
            Job::Volume(n) => {
                (axes[0].n, axes[1].n) = (n, n);
                axes[2] = Axis {
                    min: -40.0,
                    max: 40.0,
                    n,
                };
            }
            Job::Stack(layers) => {
                (axes[0].n, axes[1].n) = (200, 200);
                let sweep = Sweep::new(nalgebra::Vector3::z(), -180.0, 180.0, layers, "stack")
                    .expect("sweep");
                scene.slice = scene.slice.with_sweep(Some(sweep));
            }
        }
        scene
    }
}

/// Runs one job in this process: prints "nodes seconds peak_mib".
fn child(job: Job) {
    let robot = Robot::default();
    let scene = job.scene();
    let out = tempfile::tempdir().expect("a temporary directory");
    let start = Instant::now();
    let ws = compute(&robot, &scene.slice, &Options::default()).expect("workspace");
    write_all(out.path(), &ws, &robot, &scene.name, Tables::default()).expect("tables");
    let seconds = start.elapsed().as_secs_f64();
    println!("{} {seconds} {}", ws.slice.grid.len(), peak_rss_mib());
}

fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// The slope of the least-squares line through (log x, log y).
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// A measured job: family, nodes, seconds, peak MiB.
type Row = (&'static str, usize, f64, f64);

/// One log–log panel of the SVG.
fn panel(rows: &[Row], value: fn(&Row) -> f64, title: &str, x0: f64) -> String {
    let (w, h, pad) = (440.0, 320.0, 50.0);
    let (xs, ys): (Vec<f64>, Vec<f64>) = rows
        .iter()
        .map(|r| ((r.1 as f64).log10(), value(r).log10()))
        .unzip();
    let (xmin, xmax) = (
        xs.iter().cloned().fold(f64::MAX, f64::min).floor(),
        xs.iter().cloned().fold(f64::MIN, f64::max).ceil(),
    );
    let (ymin, ymax) = (
        ys.iter().cloned().fold(f64::MAX, f64::min).floor(),
        ys.iter().cloned().fold(f64::MIN, f64::max).ceil(),
    );
    let px = |x: f64| x0 + pad + (x - xmin) / (xmax - xmin) * (w - 2.0 * pad);
    let py = |y: f64| h - pad - (y - ymin) / (ymax - ymin) * (h - 2.0 * pad);
    let mut s = format!(
        r##"<rect x="{x0}" y="0" width="{w}" height="{h}" fill="#fff"/><text x="{}" y="20" font-size="14" text-anchor="middle">{title}</text>"##,
        x0 + w / 2.0
    );
    for k in (xmin as i32)..=(xmax as i32) {
        let x = px(k as f64);
        s += &format!(
            r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#ddd"/><text x="{x}" y="{}" font-size="11" text-anchor="middle">1e{k}</text>"##,
            pad,
            h - pad,
            h - pad + 16.0
        );
    }
    for k in (ymin as i32)..=(ymax as i32) {
        let y = py(k as f64);
        s += &format!(
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" font-size="11" text-anchor="end">1e{k}</text>"##,
            x0 + pad,
            x0 + w - pad,
            x0 + pad - 4.0,
            y + 4.0
        );
    }
    s += &format!(
        r##"<text x="{}" y="{}" font-size="12" text-anchor="middle">nodes</text>"##,
        x0 + w / 2.0,
        h - 10.0
    );
    for (family, colour) in FAMILIES {
        let pts: Vec<String> = rows
            .iter()
            .filter(|r| r.0 == family)
            .map(|r| {
                format!(
                    "{:.1},{:.1}",
                    px((r.1 as f64).log10()),
                    py(value(r).log10())
                )
            })
            .collect();
        s += &format!(
            r##"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"##,
            pts.join(" ")
        );
        for p in &pts {
            let (x, y) = p.split_once(',').expect("x,y");
            s += &format!(r##"<circle cx="{x}" cy="{y}" r="3" fill="{colour}"/>"##);
        }
    }
    s
}

const FAMILIES: [(&str, &str); 3] = [
    ("2D plane", "#1f77b4"),
    ("3D volume", "#d62728"),
    ("stack 200×200×L", "#2ca02c"),
];

fn svg(rows: &[Row], fits: &[(String, f64, f64)]) -> String {
    let mut s = String::from(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="960" height="380" font-family="sans-serif">"##,
    );
    s += &panel(rows, |r| r.2, "time of the whole job (s)", 0.0);
    s += &panel(rows, |r| r.3, "peak resident memory (MiB)", 450.0);
    for (k, (family, colour)) in FAMILIES.iter().enumerate() {
        let (_, et, em) = fits.iter().find(|f| f.0 == *family).expect("fitted");
        s += &format!(
            r##"<text x="{}" y="360" font-size="11" fill="{colour}">{family}: time ∝ n^{et:.2}, memory ∝ n^{em:.2}</text>"##,
            10.0 + 300.0 * k as f64
        );
    }
    s + "</svg>\n"
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--job") {
        child(Job::parse(&args[k + 1]).expect("a job"));
        return;
    }
    let svg_path = args
        .iter()
        .position(|a| a == "--svg")
        .map_or("docs/scaling.svg".to_string(), |k| args[k + 1].clone());
    let jobs: Vec<Job> = [100, 200, 400, 800]
        .map(Job::Plane)
        .into_iter()
        .chain([50, 80, 126, 159, 200].map(Job::Volume))
        .chain([18, 36, 72, 144].map(Job::Stack))
        .collect();
    let me = std::env::current_exe().expect("this example");
    println!(
        "machine: {} logical CPUs; fast method, robot alone, summary.json + nodes.parquet; one process per job",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!();
    println!("| family | job | nodes | time (s) | peak RSS (MiB) | bytes per node |");
    println!("|---|---|---|---|---|---|");
    let mut rows: Vec<Row> = Vec::new();
    for job in jobs {
        let out = Command::new(&me)
            .args(["--job", &job.arg()])
            .output()
            .expect("a child");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        let v: Vec<f64> = text
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        let (nodes, t, mib) = (v[0] as usize, v[1], v[2]);
        println!(
            "| {} | {} | {nodes} | {t:.3} | {mib:.0} | {:.0} |",
            job.family(),
            job.arg(),
            mib * 1048576.0 / nodes as f64
        );
        rows.push((job.family(), nodes, t, mib));
    }
    println!();
    println!("| family | time ∝ nodes^k | peak memory ∝ nodes^k |");
    println!("|---|---|---|");
    let fits: Vec<(String, f64, f64)> = FAMILIES
        .iter()
        .map(|(family, _)| {
            let of = |f: fn(&Row) -> f64| -> Vec<(f64, f64)> {
                rows.iter()
                    .filter(|r| r.0 == *family)
                    .map(|r| (r.1 as f64, f(r)))
                    .collect()
            };
            let (et, em) = (exponent(&of(|r| r.2)), exponent(&of(|r| r.3)));
            println!("| {family} | {et:.2} | {em:.2} |");
            (family.to_string(), et, em)
        })
        .collect();
    std::fs::write(&svg_path, svg(&rows, &fits)).expect("the SVG");
    println!("\nwrote {svg_path}");
}
