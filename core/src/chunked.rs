//! Chunked rendering: a mesh and its scene options in, the one-scene picture out, built and
//! drawn one range of triangles at a time and merged by the sort-last rule, so that the memory
//! beyond the mesh is one chunk's scene, whatever the mesh's size.
//!
//! # Why the bytes are the one-scene bytes
//! A scene of the whole mesh keeps, at every pixel, the fragment with the largest `(z, id)`
//! (ids number the triangles in mesh order; without the depth test the largest id), and the
//! pixel's colour depends on that winner alone ([`crate::composite`] gives the argument and
//! the merge rule, [`crate::composite::wins`]). A chunk is a range of the mesh's triangles: its
//! scene is built from a copy of the points they use (positions and every point array's
//! tuples) and those triangles re-indexed, so each point's device position, colour, normal and
//! shade are computed by the same code from the same values, and each triangle's winner in its
//! chunk carries its mesh index. Merging the chunks' winners by the rule gives the whole scene's
//! winners, and so its colours and depths.
//!
//! What depends on the whole mesh is computed on the whole mesh: vertex normals when the file
//! has none (handed to every chunk as a normals array), and the point-colour checks (a missing
//! array; a course-mode scalar outside the map, reported for the first such point of the mesh,
//! used or not, as one scene reports it; the count of clamped scalars).
//!
//! # When it applies
//! [`plan`] declines (the caller builds one scene) when one scene fits the limits, and for what
//! a chunk cannot reproduce: segments and drawn points, colours from cell data, traces (per
//! vertex shading), point arrays shorter than the points, or an index out of range (one scene
//! reports it). Opacity and edge overlays are the caller's to exclude (they are added to a
//! built scene).
//!
//! # Memory
//! Beyond the mesh: 4 bytes a point (the re-indexing table), one chunk's mesh and scene (at
//! most [`ChunkLimits::points`] points and [`ChunkLimits::triangles`] triangles), and the
//! merged picture's winners (8 bytes a pixel) beside two framebuffers.

use crate::composite::Partial;
use crate::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use crate::raster::fast::{FastStats, Renderer};
use crate::raster::RenderOptions;
use crate::scene::{
    build_scene_into, Association, ColorSource, Scene, SceneError, SceneOptions, SceneStats,
    ShadingMode,
};
use crate::storage::{Coords, Values};
use crate::Framebuffer;
use std::ops::Range;

/// Which meshes are drawn in chunks, and how big one chunk may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChunkLimits {
    /// Meshes of more triangles or more points than this are drawn in chunks (others as one
    /// scene).
    pub above: usize,
    /// Triangles per chunk, at most.
    pub triangles: usize,
    /// Distinct points per chunk (the corners of its triangles), at most.
    pub points: usize,
}

impl ChunkLimits {
    /// Chunks of `n` triangles on at most `n / 2` points (a closed surface has about twice as
    /// many triangles as points) for meshes of more than `n` triangles.
    pub fn of(n: usize) -> ChunkLimits {
        ChunkLimits {
            above: n,
            triangles: n,
            points: n.div_ceil(2),
        }
    }
}

impl Default for ChunkLimits {
    /// Meshes over 8M triangles, in chunks of 2^20 triangles on at most 2^19 points. One
    /// scene costs about 70 bytes a triangle beyond the mesh (80-byte points, the triangles
    /// copied, the front end's 32-byte points): 560 MB at 8M, where chunks would cost about a
    /// quarter more time (measured on the 4M torus: 0.38–0.47 s for the whole process as one
    /// scene, 0.53–0.59 s in 2 to 8 chunks). A chunk takes about 80 MB; at 20M triangles the
    /// whole process peaks at 42 bytes a triangle with these chunks (49 with chunks of 2M).
    fn default() -> Self {
        ChunkLimits {
            above: 8 << 20,
            triangles: 1 << 20,
            points: 1 << 19,
        }
    }
}

/// One chunk: a range of the mesh's triangles, and how many distinct points they use.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Part {
    /// Mesh triangles drawn by this chunk.
    pub triangles: Range<usize>,
    /// The distinct points of those triangles (copied into the chunk's scene).
    pub points: usize,
}

/// The name of the normals array a chunk gets when the mesh has none (computed on the whole
/// mesh); a name no file can give an array (NUL is not allowed in VTK names).
const COMPUTED_NORMALS: &str = "\0computed normals";

/// Marks a point no triangle of the current chunk uses yet.
const UNUSED: u32 = u32::MAX;

/// The chunks to draw `mesh` in, or `None` when one scene should be built instead (see the
/// module docs for when): runs of triangles in mesh order, each cut before the triangle that
/// would take it past either limit.
pub fn plan(mesh: &Mesh, opts: &SceneOptions, limits: ChunkLimits) -> Option<Vec<Part>> {
    let n = mesh.positions.len();
    let nt = mesh.triangles.len();
    let limits = ChunkLimits {
        triangles: limits.triangles.max(1),
        points: limits.points.max(3),
        ..limits
    };
    let big = nt > limits.above || n > limits.above;
    if !big || (nt <= limits.triangles && n <= limits.points) {
        return None;
    }
    let cell_colors = matches!(
        opts.colors,
        ColorSource::CellColors { .. }
            | ColorSource::Field {
                association: Association::Cell,
                ..
            }
    );
    if cell_colors
        || opts.keep_vertex_shading
        || !mesh.lines.is_empty()
        || !mesh.vertices.is_empty()
        || nt >= u32::MAX as usize
        || mesh.point_arrays.iter().any(|a| a.tuples() < n)
    {
        return None;
    }
    // `seen[k]` is the number (from 1) of the last chunk that uses point `k`.
    let mut seen = vec![0u32; n];
    let mut parts: Vec<Part> = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, t) in mesh.triangles.iter().enumerate() {
        if t.iter().any(|&k| k as usize >= n) {
            return None; // one scene reports the bad index
        }
        let mark = parts.len() as u32 + 1;
        let fresh = t
            .iter()
            .enumerate()
            .filter(|&(c, &k)| seen[k as usize] != mark && !t[..c].contains(&k))
            .count();
        if i > start && (i - start == limits.triangles || used + fresh > limits.points) {
            parts.push(Part {
                triangles: start..i,
                points: used,
            });
            (start, used) = (i, 0);
        }
        let mark = parts.len() as u32 + 1;
        for &k in t {
            if seen[k as usize] != mark {
                seen[k as usize] = mark;
                used += 1;
            }
        }
    }
    if nt > start {
        parts.push(Part {
            triangles: start..nt,
            points: used,
        });
    }
    // One part still leaves out the points no triangle uses.
    (parts.len() >= 2 || parts.iter().any(|p| p.points < n)).then_some(parts)
}

/// The merged picture and what building and drawing the chunks counted.
#[derive(Debug, Clone)]
pub struct ChunkedRender {
    /// The picture: the one-scene framebuffer's bytes and depths.
    pub framebuffer: Framebuffer,
    /// What building the scenes dropped, over the whole mesh (as one scene counts it).
    pub scene_stats: SceneStats,
    /// The chunks' render figures, summed (times, triangles, fragments; `fragments_kept` is the
    /// merged picture's covered pixels).
    pub fast: FastStats,
    /// Chunks drawn.
    pub parts: usize,
    /// Time spent building the chunks' scenes (the rest of the call is drawing and merging).
    pub build: std::time::Duration,
}

/// What a caller does to each chunk's mesh before its scene is built (e.g.
/// [`crate::framing::OrthoMap::apply`], the orthographic view's map to device coordinates):
/// the one scene is then the scene of the whole mesh so mapped.
pub type MapChunk<'a> = &'a (dyn Fn(&mut Mesh) + Sync);

/// Builds and draws `parts` (from [`plan`]) of `mesh` with `renderer`, merging them: the bytes
/// and depths of one scene of the mesh (mapped by `map`, when given) drawn by
/// [`Renderer::render`]. A scene error is the one scene's error (a course-mode scalar names its
/// point in the mesh).
pub fn render_parts(
    mesh: &Mesh,
    opts: &SceneOptions,
    render: &RenderOptions,
    renderer: &Renderer,
    parts: &[Part],
    map: Option<MapChunk>,
) -> Result<ChunkedRender, SceneError> {
    let n = mesh.positions.len();
    // One scene's errors in its order: the size, then the colour arrays and a course-mode
    // scalar outside the map (the first in the mesh, used or not), checked here on the whole
    // mesh, with its count of clamped scalars.
    let size_ok = (1..=32768).contains(&opts.width) && (1..=32768).contains(&opts.height);
    if !size_ok {
        return Err(SceneError::BadSize(opts.width, opts.height));
    }
    let clamped = crate::scene::check_point_colors(mesh, opts)?;
    let computed = (opts.shading != ShadingMode::None
        && mesh.point_normals().filter(|a| a.tuples() >= n).is_none())
    .then(|| {
        // From the positions the one scene sees: mapped, when a map is given.
        let normals = match map {
            None => crate::normals::vertex_normals(&mesh.positions, &mesh.triangles),
            Some(map) => {
                let mut mapped = Mesh {
                    positions: mesh.positions.clone(),
                    ..Mesh::default()
                };
                map(&mut mapped);
                crate::normals::vertex_normals(&mapped.positions, &mesh.triangles)
            }
        };
        DataArray {
            name: COMPUTED_NORMALS.to_string(),
            kind: ArrayKind::Normals,
            data_type: ScalarType::F64,
            components: 3,
            values: normals.into_iter().flatten().collect(),
        }
    });

    let mut merged = Partial::empty(opts.width, opts.height, render.background);
    let mut sub = Mesh::default();
    let mut scene = Scene::default();
    let mut fb = Framebuffer::new(0, 0);
    let mut ids: Vec<u32> = Vec::new();
    let mut local = vec![UNUSED; n];
    let mut gather: Vec<u32> = Vec::new();
    let mut stats = SceneStats {
        input_triangles: mesh.triangles.len(),
        clamped_scalars: clamped,
        computed_normals: computed.is_some(),
        ..SceneStats::default()
    };
    let mut fast = FastStats::default();
    let mut build = std::time::Duration::ZERO;
    for part in parts {
        let t = std::time::Instant::now();
        part_mesh(mesh, part, (&mut local, &mut gather), &mut sub);
        if let Some(map) = map {
            map(&mut sub);
        }
        if let Some(normals) = &computed {
            // After the map: these normals are of the mapped positions already.
            sub.point_arrays.insert(0, gathered(normals, &gather));
        }
        let built = build_scene_into(&mut scene, &sub, opts);
        build += t.elapsed();
        built?;
        stats.behind_eye += scene.stats.behind_eye;
        stats.nonfinite += scene.stats.nonfinite;
        let f = renderer.render_with_ids(&scene, render, &mut fb, &mut ids);
        add_stats(&mut fast, &f);
        // Local id `j` is the scene's triangle `j - 1`, mesh triangle
        // `part.triangles.start + source_ids[j - 1]`; global ids are that plus one.
        let first = part.triangles.start as u64 + 1;
        let source = &scene.source_ids;
        let global = |j: u32| first + u64::from(source[j as usize - 1]);
        merged.absorb(&fb, &ids, global, render.depth_test);
    }
    fast.fragments_kept = merged.ids.iter().filter(|&&g| g != 0).count() as u64;
    Ok(ChunkedRender {
        framebuffer: merged.into_framebuffer(),
        scene_stats: stats,
        fast,
        parts: parts.len(),
        build,
    })
}

/// `mesh`'s part `part` as a mesh of its own, into `out` (allocations reused): the distinct
/// points of its triangles in order of first use, every point array's tuples for them, and its
/// triangles re-indexed to them. Nothing else (no cells, lines or fields: [`plan`] declines the
/// meshes that need them). `local` (every entry [`UNUSED`] on entry and on return) is scratch;
/// `gather` receives the mesh index of each of the part's points.
fn part_mesh(
    mesh: &Mesh,
    part: &Part,
    (local, gather): (&mut [u32], &mut Vec<u32>),
    out: &mut Mesh,
) {
    gather.clear();
    out.triangles.clear();
    for t in &mesh.triangles[part.triangles.clone()] {
        out.triangles.push(t.map(|k| {
            let slot = &mut local[k as usize];
            if *slot == UNUSED {
                *slot = gather.len() as u32;
                gather.push(k);
            }
            *slot
        }));
    }
    for &k in gather.iter() {
        local[k as usize] = UNUSED;
    }
    gather_coords(&mesh.positions, gather, &mut out.positions);
    out.point_arrays.truncate(mesh.point_arrays.len());
    for (j, a) in mesh.point_arrays.iter().enumerate() {
        match out.point_arrays.get_mut(j) {
            Some(o) => gather_into(a, gather, o),
            None => out.point_arrays.push(gathered(a, gather)),
        }
    }
}

/// Array `a`'s tuples at `gather`, as a new array.
fn gathered(a: &DataArray, gather: &[u32]) -> DataArray {
    let mut out = DataArray {
        name: String::new(),
        kind: a.kind,
        data_type: a.data_type,
        components: a.components,
        values: a.values.empty_like(),
    };
    gather_into(a, gather, &mut out);
    out
}

/// Array `a`'s tuples at `gather`, into `out` (its allocations reused), in `a`'s storage width.
fn gather_into(a: &DataArray, gather: &[u32], out: &mut DataArray) {
    out.name.clone_from(&a.name);
    out.kind = a.kind;
    out.data_type = a.data_type;
    out.components = a.components;
    let c = a.components;
    match &a.values {
        Values::F64(v) => pick(v, gather, c, out.values.make_f64_mut()),
        Values::F32(v) => {
            if !matches!(out.values, Values::F32(_)) {
                out.values = Values::F32(Vec::new());
            }
            let Values::F32(o) = &mut out.values else {
                unreachable!("made f32 above")
            };
            pick(v, gather, c, o);
        }
    }
}

/// The points at `gather`, into `out` (its allocation reused), in `src`'s storage width.
fn gather_coords(src: &Coords, gather: &[u32], out: &mut Coords) {
    match src {
        Coords::F64(v) => pick(v, gather, 1, out.make_f64_mut()),
        Coords::F32(v) => {
            if !out.is_f32() {
                *out = Coords::new_f32();
            }
            let Coords::F32(o) = out else {
                unreachable!("made f32 above")
            };
            pick(v, gather, 1, o);
        }
    }
}

/// The tuples of `stride` elements of `src` at `gather`, into `out` (cleared first).
fn pick<T: Copy>(src: &[T], gather: &[u32], stride: usize, out: &mut Vec<T>) {
    out.clear();
    for &k in gather {
        let k = k as usize;
        out.extend_from_slice(&src[k * stride..(k + 1) * stride]);
    }
}

/// Adds one chunk's render figures to the running sums.
fn add_stats(sum: &mut FastStats, f: &FastStats) {
    sum.setup += f.setup;
    sum.raster += f.raster;
    sum.shade += f.shade;
    sum.bands += f.bands;
    sum.total += f.total;
    sum.threads = f.threads;
    sum.triangles_input += f.triangles_input;
    sum.band_height = f.band_height;
    sum.triangles_culled += f.triangles_culled;
    sum.triangles_nonfinite += f.triangles_nonfinite;
    sum.triangles_rasterized += f.triangles_rasterized;
    sum.fragments_tested += f.fragments_tested;
    sum.minor_faults += f.minor_faults;
}
