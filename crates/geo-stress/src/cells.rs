//! Voronoi and radical (Laguerre, power) cells of the disk centres, clipped to the packing.
//!
//! Each cell is built on its own: the box rectangle (floor, walls, the envelope's highest
//! point) is cut by the bisector half-plane of every neighbour found in a cell grid, ring by
//! ring, until no farther site can reach the polygon (the "security radius" test below).
//! The convex cell is then cut by the free-surface envelope (`surface`), which may leave it
//! in a few convex pieces. Point p belongs to the cell of site i when
//! `|p - x_i|^2 - w_i <= |p - x_j|^2 - w_j` for every j, with w = 0 (Voronoi) or
//! w = r^2 (radical: the bisector is the radical axis of the two circles, so that a larger
//! disk gets a larger cell in a polydisperse packing; Gellatly & Finney 1982).
//!
//! Security radius: if every vertex of the current polygon is within rho of x_i, a site at
//! distance d from x_i can only cut it when `(d - rho)^2 - w_j < rho^2 - w_i`, i.e. never once
//! `d >= rho + sqrt(rho^2 - w_i + w_max)` (2 rho for Voronoi).

use geo_core::Snapshot;

use crate::polygon::Polygon;
use crate::surface::Envelope;

pub use geo_core::CellKind;

/// The cell of one disk: convex pieces below the envelope.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cell {
    pub pieces: Vec<Polygon>,
    /// Total area, m^2.
    pub area: f64,
    /// Bounding box [x0, z0, x1, z1], m: lets region queries skip cells far away.
    pub bbox: [f64; 4],
}

impl Cell {
    pub fn contains(&self, p: [f64; 2], tol: f64) -> bool {
        self.pieces.iter().any(|q| q.contains(p, tol))
    }

    /// Area of the part inside the rectangle [x0, x1] x [z0, z1], m^2.
    pub fn area_in_rect(&self, x0: f64, z0: f64, x1: f64, z1: f64) -> f64 {
        let b = self.bbox;
        if b[0] >= x1 || b[2] <= x0 || b[1] >= z1 || b[3] <= z0 {
            return 0.0;
        }
        if b[0] >= x0 && b[2] <= x1 && b[1] >= z0 && b[3] <= z1 {
            return self.area;
        }
        self.pieces
            .iter()
            .map(|q| q.clip_rect(x0, z0, x1, z1).area())
            .sum()
    }
}

/// A uniform grid of the sites for neighbour search.
#[derive(Debug, Clone)]
struct SiteGrid {
    x0: f64,
    z0: f64,
    h: f64,
    nx: usize,
    nz: usize,
    /// Site indices per grid cell, row-major.
    cells: Vec<Vec<u32>>,
}

impl SiteGrid {
    fn new(sites: &[[f64; 2]], h: f64) -> Self {
        let (mut x0, mut z0, mut x1, mut z1) = (f64::INFINITY, f64::INFINITY, f64::MIN, f64::MIN);
        for s in sites {
            x0 = x0.min(s[0]);
            z0 = z0.min(s[1]);
            x1 = x1.max(s[0]);
            z1 = z1.max(s[1]);
        }
        if sites.is_empty() {
            (x0, z0, x1, z1) = (0.0, 0.0, 0.0, 0.0);
        }
        let nx = (((x1 - x0) / h).floor() as usize + 1).max(1);
        let nz = (((z1 - z0) / h).floor() as usize + 1).max(1);
        let mut cells = vec![Vec::new(); nx * nz];
        let mut g = Self {
            x0,
            z0,
            h,
            nx,
            nz,
            cells: Vec::new(),
        };
        for (k, s) in sites.iter().enumerate() {
            let (i, j) = g.index(*s);
            cells[j * nx + i].push(k as u32);
        }
        g.cells = cells;
        g
    }

    fn index(&self, p: [f64; 2]) -> (usize, usize) {
        let i = ((p[0] - self.x0) / self.h)
            .floor()
            .clamp(0.0, (self.nx - 1) as f64) as usize;
        let j = ((p[1] - self.z0) / self.h)
            .floor()
            .clamp(0.0, (self.nz - 1) as f64) as usize;
        (i, j)
    }

    /// Calls `f` on every site in the grid cells at Chebyshev ring `k` around (ci, cj).
    /// Returns false when the ring lies wholly outside the grid.
    fn ring(&self, ci: usize, cj: usize, k: usize, mut f: impl FnMut(u32)) -> bool {
        let (ci, cj, k) = (ci as isize, cj as isize, k as isize);
        let (nx, nz) = (self.nx as isize, self.nz as isize);
        if ci - k < 0 && ci + k >= nx && cj - k < 0 && cj + k >= nz {
            return false;
        }
        for j in (cj - k)..=(cj + k) {
            if j < 0 || j >= nz {
                continue;
            }
            let edge_row = j == cj - k || j == cj + k;
            let step = if edge_row || k == 0 { 1 } else { 2 * k };
            let mut i = ci - k;
            while i <= ci + k {
                if i >= 0 && i < nx {
                    for &s in &self.cells[(j * nx + i) as usize] {
                        f(s);
                    }
                }
                i += step;
            }
        }
        true
    }
}

/// The cells of every disk of a snapshot.
#[derive(Debug, Clone)]
pub struct Tessellation {
    pub kind: CellKind,
    pub cells: Vec<Cell>,
    sites: Vec<[f64; 2]>,
    weights: Vec<f64>,
    w_max: f64,
    grid: SiteGrid,
}

impl Tessellation {
    /// Tessellates the disks of `s` inside the box and below `envelope`.
    pub fn new(s: &Snapshot, kind: CellKind, envelope: &Envelope) -> Self {
        let sites: Vec<[f64; 2]> = s.disks.iter().map(|d| [d.x, d.z]).collect();
        let weights: Vec<f64> = s
            .disks
            .iter()
            .map(|d| match kind {
                CellKind::Voronoi => 0.0,
                CellKind::Radical => d.radius * d.radius,
            })
            .collect();
        let w_max = weights.iter().cloned().fold(0.0, f64::max);
        let r_mean = if s.disks.is_empty() {
            1.0
        } else {
            s.disks.iter().map(|d| d.radius).sum::<f64>() / s.disks.len() as f64
        };
        let grid = SiteGrid::new(&sites, 2.0 * r_mean);
        let mut t = Self {
            kind,
            cells: Vec::new(),
            sites,
            weights,
            w_max,
            grid,
        };
        let top = envelope.max_height() + 2.0 * r_mean;
        let frame = Polygon::rect(s.domain.left(), 0.0, s.domain.right(), top);
        t.cells = (0..t.sites.len())
            .map(|i| {
                let convex = t.convex_cell(i, &frame);
                clip_below(&convex, envelope)
            })
            .collect();
        t
    }

    /// The convex (box-clipped, surface-unclipped) cell of site `i`.
    fn convex_cell(&self, i: usize, frame: &Polygon) -> Polygon {
        let xi = self.sites[i];
        let wi = self.weights[i];
        // Work relative to x_i: bisectors then involve only differences.
        let mut poly = Polygon {
            vertices: frame
                .vertices
                .iter()
                .map(|v| [v[0] - xi[0], v[1] - xi[1]])
                .collect(),
        };
        let (ci, cj) = self.grid.index(xi);
        let mut k = 0;
        loop {
            let more = self.grid.ring(ci, cj, k, |j| {
                let j = j as usize;
                if j == i || poly.is_empty() {
                    return;
                }
                let d = [self.sites[j][0] - xi[0], self.sites[j][1] - xi[1]];
                let c = 0.5 * (d[0] * d[0] + d[1] * d[1] - self.weights[j] + wi);
                poly = poly.clip(d, c);
            });
            if !more || poly.is_empty() {
                break;
            }
            let rho = poly.radius_from([0.0, 0.0]);
            let reach = rho + (rho * rho - wi + self.w_max).max(0.0).sqrt();
            // Sites in rings > k are at least k h away.
            if (k as f64) * self.grid.h >= reach {
                break;
            }
            k += 1;
        }
        Polygon {
            vertices: poly
                .vertices
                .iter()
                .map(|v| [v[0] + xi[0], v[1] + xi[1]])
                .collect(),
        }
    }

    /// The disk whose cell contains `p` (the least power distance), with its distance to p.
    pub fn locate(&self, p: [f64; 2]) -> Option<(usize, f64)> {
        if self.sites.is_empty() {
            return None;
        }
        let (ci, cj) = self.grid.index(p);
        let mut best: Option<(usize, f64)> = None;
        let mut k = 0;
        loop {
            let more = self.grid.ring(ci, cj, k, |j| {
                let j = j as usize;
                let (dx, dz) = (self.sites[j][0] - p[0], self.sites[j][1] - p[1]);
                let pow = dx * dx + dz * dz - self.weights[j];
                if best.is_none_or(|(_, b)| pow < b) {
                    best = Some((j, pow));
                }
            });
            if let Some((_, b)) = best {
                let reach = (k as f64) * self.grid.h;
                if reach * reach - self.w_max > b {
                    break;
                }
            }
            if !more {
                break;
            }
            k += 1;
        }
        best.map(|(j, _)| {
            let s = self.sites[j];
            (j, (s[0] - p[0]).hypot(s[1] - p[1]))
        })
    }

    /// Total area of the cells, m^2.
    pub fn total_area(&self) -> f64 {
        self.cells.iter().map(|c| c.area).sum()
    }
}

/// The part of convex `poly` below the envelope, as convex pieces (one per envelope segment
/// that spans it).
fn clip_below(poly: &Polygon, env: &Envelope) -> Cell {
    if poly.is_empty() {
        return Cell::default();
    }
    let (lo, hi) = poly.x_range();
    let pts = &env.points;
    let mut pieces = Vec::new();
    let start = pts.partition_point(|q| q[0] <= lo).saturating_sub(1);
    for w in pts[start..].windows(2) {
        let (a, b) = (w[0], w[1]);
        if a[0] >= hi {
            break;
        }
        if b[0] <= lo {
            continue;
        }
        // Strip a.x <= x <= b.x, below the line through a and b:
        // (b.x - a.x)(z - a.z) - (b.z - a.z)(x - a.x) <= 0.
        let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
        let q = poly
            .clip([-1.0, 0.0], -a[0])
            .clip([1.0, 0.0], b[0])
            .clip([-ez, ex], ex * a[1] - ez * a[0]);
        if q.area() > 0.0 {
            pieces.push(q);
        }
    }
    let area = pieces.iter().map(Polygon::area).sum();
    let bbox = pieces.iter().flat_map(|q| q.vertices.iter()).fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, v| {
            [
                b[0].min(v[0]),
                b[1].min(v[1]),
                b[2].max(v[0]),
                b[3].max(v[1]),
            ]
        },
    );
    Cell { pieces, area, bbox }
}
