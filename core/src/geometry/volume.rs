//! Volume cells: a data set's 3-D cells in; which of their faces are exterior (used by no other
//! cell) out, with VTK's face tables — what vtkGeometryFilter / vtkDataSetSurfaceFilter draw.
//!
//! # The rule
//! - Each 3-D cell's faces come from VTK's tables (`vtkTetra::GetFaceArray` and friends, checked
//!   against VTK 9.7's `GetFace` and vtkGeometryFilter's output by `core/tests/geometry_vtk.rs`),
//!   on its **corner** points: every quadratic, Lagrange or Bézier cell lists its corners first,
//!   so a quadratic tetra uses the tetra's table on points 0..4, a Lagrange hexahedron the
//!   hexahedron's on points 0..8, and so on. A polyhedron's faces are its own
//!   ([`crate::dataset::Cells::polyhedron_faces`]).
//! - Two faces are the same face when they have the same corner points (as a multiset, whatever
//!   their order or orientation). A face used by exactly one cell is exterior; a face used by
//!   two or more is interior and hidden (counted once per distinct face).
//! - An exterior face is drawn starting at its smallest point id, in the table's direction (the
//!   rotation VTK's filters write it in, so that a quad's diagonal is the one ParaView draws).
//!
//! # Memory and time
//! No hash map: faces are bucketed by their smallest point id (a counting sort: one pass over
//! the cells to count, one to write each face into its bucket as its other corners sorted and
//! its index, 16 bytes a face, plus one offset per point), and only the few faces of one bucket
//! are ever compared, by sorting the bucket. Buckets are independent, so they are examined in
//! parallel; the result (one flag per face) does not depend on the thread count. A million
//! tetrahedra (4 million faces) take about 64 MB and well under a second. When the buckets
//! cannot be allocated, every face is drawn (interior ones too) rather than aborting.

use crate::dataset::{CellType, DataSet};
use rayon::prelude::*;

/// Corner faces of the linear 3-D cells, as VTK lists them.
const TETRA: &[&[u8]] = &[&[0, 1, 3], &[1, 2, 3], &[2, 0, 3], &[0, 2, 1]];
/// vtkVoxel's faces, as quads (its pixel faces `p0 p1 p2 p3` taken as `p0 p1 p3 p2`).
const VOXEL: &[&[u8]] = &[
    &[2, 0, 4, 6],
    &[1, 3, 7, 5],
    &[0, 1, 5, 4],
    &[3, 2, 6, 7],
    &[1, 0, 2, 3],
    &[4, 5, 7, 6],
];
const HEXAHEDRON: &[&[u8]] = &[
    &[0, 4, 7, 3],
    &[1, 2, 6, 5],
    &[0, 1, 5, 4],
    &[3, 7, 6, 2],
    &[0, 3, 2, 1],
    &[4, 5, 6, 7],
];
const WEDGE: &[&[u8]] = &[
    &[0, 2, 1],
    &[3, 4, 5],
    &[0, 1, 4, 3],
    &[1, 2, 5, 4],
    &[2, 0, 3, 5],
];
const PYRAMID: &[&[u8]] = &[
    &[0, 3, 2, 1],
    &[0, 1, 4],
    &[1, 2, 4],
    &[2, 3, 4],
    &[3, 0, 4],
];
const PENTAGONAL_PRISM: &[&[u8]] = &[
    &[0, 4, 3, 2, 1],
    &[5, 6, 7, 8, 9],
    &[0, 1, 6, 5],
    &[1, 2, 7, 6],
    &[2, 3, 8, 7],
    &[3, 4, 9, 8],
    &[4, 0, 5, 9],
];
const HEXAGONAL_PRISM: &[&[u8]] = &[
    &[0, 5, 4, 3, 2, 1],
    &[6, 7, 8, 9, 10, 11],
    &[0, 1, 7, 6],
    &[1, 2, 8, 7],
    &[2, 3, 9, 8],
    &[3, 4, 10, 9],
    &[4, 5, 11, 10],
    &[5, 0, 6, 11],
];

/// The corner face table and the corner count of a 3-D cell type other than the polyhedron
/// (`None` for every other type).
pub fn face_table(ty: CellType) -> Option<(&'static [&'static [u8]], usize)> {
    Some(match ty {
        CellType::TETRA
        | CellType::QUADRATIC_TETRA
        | CellType::LAGRANGE_TETRAHEDRON
        | CellType::BEZIER_TETRAHEDRON => (TETRA, 4),
        CellType::VOXEL => (VOXEL, 8),
        CellType::HEXAHEDRON
        | CellType::QUADRATIC_HEXAHEDRON
        | CellType::TRIQUADRATIC_HEXAHEDRON
        | CellType::BIQUADRATIC_QUADRATIC_HEXAHEDRON
        | CellType::LAGRANGE_HEXAHEDRON
        | CellType::BEZIER_HEXAHEDRON => (HEXAHEDRON, 8),
        CellType::WEDGE
        | CellType::QUADRATIC_WEDGE
        | CellType::QUADRATIC_LINEAR_WEDGE
        | CellType::BIQUADRATIC_QUADRATIC_WEDGE
        | CellType::LAGRANGE_WEDGE
        | CellType::BEZIER_WEDGE => (WEDGE, 6),
        CellType::PYRAMID
        | CellType::QUADRATIC_PYRAMID
        | CellType::TRIQUADRATIC_PYRAMID
        | CellType::LAGRANGE_PYRAMID
        | CellType::BEZIER_PYRAMID => (PYRAMID, 5),
        CellType::PENTAGONAL_PRISM => (PENTAGONAL_PRISM, 10),
        CellType::HEXAGONAL_PRISM => (HEXAGONAL_PRISM, 12),
        _ => return None,
    })
}

/// True for every 3-D cell type (the tables' and the polyhedron).
pub fn is_volume(ty: CellType) -> bool {
    ty == CellType::POLYHEDRON || face_table(ty).is_some()
}

/// The faces of one 3-D cell.
#[derive(Debug, Clone, Copy)]
pub enum CellFaces<'a> {
    /// A table on the cell's points (`pts` has at least the corners).
    Table {
        /// The cell's point ids (corners first).
        pts: &'a [u32],
        /// Its faces, as indices into `pts`.
        faces: &'static [&'static [u8]],
    },
    /// A polyhedron's own faces (point ids of the data set).
    Polyhedron(&'a [Vec<u32>]),
}

impl CellFaces<'_> {
    /// Number of faces.
    pub fn len(&self) -> usize {
        match self {
            CellFaces::Table { faces, .. } => faces.len(),
            CellFaces::Polyhedron(f) => f.len(),
        }
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Face `k`'s point ids, in the cell's order, appended to `out`.
    pub fn face_into(&self, k: usize, out: &mut Vec<u32>) {
        match self {
            CellFaces::Table { pts, faces } => {
                out.extend(faces[k].iter().map(|&i| pts[i as usize]))
            }
            CellFaces::Polyhedron(f) => out.extend_from_slice(&f[k]),
        }
    }

    /// Face `k`'s smallest point id.
    fn face_min(&self, k: usize) -> u32 {
        match self {
            CellFaces::Table { pts, faces } => faces[k]
                .iter()
                .map(|&i| pts[i as usize])
                .min()
                .unwrap_or(u32::MAX),
            CellFaces::Polyhedron(f) => f[k].iter().copied().min().unwrap_or(u32::MAX),
        }
    }
}

/// What the geometry stage makes of a cell, as far as faces go.
#[derive(Debug, Clone, Copy)]
pub enum Volume<'a> {
    /// Not a 3-D cell.
    NotVolume,
    /// A 3-D cell that cannot be drawn: fewer points than corners, a polyhedron without faces
    /// or with a face of fewer than three points or a point id out of range.
    Invalid,
    /// A 3-D cell and its faces.
    Faces(CellFaces<'a>),
}

/// The faces of cell `c` of `set` (its point ids are known to be in range).
pub fn cell_faces(set: &DataSet, c: usize) -> Volume<'_> {
    let ty = set.cells.cell_type(c);
    let pts = set.cells.cell(c);
    if ty == CellType::POLYHEDRON {
        let n = set.points.len();
        return match set.cells.polyhedron_faces.get(&c) {
            Some(faces)
                if !faces.is_empty()
                    && faces
                        .iter()
                        .all(|f| f.len() >= 3 && f.iter().all(|&p| (p as usize) < n)) =>
            {
                Volume::Faces(CellFaces::Polyhedron(faces))
            }
            _ => Volume::Invalid,
        };
    }
    match face_table(ty) {
        None => Volume::NotVolume,
        Some((_, corners)) if pts.len() < corners => Volume::Invalid,
        Some((faces, _)) => Volume::Faces(CellFaces::Table { pts, faces }),
    }
}

/// Rotates a face so that it starts at its smallest point id, keeping its direction.
pub fn rotate_to_min(face: &mut [u32]) {
    if let Some((at, _)) = face.iter().enumerate().min_by_key(|&(i, &p)| (p, i)) {
        face.rotate_left(at);
    }
}

/// Which faces of a data set's 3-D cells are exterior.
#[derive(Debug, Clone, Default)]
pub struct FaceClasses {
    /// Global index of each cell's first face (`cells + 1` entries; cells without faces add 0).
    pub start: Vec<usize>,
    /// Per global face: used by this cell only.
    pub exterior: Vec<bool>,
    /// Distinct faces used by two or more cells.
    pub interior_faces: usize,
    /// 3-D cells that cannot be drawn (see [`Volume::Invalid`]).
    pub invalid_cells: usize,
}

impl FaceClasses {
    /// Whether face `k` of cell `c` is exterior.
    #[inline]
    pub fn is_exterior(&self, c: usize, k: usize) -> bool {
        self.exterior[self.start[c] + k]
    }
}

/// Buckets examined per parallel task.
const BUCKETS_PER_TASK: usize = 1 << 12;

/// One face in its bucket (the bucket is its smallest point id): `[r0, r1, r2, face]`, `r` its
/// other corners sorted and padded with `u32::MAX` (faces of up to four corners, so that
/// comparing them compares point sets; `[MAX; 3]` for a longer face, compared by its full point
/// set instead), `face` its global index. Plain `u32`s, so that the big buffer starts as
/// zeroed pages.
type Entry = [u32; 4];

/// Whether an entry is a face of more than four corners.
fn is_long(e: &Entry) -> bool {
    e[..3] == [u32::MAX; 3]
}

/// The bucket entry of a face given by its point ids (at least three).
fn entry_of(ids: &[u32], face: u32) -> Entry {
    if ids.len() > 4 {
        return [u32::MAX, u32::MAX, u32::MAX, face];
    }
    let mut k = [u32::MAX; 4];
    k[..ids.len()].copy_from_slice(ids);
    k.sort_unstable();
    [k[1], k[2], k[3], face]
}

/// Classifies every face of every 3-D cell of `set` (cells with a point id out of range count
/// as having no faces; the caller reports them).
pub fn classify_faces(set: &DataSet) -> FaceClasses {
    let cells = &set.cells;
    let n_points = set.points.len();
    let in_range = |c: usize| cells.cell(c).iter().all(|&p| (p as usize) < n_points);
    let mut start = Vec::with_capacity(cells.len() + 1);
    let mut invalid_cells = 0;
    let mut total = 0usize;
    start.push(0);
    for c in 0..cells.len() {
        if in_range(c) {
            match cell_faces(set, c) {
                Volume::Faces(f) => total += f.len(),
                Volume::Invalid => invalid_cells += 1,
                Volume::NotVolume => {}
            }
        }
        start.push(total);
    }
    let mut classes = FaceClasses {
        start,
        exterior: Vec::new(),
        interior_faces: 0,
        invalid_cells,
    };
    if total == 0 {
        return classes;
    }
    if total >= u32::MAX as usize {
        // Beyond what one u32 per face can name: every face counts as exterior (a data set
        // this large hardly fits in memory anyway).
        classes.exterior = vec![true; total];
        return classes;
    }
    let start = &classes.start;
    let faces_of = |c: usize| -> Option<CellFaces<'_>> {
        if start[c + 1] == start[c] {
            return None;
        }
        match cell_faces(set, c) {
            Volume::Faces(f) => Some(f),
            _ => None,
        }
    };
    // Counting sort of the faces by smallest point id: bucket b is
    // `entries[offsets[b]..offsets[b + 1]]`. Cells are read in order (cache-friendly); each
    // face is written once to its bucket with its sorted corners, so that comparing faces
    // later touches only the bucket.
    let mut offsets = vec![0u32; n_points + 1];
    for c in 0..cells.len() {
        if let Some(f) = faces_of(c) {
            for k in 0..f.len() {
                offsets[f.face_min(k) as usize + 1] += 1;
            }
        }
    }
    for b in 0..n_points {
        offsets[b + 1] += offsets[b];
    }
    let mut entries: Vec<Entry> = Vec::new();
    if entries.try_reserve_exact(total).is_err() {
        // No memory for the buckets (16 bytes a face): draw every face rather than abort.
        classes.exterior = vec![true; total];
        return classes;
    }
    entries.resize(total, [0; 4]);
    let mut fill = offsets.clone();
    let mut ids = Vec::new();
    for (c, &first) in start[..cells.len()].iter().enumerate() {
        let Some(f) = faces_of(c) else { continue };
        for k in 0..f.len() {
            let g = (first + k) as u32;
            let (b, entry) = match f {
                // The common case without a buffer: a table face of up to four corners.
                CellFaces::Table { pts, faces } if faces[k].len() <= 4 => {
                    let mut key = [u32::MAX; 4];
                    for (slot, &i) in key.iter_mut().zip(faces[k].iter()) {
                        *slot = pts[i as usize];
                    }
                    key.sort_unstable();
                    (key[0] as usize, [key[1], key[2], key[3], g])
                }
                _ => {
                    ids.clear();
                    f.face_into(k, &mut ids);
                    let b = ids.iter().copied().min().unwrap_or(0) as usize;
                    (b, entry_of(&ids, g))
                }
            };
            entries[fill[b] as usize] = entry;
            fill[b] += 1;
        }
    }
    drop(fill);
    // A long face's full sorted point set.
    let long_key = |g: u32, out: &mut Vec<u32>| {
        let c = start.partition_point(|&s| s <= g as usize) - 1;
        out.clear();
        if let Some(f) = faces_of(c) {
            f.face_into(g as usize - start[c], out);
        }
        out.sort_unstable();
    };
    // Each task: a run of buckets (its own slice of `entries`); returns the interior faces it
    // found and how many distinct faces they are.
    let examine = |first: usize, slice: &mut [Entry]| -> (Vec<u32>, usize) {
        let base = offsets[first] as usize;
        let mut interior = Vec::new();
        let mut distinct = 0;
        let mut keys: Vec<(Vec<u32>, u32)> = Vec::new();
        let mut b = first;
        while b < n_points && (offsets[b] as usize) < base + slice.len() {
            let (lo, hi) = (offsets[b] as usize - base, offsets[b + 1] as usize - base);
            b += 1;
            if hi - lo < 2 {
                continue;
            }
            let bucket = &mut slice[lo..hi];
            bucket.sort_unstable();
            let mut i = 0;
            while i < bucket.len() && !is_long(&bucket[i]) {
                let mut j = i + 1;
                while j < bucket.len() && bucket[j][..3] == bucket[i][..3] {
                    j += 1;
                }
                if j - i >= 2 {
                    distinct += 1;
                    interior.extend(bucket[i..j].iter().map(|e| e[3]));
                }
                i = j;
            }
            if bucket.len() - i >= 2 {
                keys.clear();
                for e in &bucket[i..] {
                    let mut k = Vec::new();
                    long_key(e[3], &mut k);
                    keys.push((k, e[3]));
                }
                keys.sort_unstable();
                let mut i = 0;
                while i < keys.len() {
                    let mut j = i + 1;
                    while j < keys.len() && keys[j].0 == keys[i].0 {
                        j += 1;
                    }
                    if j - i >= 2 {
                        distinct += 1;
                        interior.extend(keys[i..j].iter().map(|e| e.1));
                    }
                    i = j;
                }
            }
        }
        (interior, distinct)
    };
    // Cut `entries` at bucket boundaries into one slice per task.
    let mut tasks: Vec<(usize, &mut [Entry])> = Vec::new();
    let mut rest: &mut [Entry] = &mut entries;
    let mut b = 0;
    while b < n_points {
        let end = (b + BUCKETS_PER_TASK).min(n_points);
        let len = (offsets[end] - offsets[b]) as usize;
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
        tasks.push((b, head));
        rest = tail;
        b = end;
    }
    let results: Vec<(Vec<u32>, usize)> = if tasks.len() <= 1 {
        tasks.into_iter().map(|(b, s)| examine(b, s)).collect()
    } else {
        tasks.into_par_iter().map(|(b, s)| examine(b, s)).collect()
    };
    let mut exterior = vec![true; total];
    let mut interior_faces = 0;
    for (faces, distinct) in results {
        interior_faces += distinct;
        for g in faces {
            exterior[g as usize] = false;
        }
    }
    classes.exterior = exterior;
    classes.interior_faces = interior_faces;
    classes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Cells, DataSetKind};

    fn set_of(points: Vec<[f64; 3]>, cells: Cells) -> DataSet {
        DataSet {
            kind: DataSetKind::UnstructuredGrid,
            points: points.into(),
            cells,
            ..DataSet::default()
        }
    }

    /// Every table face of every type, as corner sets, covers each edge of the cell twice
    /// (a closed surface) and lists the cell's corners only.
    #[test]
    fn tables_are_closed_surfaces() {
        for ty in [
            CellType::TETRA,
            CellType::VOXEL,
            CellType::HEXAHEDRON,
            CellType::WEDGE,
            CellType::PYRAMID,
            CellType::PENTAGONAL_PRISM,
            CellType::HEXAGONAL_PRISM,
        ] {
            let (faces, corners) = face_table(ty).unwrap();
            let mut edges: std::collections::BTreeMap<(u8, u8), i32> = Default::default();
            for f in faces {
                assert!(f.iter().all(|&i| (i as usize) < corners));
                for k in 0..f.len() {
                    let (a, b) = (f[k], f[(k + 1) % f.len()]);
                    // Oriented: each edge once each way.
                    *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
                }
            }
            assert!(
                edges.values().all(|&v| v == 0),
                "{ty:?} is not consistently oriented"
            );
            // Euler: V - E + F = 2.
            let e = faces.iter().map(|f| f.len()).sum::<usize>() / 2;
            assert_eq!(corners + faces.len(), e + 2, "{ty:?}");
        }
    }

    /// Two tetrahedra sharing the face (1, 2, 3): 8 faces, one shared, 6 exterior.
    #[test]
    fn two_tetra_share_one_face() {
        let points = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ];
        let mut cells = Cells::new();
        cells.push(CellType::TETRA, &[0, 1, 2, 3]);
        cells.push(CellType::TETRA, &[1, 3, 2, 4]);
        let classes = classify_faces(&set_of(points, cells));
        assert_eq!(classes.exterior.len(), 8);
        assert_eq!(classes.exterior.iter().filter(|&&e| e).count(), 6);
        assert_eq!(classes.interior_faces, 1);
        // The shared face is tetra 0's face 1 (1, 2, 3) and tetra 1's face 3 (p0 p2 p1 = 1 2 3).
        assert!(!classes.is_exterior(0, 1));
        assert!(!classes.is_exterior(1, 3));
    }

    /// A 2x2x2 block of hexahedra (27 points): 48 faces, 24 on the outside, 12 shared.
    #[test]
    fn hex_block_has_24_outer_quads() {
        let id = |i: u32, j: u32, k: u32| i + 3 * j + 9 * k;
        let mut points = Vec::new();
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    points.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        let mut cells = Cells::new();
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..2 {
                    cells.push(
                        CellType::HEXAHEDRON,
                        &[
                            id(i, j, k),
                            id(i + 1, j, k),
                            id(i + 1, j + 1, k),
                            id(i, j + 1, k),
                            id(i, j, k + 1),
                            id(i + 1, j, k + 1),
                            id(i + 1, j + 1, k + 1),
                            id(i, j + 1, k + 1),
                        ],
                    );
                }
            }
        }
        let classes = classify_faces(&set_of(points, cells));
        assert_eq!(classes.exterior.len(), 48);
        assert_eq!(classes.exterior.iter().filter(|&&e| e).count(), 24);
        assert_eq!(classes.interior_faces, 12);
    }

    /// Faces match by corner set: a quadratic tetra next to a linear one, a polyhedron face
    /// listed in another order, three cells on one face (hidden).
    #[test]
    fn faces_match_by_corner_set() {
        let mut points: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, (i * i) as f64, 0.0]).collect();
        points.extend((0..6).map(|i| [i as f64, 0.5, 1.0]));
        let mut cells = Cells::new();
        cells.push(CellType::TETRA, &[0, 1, 2, 3]);
        // Corners 1 3 2 4 then six mid-edge nodes.
        cells.push(CellType::QUADRATIC_TETRA, &[1, 3, 2, 4, 5, 6, 7, 8, 9, 10]);
        let set = set_of(points.clone(), cells);
        let classes = classify_faces(&set);
        assert_eq!(classes.interior_faces, 1);
        assert_eq!(classes.exterior.iter().filter(|&&e| e).count(), 6);

        let mut cells = Cells::new();
        cells.push(CellType::TETRA, &[0, 1, 2, 3]);
        cells.push(CellType::POLYHEDRON, &[1, 2, 3, 4]);
        cells.polyhedron_faces.insert(
            1,
            vec![vec![3, 2, 1], vec![1, 2, 4], vec![2, 3, 4], vec![3, 1, 4]],
        );
        cells.push(CellType::TETRA, &[2, 3, 1, 0]);
        let classes = classify_faces(&set_of(points, cells));
        // Face {1,2,3} is used three times, face {0,1,3} etc. twice (cells 0 and 2 are one tetra).
        assert_eq!(classes.exterior.iter().filter(|&&e| e).count(), 3);
        assert!(!classes.is_exterior(1, 0));
    }

    #[test]
    fn invalid_cells_are_counted_not_drawn() {
        let points = vec![[0.0; 3]; 4];
        let mut cells = Cells::new();
        cells.push(CellType::HEXAHEDRON, &[0, 1, 2, 3]);
        cells.push(CellType::POLYHEDRON, &[0, 1, 2]);
        cells.push(CellType::POLYHEDRON, &[0, 1, 2]);
        cells.polyhedron_faces.insert(2, vec![vec![0, 1, 9]]);
        let classes = classify_faces(&set_of(points, cells));
        assert_eq!(classes.invalid_cells, 3);
        assert!(classes.exterior.is_empty());
    }

    #[test]
    fn rotation_keeps_direction() {
        let mut f = [7, 3, 9, 5];
        rotate_to_min(&mut f);
        assert_eq!(f, [3, 9, 5, 7]);
    }
}
