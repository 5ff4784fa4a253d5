//! Surfaces of a 3D workspace: the external boundary and the internal
//! barriers of a branch as triangle meshes, extracted from its node sets
//! with Naive Surface Nets (the `fast-surface-nets` crate).
//!
//! Why surface nets rather than marching cubes: the node sets are binary
//! (reachable or not), where marching cubes' interpolated vertices all land
//! on edge midpoints and give a terraced surface, while surface nets place
//! one vertex per cell at the mean of its crossings — a smoother surface
//! with a quarter of the triangles, and each quad is dual to one grid edge
//! between a reachable and an unreachable node, so every triangle can be
//! told apart as boundary or barrier by the node it encloses.

use fast_surface_nets::ndshape::{RuntimeShape, Shape};
use fast_surface_nets::{SurfaceNetsBuffer, surface_nets};

use hyrecro_core::workspace::Grid;
use hyrecro_core::workspace::NodeSet;

/// A triangle mesh in frame {A} (cm).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (cm).
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals (not normalised), pointing out of the reachable set.
    pub normals: Vec<[f32; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// True when the mesh has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Total area of the triangles (cm²).
    pub fn area(&self) -> f64 {
        let p = |k: u32| {
            let v = self.positions[k as usize];
            nalgebra::Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
        };
        self.triangles
            .iter()
            .map(|t| 0.5 * (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0]))).norm())
            .sum()
    }
}

/// The surfaces of one branch's reachable set in a 3D grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BranchSurfaces {
    /// Faces towards nodes no branch reaches: the external boundary.
    pub boundary: Mesh,
    /// Faces of internal-barrier nodes: every neighbour is reachable by
    /// some branch (`docs/model.md`).
    pub barrier: Mesh,
}

/// The external boundary and the internal barriers of `reachable` (one
/// branch) as meshes, for a grid with three free axes; `None` otherwise.
/// A quad belongs to the barrier when the reachable node of its grid edge
/// is in `barrier`, else to the boundary. The faces at the edge of the
/// grid's box are left out (the box edge is not a boundary), so a set
/// that touches the box gives an open mesh there.
pub fn surfaces(grid: &Grid, reachable: &NodeSet, barrier: &NodeSet) -> Option<BranchSurfaces> {
    if grid.dimension() < 3 {
        return None;
    }
    let [nx, ny, nz] = grid.dims();
    // One layer of padding on every side: the cells around the box close
    // the surface there; their quads are dropped below.
    let padded = [nx as u32 + 2, ny as u32 + 2, nz as u32 + 2];
    let shape = RuntimeShape::<u32, 3>::new(padded);
    let mut sdf = vec![1.0f32; shape.size() as usize];
    for i in reachable.iter() {
        let [x, y, z] = grid.coords(i);
        sdf[shape.linearize([x as u32 + 1, y as u32 + 1, z as u32 + 1]) as usize] = -1.0;
    }
    let mut buffer = SurfaceNetsBuffer::default();
    surface_nets(&sdf, &shape, [0; 3], padded.map(|n| n - 1), &mut buffer);
    let node = |c: [u32; 3]| -> Option<usize> {
        let inside = c.iter().zip(padded).all(|(&v, n)| v >= 1 && v < n - 1);
        inside.then(|| grid.index(c.map(|v| v as usize - 1)))
    };
    let (mut boundary, mut barrier_tris) = (Vec::new(), Vec::new());
    for quad in buffer.indices.chunks_exact(6) {
        let mut corners: Vec<u32> = quad.to_vec();
        corners.sort_unstable();
        corners.dedup();
        let cells: Vec<[u32; 3]> = corners
            .iter()
            .map(|&k| buffer.surface_points[k as usize])
            .collect();
        let Some((a, b)) = quad_edge(&cells) else {
            continue;
        };
        let (Some(na), Some(nb)) = (node(a), node(b)) else {
            continue; // a face at the box edge
        };
        let inside = if reachable.contains(na) { na } else { nb };
        let target = if barrier.contains(inside) {
            &mut barrier_tris
        } else {
            &mut boundary
        };
        target.push([quad[0], quad[1], quad[2]]);
        target.push([quad[3], quad[4], quad[5]]);
    }
    let to_world = |p: [f32; 3]| {
        let mut out = [0.0f32; 3];
        for k in 0..3 {
            let axis = &grid.axes[k];
            out[k] = (axis.min + (f64::from(p[k]) - 1.0) * axis.spacing()) as f32;
        }
        out
    };
    let scale = grid.axes.map(|a| a.spacing() as f32);
    let mesh = |tris: Vec<[u32; 3]>| compact(&buffer, tris, to_world, scale);
    Some(BranchSurfaces {
        boundary: mesh(boundary),
        barrier: mesh(barrier_tris),
    })
}

/// The grid edge (its two nodes, padded coordinates) that a quad of four
/// cells surrounds: the axis along which the four cells agree, at the
/// largest coordinate of the cells in the other two.
fn quad_edge(cells: &[[u32; 3]]) -> Option<([u32; 3], [u32; 3])> {
    let axis = (0..3).find(|&k| cells.iter().all(|c| c[k] == cells[0][k]))?;
    let mut a = [0u32; 3];
    for (k, v) in a.iter_mut().enumerate() {
        *v = cells.iter().map(|c| c[k]).max()?;
    }
    a[axis] = cells[0][axis];
    let mut b = a;
    b[axis] += 1;
    Some((a, b))
}

/// The triangles `tris` of `buffer` with only the vertices they use, in
/// frame {A}: positions through `to_world`, normals scaled by the spacing.
fn compact(
    buffer: &SurfaceNetsBuffer,
    tris: Vec<[u32; 3]>,
    to_world: impl Fn([f32; 3]) -> [f32; 3],
    scale: [f32; 3],
) -> Mesh {
    let mut remap = vec![u32::MAX; buffer.positions.len()];
    let mut mesh = Mesh::default();
    for t in tris {
        let tri = t.map(|k| {
            let k = k as usize;
            if remap[k] == u32::MAX {
                remap[k] = mesh.positions.len() as u32;
                mesh.positions.push(to_world(buffer.positions[k]));
                let n = buffer.normals[k];
                // The gradient of the SDF in node units, to cm.
                mesh.normals
                    .push([n[0] / scale[0], n[1] / scale[1], n[2] / scale[2]]);
            }
            remap[k]
        });
        mesh.triangles.push(tri);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;
    use crate::workspace::Axis;

    fn cube_grid(n: usize, half: f64) -> Grid {
        Grid::new(
            [Axis {
                min: -half,
                max: half,
                n,
            }; 3],
        )
    }

    /// A ball of nodes of radius `r` (cm) in a grid of `n`³ nodes over
    /// [−half, half]³.
    fn ball(grid: &Grid, r: f64) -> NodeSet {
        NodeSet::from_fn_par(grid.len(), |i| grid.position(i).norm() <= r)
    }

    #[test]
    fn a_ball_of_nodes_gives_a_closed_surface_of_about_its_area() {
        let grid = cube_grid(41, 20.0); // spacing 1 cm
        let r = 12.0;
        let reachable = ball(&grid, r);
        let s = surfaces(&grid, &reachable, &NodeSet::new(grid.len())).unwrap();
        assert!(s.barrier.is_empty());
        let mesh = &s.boundary;
        // Closed: every edge is shared by exactly two triangles.
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(edges.values().all(|&c| c == 2), "open edges");
        let sphere = 4.0 * std::f64::consts::PI * r * r;
        let error = (mesh.area() - sphere).abs() / sphere;
        assert!(error < 0.05, "area {} vs 4πr² = {sphere}", mesh.area());
        eprintln!(
            "ball r = {r}: area {:.1} vs 4πr² = {sphere:.1} ({:+.2} %)",
            mesh.area(),
            100.0 * (mesh.area() - sphere) / sphere
        );
        // Every vertex lies in a cell of the grid that has a boundary node
        // of the set as a corner.
        let boundary = crate::workspace::boundary(&grid, &reachable);
        for p in &mesh.positions {
            let cell = [0, 1, 2].map(|k| ((f64::from(p[k]) + 20.0).floor() as usize).min(39));
            let mut corner_on_boundary = false;
            for dz in 0..2 {
                for dy in 0..2 {
                    for dx in 0..2 {
                        let i = grid.index([cell[0] + dx, cell[1] + dy, cell[2] + dz]);
                        corner_on_boundary |= boundary.contains(i);
                    }
                }
            }
            assert!(corner_on_boundary, "{p:?}");
        }
    }

    #[test]
    fn faces_of_barrier_nodes_go_to_the_barrier_mesh_and_the_box_edge_is_open() {
        let grid = cube_grid(21, 10.0);
        // The half-space x ≤ 0 touches the box: its surface is the plane
        // x ≈ 0, open at the box; call its face nodes barrier nodes.
        let reachable = NodeSet::from_fn_par(grid.len(), |i| grid.position(i).x <= 0.0);
        let face = NodeSet::from_fn_par(grid.len(), |i| grid.position(i).x.abs() < 0.25);
        let s = surfaces(&grid, &reachable, &face).unwrap();
        assert!(
            s.boundary.is_empty(),
            "{} boundary triangles",
            s.boundary.triangles.len()
        );
        assert!(!s.barrier.is_empty());
        for p in &s.barrier.positions {
            assert!((f64::from(p[0]) - 0.5).abs() < 0.51, "{p:?}");
        }
        // The plane spans the box: about 20 × 20 cm².
        assert!(
            (s.barrier.area() - 400.0).abs() < 40.0,
            "{}",
            s.barrier.area()
        );
    }
}
