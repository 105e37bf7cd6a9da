//! One call per front-end operation, shared by the command line and the Python bindings: a mesh
//! and a [`ViewSpec`] in, the scene or the image (top row first) out; a course project's choices
//! in, the course's image out. Front ends parse their own arguments and print their own errors;
//! everything between is here, so that the same options give the same bytes everywhere.

use crate::chunked::{ChunkLimits, ChunkedRender};
use crate::color_map::ColorMap;
use crate::course::{self, Edition};
use crate::dataset::DataSet;
use crate::framing::{FramingError, ViewSpec};
use crate::io::image::ImageFormat;
use crate::io::image::RgbImage;
use crate::io::ReadError;
use crate::overlay::{text_color_for, BarPosition, Overlay, ScalarBar};
use crate::render::{render, RenderOptions, RenderPath};
use crate::scene::{build_scene, ColorSource, Scene, SceneError, SceneOptions};
use crate::Mesh;
use std::path::Path;

/// Everything that can stop a front-end operation. Displayed as the command line prints it: the
/// error, then (through [`std::error::Error::source`]) its causes, each a `: `-separated part.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The view cannot be set up for this mesh (no such array, a camera without a vertical, ...).
    #[error(transparent)]
    Framing(#[from] FramingError),
    /// The scene could not be built (its cause is the source).
    #[error("building the scene")]
    Scene(#[source] SceneError),
    /// A mesh file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A choice outside what the operation accepts (the message says which and why).
    #[error("{0}")]
    Invalid(String),
    /// A contour could not be made (`what`: the input and the array).
    #[error("{what}")]
    Contour {
        /// The input and the array, e.g. `mesh.vtk: contour of "T"`.
        what: String,
        /// Why.
        #[source]
        source: crate::geometry::contour::ContourError,
    },
}

/// The demo scene's grid resolutions (cells per axis).
pub const DEMO_RESOLUTIONS: std::ops::RangeInclusive<usize> = 8..=2048;

/// The built-in demo scene's mesh (`meshshot render` without an input), `resolution` grid cells
/// per axis ([`DEMO_RESOLUTIONS`]; the command line's default is 96).
pub fn demo_mesh(resolution: usize) -> Result<Mesh, ApiError> {
    if !DEMO_RESOLUTIONS.contains(&resolution) {
        return Err(ApiError::Invalid(format!(
            "resolution {resolution}: the demo scene's grid must have {} to {} cells per axis",
            DEMO_RESOLUTIONS.start(),
            DEMO_RESOLUTIONS.end()
        )));
    }
    Ok(crate::framing::demo_mesh(resolution))
}

/// The scene and render options of a general render (`meshshot render`): the spec checked and
/// framed on the mesh, then the mesh turned into device-space triangles.
pub fn view_scene(mesh: &Mesh, spec: &ViewSpec) -> Result<(Scene, RenderOptions), ApiError> {
    // As the command line: `prepare` gives the perspective scene of `general_options`, or the
    // mesh moved into pixel space for an orthographic view.
    let prepared = crate::framing::prepare(mesh, spec)?;
    let mut scene = build_scene(&prepared.mesh, &prepared.scene).map_err(ApiError::Scene)?;
    crate::framing::dress_scene(&mut scene, &prepared.mesh, spec);
    Ok((scene, prepared.render))
}

/// A general render of `mesh` drawn in chunks ([`crate::chunked`]) on the fast path with
/// `threads` workers: the picture [`view_scene`] and the fast path give, byte for byte, in the
/// memory of one chunk beyond the mesh (an orthographic view maps each chunk, not a copy of the
/// mesh). `None` when one scene is to be built instead: the mesh fits `limits`, or its scene
/// carries what a chunk cannot (edges, translucency; see [`crate::chunked::plan`]).
pub fn view_in_chunks(
    mesh: &Mesh,
    spec: &ViewSpec,
    threads: usize,
    limits: ChunkLimits,
) -> Option<Result<ChunkedRender, ApiError>> {
    if spec.edges.is_some() || spec.opacity < 1.0 {
        return None;
    }
    let view = match crate::framing::prepare_view(mesh, spec) {
        Ok(v) => v,
        Err(e) => return Some(Err(e.into())),
    };
    let parts = crate::chunked::plan(mesh, &view.scene, limits)?;
    let ortho = view.ortho;
    let map = |m: &mut Mesh| {
        if let Some(o) = &ortho {
            o.apply(m)
        }
    };
    let renderer = crate::render::renderer_for(threads);
    Some(
        crate::chunked::render_parts(
            mesh,
            &view.scene,
            &view.render,
            &renderer,
            &parts,
            Some(&map),
        )
        .map_err(ApiError::Scene),
    )
}

/// A general render of `mesh` as `meshshot render` makes it, on the chosen path: the image, top
/// row first (the framebuffer's rows flipped), the bytes the command line encodes.
pub fn render_view(mesh: &Mesh, spec: &ViewSpec, path: RenderPath) -> Result<RgbImage, ApiError> {
    let (scene, render_opts) = view_scene(mesh, spec)?;
    Ok(RgbImage::from_framebuffer(&render(
        &scene,
        &render_opts,
        path,
    )))
}

/// What a picture's overlay asks for, as a front end's options give it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OverlaySpec {
    /// Text centred along the top edge.
    pub title: Option<String>,
    /// Whether to draw the scalar bar of the colouring scalar.
    pub scalar_bar: bool,
    /// Where the scalar bar goes.
    pub position: BarPosition,
    /// The scalar bar's labelled values (3 to 7: the front end checks them in its own words).
    pub ticks: usize,
    /// The colour of the text, ticks and frame; `None`: black or white, whichever reads on the
    /// background ([`text_color_for`]).
    pub text_color: Option<[u8; 3]>,
}

/// Why an overlay could not be assembled. The front ends word [`OverlayError::NoScalar`]
/// themselves (it names their flag or keyword).
#[derive(Debug, thiserror::Error)]
pub enum OverlayError<E> {
    /// Finding the colouring scalar failed (the caller's error).
    #[error(transparent)]
    Source(E),
    /// A scalar bar was asked for, but nothing is coloured by a scalar (a solid colour or a
    /// colour array).
    #[error("the scalar bar needs a mesh coloured by a scalar")]
    NoScalar,
}

/// The overlay `spec` asks for on a picture of `background` (`render`, `movie` and the Python
/// `render`): `bar_source` gives the colouring scalar's name and map ([`scalar_bar_source`],
/// [`field_source`]), and is called only when the scalar bar is asked for.
///
/// [`scalar_bar_source`]: crate::framing::scalar_bar_source
pub fn overlay<E>(
    spec: OverlaySpec,
    background: [u8; 3],
    bar_source: impl FnOnce() -> Result<Option<(String, ColorMap)>, E>,
) -> Result<Overlay, OverlayError<E>> {
    let scalar_bar = if spec.scalar_bar {
        let (title, map) = bar_source()
            .map_err(OverlayError::Source)?
            .ok_or(OverlayError::NoScalar)?;
        Some(ScalarBar {
            title,
            map,
            position: spec.position,
            ticks: spec.ticks,
        })
    } else {
        None
    };
    Ok(Overlay {
        title: spec.title,
        scalar_bar,
        text_color: spec
            .text_color
            .unwrap_or_else(|| text_color_for(background)),
    })
}

/// The scalar bar's subject for a picture of several inputs: the first input coloured by an
/// array through a colour map, its array's name and map (`None`: no input is).
pub fn field_source(sources: &[ColorSource]) -> Option<(String, ColorMap)> {
    sources.iter().find_map(|c| match c {
        ColorSource::Field { name, map, .. } => Some((name.clone(), map.clone())),
        _ => None,
    })
}

/// The folder part of a path (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// An output image path, checked before any work: `.png`, `.pnm` or `.ppm`, in a folder that
/// exists (no folder is created for an output file). The command line's rule and wording.
pub fn check_image_output(path: &Path) -> Result<ImageFormat, ApiError> {
    let format = ImageFormat::from_path(path).ok_or_else(|| {
        ApiError::Invalid(format!(
            "{}: unknown image format (the extension picks it: .png, .pnm or .ppm)",
            path.display()
        ))
    })?;
    let dir = folder_of(path);
    if !dir.is_dir() {
        return Err(ApiError::Invalid(format!(
            "{}: the folder {} does not exist (meshshot creates no folder for an output file: create it first)",
            path.display(),
            dir.display()
        )));
    }
    Ok(format)
}

/// Bytes one rendered pixel costs on its way to a file: the framebuffer (3 colour + 8 depth),
/// the image in file order (3) and the encoded file (at most about 3).
pub const BYTES_PER_PIXEL: u64 = 17;

/// Refuses an image that cannot fit, before anything is allocated: its estimate against the
/// memory available (Linux: MemAvailable) and against what the allocator grants (a fallible
/// reservation, released at once), so that a huge size is an error, not an abort.
pub fn check_image_memory(width: usize, height: usize) -> Result<(), ApiError> {
    let bytes = (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(BYTES_PER_PIXEL);
    let gb = |b: u64| b as f64 / 1e9;
    if let Some(avail) = available_memory() {
        if bytes > avail {
            return Err(ApiError::Invalid(format!(
                "a {width}x{height} image needs about {:.1} GB ({BYTES_PER_PIXEL} bytes per pixel), and {:.1} GB of memory is available: choose a smaller size",
                gb(bytes),
                gb(avail)
            )));
        }
    }
    let granted = usize::try_from(bytes).ok().and_then(|b| {
        let mut v: Vec<u8> = Vec::new();
        v.try_reserve_exact(b).ok()
    });
    if granted.is_none() {
        return Err(ApiError::Invalid(format!(
            "a {width}x{height} image needs about {:.1} GB ({BYTES_PER_PIXEL} bytes per pixel), which cannot be allocated here: choose a smaller size",
            gb(bytes)
        )));
    }
    Ok(())
}

/// MemAvailable from /proc/meminfo, in bytes (Linux only).
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The isosurfaces of a point scalar of `sets` at `values` instead of their surface (`render
/// --contour`): `array` names the scalar (`None`: the first one-component point array); `name`
/// names the input in errors. An empty contour is an error.
pub fn contour_mesh(
    sets: &[DataSet],
    name: &str,
    array: Option<&str>,
    values: &[f64],
) -> Result<Mesh, ApiError> {
    let array = match array {
        Some(a) => a.to_string(),
        None => sets
            .iter()
            .flat_map(|s| &s.point_arrays)
            .find(|a| a.components == 1)
            .map(|a| a.name.clone())
            .ok_or_else(|| {
                ApiError::Invalid(format!(
                    "{name}: contour needs a point scalar, and it has none"
                ))
            })?,
    };
    let mesh = crate::geometry::contour::contour_datasets(sets, &array, values).map_err(|e| {
        ApiError::Contour {
            what: format!("{name}: contour of {array:?}"),
            source: e,
        }
    })?;
    if mesh.triangles.is_empty() && mesh.lines.is_empty() {
        return Err(ApiError::Invalid(format!(
            "{name}: the contour of {array:?} at {values:?} is empty (no cell crosses those values)"
        )));
    }
    Ok(mesh)
}

/// The course's projects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CourseProject {
    /// Colour stripes, 1024x1350 (no input).
    P1a,
    /// 100 generated triangles (2016 edition), no depth test (no input).
    P1b,
    /// Pixel-space triangles, flat colour from `color_nodal`, 1786x1344.
    P1c,
    /// Pixel-space triangles, colour map, interpolation, z-buffer.
    P1d,
    /// 2016: per-pixel Phong, screen space; 2019/2021: the camera, no shading.
    P1e,
    /// The camera plus shading.
    P1f,
}

crate::named::named_enum!(CourseProject, "course project", {
    P1a => "1a",
    P1b => "1b",
    P1c => "1c",
    P1d => "1d",
    P1e => "1e",
    P1f => "1f",
});

impl CourseProject {
    /// True for the projects drawn from an input mesh (1C to 1F).
    pub fn needs_input(self) -> bool {
        !matches!(self, CourseProject::P1a | CourseProject::P1b)
    }
}

/// A course image's choices (`meshshot course`'s options that decide pixels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CourseSpec {
    /// Which project.
    pub project: CourseProject,
    /// The edition whose rules 1E and 1F follow.
    pub edition: Edition,
    /// 1D only: 1 = vertex-0 colour, no depth test; 2 = with the z-buffer; 3 = the full 1D.
    pub phase: u8,
    /// 1E / 1F: the camera frame.
    pub frame: i64,
    /// 1E / 1F: frames on the camera path.
    pub frames: i64,
}

impl Default for CourseSpec {
    fn default() -> Self {
        CourseSpec {
            project: CourseProject::P1a,
            edition: Edition::E2016,
            phase: 3,
            frame: 0,
            frames: 1000,
        }
    }
}

/// The scene and render options of a course project drawn from a mesh (1B to 1F): `input` is
/// the project's mesh (1C to 1F; 1B makes its own and ignores it). `None` for 1A, which has no
/// scene ([`course_image`] draws it).
pub fn course_scene(
    spec: &CourseSpec,
    input: Option<Mesh>,
) -> Result<Option<(Mesh, SceneOptions, RenderOptions)>, ApiError> {
    use CourseProject::*;
    if !(1..=3).contains(&spec.phase) {
        return Err(ApiError::Invalid(format!(
            "phase {}: project 1d has phases 1, 2 and 3",
            spec.phase
        )));
    }
    if spec.frames < 1 {
        return Err(ApiError::Invalid(format!(
            "frames {}: the camera path needs at least 1 frame",
            spec.frames
        )));
    }
    if matches!(spec.project, P1e | P1f) && (spec.frame < 0 || spec.frame > spec.frames) {
        return Err(ApiError::Invalid(format!(
            "frame {} is outside 0..={}",
            spec.frame, spec.frames
        )));
    }
    let mesh = match (spec.project.needs_input(), input) {
        (false, _) => None,
        (true, Some(m)) => Some(m),
        (true, None) => {
            return Err(ApiError::Invalid(format!(
                "course project {} needs an input mesh (the project's mesh)",
                spec.project
            )))
        }
    };
    let mesh_of = |m: Option<Mesh>| m.expect("checked above: the project has its input");
    Ok(Some(match spec.project {
        P1a => return Ok(None),
        P1b => (
            course::project_1b_mesh(),
            course::project_1b_options(),
            course::no_depth_test(),
        ),
        P1c => {
            let (o, r) = course::project_1c();
            (mesh_of(mesh), o, r)
        }
        P1d => {
            let (mut o, r) = course::project_1d(spec.phase);
            let mesh = mesh_of(mesh);
            o.colors = course::course_colors(&mesh);
            (mesh, o, r)
        }
        P1e => {
            let mesh = mesh_of(mesh);
            let o = course::project_1e(&mesh, spec.edition, spec.frame, spec.frames);
            (mesh, o, RenderOptions::default())
        }
        P1f => {
            let mesh = mesh_of(mesh);
            let o = course::project_1f(&mesh, spec.edition, spec.frame, spec.frames);
            (mesh, o, RenderOptions::default())
        }
    }))
}

/// A course project's image as `meshshot course` makes it (top row first), on the chosen path.
pub fn course_image(
    spec: &CourseSpec,
    input: Option<Mesh>,
    path: RenderPath,
) -> Result<RgbImage, ApiError> {
    let fb = match course_scene(spec, input)? {
        None => course::project_1a(),
        Some((mesh, opts, render_opts)) => {
            let scene = build_scene(&mesh, &opts).map_err(ApiError::Scene)?;
            render(&scene, &render_opts, path)
        }
    };
    Ok(RgbImage::from_framebuffer(&fb))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::framing::{general_options, CameraSpec};

    /// The message a front end prints: the error and its causes, `: `-separated.
    fn chain(e: &dyn std::error::Error) -> String {
        let mut s = e.to_string();
        let mut cur = e.source();
        while let Some(c) = cur {
            s.push_str(&format!(": {c}"));
            cur = c.source();
        }
        s
    }

    #[test]
    fn render_view_is_the_flipped_framebuffer_of_the_general_path() {
        let mesh = demo_mesh(8).unwrap();
        let spec = ViewSpec {
            width: 40,
            height: 30,
            ..ViewSpec::default()
        };
        let img = render_view(&mesh, &spec, RenderPath::Fast { threads: 2 }).unwrap();
        let (opts, r) = general_options(&mesh, &spec).unwrap();
        let fb = crate::render::render_plain(&build_scene(&mesh, &opts).unwrap(), &r);
        assert_eq!((img.width, img.height), (40, 30));
        // Row 0 of the image is the framebuffer's top row (its row 29).
        for row in 0..30 {
            for col in 0..40 {
                assert_eq!(img.get(col, row), fb.get(col, 29 - row), "({col}, {row})");
            }
        }
        assert!(fb.non_black() > 0, "the demo scene draws something");
    }

    #[test]
    fn errors_read_as_the_command_line_prints_them() {
        assert!(demo_mesh(7).is_err() && demo_mesh(2049).is_err() && demo_mesh(8).is_ok());
        let mesh = demo_mesh(8).unwrap();
        let spec = ViewSpec {
            camera: CameraSpec::Explicit {
                eye: [0.0, 0.0, 1.0],
                focus: [0.0, 0.0, 1.0],
                up: [0.0, 1.0, 0.0],
                angle: 30.0,
            },
            ..ViewSpec::default()
        };
        let e = render_view(&mesh, &spec, RenderPath::Plain).unwrap_err();
        assert_eq!(
            chain(&e),
            "the camera's eye and focus coincide (or are too close to tell apart)"
        );
        let e = course_image(&CourseSpec::default(), None, RenderPath::Plain);
        assert!(e.is_ok(), "1a needs no input");
        let spec = CourseSpec {
            project: CourseProject::P1d,
            ..CourseSpec::default()
        };
        let e = course_image(&spec, None, RenderPath::Plain).unwrap_err();
        assert_eq!(
            chain(&e),
            "course project 1d needs an input mesh (the project's mesh)"
        );
    }

    #[test]
    fn overlay_asks_for_the_bar_source_only_with_a_scalar_bar() {
        let map = crate::color_map::ColorMap::course();
        let plain = OverlaySpec {
            title: Some("T".into()),
            ticks: 5,
            ..OverlaySpec::default()
        };
        let o = overlay(plain.clone(), [255, 255, 255], || -> Result<_, ()> {
            panic!("no scalar bar was asked for")
        })
        .unwrap();
        // Rec. 601 luma of white is above half: black text.
        assert_eq!(o.text_color, [0, 0, 0]);
        assert_eq!((o.title.as_deref(), o.scalar_bar), (Some("T"), None));
        let with_bar = OverlaySpec {
            scalar_bar: true,
            text_color: Some([1, 2, 3]),
            ..plain
        };
        let o = overlay(with_bar.clone(), [0, 0, 0], || {
            Ok::<_, ()>(Some(("p".to_string(), map.clone())))
        })
        .unwrap();
        assert_eq!(o.text_color, [1, 2, 3]);
        let bar = o.scalar_bar.unwrap();
        assert_eq!((bar.title.as_str(), bar.ticks, &bar.map), ("p", 5, &map));
        let e = overlay(with_bar.clone(), [0, 0, 0], || Ok::<_, ()>(None)).unwrap_err();
        assert!(matches!(e, OverlayError::NoScalar));
        let e = overlay(with_bar, [0, 0, 0], || Err::<Option<_>, _>(7)).unwrap_err();
        assert!(matches!(e, OverlayError::Source(7)));
    }

    #[test]
    fn course_1a_is_the_course_stripes() {
        let img = course_image(&CourseSpec::default(), None, RenderPath::Plain).unwrap();
        // SPEC §3: 27 stripes of 50 rows, stripe s = (L[s/9], L[(s/3)%3], L[s%3]) from the
        // bottom; the image's top row is the last stripe's, (255, 255, 255).
        assert_eq!((img.width, img.height), (1024, 1350));
        assert_eq!(img.get(0, 0), [255, 255, 255]);
        assert_eq!(img.get(1023, 1349), [0, 0, 0]);
        // Row 1349 - 50 (the second stripe from the bottom): s = 1 -> (0, 0, 128).
        assert_eq!(img.get(7, 1349 - 50), [0, 0, 128]);
    }
}
