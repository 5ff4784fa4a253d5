//! The node table: nodes.parquet read back with the `parquet` crate equals
//! nodes.csv, row by row and column by column (`docs/tables.md`).

mod common;

use std::fs::File;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int8Type, UInt32Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use hyrecro::workspace::COLUMNS;
use hyrecro::workspace::{GROUP_ROWS, write_nodes_csv, write_nodes_parquet_in_groups};
use hyrecro::{Method, Robot, Scene, compute};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// One cell as the CSV writes it.
fn cell(batch: &RecordBatch, col: usize, row: usize) -> String {
    let a = batch.column(col);
    if a.is_null(row) {
        return String::new();
    }
    match a.data_type() {
        DataType::UInt32 => a.as_primitive::<UInt32Type>().value(row).to_string(),
        DataType::Int8 => a.as_primitive::<Int8Type>().value(row).to_string(),
        DataType::Float64 => a.as_primitive::<Float64Type>().value(row).to_string(),
        DataType::Boolean => u8::from(a.as_boolean().value(row)).to_string(),
        DataType::Dictionary(..) => {
            let d = a.as_dictionary::<Int8Type>();
            let values = d.values().as_string::<i32>();
            values.value(d.keys().value(row) as usize).to_string()
        }
        other => panic!("unexpected column type {other}"),
    }
}

/// Writes the node table of `scene` in row groups of `group_rows` rows and
/// checks every cell against the CSV, and the number of row groups.
fn assert_parquet_equals_csv(scene: &Scene, method: Method, group_rows: usize) {
    let robot = Robot::default();
    let options = {
        let mut o = scene.options();
        o.method = method;
        o
    };
    let ws = compute(&robot, &scene.slice, &options).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nodes.parquet");
    let mut bytes = Vec::new();
    write_nodes_parquet_in_groups(&mut bytes, &ws, &robot, group_rows).unwrap();
    std::fs::write(&path, &bytes).unwrap();
    let mut csv = Vec::new();
    write_nodes_csv(&mut csv, &ws, &robot).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap()).unwrap();
    // Groups never cross two branches; the last of each may be shorter.
    let n = ws.slice.grid.len();
    assert_eq!(
        builder.metadata().num_row_groups(),
        ws.branches.len() * n.div_ceil(group_rows),
        "{}: row groups",
        scene.name
    );
    let reader = builder.build().unwrap();
    let mut rows = 0;
    for batch in reader {
        let batch = batch.unwrap();
        let schema = batch.schema();
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(names, COLUMNS);
        for row in 0..batch.num_rows() {
            let from_parquet: Vec<String> =
                (0..COLUMNS.len()).map(|c| cell(&batch, c, row)).collect();
            let line = lines.next().expect("as many CSV rows");
            assert_eq!(from_parquet.join(","), line, "{}: row {rows}", scene.name);
            rows += 1;
        }
    }
    assert!(lines.next().is_none(), "as many Parquet rows");
    assert_eq!(rows, ws.slice.grid.len() * ws.branches.len());
}

#[test]
fn parquet_equals_csv_with_a_structure() {
    let mut scene = Scene::example(2).unwrap();
    scene.slice.grid.axes[0].n = 41;
    scene.slice.grid.axes[1].n = 26;
    assert_parquet_equals_csv(&scene, Method::Fast, GROUP_ROWS);
}

#[test]
fn parquet_equals_csv_for_a_stack_and_a_certified_slice() {
    let stack = common::asset_scene("example1_sweep_z.toml", &[21, 13]);
    // Small row groups: a branch's σ columns and the coordinates shared by
    // the branches are encoded once and repeated (files::write_parquet).
    assert_parquet_equals_csv(&stack, Method::Fast, 1000);
    // Groups of two whole planes: p_x and p_y encoded once for the file.
    assert_parquet_equals_csv(&stack, Method::Fast, 2 * 21 * 13);
    let mut case1 = Scene::example(3).unwrap();
    case1.slice.grid.axes[0].n = 21;
    case1.slice.grid.axes[1].n = 13;
    assert_parquet_equals_csv(&case1, Method::Certified, 100);
}
