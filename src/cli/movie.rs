//! `meshshot movie [INPUT]`: a mesh (or the course's 1E/1F, or the demo scene), a frame range and
//! a sink in; every frame of the camera path as PNG/PNM files, an APNG or an ffmpeg video out.

use crate::cli::output::{check_file_folder, check_image_memory};

use crate::cli::inputs::{styled_inputs, InputArg};
use crate::cli::render::{
    overlay_for, picture_error, with_hint, Background, PictureArgs, ViewArgs,
};
use crate::cli::stages::chunk_limits;
use anyhow::bail;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshshot_core::course::{self, Edition};
use meshshot_core::framing::{
    combine, input_color_sources, prepare, scalar_bar_source, scene_of_inputs, CameraSpec,
    InputStyle, PictureError, ViewSpec,
};
use meshshot_core::io::image::PngCompression;
use meshshot_core::movie::{
    run_movie_finished, run_movie_reusing, FrameFinish, FramePattern, FrameRate, FrameScene,
    MovieError, MovieJob, MovieReport, NoProgress, Progress, Shard, Sink,
};
use meshshot_core::render::RenderOptions;
use meshshot_core::scene::build_scene_into;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

/// The course projects that have a movie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CourseMovie {
    /// 1E (2016: screen-space Phong, every frame the same; 2019/2021: the camera, unshaded).
    #[value(name = "1e")]
    P1e,
    /// 1F: the camera plus the edition's shading.
    #[value(name = "1f")]
    P1f,
}

/// Arguments of `meshshot movie`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
meshshot movie -o frames/ --size 640x480                    (the demo scene, 1000 frames)\n  \
meshshot movie --course 1f --edition 2021 --input proj1f_geometry.vtk -o frames/\n  \
meshshot movie mesh.vtk -o frames/ --shard 0/4 --resume     (a quarter of the frames)\n  \
meshshot movie mesh.vtk --apng movie.png --size 320x240 --frames 120\n  \
meshshot movie part.vtk --input shell.stl:opacity=0.3:color=white -o frames/  (two meshes)\n  \
meshshot movie mesh.vtk --ffmpeg movie.mp4 --size 1280x720 --fps 60\n\n\
Frame i uses the camera GetCamera(i, N) (--course) or orbit:i/N (a mesh or the demo scene; \
several inputs are framed on their union, frame i being `render` of them with that camera); \
frames are files DIR/PATTERN written atomically, so --resume after an interruption makes only \
the missing ones.\n\n\
Folders: DIR is created when missing (its parent must exist); the folder of --apng FILE or \
--ffmpeg FILE must exist. Leftover temporary files of a killed run are removed by the next run \
once their owner is gone; a live run's are left alone. Two runs on one folder at once both \
finish (each frame file is renamed into place whole); give them disjoint --shard values to \
share the work.")]
pub struct MovieArgs {
    /// Input meshes (any format `meshshot info` reads; with --course the project's .vtk or
    /// .txt), drawn together and framed as one, as `meshshot render` draws them. None and no
    /// --course: the demo scene.
    pub input: Vec<PathBuf>,
    /// The course's movie of project 1e or 1f: frame i is `meshshot course 1f --frame i
    /// --frames N`, pixel for pixel.
    #[arg(long, value_enum, conflicts_with_all = [
        "size", "camera", "shading", "color_by", "color_map", "range", "light", "ka", "kd",
        "ks", "alpha", "one_sided", "renormalize", "background", "resolution", "lighting",
        "ssaa", "scalar_bar", "title", "text_color",
    ])]
    pub course: Option<CourseMovie>,
    /// With --course: the edition whose rules 1E/1F follow (default 2016).
    #[arg(long, value_parser = super::named::<Edition>())]
    pub edition: Option<Edition>,
    /// One more input with options of its own, drawn after the positional inputs (repeat it;
    /// in the order given), as `render --input`:
    /// `FILE[:color=C][:color-by=ARRAY][:opacity=A][:edges=COLOR|off]`.
    #[arg(
        short = 'i',
        long = "input",
        id = "input_file",
        value_name = "FILE[:key=value...]"
    )]
    pub inputs: Vec<InputArg>,
    /// Output folder of the frame sequence (created if missing; its parent must exist).
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Frames on the camera path: the movie is frames 0 to N-1.
    #[arg(
        long,
        default_value_t = 1000,
        value_name = "N",
        allow_negative_numbers = true
    )]
    pub frames: i64,
    /// Frame file names: printf-like with one %d or %0Nd field; .png or .pnm picks the format.
    #[arg(long, default_value = "frame%04d.png")]
    pub pattern: String,
    /// First frame to make (default 0).
    #[arg(long, value_name = "A")]
    pub first: Option<i64>,
    /// Last frame to make, inclusive (default N-1).
    #[arg(long, value_name = "B")]
    pub last: Option<i64>,
    /// Make only the frames i with i % N == I (sequences only).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Skip frames whose file exists and is whole (a PNG ending in its IEND chunk, a PNM of
    /// its header's size): a killed run leaves only whole frames, and a frame a power loss cut
    /// short (frames are not flushed to disk one by one) is made again
    #[arg(long)]
    pub resume: bool,
    /// Write one animated PNG (.png or .apng, in a folder that exists) instead of a frame
    /// sequence.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["output", "ffmpeg", "no_output"])]
    pub apng: Option<PathBuf>,
    /// Pipe the frames to ffmpeg and write an H.264 video (the frame size must be even; the
    /// folder must exist).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["output", "no_output"])]
    pub ffmpeg: Option<PathBuf>,
    /// The ffmpeg program.
    #[arg(long, value_name = "PATH", default_value = "ffmpeg")]
    pub ffmpeg_bin: PathBuf,
    /// Frames per second of the APNG or video: 30, 29.97 or 30000/1001 (at most 1000).
    #[arg(long, default_value = "30")]
    pub fps: FrameRate,
    /// PNG compression of the frames (and the APNG).
    #[arg(long, value_parser = super::named::<PngCompression>(), default_value = "fast")]
    pub compression: PngCompression,
    /// Worker threads, one frame each (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Meshes of more than N triangles (or points) are built and drawn N triangles at a time,
    /// each frame in chunks merged into the same picture: each worker's memory beyond the mesh
    /// stays that of one chunk (about 80 bytes a triangle of the chunk). 0: always one scene.
    /// Default: meshes over 8M triangles, in chunks of 1M.
    #[arg(long, value_name = "N")]
    pub chunk_triangles: Option<usize>,
    /// No progress and no summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// For measuring: render every frame and discard it (no encoding, no files).
    #[arg(long, conflicts_with = "output")]
    pub no_output: bool,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Anti-aliasing, scalar bar, title: each frame finished as `render` finishes its picture.
    #[command(flatten)]
    pub picture: PictureArgs,
}

/// An indicatif bar on a terminal.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn start(&self, to_render: usize, skipped: usize) {
        if to_render == 0 {
            self.0.finish_and_clear();
            return;
        }
        self.0.set_length(to_render as u64);
        if skipped > 0 {
            self.0
                .println(format!("movie: {skipped} frames already done, skipped"));
        }
        self.0.reset_elapsed();
    }
    fn frame_done(&self, _frame: i64, done: usize, _to_render: usize) {
        self.0.set_position(done as u64);
    }
    fn finish(&self, _report: &MovieReport) {
        self.0.finish_and_clear();
    }
}

/// One stderr line per tenth of the job (and at the end) when stderr is not a terminal.
struct Lines {
    t0: Mutex<(Instant, usize)>,
}

impl Progress for Lines {
    fn start(&self, to_render: usize, skipped: usize) {
        *self.t0.lock().unwrap() = (Instant::now(), 0);
        eprintln!("movie: {to_render} frames to make, {skipped} already done (skipped)");
    }
    fn frame_done(&self, _frame: i64, done: usize, to_render: usize) {
        let mut state = self.t0.lock().unwrap();
        let stage = done * 10 / to_render.max(1);
        if stage > state.1 {
            state.1 = stage;
            let s = state.0.elapsed().as_secs_f64();
            let rate = if s > 0.0 { done as f64 / s } else { 0.0 };
            eprintln!("movie: {done}/{to_render} frames, {rate:.1} frames/s");
        }
    }
}

pub fn run(args: MovieArgs) -> anyhow::Result<i32> {
    // Every input in drawing order: the positional ones with the shared options, then each
    // `--input` with its own (as `render`).
    let list: Vec<(PathBuf, InputStyle)> = args
        .input
        .iter()
        .map(|p| (p.clone(), InputStyle::default()))
        .chain(
            args.inputs
                .iter()
                .map(|a| (a.path.clone(), a.style.clone())),
        )
        .collect();
    if args.edition.is_some() && args.course.is_none() {
        bail!("--edition applies to --course 1e|1f only");
    }
    let sink = if let Some(path) = &args.apng {
        Sink::Apng {
            path: path.clone(),
            fps: args.fps,
        }
    } else if let Some(path) = &args.ffmpeg {
        Sink::Ffmpeg {
            path: path.clone(),
            bin: args.ffmpeg_bin.clone(),
            fps: args.fps,
        }
    } else if args.no_output {
        Sink::Discard
    } else if let Some(dir) = &args.output {
        Sink::Sequence {
            dir: dir.clone(),
            pattern: FramePattern::parse(&args.pattern).map_err(movie_hint)?,
        }
    } else {
        bail!("say where the frames go: -o DIR (a frame sequence), --apng FILE, --ffmpeg FILE, or --no-output");
    };
    let job = MovieJob {
        frames: args.frames,
        first: args.first.unwrap_or(0),
        last: args.last.unwrap_or(args.frames - 1),
        #[cfg(feature = "mpi")]
        shard: super::distributed::movie_shard(args.shard.is_some())?
            .map(|(index, count)| Shard {
                index: index as i64,
                count: count as i64,
            })
            .or(args.shard),
        #[cfg(not(feature = "mpi"))]
        shard: args.shard,
        resume: args.resume,
        sink,
        compression: args.compression,
        threads: args.threads,
    };
    job.validate().map_err(movie_hint)?;
    let transparent = args.view.background == Background::Transparent && args.course.is_none();
    // The overlay needs the mesh; whether the sink takes alpha is known now.
    FrameFinish {
        transparent,
        ..FrameFinish::default()
    }
    .validate_for(&job)
    .map_err(movie_hint)?;
    check_movie_outputs(&job)?;
    if args.course.is_none() {
        args.view.validate()?;
        args.picture.validate()?;
    }
    let ssaa = args.picture.ssaa;
    let (w, h) = match args.course {
        Some(_) => (1000, 1000),
        None => (args.view.size.width, args.view.size.height),
    };
    let workers = match args.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    check_image_memory(w * ssaa, h * ssaa, workers)?;

    let progress: Box<dyn Progress> = if args.quiet {
        Box::new(NoProgress)
    } else if std::io::stderr().is_terminal() {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "movie {wide_bar} {pos}/{len} frames, {fps}, {elapsed} elapsed, ETA {eta}",
            )
            .expect("a valid template")
            .with_key(
                "fps",
                |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.1} frames/s", state.per_sec());
                },
            ),
        );
        Box::new(Bar(bar))
    } else {
        Box::new(Lines {
            t0: Mutex::new((Instant::now(), 0)),
        })
    };

    let frames = args.frames;
    let report = if let Some(project) = args.course {
        let path = match &list[..] {
            [] => bail!("movie --course needs --input FILE (the project's mesh)"),
            [(path, style)] if *style == InputStyle::default() => path,
            [_] => bail!("movie --course draws the project's mesh as the course does: no :key=value options on --input"),
            _ => bail!("movie --course takes one input (the project's mesh), not {}", list.len()),
        };
        let mesh = meshshot_core::io::read_mesh(path)?;
        let edition = args.edition.unwrap_or_default();
        if project == CourseMovie::P1e && edition == Edition::E2016 && !args.quiet {
            eprintln!("note: the 2016 1E has no camera: every frame is the same image");
        }
        run_movie_reusing(
            &job,
            |i, scene| -> anyhow::Result<_> {
                let opts = match project {
                    CourseMovie::P1e => course::project_1e(&mesh, edition, i, frames),
                    CourseMovie::P1f => course::project_1f(&mesh, edition, i, frames),
                };
                build_scene_into(scene, &mesh, &opts)?;
                Ok(RenderOptions::default())
            },
            progress.as_ref(),
        )
        .map_err(movie_hint)?
    } else if args.inputs.is_empty() || (list.len() == 1 && list[0].1 == InputStyle::default()) {
        // One mesh (or the demo scene, or positional inputs joined as `render a b` joins
        // them): its scene rebuilt in place every frame.
        let mesh = match &list[..] {
            [] => args.view.load(None)?,
            [(path, _)] => args.view.load(Some(path))?,
            _ => {
                let meshes = list
                    .iter()
                    .map(|(p, _)| args.view.load(Some(p)))
                    .collect::<anyhow::Result<Vec<_>>>()?;
                combine(&meshes).map_err(with_hint)?
            }
        };
        let spec_of = |i: i64| ViewSpec {
            ssaa,
            ..args.view.spec(Some((i, frames)))
        };
        let spec0 = spec_of(0);
        note_fixed_camera(&spec0, args.quiet);
        // Fail on a bad option before starting the workers.
        meshshot_core::framing::prepare_view(&mesh, &spec0).map_err(with_hint)?;
        let finish = FrameFinish {
            ssaa,
            transparent,
            overlay: overlay_for(&args.picture, &spec0, || {
                scalar_bar_source(&mesh, &spec0).map_err(with_hint)
            })?,
        };
        run_movie_finished(
            &job,
            &finish,
            |i, scene| -> anyhow::Result<FrameScene> {
                let spec = spec_of(i);
                // A mesh too big for one scene a worker: the frame drawn in chunks.
                let chunked = chunk_limits(args.chunk_triangles)
                    .and_then(|limits| meshshot_core::api::view_in_chunks(&mesh, &spec, 1, limits));
                if let Some(done) = chunked {
                    return Ok(FrameScene::Drawn(done?.framebuffer));
                }
                let prepared = prepare(&mesh, &spec)?;
                build_scene_into(scene, &prepared.mesh, &prepared.scene)?;
                meshshot_core::framing::dress_scene(scene, &prepared.mesh, &spec);
                Ok(prepared.render.into())
            },
            progress.as_ref(),
        )
        .map_err(movie_hint)?
    } else {
        // Several inputs, or one with options: every frame is `render`'s picture of them with
        // that frame's camera (each input its own scene, framed on the union, joined in order).
        let meshes = list
            .iter()
            .map(|(p, _)| args.view.load(Some(p)))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let styles: Vec<&InputStyle> = list.iter().map(|(_, style)| style).collect();
        let spec_of = |i: i64| ViewSpec {
            ssaa,
            ..args.view.spec(Some((i, frames)))
        };
        let inputs_of =
            |spec: &ViewSpec| styled_inputs(&meshes, &styles, spec, args.view.edge_width);
        let name = |i: usize| list[i].0.display().to_string();
        let picture_error = |e: PictureError| picture_error(e, &name);
        let spec0 = spec_of(0);
        note_fixed_camera(&spec0, args.quiet);
        let inputs0 = inputs_of(&spec0);
        // Fail on a bad option before starting the workers.
        scene_of_inputs(&inputs0, &spec0).map_err(picture_error)?;
        let finish = FrameFinish {
            ssaa,
            transparent,
            overlay: overlay_for(&args.picture, &spec0, || {
                let sources = input_color_sources(&inputs0).map_err(picture_error)?;
                Ok(meshshot_core::api::field_source(&sources))
            })?,
        };
        run_movie_finished(
            &job,
            &finish,
            |i, scene| -> anyhow::Result<_> {
                let spec = spec_of(i);
                let (built, render) =
                    scene_of_inputs(&inputs_of(&spec), &spec).map_err(picture_error)?;
                *scene = built;
                Ok(render.into())
            },
            progress.as_ref(),
        )
        .map_err(movie_hint)?
    };
    if !args.quiet {
        eprintln!("{}", summary(&report, &job));
    }
    Ok(0)
}

/// A camera that is no orbit makes every frame the same: say so (unless quiet).
fn note_fixed_camera(spec: &ViewSpec, quiet: bool) {
    if !matches!(spec.camera, CameraSpec::Orbit { .. }) && !quiet {
        eprintln!("note: an explicit --camera does not move: every frame is the same image");
    }
}

/// The command line's hint for a movie error: the option to change.
fn movie_hint(e: MovieError) -> anyhow::Error {
    let hint = match &e {
        MovieError::NoFrames { .. } => Some("--frames"),
        MovieError::BadRange { .. } => Some("--first, --last and --frames"),
        MovieError::BadShard { .. } => Some("--shard"),
        MovieError::ResumeNeedsSequence => Some("--resume (use -o DIR)"),
        MovieError::ShardNeedsSequence => Some("--shard (use -o DIR)"),
        MovieError::TooManyFrames { .. } => Some("--frames, --first and --last"),
        MovieError::ApngExtension { .. } => Some("--apng"),
        MovieError::FfmpegNotFound { .. } => Some("--ffmpeg-bin"),
        MovieError::OddSize { .. } => Some("--size"),
        MovieError::BadPattern { .. } => Some("--pattern"),
        MovieError::Threads { .. } => Some("--threads"),
        MovieError::NoAlpha { .. } => Some("--background (or --pattern, --apng)"),
        _ => None,
    };
    match hint {
        Some(h) => anyhow::Error::new(e).context(h),
        None => anyhow::Error::new(e),
    }
}

/// The movie's output file (APNG, video) must be in a folder that exists; checked before the
/// input is read.
fn check_movie_outputs(job: &MovieJob) -> anyhow::Result<()> {
    match &job.sink {
        Sink::Apng { path, .. } | Sink::Ffmpeg { path, .. } => check_file_folder(path),
        Sink::Sequence { dir, .. } => super::output::check_output_folder(dir),
        Sink::Discard => Ok(()),
    }
}

fn ms_per_frame(d: std::time::Duration, n: usize) -> f64 {
    d.as_secs_f64() * 1e3 / n.max(1) as f64
}

/// The closing line: frames, time, rate, where the time went, where the frames are.
fn summary(r: &MovieReport, job: &MovieJob) -> String {
    let dest = match &job.sink {
        Sink::Sequence { dir, pattern } => format!("{}", dir.join(pattern.as_str()).display()),
        Sink::Apng { path, .. } | Sink::Ffmpeg { path, .. } => path.display().to_string(),
        Sink::Discard => "nothing (--no-output)".into(),
    };
    let mut s = format!(
        "movie: {} frames in {:.2} s ({:.1} frames/s, {} threads), {} skipped",
        r.rendered,
        r.wall.as_secs_f64(),
        r.frames_per_second(),
        r.threads,
        r.skipped
    );
    if r.removed_temps > 0 {
        s.push_str(&format!(
            ", {} stale temporary files removed",
            r.removed_temps
        ));
    }
    if r.rendered > 0 {
        s.push_str(&format!(
            "; per frame: scene {:.1} ms, render {:.1} ms, encode+write {:.1} ms",
            ms_per_frame(r.scene, r.rendered),
            ms_per_frame(r.render, r.rendered),
            ms_per_frame(r.encode, r.rendered)
        ));
        if !r.write.is_zero() {
            s.push_str(&format!(
                ", writer thread busy {:.2} s",
                r.write.as_secs_f64()
            ));
        }
    }
    s.push_str(&format!("; wrote {dest}"));
    s
}
