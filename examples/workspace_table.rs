//! A library user's first workspace: the paper's Example 1 by the fast
//! method, its node table written as `nodes.parquet` and read back with
//! arrow, and the barrier nodes of each branch counted from the table.
//!
//!     cargo run --release --example workspace_table [-- OUT_DIR]
//!
//! (default OUT_DIR: a temporary directory, removed at the end).

use std::fs::File;

use arrow_array::{Array, BooleanArray, Float64Array, Int8Array};
use hyrecro::{Method, Robot, Scene, compute};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::default();
    // The scene fixes foot B's orientation and the grid (p_x, p_y in cm).
    let mut scene = Scene::example(1)?;
    scene.slice.grid.axes[0].n = 81;
    scene.slice.grid.axes[1].n = 51;
    let mut options = scene.options();
    options.method = Method::Fast;
    let ws = compute(&robot, &scene.slice, &options)?;
    println!("{}", ws.report(&scene.name));

    // The node table, one row per (node, branch): docs/tables.md.
    let temporary = tempfile::tempdir()?;
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| temporary.path().to_path_buf(), Into::into);
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("nodes.parquet");
    hyrecro::workspace::write_nodes_parquet(&mut File::create(&path)?, &ws, &robot)?;

    // Read it back: the barrier nodes per branch, and the first of them.
    let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(&path)?)?.build()?;
    let mut barriers = std::collections::BTreeMap::<i8, (usize, Option<(f64, f64)>)>::new();
    for batch in reader {
        let batch = batch?;
        let column = |name: &str| {
            batch
                .column_by_name(name)
                .expect("a column of docs/tables.md")
        };
        let sigma2 = column("sigma2")
            .as_any()
            .downcast_ref::<Int8Array>()
            .expect("int8");
        let barrier = column("barrier")
            .as_any()
            .downcast_ref::<BooleanArray>()
            .expect("bool");
        let px = column("px")
            .as_any()
            .downcast_ref::<Float64Array>()
            .expect("f64");
        let py = column("py")
            .as_any()
            .downcast_ref::<Float64Array>()
            .expect("f64");
        for row in 0..batch.num_rows() {
            if barrier.value(row) {
                let entry = barriers.entry(sigma2.value(row)).or_default();
                entry.0 += 1;
                entry.1.get_or_insert((px.value(row), py.value(row)));
            }
        }
    }
    println!("\nfrom {}:", path.display());
    for (sigma2, (count, first)) in barriers {
        let (x, y) = first.unwrap_or_default();
        println!("  sigma2 = {sigma2:+}: {count} barrier nodes, the first at ({x:.1}, {y:.1}) cm");
    }
    Ok(())
}
