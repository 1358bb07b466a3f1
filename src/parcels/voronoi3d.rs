//! Radical (Laguerre) Voronoi tessellation in 3D for the local solid fraction of
//! polydisperse spheres (docs/physics.md §3.2), clipped by walls and periodic across
//! periodic axes: the 3D counterpart of [`super::voronoi`].
//!
//! Each cell is a convex polyhedron: a box around the sphere (cut by the walls) clipped by
//! the radical plane of every sphere that can reach it. The box grows on the sides the
//! cell still touches, so a cell at a free surface (the column's upstream face) extends to
//! the wall as the tessellation says, at the cost of that surface only.

use rayon::prelude::*;

use super::boundary::Domain;
use super::cell_list::{CHUNK, CellGrid};

/// A convex polyhedron as its faces, each a polygon whose vertices run counter-clockwise
/// seen from outside: face f is `points[starts[f]..starts[f + 1]]`.
#[derive(Clone, Debug, Default)]
struct Polyhedron {
    points: Vec<[f64; 3]>,
    starts: Vec<usize>,
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The point where segment a–b crosses the plane, from the sides `sa`, `sb` of its ends
/// (opposite signs), computed from the end inside (`s ≤ 0`) so that the two faces sharing
/// the edge get the same bits.
fn crossing(a: &[f64; 3], sa: f64, b: &[f64; 3], sb: f64) -> [f64; 3] {
    let (from, to, s_from, s_to) = if sa <= 0.0 {
        (a, b, sa, sb)
    } else {
        (b, a, sb, sa)
    };
    let t = s_from / (s_from - s_to);
    std::array::from_fn(|k| from[k] + t * (to[k] - from[k]))
}

impl Polyhedron {
    /// The box [lo, hi].
    fn cuboid(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.points.clear();
        self.starts.clear();
        self.starts.push(0);
        for k in 0..3 {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            for (at, upper) in [(lo[k], false), (hi[k], true)] {
                // counter-clockwise in (a, b) seen from +k; reversed on the lower face
                let mut corners = [
                    (lo[a], lo[b]),
                    (hi[a], lo[b]),
                    (hi[a], hi[b]),
                    (lo[a], hi[b]),
                ];
                if !upper {
                    corners.reverse();
                }
                for (u, v) in corners {
                    let mut p = [0.0; 3];
                    (p[k], p[a], p[b]) = (at, u, v);
                    self.points.push(p);
                }
                self.starts.push(self.points.len());
            }
        }
    }

    /// Clips to the half-space y·q ≤ c (Sutherland-Hodgman on every face, then the new
    /// face on the plane from the points where faces leave the half-space). `out` and
    /// `cap` are scratch buffers.
    fn clip(&mut self, q: &[f64; 3], c: f64, out: &mut Polyhedron, cap: &mut Vec<[f64; 3]>) {
        let side = |v: &[f64; 3]| dot(v, q) - c;
        if self.points.iter().all(|v| side(v) <= 0.0) {
            return;
        }
        out.points.clear();
        out.starts.clear();
        out.starts.push(0);
        cap.clear();
        for f in 0..self.starts.len() - 1 {
            let face = &self.points[self.starts[f]..self.starts[f + 1]];
            let first = out.points.len();
            for k in 0..face.len() {
                let (a, b) = (&face[k], &face[(k + 1) % face.len()]);
                let (sa, sb) = (side(a), side(b));
                if sa <= 0.0 {
                    out.points.push(*a);
                }
                if (sa <= 0.0) != (sb <= 0.0) {
                    let p = crossing(a, sa, b, sb);
                    out.points.push(p);
                    if sa <= 0.0 {
                        cap.push(p);
                    }
                }
            }
            if out.points.len() - first >= 3 {
                out.starts.push(out.points.len());
            } else {
                out.points.truncate(first);
            }
        }
        if cap.len() >= 3 {
            order_counter_clockwise(cap, q);
            out.points.extend_from_slice(cap);
            out.starts.push(out.points.len());
        }
        std::mem::swap(self, out);
    }

    /// Volume by the divergence theorem: Σ over faces of the fan tetrahedra on the origin.
    fn volume(&self) -> f64 {
        let mut six = 0.0;
        for f in 0..self.starts.len() - 1 {
            let face = &self.points[self.starts[f]..self.starts[f + 1]];
            for k in 1..face.len() - 1 {
                six += dot(&face[0], &cross(&face[k], &face[k + 1]));
            }
        }
        six / 6.0
    }

    /// Bounding box of the vertices.
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Largest distance of a vertex from the origin.
    fn radius(&self) -> f64 {
        self.points
            .iter()
            .map(|p| dot(p, p))
            .fold(0.0, f64::max)
            .sqrt()
    }
}

/// Orders the points of a convex polygon on a plane of normal `q` counter-clockwise seen
/// from the side `q` points to.
fn order_counter_clockwise(points: &mut [[f64; 3]], q: &[f64; 3]) {
    let n = points.len() as f64;
    let centre: [f64; 3] = std::array::from_fn(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
    // e1 ⊥ q from the axis q leans on least, e2 = q × e1: (e1, e2, q) right-handed
    let least = (0..3)
        .min_by(|&a, &b| q[a].abs().total_cmp(&q[b].abs()))
        .unwrap_or(0);
    let mut axis = [0.0; 3];
    axis[least] = 1.0;
    let e1 = cross(q, &axis);
    let e2 = cross(q, &e1);
    let angle = |p: &[f64; 3]| {
        let d: [f64; 3] = std::array::from_fn(|k| p[k] - centre[k]);
        dot(&d, &e2).atan2(dot(&d, &e1))
    };
    points.sort_unstable_by(|a, b| angle(a).total_cmp(&angle(b)));
}

/// What every cell of one tessellation reads.
struct Tessellation<'a> {
    positions: &'a [[f64; 3]],
    diameters: &'a [f64],
    domain: &'a Domain<3>,
    grid: CellGrid<3>,
    start: Vec<u32>,
    order: Vec<u32>,
    r_max: f64,
}

/// Per-worker buffers.
#[derive(Default)]
struct Scratch {
    cell: Polyhedron,
    out: Polyhedron,
    cap: Vec<[f64; 3]>,
    /// Candidates: (|q|², q, c) of the radical half-space y·q ≤ c.
    candidates: Vec<(f64, [f64; 3], f64)>,
}

/// Laguerre cell volume of each sphere (m³), in input order. Points x belong to the
/// sphere with the smallest power |x − x_i|² − r_i²; the volumes sum to the box volume.
pub fn laguerre_volumes(positions: &[[f64; 3]], diameters: &[f64], domain: &Domain<3>) -> Vec<f64> {
    let r_max = 0.5 * diameters.iter().fold(0.0f64, |a, &d| a.max(d));
    let grid = CellGrid::new(
        domain,
        (2.0 * r_max).max(f64::MIN_POSITIVE),
        4 * positions.len() + 64,
    );
    let (start, order) = grid.sort(positions);
    let tessellation = Tessellation {
        positions,
        diameters,
        domain,
        grid,
        start,
        order,
        r_max,
    };
    let mut volumes = vec![0.0; positions.len()];
    volumes
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(chunk, out)| {
            let mut scratch = Scratch::default();
            for (offset, volume) in out.iter_mut().enumerate() {
                *volume = tessellation.cell_volume(chunk * CHUNK + offset, &mut scratch);
            }
        });
    volumes
}

impl Tessellation<'_> {
    /// The volume of sphere i's cell. The start box [lo, hi] (relative to x_i) is cut by
    /// the walls; every sphere that can reach the box is a candidate; the cell is final
    /// when it touches no side of the box that is not a wall, otherwise those sides move
    /// out twice as far and the cell is built again.
    fn cell_volume(&self, i: usize, scratch: &mut Scratch) -> f64 {
        let xi = self.positions[i];
        let d = &self.domain;
        let half = 2.0 * self.r_max;
        let mut lo = [-half; 3];
        let mut hi = [half; 3];
        loop {
            // the walls bound the box on closed axes
            let wall_lo: [bool; 3] =
                std::array::from_fn(|k| !d.periodic[k] && lo[k] <= d.low[k] - xi[k]);
            let wall_hi: [bool; 3] =
                std::array::from_fn(|k| !d.periodic[k] && hi[k] >= d.high[k] - xi[k]);
            for k in 0..3 {
                if wall_lo[k] {
                    lo[k] = (d.low[k] - xi[k]).min(0.0);
                }
                if wall_hi[k] {
                    hi[k] = (d.high[k] - xi[k]).max(0.0);
                }
            }
            self.build(i, lo, hi, scratch);
            let (blo, bhi) = scratch.cell.bounds();
            let mut grown = false;
            for k in 0..3 {
                let touch = 1e-12 * (hi[k] - lo[k]);
                if !wall_lo[k] && blo[k] <= lo[k] + touch {
                    lo[k] *= 2.0;
                    grown = true;
                }
                if !wall_hi[k] && bhi[k] >= hi[k] - touch {
                    hi[k] *= 2.0;
                    grown = true;
                }
            }
            if !grown {
                return scratch.cell.volume();
            }
        }
    }

    /// Sphere i's cell within the box [lo, hi] around x_i into `scratch.cell`.
    ///
    /// A sphere j at q = x_j − x_i cuts the box only if |q|² − 2 y·q < r_j² − r_i² at some
    /// point y of it, i.e. with y·q at its largest over the box (the support function h(q)):
    /// those are the candidates. Each lies in q_k ∈ [lo_k − √(lo_k² + R_k), hi_k + √(hi_k² +
    /// R_k)], R_k = r_max² + Σ_{m≠k} max(lo_m², hi_m²), the range of grid cells visited.
    /// Candidates are clipped nearest first and
    /// the loop stops once |q| ≥ ρ + √(ρ² + r_max²) (ρ the cell's farthest vertex), beyond
    /// which no sphere reaches the cell.
    fn build(&self, i: usize, lo: [f64; 3], hi: [f64; 3], scratch: &mut Scratch) {
        let xi = self.positions[i];
        let ri = 0.5 * self.diameters[i];
        let r2 = self.r_max * self.r_max;
        let extent: [f64; 3] = std::array::from_fn(|k| lo[k].abs().max(hi[k].abs()).powi(2));
        let total: f64 = extent.iter().sum();
        let (q_lo, q_hi): ([f64; 3], [f64; 3]) = (
            std::array::from_fn(|k| lo[k] - (lo[k] * lo[k] + r2 + total - extent[k]).sqrt()),
            std::array::from_fn(|k| hi[k] + (hi[k] * hi[k] + r2 + total - extent[k]).sqrt()),
        );
        let g = &self.grid;
        let c_lo = std::array::from_fn(|k| g.cell_coordinate(k, xi[k] + q_lo[k]));
        let c_hi = std::array::from_fn(|k| g.cell_coordinate(k, xi[k] + q_hi[k]));
        let candidates = &mut scratch.candidates;
        candidates.clear();
        g.for_each_cell_in(c_lo, c_hi, |cell, shift| {
            for &j in &self.order[self.start[cell] as usize..self.start[cell + 1] as usize] {
                let j = j as usize;
                let q: [f64; 3] = std::array::from_fn(|k| self.positions[j][k] + shift[k] - xi[k]);
                let q2 = dot(&q, &q);
                let rj = 0.5 * self.diameters[j];
                // the box's support function: max over the box of y·q
                let support: f64 = (0..3).map(|k| (lo[k] * q[k]).max(hi[k] * q[k])).sum();
                if q2 > 0.0 && q2 - 2.0 * support < rj * rj - ri * ri {
                    candidates.push((q2, q, 0.5 * (q2 + ri * ri - rj * rj)));
                }
            }
        });
        candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        scratch.cell.cuboid(lo, hi);
        let mut rho = scratch.cell.radius();
        for (q2, q, c) in candidates.iter() {
            if q2.sqrt() >= rho + (rho * rho + r2).sqrt() {
                break;
            }
            // the plane lies beyond the cell's bounding sphere: nothing to cut
            if *c >= rho * q2.sqrt() {
                continue;
            }
            scratch.cell.clip(q, *c, &mut scratch.out, &mut scratch.cap);
            rho = scratch.cell.radius();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube clipped by x + y + z ≤ 1.5 keeps half its volume (the plane through the
    /// centre), and the cut face is a regular hexagon.
    #[test]
    fn a_cube_cut_through_its_centre_keeps_half() {
        let mut cell = Polyhedron::default();
        cell.cuboid([-0.5; 3], [0.5; 3]);
        assert!((cell.volume() - 1.0).abs() < 1e-15);
        let (mut out, mut cap) = (Polyhedron::default(), Vec::new());
        cell.clip(&[1.0, 1.0, 1.0], 0.0, &mut out, &mut cap);
        assert!((cell.volume() - 0.5).abs() < 1e-15, "{}", cell.volume());
        assert_eq!(cap.len(), 6);
        // a corner cut: the tetrahedron x + y + z > 1 (relative to the corner) of volume 1/6
        cell.cuboid([0.0; 3], [1.0; 3]);
        cell.clip(&[-1.0, -1.0, -1.0], -1.0, &mut out, &mut cap);
        assert!((cell.volume() - (1.0 - 1.0 / 6.0)).abs() < 1e-15);
    }
}
