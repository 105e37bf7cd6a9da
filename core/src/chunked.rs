//! Chunked rendering: a mesh and its scene options in, the one-scene picture out, built and
//! drawn one range of triangles at a time and merged by the sort-last rule, so that the memory
//! beyond the mesh is one chunk's scene, whatever the mesh's size.
//!
//! # Why the bytes are the one-scene bytes
//! A scene of the whole mesh keeps, at every pixel, the fragment with the largest `(z, id)`
//! (ids number the triangles in mesh order; without the depth test the largest id), and the
//! pixel's colour depends on that winner alone ([`crate::composite`] gives the argument and
//! the merge rule, [`crate::composite::wins`]). A chunk is a range of the mesh's triangles with
//! a range of its points: its scene is built from a copy of those points (their positions and
//! every point array's tuples) and those triangles re-indexed, so each point's device position,
//! colour, normal and shade are computed by the same code from the same values, and each
//! triangle's winner in its chunk carries its mesh index. Merging the chunks' winners by the
//! rule gives the whole scene's winners, and so its colours and depths.
//!
//! What depends on the whole mesh is computed on the whole mesh: vertex normals when the file
//! has none (handed to every chunk as a normals array), the count of clamped scalars. The
//! chunks' point ranges tile `0..points` in order, so every point is evaluated (a course-mode
//! scalar outside the map is reported for the first such point, as one scene reports it).
//!
//! # When it applies
//! [`plan`] declines (the caller builds one scene) when one scene fits the limits, and for what
//! a chunk cannot reproduce: segments and drawn points, colours from cell data, traces (per
//! vertex shading), point arrays shorter than the points, an index out of range (one scene
//! reports it), or triangles whose point ranges are so scattered that chunks would not save
//! memory. Opacity and edge overlays are the caller's to exclude (they are added to a built
//! scene).

use crate::composite::wins;
use crate::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use crate::raster::fast::{FastStats, Renderer};
use crate::raster::RenderOptions;
use crate::scene::{
    build_scene_into, Association, ColorSource, Scene, SceneError, SceneOptions, SceneStats,
    ShadingMode,
};
use crate::Framebuffer;
use rayon::prelude::*;
use std::ops::Range;

/// How big one chunk may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChunkLimits {
    /// Triangles per chunk, at most.
    pub triangles: usize,
    /// Points per chunk (the span of the point indices its triangles use), at most.
    pub points: usize,
}

impl Default for ChunkLimits {
    /// 2^21 triangles and 2^20 points: a chunk's scene is about 100 MB (80-byte points, the
    /// triangles copied twice, the front end's 32-byte points), and a mesh of up to 2M triangles
    /// on 1M points (the torus 4M benchmark has 2M points) is one scene as before.
    fn default() -> Self {
        ChunkLimits {
            triangles: 1 << 21,
            points: 1 << 20,
        }
    }
}

/// One chunk: a range of the mesh's triangles and the range of points it is built from (every
/// index of those triangles lies in it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Part {
    /// Mesh triangles drawn by this chunk.
    pub triangles: Range<usize>,
    /// Mesh points copied into this chunk's scene.
    pub points: Range<usize>,
}

/// The name of the normals array a chunk gets when the mesh has none (computed on the whole
/// mesh); a name no file can give an array (NUL is not allowed in VTK names).
const COMPUTED_NORMALS: &str = "\0computed normals";

/// The chunks to draw `mesh` in, or `None` when one scene should be built instead (see the
/// module docs for when).
pub fn plan(mesh: &Mesh, opts: &SceneOptions, limits: ChunkLimits) -> Option<Vec<Part>> {
    let n = mesh.positions.len();
    let nt = mesh.triangles.len();
    let limits = ChunkLimits {
        triangles: limits.triangles.max(1),
        points: limits.points.max(3),
    };
    if nt <= limits.triangles && n <= limits.points {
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
    let mut parts: Vec<Part> = Vec::new();
    let mut start = 0;
    let (mut lo, mut hi) = (usize::MAX, 0usize);
    let cut = |parts: &mut Vec<Part>, tris: Range<usize>, lo: usize, hi: usize| {
        // Tile the points: begin where the previous chunk ended (or lower, when this chunk's
        // triangles reach back), so that points no triangle uses are evaluated too.
        let from = parts.last().map_or(0, |p| p.points.end.min(lo));
        let to = (hi + 1).max(parts.last().map_or(0, |p| p.points.end));
        parts.push(Part {
            triangles: tris,
            points: from..to,
        });
    };
    for (i, t) in mesh.triangles.iter().enumerate() {
        let tlo = t[0].min(t[1]).min(t[2]) as usize;
        let thi = t[0].max(t[1]).max(t[2]) as usize;
        if thi >= n {
            return None; // one scene reports the bad index
        }
        let (nlo, nhi) = (lo.min(tlo), hi.max(thi));
        if i > start && (i - start == limits.triangles || nhi - nlo + 1 > limits.points) {
            cut(&mut parts, start..i, lo, hi);
            start = i;
            (lo, hi) = (tlo, thi);
        } else {
            (lo, hi) = (nlo, nhi);
        }
    }
    if nt > start {
        cut(&mut parts, start..nt, lo, hi);
    }
    match parts.last_mut() {
        Some(last) => last.points.end = n,
        None => return None,
    }
    // Scattered indices (or many points no triangle uses) make chunks as big as the mesh, or
    // copy each point many times over.
    let too_big = parts.iter().any(|p| p.points.len() > 2 * limits.points);
    let copied: usize = parts.iter().map(|p| p.points.len()).sum();
    if parts.len() < 2 || too_big || copied > 4 * n {
        return None;
    }
    Some(parts)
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
}

/// Builds and draws `parts` (from [`plan`]) of `mesh` with `renderer`, merging them: the bytes
/// and depths of one scene of the mesh drawn by [`Renderer::render`]. A scene error is the
/// one scene's error (a course-mode scalar names its point in the mesh).
pub fn render_parts(
    mesh: &Mesh,
    opts: &SceneOptions,
    render: &RenderOptions,
    renderer: &Renderer,
    parts: &[Part],
) -> Result<ChunkedRender, SceneError> {
    let n = mesh.positions.len();
    let computed = (opts.shading != ShadingMode::None
        && mesh.point_normals().filter(|a| a.tuples() >= n).is_none())
    .then(|| {
        let normals = crate::normals::vertex_normals(&mesh.positions, &mesh.triangles);
        DataArray {
            name: COMPUTED_NORMALS.to_string(),
            kind: ArrayKind::Normals,
            data_type: ScalarType::F64,
            components: 3,
            values: normals.into_iter().flatten().collect(),
        }
    });

    let (width, height) = (opts.width, opts.height);
    let mut merged = Framebuffer {
        width,
        height,
        rgb: Vec::new(),
        depth: Vec::new(),
    };
    let mut merged_ids: Vec<u64> = Vec::new();
    let mut sub = Mesh::default();
    let mut scene = Scene::default();
    let mut fb = Framebuffer::new(0, 0);
    let mut ids: Vec<u32> = Vec::new();
    let mut stats = SceneStats {
        input_triangles: mesh.triangles.len(),
        computed_normals: computed.is_some(),
        ..SceneStats::default()
    };
    let mut fast = FastStats::default();
    let mut any_clamped = false;
    for (k, part) in parts.iter().enumerate() {
        part_mesh(mesh, part, computed.as_ref(), &mut sub);
        build_scene_into(&mut scene, &sub, opts).map_err(|e| match e {
            SceneError::ScalarOutOfRange {
                point,
                name,
                value,
                lo,
                hi,
            } => SceneError::ScalarOutOfRange {
                point: point + part.points.start,
                name,
                value,
                lo,
                hi,
            },
            e => e,
        })?;
        stats.behind_eye += scene.stats.behind_eye;
        stats.nonfinite += scene.stats.nonfinite;
        any_clamped |= scene.stats.clamped_scalars > 0;
        let f = renderer.render_with_ids(&scene, render, &mut fb, &mut ids);
        add_stats(&mut fast, &f);
        // Local id `j` is the scene's triangle `j - 1`, mesh triangle
        // `part.triangles.start + source_ids[j - 1]`; global ids are that plus one.
        let first = part.triangles.start as u64 + 1;
        let source = &scene.source_ids;
        if k == 0 {
            merged.rgb = std::mem::take(&mut fb.rgb);
            merged.depth = std::mem::take(&mut fb.depth);
            merged_ids.clear();
            merged_ids.extend(ids.iter().map(|&j| {
                if j == 0 {
                    0
                } else {
                    first + u64::from(source[j as usize - 1])
                }
            }));
            continue;
        }
        let depth_test = render.depth_test;
        merged
            .rgb
            .par_chunks_mut(3 * width.max(1))
            .zip(merged.depth.par_chunks_mut(width.max(1)))
            .zip(merged_ids.par_chunks_mut(width.max(1)))
            .enumerate()
            .for_each(|(row, ((rgb, depth), gids))| {
                let at = row * width;
                for c in 0..width {
                    let j = ids[at + c];
                    if j == 0 {
                        continue;
                    }
                    let gid = first + u64::from(source[j as usize - 1]);
                    let z = fb.depth[at + c];
                    if wins(depth_test, (z, gid), (depth[c], gids[c])) {
                        rgb[3 * c..3 * c + 3].copy_from_slice(&fb.rgb[3 * (at + c)..][..3]);
                        depth[c] = z;
                        gids[c] = gid;
                    }
                }
            });
    }
    fast.fragments_kept = merged_ids.iter().filter(|&&g| g != 0).count() as u64;
    if any_clamped {
        // Chunks share their border points: count over the mesh, as one scene does.
        stats.clamped_scalars = crate::scene::clamped_points(mesh, opts)?;
    }
    Ok(ChunkedRender {
        framebuffer: merged,
        scene_stats: stats,
        fast,
        parts: parts.len(),
    })
}

/// `mesh`'s part `part` as a mesh of its own, into `out` (allocations reused): the part's
/// points and every point array's tuples for them (the computed normals first, when given),
/// its triangles re-indexed to the part's points. Nothing else (no cells, lines or fields:
/// [`plan`] declines the meshes that need them).
fn part_mesh(mesh: &Mesh, part: &Part, computed: Option<&DataArray>, out: &mut Mesh) {
    let base = part.points.start;
    out.positions.clear();
    out.positions
        .extend_from_slice(&mesh.positions[part.points.clone()]);
    out.triangles.clear();
    let shift = base as u32;
    out.triangles.extend(
        mesh.triangles[part.triangles.clone()]
            .iter()
            .map(|t| t.map(|k| k - shift)),
    );
    let arrays = computed.into_iter().chain(&mesh.point_arrays);
    out.point_arrays
        .truncate(computed.is_some() as usize + mesh.point_arrays.len());
    for (k, a) in arrays.enumerate() {
        let values = &a.values[base * a.components..part.points.end * a.components];
        match out.point_arrays.get_mut(k) {
            Some(o) => {
                o.name.clone_from(&a.name);
                o.kind = a.kind;
                o.data_type = a.data_type;
                o.components = a.components;
                o.values.clear();
                o.values.extend_from_slice(values);
            }
            None => out.point_arrays.push(DataArray {
                name: a.name.clone(),
                kind: a.kind,
                data_type: a.data_type,
                components: a.components,
                values: values.to_vec(),
            }),
        }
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
