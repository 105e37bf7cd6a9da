//! Marching cubes: field samples on a regular grid in, an indexed, welded, watertight triangle mesh out.
//!
//! # Why marching cubes (and which tables)
//! Marching cubes rather than marching tetrahedra: about half the triangles for the same grid,
//! and no bias from the tetrahedral split. [`EDGE_TABLE`] is the standard 256-entry table
//! (bit `e` set when cube edge `e` crosses the surface; it is fully determined by the corner
//! and edge numbering below, which is Lorensen/Bourke's). [`TRI_TABLE`] has the standard layout
//! (up to five triangles per case, `-1` terminated); its entries were derived, not copied, by
//! the rule in the test `tables_match_their_derivation`, which recomputes every entry:
//! - on each cube face, the surface crosses the face as segments that cut off the runs of
//!   inside corners (an ambiguous face, two diagonal inside corners, is resolved by separating
//!   the inside corners). The rule looks at the face's four corners only, so the two cubes
//!   sharing a face always agree on it: the extracted surface has no cracks;
//! - the segments chain into closed loops on the cube's surface, and each loop is triangulated
//!   as a fan from its first point (loops start at their lowest-numbered edge) whose diagonals
//!   all cross the cube's interior. A diagonal joining two points of one face (possible when a
//!   loop passes an ambiguous face twice) could also be chosen by the neighbouring cube, and
//!   that edge would then belong to four triangles; such a fan always exists.
//!
//! # Conventions
//! - Corner `c` of cell `(i, j, k)` is at `(i, j, k) + CORNERS[c]`; edge `e` joins
//!   `EDGES[e][0]` and `EDGES[e][1]`.
//! - A sample is *inside* when its value is `> iso`. Triangles are wound counter-clockwise
//!   seen from outside: `(B - A) x (C - A)` points from inside to outside.
//! - Vertices are created once per crossed grid edge (so shared by all cells around it), at the
//!   linear interpolation `p0 + t (p1 - p0)`, `t = (iso - f0) / (f1 - f0)`, `p0` the edge's
//!   end with the smaller index. If no inside sample touches the grid's boundary the surface
//!   is closed: every undirected edge belongs to exactly two triangles.
//! - Output order is deterministic: slice by slice (z), the crossings of x-edges then y-edges of
//!   each slice (rows in y, then x), then the z-edges up to the next slice; triangles cell by
//!   cell (x fastest, then y, then z) in table order.
//!
//! Memory is two slices of samples and edge indices, so large grids are fine.

/// Cube corners, as offsets from the cell's lowest corner.
pub const CORNERS: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [1, 1, 1],
    [0, 1, 1],
];

/// Cube edges, as pairs of corners.
pub const EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 0],
    [4, 5],
    [5, 6],
    [6, 7],
    [7, 4],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

/// Which edges a case crosses: bit `e` for edge `e` (case bit `c` = corner `c` is inside).
#[rustfmt::skip]
pub const EDGE_TABLE: [u16; 256] = [
    0x000, 0x109, 0x203, 0x30a, 0x406, 0x50f, 0x605, 0x70c, 0x80c, 0x905, 0xa0f, 0xb06, 0xc0a,
    0xd03, 0xe09, 0xf00, 0x190, 0x099, 0x393, 0x29a, 0x596, 0x49f, 0x795, 0x69c, 0x99c, 0x895,
    0xb9f, 0xa96, 0xd9a, 0xc93, 0xf99, 0xe90, 0x230, 0x339, 0x033, 0x13a, 0x636, 0x73f, 0x435,
    0x53c, 0xa3c, 0xb35, 0x83f, 0x936, 0xe3a, 0xf33, 0xc39, 0xd30, 0x3a0, 0x2a9, 0x1a3, 0x0aa,
    0x7a6, 0x6af, 0x5a5, 0x4ac, 0xbac, 0xaa5, 0x9af, 0x8a6, 0xfaa, 0xea3, 0xda9, 0xca0, 0x460,
    0x569, 0x663, 0x76a, 0x066, 0x16f, 0x265, 0x36c, 0xc6c, 0xd65, 0xe6f, 0xf66, 0x86a, 0x963,
    0xa69, 0xb60, 0x5f0, 0x4f9, 0x7f3, 0x6fa, 0x1f6, 0x0ff, 0x3f5, 0x2fc, 0xdfc, 0xcf5, 0xfff,
    0xef6, 0x9fa, 0x8f3, 0xbf9, 0xaf0, 0x650, 0x759, 0x453, 0x55a, 0x256, 0x35f, 0x055, 0x15c,
    0xe5c, 0xf55, 0xc5f, 0xd56, 0xa5a, 0xb53, 0x859, 0x950, 0x7c0, 0x6c9, 0x5c3, 0x4ca, 0x3c6,
    0x2cf, 0x1c5, 0x0cc, 0xfcc, 0xec5, 0xdcf, 0xcc6, 0xbca, 0xac3, 0x9c9, 0x8c0, 0x8c0, 0x9c9,
    0xac3, 0xbca, 0xcc6, 0xdcf, 0xec5, 0xfcc, 0x0cc, 0x1c5, 0x2cf, 0x3c6, 0x4ca, 0x5c3, 0x6c9,
    0x7c0, 0x950, 0x859, 0xb53, 0xa5a, 0xd56, 0xc5f, 0xf55, 0xe5c, 0x15c, 0x055, 0x35f, 0x256,
    0x55a, 0x453, 0x759, 0x650, 0xaf0, 0xbf9, 0x8f3, 0x9fa, 0xef6, 0xfff, 0xcf5, 0xdfc, 0x2fc,
    0x3f5, 0x0ff, 0x1f6, 0x6fa, 0x7f3, 0x4f9, 0x5f0, 0xb60, 0xa69, 0x963, 0x86a, 0xf66, 0xe6f,
    0xd65, 0xc6c, 0x36c, 0x265, 0x16f, 0x066, 0x76a, 0x663, 0x569, 0x460, 0xca0, 0xda9, 0xea3,
    0xfaa, 0x8a6, 0x9af, 0xaa5, 0xbac, 0x4ac, 0x5a5, 0x6af, 0x7a6, 0x0aa, 0x1a3, 0x2a9, 0x3a0,
    0xd30, 0xc39, 0xf33, 0xe3a, 0x936, 0x83f, 0xb35, 0xa3c, 0x53c, 0x435, 0x73f, 0x636, 0x13a,
    0x033, 0x339, 0x230, 0xe90, 0xf99, 0xc93, 0xd9a, 0xa96, 0xb9f, 0x895, 0x99c, 0x69c, 0x795,
    0x49f, 0x596, 0x29a, 0x393, 0x099, 0x190, 0xf00, 0xe09, 0xd03, 0xc0a, 0xb06, 0xa0f, 0x905,
    0x80c, 0x70c, 0x605, 0x50f, 0x406, 0x30a, 0x203, 0x109, 0x000,
];
/// Up to five triangles per case, as edge numbers, `-1` after the last.
#[rustfmt::skip]
pub const TRI_TABLE: [[i8; 16]; 256] = [
    [-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 3, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 10, 2, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 2, 0, 9, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 9, 10, 2, 8, 9, 2, 3, 8, -1, -1, -1, -1, -1, -1, -1],
    [2, 11, 3, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 2, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 11, 3, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 11, 8, 1, 2, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 11, 3, 1, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 10, 11, 0, 1, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 3, 0, 10, 11, 0, 9, 10, -1, -1, -1, -1, -1, -1, -1],
    [8, 10, 11, 8, 9, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [4, 8, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 3, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 9, 1, 7, 4, 1, 3, 7, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 3, 7, 1, 10, 2, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 2, 0, 9, 10, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [2, 9, 10, 2, 4, 9, 2, 7, 4, 2, 3, 7, -1, -1, -1, -1],
    [2, 11, 3, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 11, 7, 0, 2, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 11, 3, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 9, 1, 7, 4, 1, 11, 7, 1, 2, 11, -1, -1, -1, -1],
    [1, 11, 3, 1, 10, 11, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 11, 7, 0, 10, 11, 0, 1, 10, -1, -1, -1, -1],
    [0, 11, 3, 0, 10, 11, 0, 9, 10, 4, 8, 7, -1, -1, -1, -1],
    [4, 11, 7, 4, 10, 11, 4, 9, 10, -1, -1, -1, -1, -1, -1, -1],
    [4, 5, 9, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 1, 0, 4, 5, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 5, 1, 8, 4, 1, 3, 8, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 10, 2, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 2, 0, 5, 10, 0, 4, 5, -1, -1, -1, -1, -1, -1, -1],
    [2, 5, 10, 2, 4, 5, 2, 8, 4, 2, 3, 8, -1, -1, -1, -1],
    [2, 11, 3, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 2, 11, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 1, 0, 4, 5, 2, 11, 3, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 5, 1, 8, 4, 1, 11, 8, 1, 2, 11, -1, -1, -1, -1],
    [1, 11, 3, 1, 10, 11, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 10, 11, 0, 1, 10, 4, 5, 9, -1, -1, -1, -1],
    [0, 11, 3, 0, 10, 11, 0, 5, 10, 0, 4, 5, -1, -1, -1, -1],
    [4, 11, 8, 4, 10, 11, 4, 5, 10, -1, -1, -1, -1, -1, -1, -1],
    [5, 8, 7, 5, 9, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 9, 0, 7, 5, 0, 3, 7, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 1, 0, 7, 5, 0, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [1, 7, 5, 1, 3, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, 5, 8, 7, 5, 9, 8, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 9, 0, 7, 5, 0, 3, 7, 1, 10, 2, -1, -1, -1, -1],
    [0, 10, 2, 0, 5, 10, 0, 7, 5, 0, 8, 7, -1, -1, -1, -1],
    [2, 5, 10, 2, 7, 5, 2, 3, 7, -1, -1, -1, -1, -1, -1, -1],
    [2, 11, 3, 5, 8, 7, 5, 9, 8, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 9, 0, 7, 5, 0, 11, 7, 0, 2, 11, -1, -1, -1, -1],
    [0, 5, 1, 0, 7, 5, 0, 8, 7, 2, 11, 3, -1, -1, -1, -1],
    [1, 7, 5, 1, 11, 7, 1, 2, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 11, 3, 1, 10, 11, 5, 8, 7, 5, 9, 8, -1, -1, -1, -1],
    [0, 5, 9, 0, 7, 5, 0, 11, 7, 0, 10, 11, 0, 1, 10, -1],
    [0, 11, 3, 0, 10, 11, 0, 5, 10, 0, 7, 5, 0, 8, 7, -1],
    [5, 11, 7, 5, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [5, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 3, 8, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [1, 6, 2, 1, 5, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 6, 2, 1, 5, 6, -1, -1, -1, -1, -1, -1, -1],
    [0, 6, 2, 0, 5, 6, 0, 9, 5, -1, -1, -1, -1, -1, -1, -1],
    [2, 5, 6, 2, 9, 5, 2, 8, 9, 2, 3, 8, -1, -1, -1, -1],
    [2, 11, 3, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 2, 11, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 11, 3, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 11, 8, 1, 2, 11, 5, 6, 10, -1, -1, -1, -1],
    [1, 11, 3, 1, 6, 11, 1, 5, 6, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 6, 11, 0, 5, 6, 0, 1, 5, -1, -1, -1, -1],
    [0, 11, 3, 0, 6, 11, 0, 5, 6, 0, 9, 5, -1, -1, -1, -1],
    [5, 8, 9, 5, 11, 8, 5, 6, 11, -1, -1, -1, -1, -1, -1, -1],
    [4, 8, 7, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 3, 7, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 4, 8, 7, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 9, 1, 7, 4, 1, 3, 7, 5, 6, 10, -1, -1, -1, -1],
    [1, 6, 2, 1, 5, 6, 4, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 3, 7, 1, 6, 2, 1, 5, 6, -1, -1, -1, -1],
    [0, 6, 2, 0, 5, 6, 0, 9, 5, 4, 8, 7, -1, -1, -1, -1],
    [2, 5, 6, 2, 9, 5, 2, 4, 9, 2, 7, 4, 2, 3, 7, -1],
    [2, 11, 3, 4, 8, 7, 5, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 4, 0, 11, 7, 0, 2, 11, 5, 6, 10, -1, -1, -1, -1],
    [0, 9, 1, 2, 11, 3, 4, 8, 7, 5, 6, 10, -1, -1, -1, -1],
    [1, 4, 9, 1, 7, 4, 1, 11, 7, 1, 2, 11, 5, 6, 10, -1],
    [1, 11, 3, 1, 6, 11, 1, 5, 6, 4, 8, 7, -1, -1, -1, -1],
    [0, 7, 4, 0, 11, 7, 0, 6, 11, 0, 5, 6, 0, 1, 5, -1],
    [0, 11, 3, 0, 6, 11, 0, 5, 6, 0, 9, 5, 4, 8, 7, -1],
    [11, 5, 6, 11, 9, 5, 11, 4, 9, 11, 7, 4, -1, -1, -1, -1],
    [4, 10, 9, 4, 6, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 4, 10, 9, 4, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 1, 0, 6, 10, 0, 4, 6, -1, -1, -1, -1, -1, -1, -1],
    [1, 6, 10, 1, 4, 6, 1, 8, 4, 1, 3, 8, -1, -1, -1, -1],
    [1, 6, 2, 1, 4, 6, 1, 9, 4, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 6, 2, 1, 4, 6, 1, 9, 4, -1, -1, -1, -1],
    [0, 6, 2, 0, 4, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 4, 6, 2, 8, 4, 2, 3, 8, -1, -1, -1, -1, -1, -1, -1],
    [2, 11, 3, 4, 10, 9, 4, 6, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 8, 0, 2, 11, 4, 10, 9, 4, 6, 10, -1, -1, -1, -1],
    [0, 10, 1, 0, 6, 10, 0, 4, 6, 2, 11, 3, -1, -1, -1, -1],
    [1, 6, 10, 1, 4, 6, 1, 8, 4, 1, 11, 8, 1, 2, 11, -1],
    [1, 11, 3, 1, 6, 11, 1, 4, 6, 1, 9, 4, -1, -1, -1, -1],
    [11, 4, 6, 11, 9, 4, 11, 1, 9, 11, 0, 1, 11, 8, 0, -1],
    [0, 11, 3, 0, 6, 11, 0, 4, 6, -1, -1, -1, -1, -1, -1, -1],
    [4, 11, 8, 4, 6, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [6, 8, 7, 6, 9, 8, 6, 10, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 9, 0, 6, 10, 0, 7, 6, 0, 3, 7, -1, -1, -1, -1],
    [0, 10, 1, 0, 6, 10, 0, 7, 6, 0, 8, 7, -1, -1, -1, -1],
    [1, 6, 10, 1, 7, 6, 1, 3, 7, -1, -1, -1, -1, -1, -1, -1],
    [1, 6, 2, 1, 7, 6, 1, 8, 7, 1, 9, 8, -1, -1, -1, -1],
    [9, 2, 1, 9, 6, 2, 9, 7, 6, 9, 3, 7, 9, 0, 3, -1],
    [0, 6, 2, 0, 7, 6, 0, 8, 7, -1, -1, -1, -1, -1, -1, -1],
    [2, 7, 6, 2, 3, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 11, 3, 6, 8, 7, 6, 9, 8, 6, 10, 9, -1, -1, -1, -1],
    [0, 10, 9, 0, 6, 10, 0, 7, 6, 0, 11, 7, 0, 2, 11, -1],
    [0, 10, 1, 0, 6, 10, 0, 7, 6, 0, 8, 7, 2, 11, 3, -1],
    [1, 6, 10, 1, 7, 6, 1, 11, 7, 1, 2, 11, -1, -1, -1, -1],
    [1, 11, 3, 1, 6, 11, 1, 7, 6, 1, 8, 7, 1, 9, 8, -1],
    [0, 1, 9, 6, 11, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 11, 3, 0, 6, 11, 0, 7, 6, 0, 8, 7, -1, -1, -1, -1],
    [6, 11, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [6, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 3, 8, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 10, 2, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 2, 0, 9, 10, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [2, 9, 10, 2, 8, 9, 2, 3, 8, 6, 7, 11, -1, -1, -1, -1],
    [2, 7, 3, 2, 6, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 8, 0, 6, 7, 0, 2, 6, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 7, 3, 2, 6, 7, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 7, 8, 1, 6, 7, 1, 2, 6, -1, -1, -1, -1],
    [1, 7, 3, 1, 6, 7, 1, 10, 6, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 8, 0, 6, 7, 0, 10, 6, 0, 1, 10, -1, -1, -1, -1],
    [0, 7, 3, 0, 6, 7, 0, 10, 6, 0, 9, 10, -1, -1, -1, -1],
    [6, 9, 10, 6, 8, 9, 6, 7, 8, -1, -1, -1, -1, -1, -1, -1],
    [4, 11, 6, 4, 8, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 6, 4, 0, 11, 6, 0, 3, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 4, 11, 6, 4, 8, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 9, 1, 6, 4, 1, 11, 6, 1, 3, 11, -1, -1, -1, -1],
    [1, 10, 2, 4, 11, 6, 4, 8, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 6, 4, 0, 11, 6, 0, 3, 11, 1, 10, 2, -1, -1, -1, -1],
    [0, 10, 2, 0, 9, 10, 4, 11, 6, 4, 8, 11, -1, -1, -1, -1],
    [9, 6, 4, 9, 11, 6, 9, 3, 11, 9, 2, 3, 9, 10, 2, -1],
    [2, 8, 3, 2, 4, 8, 2, 6, 4, -1, -1, -1, -1, -1, -1, -1],
    [0, 6, 4, 0, 2, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 8, 3, 2, 4, 8, 2, 6, 4, -1, -1, -1, -1],
    [1, 4, 9, 1, 6, 4, 1, 2, 6, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 3, 1, 4, 8, 1, 6, 4, 1, 10, 6, -1, -1, -1, -1],
    [0, 6, 4, 0, 10, 6, 0, 1, 10, -1, -1, -1, -1, -1, -1, -1],
    [3, 4, 8, 3, 6, 4, 3, 10, 6, 3, 9, 10, 3, 0, 9, -1],
    [4, 10, 6, 4, 9, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [4, 5, 9, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 4, 5, 9, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 1, 0, 4, 5, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 4, 5, 1, 8, 4, 1, 3, 8, 6, 7, 11, -1, -1, -1, -1],
    [1, 10, 2, 4, 5, 9, 6, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 10, 2, 4, 5, 9, 6, 7, 11, -1, -1, -1, -1],
    [0, 10, 2, 0, 5, 10, 0, 4, 5, 6, 7, 11, -1, -1, -1, -1],
    [2, 5, 10, 2, 4, 5, 2, 8, 4, 2, 3, 8, 6, 7, 11, -1],
    [2, 7, 3, 2, 6, 7, 4, 5, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 8, 0, 6, 7, 0, 2, 6, 4, 5, 9, -1, -1, -1, -1],
    [0, 5, 1, 0, 4, 5, 2, 7, 3, 2, 6, 7, -1, -1, -1, -1],
    [1, 4, 5, 1, 8, 4, 1, 7, 8, 1, 6, 7, 1, 2, 6, -1],
    [1, 7, 3, 1, 6, 7, 1, 10, 6, 4, 5, 9, -1, -1, -1, -1],
    [0, 7, 8, 0, 6, 7, 0, 10, 6, 0, 1, 10, 4, 5, 9, -1],
    [0, 7, 3, 0, 6, 7, 0, 10, 6, 0, 5, 10, 0, 4, 5, -1],
    [8, 6, 7, 8, 10, 6, 8, 5, 10, 8, 4, 5, -1, -1, -1, -1],
    [5, 11, 6, 5, 8, 11, 5, 9, 8, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 9, 0, 6, 5, 0, 11, 6, 0, 3, 11, -1, -1, -1, -1],
    [0, 5, 1, 0, 6, 5, 0, 11, 6, 0, 8, 11, -1, -1, -1, -1],
    [1, 6, 5, 1, 11, 6, 1, 3, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 10, 2, 5, 11, 6, 5, 8, 11, 5, 9, 8, -1, -1, -1, -1],
    [0, 5, 9, 0, 6, 5, 0, 11, 6, 0, 3, 11, 1, 10, 2, -1],
    [0, 10, 2, 0, 5, 10, 0, 6, 5, 0, 11, 6, 0, 8, 11, -1],
    [5, 11, 6, 5, 3, 11, 5, 2, 3, 5, 10, 2, -1, -1, -1, -1],
    [2, 8, 3, 2, 9, 8, 2, 5, 9, 2, 6, 5, -1, -1, -1, -1],
    [0, 5, 9, 0, 6, 5, 0, 2, 6, -1, -1, -1, -1, -1, -1, -1],
    [5, 2, 6, 5, 3, 2, 5, 8, 3, 5, 0, 8, 5, 1, 0, -1],
    [1, 6, 5, 1, 2, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [3, 9, 8, 3, 5, 9, 3, 6, 5, 3, 10, 6, 3, 1, 10, -1],
    [0, 5, 9, 0, 6, 5, 0, 10, 6, 0, 1, 10, -1, -1, -1, -1],
    [0, 8, 3, 5, 10, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [5, 10, 6, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [5, 11, 10, 5, 7, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 5, 11, 10, 5, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 5, 11, 10, 5, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 9, 1, 3, 8, 5, 11, 10, 5, 7, 11, -1, -1, -1, -1],
    [1, 11, 2, 1, 7, 11, 1, 5, 7, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 1, 11, 2, 1, 7, 11, 1, 5, 7, -1, -1, -1, -1],
    [0, 11, 2, 0, 7, 11, 0, 5, 7, 0, 9, 5, -1, -1, -1, -1],
    [2, 7, 11, 2, 5, 7, 2, 9, 5, 2, 8, 9, 2, 3, 8, -1],
    [2, 7, 3, 2, 5, 7, 2, 10, 5, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 8, 0, 5, 7, 0, 10, 5, 0, 2, 10, -1, -1, -1, -1],
    [0, 9, 1, 2, 7, 3, 2, 5, 7, 2, 10, 5, -1, -1, -1, -1],
    [8, 5, 7, 8, 10, 5, 8, 2, 10, 8, 1, 2, 8, 9, 1, -1],
    [1, 7, 3, 1, 5, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 8, 0, 5, 7, 0, 1, 5, -1, -1, -1, -1, -1, -1, -1],
    [0, 7, 3, 0, 5, 7, 0, 9, 5, -1, -1, -1, -1, -1, -1, -1],
    [5, 8, 9, 5, 7, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [4, 10, 5, 4, 11, 10, 4, 8, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 4, 0, 10, 5, 0, 11, 10, 0, 3, 11, -1, -1, -1, -1],
    [0, 9, 1, 4, 10, 5, 4, 11, 10, 4, 8, 11, -1, -1, -1, -1],
    [4, 10, 5, 4, 11, 10, 4, 3, 11, 4, 1, 3, 4, 9, 1, -1],
    [1, 11, 2, 1, 8, 11, 1, 4, 8, 1, 5, 4, -1, -1, -1, -1],
    [4, 1, 5, 4, 2, 1, 4, 11, 2, 4, 3, 11, 4, 0, 3, -1],
    [2, 8, 11, 2, 4, 8, 2, 5, 4, 2, 9, 5, 2, 0, 9, -1],
    [2, 3, 11, 4, 9, 5, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 8, 3, 2, 4, 8, 2, 5, 4, 2, 10, 5, -1, -1, -1, -1],
    [0, 5, 4, 0, 10, 5, 0, 2, 10, -1, -1, -1, -1, -1, -1, -1],
    [0, 9, 1, 2, 8, 3, 2, 4, 8, 2, 5, 4, 2, 10, 5, -1],
    [4, 10, 5, 4, 2, 10, 4, 1, 2, 4, 9, 1, -1, -1, -1, -1],
    [1, 8, 3, 1, 4, 8, 1, 5, 4, -1, -1, -1, -1, -1, -1, -1],
    [0, 5, 4, 0, 1, 5, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [3, 4, 8, 3, 5, 4, 3, 9, 5, 3, 0, 9, -1, -1, -1, -1],
    [4, 9, 5, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [4, 10, 9, 4, 11, 10, 4, 7, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 3, 8, 4, 10, 9, 4, 11, 10, 4, 7, 11, -1, -1, -1, -1],
    [0, 10, 1, 0, 11, 10, 0, 7, 11, 0, 4, 7, -1, -1, -1, -1],
    [1, 11, 10, 1, 7, 11, 1, 4, 7, 1, 8, 4, 1, 3, 8, -1],
    [1, 11, 2, 1, 7, 11, 1, 4, 7, 1, 9, 4, -1, -1, -1, -1],
    [0, 3, 8, 1, 11, 2, 1, 7, 11, 1, 4, 7, 1, 9, 4, -1],
    [0, 11, 2, 0, 7, 11, 0, 4, 7, -1, -1, -1, -1, -1, -1, -1],
    [2, 7, 11, 2, 4, 7, 2, 8, 4, 2, 3, 8, -1, -1, -1, -1],
    [2, 7, 3, 2, 4, 7, 2, 9, 4, 2, 10, 9, -1, -1, -1, -1],
    [7, 9, 4, 7, 10, 9, 7, 2, 10, 7, 0, 2, 7, 8, 0, -1],
    [10, 3, 2, 10, 7, 3, 10, 4, 7, 10, 0, 4, 10, 1, 0, -1],
    [1, 2, 10, 4, 7, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 7, 3, 1, 4, 7, 1, 9, 4, -1, -1, -1, -1, -1, -1, -1],
    [7, 9, 4, 7, 1, 9, 7, 0, 1, 7, 8, 0, -1, -1, -1, -1],
    [0, 7, 3, 0, 4, 7, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [4, 7, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [8, 10, 9, 8, 11, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 9, 0, 11, 10, 0, 3, 11, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 1, 0, 11, 10, 0, 8, 11, -1, -1, -1, -1, -1, -1, -1],
    [1, 11, 10, 1, 3, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 11, 2, 1, 8, 11, 1, 9, 8, -1, -1, -1, -1, -1, -1, -1],
    [9, 2, 1, 9, 11, 2, 9, 3, 11, 9, 0, 3, -1, -1, -1, -1],
    [0, 11, 2, 0, 8, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 3, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [2, 8, 3, 2, 9, 8, 2, 10, 9, -1, -1, -1, -1, -1, -1, -1],
    [0, 10, 9, 0, 2, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [10, 3, 2, 10, 8, 3, 10, 0, 8, 10, 1, 0, -1, -1, -1, -1],
    [1, 2, 10, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [1, 8, 3, 1, 9, 8, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 1, 9, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [0, 8, 3, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
    [-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
];

/// A regular grid of `res` cells (`res + 1` samples) per axis over `[lo, hi]³`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cells per axis (at least 1 for [`marching_cubes`]).
    pub res: usize,
    /// The lower bound of every axis (the coordinate of sample 0).
    pub lo: f64,
    /// The upper bound of every axis (the coordinate of sample `res`).
    pub hi: f64,
}

impl Grid {
    /// The coordinate of sample `i` on any axis: `lo + (hi - lo) · i / res`.
    #[inline]
    pub fn coord(&self, i: usize) -> f64 {
        self.lo + (self.hi - self.lo) * i as f64 / self.res as f64
    }

    /// `res + 1`.
    #[inline]
    pub fn samples_per_axis(&self) -> usize {
        self.res + 1
    }
}

/// What [`marching_cubes`] returns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Surface {
    /// One vertex per crossed grid edge, at the interpolated crossing, in creation order.
    pub positions: Vec<[f64; 3]>,
    /// Indices into `positions`, counter-clockwise seen from outside, in cell order.
    pub triangles: Vec<[u32; 3]>,
}

const NONE: u32 = u32::MAX;

/// Extracts the surface `field = iso` (see the module docs for every convention).
///
/// `sample(k, out)` fills slice `k`: `out[j (res + 1) + i]` = the field at
/// `(coord(i), coord(j), coord(k))`; it is called once per slice, `k` ascending.
/// `vertex(p, outward)` is called once per created vertex, in index order: `p` its position,
/// `outward` the unit axis direction from its edge's inside end to its outside end (a
/// fallback direction for the caller's normal).
///
/// # Panics
/// If `grid.res == 0` or more than `u32::MAX - 1` vertices are created.
pub fn marching_cubes(
    grid: Grid,
    iso: f64,
    mut sample: impl FnMut(usize, &mut [f64]),
    mut vertex: impl FnMut([f64; 3], [f64; 3]),
) -> Surface {
    assert!(grid.res > 0, "marching cubes needs at least one cell");
    let res = grid.res;
    let n = grid.samples_per_axis();
    let coords: Vec<f64> = (0..n).map(|i| grid.coord(i)).collect();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();

    // Creates the vertex on the edge from `a` (value fa) to `a` + 1 along `axis` (coordinate
    // `b`, value fb).
    let mut add = |a: [f64; 3], axis: usize, b: f64, fa: f64, fb: f64| -> u32 {
        let t = (iso - fa) / (fb - fa);
        let mut p = a;
        p[axis] = a[axis] + t * (b - a[axis]);
        let mut outward = [0.0; 3];
        outward[axis] = if fa > iso { 1.0 } else { -1.0 };
        let index = positions.len();
        assert!(index < NONE as usize, "marching cubes: too many vertices");
        positions.push(p);
        vertex(p, outward);
        index as u32
    };

    let mut lower = Slice::new(n);
    let mut upper = Slice::new(n);
    // z-edges between `lower` and `upper`, index j n + i.
    let mut ze = vec![NONE; n * n];

    sample(0, &mut lower.f);
    lower.find_edges(0, iso, &coords, &mut add);
    for k in 0..res {
        sample(k + 1, &mut upper.f);
        upper.find_edges(k + 1, iso, &coords, &mut add);
        let z = coords[k];
        for j in 0..n {
            let row = j * n;
            let (lo, hi) = union(lower.span[j], upper.span[j]);
            for i in lo..hi {
                let (fa, fb) = (lower.f[row + i], upper.f[row + i]);
                if (fa > iso) != (fb > iso) {
                    ze[row + i] = add([coords[i], coords[j], z], 2, coords[k + 1], fa, fb);
                }
            }
        }
        let (f0, f1) = (&lower.f, &upper.f);
        let (xe0, ye0, xe1, ye1) = (&lower.xe, &lower.ye, &upper.xe, &upper.ye);
        for j in 0..res {
            let row = j * n;
            let (lo, hi) = union(
                union(lower.span[j], lower.span[j + 1]),
                union(upper.span[j], upper.span[j + 1]),
            );
            // Cell i uses samples i and i + 1: only cells touching [lo, hi) can be crossed.
            for i in lo.saturating_sub(1)..hi.min(res) {
                let c = row + i;
                let corners = [
                    f0[c],
                    f0[c + 1],
                    f0[c + n + 1],
                    f0[c + n],
                    f1[c],
                    f1[c + 1],
                    f1[c + n + 1],
                    f1[c + n],
                ];
                let mut case = 0usize;
                for (bit, &v) in corners.iter().enumerate() {
                    if v > iso {
                        case |= 1 << bit;
                    }
                }
                if case == 0 || case == 255 {
                    continue;
                }
                let v = [
                    xe0[c],
                    ye0[c + 1],
                    xe0[c + n],
                    ye0[c],
                    xe1[c],
                    ye1[c + 1],
                    xe1[c + n],
                    ye1[c],
                    ze[c],
                    ze[c + 1],
                    ze[c + n + 1],
                    ze[c + n],
                ];
                for t in TRI_TABLE[case].chunks_exact(3) {
                    if t[0] < 0 {
                        break;
                    }
                    let tri = [v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]];
                    debug_assert!(tri.iter().all(|&x| x != NONE));
                    triangles.push(tri);
                }
            }
        }
        std::mem::swap(&mut lower, &mut upper);
    }
    Surface {
        positions,
        triangles,
    }
}

/// The smallest range holding both (`lo >= hi` is empty).
#[inline]
fn union(a: (usize, usize), b: (usize, usize)) -> (usize, usize) {
    (a.0.min(b.0), a.1.max(b.1))
}

/// One slice of samples and the vertices on its x- and y-edges.
struct Slice {
    n: usize,
    /// Samples, index j n + i.
    f: Vec<f64>,
    /// Vertex on the x-edge (resp. y-edge) starting at sample (i, j), index j n + i. Entries
    /// are only read where the samples say there is a crossing, and those are written for the
    /// current slice, so nothing needs clearing.
    xe: Vec<u32>,
    ye: Vec<u32>,
    /// Per row j: `(first inside i, last inside i + 1)`, or `(n, 0)` if none is inside.
    span: Vec<(usize, usize)>,
}

impl Slice {
    fn new(n: usize) -> Slice {
        Slice {
            n,
            f: vec![0.0; n * n],
            xe: vec![NONE; n * n],
            ye: vec![NONE; n * n],
            span: vec![(n, 0); n],
        }
    }

    /// Computes the spans, then creates the vertices of the crossed x-edges (rows in j, then
    /// i), then of the crossed y-edges.
    fn find_edges(
        &mut self,
        k: usize,
        iso: f64,
        coords: &[f64],
        add: &mut impl FnMut([f64; 3], usize, f64, f64, f64) -> u32,
    ) {
        let n = self.n;
        let f = &self.f;
        for (j, span) in self.span.iter_mut().enumerate() {
            let row = &f[j * n..(j + 1) * n];
            *span = match row.iter().position(|&v| v > iso) {
                None => (n, 0),
                Some(lo) => (lo, n - row.iter().rev().position(|&v| v > iso).unwrap()),
            };
        }
        let z = coords[k];
        for j in 0..n {
            let row = j * n;
            let (lo, hi) = self.span[j];
            for i in lo.saturating_sub(1)..hi.min(n - 1) {
                let (fa, fb) = (f[row + i], f[row + i + 1]);
                if (fa > iso) != (fb > iso) {
                    self.xe[row + i] = add([coords[i], coords[j], z], 0, coords[i + 1], fa, fb);
                }
            }
        }
        for j in 0..n - 1 {
            let row = j * n;
            let (lo, hi) = union(self.span[j], self.span[j + 1]);
            for i in lo..hi {
                let (fa, fb) = (f[row + i], f[row + n + i]);
                if (fa > iso) != (fb > iso) {
                    self.ye[row + i] = add([coords[i], coords[j], z], 1, coords[j + 1], fa, fb);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Faces as corner loops, counter-clockwise seen from outside the cube.
    const FACES: [[usize; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [3, 7, 6, 2],
        [0, 4, 7, 3],
        [1, 2, 6, 5],
    ];

    fn edge_of(a: usize, b: usize) -> usize {
        EDGES
            .iter()
            .position(|e| (e[0] == a && e[1] == b) || (e[0] == b && e[1] == a))
            .unwrap()
    }

    fn on_common_face(a: usize, b: usize) -> bool {
        FACES.iter().any(|f| {
            let on = |e: usize| (0..4).any(|k| edge_of(f[k], f[(k + 1) % 4]) == e);
            on(a) && on(b)
        })
    }

    /// The derivation of one case (see the module docs): the crossed edges, and the fans of
    /// the loops the face segments make.
    fn derive(case: usize) -> (u16, Vec<[usize; 3]>) {
        let inside = |c: usize| case >> c & 1 == 1;
        let mut mask = 0u16;
        for (e, &[a, b]) in EDGES.iter().enumerate() {
            if inside(a) != inside(b) {
                mask |= 1 << e;
            }
        }
        // Walking each face counter-clockwise, a run of inside corners is entered on one edge
        // and left on another; the segment goes from where it is left to where it is entered
        // (an edge is left in one of its two faces and entered in the other, so the segments
        // chain into directed loops).
        let mut next = [usize::MAX; 12];
        for f in FACES {
            for k in 0..4 {
                if !inside(f[k]) && inside(f[(k + 1) % 4]) {
                    let mut m = k + 1;
                    while !inside(f[m % 4]) || inside(f[(m + 1) % 4]) {
                        m += 1;
                    }
                    let leave = edge_of(f[m % 4], f[(m + 1) % 4]);
                    assert_eq!(next[leave], usize::MAX);
                    next[leave] = edge_of(f[k], f[(k + 1) % 4]);
                }
            }
        }
        let mut seen = [false; 12];
        let mut tris = Vec::new();
        for e in 0..12 {
            if mask >> e & 1 == 0 || seen[e] {
                continue;
            }
            let mut lp = Vec::new();
            let mut c = e;
            while !seen[c] {
                seen[c] = true;
                lp.push(c);
                c = next[c];
            }
            assert_eq!(c, e, "case {case}: segments do not close");
            // The first apex whose diagonals avoid the faces.
            let m = lp.len();
            let interior = |i: usize, j: usize| {
                let d = (j + m - i) % m;
                d <= 1 || d == m - 1 || !on_common_face(lp[i], lp[j])
            };
            let apex = (0..m)
                .find(|&a| (0..m).all(|j| interior(a, j)))
                .unwrap_or_else(|| panic!("case {case}: no fan for {lp:?}"));
            // The loops run counter-clockwise seen from the inside: reverse each fan triangle.
            for k in 1..m - 1 {
                tris.push([lp[apex], lp[(apex + k + 1) % m], lp[(apex + k) % m]]);
            }
        }
        (mask, tris)
    }

    #[test]
    fn tables_match_their_derivation() {
        for case in 0..256 {
            let (mask, tris) = derive(case);
            assert_eq!(EDGE_TABLE[case], mask, "edge table, case {case}");
            let mut row = [-1i8; 16];
            for (k, &e) in tris.iter().flatten().enumerate() {
                row[k] = e as i8;
            }
            assert_eq!(TRI_TABLE[case], row, "triangle table, case {case}");
        }
        // Spot checks against the classic table's crossed edges.
        assert_eq!(EDGE_TABLE[1], 0x109);
        assert_eq!(EDGE_TABLE[254], 0x109);
        assert_eq!(EDGE_TABLE[0xa5], 0xfff);
    }

    #[test]
    fn one_inside_corner_points_away_from_it() {
        // Case 1: corner 0 inside; the triangle's (B-A) x (C-A) must point to +(1,1,1).
        let mid = |e: usize| {
            let [a, b] = EDGES[e];
            let (pa, pb) = (CORNERS[a], CORNERS[b]);
            [0, 1, 2].map(|d| (pa[d] + pb[d]) as f64 / 2.0)
        };
        let t = &TRI_TABLE[1];
        let (a, b, c) = (mid(t[0] as usize), mid(t[1] as usize), mid(t[2] as usize));
        let n = crate::math::cross(crate::math::sub(b, a), crate::math::sub(c, a));
        assert!(n.iter().all(|&x| x > 0.0), "{n:?}");
    }

    /// Every directed edge once and its reverse once: closed and consistently oriented.
    fn assert_closed_oriented(s: &Surface) {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &s.triangles {
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        for (&(a, b), &count) in &directed {
            assert_eq!(count, 1, "directed edge {a}->{b} used {count} times");
            assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}-{b} is a border");
        }
    }

    #[test]
    fn random_fields_give_closed_oriented_surfaces() {
        // Noise on a small grid, with the boundary samples outside: every case (including
        // the ambiguous ones) occurs, and the result must still be closed.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for res in [3usize, 4, 5, 6, 8, 12, 3, 4, 5, 6, 8, 12, 16] {
            let grid = Grid {
                res,
                lo: 0.0,
                hi: 1.0,
            };
            let n = res + 1;
            let values: Vec<f64> = (0..n * n * n)
                .map(|idx| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let (i, j, k) = (idx % n, idx / n % n, idx / (n * n));
                    let border = [i, j, k].iter().any(|&c| c == 0 || c == res);
                    if border {
                        -1.0
                    } else {
                        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                    }
                })
                .collect();
            let mut vertices = 0;
            let s = marching_cubes(
                grid,
                0.0,
                |k, out| out.copy_from_slice(&values[k * n * n..(k + 1) * n * n]),
                |_, _| vertices += 1,
            );
            assert_eq!(vertices, s.positions.len());
            assert!(!s.triangles.is_empty());
            assert_closed_oriented(&s);
        }
    }

    #[test]
    fn sphere_field_is_closed_and_outward() {
        let grid = Grid {
            res: 10,
            lo: -1.0,
            hi: 1.0,
        };
        let field = |p: [f64; 3]| 0.6 * 0.6 - (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        let s = marching_cubes(
            grid,
            0.0,
            |k, out| {
                for j in 0..=grid.res {
                    for i in 0..=grid.res {
                        out[j * (grid.res + 1) + i] =
                            field([grid.coord(i), grid.coord(j), grid.coord(k)]);
                    }
                }
            },
            |_, _| {},
        );
        assert_closed_oriented(&s);
        for p in &s.positions {
            let r = crate::math::length(*p);
            assert!((r - 0.6).abs() < 0.02, "{r}");
        }
        for t in &s.triangles {
            let [a, b, c] = t.map(|i| s.positions[i as usize]);
            let n = crate::math::cross(crate::math::sub(b, a), crate::math::sub(c, a));
            assert!(crate::math::dot(n, a) > 0.0);
        }
    }
}
