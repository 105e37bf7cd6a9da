//! `meshshot course PROJECT`: a course project (1a-1f) and its options in, the course's image
//! (plus traces and component images on request) out.

use super::output::{check_file_folder, check_image_output, make_output_folder};
use super::stages::{chunk_limits, in_mpi_job, Stages};
use anyhow::{bail, Context};
use clap::ValueEnum;
use meshshot_core::chunked;
use meshshot_core::course::{self, Edition};
use meshshot_core::io::image::{write_framebuffer, PngCompression};
use meshshot_core::render::{render, renderer_for, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, SceneOptions, SceneStats, ShadingMode};
use meshshot_core::shade::ShadeTerm;
use meshshot_core::trace::TraceFormat;
use meshshot_core::Framebuffer;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The course's projects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Project {
    /// Colour stripes, 1024x1350.
    #[value(name = "1a")]
    P1a,
    /// 100 generated triangles (2016 edition), no depth.
    #[value(name = "1b")]
    P1b,
    /// Pixel-space triangles from VTK, flat colour from `color_nodal`, 1786x1344.
    #[value(name = "1c")]
    P1c,
    /// Pixel-space triangles, colour map, interpolation, z-buffer.
    #[value(name = "1d")]
    P1d,
    /// 2016: per-pixel Phong, screen space; 2019/2021: the camera, no shading.
    #[value(name = "1e")]
    P1e,
    /// The camera plus shading (per pixel in 2016, per vertex in 2019 and 2021).
    #[value(name = "1f")]
    P1f,
}

/// Arguments of `meshshot course`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  meshshot course 1a -o allColors.png\n  meshshot course 1d --input proj1d_geometry.vtk -o allTriangles.png\n  meshshot course 1f --edition 2021 --input proj1f_geometry.vtk --frame 0 -o frame000.png --components comps/"
)]
pub struct CourseArgs {
    /// Which project: 1a, 1b, 1c, 1d, 1e or 1f.
    #[arg(value_enum)]
    pub project: Project,
    /// Output image; the extension picks the format (.png, .pnm or .ppm); its folder must
    /// exist. Default: the course's name.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The project's input mesh (.vtk, or the course's triangle text format .txt; `-`: standard
    /// input). 1C-1F only: 1A and 1B make their own.
    #[arg(short, long)]
    pub input: Option<PathBuf>,
    /// 1D only: 1 = vertex-0 colour, no depth test; 2 = vertex-0 colour with the z-buffer;
    /// 3 = the full 1D (the 2023 course's steps). Default 3.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub phase: Option<u8>,
    /// 1E/1F only: the course edition whose rules they follow (default 2016).
    #[arg(long, value_parser = super::named::<Edition>())]
    pub edition: Option<Edition>,
    /// 1E/1F only: the camera frame (GetCamera(frame, frames)); default 0.
    #[arg(long, allow_negative_numbers = true)]
    pub frame: Option<i64>,
    /// 1E/1F only: frames on the camera path; default 1000.
    #[arg(long, allow_negative_numbers = true)]
    pub frames: Option<i64>,
    /// Write the course-style debug trace to FILE (`-` for stdout), in a folder that exists.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// Which triangles the trace covers, e.g. `0..10` (half-open, the default) or `5`.
    #[arg(long, value_name = "A..B", requires = "trace")]
    pub trace_triangles: Option<String>,
    /// The trace's text: meshshot's own (rows and kept fragments; the default), 2023 (the 2023
    /// course's printf lines: 1D's `first10.txt`, 1F's `first_ten_shading.txt`) or 2021 (the 2021
    /// course's 1F shading lines, `%g` numbers).
    #[arg(long, value_parser = super::named::<TraceFormat>(), requires = "trace")]
    pub trace_format: Option<TraceFormat>,
    /// Shaded projects: also write ambient.png, diffuse.png, specular.png and shade.pfm in DIR
    /// (created when missing; its parent must exist).
    #[arg(long, value_name = "DIR")]
    pub components: Option<PathBuf>,
    /// Meshes of more than N triangles (or points) are built and drawn N triangles at a time,
    /// in chunks merged into the same picture: the memory beyond the mesh stays that of one
    /// chunk (about 80 bytes a triangle of the chunk). 0: always one scene. Default: meshes
    /// over 8M triangles, in chunks of 1M.
    #[arg(long, value_name = "N")]
    pub chunk_triangles: Option<usize>,
    /// Render on the plain (one-triangle-at-a-time) path instead of the fast path.
    #[arg(long)]
    pub plain: bool,
    /// Worker threads for the fast path (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// PNG compression.
    #[arg(long, value_parser = super::named::<PngCompression>(), default_value = "fast")]
    pub compression: PngCompression,
    /// Print the time of each stage and the triangle and fragment counts.
    #[arg(long)]
    pub stats: bool,
}

fn default_output(args: &CourseArgs) -> PathBuf {
    PathBuf::from(match args.project {
        Project::P1a => "allColors.png".to_string(),
        Project::P1b => "100triangles.png".to_string(),
        Project::P1c | Project::P1d => "allTriangles.png".to_string(),
        Project::P1e | Project::P1f => format!("frame{:03}.png", args.frame.unwrap_or(0)),
    })
}

fn read_input(args: &CourseArgs) -> anyhow::Result<meshshot_core::Mesh> {
    let Some(path) = &args.input else {
        bail!(
            "course {:?} needs --input FILE (the project's mesh)",
            args.project
        );
    };
    super::output::read_mesh(path)
}

/// Refuses options the project does not use (they would do nothing) and out-of-range numbers,
/// before any file is read.
fn check_options(args: &CourseArgs) -> anyhow::Result<()> {
    let p = args.project;
    let name = format!("{p:?}").trim_start_matches('P').to_string();
    let camera = matches!(p, Project::P1e | Project::P1f);
    let unused = [
        (
            args.input.is_some() && matches!(p, Project::P1a | Project::P1b),
            "--input",
            "it makes its own picture",
        ),
        (
            args.phase.is_some() && p != Project::P1d,
            "--phase",
            "only 1d has phases",
        ),
        (
            args.edition.is_some() && !camera,
            "--edition",
            "only 1e and 1f differ by edition",
        ),
        (
            args.frame.is_some() && !camera,
            "--frame",
            "only 1e and 1f have a camera",
        ),
        (
            args.frames.is_some() && !camera,
            "--frames",
            "only 1e and 1f have a camera",
        ),
        (
            args.trace.is_some() && p == Project::P1a,
            "--trace",
            "1a draws no triangles",
        ),
        (
            args.components.is_some()
                && matches!(p, Project::P1a | Project::P1b | Project::P1c | Project::P1d),
            "--components",
            "1a-1d are unshaded",
        ),
    ];
    if let Some((_, flag, why)) = unused.iter().find(|u| u.0) {
        bail!("course {name} does not use {flag}: {why}");
    }
    let (frame, frames) = (args.frame.unwrap_or(0), args.frames.unwrap_or(1000));
    if frames < 1 {
        bail!("--frames must be at least 1 (got {frames})");
    }
    if frame < 0 || frame > frames {
        bail!("--frame {frame} is outside 0..={frames}");
    }
    Ok(())
}

/// The scene options and render options of the chosen project.
fn setup(args: &CourseArgs) -> anyhow::Result<(meshshot_core::Mesh, SceneOptions, RenderOptions)> {
    let (frame, frames) = (args.frame.unwrap_or(0), args.frames.unwrap_or(1000));
    let edition = args.edition.unwrap_or_default();
    Ok(match args.project {
        Project::P1a => unreachable!("1a has no scene"),
        Project::P1b => (
            course::project_1b_mesh(),
            course::project_1b_options(),
            course::no_depth_test(),
        ),
        Project::P1c => {
            let (o, r) = course::project_1c();
            (read_input(args)?, o, r)
        }
        Project::P1d => {
            let (mut o, r) = course::project_1d(args.phase.unwrap_or(3));
            let mesh = read_input(args)?;
            o.colors = course::course_colors(&mesh);
            (mesh, o, r)
        }
        Project::P1e => {
            let mesh = read_input(args)?;
            let o = course::project_1e(&mesh, edition, frame, frames);
            (mesh, o, RenderOptions::default())
        }
        Project::P1f => {
            let mesh = read_input(args)?;
            let o = course::project_1f(&mesh, edition, frame, frames);
            (mesh, o, RenderOptions::default())
        }
    })
}

pub fn run(args: CourseArgs) -> anyhow::Result<i32> {
    let output = args.output.clone().unwrap_or_else(|| default_output(&args));
    check_options(&args)?;
    check_image_output(&output)?;
    if let Some(dir) = &args.components {
        super::output::check_output_folder(dir).context("--components")?;
    }
    let format = args.trace_format.unwrap_or_default();
    if let Some(t) = args.trace.as_deref().filter(|t| *t != Path::new("-")) {
        check_file_folder(t)?;
    }
    let range = args
        .trace_triangles
        .as_deref()
        .map(meshshot_core::trace::parse_range)
        .transpose()
        .map_err(anyhow::Error::msg)
        .context("--trace-triangles")?
        .unwrap_or(0..10);
    if range.is_empty() {
        bail!(
            "--trace-triangles {}..{} covers no triangle (the end is exclusive: write A..B with A < B)",
            range.start,
            range.end
        );
    }
    if args.project == Project::P1a {
        let fb = course::project_1a();
        write_framebuffer(&fb, &output, args.compression)?;
        eprintln!("wrote {}", output.display());
        return Ok(0);
    }
    let mut stages = Stages::default();
    let t = Instant::now();
    let (mesh, mut opts, render_opts) = setup(&args)?;
    stages.read = t.elapsed();
    if args.components.is_some() && opts.shading == ShadingMode::None {
        bail!("--components needs a shaded project (1E of the 2016 edition, or 1F)");
    }
    if args.trace.is_some() && range.start >= mesh.triangles.len() {
        bail!(
            "--trace-triangles {}: the mesh has {} triangles (0..{}), so the trace would be empty",
            args.trace_triangles.as_deref().unwrap_or("0..10"),
            mesh.triangles.len(),
            mesh.triangles.len()
        );
    }
    opts.keep_vertex_shading = args.trace.is_some() && opts.shading != ShadingMode::None;
    let building = || match &args.input {
        Some(p) => format!("{}: building the scene", p.display()),
        None => "building the scene".to_string(),
    };
    // A mesh too big for one scene, drawn as the picture alone: in chunks.
    let plain_picture = args.trace.is_none() && args.components.is_none() && !args.plain;
    let chunks = chunk_limits(args.chunk_triangles).filter(|_| plain_picture && !in_mpi_job());
    if let Some(parts) = chunks.and_then(|limits| chunked::plan(&mesh, &opts, limits)) {
        let t = Instant::now();
        let renderer = renderer_for(args.threads);
        let done = chunked::render_parts(&mesh, &opts, &render_opts, &renderer, &parts, None)
            .with_context(building)?;
        let (fb, stats) = stages.chunked(done, t.elapsed());
        note_dropped(&stats);
        write_picture(&fb, &stats, &output, &mut stages, &args)?;
        return Ok(0);
    }
    let t = Instant::now();
    let scene = build_scene(&mesh, &opts).with_context(building)?;
    stages.setup = t.elapsed();
    note_dropped(&scene.stats);
    let fb = match &args.trace {
        Some(trace_path) => {
            let traced = Traced {
                mesh: &mesh,
                opts: &opts,
                scene: &scene,
                render_opts: &render_opts,
                range,
                format,
            };
            let fb = if trace_path == Path::new("-") {
                let stdout = std::io::stdout();
                let mut lock = std::io::BufWriter::new(stdout.lock());
                let fb = traced.write(&mut lock, &mut stages, &args)?;
                std::io::Write::flush(&mut lock).context("writing the trace to standard output")?;
                fb
            } else {
                let mut fb = None;
                let mut failure = None;
                meshshot_core::io::atomic::write_atomic(trace_path, |w| {
                    match traced.write(w, &mut stages, &args) {
                        Ok(f) => fb = Some(f),
                        Err(e) => {
                            failure = Some(e);
                            return Err(std::io::Error::other("the trace failed"));
                        }
                    }
                    Ok(())
                })
                .map_err(|e| match failure.take() {
                    Some(f) => f,
                    None => anyhow::Error::new(e),
                })
                .with_context(|| format!("writing the trace {}", trace_path.display()))?;
                fb.expect("set by the closure")
            };
            fb
        }
        #[cfg(feature = "mpi")]
        None => match super::distributed::render_stage(
            &mut stages,
            &scene,
            &render_opts,
            args.plain,
            args.threads,
            args.stats,
        )? {
            Some(fb) => fb,
            None => return Ok(0), // another rank of an MPI job: rank 0 writes the image
        },
        #[cfg(not(feature = "mpi"))]
        None => stages.render(&scene, &render_opts, args.plain, args.threads),
    };
    write_picture(&fb, &scene.stats, &output, &mut stages, &args)?;
    if let Some(dir) = &args.components {
        write_components(&mesh, &scene, &opts, &render_opts, dir, &args)?;
    }
    Ok(0)
}

/// The note on triangles the scene dropped (behind the eye, non-finite), when there are any.
fn note_dropped(stats: &SceneStats) {
    if stats.behind_eye + stats.nonfinite > 0 {
        eprintln!(
            "note: {} triangles behind the eye and {} with non-finite coordinates were dropped",
            stats.behind_eye, stats.nonfinite
        );
    }
}

/// Writes the picture, then the `--stats` report, the empty-image warning and the `wrote` line.
fn write_picture(
    fb: &Framebuffer,
    stats: &SceneStats,
    output: &Path,
    stages: &mut Stages,
    args: &CourseArgs,
) -> anyhow::Result<()> {
    stages.write(fb, output, args.compression)?;
    if args.stats {
        eprintln!("{}", stages.report(stats));
    }
    super::output::warn_if_empty(fb, stats, "");
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// What a trace needs: the mesh, its scene, the range and the format.
struct Traced<'a> {
    mesh: &'a meshshot_core::Mesh,
    opts: &'a SceneOptions,
    scene: &'a meshshot_core::scene::Scene,
    render_opts: &'a RenderOptions,
    range: std::ops::Range<usize>,
    format: TraceFormat,
}

impl Traced<'_> {
    /// Writes the trace and returns the image: the course's per-vertex shading text comes
    /// before an ordinary render; every other trace is written while rendering on the plain
    /// path.
    fn write(
        &self,
        w: &mut dyn std::io::Write,
        stages: &mut Stages,
        args: &CourseArgs,
    ) -> anyhow::Result<meshshot_core::Framebuffer> {
        use meshshot_core::trace::{render_traced_as, write_vertex_shading_trace};
        let gouraud = self.opts.shading == ShadingMode::Gouraud;
        match self.format {
            TraceFormat::Course2023 | TraceFormat::Course2021 if gouraud => {
                write_vertex_shading_trace(
                    self.mesh,
                    self.opts,
                    self.scene,
                    self.range.clone(),
                    self.format,
                    w,
                )?;
                Ok(stages.render(self.scene, self.render_opts, args.plain, args.threads))
            }
            TraceFormat::Course2023 | TraceFormat::Course2021
                if self.opts.shading != ShadingMode::None =>
            {
                bail!(
                    "--trace-format {}: the course printed no trace of per-pixel shading (the 2016 edition's 1E/1F); use --trace-format meshshot",
                    if self.format == TraceFormat::Course2023 { "2023" } else { "2021" }
                )
            }
            _ => Ok(render_traced_as(
                self.scene,
                self.render_opts,
                self.range.clone(),
                self.format,
                w,
            )?),
        }
    }
}

/// ambient.png, diffuse.png, specular.png (each term alone times the colour) and shade.pfm.
fn write_components(
    mesh: &meshshot_core::Mesh,
    scene: &meshshot_core::scene::Scene,
    opts: &SceneOptions,
    render_opts: &RenderOptions,
    dir: &Path,
    args: &CourseArgs,
) -> anyhow::Result<()> {
    make_output_folder(dir)?;
    let path = if args.plain {
        RenderPath::Plain
    } else {
        RenderPath::Fast {
            threads: args.threads,
        }
    };
    for (term, name) in [
        (ShadeTerm::Ambient, "ambient.png"),
        (ShadeTerm::Diffuse, "diffuse.png"),
        (ShadeTerm::Specular, "specular.png"),
    ] {
        let scene = build_scene(mesh, &course::with_term(opts, term))?;
        let fb = render(&scene, render_opts, path);
        write_framebuffer(&fb, &dir.join(name), args.compression)?;
    }
    // The full image's own scene gives the total shade.
    let shade = meshshot_core::render::render_shade_map(scene, render_opts);
    meshshot_core::io::pfm::write_pfm(&dir.join("shade.pfm"), scene.width, scene.height, &shade)?;
    eprintln!(
        "wrote ambient.png, diffuse.png, specular.png, shade.pfm in {}",
        dir.display()
    );
    Ok(())
}
