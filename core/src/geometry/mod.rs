//! Geometry: [`DataSet`]s as the file holds them in, the drawable [`Mesh`] out — triangles, line
//! segments and points, each with the input cell it came from. The one place that knows cell types.
//!
//! # The rules (what is drawn, in which order: what ParaView shows as "Surface")
//! Primitives are emitted in input cell order (cell order decides depth ties), block after block;
//! every triangle, segment and point records its cell (`triangle_cells`, ...) so cell data colours it.
//! - `TRIANGLE`: itself. `POLYGON` and `QUAD`: a convex one as the fan `(p0,p1,p2), (p0,p2,p3),
//!   ...` (the course's order, so the course's files are unchanged), a concave one ear-clipped
//!   ([`polygon`] has the rule and the definition of convex; counted in
//!   [`ReadStats::polygons_ear_clipped`], and a polygon that cannot be clipped is drawn as the fan
//!   and counted in [`ReadStats::polygons_fan_fallback`]). `PIXEL`: the quad `p0 p1 p3 p2`.
//!   `TRIANGLE_STRIP`: triangle `k` is `(p_k, p_k+1, p_k+2)`, with the first two swapped for odd
//!   `k` (VTK's alternating winding).
//! - Higher-order 2-D cells by their corners (VTK lists them first): quadratic, bi-quadratic,
//!   Lagrange and Bézier triangles (3 corners) and quadrilaterals (4), the quadratic polygon
//!   (the first half of its points), each drawn as that polygon.
//! - `LINE` / `POLY_LINE`: the segments between consecutive points; quadratic edge, cubic line,
//!   Lagrange and Bézier curves: the segment between their end points (points 0 and 1).
//!   `VERTEX` / `POLY_VERTEX`: each point.
//! - 3-D cells (tetra, voxel, hexahedron, wedge, pyramid, pentagonal and hexagonal prism,
//!   polyhedron, and every quadratic / Lagrange / Bézier one by its corners): only their exterior
//!   faces, each face starting at its smallest point id and drawn as a polygon (see [`volume`];
//!   counted in [`ReadStats::exterior_faces`] and [`ReadStats::interior_faces`]). 2-D cells of an
//!   unstructured grid are drawn as themselves, whatever 3-D cells share their points.
//! - Structured data (image, rectilinear and structured grids): see [`structured`].
//! - Polygons and strips with fewer than three corners, lines with fewer than two points and
//!   3-D cells with fewer points than corners draw nothing and are counted in
//!   [`ReadStats::degenerate_cells`]; cells of types this stage does not draw (empty, unknown)
//!   are counted in [`ReadStats::ignored_cells`].
//! - A triangle with a NaN or infinite corner coordinate is dropped and counted in
//!   [`ReadStats::nonfinite_triangles`].
//!
//! When nothing at all can be drawn, [`mesh_from_datasets`] says what the file holds instead
//! ("16 points, no cells", "3 points, 4 cells (...) that draw nothing (2 of a type not drawn,
//! 2 with too few points)"). Isosurfaces of a point scalar are made by [`contour::contour`].

pub mod contour;
pub mod edges;
pub mod polygon;
pub mod structured;
pub mod volume;

use crate::dataset::{CellType, DataSet};
use crate::io::error::ReadError;
use crate::mesh::{Coords, DataArray, ReadStats, SourceSummary};
use crate::Mesh;
use polygon::PolygonPath;
use volume::{CellFaces, Volume};

/// The drawable primitives of one data set, with their source cells.
#[derive(Debug, Default)]
pub(crate) struct Primitives {
    pub triangles: Vec<[u32; 3]>,
    pub triangle_cells: Vec<u32>,
    pub lines: Vec<[u32; 2]>,
    pub line_cells: Vec<u32>,
    pub vertices: Vec<u32>,
    pub vertex_cells: Vec<u32>,
    pub stats: ReadStats,
}

impl Primitives {
    /// A polygon's triangles by [`polygon::triangulate`], counting the path it took.
    fn triangulated(&mut self, points: &Coords, pts: &[u32], cell: u32) {
        let before = self.triangles.len();
        let path = crate::with_coords!(points, |v| {
            polygon::triangulate(v, pts, &mut self.triangles)
        });
        match path {
            PolygonPath::Fan => {}
            PolygonPath::EarClipped => self.stats.polygons_ear_clipped += 1,
            PolygonPath::FanFallback => self.stats.polygons_fan_fallback += 1,
        }
        let added = self.triangles.len() - before;
        self.triangle_cells.extend(std::iter::repeat_n(cell, added));
    }

    /// A polygon cell (at least three corners, or it is degenerate).
    fn polygon(&mut self, points: &Coords, pts: &[u32], cell: u32) {
        let n = pts.len();
        if n < 3 {
            self.stats.degenerate_cells += 1;
            return;
        }
        if n > 3 {
            self.stats.polygons_split += 1;
            self.stats.triangles_from_splits += n - 3;
        }
        self.triangulated(points, pts, cell);
    }

    /// A face of a 3-D cell or of a lattice (three corners or more, already rotated).
    pub(crate) fn face(&mut self, points: &Coords, pts: &[u32], cell: u32) {
        if pts.len() >= 3 {
            self.triangulated(points, pts, cell);
        }
    }

    fn strip(&mut self, pts: &[u32], cell: u32) {
        self.stats.strips += 1;
        let n = pts.len();
        if n < 3 {
            self.stats.degenerate_cells += 1;
            return;
        }
        self.stats.triangles_from_splits += n - 3;
        for k in 0..n - 2 {
            let t = if k % 2 == 0 {
                [pts[k], pts[k + 1], pts[k + 2]]
            } else {
                [pts[k + 1], pts[k], pts[k + 2]]
            };
            self.triangles.push(t);
            self.triangle_cells.push(cell);
        }
    }

    fn polyline(&mut self, pts: &[u32], cell: u32) {
        if pts.len() < 2 {
            self.stats.degenerate_cells += 1;
            return;
        }
        for w in pts.windows(2) {
            self.lines.push([w[0], w[1]]);
            self.line_cells.push(cell);
        }
    }

    fn points(&mut self, pts: &[u32], cell: u32) {
        for &p in pts {
            self.vertices.push(p);
            self.vertex_cells.push(cell);
        }
    }

    /// The exterior faces of 3-D cell `c`.
    fn volume_faces(
        &mut self,
        points: &Coords,
        faces: CellFaces,
        classes: &volume::FaceClasses,
        c: usize,
        buf: &mut Vec<u32>,
    ) {
        for k in 0..faces.len() {
            if !classes.is_exterior(c, k) {
                continue;
            }
            buf.clear();
            faces.face_into(k, buf);
            volume::rotate_to_min(buf);
            self.stats.exterior_faces += 1;
            self.face(points, buf, c as u32);
        }
    }
}

/// How many leading points of a higher-order 2-D cell are its corners (`None`: not one).
fn surface_corners(ty: CellType, n: usize) -> Option<usize> {
    Some(match ty {
        CellType::QUADRATIC_TRIANGLE
        | CellType::BIQUADRATIC_TRIANGLE
        | CellType::LAGRANGE_TRIANGLE
        | CellType::BEZIER_TRIANGLE => 3,
        CellType::QUADRATIC_QUAD
        | CellType::BIQUADRATIC_QUAD
        | CellType::QUADRATIC_LINEAR_QUAD
        | CellType::LAGRANGE_QUADRILATERAL
        | CellType::BEZIER_QUADRILATERAL => 4,
        CellType::QUADRATIC_POLYGON => n / 2,
        _ => return None,
    })
}

/// True for the 1-D higher-order cells (drawn as the segment between points 0 and 1).
fn is_curve(ty: CellType) -> bool {
    matches!(
        ty,
        CellType::QUADRATIC_EDGE
            | CellType::CUBIC_LINE
            | CellType::LAGRANGE_CURVE
            | CellType::BEZIER_CURVE
    )
}

/// The primitives of one 0-, 1- or 2-D cell (point ids in range), appended to `out`; false
/// (nothing appended) for 3-D cells and types this stage does not draw.
pub(crate) fn cell_primitives(
    points: &Coords,
    ty: CellType,
    pts: &[u32],
    cell: u32,
    out: &mut Primitives,
) -> bool {
    match ty {
        CellType::TRIANGLE | CellType::POLYGON | CellType::QUAD => out.polygon(points, pts, cell),
        CellType::PIXEL if pts.len() == 4 => {
            out.polygon(points, &[pts[0], pts[1], pts[3], pts[2]], cell)
        }
        CellType::PIXEL => out.polygon(points, pts, cell),
        CellType::TRIANGLE_STRIP => out.strip(pts, cell),
        CellType::LINE | CellType::POLY_LINE => out.polyline(pts, cell),
        CellType::VERTEX | CellType::POLY_VERTEX => out.points(pts, cell),
        t if is_curve(t) => out.polyline(&pts[..pts.len().min(2)], cell),
        t => match surface_corners(t, pts.len()) {
            Some(k) if k >= 3 && pts.len() >= k => out.polygon(points, &pts[..k], cell),
            Some(_) => out.stats.degenerate_cells += 1,
            None => return false,
        },
    }
    true
}

/// Turns one data set's cells into primitives (cell order).
pub(crate) fn primitives_of(set: &DataSet) -> Primitives {
    let mut out = Primitives::default();
    if set.kind.is_structured() {
        structured::structured_primitives(set, &mut out);
        return out;
    }
    let cells = &set.cells;
    let points = &set.points;
    let n_points = points.len();
    let has_volume = cells.types().any(volume::is_volume);
    let classes = if has_volume {
        volume::classify_faces(set)
    } else {
        volume::FaceClasses::default()
    };
    out.stats.interior_faces = classes.interior_faces;
    let mut buf: Vec<u32> = Vec::new();
    for c in 0..cells.len() {
        let pts = cells.cell(c);
        if pts.iter().any(|&p| p as usize >= n_points) {
            // Readers check indices; a set built by hand may not have.
            out.stats.ignored_cells += 1;
            continue;
        }
        let cell = c as u32;
        let ty = cells.cell_type(c);
        if cell_primitives(points, ty, pts, cell, &mut out) {
            continue;
        }
        match volume::cell_faces(set, c) {
            Volume::Faces(faces) => out.volume_faces(points, faces, &classes, c, &mut buf),
            Volume::Invalid => out.stats.degenerate_cells += 1,
            Volume::NotVolume => out.stats.ignored_cells += 1,
        }
    }
    out
}

/// Drops triangles with a non-finite corner, counting them.
fn drop_nonfinite(points: &Coords, prims: &mut Primitives) {
    let finite = |i: u32| points.get(i as usize).iter().all(|v| v.is_finite());
    if points.iter().all(|p| p.iter().all(|v| v.is_finite())) {
        return;
    }
    let mut kept = 0;
    for k in 0..prims.triangles.len() {
        let t = prims.triangles[k];
        if t.iter().all(|&i| finite(i)) {
            prims.triangles[kept] = t;
            prims.triangle_cells[kept] = prims.triangle_cells[k];
            kept += 1;
        } else {
            prims.stats.nonfinite_triangles += 1;
        }
    }
    prims.triangles.truncate(kept);
    prims.triangle_cells.truncate(kept);
}

/// The primitives of a set whose cells are all `TRIANGLE`s with their points in range: the
/// cells' own triangle list, moved (not copied), each triangle its own cell — what
/// [`primitives_of`] makes of such a set, without a second copy of its largest array.
/// `None` (the set untouched) for any other set.
fn triangles_as_they_are(set: &mut DataSet) -> Option<Primitives> {
    let n_points = set.points.len();
    if set.kind.is_structured()
        || set.cells.uniform() != Some((CellType::TRIANGLE, 3))
        || !set.cells.polyhedron_faces.is_empty()
        || set.cells.len() > u32::MAX as usize
        || set
            .cells
            .connectivity()
            .iter()
            .any(|&p| p as usize >= n_points)
    {
        return None;
    }
    let triangles = match std::mem::take(&mut set.cells).into_triangles() {
        Ok(t) => t,
        Err(cells) => {
            set.cells = cells;
            return None;
        }
    };
    Some(Primitives {
        triangle_cells: (0..triangles.len() as u32).collect(),
        triangles,
        ..Primitives::default()
    })
}

/// The drawable mesh of one data set.
pub fn mesh_of(mut set: DataSet) -> Mesh {
    let cell_types = set.cells.count_by_type();
    let mut prims = match triangles_as_they_are(&mut set) {
        Some(prims) => prims,
        None => primitives_of(&set),
    };
    drop_nonfinite(&set.points, &mut prims);
    let source = SourceSummary {
        dataset_kind: set.kind,
        blocks: 1,
        cell_types,
    };
    Mesh {
        format: set.format,
        positions: set.points,
        triangles: prims.triangles,
        point_arrays: set.point_arrays,
        cell_arrays: set.cell_arrays,
        field_arrays: set.field_arrays,
        triangle_cells: prims.triangle_cells,
        lines: prims.lines,
        line_cells: prims.line_cells,
        vertices: prims.vertices,
        vertex_cells: prims.vertex_cells,
        stats: prims.stats,
        source,
    }
}

/// The drawable mesh of a file's data sets (blocks or pieces, appended in order); an error naming
/// `file` when nothing in them can be drawn.
pub fn mesh_from_datasets(sets: Vec<DataSet>, file: &str) -> Result<Mesh, ReadError> {
    let n_sets = sets.len();
    // Lattices that cannot be drawn, said before the sets are consumed.
    let lattices: Vec<String> = sets
        .iter()
        .filter(|s| s.kind.is_structured())
        .map(|s| {
            let [a, b, c] = s.dims;
            let article = if s.kind.name().starts_with('I') {
                "an"
            } else {
                "a"
            };
            format!(
                "{article} {} of {a} x {b} x {c} points with {} points",
                s.kind.name(),
                s.points.len()
            )
        })
        .collect();
    let mut meshes: Vec<Mesh> = sets.into_iter().map(mesh_of).collect();
    let mut mesh = if meshes.len() == 1 {
        meshes.pop().unwrap_or_default()
    } else {
        append_meshes(meshes)
    };
    mesh.source.blocks = n_sets;
    if mesh.triangles.is_empty() && mesh.lines.is_empty() && mesh.vertices.is_empty() {
        return Err(ReadError::no_geometry(file, holds(&mesh, &lattices)));
    }
    Ok(mesh)
}

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    format!("{n} {thing}{}", if n == 1 { "" } else { "s" })
}

/// What a mesh with nothing to draw holds, for the error: "16 points, no cells", "8 points,
/// 2 cells (1 Empty, 1 Polygon) that draw nothing (1 of a type not drawn, 1 with too few
/// points)", "an ImageData of 4 x 4 x 4 points with 10 points".
fn holds(mesh: &Mesh, lattices: &[String]) -> String {
    let cells: usize = mesh.source.cell_types.iter().map(|(_, n)| n).sum();
    let mut parts: Vec<String> = lattices.to_vec();
    if lattices.is_empty() || cells > 0 {
        let mut s = format!("{}, ", count(mesh.positions.len(), "point"));
        if cells == 0 {
            s.push_str("no cells");
        } else {
            let types: Vec<String> = mesh
                .source
                .cell_types
                .iter()
                .map(|(t, n)| match t.name() {
                    "unknown cell type" => format!("{n} of unknown type {}", t.0),
                    name => format!("{n} {name}"),
                })
                .collect();
            s.push_str(&format!(
                "{} ({}) that draw nothing",
                count(cells, "cell"),
                types.join(", ")
            ));
            let st = &mesh.stats;
            let mut why = Vec::new();
            if st.ignored_cells > 0 {
                why.push(format!("{} of a type not drawn", st.ignored_cells));
            }
            if st.degenerate_cells > 0 {
                why.push(format!("{} with too few points", st.degenerate_cells));
            }
            if !why.is_empty() {
                s.push_str(&format!(" ({})", why.join(", ")));
            }
        }
        parts.insert(0, s);
    }
    if mesh.stats.nonfinite_triangles > 0 {
        parts.push(format!(
            "{} with a non-finite corner",
            count(mesh.stats.nonfinite_triangles, "triangle")
        ));
    }
    parts.join(", ")
}

/// Appends meshes (blocks): indices and cell ids are offset; an array is kept when every block
/// has it with the same components (others are dropped, since their tuples would not line up).
pub(crate) fn append_meshes(meshes: Vec<Mesh>) -> Mesh {
    let mut out = Mesh {
        format: meshes
            .first()
            .map(|m| format!("{} ({} blocks)", m.format, meshes.len()))
            .unwrap_or_default(),
        ..Mesh::default()
    };
    let common = |get: fn(&Mesh) -> &Vec<DataArray>| -> Vec<(String, usize)> {
        let Some(first) = meshes.first() else {
            return Vec::new();
        };
        get(first)
            .iter()
            .filter(|a| {
                meshes.iter().all(|m| {
                    get(m)
                        .iter()
                        .any(|b| b.name == a.name && b.components == a.components)
                })
            })
            .map(|a| (a.name.clone(), a.components))
            .collect()
    };
    let point_names = common(|m| &m.point_arrays);
    let cell_names = common(|m| &m.cell_arrays);
    let mut point_off = 0u32;
    let mut cell_off = 0u32;
    let mut types: std::collections::BTreeMap<CellType, usize> = Default::default();
    for (bi, m) in meshes.into_iter().enumerate() {
        let n_cells = m
            .source
            .cell_types
            .iter()
            .map(|(_, n)| n)
            .sum::<usize>()
            .max(
                m.triangle_cells
                    .iter()
                    .map(|&c| c as usize + 1)
                    .max()
                    .unwrap_or(0),
            );
        out.triangles.extend(
            m.triangles
                .iter()
                .map(|t| [t[0] + point_off, t[1] + point_off, t[2] + point_off]),
        );
        out.triangle_cells
            .extend(m.triangle_cells.iter().map(|c| c + cell_off));
        out.lines
            .extend(m.lines.iter().map(|l| [l[0] + point_off, l[1] + point_off]));
        out.line_cells
            .extend(m.line_cells.iter().map(|c| c + cell_off));
        out.vertices
            .extend(m.vertices.iter().map(|v| v + point_off));
        out.vertex_cells
            .extend(m.vertex_cells.iter().map(|c| c + cell_off));
        merge_arrays(&mut out.point_arrays, m.point_arrays, &point_names, bi == 0);
        merge_arrays(&mut out.cell_arrays, m.cell_arrays, &cell_names, bi == 0);
        if bi == 0 {
            out.field_arrays = m.field_arrays;
        }
        for (t, n) in &m.source.cell_types {
            *types.entry(*t).or_default() += n;
        }
        let s = &m.stats;
        out.stats.polygons_split += s.polygons_split;
        out.stats.triangles_from_splits += s.triangles_from_splits;
        out.stats.strips += s.strips;
        out.stats.degenerate_cells += s.degenerate_cells;
        out.stats.nonfinite_triangles += s.nonfinite_triangles;
        out.stats.ignored_cells += s.ignored_cells;
        out.stats.polygons_ear_clipped += s.polygons_ear_clipped;
        out.stats.polygons_fan_fallback += s.polygons_fan_fallback;
        out.stats.exterior_faces += s.exterior_faces;
        out.stats.interior_faces += s.interior_faces;
        if bi == 0 {
            out.source.dataset_kind = m.source.dataset_kind;
        }
        point_off += m.positions.len() as u32;
        cell_off += n_cells as u32;
        if bi == 0 {
            // The first block's points as they are (an `f32` store stays `f32` while the
            // others are `f32` too).
            out.positions = m.positions;
        } else {
            out.positions.extend_from(&m.positions);
        }
    }
    out.source.cell_types = types.into_iter().collect();
    out
}

/// Appends the arrays named in `keep` from `from` to `into` (the first block creates them).
fn merge_arrays(
    into: &mut Vec<DataArray>,
    from: Vec<DataArray>,
    keep: &[(String, usize)],
    first: bool,
) {
    for a in from {
        if !keep.iter().any(|(n, c)| *n == a.name && *c == a.components) {
            continue;
        }
        if first {
            into.push(a);
        } else if let Some(dst) = into
            .iter_mut()
            .find(|d| d.name == a.name && d.components == a.components)
        {
            dst.values.extend_from(a.values.as_slice());
        }
    }
}
