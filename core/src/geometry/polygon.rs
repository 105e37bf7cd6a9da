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
//!   and the work is bounded (each round either cuts an ear or ends).

use crate::math::{cross, dot, length, sub, Vec3};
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

/// Newell's normal of the polygon `pts` (not normalised), summed in corner order from `p_0`.
pub fn newell_normal(points: &[[f64; 3]], pts: &[u32]) -> Vec3 {
    let p0 = points[pts[0] as usize];
    let mut n = [0.0; 3];
    for w in pts[1..].windows(2) {
        let a = sub(points[w[0] as usize], p0);
        let b = sub(points[w[1] as usize], p0);
        let c = cross(a, b);
        n = [n[0] + c[0], n[1] + c[1], n[2] + c[2]];
    }
    n
}

/// True when the polygon is convex by the module's rule (`normal` its Newell normal). Repeated
/// consecutive corners are looked through (the turn is taken between distinct corners).
pub fn is_convex(points: &[[f64; 3]], pts: &[u32], normal: Vec3) -> bool {
    if pts.len() <= 3 {
        return true;
    }
    let at = |i: usize| points[pts[i] as usize];
    let n = pts.len();
    if (0..n).any(|i| at(i) == at((i + 1) % n)) {
        let distinct = distinct_corners(points, pts);
        let ids: Vec<u32> = distinct.iter().map(|&k| pts[k]).collect();
        return ids.len() <= 3 || turns_convex(points, &ids, normal);
    }
    turns_convex(points, pts, normal)
}

/// The module's convexity test on corners no two consecutive of which coincide.
fn turns_convex(points: &[[f64; 3]], pts: &[u32], normal: Vec3) -> bool {
    let n = pts.len();
    let nlen = length(normal);
    let mut total_angle = 0.0;
    for i in 0..n {
        let prev = points[pts[(i + n - 1) % n] as usize];
        let here = points[pts[i] as usize];
        let next = points[pts[(i + 1) % n] as usize];
        let a = sub(here, prev);
        let b = sub(next, here);
        let c = cross(a, b);
        let turn = dot(c, normal);
        if turn < -TURN_EPS * length(a) * length(b) * nlen {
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
fn distinct_corners(points: &[[f64; 3]], pts: &[u32]) -> Vec<usize> {
    let at = |i: usize| points[pts[i] as usize];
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
pub fn triangulate(points: &[[f64; 3]], pts: &[u32], out: &mut Vec<[u32; 3]>) -> PolygonPath {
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

    /// True when no other remaining corner that does not turn positively lies in or on the
    /// triangle (prev, v, next); corners at one of the triangle's own positions are allowed.
    fn is_ear(&self, v: usize) -> bool {
        let (ia, ic) = (self.prev[v], self.next[v]);
        let (a, b, c) = (self.pos[ia], self.pos[v], self.pos[ic]);
        let side = |p: Vec3, q: Vec3, w: Vec3| dot(cross(sub(q, p), sub(w, p)), self.normal);
        let mut w = self.next[ic];
        while w != ia {
            let p = self.pos[w];
            if p != a && p != b && p != c && self.turn(w) <= 0.0 {
                let inside = side(a, b, p) >= 0.0 && side(b, c, p) >= 0.0 && side(c, a, p) >= 0.0;
                if inside {
                    return false;
                }
            }
            w = self.next[w];
        }
        true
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
pub fn ear_clip(points: &[[f64; 3]], pts: &[u32], out: &mut Vec<[u32; 3]>) -> bool {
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
        pos: ids.iter().map(|&i| points[i as usize]).collect(),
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
    // Whether an ear was cut since the heap was last refilled from every remaining corner.
    let mut cut_since_refill = false;
    while ring.remaining > 3 {
        let Some(Reverse(c)) = heap.pop() else {
            if !cut_since_refill {
                return false;
            }
            cut_since_refill = false;
            for v in 0..n {
                if ring.alive[v] {
                    push(&ring, &mut heap, v);
                }
            }
            continue;
        };
        let v = c.corner;
        if !ring.alive[v] || c.stamp != ring.stamp[v] || !ring.is_ear(v) {
            continue;
        }
        out.push([ring.ids[v], ring.ids[ring.next[v]], ring.ids[ring.prev[v]]]);
        let (p, nx) = (ring.prev[v], ring.next[v]);
        ring.remove(v);
        cut_since_refill = true;
        push(&ring, &mut heap, p);
        push(&ring, &mut heap, nx);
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
