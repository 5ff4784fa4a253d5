//! The Cartesian grid of a slice: n nodes per free axis at
//! `linspace(min, max, n)` inclusive; a fixed axis has one node.
//!
//! `ix, iy, iz` always index p_x, p_y, p_z of foot B in frame {A} (cm).

use nalgebra::Vector3;

/// One axis of the grid (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First node (cm).
    pub min: f64,
    /// Last node (cm); equal to `min` on a fixed axis.
    pub max: f64,
    /// Number of nodes (1 on a fixed axis).
    pub n: usize,
}

impl Axis {
    /// A fixed coordinate: one node at `value` (cm).
    pub fn fixed(value: f64) -> Self {
        Axis {
            min: value,
            max: value,
            n: 1,
        }
    }

    /// Whether the axis is free (more than one node).
    pub fn is_free(&self) -> bool {
        self.n > 1
    }

    /// Coordinate of node `i` (cm).
    pub fn value(&self, i: usize) -> f64 {
        if self.n <= 1 {
            self.min
        } else {
            self.min + (self.max - self.min) * i as f64 / (self.n - 1) as f64
        }
    }

    /// Node spacing (cm), 0 on a fixed axis.
    pub fn spacing(&self) -> f64 {
        if self.n <= 1 {
            0.0
        } else {
            (self.max - self.min) / (self.n - 1) as f64
        }
    }

    /// Index of the node nearest to `x` (cm), clamped to the axis.
    pub fn nearest(&self, x: f64) -> usize {
        if self.n <= 1 {
            return 0;
        }
        let f = (x - self.min) / self.spacing();
        f.round().clamp(0.0, (self.n - 1) as f64) as usize
    }
}

/// A regular grid over p_x, p_y, p_z; nodes are numbered x fastest, then y, then z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The three axes, for p_x, p_y, p_z.
    pub axes: [Axis; 3],
}

impl Grid {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.n).product()
    }

    /// True when the grid has no node (never, for a validated grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Node counts per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.axes.map(|a| a.n)
    }

    /// Number of free axes (2 for a plane slice, 3 for a volume).
    pub fn dimension(&self) -> usize {
        self.axes.iter().filter(|a| a.is_free()).count()
    }

    /// Linear index of node (ix, iy, iz).
    pub fn index(&self, [ix, iy, iz]: [usize; 3]) -> usize {
        let [nx, ny, _] = self.dims();
        ix + nx * (iy + ny * iz)
    }

    /// Node indices (ix, iy, iz) of linear index `i`.
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims();
        [i % nx, (i / nx) % ny, i / (nx * ny)]
    }

    /// Position of foot B at node `i`, in {A} (cm).
    pub fn position(&self, i: usize) -> Vector3<f64> {
        let c = self.coords(i);
        Vector3::new(
            self.axes[0].value(c[0]),
            self.axes[1].value(c[1]),
            self.axes[2].value(c[2]),
        )
    }

    /// The node nearest to a position (cm).
    pub fn nearest(&self, p: &Vector3<f64>) -> usize {
        self.index([0, 1, 2].map(|k| self.axes[k].nearest(p[k])))
    }

    /// Calls `f` on every in-grid neighbour of node `i`, in increasing index
    /// order: the face neighbours only (4 in 2D, 6 in 3D: the neighbours of
    /// boundaries), or all that share a face, edge or corner (8 in 2D, 26 in
    /// 3D: the connectivity of components).
    #[inline]
    pub fn for_each_neighbour(&self, i: usize, faces_only: bool, mut f: impl FnMut(usize)) {
        self.scan_neighbours::<()>(i, faces_only, |n| {
            f(n);
            None
        });
    }

    /// The first `Some` that `f` returns over the neighbours of node `i`
    /// (all of them, in increasing index order), stopping there.
    #[inline]
    pub fn find_map_neighbour<T>(&self, i: usize, f: impl FnMut(usize) -> Option<T>) -> Option<T> {
        self.scan_neighbours(i, false, f)
    }

    /// The neighbours of node `i` in increasing index order, until `f`
    /// returns `Some`.
    #[inline]
    fn scan_neighbours<T>(
        &self,
        i: usize,
        faces_only: bool,
        mut f: impl FnMut(usize) -> Option<T>,
    ) -> Option<T> {
        let [nx, ny, nz] = self.dims();
        let x = i % nx;
        let rest = i / nx;
        let (y, z) = (rest % ny, rest / ny);
        let span = |v: usize, n: usize| (v.saturating_sub(1), (v + 1).min(n - 1));
        let (x0, x1) = span(x, nx);
        let (y0, y1) = span(y, ny);
        let (z0, z1) = span(z, nz);
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                let row = nx * (cy + ny * cz);
                let off_yz = usize::from(cy != y) + usize::from(cz != z);
                if faces_only && off_yz > 1 {
                    continue;
                }
                for cx in x0..=x1 {
                    let offsets = off_yz + usize::from(cx != x);
                    if offsets == 0 || (faces_only && offsets > 1) {
                        continue;
                    }
                    if let Some(t) = f(row + cx) {
                        return Some(t);
                    }
                }
            }
        }
        None
    }

    /// Calls `f` on every in-grid node other than `i` within `radius` steps
    /// of it along every axis (the cube of side 2·radius + 1 around it).
    pub fn for_each_within(&self, i: usize, radius: usize, mut f: impl FnMut(usize)) {
        let [nx, ny, nz] = self.dims();
        let c = self.coords(i);
        let span = |v: usize, n: usize| (v.saturating_sub(radius), (v + radius).min(n - 1));
        let (x0, x1) = span(c[0], nx);
        let (y0, y1) = span(c[1], ny);
        let (z0, z1) = span(c[2], nz);
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let n = cx + nx * (cy + ny * cz);
                    if n != i {
                        f(n);
                    }
                }
            }
        }
    }
}
