//! `meshshot course PROJECT`: a course project (1a-1f) and its options in, the course's image
//! (plus traces and component images on request) out.

use super::stages::Stages;
use anyhow::{bail, Context};
use clap::ValueEnum;
use meshshot_core::course::{self, Edition};
use meshshot_core::io::image::{write_framebuffer, PngCompression};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, SceneOptions, ShadingMode};
use meshshot_core::shade::ShadeTerm;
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
    /// Output image; the extension picks the format (.png or .pnm). Default: the course's name.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The project's input mesh (.vtk, or the course's triangle text format .txt).
    #[arg(short, long)]
    pub input: Option<PathBuf>,
    /// 1D only: 1 = vertex-0 colour, no depth test; 2 = vertex-0 colour with the z-buffer;
    /// 3 = the full 1D (the 2023 course's steps).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub phase: u8,
    /// The course edition whose rules 1E and 1F follow.
    #[arg(long, value_parser = super::named::<Edition>(), default_value = "2016")]
    pub edition: Edition,
    /// 1E/1F: the camera frame (GetCamera(frame, frames)).
    #[arg(long, default_value_t = 0)]
    pub frame: i64,
    /// 1E/1F: frames on the camera path.
    #[arg(long, default_value_t = 1000)]
    pub frames: i64,
    /// Write the course-style debug trace to FILE (`-` for stdout). Runs on the plain path.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// Which triangles the trace covers, e.g. `0..10` (half-open) or `5`.
    #[arg(long, value_name = "A..B", default_value = "0..10")]
    pub trace_triangles: String,
    /// Shaded projects: also write ambient.png, diffuse.png, specular.png and shade.pfm here.
    #[arg(long, value_name = "DIR")]
    pub components: Option<PathBuf>,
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
        Project::P1e | Project::P1f => format!("frame{:03}.png", args.frame),
    })
}

fn read_input(args: &CourseArgs) -> anyhow::Result<meshshot_core::Mesh> {
    let Some(path) = &args.input else {
        bail!(
            "course {:?} needs --input FILE (the project's mesh)",
            args.project
        );
    };
    Ok(meshshot_core::io::read_mesh(path)?)
}

/// The scene options and render options of the chosen project.
fn setup(args: &CourseArgs) -> anyhow::Result<(meshshot_core::Mesh, SceneOptions, RenderOptions)> {
    if (args.frame < 0 || args.frame > args.frames)
        && matches!(args.project, Project::P1e | Project::P1f)
    {
        bail!("--frame {} is outside 0..={}", args.frame, args.frames);
    }
    if args.frames < 1 {
        bail!("--frames must be at least 1");
    }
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
            let (mut o, r) = course::project_1d(args.phase);
            let mesh = read_input(args)?;
            o.colors = course::course_colors(&mesh);
            (mesh, o, r)
        }
        Project::P1e => {
            let mesh = read_input(args)?;
            let o = course::project_1e(&mesh, args.edition, args.frame, args.frames);
            (mesh, o, RenderOptions::default())
        }
        Project::P1f => {
            let mesh = read_input(args)?;
            let o = course::project_1f(&mesh, args.edition, args.frame, args.frames);
            (mesh, o, RenderOptions::default())
        }
    })
}

pub fn run(args: CourseArgs) -> anyhow::Result<i32> {
    let output = args.output.clone().unwrap_or_else(|| default_output(&args));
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
    opts.keep_vertex_shading = args.trace.is_some() && opts.shading != ShadingMode::None;
    let t = Instant::now();
    let scene = build_scene(&mesh, &opts).context("building the scene")?;
    stages.setup = t.elapsed();
    if scene.stats.behind_eye + scene.stats.nonfinite > 0 {
        eprintln!(
            "note: {} triangles behind the eye and {} with non-finite coordinates were dropped",
            scene.stats.behind_eye, scene.stats.nonfinite
        );
    }
    let fb = if let Some(trace_path) = &args.trace {
        let range =
            meshshot_core::trace::parse_range(&args.trace_triangles).map_err(anyhow::Error::msg)?;
        if trace_path == Path::new("-") {
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            meshshot_core::trace::render_traced(&scene, &render_opts, range, &mut lock)?
        } else {
            let mut fb = None;
            meshshot_core::io::atomic::write_atomic(trace_path, |w| {
                fb = Some(meshshot_core::trace::render_traced(
                    &scene,
                    &render_opts,
                    range,
                    w,
                )?);
                Ok(())
            })
            .with_context(|| format!("writing the trace {}", trace_path.display()))?;
            fb.expect("set by the closure")
        }
    } else {
        stages.render(&scene, &render_opts, args.plain, args.threads)
    };
    stages.write(&fb, &output, args.compression)?;
    if args.stats {
        eprintln!("{}", stages.report(&scene));
    }
    eprintln!("wrote {}", output.display());
    if let Some(dir) = &args.components {
        write_components(&mesh, &scene, &opts, &render_opts, dir, &args)?;
    }
    Ok(0)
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
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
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
