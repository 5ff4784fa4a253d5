//! The Cartesian grid of a slice: n nodes per free axis at
//! `linspace(min, max, n)` inclusive; a fixed axis has one node.
//!
//! `ix, iy, iz` always index p_x, p_y, p_z of foot B in frame {A} (cm).

use nalgebra::Vector3;

/// One axis of the grid (cm).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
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
    pub(crate) fn nearest(&self, x: f64) -> usize {
        if self.n <= 1 {
            return 0;
        }
        let f = (x - self.min) / self.spacing();
        f.round().clamp(0.0, (self.n - 1) as f64) as usize
    }
}

/// A regular grid over p_x, p_y, p_z and, for an orientation stack, over
/// its layers (γ); nodes are numbered x fastest, then y, then z, then the
/// layer.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Grid {
    /// The three axes, for p_x, p_y, p_z.
    pub axes: [Axis; 3],
    /// Layers of an orientation stack (1 for a plain slice).
    pub layers: usize,
    /// Whether the last layer neighbours the first (a sweep over 360°).
    pub wrap: bool,
}

impl Grid {
    /// A plain slice's grid over `axes` (one layer).
    pub fn new(axes: [Axis; 3]) -> Self {
        Grid {
            axes,
            layers: 1,
            wrap: false,
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.layer_len() * self.layers
    }

    /// True when the grid has no node (never, for a validated grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of nodes of one layer.
    pub fn layer_len(&self) -> usize {
        self.axes.iter().map(|a| a.n).product()
    }

    /// Node counts per position axis (one layer).
    pub fn dims(&self) -> [usize; 3] {
        self.axes.map(|a| a.n)
    }

    /// Number of free axes, the layers counted as one when there are
    /// several (2 for a plane slice, 3 for a volume or a stack of planes).
    pub fn dimension(&self) -> usize {
        self.axes.iter().filter(|a| a.is_free()).count() + usize::from(self.layers > 1)
    }

    /// Linear index of node (ix, iy, iz) of layer 0.
    pub fn index(&self, c: [usize; 3]) -> usize {
        self.index_in(c, 0)
    }

    /// Linear index of node (ix, iy, iz) of layer `iw`.
    pub(crate) fn index_in(&self, [ix, iy, iz]: [usize; 3], iw: usize) -> usize {
        let [nx, ny, nz] = self.dims();
        ix + nx * (iy + ny * (iz + nz * iw))
    }

    /// Node indices (ix, iy, iz) of linear index `i` (within its layer).
    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [nx, ny, nz] = self.dims();
        [i % nx, (i / nx) % ny, (i / (nx * ny)) % nz]
    }

    /// The layer of node `i` (0 for a plain slice).
    pub fn layer(&self, i: usize) -> usize {
        i / self.layer_len()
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

    /// The node of layer 0 nearest to a position (cm).
    pub fn nearest(&self, p: &Vector3<f64>) -> usize {
        self.index([0, 1, 2].map(|k| self.axes[k].nearest(p[k])))
    }

    /// The node of layer `iw` nearest to a position (cm).
    pub fn nearest_in(&self, p: &Vector3<f64>, iw: usize) -> usize {
        self.index_in([0, 1, 2].map(|k| self.axes[k].nearest(p[k])), iw)
    }

    /// The layers next to layer `w` within one (`wide`) or none, `w`
    /// included, from below: clamped to the stack, or wrapping around a
    /// 360° sweep (each once). At most three, kept on the stack (this runs
    /// once per node and neighbour scan).
    fn layer_span(&self, w: usize, wide: bool) -> impl Iterator<Item = usize> {
        let n = self.layers;
        let mut out = [w; 3];
        let count = if !wide || n == 1 {
            1
        } else if self.wrap && n > 2 {
            out = [(w + n - 1) % n, w, (w + 1) % n];
            3
        } else if self.wrap {
            out = [0, 1, 0];
            n
        } else {
            let lo = w.saturating_sub(1);
            let hi = (w + 1).min(n - 1);
            for (k, l) in (lo..=hi).enumerate() {
                out[k] = l;
            }
            hi - lo + 1
        };
        out.into_iter().take(count)
    }

    /// Calls `f` on every in-grid neighbour of node `i`: the face neighbours
    /// only (4 in 2D, 6 in 3D, and ±1 layer in a stack: the neighbours of
    /// boundaries), or all that differ by at most one step along every axis
    /// (8 in 2D, 26 in 3D, 80 in a stack of volumes: the connectivity of
    /// components). The order is fixed: increasing index within a layer,
    /// layers from below; a wrapping stack's last layer neighbours its first.
    #[inline]
    pub fn for_each_neighbour(&self, i: usize, faces_only: bool, mut f: impl FnMut(usize)) {
        self.scan_neighbours::<()>(i, faces_only, |n| {
            f(n);
            None
        });
    }

    /// The first `Some` that `f` returns over the neighbours of node `i`
    /// (all of them, in the order of [`Grid::for_each_neighbour`]).
    #[inline]
    pub(crate) fn find_map_neighbour<T>(
        &self,
        i: usize,
        f: impl FnMut(usize) -> Option<T>,
    ) -> Option<T> {
        self.scan_neighbours(i, false, f)
    }

    /// The neighbours of node `i`, until `f` returns `Some`.
    #[inline]
    fn scan_neighbours<T>(
        &self,
        i: usize,
        faces_only: bool,
        mut f: impl FnMut(usize) -> Option<T>,
    ) -> Option<T> {
        if self.layers == 1 {
            return self.scan_layer(i, 0, faces_only, &mut f);
        }
        let w = self.layer(i);
        let local = i % self.layer_len();
        for cw in self.layer_span(w, true) {
            let off = usize::from(cw != w);
            let base = cw * self.layer_len();
            if let Some(t) = self.scan_layer_at(local, base, off, faces_only, &mut f) {
                return Some(t);
            }
        }
        None
    }

    #[inline]
    fn scan_layer<T>(
        &self,
        i: usize,
        off_w: usize,
        faces_only: bool,
        f: &mut impl FnMut(usize) -> Option<T>,
    ) -> Option<T> {
        self.scan_layer_at(i, 0, off_w, faces_only, f)
    }

    /// Node `local` (an index within a layer) and its neighbours in the
    /// layer starting at index `base`; `off_w` is 1 when that layer is not
    /// the node's own.
    #[inline]
    fn scan_layer_at<T>(
        &self,
        local: usize,
        base: usize,
        off_w: usize,
        faces_only: bool,
        f: &mut impl FnMut(usize) -> Option<T>,
    ) -> Option<T> {
        let [nx, ny, nz] = self.dims();
        let x = local % nx;
        let rest = local / nx;
        let (y, z) = (rest % ny, rest / ny);
        let span = |v: usize, n: usize| (v.saturating_sub(1), (v + 1).min(n - 1));
        let (x0, x1) = span(x, nx);
        let (y0, y1) = span(y, ny);
        let (z0, z1) = span(z, nz);
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                let row = base + nx * (cy + ny * cz);
                let off_yz = off_w + usize::from(cy != y) + usize::from(cz != z);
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

    /// Calls `f` on every row (the nodes of one p_y, p_z and layer, along
    /// p_x; row r holds nodes r·n_x to r·n_x + n_x − 1) other than `row`
    /// that is within one step of it along p_y, p_z and the layers (a
    /// wrapping stack's last layer next to its first): the rows that hold
    /// the neighbours (all, as [`Grid::for_each_neighbour`]) of its nodes.
    pub(crate) fn for_each_neighbour_row(&self, row: usize, mut f: impl FnMut(usize)) {
        let [_, ny, nz] = self.dims();
        let (y, z, w) = (row % ny, (row / ny) % nz, row / (ny * nz));
        let span = |v: usize, n: usize| v.saturating_sub(1)..=(v + 1).min(n - 1);
        for cw in self.layer_span(w, true) {
            for cz in span(z, nz) {
                for cy in span(y, ny) {
                    let r = cy + ny * (cz + nz * cw);
                    if r != row {
                        f(r);
                    }
                }
            }
        }
    }

    /// Calls `f` on every in-grid node other than `i` within `radius` steps
    /// of it along every axis (the cube of side 2·radius + 1 around it) and
    /// in the layers next to its own (one on either side: farther layers
    /// are other orientations).
    pub fn for_each_within(&self, i: usize, radius: usize, mut f: impl FnMut(usize)) {
        let [nx, ny, nz] = self.dims();
        let c = self.coords(i);
        let span = |v: usize, n: usize| (v.saturating_sub(radius), (v + radius).min(n - 1));
        let (x0, x1) = span(c[0], nx);
        let (y0, y1) = span(c[1], ny);
        let (z0, z1) = span(c[2], nz);
        for cw in self.layer_span(self.layer(i), radius >= 1) {
            for cz in z0..=z1 {
                for cy in y0..=y1 {
                    for cx in x0..=x1 {
                        let n = self.index_in([cx, cy, cz], cw);
                        if n != i {
                            f(n);
                        }
                    }
                }
            }
        }
    }
}
