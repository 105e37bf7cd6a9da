//! Polygons: a polygon's corner ids and the points in; its triangles out — the course's fan for a
//! convex polygon, ear clipping (as `vtkPolygon` does it) for a concave one.
//!
//! # The rule
//! - The polygon's plane is given by its Newell normal `N = Σ (p_i - p_0) x (p_i+1 - p_0)`
//!   (the sum `vtkPolygon` uses; it points to the side from which the polygon runs
//!   counter-clockwise, whatever its shape).
//! - The *turn* at corner `i` is `t_i = ((p_i - p_i-1) x (p_i+1 - p_i)) · N`. A polygon is
//!   **convex** when no turn is negative beyond rounding (`t_i < -1e-10 |p_i - p_i-1| |p_i+1 - p_i| |N|`),
//!   so collinear and repeated corners are allowed, and (five corners or more) when its turns add
//!   up to one revolution (a pentagram turns the same way at every corner, twice around).
//!   Triangles are never tested; a planar or slightly warped convex quad is convex.
//! - A convex polygon is drawn as the fan `(p0,p1,p2), (p0,p2,p3), ...` — exactly today's order.
//! - Any other polygon is ear-clipped: repeated consecutive corners are dropped, then the ear
//!   with the smallest `perimeter² / area` is cut first (vtkPolygon's default measure), an ear
//!   being a corner that turns positively and whose triangle holds no other remaining corner that
//!   does not (corners at the same place as the triangle's own are allowed, for slit polygons).
//!   Each cut emits `(v, next, previous)` (vtkPolygon's order). Ties go to the lower corner index.
//! - A polygon that cannot be clipped (zero Newell normal, self-intersecting, every remaining
//!   corner blocked) is drawn as the fan after all and counted as a fallback: it never panics
//!   and never loops (each round either cuts an ear or ends).
//!
//! # Cost
//! Only corners that do not turn positively can block an ear; they are kept in a uniform grid
//! over the polygon's plane, so an ear test looks at the few near its triangle: a sun of 40 000
//! corners clips in about 0.1 s. The work is capped at [`WORK_LIMIT`] grid visits; beyond
//! that (a polygon of tens of thousands of corners whose ears are long triangles over a row of
//! collinear corners) the polygon falls back to the fan, in well under a second.

use crate::math::{cross, dot, length, normalize, sub, Vec3};
use crate::storage::Point;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// How a polygon was triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonPath {
    /// Convex (or a triangle): the fan from the first corner.
    Fan,
    /// Concave: ear clipping.
    EarClipped,
    /// Degenerate or self-intersecting: ear clipping failed, the fan was drawn instead.
    FanFallback,
}

/// The relative tolerance below which a negative turn counts as collinear.
const TURN_EPS: f64 = 1e-10;

/// Ear tests' steps after which clipping gives up (the polygon is drawn as the fan and
/// counted): far beyond any polygon of a few thousand corners, so that a hostile polygon of
/// millions of reflex corners cannot take minutes.
pub const WORK_LIMIT: usize = 200_000_000;

/// Newell's normal of the polygon `pts` (not normalised), summed in corner order from `p_0`.
pub fn newell_normal<P: Point>(points: &[P], pts: &[u32]) -> Vec3 {
    let p0 = points[pts[0] as usize].wide();
    let mut n = [0.0; 3];
    for w in pts[1..].windows(2) {
        let a = sub(points[w[0] as usize].wide(), p0);
        let b = sub(points[w[1] as usize].wide(), p0);
        let c = cross(a, b);
        n = [n[0] + c[0], n[1] + c[1], n[2] + c[2]];
    }
    n
}

/// True when the polygon is convex by the module's rule (`normal` its Newell normal). Repeated
/// consecutive corners are looked through (the turn is taken between distinct corners).
pub fn is_convex<P: Point>(points: &[P], pts: &[u32], normal: Vec3) -> bool {
    if pts.len() <= 3 {
        return true;
    }
    let at = |i: usize| points[pts[i] as usize].wide();
    let n = pts.len();
    if (0..n).any(|i| at(i) == at((i + 1) % n)) {
        let distinct = distinct_corners(points, pts);
        let ids: Vec<u32> = distinct.iter().map(|&k| pts[k]).collect();
        return ids.len() <= 3 || turns_convex(points, &ids, normal);
    }
    turns_convex(points, pts, normal)
}

/// The module's convexity test on corners no two consecutive of which coincide.
fn turns_convex<P: Point>(points: &[P], pts: &[u32], normal: Vec3) -> bool {
    let n = pts.len();
    let nlen = length(normal);
    let mut total_angle = 0.0;
    for i in 0..n {
        let prev = points[pts[(i + n - 1) % n] as usize].wide();
        let here = points[pts[i] as usize].wide();
        let next = points[pts[(i + 1) % n] as usize].wide();
        let a = sub(here, prev);
        let b = sub(next, here);
        let c = cross(a, b);
        let turn = dot(c, normal);
        if turn < 0.0 && turn < -TURN_EPS * length(a) * length(b) * nlen {
            return false;
        }
        if n >= 5 && nlen > 0.0 {
            // The signed exterior angle at this corner, about N.
            total_angle += (turn / nlen).atan2(dot(a, b));
        }
    }
    // One revolution is 2π; a star polygon (all turns one way, wound twice) reaches 4π.
    n < 5 || nlen == 0.0 || total_angle < 3.0 * std::f64::consts::PI
}

/// Indices (into `pts`) of the corners left when repeated consecutive ones (the last against
/// the first too) are dropped.
fn distinct_corners<P: Point>(points: &[P], pts: &[u32]) -> Vec<usize> {
    let at = |i: usize| points[pts[i] as usize].wide();
    let mut keep: Vec<usize> = Vec::with_capacity(pts.len());
    for i in 0..pts.len() {
        if keep.last().is_some_and(|&k| at(k) == at(i)) {
            continue;
        }
        keep.push(i);
    }
    while keep.len() > 1 && at(keep[0]) == at(keep[keep.len() - 1]) {
        keep.pop();
    }
    keep
}

/// Triangulates one polygon into `out` by the module's rule and says which path it took.
/// `pts` has at least three corners, all valid indices into `points`.
pub fn triangulate<P: Point>(points: &[P], pts: &[u32], out: &mut Vec<[u32; 3]>) -> PolygonPath {
    if pts.len() == 3 {
        out.push([pts[0], pts[1], pts[2]]);
        return PolygonPath::Fan;
    }
    let normal = newell_normal(points, pts);
    if is_convex(points, pts, normal) {
        if length(normal) == 0.0 {
            fan(pts, out);
            return PolygonPath::FanFallback;
        }
        fan(pts, out);
        return PolygonPath::Fan;
    }
    let start = out.len();
    if ear_clip(points, pts, out) {
        PolygonPath::EarClipped
    } else {
        out.truncate(start);
        fan(pts, out);
        PolygonPath::FanFallback
    }
}

/// The fan `(p0, p_k, p_k+1)`.
pub fn fan(pts: &[u32], out: &mut Vec<[u32; 3]>) {
    let a = pts[0];
    for w in pts[1..].windows(2) {
        out.push([a, w[0], w[1]]);
    }
}

/// The remaining corners of a polygon being clipped: a doubly linked ring over corner indices.
struct Ring<'a> {
    pos: Vec<Vec3>,
    ids: &'a [u32],
    prev: Vec<usize>,
    next: Vec<usize>,
    alive: Vec<bool>,
    /// Bumped whenever a corner's neighbours change (stale heap entries are skipped).
    stamp: Vec<u32>,
    remaining: usize,
    normal: Vec3,
}

impl Ring<'_> {
    /// Twice the area of the triangle (prev, v, next) along the normal (negative: reflex).
    fn turn(&self, v: usize) -> f64 {
        let (a, b, c) = (self.pos[self.prev[v]], self.pos[v], self.pos[self.next[v]]);
        dot(cross(sub(b, a), sub(c, b)), self.normal)
    }

    /// vtkPolygon's measure `perimeter² / area` for a positively turning corner, else `None`.
    fn measure(&self, v: usize) -> Option<f64> {
        let area = self.turn(v);
        if area.is_nan() || area <= 0.0 {
            return None;
        }
        let (a, b, c) = (self.pos[self.prev[v]], self.pos[v], self.pos[self.next[v]]);
        let perimeter = length(sub(b, a)) + length(sub(c, b)) + length(sub(a, c));
        let m = perimeter * perimeter / area;
        m.is_finite().then_some(m)
    }

    fn remove(&mut self, v: usize) {
        let (p, n) = (self.prev[v], self.next[v]);
        self.next[p] = n;
        self.prev[n] = p;
        self.alive[v] = false;
        self.remaining -= 1;
        self.stamp[p] += 1;
        self.stamp[n] += 1;
    }
}

/// The corners that can block an ear — every remaining corner that does not turn positively
/// (a cut changes the turns of its two neighbours only, so they are the only ones that can
/// join) — in a uniform grid over the polygon's plane, so that an ear test looks only at the
/// few near its triangle.
struct Blockers {
    /// Each corner's coordinates in the plane (along an orthonormal basis perpendicular to N).
    uv: Vec<[f64; 2]>,
    lo: [f64; 2],
    /// Grid cells along each axis, and the inverse of a cell's size along each axis.
    g: [usize; 2],
    inv: [f64; 2],
    cells: Vec<Vec<usize>>,
    member: Vec<bool>,
    /// Cells and entries visited, for the work limit.
    visited: usize,
}

impl Blockers {
    fn new(ring: &Ring) -> Blockers {
        let n = ring.pos.len();
        let nn = normalize(ring.normal);
        // The coordinate axis least aligned with N, to build the basis from.
        let axis = (0..3)
            .min_by(|&a, &b| nn[a].abs().total_cmp(&nn[b].abs()))
            .unwrap_or(0);
        let mut e = [0.0; 3];
        e[axis] = 1.0;
        let u = normalize(cross(nn, e));
        let v = cross(nn, u);
        let o = ring.pos[0];
        let uv: Vec<[f64; 2]> = ring
            .pos
            .iter()
            .map(|&p| {
                let d = sub(p, o);
                [dot(d, u), dot(d, v)]
            })
            .collect();
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for q in &uv {
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let members: Vec<usize> = (0..n).filter(|&w| ring.turn(w) <= 0.0).collect();
        // About one blocker per cell, cells about square: a long thin polygon gets a long
        // thin grid.
        let extent = [0, 1].map(|k| {
            let e = hi[k] - lo[k];
            if e > 0.0 && e.is_finite() {
                e
            } else {
                0.0
            }
        });
        let target = members.len().clamp(1, 1 << 18) as f64;
        let g = if extent[0] > 0.0 && extent[1] > 0.0 {
            let side = (extent[0] * extent[1] / target).sqrt();
            [0, 1].map(|k| ((extent[k] / side).ceil() as usize).clamp(1, 1 << 18))
        } else {
            // Degenerate plane (all corners on a line): one row of cells along the line.
            [0, 1].map(|k| if extent[k] > 0.0 { target as usize } else { 1 })
        };
        // Keep the grid within about 4 cells per blocker.
        let g = if g[0].saturating_mul(g[1]) > 4 * target as usize + 4 {
            [
                g[0].min(2 * target as usize + 2),
                g[1].min(2 * target as usize + 2),
            ]
        } else {
            g
        };
        let g = if g[0].saturating_mul(g[1]) > 4 * target as usize + 4 {
            [1, 1]
        } else {
            g
        };
        let inv = [0, 1].map(|k| {
            if extent[k] > 0.0 {
                g[k] as f64 / extent[k]
            } else {
                0.0
            }
        });
        let mut b = Blockers {
            uv,
            lo,
            g,
            inv,
            cells: vec![Vec::new(); g[0] * g[1]],
            member: vec![false; n],
            visited: 0,
        };
        for w in members {
            b.insert(w);
        }
        b
    }

    /// The grid cell of a plane coordinate (clamped to the grid).
    fn cell_of(&self, q: [f64; 2]) -> [usize; 2] {
        [0, 1].map(|k| {
            let c = (q[k] - self.lo[k]) * self.inv[k];
            if c.is_finite() && c > 0.0 {
                (c as usize).min(self.g[k] - 1)
            } else {
                0
            }
        })
    }

    fn insert(&mut self, w: usize) {
        if self.member[w] {
            return;
        }
        self.member[w] = true;
        let [i, j] = self.cell_of(self.uv[w]);
        self.cells[j * self.g[0] + i].push(w);
    }

    /// True when no blocker lies in or on the triangle (prev, v, next) of `v` (corners at one
    /// of the triangle's own positions are allowed). Blockers found cut or turning positively
    /// leave the grid on the way.
    fn is_ear(&mut self, ring: &Ring, v: usize) -> bool {
        let (ia, ic) = (ring.prev[v], ring.next[v]);
        let (a, b, c) = (ring.pos[ia], ring.pos[v], ring.pos[ic]);
        let side = |p: Vec3, q: Vec3, w: Vec3| dot(cross(sub(q, p), sub(w, p)), ring.normal);
        // The triangle's box in the plane, widened a little against rounding.
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for k in [ia, v, ic] {
            for d in 0..2 {
                lo[d] = lo[d].min(self.uv[k][d]);
                hi[d] = hi[d].max(self.uv[k][d]);
            }
        }
        let pad = [0, 1].map(|d| (hi[d] - lo[d]) * 1e-9 + 1e-300);
        let c0 = self.cell_of([lo[0] - pad[0], lo[1] - pad[1]]);
        let c1 = self.cell_of([hi[0] + pad[0], hi[1] + pad[1]]);
        for j in c0[1]..=c1[1] {
            for i in c0[0]..=c1[0] {
                self.visited += 1;
                let cell = &mut self.cells[j * self.g[0] + i];
                let mut k = 0;
                while k < cell.len() {
                    let w = cell[k];
                    self.visited += 1;
                    if !ring.alive[w] || ring.turn(w) > 0.0 {
                        self.member[w] = false;
                        cell.swap_remove(k);
                        continue;
                    }
                    k += 1;
                    if w == ia || w == v || w == ic {
                        continue;
                    }
                    let p = ring.pos[w];
                    if p != a
                        && p != b
                        && p != c
                        && side(a, b, p) >= 0.0
                        && side(b, c, p) >= 0.0
                        && side(c, a, p) >= 0.0
                    {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// A heap entry: smallest measure first, then lowest corner index.
#[derive(PartialEq)]
struct Candidate {
    measure: f64,
    corner: usize,
    stamp: u32,
}

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.measure
            .total_cmp(&other.measure)
            .then(self.corner.cmp(&other.corner))
    }
}

/// Ear clipping by the module's rule; false (with `out` partly written) when it gets stuck.
pub fn ear_clip<P: Point>(points: &[P], pts: &[u32], out: &mut Vec<[u32; 3]>) -> bool {
    let keep = distinct_corners(points, pts);
    let n = keep.len();
    if n < 3 {
        return false;
    }
    let ids: Vec<u32> = keep.iter().map(|&k| pts[k]).collect();
    let normal = newell_normal(points, &ids);
    if length(normal) == 0.0 || !length(normal).is_finite() {
        return false;
    }
    let mut ring = Ring {
        pos: ids.iter().map(|&i| points[i as usize].wide()).collect(),
        ids: &ids,
        prev: (0..n).map(|i| (i + n - 1) % n).collect(),
        next: (0..n).map(|i| (i + 1) % n).collect(),
        alive: vec![true; n],
        stamp: vec![0; n],
        remaining: n,
        normal,
    };
    let mut heap: BinaryHeap<Reverse<Candidate>> = BinaryHeap::new();
    let push = |ring: &Ring, heap: &mut BinaryHeap<Reverse<Candidate>>, v: usize| {
        if let Some(measure) = ring.measure(v) {
            heap.push(Reverse(Candidate {
                measure,
                corner: v,
                stamp: ring.stamp[v],
            }));
        }
    };
    for v in 0..n {
        push(&ring, &mut heap, v);
    }
    let mut blockers = Blockers::new(&ring);
    // Whether an ear was cut since the heap was last refilled from every remaining corner.
    let mut cut_since_refill = false;
    let mut refill_work = 0usize;
    while ring.remaining > 3 {
        if blockers.visited + refill_work > WORK_LIMIT {
            return false;
        }
        let Some(Reverse(c)) = heap.pop() else {
            if !cut_since_refill {
                return false;
            }
            cut_since_refill = false;
            refill_work += n;
            for v in 0..n {
                if ring.alive[v] {
                    push(&ring, &mut heap, v);
                }
            }
            continue;
        };
        let v = c.corner;
        if !ring.alive[v] || c.stamp != ring.stamp[v] || !blockers.is_ear(&ring, v) {
            continue;
        }
        out.push([ring.ids[v], ring.ids[ring.next[v]], ring.ids[ring.prev[v]]]);
        let (p, nx) = (ring.prev[v], ring.next[v]);
        ring.remove(v);
        cut_since_refill = true;
        push(&ring, &mut heap, p);
        push(&ring, &mut heap, nx);
        for w in [p, nx] {
            if ring.turn(w) <= 0.0 {
                blockers.insert(w);
            }
        }
    }
    // The last triangle: its best-measured corner (any corner if all three are degenerate).
    let v = (0..n)
        .filter(|&v| ring.alive[v])
        .min_by(|&a, &b| {
            let ma = ring.measure(a).unwrap_or(f64::INFINITY);
            let mb = ring.measure(b).unwrap_or(f64::INFINITY);
            ma.total_cmp(&mb).then(a.cmp(&b))
        })
        .unwrap_or(0);
    out.push([ring.ids[v], ring.ids[ring.next[v]], ring.ids[ring.prev[v]]]);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts2(xy: &[(f64, f64)]) -> Vec<[f64; 3]> {
        xy.iter().map(|&(x, y)| [x, y, 0.0]).collect()
    }

    /// Twice the signed area of a triangle in the xy plane.
    fn area2(p: &[[f64; 3]], t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| p[i as usize]);
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }

    #[test]
    fn squares_and_triangles_take_the_fan() {
        let p = pts2(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        let mut out = Vec::new();
        assert_eq!(triangulate(&p, &[0, 1, 2, 3], &mut out), PolygonPath::Fan);
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3]]);
        // Clockwise too (the normal flips with the polygon).
        out.clear();
        assert_eq!(triangulate(&p, &[3, 2, 1, 0], &mut out), PolygonPath::Fan);
        assert_eq!(out, vec![[3, 2, 1], [3, 1, 0]]);
        // A collinear corner (a rectangle with a midpoint) is still convex.
        let p = pts2(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]);
        out.clear();
        assert_eq!(
            triangulate(&p, &[0, 1, 2, 3, 4], &mut out),
            PolygonPath::Fan
        );
    }

    /// The pentagon (0,0) (4,0) (4,4) (2,1) (0,4) (counter-clockwise, area 10); corner 3, (2,1),
    /// is reflex. Hand-worked: the measures perimeter² / area2 of the convex corners are
    /// 0: (0,4)(0,0)(4,0): (8 + √32)² / 16 ≈ 11.657; 1: (0,0)(4,0)(4,4): the same;
    /// 2: (4,0)(4,4)(2,1): (4 + √13 + √5)² / 8 ≈ 12.108; 4: (2,1)(0,4)(0,0): the same.
    /// Corner 0 (tie, lower index) holds (2,1) in its triangle (below x + y = 4): no ear.
    /// Corner 1's triangle holds (2,1) too (below y = x): no ear. Corner 2 (tie with 4, lower
    /// index): its triangle's only reflex corner is its own: cut (2, 3, 1). Corner 3 now turns
    /// negatively ((4,0) (2,1) (0,4)) and corner 1 gets measure (4 + 2√5)² / 4 ≈ 17.94, so
    /// corner 4 is next: cut (4, 0, 3). The last triangle is 0, 1, 3.
    #[test]
    fn concave_pentagon_ear_order() {
        let p = pts2(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 1.0), (0.0, 4.0)]);
        let mut out = Vec::new();
        assert_eq!(
            triangulate(&p, &[0, 1, 2, 3, 4], &mut out),
            PolygonPath::EarClipped
        );
        assert_eq!(out.len(), 3);
        assert_eq!(out[0], [2, 3, 1]);
        assert_eq!(out[1], [4, 0, 3]);
        let mut last = out[2];
        last.sort();
        assert_eq!(last, [0, 1, 3]);
        // Every triangle turns like the polygon and their areas add up to the polygon's.
        assert!(out.iter().all(|&t| area2(&p, t) > 0.0));
        assert_eq!(out.iter().map(|&t| area2(&p, t)).sum::<f64>(), 20.0);
    }

    #[test]
    fn l_shape_and_star_cover_their_area() {
        // An L: area 3.
        let p = pts2(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]);
        let ids: Vec<u32> = (0..6).collect();
        let mut out = Vec::new();
        // Start the L at its reflex corner's neighbour so that the fan would spill outside.
        let rotated: Vec<u32> = vec![2, 3, 4, 5, 0, 1];
        assert_eq!(triangulate(&p, &rotated, &mut out), PolygonPath::EarClipped);
        assert_eq!(out.len(), 4);
        assert!(out.iter().all(|&t| area2(&p, t) > 0.0));
        assert_eq!(out.iter().map(|&t| area2(&p, t)).sum::<f64>(), 6.0);
        out.clear();
        assert_eq!(triangulate(&p, &ids, &mut out), PolygonPath::EarClipped);
        // A five-pointed star (10 corners).
        let mut xy = Vec::new();
        for k in 0..10 {
            let r = if k % 2 == 0 { 2.0 } else { 0.8 };
            let a = std::f64::consts::PI * (0.5 + k as f64 / 5.0);
            xy.push((r * a.cos(), r * a.sin()));
        }
        let p = pts2(&xy);
        let ids: Vec<u32> = (0..10).collect();
        out.clear();
        assert_eq!(triangulate(&p, &ids, &mut out), PolygonPath::EarClipped);
        assert_eq!(out.len(), 8);
        assert!(out.iter().all(|&t| area2(&p, t) > 0.0));
        let shoelace: f64 = (0..10)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % 10]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        let total: f64 = out.iter().map(|&t| area2(&p, t)).sum();
        assert!((total - shoelace).abs() < 1e-12, "{total} vs {shoelace}");
    }

    #[test]
    fn degenerate_polygons_fall_back_without_hanging() {
        let mut out = Vec::new();
        // All corners on a line.
        let p = pts2(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]);
        assert_eq!(
            triangulate(&p, &[0, 1, 2, 3], &mut out),
            PolygonPath::FanFallback
        );
        assert_eq!(out.len(), 2);
        // A bow tie (self-intersecting, zero Newell normal).
        let p = pts2(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        out.clear();
        assert_eq!(
            triangulate(&p, &[0, 1, 2, 3], &mut out),
            PolygonPath::FanFallback
        );
        assert_eq!(out.len(), 2);
        // A pentagram: every turn the same way, twice around.
        let mut xy = Vec::new();
        for k in 0..5 {
            let a = std::f64::consts::PI * (0.5 + 4.0 * k as f64 / 5.0);
            xy.push((a.cos(), a.sin()));
        }
        let p = pts2(&xy);
        out.clear();
        let path = triangulate(&p, &[0, 1, 2, 3, 4], &mut out);
        assert_ne!(path, PolygonPath::Fan);
        assert_eq!(out.len(), 3);
        // Every corner at one point; NaN corners.
        let p = vec![[1.0, 1.0, 1.0]; 5];
        out.clear();
        assert_eq!(
            triangulate(&p, &[0, 1, 2, 3, 4], &mut out),
            PolygonPath::FanFallback
        );
        let p = vec![[f64::NAN; 3]; 5];
        out.clear();
        triangulate(&p, &[0, 1, 2, 3, 4], &mut out);
        assert_eq!(out.len(), 3);
    }

    /// A comb of `teeth` teeth (4 teeth + 2 corners, half the teeth's corners reflex).
    fn comb(teeth: usize) -> Vec<[f64; 3]> {
        let w = 2.0 * teeth as f64;
        let mut xy = vec![(0.0, 0.0), (w, 0.0)];
        for t in (0..teeth).rev() {
            let x = 2.0 * t as f64;
            xy.extend([(x + 2.0, 2.0), (x + 1.0, 2.0), (x + 1.0, 1.0), (x, 1.0)]);
        }
        pts2(&xy)
    }

    /// Large concave polygons: a comb of 2 000 teeth and a sun of 20 000 rays are clipped,
    /// covering their area; a comb of 20 000 teeth (its clipping fans long triangles over a
    /// row of 40 000 collinear corners) stays within the work limit, either way.
    #[test]
    fn large_polygons_are_clipped_in_bounded_time() {
        let teeth = 2000;
        let p = comb(teeth);
        let ids: Vec<u32> = (0..p.len() as u32).collect();
        let mut out = Vec::new();
        assert_eq!(triangulate(&p, &ids, &mut out), PolygonPath::EarClipped);
        assert_eq!(out.len(), p.len() - 2);
        // Area: the base strip 2·teeth·1 plus teeth squares of 1: 3·teeth (area2: twice).
        let total: f64 = out.iter().map(|&t| area2(&p, t)).sum();
        assert_eq!(total, 2.0 * 3.0 * teeth as f64);

        let rays = 20_000;
        let mut xy = Vec::new();
        for k in 0..2 * rays {
            let r = if k % 2 == 0 { 2.0 } else { 1.0 };
            let a = std::f64::consts::PI * k as f64 / rays as f64;
            xy.push((r * a.cos(), r * a.sin()));
        }
        let p = pts2(&xy);
        let ids: Vec<u32> = (0..p.len() as u32).collect();
        out.clear();
        let t0 = std::time::Instant::now();
        assert_eq!(triangulate(&p, &ids, &mut out), PolygonPath::EarClipped);
        println!("sun of {} corners: {:?}", p.len(), t0.elapsed());
        assert_eq!(out.len(), p.len() - 2);
        assert!(out.iter().all(|&t| area2(&p, t) > 0.0));

        let p = comb(20_000);
        let ids: Vec<u32> = (0..p.len() as u32).collect();
        out.clear();
        let t0 = std::time::Instant::now();
        let path = triangulate(&p, &ids, &mut out);
        println!(
            "comb of {} corners: {path:?} in {:?}",
            p.len(),
            t0.elapsed()
        );
        assert_eq!(out.len(), p.len() - 2);
    }

    #[test]
    fn repeated_corners_are_dropped_before_clipping() {
        // The L with its reflex corner given twice.
        let p = pts2(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]);
        let mut out = Vec::new();
        let path = triangulate(&p, &[2, 3, 3, 4, 5, 0, 1, 1], &mut out);
        assert_eq!(path, PolygonPath::EarClipped);
        assert_eq!(out.len(), 4);
        assert_eq!(out.iter().map(|&t| area2(&p, t)).sum::<f64>(), 6.0);
    }
}
