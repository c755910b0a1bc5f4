//! Coasts as the model has them: from classified source points to the nodes, values and
//! sub-cell land mask of the plane grid.
//!
//! A source point stands for its model cell: the part of the source grid nearer to it than to
//! the other corners of each source cell it touches (in the cell's own bilinear coordinates),
//! which for ROMS is the rho-cell between its u- and v-faces. The field's land mask follows
//! these cells:
//! 1. every node gets the class of its nearest source corner;
//! 2. a plane cell whose four nodes agree on water or land takes their class; any other cell
//!    (mixed, or with its nodes outside the source grid) is split into
//!    `s × s` sub-cells ([`subdivision`]: a sub-cell is at most a quarter of a source cell),
//!    and each sub-cell takes the class of the source corner nearest its centre;
//! 3. a node touching a cell with water in it carries a current: the bilinear interpolant of
//!    its source cell over the **water** corners only (weights renormalised), or, when its
//!    source cell has no water corner, the mean of its neighbouring nodes that have one (an
//!    extrapolation of water values: no land value enters). A node that gets neither makes the
//!    water of its cells land (rare: water surrounded by land on every side at the grid's scale).
//!
//! Within each cell the field stays bilinear in the four node values, so its Jacobian is exact
//! up to the coast. A channel one source cell wide stays open at any cell size, as wide as the
//! model has it (to within a sub-cell).

use ndarray::{Array2, Array3};

use super::regrid::{curvilinear_visit, latlon_stencil, nearest_corner, Stencil};
use super::source::Layout;
use crate::fields::gridded::{CellMask, NodeClass, RegularGrid, MAX_MASK_SUBDIVISION};
use crate::geo::LocalFrame;

/// Sub-cells per cell side for a plane cell `cell_size_m` over source cells `native_m` apart:
/// `ceil(4·h/native)`, between 1 and [`MAX_MASK_SUBDIVISION`].
pub(crate) fn subdivision(cell_size_m: f64, native_m: f64) -> usize {
    let s = (4.0 * cell_size_m / native_m - 1e-9).ceil();
    if s.is_finite() {
        (s.max(1.0) as usize).min(MAX_MASK_SUBDIVISION)
    } else {
        1
    }
}

/// The plane grid's content: node classes `[ny, nx]`, east/north currents `[nt, ny, nx]` (zero
/// at nodes that are not water), the sub-cell mask.
pub(crate) struct Regridded {
    pub nodes: Array2<NodeClass>,
    pub east: Array3<f64>,
    pub north: Array3<f64>,
    pub mask: CellMask,
}

impl Regridded {
    /// The part of nodes `[off_y, off_y + ny) × [off_x, off_x + nx)` (and the cells between them).
    pub(crate) fn cut(self, off_x: usize, off_y: usize, nx: usize, ny: usize) -> Regridded {
        use ndarray::s;
        let sub = self.mask.subdivision;
        let (xs, ys) = (off_x..off_x + nx, off_y..off_y + ny);
        Regridded {
            nodes: self.nodes.slice(s![ys.clone(), xs.clone()]).to_owned(),
            east: self.east.slice(s![.., ys.clone(), xs.clone()]).to_owned(),
            north: self.north.slice(s![.., ys, xs]).to_owned(),
            mask: CellMask {
                subdivision: sub,
                classes: self.mask.classes.slice(s![off_y * sub..(off_y + ny - 1) * sub, off_x * sub..(off_x + nx - 1) * sub]).to_owned(),
            },
        }
    }
}

/// The source as the regridding sees it.
pub(crate) struct SourcePoints<'a> {
    /// Plane positions (NaN where unknown).
    pub xy: &'a [(f64, f64)],
    pub nj: usize,
    pub ni: usize,
    pub class: &'a [NodeClass],
    /// `east_north[k][p]`, m/s.
    pub east_north: &'a [Vec<[f64; 2]>],
    pub layout: &'a Layout,
}

/// Steps 1-3 of the module documentation, for node stencils `stencils` (row-major `ny × nx`).
pub(crate) fn regrid(grid: &RegularGrid, frame: &LocalFrame, src: &SourcePoints, stencils: &[Option<Stencil>], s: usize) -> Regridded {
    let (nx, ny) = (grid.nx, grid.ny);
    let nt = src.east_north.len();
    let class_of = |st: &Option<Stencil>| st.map_or(NodeClass::NoData, |(idx, w)| src.class[idx[nearest_corner(&w)]]);
    // 1. Nodes: the class of the nearest source corner.
    let near: Vec<NodeClass> = stencils.iter().map(class_of).collect();

    // 2. Cells: uniform ones take their nodes' class, mixed ones are sampled per sub-cell.
    let (cx, cy) = (nx - 1, ny - 1);
    let (sx, sy) = (cx * s, cy * s);
    let mut mixed = vec![false; cx * cy];
    let mut sub = Array2::from_elem((sy, sx), NodeClass::NoData);
    for j in 0..cy {
        for i in 0..cx {
            let c = [near[j * nx + i], near[j * nx + i + 1], near[(j + 1) * nx + i], near[(j + 1) * nx + i + 1]];
            // A cell outside the source at its four nodes may still hold a corner of it.
            if c.iter().all(|x| *x == c[0]) && c[0] != NodeClass::NoData {
                sub.slice_mut(ndarray::s![j * s..(j + 1) * s, i * s..(i + 1) * s]).fill(c[0]);
            } else {
                mixed[j * cx + i] = true;
            }
        }
    }
    let h = grid.cell_size_m;
    let lattice = RegularGrid {
        x0_m: grid.x0_m + 0.5 * h / s as f64,
        y0_m: grid.y0_m + 0.5 * h / s as f64,
        cell_size_m: h / s as f64,
        nx: sx,
        ny: sy,
    };
    let cell_of = |k: usize| (k / sx / s) * cx + (k % sx) / s;
    match src.layout {
        Layout::Curvilinear => {
            curvilinear_visit(
                &lattice,
                src.xy,
                src.nj,
                src.ni,
                |k| mixed[cell_of(k)],
                |k, st| {
                    sub[[k / sx, k % sx]] = class_of(&Some(st));
                },
            );
        }
        Layout::Regular { lat, lon } => {
            for (k, m) in mixed.iter().enumerate() {
                if !m {
                    continue;
                }
                let (i, j) = (k % cx, k / cx);
                for r in j * s..(j + 1) * s {
                    for c in i * s..(i + 1) * s {
                        let (x, y) = lattice.node_xy(c, r);
                        sub[[r, c]] = class_of(&latlon_stencil(frame, lat, lon, x, y));
                    }
                }
            }
        }
    }
    let mut cell_water = vec![false; cx * cy];
    for ((r, c), v) in sub.indexed_iter() {
        if *v == NodeClass::Water {
            cell_water[(r / s) * cx + c / s] = true;
        }
    }

    // 3. Currents at the nodes of water cells, from water corners only.
    let cells_of = |i: usize, j: usize| {
        let mut out = [None; 4];
        for (q, (di, dj)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
            if i >= di && j >= dj && i - di < cx && j - dj < cy {
                out[q] = Some((j - dj) * cx + (i - di));
            }
        }
        out
    };
    let needed: Vec<bool> = (0..nx * ny).map(|n| cells_of(n % nx, n / nx).iter().flatten().any(|&c| cell_water[c])).collect();
    let mut east = Array3::<f64>::zeros((nt, ny, nx));
    let mut north = Array3::<f64>::zeros((nt, ny, nx));
    let mut primary = vec![false; nx * ny];
    for n in 0..nx * ny {
        if !needed[n] {
            continue;
        }
        let Some((idx, w)) = stencils[n] else { continue };
        let wet: Vec<(usize, f64)> = (0..4).filter(|&q| src.class[idx[q]] == NodeClass::Water).map(|q| (idx[q], w[q])).collect();
        let total: f64 = wet.iter().map(|p| p.1).sum();
        if wet.is_empty() || !(total > 0.0) {
            continue;
        }
        primary[n] = true;
        let (i, j) = (n % nx, n / nx);
        for k in 0..nt {
            let (mut e, mut no) = (0.0, 0.0);
            for &(p, wq) in &wet {
                e += wq * src.east_north[k][p][0];
                no += wq * src.east_north[k][p][1];
            }
            east[[k, j, i]] = e / total;
            north[[k, j, i]] = no / total;
        }
    }
    let mut valued = primary.clone();
    let mut failed = Vec::new();
    for n in 0..nx * ny {
        if !needed[n] || primary[n] {
            continue;
        }
        let (i, j) = ((n % nx) as isize, (n / nx) as isize);
        let mut around = Vec::new();
        for dj in -1..=1 {
            for di in -1..=1 {
                let (a, b) = (i + di, j + dj);
                if (di, dj) != (0, 0) && a >= 0 && b >= 0 && (a as usize) < nx && (b as usize) < ny && primary[b as usize * nx + a as usize]
                {
                    around.push((a as usize, b as usize));
                }
            }
        }
        if around.is_empty() {
            failed.push(n);
            continue;
        }
        valued[n] = true;
        let inv = 1.0 / around.len() as f64;
        for k in 0..nt {
            let e: f64 = around.iter().map(|&(a, b)| east[[k, b, a]]).sum();
            let no: f64 = around.iter().map(|&(a, b)| north[[k, b, a]]).sum();
            east[[k, j as usize, i as usize]] = e * inv;
            north[[k, j as usize, i as usize]] = no * inv;
        }
    }
    for &n in &failed {
        for c in cells_of(n % nx, n / nx).into_iter().flatten() {
            let (i, j) = (c % cx, c / cx);
            sub.slice_mut(ndarray::s![j * s..(j + 1) * s, i * s..(i + 1) * s]).mapv_inplace(|v| {
                if v == NodeClass::Water {
                    NodeClass::Land
                } else {
                    v
                }
            });
        }
    }
    let nodes = Array2::from_shape_fn((ny, nx), |(j, i)| {
        let n = j * nx + i;
        match (valued[n], near[n]) {
            (true, _) => NodeClass::Water,
            (false, NodeClass::NoData) => NodeClass::NoData,
            _ => NodeClass::Land,
        }
    });
    Regridded { nodes, east, north, mask: CellMask { subdivision: s, classes: sub } }
}
