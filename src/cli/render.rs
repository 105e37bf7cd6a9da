//! `meshshot render [INPUT]`: a mesh (or, with none, the built-in demo scene) and view options
//! in, an image out.

use super::output::{check_image_memory, check_image_output, warn_if_empty};
use super::stages::{chunk_limits, in_mpi_job, Stages};
use anyhow::{bail, Context};
use meshshot_core::api::{self, OverlayError, OverlaySpec};
use meshshot_core::framing::{
    clamped_by, clamped_scalars, combine, dress_scene, input_color_sources, parse_vec3, prepare,
    scalar_bar_source, scene_of_inputs, CameraSpec, EdgeStyle, FramingError, InputStyle, MapName,
    PictureError, ProjectionKind, ViewPreset, ViewSpec,
};
use meshshot_core::io::image::PngCompression;
use meshshot_core::overlay::{BarPosition, Overlay};
use meshshot_core::scene::{build_scene, SceneStats, ShadingMode};
use meshshot_core::shade::LightingPreset;
use meshshot_core::text::{Color, Size};
use std::path::PathBuf;
use std::time::Instant;

/// A background: a colour, or `transparent` (an RGBA PNG whose uncovered pixels have alpha 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Background {
    Color(Color),
    Transparent,
}

impl std::str::FromStr for Background {
    type Err = String;

    fn from_str(s: &str) -> Result<Background, String> {
        if s.trim().eq_ignore_ascii_case("transparent") {
            return Ok(Background::Transparent);
        }
        s.parse().map(Background::Color)
    }
}

/// View options shared by `render` and `movie`.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// Width of drawn lines (line and poly-line cells, 1-D data) in pixels.
    #[arg(long, value_name = "PX", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub line_width: u32,
    /// Side of drawn points (vertex cells) in pixels.
    #[arg(long, value_name = "PX", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub point_size: u32,
    /// Draw the isosurfaces of a point scalar at these values instead of the mesh's surface
    /// (image, structured and unstructured data; `--contour-by` names the scalar).
    #[arg(
        long,
        value_name = "VALUE[,VALUE...]",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub contour: Option<Vec<f64>>,
    /// The point scalar `--contour` uses (default: the first one-component point array).
    #[arg(long, value_name = "ARRAY", requires = "contour")]
    pub contour_by: Option<String>,
    /// Image size, WIDTHxHEIGHT (each side 1 to 32768).
    #[arg(long, default_value = "1000x1000")]
    pub size: Size,
    /// `orbit:FRAME/N` (the course's path scaled to the mesh) or
    /// `eye=x,y,z:focus=x,y,z:up=x,y,z:angle=deg` (up and angle optional: 0,1,0 and 30).
    #[arg(long, default_value = "orbit:0/1000", allow_hyphen_values = true)]
    pub camera: CameraSpec,
    /// Shading: per-pixel Phong, per-vertex Gouraud, flat (per face) or none.
    #[arg(long, value_parser = super::named::<ShadingMode>(), default_value = "phong")]
    pub shading: ShadingMode,
    /// Point array to colour by (default: the first scalar, else a colour array).
    #[arg(long, value_name = "ARRAY")]
    pub color_by: Option<String>,
    /// Colour map (default: course when the data lies in [1, 6), else viridis): course, or
    /// matplotlib's viridis, plasma, inferno, magma, cividis, turbo, coolwarm, jet, gray, each
    /// also reversed (`viridis_r`, ...).
    #[arg(long, value_parser = super::named::<MapName>())]
    pub color_map: Option<MapName>,
    /// Map log10 of the scalars (matplotlib's LogNorm); the range must be positive.
    #[arg(long)]
    pub log_scale: bool,
    /// One colour for the whole mesh, overriding its data: a name, `#rrggbb` or `r,g,b`.
    #[arg(long)]
    pub color: Option<Color>,
    /// Projection: perspective or orthographic.
    #[arg(long, value_parser = super::named::<ProjectionKind>(), default_value = "perspective")]
    pub projection: ProjectionKind,
    /// Orthographic: half the picture's height in world units (default: the mesh fits).
    #[arg(long)]
    pub parallel_scale: Option<f64>,
    /// An axis view framing the mesh, in place of --camera (PyVista's: xy looks down -z with +y
    /// up; xz, yz, yx, zx, zy; iso).
    #[arg(long, value_parser = super::named::<ViewPreset>())]
    pub view: Option<ViewPreset>,
    /// Magnification of the framed views (orbit cameras and --view): > 1 is closer.
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// Scalar range mapped onto the colour map, `lo,hi` (default: the data's range).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<(f64, f64)>,
    /// Light direction `x,y,z` pointing towards the light, not zero (default: from the camera).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Option<[f64; 3]>,
    /// Lights: `headlight` (one light at the camera; --light moves it) or `three-point` (VTK's
    /// light kit: key, fill and back light fixed to the camera).
    #[arg(long, value_parser = super::named::<LightingPreset>(), default_value = "headlight")]
    pub lighting: LightingPreset,
    /// Ambient coefficient (a finite number >= 0).
    #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
    pub ka: f64,
    /// Diffuse coefficient (a finite number >= 0).
    #[arg(long, default_value_t = 0.7, allow_negative_numbers = true)]
    pub kd: f64,
    /// Specular coefficient (a finite number >= 0).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub ks: f64,
    /// Specular exponent (a finite number >= 0).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub alpha: f64,
    /// One-sided diffuse `max(0, L.N)` instead of two-sided `|L.N|`.
    #[arg(long)]
    pub one_sided: bool,
    /// Renormalise interpolated normals per pixel (`false` is the course's way).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub renormalize: bool,
    /// Background colour: `r,g,b` bytes, `#rrggbb` or a CSS colour name (black, white,
    /// steelblue, ...), or `transparent` (render only: an RGBA PNG, alpha 0 where nothing was
    /// drawn).
    #[arg(long, default_value = "black")]
    pub background: Background,
    /// Grid cells per axis of the demo isosurface (used when there is no input).
    #[arg(long, default_value_t = 96)]
    pub resolution: usize,
    /// Draw each cell's edges over the surface (ParaView's "Surface With Edges": a polygon's
    /// own edges, not its triangulation's), depth-tested and lifted towards the viewer by the
    /// surface's depth slope; in COLOR (default ParaView's 0,0,128). Put it after the inputs
    /// or give it a value (`--edges=black`).
    #[arg(long, value_name = "COLOR", num_args = 0..=1, value_parser = parse_edge_color)]
    pub edges: Option<Option<Color>>,
    /// Width of the edges in pixels; with edges, every segment is drawn this wide (the mesh's
    /// own lines too).
    #[arg(long, value_name = "PX", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub edge_width: u32,
    /// Opacity of the meshes, 0 to 1 (1: opaque); `--input FILE:opacity=A` sets one input's.
    #[arg(long, value_name = "A", default_value_t = 1.0, value_parser = super::inputs::parse_opacity)]
    pub opacity: f64,
}

/// The option a view error is about, for the message.
pub fn framing_hint(e: &FramingError) -> Option<&'static str> {
    Some(match e {
        FramingError::NoSuchArray(_) => "--color-by",
        FramingError::EyeAtFocus | FramingError::UpParallel { .. } => "--camera",
        FramingError::BadNumber { name, .. } => match *name {
            "ka" => "--ka",
            "kd" => "--kd",
            "ks" => "--ks",
            "alpha" => "--alpha",
            "zoom" => "--zoom",
            "parallel_scale" => "--parallel-scale",
            "ssaa" => "--ssaa",
            "opacity" => "--opacity",
            "edge_width" => "--edge-width",
            _ => "--camera",
        },
        FramingError::LogScale { .. } | FramingError::LogScaleCourse => {
            "--log-scale (and --range, --color-map)"
        }
        FramingError::TooManyPoints => "the inputs",
        FramingError::NeedsPrepare => return None,
        FramingError::BadLight(_) => "--light",
        FramingError::LightWithKit => "--light or --lighting",
        FramingError::OutOfRange { .. } => "the input's coordinates, or --camera",
        FramingError::Empty => return None,
    })
}

/// A view error with the option it is about.
pub fn with_hint(e: FramingError) -> anyhow::Error {
    match framing_hint(&e) {
        Some(h) => anyhow::Error::new(e).context(h),
        None => anyhow::Error::new(e),
    }
}

/// A picture error in one readable line, naming input `i` by `name(i)`.
pub fn picture_error(e: PictureError, name: &dyn Fn(usize) -> String) -> anyhow::Error {
    match e {
        PictureError::Framing {
            input: None,
            source,
        } => with_hint(source),
        PictureError::Framing {
            input: Some(i),
            source,
        } => with_hint(source).context(name(i)),
        PictureError::Scene { input, source } => {
            anyhow::Error::new(source).context(format!("{}: building the scene", name(input)))
        }
        other => anyhow::Error::new(other),
    }
}

impl ViewArgs {
    /// The library's view spec for camera frame `frame` (orbit cameras only move with it).
    pub fn spec(&self, frame_override: Option<(i64, i64)>) -> ViewSpec {
        let mut camera = self.camera;
        if let (Some((f, n)), CameraSpec::Orbit { .. }) = (frame_override, camera) {
            camera = CameraSpec::Orbit {
                frame: f,
                frames: n,
            };
        }
        ViewSpec {
            width: self.size.width,
            height: self.size.height,
            camera,
            shading: self.shading,
            color_by: self.color_by.clone(),
            color_map: self.color_map,
            range: self.range,
            light: self.light,
            lighting: self.lighting,
            ka: self.ka,
            kd: self.kd,
            ks: self.ks,
            alpha: self.alpha,
            two_sided: !self.one_sided,
            renormalize: self.renormalize,
            background: match self.background {
                Background::Color(c) => c.0,
                Background::Transparent => [0, 0, 0],
            },
            color: self.color.map(|c| c.0),
            log_scale: self.log_scale,
            projection: self.projection,
            parallel_scale: self.parallel_scale,
            view: self.view,
            zoom: self.zoom,
            ssaa: 1,
            transparent: self.background == Background::Transparent,
            line_width: self.line_width,
            point_size: self.point_size,
            edges: self.edges.map(|c| EdgeStyle {
                color: c.map_or(EdgeStyle::default().color, |c| c.0),
                width: self.edge_width,
            }),
            opacity: self.opacity,
        }
    }

    /// The checks that need no mesh: the numbers of the view (before any file is read).
    pub fn validate(&self) -> anyhow::Result<()> {
        if !(8..=2048).contains(&self.resolution) {
            bail!("--resolution must be 8 to 2048");
        }
        self.spec(None).validate().map_err(with_hint)
    }

    /// The input mesh (`-`: standard input), or the demo isosurface when there is none.
    pub fn load(&self, input: Option<&std::path::Path>) -> anyhow::Result<meshshot_core::Mesh> {
        match (input, &self.contour) {
            (Some(p), Some(values)) => {
                super::output::read_contour(p, self.contour_by.as_deref(), values)
            }
            (Some(p), None) => super::output::read_mesh(p),
            (None, Some(_)) => anyhow::bail!("--contour needs an input file"),
            (None, None) => Ok(meshshot_core::framing::demo_mesh(self.resolution)),
        }
    }
}

/// Arguments of `meshshot render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  meshshot render -o demo.png                       (the built-in demo scene)\n  meshshot render mesh.vtk -o out.png --size 1920x1080 --camera orbit:250/1000\n  meshshot render mesh.vtk -o out.png --camera eye=0,0,50:focus=0,0,0:up=0,1,0:angle=30 --shading gouraud"
)]
pub struct RenderArgs {
    /// Input meshes (any format `meshshot info` reads; `-`: standard input), drawn together in
    /// the order given and framed as one. None: the demo scene.
    pub input: Vec<PathBuf>,
    /// One more input with options of its own, drawn after the positional inputs (repeat it;
    /// in the order given): `FILE[:color=C][:color-by=ARRAY][:opacity=A][:edges=COLOR|off]`.
    /// Inputs coloured by arrays of one name share one colour map over their joint range.
    #[arg(
        long = "input",
        id = "input_with_options",
        value_name = "FILE[:key=value...]"
    )]
    pub inputs: Vec<super::inputs::InputArg>,
    /// Output image (.png, .pnm or .ppm), in a folder that exists.
    #[arg(short, long, default_value = "meshshot.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Meshes of more than N triangles (or points) are built and drawn N triangles at a time,
    /// in chunks merged into the same picture: the memory beyond the mesh stays that of one
    /// chunk (about 80 bytes a triangle of the chunk). 0: always one scene. Default: meshes
    /// over 8M triangles, in chunks of 1M.
    #[arg(long, value_name = "N")]
    pub chunk_triangles: Option<usize>,
    /// Render on the plain (specification) path.
    #[arg(long)]
    pub plain: bool,
    /// PNG compression.
    #[arg(long, value_parser = super::named::<PngCompression>(), default_value = "fast")]
    pub compression: PngCompression,
    /// Print the time of each stage and the triangle counts.
    #[arg(long)]
    pub stats: bool,
    #[command(flatten)]
    pub picture: PictureArgs,
}

/// The finishing options of `render`: anti-aliasing and annotations.
#[derive(clap::Args, Clone, Debug)]
pub struct PictureArgs {
    /// Anti-aliasing: render N times larger and box-filter each NxN block (1 to 8).
    #[arg(long, default_value_t = 1)]
    pub ssaa: usize,
    /// Draw a scalar bar: the colour map, its range, tick labels, the array's name.
    #[arg(long)]
    pub scalar_bar: bool,
    /// Where the scalar bar goes: right or bottom.
    #[arg(long, value_parser = super::named::<BarPosition>(), default_value = "right")]
    pub scalar_bar_position: BarPosition,
    /// Labelled values on the scalar bar (3 to 7).
    #[arg(long, default_value_t = 5)]
    pub scalar_bar_ticks: usize,
    /// A title along the top edge.
    #[arg(long)]
    pub title: Option<String>,
    /// Colour of the title and the scalar bar's text (default: black or white, whichever reads
    /// on the background).
    #[arg(long)]
    pub text_color: Option<Color>,
}

impl PictureArgs {
    /// The numbers' ranges (before any file is read).
    pub fn validate(&self) -> anyhow::Result<()> {
        if !(1..=8).contains(&self.ssaa) {
            bail!("--ssaa must be 1 to 8");
        }
        if !(3..=7).contains(&self.scalar_bar_ticks) {
            bail!("--scalar-bar-ticks must be 3 to 7");
        }
        Ok(())
    }
}

pub fn run(args: RenderArgs) -> anyhow::Result<i32> {
    // Everything that needs no mesh is checked before the (possibly long) read.
    let format = check_image_output(&args.output)?;
    args.view.validate()?;
    args.picture.validate()?;
    let transparent = args.view.background == Background::Transparent;
    if transparent && format != meshshot_core::io::image::ImageFormat::Png {
        bail!(
            "{}: --background transparent needs a .png output (PNM has no alpha channel)",
            args.output.display()
        );
    }
    let ssaa = args.picture.ssaa;
    check_image_memory(args.view.size.width * ssaa, args.view.size.height * ssaa, 1)?;
    let mut stages = Stages::default();
    let spec = ViewSpec {
        ssaa,
        ..args.view.spec(None)
    };
    let t = Instant::now();
    if !args.inputs.is_empty() {
        return run_inputs(&args, &spec, stages, t);
    }
    // Under mpirun, a .pvtu/.pvtp: this rank's pieces only, framed as the whole file.
    #[cfg(feature = "mpi")]
    let (pieces, share) = super::distributed::read_share(&args.input, &args.view)?.unzip();
    #[cfg(not(feature = "mpi"))]
    let pieces: Option<meshshot_core::Mesh> = None;
    let mesh = if let Some(mesh) = pieces {
        mesh
    } else if args.input.is_empty() {
        args.view.load(None)?
    } else if let [path] = &args.input[..] {
        // Not `combine` of one: that copies the mesh.
        args.view.load(Some(path))?
    } else {
        let meshes = args
            .input
            .iter()
            .map(|p| args.view.load(Some(p)))
            .collect::<anyhow::Result<Vec<_>>>()?;
        combine(&meshes).map_err(with_hint)?
    };
    stages.read = t.elapsed();
    let t = Instant::now();
    let building = || {
        let names: Vec<String> = args.input.iter().map(|p| p.display().to_string()).collect();
        if names.is_empty() {
            "building the scene".to_string()
        } else {
            format!("{}: building the scene", names.join(", "))
        }
    };
    let bar = || scalar_bar_source(&mesh, &spec).map_err(with_hint);
    // A mesh too big for one scene, drawn by one process (the ranks of an MPI job share it by
    // compositing instead): in chunks, when its scene carries nothing a chunk cannot (edges,
    // translucency).
    let chunks = chunk_limits(args.chunk_triangles).filter(|_| !args.plain && !in_mpi_job());
    let chunked = chunks.and_then(|limits| api::view_in_chunks(&mesh, &spec, args.threads, limits));
    if let Some(done) = chunked {
        let done = done.map_err(|e| match e {
            api::ApiError::Framing(e) => with_hint(e),
            api::ApiError::Scene(e) => anyhow::Error::new(e).context(building()),
            e => anyhow::Error::new(e),
        })?;
        let (fb, stats) = stages.chunked(done, t.elapsed());
        write_out(&args, &spec, &fb, &stats, stages, bar)?;
        warn_clamped(&mesh, &spec)?;
        eprintln!("wrote {}", args.output.display());
        return Ok(0);
    }
    let prepared = prepare(&mesh, &spec).map_err(with_hint)?;
    let mut scene = build_scene(&prepared.mesh, &prepared.scene).with_context(building)?;
    dress_scene(&mut scene, &prepared.mesh, &spec);
    stages.setup = t.elapsed();
    #[cfg(feature = "mpi")]
    let share = share.as_ref();
    #[cfg(not(feature = "mpi"))]
    let share = None;
    if !finish(&args, &spec, &scene, &prepared.render, stages, bar, share)? {
        return Ok(0); // another rank of an MPI job: rank 0 writes the image
    }
    warn_clamped(&mesh, &spec)?;
    eprintln!("wrote {}", args.output.display());
    Ok(0)
}

/// The warning on point scalars the colour map clamped, when there are any.
fn warn_clamped(mesh: &meshshot_core::Mesh, spec: &ViewSpec) -> anyhow::Result<()> {
    if let Some((n, lo, hi)) = clamped_scalars(mesh, spec).map_err(with_hint)? {
        if n > 0 {
            eprintln!(
                "warning: {n} point scalars outside the colour map's range [{lo}, {hi}] were clamped"
            );
        }
    }
    Ok(())
}

/// `render` with `--input`s: every input (the positional ones with the shared options, then
/// each `--input` with its own) built into its own scene, framed together, joined in order.
fn run_inputs(
    args: &RenderArgs,
    spec: &ViewSpec,
    mut stages: Stages,
    t: Instant,
) -> anyhow::Result<i32> {
    let list: Vec<(&std::path::Path, InputStyle)> = args
        .input
        .iter()
        .map(|p| (p.as_path(), InputStyle::default()))
        .chain(
            args.inputs
                .iter()
                .map(|a| (a.path.as_path(), a.style.clone())),
        )
        .collect();
    let meshes = list
        .iter()
        .map(|(p, _)| args.view.load(Some(p)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    stages.read = t.elapsed();
    let t = Instant::now();
    let styles: Vec<&InputStyle> = list.iter().map(|(_, style)| style).collect();
    let inputs = super::inputs::styled_inputs(&meshes, &styles, spec, args.view.edge_width);
    let name = |i: usize| list[i].0.display().to_string();
    let picture_error = |e: PictureError| picture_error(e, &name);
    let (scene, render) = scene_of_inputs(&inputs, spec).map_err(picture_error)?;
    stages.setup = t.elapsed();
    let bar = || -> anyhow::Result<_> {
        let sources = input_color_sources(&inputs).map_err(picture_error)?;
        Ok(api::field_source(&sources))
    };
    if !finish(args, spec, &scene, &render, stages, bar, None)? {
        return Ok(0); // another rank of an MPI job: rank 0 writes the image
    }
    let sources = input_color_sources(&inputs).map_err(picture_error)?;
    for (i, ((mesh, _), source)) in inputs.iter().zip(sources).enumerate() {
        if let Some((n, lo, hi)) = clamped_by(mesh, source).filter(|c| c.0 > 0) {
            eprintln!(
                "warning: {}: {n} point scalars outside the colour map's range [{lo}, {hi}] were clamped",
                name(i)
            );
        }
    }
    eprintln!("wrote {}", args.output.display());
    Ok(0)
}

/// Renders the scene and writes the picture (with its overlay), the `--stats` report and the
/// empty-image warning; `bar` gives the scalar bar's array name and map when one is asked for.
/// Under mpirun every rank renders its share (`share`: this rank's pieces of a .pvtu/.pvtp,
/// else an even range of the scene's primitives) and only rank 0 writes: false on the others.
#[allow(clippy::too_many_arguments)]
fn finish(
    args: &RenderArgs,
    spec: &ViewSpec,
    scene: &meshshot_core::scene::Scene,
    render: &meshshot_core::render::RenderOptions,
    mut stages: Stages,
    bar: impl FnOnce() -> anyhow::Result<Option<(String, meshshot_core::color_map::ColorMap)>>,
    share: Option<&Share>,
) -> anyhow::Result<bool> {
    #[cfg(feature = "mpi")]
    let Some(fb) = super::distributed::render_stage_of(
        &mut stages,
        scene,
        render,
        args.plain,
        args.threads,
        args.stats,
        share,
    )?
    else {
        return Ok(false);
    };
    #[cfg(not(feature = "mpi"))]
    let fb = {
        let _: Option<&Share> = share;
        stages.render(scene, render, args.plain, args.threads)
    };
    write_out(args, spec, &fb, &scene.stats, stages, bar)?;
    Ok(true)
}

/// Writes the picture of `fb` (finished: downsampled, transparent, with its overlay, as the
/// options ask), then the `--stats` report and the empty-image warning.
fn write_out(
    args: &RenderArgs,
    spec: &ViewSpec,
    fb: &meshshot_core::Framebuffer,
    stats: &SceneStats,
    mut stages: Stages,
    bar: impl FnOnce() -> anyhow::Result<Option<(String, meshshot_core::color_map::ColorMap)>>,
) -> anyhow::Result<()> {
    let ssaa = args.picture.ssaa;
    let transparent = args.view.background == Background::Transparent;
    let overlay = overlay_for(&args.picture, spec, bar)?;
    if ssaa == 1 && !transparent && overlay.is_empty() {
        stages.write(fb, &args.output, args.compression)?;
    } else {
        let t = Instant::now();
        let mut picture = meshshot_core::postprocess::finish(fb, ssaa, transparent);
        meshshot_core::overlay::draw(&mut picture, &overlay);
        stages.encode = t.elapsed();
        let t = Instant::now();
        meshshot_core::io::image::write_picture(&picture, &args.output, args.compression)?;
        stages.write = t.elapsed();
    }
    if args.stats {
        eprintln!("{}", stages.report(stats));
    }
    warn_if_empty(fb, stats, " (see --camera)");
    Ok(())
}

/// Where this rank's share of an MPI job sits (nothing without the `mpi` feature).
#[cfg(feature = "mpi")]
type Share = super::distributed::PieceShare;
#[cfg(not(feature = "mpi"))]
type Share = ();

/// The title and scalar bar the options ask for (`render` and `movie`); `bar` gives the scalar
/// bar's array name and map.
pub fn overlay_for(
    p: &PictureArgs,
    spec: &ViewSpec,
    bar: impl FnOnce() -> anyhow::Result<Option<(String, meshshot_core::color_map::ColorMap)>>,
) -> anyhow::Result<Overlay> {
    let choice = OverlaySpec {
        title: p.title.clone(),
        scalar_bar: p.scalar_bar,
        position: p.scalar_bar_position,
        ticks: p.scalar_bar_ticks,
        text_color: p.text_color.map(|c| c.0),
    };
    api::overlay(choice, spec.background, bar).map_err(|e| match e {
        OverlayError::Source(e) => e,
        OverlayError::NoScalar => anyhow::anyhow!("--scalar-bar: the mesh is not coloured by a scalar (it has a solid colour or a colour array); see --color-by"),
    })
}

/// `--edges`' colour; a value that is no colour is most likely an input that followed the flag.
fn parse_edge_color(s: &str) -> Result<Color, String> {
    s.parse::<Color>().map_err(|e| {
        format!("{e} (an input right after --edges is taken for its colour: put --edges after the inputs, or write --edges=COLOR)")
    })
}

/// `lo,hi` with lo < hi, both finite.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [lo, hi] = parts[..] else {
        return Err(format!(
            "expected lo,hi (two comma-separated numbers), got {s:?}"
        ));
    };
    let num = |p: &str| {
        p.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a finite number"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if hi <= lo {
        return Err(format!("range {s:?}: hi must be larger than lo"));
    }
    Ok((lo, hi))
}
