//! Movies: a frame range, a per-frame scene function and a sink in; a PNG/PNM frame sequence,
//! an animated PNG or an ffmpeg video (and a timing report) out, one frame per worker thread.
//!
//! # How a movie runs
//! The frames of the job (the range, minus other shards' frames, minus finished ones on
//! `resume`) are handed out in order from one counter to `threads` workers of a local rayon
//! pool. Each worker builds its frame's scene, renders it on one thread and encodes it, which
//! overlaps with the other workers' rendering:
//! - a **sequence** worker writes its frame file itself, atomically (a hidden temporary file in
//!   the same folder, then a rename), so an existing frame file is always complete;
//! - an **ordered** sink (APNG, ffmpeg) gets the encoded (APNG) or raw (ffmpeg) frames through a
//!   bounded channel; a writer thread puts them back in order. Workers never run more than a
//!   small window ahead of the writer, so the reorder buffer stays small.

use crate::io::image::{
    encode_png, write_image, ImageError, ImageFormat, PngCompression, RgbImage,
};
use crate::render::{render, RenderOptions, RenderPath};
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Any error a frame's scene function returns.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Errors of a movie; each names the frame and the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    #[error("frame pattern {pattern:?}: {message}")]
    BadPattern { pattern: String, message: String },
    #[error("{0}")]
    BadJob(String),
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("frame {frame}: {source}")]
    Scene {
        frame: i64,
        #[source]
        source: BoxError,
    },
    #[error("frame {frame}: writing {file}: {source}")]
    WriteFrame {
        frame: i64,
        file: String,
        #[source]
        source: ImageError,
    },
    #[error("frame {frame}: encoding PNG for {file}: {message}")]
    Encode {
        frame: i64,
        file: String,
        message: String,
    },
    #[error("frame {frame}: writing {file}: {source}")]
    WriteMovie {
        frame: i64,
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("frame {frame} is {got_w}x{got_h}, but the movie {file} is {want_w}x{want_h}")]
    SizeChanged {
        frame: i64,
        file: String,
        got_w: usize,
        got_h: usize,
        want_w: usize,
        want_h: usize,
    },
    #[error("{}: install it (apt-get install ffmpeg), point --ffmpeg-bin at it, or write a PNG sequence", ffmpeg_missing(bin))]
    FfmpegNotFound { bin: PathBuf },
    #[error("{file}: H.264 (yuv420p) needs an even width and height, and the frames are {width}x{height}: choose an even --size, or write a PNG sequence or --apng")]
    OddSize {
        file: String,
        width: usize,
        height: usize,
    },
    #[error("{file}: {message}")]
    Ffmpeg { file: String, message: String },
    #[error("{file}: the writer stopped after {written} of {total} frames")]
    Incomplete {
        file: String,
        written: usize,
        total: usize,
    },
}

fn ffmpeg_missing(bin: &Path) -> String {
    if bin == Path::new("ffmpeg") {
        "ffmpeg not found on PATH".to_string()
    } else {
        format!("ffmpeg not found at {}", bin.display())
    }
}

/// A frame file name: printf-like, exactly one `%d` or `%0Nd` field (`%%` is a literal `%`).
/// The extension picks the format: `.png`, or `.pnm` / `.ppm`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePattern {
    source: String,
    prefix: String,
    width: usize,
    suffix: String,
    format: ImageFormat,
}

impl FramePattern {
    /// Parses and validates a pattern such as `frame%04d.png`.
    pub fn parse(pattern: &str) -> Result<FramePattern, MovieError> {
        let bad = |message: &str| MovieError::BadPattern {
            pattern: pattern.into(),
            message: message.into(),
        };
        if pattern.contains(['/', '\\']) {
            return Err(bad(
                "it names files inside the output folder: no '/' or '\\'",
            ));
        }
        let (mut prefix, mut suffix) = (String::new(), String::new());
        let mut width = None;
        let mut chars = pattern.chars().peekable();
        while let Some(c) = chars.next() {
            let out = if width.is_none() {
                &mut prefix
            } else {
                &mut suffix
            };
            if c != '%' {
                out.push(c);
                continue;
            }
            if chars.peek() == Some(&'%') {
                chars.next();
                out.push('%');
                continue;
            }
            let mut digits = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                digits.push(d);
                chars.next();
            }
            if chars.next() != Some('d') {
                return Err(bad(
                    "only %d and %0Nd fields are understood (write %% for a literal %)",
                ));
            }
            if !digits.is_empty() && !digits.starts_with('0') {
                return Err(bad(&format!(
                    "%{digits}d pads with spaces: write %0{digits}d"
                )));
            }
            let w: usize = if digits.is_empty() {
                0
            } else {
                digits.parse().map_err(|_| bad("field width too large"))?
            };
            if w > 18 {
                return Err(bad("field width must be at most 18"));
            }
            if width.replace(w).is_some() {
                return Err(bad("it needs exactly one %d field, and has more"));
            }
        }
        let Some(width) = width else {
            return Err(bad(
                "it needs exactly one %d field (e.g. frame%04d.png), and has none",
            ));
        };
        let format = ImageFormat::from_path(Path::new(&format!("{prefix}0{suffix}")))
            .ok_or_else(|| bad("the extension must be .png, .pnm or .ppm (it picks the format)"))?;
        Ok(FramePattern {
            source: pattern.into(),
            prefix,
            width,
            suffix,
            format,
        })
    }

    /// The file name of `frame`.
    pub fn name(&self, frame: i64) -> String {
        format!(
            "{}{:0width$}{}",
            self.prefix,
            frame,
            self.suffix,
            width = self.width
        )
    }

    /// The frame a file name stands for, when it is one of this pattern's names.
    pub fn frame_of(&self, name: &str) -> Option<i64> {
        let digits = name
            .strip_prefix(&self.prefix)?
            .strip_suffix(&self.suffix)?;
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let frame: i64 = digits.parse().ok()?;
        (self.name(frame) == name).then_some(frame)
    }

    pub fn format(&self) -> ImageFormat {
        self.format
    }

    /// The pattern as written.
    pub fn as_str(&self) -> &str {
        &self.source
    }
}

/// Shard `index` of `count`: the frames with `frame % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: i64,
    pub count: i64,
}

impl Shard {
    /// `I/N` with `0 <= I < N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("expected I/N (e.g. 0/4), got {s:?}"))?;
        let index: i64 = i
            .trim()
            .parse()
            .map_err(|_| format!("bad shard index in {s:?}"))?;
        let count: i64 = n
            .trim()
            .parse()
            .map_err(|_| format!("bad shard count in {s:?}"))?;
        if count < 1 || index < 0 || index >= count {
            return Err(format!("shard {s:?}: need 0 <= I < N"));
        }
        Ok(Shard { index, count })
    }

    pub fn contains(&self, frame: i64) -> bool {
        frame.rem_euclid(self.count) == self.index
    }
}

/// Where the frames go.
#[derive(Debug, Clone)]
pub enum Sink {
    /// One image file per frame, `dir/pattern(frame)`.
    Sequence { dir: PathBuf, pattern: FramePattern },
    /// One animated PNG, frames in order, written atomically.
    Apng { path: PathBuf, fps: u16 },
    /// Raw RGB frames, in order, piped to `bin` (ffmpeg) encoding H.264 into `path`.
    Ffmpeg {
        path: PathBuf,
        bin: PathBuf,
        fps: u16,
    },
    /// Render and drop every frame (no encoding, no files): for measuring.
    Discard,
}

/// A movie to make.
#[derive(Debug, Clone)]
pub struct MovieJob {
    /// Frames on the camera path (`N` of `GetCamera(i, N)`): the movie is frames `0..N`.
    pub frames: i64,
    /// The sub-range to make, inclusive.
    pub first: i64,
    pub last: i64,
    pub shard: Option<Shard>,
    /// Skip frames whose file already exists (sequences only).
    pub resume: bool,
    pub sink: Sink,
    pub compression: PngCompression,
    /// Worker threads, one frame each (0 = all cores).
    pub threads: usize,
}

impl MovieJob {
    /// All `frames` frames into `sink`, fast compression, all cores.
    pub fn new(frames: i64, sink: Sink) -> MovieJob {
        MovieJob {
            frames,
            first: 0,
            last: frames - 1,
            shard: None,
            resume: false,
            sink,
            compression: PngCompression::Fast,
            threads: 0,
        }
    }

    /// Checks the numbers and the sink's constraints.
    pub fn validate(&self) -> Result<(), MovieError> {
        let bad = |m: String| Err(MovieError::BadJob(m));
        if self.frames < 1 {
            return bad(format!("--frames must be at least 1 (got {})", self.frames));
        }
        if self.first < 0 || self.last >= self.frames || self.first > self.last {
            return bad(format!(
                "the range {}..={} must lie in 0..={} (the movie's {} frames) with first <= last",
                self.first,
                self.last,
                self.frames - 1,
                self.frames
            ));
        }
        let ordered = matches!(self.sink, Sink::Apng { .. } | Sink::Ffmpeg { .. });
        if ordered && self.resume {
            return bad("--resume works with frame sequences only (an APNG or a video is written whole, atomically)".into());
        }
        if ordered && self.shard.is_some() {
            return bad("--shard works with frame sequences only: render the shards as PNGs, then encode the sequence".into());
        }
        if let Some(s) = self.shard {
            if s.count < 1 || s.index < 0 || s.index >= s.count {
                return bad(format!("shard {}/{}: need 0 <= I < N", s.index, s.count));
            }
        }
        if let Sink::Apng { fps, .. } | Sink::Ffmpeg { fps, .. } = self.sink {
            if fps == 0 {
                return bad("--fps must be at least 1".into());
            }
        }
        Ok(())
    }

    /// The frames of the range that belong to this job's shard, in order.
    pub fn frame_list(&self) -> Vec<i64> {
        (self.first.max(0)..=self.last)
            .filter(|&f| self.shard.is_none_or(|s| s.contains(f)))
            .collect()
    }
}

/// What a movie did, and where the time went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MovieReport {
    /// Frames in the range and the shard.
    pub planned: usize,
    pub rendered: usize,
    /// Frames skipped because their file existed (`resume`).
    pub skipped: usize,
    /// Stale temporary files of earlier, interrupted runs removed at the start.
    pub removed_temps: usize,
    pub threads: usize,
    pub wall: Duration,
    /// Summed over the workers: building scenes, rendering, encoding + writing frames.
    pub scene: Duration,
    pub render: Duration,
    pub encode: Duration,
    /// The ordered sink's writer thread, busy (not waiting for frames): assembling the APNG /
    /// feeding ffmpeg, and finishing the file.
    pub write: Duration,
    /// Frame size (of the last frame made; 0x0 when none was).
    pub width: usize,
    pub height: usize,
}

impl MovieReport {
    /// Frames made per second of wall time.
    pub fn frames_per_second(&self) -> f64 {
        let s = self.wall.as_secs_f64();
        if s > 0.0 {
            self.rendered as f64 / s
        } else {
            0.0
        }
    }
}

/// Progress callbacks; called from worker threads (hence `Sync`).
pub trait Progress: Sync {
    /// Before the first frame: frames to make now, and frames skipped as already done.
    fn start(&self, _to_render: usize, _skipped: usize) {}
    /// A frame is finished (its file written, or its turn taken by the APNG / ffmpeg writer):
    /// `done` of `to_render` so far.
    fn frame_done(&self, _frame: i64, _done: usize, _to_render: usize) {}
    /// After the last frame (not called on error).
    fn finish(&self, _report: &MovieReport) {}
}

/// No progress output.
pub struct NoProgress;

impl Progress for NoProgress {}

/// Is `name` a temporary file `write_atomic` (or the ffmpeg sink) makes for `target`:
/// `.target.tmp-<pid>-<n>` (optionally followed by `.ext`)?
pub fn is_temp_for(name: &str, target: &str) -> bool {
    let Some(rest) = name
        .strip_prefix('.')
        .and_then(|n| n.strip_prefix(target))
        .and_then(|n| n.strip_prefix(".tmp-"))
    else {
        return false;
    };
    let ids = rest.split_once('.').map_or(rest, |(ids, _ext)| ids);
    let Some((pid, n)) = ids.split_once('-') else {
        return false;
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    digits(pid) && digits(n)
}

/// The name a hidden temporary file of ours stands for (`.name.tmp-...` -> `name`).
fn temp_target(name: &str) -> Option<&str> {
    let inner = name.strip_prefix('.')?;
    let at = inner.rfind(".tmp-")?;
    let target = &inner[..at];
    is_temp_for(name, target).then_some(target)
}

/// Removes the stale temporary files in `dir` whose target `wanted` accepts. Returns how many.
fn remove_stale_temps(dir: &Path, wanted: impl Fn(&str) -> bool) -> Result<usize, MovieError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(source) => {
            return Err(MovieError::Io {
                file: dir.display().to_string(),
                source,
            })
        }
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if temp_target(name).is_some_and(&wanted) {
            let path = entry.path();
            match std::fs::remove_file(&path) {
                Ok(()) => removed += 1,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    return Err(MovieError::Io {
                        file: path.display().to_string(),
                        source,
                    })
                }
            }
        }
    }
    Ok(removed)
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn file_name_of(path: &Path) -> String {
    path.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Hands out frame positions in order; for ordered sinks, never more than `window` ahead of
/// the writer.
struct Dispatcher {
    total: usize,
    window: Option<usize>,
    state: Mutex<DispatchState>,
    cv: Condvar,
}

struct DispatchState {
    next_claim: usize,
    next_write: usize,
    failed: bool,
}

impl Dispatcher {
    fn new(total: usize, window: Option<usize>) -> Dispatcher {
        Dispatcher {
            total,
            window,
            state: Mutex::new(DispatchState {
                next_claim: 0,
                next_write: 0,
                failed: false,
            }),
            cv: Condvar::new(),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, DispatchState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The next frame position to make, or `None` when all are taken or the movie failed.
    fn claim(&self) -> Option<usize> {
        let mut s = self.lock();
        loop {
            if s.failed || s.next_claim >= self.total {
                return None;
            }
            if self.window.is_none_or(|w| s.next_claim < s.next_write + w) {
                s.next_claim += 1;
                return Some(s.next_claim - 1);
            }
            s = self.cv.wait(s).unwrap_or_else(|e| e.into_inner());
        }
    }

    fn written(&self, next_write: usize) {
        self.lock().next_write = next_write;
        self.cv.notify_all();
    }

    fn fail(&self) {
        self.lock().failed = true;
        self.cv.notify_all();
    }
}

/// A frame on its way to an ordered sink.
enum Payload {
    /// The zlib stream (IDAT data) of the frame's PNG, and its IHDR data.
    Png { ihdr: Vec<u8>, idat: Vec<u8> },
    /// RGB8, top row first.
    Raw {
        width: usize,
        height: usize,
        rgb: Vec<u8>,
    },
}

struct Timers {
    scene: AtomicU64,
    render: AtomicU64,
    encode: AtomicU64,
    width: AtomicUsize,
    height: AtomicUsize,
}

impl Timers {
    fn add(counter: &AtomicU64, d: Duration) {
        counter.fetch_add(d.as_nanos() as u64, Ordering::Relaxed);
    }
}

/// Makes the movie: every frame of `job` through `frame_scene` (the scene and render options
/// of frame `i`), rendered, encoded and written to the job's sink.
pub fn run_movie<F, E>(
    job: &MovieJob,
    frame_scene: F,
    progress: &dyn Progress,
) -> Result<MovieReport, MovieError>
where
    F: Fn(i64) -> Result<(Scene, RenderOptions), E> + Sync,
    E: Into<BoxError>,
{
    let t0 = Instant::now();
    job.validate()?;
    let planned = job.frame_list();
    let mut report = MovieReport {
        planned: planned.len(),
        ..MovieReport::default()
    };

    // Prepare the sink: folders, stale temporary files, frames already done.
    let frames: Vec<i64> = match &job.sink {
        Sink::Sequence { dir, pattern } => {
            std::fs::create_dir_all(dir).map_err(|source| MovieError::Io {
                file: dir.display().to_string(),
                source,
            })?;
            // Only our own frames' temporaries: another shard may be writing into `dir` now.
            report.removed_temps = remove_stale_temps(dir, |target| {
                pattern.frame_of(target).is_some_and(|f| {
                    f >= job.first && f <= job.last && job.shard.is_none_or(|s| s.contains(f))
                })
            })?;
            if job.resume {
                planned
                    .iter()
                    .copied()
                    .filter(|&f| !dir.join(pattern.name(f)).is_file())
                    .collect()
            } else {
                planned.clone()
            }
        }
        Sink::Apng { path, .. } | Sink::Ffmpeg { path, .. } => {
            let dir = parent_dir(path);
            std::fs::create_dir_all(dir).map_err(|source| MovieError::Io {
                file: dir.display().to_string(),
                source,
            })?;
            let name = file_name_of(path);
            report.removed_temps = remove_stale_temps(dir, |t| t == name)?;
            planned.clone()
        }
        Sink::Discard => planned.clone(),
    };
    report.skipped = planned.len() - frames.len();
    let threads = if job.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        job.threads
    };
    report.threads = threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("movie-{i}"))
        .build()
        .map_err(|e| MovieError::BadJob(format!("cannot start {threads} worker threads: {e}")))?;
    // Ordered sinks: set up the writer first, so a missing ffmpeg fails before any render.
    let ordered = matches!(job.sink, Sink::Apng { .. } | Sink::Ffmpeg { .. });
    let mut writer = match ordered && !frames.is_empty() {
        true => Some(OrderedWriter::open(job, &frames, &frame_scene)?),
        false => None,
    };
    progress.start(frames.len(), report.skipped);
    if frames.is_empty() {
        report.wall = t0.elapsed();
        progress.finish(&report);
        return Ok(report);
    }

    let timers = Timers {
        scene: AtomicU64::new(0),
        render: AtomicU64::new(0),
        encode: AtomicU64::new(0),
        width: AtomicUsize::new(0),
        height: AtomicUsize::new(0),
    };
    let done = AtomicUsize::new(0);
    let total = frames.len();

    // Build, render and (for sequences) write frame `frames[k]`; for ordered sinks, return its
    // payload.
    let make_frame = |k: usize| -> Result<(i64, Option<Payload>), MovieError> {
        let frame = frames[k];
        let t = Instant::now();
        let (scene, render_opts) = frame_scene(frame).map_err(|e| MovieError::Scene {
            frame,
            source: e.into(),
        })?;
        let t_scene = t.elapsed();
        let fb = render(&scene, &render_opts, RenderPath::Fast { threads: 1 });
        let t_render = t.elapsed() - t_scene;
        drop(scene);
        timers.width.store(fb.width, Ordering::Relaxed);
        timers.height.store(fb.height, Ordering::Relaxed);
        let payload = match &job.sink {
            Sink::Discard => None,
            Sink::Sequence { dir, pattern } => {
                let path = dir.join(pattern.name(frame));
                let img = RgbImage::from_framebuffer(&fb);
                write_image(&img, &path, job.compression).map_err(|source| {
                    MovieError::WriteFrame {
                        frame,
                        file: path.display().to_string(),
                        source,
                    }
                })?;
                None
            }
            Sink::Apng { path, .. } => {
                let img = RgbImage::from_framebuffer(&fb);
                let mut png = Vec::with_capacity(img.rgb.len() / 4);
                let encode_err = |message: String| MovieError::Encode {
                    frame,
                    file: path.display().to_string(),
                    message,
                };
                encode_png(&img, job.compression, &mut png)
                    .map_err(|e| encode_err(e.to_string()))?;
                let (ihdr, idat) = png_ihdr_and_idat(&png).map_err(encode_err)?;
                Some(Payload::Png { ihdr, idat })
            }
            Sink::Ffmpeg { .. } => Some(Payload::Raw {
                width: fb.width,
                height: fb.height,
                rgb: RgbImage::from_framebuffer(&fb).rgb,
            }),
        };
        Timers::add(&timers.scene, t_scene);
        Timers::add(&timers.render, t_render);
        Timers::add(&timers.encode, t.elapsed() - t_scene - t_render);
        Ok((frame, payload))
    };

    let window = 2 * threads + 2;
    let dispatcher = Dispatcher::new(total, ordered.then_some(window));

    let (worker_errors, writer_result) = match writer.as_mut() {
        None => {
            let results = pool.broadcast(|_| -> Result<(), MovieError> {
                while let Some(k) = dispatcher.claim() {
                    match make_frame(k) {
                        Ok((frame, _)) => {
                            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                            progress.frame_done(frame, n, total);
                        }
                        Err(e) => {
                            dispatcher.fail();
                            return Err(e);
                        }
                    }
                }
                Ok(())
            });
            (results, Ok(Duration::ZERO))
        }
        Some(writer) => {
            let (tx, rx) = mpsc::sync_channel::<(usize, Payload)>(window);
            std::thread::scope(|scope| {
                let writer_thread = scope.spawn(|| {
                    let t = Instant::now();
                    let result = writer.run(rx, &frames, &dispatcher, &done, progress);
                    if result.is_err() {
                        dispatcher.fail();
                    }
                    // Busy time: the writer's life minus its waits for the next frame.
                    result.map(|waited| t.elapsed().saturating_sub(waited))
                });
                let results = pool.broadcast(|_| -> Result<(), MovieError> {
                    let tx = tx.clone();
                    while let Some(k) = dispatcher.claim() {
                        match make_frame(k) {
                            Ok((_, Some(payload))) => {
                                if tx.send((k, payload)).is_err() {
                                    // The writer stopped; it reports why.
                                    dispatcher.fail();
                                    return Ok(());
                                }
                            }
                            Ok((_, None)) => unreachable!("ordered sinks get a payload"),
                            Err(e) => {
                                dispatcher.fail();
                                return Err(e);
                            }
                        }
                    }
                    Ok(())
                });
                drop(tx);
                let writer_result = writer_thread
                    .join()
                    .unwrap_or_else(|p| std::panic::resume_unwind(p));
                (results, writer_result)
            })
        }
    };
    // A worker's error is the cause; the writer's "incomplete" follows from it.
    if let Some(e) = worker_errors.into_iter().find_map(Result::err) {
        return Err(e);
    }
    report.write = writer_result?;
    report.rendered = done.load(Ordering::Relaxed);
    report.scene = Duration::from_nanos(timers.scene.load(Ordering::Relaxed));
    report.render = Duration::from_nanos(timers.render.load(Ordering::Relaxed));
    report.encode = Duration::from_nanos(timers.encode.load(Ordering::Relaxed));
    report.width = timers.width.load(Ordering::Relaxed);
    report.height = timers.height.load(Ordering::Relaxed);
    report.wall = t0.elapsed();
    progress.finish(&report);
    Ok(report)
}

/// The writer of an ordered sink: frames in, in any order; the file, in order, out.
enum OrderedWriter {
    Apng {
        path: PathBuf,
        fps: u16,
    },
    Ffmpeg {
        path: PathBuf,
        tmp: PathBuf,
        child: std::process::Child,
        stderr: Option<std::thread::JoinHandle<String>>,
        width: usize,
        height: usize,
    },
}

impl OrderedWriter {
    fn open<F, E>(job: &MovieJob, frames: &[i64], frame_scene: &F) -> Result<Self, MovieError>
    where
        F: Fn(i64) -> Result<(Scene, RenderOptions), E> + Sync,
        E: Into<BoxError>,
    {
        match &job.sink {
            Sink::Apng { path, fps } => Ok(OrderedWriter::Apng {
                path: path.clone(),
                fps: *fps,
            }),
            Sink::Ffmpeg { path, bin, fps } => {
                // The frame size, from the first frame's scene.
                let (scene, _) = frame_scene(frames[0]).map_err(|e| MovieError::Scene {
                    frame: frames[0],
                    source: e.into(),
                })?;
                let (width, height) = (scene.width, scene.height);
                drop(scene);
                let file = path.display().to_string();
                if width % 2 == 1 || height % 2 == 1 {
                    return Err(MovieError::OddSize {
                        file,
                        width,
                        height,
                    });
                }
                let name = file_name_of(path);
                let ext = path
                    .extension()
                    .map(|e| format!(".{}", e.to_string_lossy()))
                    .unwrap_or_default();
                let tmp =
                    parent_dir(path).join(format!(".{name}.tmp-{}-0{ext}", std::process::id()));
                let mut child = std::process::Command::new(bin)
                    .args(["-hide_banner", "-loglevel", "error", "-y"])
                    .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
                    .args(["-s", &format!("{width}x{height}")])
                    .args(["-r", &fps.to_string()])
                    .args(["-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
                    .arg(&tmp)
                    .stdin(std::process::Stdio::piped())
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .map_err(|e| match e.kind() {
                        std::io::ErrorKind::NotFound => {
                            MovieError::FfmpegNotFound { bin: bin.clone() }
                        }
                        _ => MovieError::Ffmpeg {
                            file: file.clone(),
                            message: format!("cannot run {}: {e}", bin.display()),
                        },
                    })?;
                let stderr = child.stderr.take().map(|mut s| {
                    std::thread::spawn(move || {
                        let mut buf = Vec::new();
                        let _ = s.read_to_end(&mut buf);
                        String::from_utf8_lossy(&buf).into_owned()
                    })
                });
                Ok(OrderedWriter::Ffmpeg {
                    path: path.clone(),
                    tmp,
                    child,
                    stderr,
                    width,
                    height,
                })
            }
            Sink::Sequence { .. } | Sink::Discard => unreachable!("not an ordered sink"),
        }
    }

    /// Receives every frame, writes them in order, and finishes the file.
    fn run(
        &mut self,
        rx: mpsc::Receiver<(usize, Payload)>,
        frames: &[i64],
        dispatcher: &Dispatcher,
        done: &AtomicUsize,
        progress: &dyn Progress,
    ) -> Result<Duration, MovieError> {
        let total = frames.len();
        let waited = std::cell::Cell::new(Duration::ZERO);
        // Frames in order: from the channel through a small reorder buffer.
        let in_order = |sink: &mut dyn FnMut(usize, Payload) -> Result<(), MovieError>| {
            let mut pending = BTreeMap::new();
            let mut next = 0;
            loop {
                let t = Instant::now();
                let Ok((k, payload)) = rx.recv() else { break };
                waited.set(waited.get() + t.elapsed());
                pending.insert(k, payload);
                while let Some(p) = pending.remove(&next) {
                    sink(next, p)?;
                    next += 1;
                    dispatcher.written(next);
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress.frame_done(frames[next - 1], n, total);
                }
            }
            Ok::<usize, MovieError>(next)
        };
        let result = match self {
            OrderedWriter::Apng { path, fps } => {
                let file = path.display().to_string();
                let (fps, path) = (*fps, path.clone());
                let mut failure = None;
                let result = crate::io::atomic::write_atomic(&path, |w| {
                    let mut apng = ApngWriter::new(w, total as u32, fps);
                    let n = in_order(&mut |k, p| {
                        let Payload::Png { ihdr, idat } = p else {
                            unreachable!("APNG frames are PNG payloads")
                        };
                        apng.frame(&ihdr, &idat)
                            .map_err(|source| MovieError::WriteMovie {
                                frame: frames[k],
                                file: file.clone(),
                                source,
                            })
                    });
                    match n {
                        Ok(n) if n == total => apng.finish(),
                        Ok(written) => {
                            failure = Some(MovieError::Incomplete {
                                file: file.clone(),
                                written,
                                total,
                            });
                            Err(std::io::Error::other("incomplete"))
                        }
                        Err(e) => {
                            failure = Some(e);
                            Err(std::io::Error::other("failed"))
                        }
                    }
                });
                result.map_err(|source| failure.unwrap_or(MovieError::Io { file, source }))
            }
            OrderedWriter::Ffmpeg {
                path,
                tmp,
                child,
                stderr,
                width,
                height,
            } => {
                let file = path.display().to_string();
                let mut stdin = child.stdin.take();
                let mut pipe_error = None;
                let n = in_order(&mut |k, p| {
                    let Payload::Raw {
                        width: got_w,
                        height: got_h,
                        rgb,
                    } = p
                    else {
                        unreachable!("ffmpeg frames are raw")
                    };
                    if (got_w, got_h) != (*width, *height) {
                        return Err(MovieError::SizeChanged {
                            frame: frames[k],
                            file: file.clone(),
                            got_w,
                            got_h,
                            want_w: *width,
                            want_h: *height,
                        });
                    }
                    let w = stdin.as_mut().expect("stdin is open while frames arrive");
                    w.write_all(&rgb).map_err(|e| {
                        let message = format!("frame {}: writing to ffmpeg: {e}", frames[k]);
                        pipe_error = Some(message.clone());
                        MovieError::Ffmpeg {
                            file: file.clone(),
                            message,
                        }
                    })
                });
                drop(stdin);
                let complete = matches!(n, Ok(m) if m == total);
                if !complete {
                    let _ = child.kill();
                }
                let status = child.wait();
                let log = stderr
                    .take()
                    .and_then(|h| h.join().ok())
                    .unwrap_or_default();
                let log = log.trim();
                let fail = |message: String| {
                    let _ = std::fs::remove_file(&*tmp);
                    MovieError::Ffmpeg {
                        file: file.clone(),
                        message,
                    }
                };
                let with_log = |m: String| {
                    if log.is_empty() {
                        m
                    } else {
                        format!("{m}; ffmpeg said: {log}")
                    }
                };
                match n {
                    Err(e) => {
                        let _ = std::fs::remove_file(&*tmp);
                        if let Some(message) = pipe_error {
                            return Err(fail(with_log(message)));
                        }
                        return Err(e);
                    }
                    Ok(m) if m < total => {
                        let _ = std::fs::remove_file(&*tmp);
                        return Err(MovieError::Incomplete {
                            file,
                            written: m,
                            total,
                        });
                    }
                    Ok(_) => {}
                }
                match status {
                    Ok(s) if s.success() => {}
                    Ok(s) => return Err(fail(with_log(format!("ffmpeg failed ({s})")))),
                    Err(e) => return Err(fail(format!("waiting for ffmpeg: {e}"))),
                }
                std::fs::rename(&*tmp, &*path).map_err(|source| {
                    let _ = std::fs::remove_file(&*tmp);
                    MovieError::Io {
                        file: file.clone(),
                        source,
                    }
                })
            }
        };
        result.map(|()| waited.get())
    }
}

/// The IHDR data and the concatenated IDAT data (the zlib stream) of a PNG file.
fn png_ihdr_and_idat(png: &[u8]) -> Result<(Vec<u8>, Vec<u8>), String> {
    const SIG: &[u8] = b"\x89PNG\r\n\x1a\n";
    if !png.starts_with(SIG) {
        return Err("not a PNG".into());
    }
    let (mut ihdr, mut idat) = (None, Vec::new());
    let mut pos = SIG.len();
    while pos + 8 <= png.len() {
        let len = u32::from_be_bytes(png[pos..pos + 4].try_into().unwrap()) as usize;
        let kind = &png[pos + 4..pos + 8];
        let data = png
            .get(pos + 8..pos + 8 + len)
            .ok_or("truncated PNG chunk")?;
        match kind {
            b"IHDR" => ihdr = Some(data.to_vec()),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            _ => {}
        }
        pos += 12 + len;
    }
    Ok((ihdr.ok_or("PNG without IHDR")?, idat))
}

/// CRC-32 (ISO 3309, as PNG uses) of `parts` concatenated.
fn crc32(parts: &[&[u8]]) -> u32 {
    static TABLE: std::sync::OnceLock<[u32; 256]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let mut t = [0u32; 256];
        for (n, e) in t.iter_mut().enumerate() {
            let mut c = n as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
            *e = c;
        }
        t
    });
    let mut c = 0xFFFF_FFFFu32;
    for part in parts {
        for &b in *part {
            c = table[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
        }
    }
    c ^ 0xFFFF_FFFF
}

/// An animated PNG assembled from per-frame zlib streams: frame 0 is also the default image.
struct ApngWriter<'a> {
    w: &'a mut dyn Write,
    frames: u32,
    fps: u16,
    seq: u32,
    written: u32,
    ihdr: Option<Vec<u8>>,
}

impl<'a> ApngWriter<'a> {
    fn new(w: &'a mut dyn Write, frames: u32, fps: u16) -> Self {
        ApngWriter {
            w,
            frames,
            fps,
            seq: 0,
            written: 0,
            ihdr: None,
        }
    }

    fn chunk(&mut self, kind: &[u8; 4], data: &[&[u8]]) -> std::io::Result<()> {
        let len: usize = data.iter().map(|d| d.len()).sum();
        let len = u32::try_from(len)
            .ok()
            .filter(|&l| l < 1 << 31)
            .ok_or_else(|| std::io::Error::other("PNG chunk too large"))?;
        self.w.write_all(&len.to_be_bytes())?;
        self.w.write_all(kind)?;
        for d in data {
            self.w.write_all(d)?;
        }
        let mut parts: Vec<&[u8]> = vec![kind];
        parts.extend_from_slice(data);
        self.w.write_all(&crc32(&parts).to_be_bytes())
    }

    fn frame(&mut self, ihdr: &[u8], idat: &[u8]) -> std::io::Result<()> {
        match &self.ihdr {
            None => {
                self.w.write_all(b"\x89PNG\r\n\x1a\n")?;
                self.chunk(b"IHDR", &[ihdr])?;
                let mut actl = Vec::with_capacity(8);
                actl.extend_from_slice(&self.frames.to_be_bytes());
                actl.extend_from_slice(&0u32.to_be_bytes()); // loop forever
                self.chunk(b"acTL", &[&actl])?;
                self.ihdr = Some(ihdr.to_vec());
            }
            Some(first) if first.as_slice() != ihdr => {
                return Err(std::io::Error::other(
                    "the frame's size differs from the first frame's",
                ))
            }
            Some(_) => {}
        }
        let mut fctl = Vec::with_capacity(26);
        fctl.extend_from_slice(&self.seq.to_be_bytes());
        fctl.extend_from_slice(&ihdr[0..8]); // width, height
        fctl.extend_from_slice(&0u32.to_be_bytes()); // x offset
        fctl.extend_from_slice(&0u32.to_be_bytes()); // y offset
        fctl.extend_from_slice(&1u16.to_be_bytes()); // delay: 1 / fps s
        fctl.extend_from_slice(&self.fps.to_be_bytes());
        fctl.extend_from_slice(&[0, 0]); // dispose none, blend source
        self.chunk(b"fcTL", &[&fctl])?;
        self.seq += 1;
        if self.written == 0 {
            self.chunk(b"IDAT", &[idat])?;
        } else {
            let seq = self.seq.to_be_bytes();
            self.chunk(b"fdAT", &[&seq, idat])?;
            self.seq += 1;
        }
        self.written += 1;
        Ok(())
    }

    fn finish(&mut self) -> std::io::Result<()> {
        if self.written != self.frames {
            return Err(std::io::Error::other(format!(
                "{} of {} frames written",
                self.written, self.frames
            )));
        }
        self.chunk(b"IEND", &[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_of_iend_is_the_known_value() {
        assert_eq!(crc32(&[b"IEND"]), 0xAE42_6082);
    }

    #[test]
    fn temp_names() {
        assert!(is_temp_for(".frame0001.png.tmp-123-4", "frame0001.png"));
        assert!(is_temp_for(".out.mp4.tmp-123-0.mp4", "out.mp4"));
        assert!(!is_temp_for(".frame0001.png.tmp-x-4", "frame0001.png"));
        assert!(!is_temp_for("frame0001.png.tmp-1-4", "frame0001.png"));
        assert_eq!(temp_target(".frame0001.png.tmp-1-4"), Some("frame0001.png"));
        assert_eq!(temp_target(".frame0001.png"), None);
    }
}
