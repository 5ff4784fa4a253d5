//! The workspace engine: witnesses, fast ⊇ Monte Carlo, the paper's findings.

mod common;

use common::assert_witnesses_valid;
use hyrecro::workspace as classify;
use hyrecro::workspace::NodeSet;
use hyrecro::workspace::{Axis, Grid};
use hyrecro::{Branch, Method, Options, Robot, Scene, Workspace, compute as engine};

/// An example at a coarser grid, for the robot alone (the paper's figures
/// have no obstacles; `crates/core/src/tests/structure.rs` adds the beams).
fn scene(example: u8, nx: usize, ny: usize) -> Scene {
    let mut s = Scene::example(example).unwrap();
    s.slice = s.slice.without_structure();
    s.slice.grid.axes[0].n = nx;
    s.slice.grid.axes[1].n = ny;
    s
}

/// The node table as CSV only.
fn csv_only() -> hyrecro::workspace::Tables {
    let mut tables = hyrecro::workspace::Tables::default();
    (tables.parquet, tables.csv) = (false, true);
    tables
}

fn compute(scene: &Scene, method: Method, seed: u64) -> Workspace {
    let options = {
        let mut o = Options::default();
        o.method = method;
        o.seed = seed;
        o
    };
    engine(&Robot::default(), &scene.slice, &options).unwrap()
}

/// Issue 3's check: on Example 1 at 41×26, for seeds 1 to 5, the fast method
/// finds every node Monte Carlo (n_t = 5000, same seed) finds, on every
/// branch, and more; every witness of both methods is re-checked.
#[test]
fn fast_finds_every_node_monte_carlo_finds_on_example1_41x26() {
    let s = scene(1, 41, 26);
    for seed in 1..=5 {
        let fast = compute(&s, Method::Fast, seed);
        let mc = compute(&s, Method::MonteCarlo, seed);
        assert_witnesses_valid(&fast);
        assert_witnesses_valid(&mc);
        for (bm, bf) in mc.branches.iter().zip(&fast.branches) {
            let label = bm.branch.label();
            let missed: Vec<usize> = bm.reachable.difference(&bf.reachable).iter().collect();
            assert!(
                missed.is_empty(),
                "seed {seed} {label}: fast misses {missed:?}"
            );
            let extra = bf.reachable.difference(&bm.reachable).count();
            assert!(
                bm.reachable.count() > 100 && extra > 0,
                "seed {seed} {label}"
            );
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let s = scene(1, 41, 26);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for method in [Method::Fast, Method::MonteCarlo] {
        let a = one.install(|| compute(&s, method, 7));
        let b = compute(&s, method, 7);
        for (x, y) in a.branches.iter().zip(&b.branches) {
            assert_eq!(x.reachable, y.reachable);
            // Bit for bit, and the comparison is able to fail.
            assert_eq!(x.witnesses, y.witnesses);
            assert!(x.reachable.count() > 0);
        }
    }
}

#[test]
fn example1_matches_the_paper() {
    let ws = compute(&scene(1, 81, 51), Method::Fast, 1);
    assert_witnesses_valid(&ws);
    let grid = &ws.slice.grid;
    let [plus, minus] = [&ws.branches[0], &ws.branches[1]];
    assert_eq!(plus.branch, Branch::CASE2[0]);
    // Each branch covers one half of the plane: σ2 = +1 the right, σ2 = −1 the left.
    let frac = |set: &NodeSet, pred: &dyn Fn(f64) -> bool| {
        let nodes: Vec<usize> = (0..grid.len())
            .filter(|&i| pred(grid.position(i).x))
            .collect();
        nodes.iter().filter(|&&i| set.contains(i)).count() as f64 / nodes.len() as f64
    };
    assert!(frac(&plus.reachable, &|x| x > 25.0) > 0.99);
    assert!(frac(&plus.reachable, &|x| x < -25.0) < 0.01);
    assert!(frac(&minus.reachable, &|x| x < -25.0) > 0.99);
    assert!(frac(&minus.reachable, &|x| x > 25.0) < 0.01);
    // The centre is void on both branches.
    let centre = grid.nearest(&nalgebra::Vector3::new(0.0, 0.0, 0.0));
    assert!(!ws.union.contains(centre));
    // Barrier nodes above and below foot A, on each branch.
    for bw in &ws.branches {
        let barrier: Vec<_> = bw.barrier.iter().map(|i| grid.position(i)).collect();
        assert!(
            barrier.iter().any(|p| p.x.abs() < 25.0 && p.y > 5.0),
            "{}",
            bw.branch.label()
        );
        assert!(
            barrier.iter().any(|p| p.x.abs() < 25.0 && p.y < -5.0),
            "{}",
            bw.branch.label()
        );
    }
}

#[test]
fn example2_matches_the_paper() {
    let ws = compute(&scene(2, 61, 61), Method::Fast, 1);
    assert_witnesses_valid(&ws);
    let [plus, minus] = [&ws.branches[0], &ws.branches[1]];
    assert!(plus.reachable.count() > 2 * minus.reachable.count());
    let big = |sizes: &[usize], total: usize| sizes.iter().filter(|&&s| s * 100 >= total).count();
    assert_eq!(
        big(&minus.component_sizes, minus.reachable.count()),
        2,
        "{:?}",
        minus.component_sizes
    );
    // The small component lies near the corner (80, 80).
    let grid = &ws.slice.grid;
    let small: Vec<_> = (0..grid.len())
        .filter(|&i| minus.component(i) == Some(2))
        .map(|i| grid.position(i))
        .collect();
    assert!(small.iter().all(|p| p.x > 50.0 && p.y > 50.0), "{small:?}");
}

#[test]
fn perpendicular_scene_has_four_branches() {
    let ws = compute(&scene(3, 41, 41), Method::Fast, 1);
    assert_eq!(ws.case, hyrecro::kinematics::Case::One);
    assert_eq!(ws.branches.len(), 4);
    for bw in &ws.branches {
        assert!(bw.reachable.count() > 0, "{}", bw.branch.label());
    }
    assert_witnesses_valid(&ws);
}

#[test]
fn classification_on_a_hand_made_set() {
    // 5×3 grid, branch reaches columns 0..=2, another branch column 3: the node
    // pairs (2, y) are boundary; barrier where every neighbour is reached by some branch.
    let grid = Grid::new([
        Axis {
            min: 0.0,
            max: 4.0,
            n: 5,
        },
        Axis {
            min: 0.0,
            max: 2.0,
            n: 3,
        },
        Axis::fixed(0.0),
    ]);
    let a = NodeSet::from_fn_par(grid.len(), |i| grid.coords(i)[0] <= 2);
    let b = NodeSet::from_fn_par(grid.len(), |i| grid.coords(i)[0] == 3);
    let union = a.union(&b);
    let boundary = classify::boundary(&grid, &a);
    let expected: Vec<usize> = (0..3).map(|y| grid.index([2, y, 0])).collect();
    assert_eq!(boundary.iter().collect::<Vec<_>>(), expected);
    let barrier = classify::barrier(&grid, &boundary, &union);
    assert_eq!(
        barrier.iter().collect::<Vec<_>>(),
        expected,
        "column 3 is reached by b"
    );
    let boundary_b = classify::boundary(&grid, &b);
    assert_eq!(boundary_b.count(), 3, "column 4 is unreached");
    assert_eq!(
        classify::barrier(&grid, &boundary_b, &union).count(),
        0,
        "external"
    );
    // Components: two diagonal-touching blobs form one (8-connectivity); sizes ordered.
    let c = NodeSet::from_fn_par(grid.len(), |i| {
        matches!(
            grid.coords(i),
            [0, 0, 0] | [1, 1, 0] | [4, 0, 0] | [4, 1, 0] | [4, 2, 0]
        )
    });
    let (labels, sizes) = classify::components(&grid, &c);
    assert_eq!(sizes, vec![3, 2]);
    let label = |c| labels[grid.index(c)].map(std::num::NonZeroU32::get);
    assert_eq!(label([4, 0, 0]), Some(1));
    assert_eq!(label([0, 0, 0]), Some(2));
    assert_eq!(label([1, 1, 0]), Some(2));
    assert_eq!(label([2, 2, 0]), None);
}

#[test]
fn a_grid_over_the_memory_limit_is_refused_before_work() {
    let mut s = Scene::example(1).unwrap();
    s.slice.grid = Grid::new(
        [Axis {
            min: -80.0,
            max: 80.0,
            n: 2000,
        }; 3],
    );
    let options = {
        let mut o = Options::default();
        o.max_memory = 1 << 30;
        o
    };
    let err = engine(&Robot::default(), &s.slice, &options).unwrap_err();
    let hyrecro::Error::Memory {
        nodes,
        branches,
        needed,
        limit,
    } = err
    else {
        panic!("not a memory refusal: {err}");
    };
    assert_eq!((nodes, branches, limit), (8_000_000_000, 2, 1 << 30));
    assert!(needed > limit);
}

#[test]
fn outputs_are_complete_and_atomic() {
    let s = scene(1, 21, 11);
    let ws = compute(&s, Method::Fast, 1);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let files =
        hyrecro::workspace::write_all(&out, &ws, &Robot::default(), &s.name, csv_only()).unwrap();
    assert_eq!(files.len(), 2);
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.contains("tmp")), "{names:?}");
    let csv = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "ix,iy,iz,px,py,pz,sigma1,sigma2,reachable,boundary,barrier,component,phi1_b,psi_b,alpha_b,closed_by_structure,iw,gamma_deg,status,uncertain_barrier,load_factor,closed_by_gravity"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 21 * 11 * 2);
    let reachable = rows.iter().filter(|r| r[8] == "1").count();
    assert_eq!(
        reachable,
        ws.branches
            .iter()
            .map(|b| b.reachable.count())
            .sum::<usize>()
    );
    for r in &rows {
        assert_eq!(r.len(), 22);
        assert_eq!(
            (r[20], r[21]),
            ("", "0"),
            "no gravity: no load factor, nothing closed"
        );
        assert_eq!(r[15], "0", "the robot alone: nothing is closed");
        let status = if r[8] == "1" {
            "reachable"
        } else {
            "not_found"
        };
        assert_eq!((r[18], r[19]), (status, "0"), "fast: nothing proved");
        assert_eq!((r[16], r[17]), ("0", "0"), "one layer, γ = 0");
        assert_eq!(r[12].is_empty(), r[8] == "0");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["branches"][0]["reachable"],
        ws.branches[0].reachable.count()
    );
    assert_eq!(summary["method"], "fast");
}

/// The neighbour scans of stacks against a brute force over every node:
/// face and full neighbours (a wrapping sweep's last layer next to its
/// first, each layer once even when the stack has one or two), and the
/// nodes within a radius.
#[test]
fn stack_neighbours_match_a_brute_force_over_every_layer_count() {
    let axes = [
        Axis {
            min: 0.0,
            max: 2.0,
            n: 3,
        },
        Axis {
            min: 0.0,
            max: 3.0,
            n: 4,
        },
        Axis::fixed(0.0),
    ];
    for layers in 1..=5 {
        for wrap in [false, true] {
            let grid = Grid { axes, layers, wrap };
            let coords = |i: usize| {
                let c = grid.coords(i);
                [c[0] as i64, c[1] as i64, grid.layer(i) as i64]
            };
            // Steps between two nodes per axis, the layers round a wrap.
            let steps = |a: usize, b: usize| {
                let (ca, cb) = (coords(a), coords(b));
                let dl = (ca[2] - cb[2]).abs();
                let dl = if wrap { dl.min(layers as i64 - dl) } else { dl };
                [(ca[0] - cb[0]).abs(), (ca[1] - cb[1]).abs(), dl]
            };
            for i in 0..grid.len() {
                for faces in [true, false] {
                    let mut got = Vec::new();
                    grid.for_each_neighbour(i, faces, |n| got.push(n));
                    let mut want: Vec<usize> = (0..grid.len())
                        .filter(|&n| {
                            let s = steps(i, n);
                            let sum: i64 = s.iter().sum();
                            n != i && s.iter().all(|&d| d <= 1) && (!faces || sum == 1)
                        })
                        .collect();
                    let mut sorted = got.clone();
                    sorted.sort();
                    want.sort();
                    assert_eq!(sorted, want, "{layers} layers, wrap {wrap}, node {i}");
                    sorted.dedup();
                    assert_eq!(sorted.len(), got.len(), "each once");
                }
                let mut got = Vec::new();
                grid.for_each_within(i, 2, |n| got.push(n));
                got.sort();
                let want: Vec<usize> = (0..grid.len())
                    .filter(|&n| {
                        let s = steps(i, n);
                        n != i && s[0] <= 2 && s[1] <= 2 && s[2] <= 1
                    })
                    .collect();
                assert_eq!(
                    got, want,
                    "within 2: {layers} layers, wrap {wrap}, node {i}"
                );
            }
        }
    }
}

/// Components labelled by runs agree with a breadth-first search over
/// every node's neighbours (`Grid::for_each_neighbour`), label for label
/// and size for size, on random sets of several densities over planes,
/// volumes and stacks (wrapping or not, 1–4 layers).
#[test]
fn components_match_a_search_over_every_neighbour() {
    use rand::{Rng, SeedableRng};
    let axis = |n: usize| Axis {
        min: 0.0,
        max: n as f64,
        n,
    };
    let shapes = [
        ([axis(9), axis(7), Axis::fixed(0.0)], 1, false),
        ([axis(6), axis(5), axis(4)], 1, false),
        ([axis(1), axis(8), axis(6)], 1, false),
        ([axis(7), axis(6), Axis::fixed(0.0)], 4, true),
        ([axis(5), axis(4), Axis::fixed(0.0)], 2, true),
        ([axis(5), axis(4), Axis::fixed(0.0)], 3, false),
        ([axis(4), axis(3), axis(3)], 3, true),
    ];
    let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
    for (axes, layers, wrap) in shapes {
        let grid = Grid { axes, layers, wrap };
        for density in [0.2, 0.45, 0.7, 0.95] {
            for _ in 0..5 {
                let mut set = NodeSet::new(grid.len());
                for i in 0..grid.len() {
                    if rng.random::<f64>() < density {
                        set.insert(i);
                    }
                }
                let (labels, sizes) = classify::components(&grid, &set);
                // Reference: a search from each unlabelled node in order.
                let mut want: Vec<Option<usize>> = vec![None; grid.len()];
                let mut want_sizes = Vec::new();
                for start in set.iter() {
                    if want[start].is_some() {
                        continue;
                    }
                    let id = want_sizes.len();
                    let (mut stack, mut size) = (vec![start], 0);
                    want[start] = Some(id);
                    while let Some(i) = stack.pop() {
                        size += 1;
                        grid.for_each_neighbour(i, false, |n| {
                            if set.contains(n) && want[n].is_none() {
                                want[n] = Some(id);
                                stack.push(n);
                            }
                        });
                    }
                    want_sizes.push(size);
                }
                let mut order: Vec<usize> = (0..want_sizes.len()).collect();
                order.sort_by_key(|&k| std::cmp::Reverse(want_sizes[k]));
                let sorted: Vec<usize> = order.iter().map(|&k| want_sizes[k]).collect();
                assert_eq!(sizes, sorted, "{grid:?}, density {density}");
                for i in 0..grid.len() {
                    let rank = want[i].map(|id| order.iter().position(|&k| k == id).unwrap() + 1);
                    assert_eq!(
                        labels[i].map(|l| l.get() as usize),
                        rank,
                        "{grid:?}, density {density}, node {i}"
                    );
                }
            }
        }
    }
}
