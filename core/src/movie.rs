//! Movies: a frame range, a per-frame scene (or frame) function and a sink in; a PNG/PNM frame
//! sequence, an animated PNG or an ffmpeg video (and a timing report) out, one frame per worker
//! thread.
//!
//! # How a movie runs
//! The frames of the job (the range, minus other shards' frames, minus finished ones on
//! `resume`) are handed out in order, one at a time, by a dispatcher to `threads` workers of a
//! local rayon pool; the frame list is never built (a job of 10^12 frames starts at once). Each
//! worker builds its frame's scene, renders it on one thread and encodes it, which overlaps with
//! the other workers' rendering:
//! - a **sequence** worker writes its frame file itself, atomically (a hidden temporary file in
//!   the same folder, then a rename), so an existing frame file is always complete;
//! - an **ordered** sink (APNG, ffmpeg) gets the encoded (APNG) or raw (ffmpeg) frames through a
//!   bounded channel; a writer thread puts them back in order. Workers never run more than a
//!   small window ahead of the writer, so the reorder buffer stays small.
//!
//! # Folders and temporary files
//! A frame sequence's folder is created when missing, but its parent must exist; an APNG's or a
//! video's folder must exist. At the start, leftover temporary files of *this job's* outputs are
//! removed when the run that made them is gone (the pid in their name no longer runs, see
//! [`crate::io::atomic`]); a live run's temporaries are left alone. Two runs writing the same
//! frames of one folder at once both succeed: each frame file is renamed into place whole, and
//! the last rename wins (the frames are the same bytes). Give concurrent runs disjoint shards.
//!
//! # Finishing frames
//! [`run_movie_finished`] finishes every frame as a picture is finished
//! ([`crate::postprocess::finish`], then [`crate::overlay::draw`]), in the frame's worker: the
//! scene is rendered at `ssaa` times the picture's size, box-filtered down, given an alpha
//! channel when transparent (PNG sequences and APNG frames are then RGBA; PNM frames and ffmpeg
//! videos are refused, having no alpha), and annotated. Frame `k` is then byte for byte the
//! picture `render` makes with frame `k`'s camera and the same options.

use crate::io::atomic::{temp_owner_is_gone, temp_target, TempFile};
use crate::io::image::{
    encode_png_rows, flip_rows, write_rows, Durability, ImageError, ImageFormat, PngCompression,
    PngRows, RowOrder,
};
use crate::overlay::Overlay;
use crate::raster::fast::{Renderer, Simd};
use crate::render::RenderOptions;
use crate::scene::Scene;
use std::collections::{BTreeMap, HashSet};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Any error a frame's scene function returns.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// What is done to every rendered frame before it is encoded (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameFinish {
    /// The scenes are rendered at this many times the picture's size (1, or 0: as rendered).
    pub ssaa: usize,
    /// An RGBA picture whose alpha is the coverage (PNG sequences and APNG only).
    pub transparent: bool,
    /// The title and scalar bar drawn on every frame.
    pub overlay: Overlay,
}

impl FrameFinish {
    /// Nothing to do: the frame is the framebuffer as rendered.
    fn is_identity(&self) -> bool {
        self.ssaa <= 1 && !self.transparent && self.overlay.is_empty()
    }

    /// Checks that the job's sink can hold these frames (transparent frames need PNG).
    pub fn validate_for(&self, job: &MovieJob) -> Result<(), MovieError> {
        if !self.transparent {
            return Ok(());
        }
        match &job.sink {
            Sink::Ffmpeg { path, .. } => Err(MovieError::NoAlpha {
                what: format!("the ffmpeg video {} (H.264 frames are RGB)", path.display()),
            }),
            Sink::Sequence { pattern, .. } if pattern.format() != ImageFormat::Png => {
                Err(MovieError::NoAlpha {
                    what: format!("a PNM frame sequence ({})", pattern.as_str()),
                })
            }
            _ => Ok(()),
        }
    }
}

/// Errors of a movie; each names the frame and the file concerned. The messages name the job's
/// fields, never a program's options: a command line adds its own hints.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    /// A frame file-name pattern that [`FramePattern::parse`] rejects.
    #[error("frame pattern {pattern:?}: {message}")]
    BadPattern {
        /// The pattern as given.
        pattern: String,
        /// What is wrong with it (no `%d` field, two fields, an unknown extension, ...).
        message: String,
    },
    /// Transparent frames asked of a sink without an alpha channel.
    #[error("transparent frames need PNG: {what} has no alpha channel (use PNG frames or an APNG, or a background colour)")]
    NoAlpha {
        /// The sink that cannot hold them.
        what: String,
    },
    /// [`MovieJob::frames`] is below 1.
    #[error("a movie needs at least 1 frame on its camera path (got {frames})")]
    NoFrames {
        /// The job's frame count.
        frames: i64,
    },
    #[error(
        "the range {first}..={last} must lie in 0..={} (the movie's {frames} frames) with first <= last",
        frames - 1
    )]
    /// The sub-range `first..=last` is empty or leaves `0..frames`.
    BadRange {
        /// First frame of the range.
        first: i64,
        /// Last frame of the range (inclusive).
        last: i64,
        /// Frames on the camera path.
        frames: i64,
    },
    /// A [`Shard`] whose index is not in `0..count`.
    #[error("shard {index}/{count}: need 0 <= index < count")]
    BadShard {
        /// The shard's index.
        index: i64,
        /// The number of shards.
        count: i64,
    },
    /// `resume` was asked for with an APNG or ffmpeg sink.
    #[error("resuming works with frame sequences only (an APNG or a video is written whole, atomically)")]
    ResumeNeedsSequence,
    /// A shard was asked for with an APNG or ffmpeg sink.
    #[error("sharding works with frame sequences only: render the shards as frame files, then encode the sequence")]
    ShardNeedsSequence,
    #[error("an APNG holds at most {max} frames, and the job has {frames}", max = u32::MAX)]
    /// More frames than an APNG's 32-bit frame count holds (or a frame rate whose delay does
    /// not fit the APNG's 16-bit fields).
    TooManyFrames {
        /// The frames the job would write.
        frames: u64,
    },
    #[error("{file}: an animated PNG is a PNG file: name it .png or .apng")]
    /// An APNG sink's file name ends neither in `.png` nor in `.apng`.
    ApngExtension {
        /// The APNG file.
        file: String,
    },
    #[error("{file}: the folder {folder} does not exist (create it first)")]
    /// The folder an output goes into (or a sequence folder's parent) does not exist.
    NoFolder {
        /// The output file or folder.
        file: String,
        /// The missing folder.
        folder: String,
    },
    #[error("cannot start {threads} worker threads: {message}")]
    /// The worker thread pool could not be built.
    Threads {
        /// Worker threads asked for (after `0` became the core count).
        threads: usize,
        /// The pool builder's error.
        message: String,
    },
    /// Reading a folder, creating it, removing a stale temporary, or writing / renaming an
    /// output file failed.
    #[error("{file}")]
    Io {
        /// The file or folder concerned.
        file: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The caller's scene function failed for a frame.
    #[error("frame {frame}")]
    Scene {
        /// The frame whose scene was asked for.
        frame: i64,
        /// The scene function's error.
        #[source]
        source: BoxError,
    },
    /// Writing one file of a frame sequence failed.
    #[error("frame {frame}")]
    WriteFrame {
        /// The frame being written.
        frame: i64,
        /// The image writer's error (it names the file).
        #[source]
        source: ImageError,
    },
    #[error("frame {frame}: encoding PNG for {file}: {message}")]
    /// Encoding a frame as PNG (for an APNG) failed.
    Encode {
        /// The frame being encoded.
        frame: i64,
        /// The APNG file it was meant for.
        file: String,
        /// The encoder's error.
        message: String,
    },
    #[error("frame {frame}: writing {file}")]
    /// Appending a frame to the APNG file failed.
    WriteMovie {
        /// The frame being appended.
        frame: i64,
        /// The APNG file.
        file: String,
        /// The write error.
        #[source]
        source: std::io::Error,
    },
    #[error("frame {frame} is {got_w}x{got_h}, but the movie {file} is {want_w}x{want_h}")]
    /// A frame for a video has another size than the first frame (a video has one size).
    SizeChanged {
        /// The frame of the wrong size.
        frame: i64,
        /// The video file.
        file: String,
        /// That frame's width in pixels.
        got_w: usize,
        /// That frame's height in pixels.
        got_h: usize,
        /// The video's width (the first frame's).
        want_w: usize,
        /// The video's height (the first frame's).
        want_h: usize,
    },
    #[error("{}: install it (apt-get install ffmpeg), name another ffmpeg program, or write a frame sequence", ffmpeg_missing(bin))]
    /// The ffmpeg program could not be started because it does not exist.
    FfmpegNotFound {
        /// The program asked for (`ffmpeg` means: looked up on `PATH`).
        bin: PathBuf,
    },
    #[error("{file}: H.264 (yuv420p) needs an even width and height, and the frames are {width}x{height}: choose an even size, or write a frame sequence or an APNG")]
    /// A video's frames have an odd width or height, which yuv420p cannot hold.
    OddSize {
        /// The video file.
        file: String,
        /// The frame width in pixels.
        width: usize,
        /// The frame height in pixels.
        height: usize,
    },
    #[error("{file}: {message}")]
    /// ffmpeg could not be run, its input pipe broke, or it exited with a failure.
    Ffmpeg {
        /// The video file.
        file: String,
        /// What went wrong, with ffmpeg's own error output when it wrote any.
        message: String,
    },
    #[error("{file}: the writer stopped after {written} of {total} frames")]
    /// The APNG or ffmpeg writer got fewer frames than planned (a worker stopped early); the
    /// partial file is not kept.
    Incomplete {
        /// The APNG or video file.
        file: String,
        /// Frames the writer got.
        written: u64,
        /// Frames it was to get.
        total: u64,
    },
}

fn ffmpeg_missing(bin: &Path) -> String {
    if bin == Path::new("ffmpeg") {
        "ffmpeg not found on PATH".to_string()
    } else {
        format!("ffmpeg not found at {}", bin.display())
    }
}

/// Frames per second of an APNG or a video, as a fraction `num / den` (`29.97` is 2997/100).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRate {
    /// Frames (the numerator); parsing (`str::parse`) reduces the fraction and keeps both
    /// parts below 65536.
    pub num: u32,
    /// Seconds (the denominator); 1 for a whole rate.
    pub den: u32,
}

impl FrameRate {
    /// Whole frames per second.
    pub const fn whole(fps: u32) -> FrameRate {
        FrameRate { num: fps, den: 1 }
    }

    /// The rate as a number.
    pub fn as_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The APNG frame delay `delay_num / delay_den` seconds (`den / num`, both 16-bit).
    fn apng_delay(self) -> Option<(u16, u16)> {
        Some((u16::try_from(self.den).ok()?, u16::try_from(self.num).ok()?))
    }
}

impl std::fmt::Display for FrameRate {
    /// `30`, or `2997/100` (the form ffmpeg's `-r` takes).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl std::str::FromStr for FrameRate {
    type Err = String;

    /// `30`, `29.97` (up to 4 decimals) or `30000/1001`; more than 0 and at most 1000 frames per
    /// second, and exact as an APNG delay (numerator and denominator below 65536 once reduced).
    fn from_str(s: &str) -> Result<FrameRate, String> {
        let t = s.trim();
        let bad = || format!("{s:?} is not a frame rate (e.g. 30, 29.97 or 30000/1001)");
        let digits =
            |d: &str| !d.is_empty() && d.len() <= 9 && d.bytes().all(|b| b.is_ascii_digit());
        let (num, den): (u64, u64) = if let Some((n, d)) = t.split_once('/') {
            let (n, d) = (n.trim(), d.trim());
            if !digits(n) || !digits(d) {
                return Err(bad());
            }
            (n.parse().map_err(|_| bad())?, d.parse().map_err(|_| bad())?)
        } else {
            let (int, frac) = t.split_once('.').unwrap_or((t, ""));
            let int = if int.is_empty() { "0" } else { int };
            if !digits(int) || !(frac.is_empty() || digits(frac)) || frac.len() > 4 {
                return Err(bad());
            }
            let scale = 10u64.pow(frac.len() as u32);
            let frac_value: u64 = if frac.is_empty() {
                0
            } else {
                frac.parse().map_err(|_| bad())?
            };
            let int_value: u64 = int.parse().map_err(|_| bad())?;
            (int_value * scale + frac_value, scale)
        };
        if num == 0 || den == 0 || num > 1000 * den {
            return Err(format!(
                "frame rate {s:?}: must be more than 0 and at most 1000 frames per second"
            ));
        }
        let g = gcd(num, den);
        let (num, den) = (num / g, den / g);
        if num > u16::MAX as u64 || den > u16::MAX as u64 {
            return Err(format!(
                "frame rate {s:?} is too fine for an APNG frame delay (at most 65535/65535): round it"
            ));
        }
        Ok(FrameRate {
            num: num as u32,
            den: den as u32,
        })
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

    /// The image format the pattern's extension picks (PNG, or PNM for `.pnm` / `.ppm`).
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
    /// Which shard this is, in `0..count`.
    pub index: i64,
    /// How many shards the frames are split into (at least 1).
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

    /// Does `frame` belong to this shard? (Negative frames count modulo `count` as well.)
    pub fn contains(&self, frame: i64) -> bool {
        frame.rem_euclid(self.count) == self.index
    }
}

/// Where the frames go.
#[derive(Debug, Clone)]
pub enum Sink {
    /// One image file per frame, `dir/pattern(frame)`. `dir` is created when missing (its parent
    /// must exist).
    Sequence {
        /// The folder the frame files go into.
        dir: PathBuf,
        /// The frame file names (and, by their extension, the image format).
        pattern: FramePattern,
    },
    /// One animated PNG (`.png` or `.apng`), frames in order, written atomically; its folder
    /// must exist.
    Apng {
        /// The APNG file.
        path: PathBuf,
        /// Playback rate, stored as each frame's delay.
        fps: FrameRate,
    },
    /// Raw RGB frames, in order, piped to `bin` (ffmpeg) encoding H.264 into `path` (its folder
    /// must exist).
    Ffmpeg {
        /// The video file; ffmpeg picks the container by its extension.
        path: PathBuf,
        /// The ffmpeg program: a path, or a bare name looked up on `PATH`.
        bin: PathBuf,
        /// Frame rate, passed to ffmpeg as `-r`.
        fps: FrameRate,
    },
    /// Render and drop every frame (no encoding, no files): for measuring.
    Discard,
}

impl Sink {
    /// APNG and ffmpeg: one file, frames in order.
    fn is_ordered(&self) -> bool {
        matches!(self, Sink::Apng { .. } | Sink::Ffmpeg { .. })
    }
}

/// A movie to make.
#[derive(Debug, Clone)]
pub struct MovieJob {
    /// Frames on the camera path (`N` of `GetCamera(i, N)`): the movie is frames `0..N`.
    pub frames: i64,
    /// The first frame of the sub-range to make.
    pub first: i64,
    /// The last frame of the sub-range to make (inclusive).
    pub last: i64,
    /// Make only this shard's frames of the range (sequences only); `None`: all of them.
    pub shard: Option<Shard>,
    /// Skip frames whose file already exists and is whole ([`crate::io::image::is_whole_image_file`]; sequences only).
    pub resume: bool,
    /// Where the frames go.
    pub sink: Sink,
    /// PNG compression effort for PNG frame files and APNG frames (ignored for PNM and ffmpeg).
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

    /// Checks the numbers and the sink's constraints (before any file is touched).
    pub fn validate(&self) -> Result<(), MovieError> {
        if self.frames < 1 {
            return Err(MovieError::NoFrames {
                frames: self.frames,
            });
        }
        if self.first < 0 || self.last >= self.frames || self.first > self.last {
            return Err(MovieError::BadRange {
                first: self.first,
                last: self.last,
                frames: self.frames,
            });
        }
        let ordered = self.sink.is_ordered();
        if ordered && self.resume {
            return Err(MovieError::ResumeNeedsSequence);
        }
        if ordered && self.shard.is_some() {
            return Err(MovieError::ShardNeedsSequence);
        }
        if let Some(s) = self.shard {
            if s.count < 1 || s.index < 0 || s.index >= s.count {
                return Err(MovieError::BadShard {
                    index: s.index,
                    count: s.count,
                });
            }
        }
        if let Sink::Apng { path, .. } = &self.sink {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            if !matches!(ext.as_deref(), Some("png" | "apng")) {
                return Err(MovieError::ApngExtension {
                    file: path.display().to_string(),
                });
            }
            if self.planned_frames() > u32::MAX as u64 {
                return Err(MovieError::TooManyFrames {
                    frames: self.planned_frames(),
                });
            }
        }
        Ok(())
    }

    /// How many frames of the range belong to this job's shard (counted, not listed).
    pub fn planned_frames(&self) -> u64 {
        if self.first > self.last {
            return 0;
        }
        let (first, last) = (self.first.max(0), self.last);
        match self.shard {
            None => (last - first) as u64 + 1,
            Some(s) => {
                // Frames f in [first, last] with f = index (mod count).
                let upto = |x: i64| (x - s.index).div_euclid(s.count);
                (upto(last) - upto(first - 1)).max(0) as u64
            }
        }
    }

    /// The frames of the range that belong to this job's shard, in order, one at a time.
    pub fn planned(&self) -> impl Iterator<Item = i64> + Send + 'static {
        let (first, last) = (self.first.max(0), self.last);
        let (start, step) = match self.shard {
            None => (first, 1),
            Some(s) => (first + (s.index - first).rem_euclid(s.count), s.count),
        };
        std::iter::successors(Some(start), move |&f| f.checked_add(step))
            .take_while(move |&f| f <= last)
    }
}

/// What a movie did, and where the time went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MovieReport {
    /// Frames in the range and the shard.
    pub planned: usize,
    /// Frames rendered and handed to the sink by this run.
    pub rendered: usize,
    /// Frames skipped because their file existed (`resume`).
    pub skipped: usize,
    /// Stale temporary files of earlier, interrupted (dead) runs removed at the start.
    pub removed_temps: usize,
    /// Worker threads used (`MovieJob::threads`, with 0 resolved to the core count).
    pub threads: usize,
    /// Wall-clock time of the whole run, preparation included.
    pub wall: Duration,
    /// Time the workers spent building scenes, summed over the workers.
    pub scene: Duration,
    /// Time the workers spent rendering, summed over the workers.
    pub render: Duration,
    /// Time the workers spent encoding and writing frames (sequence files, or APNG/raw frame
    /// payloads for the writer), summed over the workers.
    pub encode: Duration,
    /// The ordered sink's writer thread, busy (not waiting for frames): assembling the APNG /
    /// feeding ffmpeg, and finishing the file.
    pub write: Duration,
    /// Frame width in pixels (of the last frame made; 0 when none was).
    pub width: usize,
    /// Frame height in pixels (of the last frame made; 0 when none was).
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

/// Is `name` a temporary file of ours (`write_atomic`'s or the ffmpeg sink's) for `target`:
/// `.target.tmp-<pid>-<id>` (optionally followed by `.ext`)?
pub fn is_temp_for(name: &str, target: &str) -> bool {
    crate::io::atomic::temp_owner(name, target).is_some()
}

/// Removes the temporary files in `dir` whose target `wanted` accepts and whose owner is gone
/// (a live run's temporaries stay). Returns how many were removed.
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
        let Some((target, pid)) = temp_target(name) else {
            continue;
        };
        let path = entry.path();
        if !wanted(target) || !temp_owner_is_gone(pid, &path) {
            continue;
        }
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

/// The folder of an output file must exist.
fn require_folder_of(path: &Path) -> Result<(), MovieError> {
    let dir = parent_dir(path);
    if dir.is_dir() {
        Ok(())
    } else {
        Err(MovieError::NoFolder {
            file: path.display().to_string(),
            folder: dir.display().to_string(),
        })
    }
}

/// An output folder is created when missing; its parent must exist.
fn create_output_folder(dir: &Path) -> Result<(), MovieError> {
    if dir.is_dir() {
        return Ok(());
    }
    require_folder_of(dir)?;
    match std::fs::create_dir(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() => Ok(()),
        Err(source) => Err(MovieError::Io {
            file: dir.display().to_string(),
            source,
        }),
    }
}

/// The sink made ready: folders checked or created, dead runs' temporaries removed, and (on
/// resume) the frames whose file exists.
struct Prepared {
    removed_temps: usize,
    done: HashSet<i64>,
}

fn prepare_sink(job: &MovieJob) -> Result<Prepared, MovieError> {
    let in_job =
        |f: i64| f >= job.first && f <= job.last && job.shard.is_none_or(|s| s.contains(f));
    let mut done = HashSet::new();
    let removed_temps = match &job.sink {
        Sink::Sequence { dir, pattern } => {
            create_output_folder(dir)?;
            // Only our own frames' temporaries: another shard may be writing into `dir` now.
            let removed =
                remove_stale_temps(dir, |target| pattern.frame_of(target).is_some_and(in_job))?;
            if job.resume {
                // One pass over the folder (never one look-up per planned frame).
                let entries = std::fs::read_dir(dir).map_err(|source| MovieError::Io {
                    file: dir.display().to_string(),
                    source,
                })?;
                for entry in entries.flatten() {
                    let name = entry.file_name();
                    let frame = name.to_str().and_then(|n| pattern.frame_of(n));
                    if let Some(f) = frame.filter(|&f| in_job(f)) {
                        // A whole file only: frames are renamed into place complete but not
                        // flushed one by one (`Durability::Unsynced`), so after a power loss
                        // a frame may be empty or cut short; it is made again.
                        let path = entry.path();
                        if path.is_file() && crate::io::image::is_whole_image_file(&path) {
                            done.insert(f);
                        }
                    }
                }
            }
            removed
        }
        Sink::Apng { path, .. } | Sink::Ffmpeg { path, .. } => {
            require_folder_of(path)?;
            let name = file_name_of(path);
            remove_stale_temps(parent_dir(path), |t| t == name)?
        }
        Sink::Discard => 0,
    };
    Ok(Prepared {
        removed_temps,
        done,
    })
}

/// Hands out the frames to make, in order, as (position, frame); for ordered sinks, never more
/// than `window` positions ahead of the writer.
struct Dispatcher {
    window: Option<usize>,
    state: Mutex<DispatchState>,
    cv: Condvar,
}

struct DispatchState {
    frames: Box<dyn Iterator<Item = i64> + Send>,
    next_claim: usize,
    next_write: usize,
    failed: bool,
}

impl Dispatcher {
    fn new(frames: Box<dyn Iterator<Item = i64> + Send>, window: Option<usize>) -> Dispatcher {
        Dispatcher {
            window,
            state: Mutex::new(DispatchState {
                frames,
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

    /// The next frame to make and its position, or `None` when all are taken or the movie
    /// failed.
    fn claim(&self) -> Option<(usize, i64)> {
        let mut s = self.lock();
        loop {
            if s.failed {
                return None;
            }
            if self.window.is_none_or(|w| s.next_claim < s.next_write + w) {
                let frame = s.frames.next()?;
                s.next_claim += 1;
                return Some((s.next_claim - 1, frame));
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

/// Time summed over the workers, and the last frame's size.
#[derive(Default)]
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

    fn fill(&self, report: &mut MovieReport) {
        report.scene = Duration::from_nanos(self.scene.load(Ordering::Relaxed));
        report.render = Duration::from_nanos(self.render.load(Ordering::Relaxed));
        report.encode = Duration::from_nanos(self.encode.load(Ordering::Relaxed));
        report.width = self.width.load(Ordering::Relaxed);
        report.height = self.height.load(Ordering::Relaxed);
    }
}

/// What one worker's frame needs besides the mesh, kept from frame to frame: a one-thread
/// renderer (its pools), the scene and the colour bytes. A fresh page costs
/// about 2 µs here, and on a worker thread glibc maps a large block afresh for every frame (its
/// threads' heaps hold at most 64 MB), so a 4M-triangle scene built anew was ~39k faults a frame.
struct FrameKit {
    renderer: Renderer,
    scene: Scene,
    /// The render's colour bytes, row 0 at the bottom (encoded in that order, not flipped).
    rgb: Vec<u8>,
    /// Colour and depth, for frames that are finished (supersampled, transparent, overlaid).
    fb: crate::Framebuffer,
}

impl FrameKit {
    fn new() -> FrameKit {
        FrameKit {
            renderer: Renderer::single_threaded(Simd::Auto),
            scene: Scene::default(),
            rgb: Vec::new(),
            fb: crate::Framebuffer::new(0, 0),
        }
    }
}

/// Builds, renders and (for sequences) writes one frame; for ordered sinks, returns its payload.
struct FrameMaker<'a, F> {
    job: &'a MovieJob,
    /// What is done to each rendered frame before encoding.
    finish: &'a FrameFinish,
    frame_scene: &'a F,
    timers: Timers,
    /// One kit per worker at a time: each frame takes one and gives it back, so its memory
    /// stays warm from frame to frame.
    kits: Mutex<Vec<FrameKit>>,
}

impl<F, E> FrameMaker<'_, F>
where
    F: Fn(i64, &mut Scene) -> Result<FrameScene, E> + Sync,
    E: Into<BoxError>,
{
    fn make(&self, frame: i64) -> Result<Option<Payload>, MovieError> {
        let mut kit = self
            .kits
            .lock()
            .ok()
            .and_then(|mut k| k.pop())
            .unwrap_or_else(FrameKit::new);
        let made = self.make_with(frame, &mut kit);
        if let Ok(mut pool) = self.kits.lock() {
            pool.push(kit);
        }
        made
    }

    fn make_with(&self, frame: i64, kit: &mut FrameKit) -> Result<Option<Payload>, MovieError> {
        let t = Instant::now();
        let made = (self.frame_scene)(frame, &mut kit.scene).map_err(|e| MovieError::Scene {
            frame,
            source: e.into(),
        })?;
        let t_scene = t.elapsed();
        let (width, height, t_scene, t_render) = match made {
            FrameScene::Drawn(fb) => {
                // Built and drawn in one call: counted as the render.
                if !self.finish.is_identity() {
                    return self.make_finished(frame, &fb, t, Duration::ZERO, t_scene);
                }
                kit.rgb = fb.rgb;
                (fb.width, fb.height, Duration::ZERO, t_scene)
            }
            FrameScene::Built(render_opts) if !self.finish.is_identity() => {
                // Finishing reads the depth (coverage for transparency): a full framebuffer,
                // kept in the kit too.
                let mut fb = std::mem::replace(&mut kit.fb, crate::Framebuffer::new(0, 0));
                kit.renderer.render(&kit.scene, &render_opts, &mut fb);
                let t_render = t.elapsed() - t_scene;
                let made = self.make_finished(frame, &fb, t, t_scene, t_render);
                kit.fb = fb;
                return made;
            }
            FrameScene::Built(render_opts) => {
                kit.renderer
                    .render_rgb(&kit.scene, &render_opts, &mut kit.rgb);
                let t_render = t.elapsed() - t_scene;
                (kit.scene.width, kit.scene.height, t_scene, t_render)
            }
        };
        self.timers.width.store(width, Ordering::Relaxed);
        self.timers.height.store(height, Ordering::Relaxed);
        let rows = PngRows {
            width,
            height,
            channels: 3,
            pixels: &kit.rgb,
            order: RowOrder::BottomFirst,
        };
        let payload = match &self.job.sink {
            // The writer thread keeps these bytes (top row first): a fresh buffer each frame.
            Sink::Ffmpeg { .. } => Some(Payload::Raw {
                width,
                height,
                rgb: flip_rows(&kit.rgb, width, height),
            }),
            _ => self.encoded(frame, &rows)?,
        };
        Timers::add(&self.timers.scene, t_scene);
        Timers::add(&self.timers.render, t_render);
        Timers::add(&self.timers.encode, t.elapsed() - t_scene - t_render);
        Ok(payload)
    }
}

impl<F> FrameMaker<'_, F> {
    /// The rest of [`FrameMaker::make`] when the frame is finished first: the picture (RGB or
    /// RGBA) encoded for the sink.
    fn make_finished(
        &self,
        frame: i64,
        fb: &crate::Framebuffer,
        t: Instant,
        t_scene: Duration,
        t_render: Duration,
    ) -> Result<Option<Payload>, MovieError> {
        let mut picture = crate::postprocess::finish(fb, self.finish.ssaa, self.finish.transparent);
        crate::overlay::draw(&mut picture, &self.finish.overlay);
        self.timers.width.store(picture.width, Ordering::Relaxed);
        self.timers.height.store(picture.height, Ordering::Relaxed);
        let payload = match &self.job.sink {
            // RGB: `validate_for` refuses transparent video frames.
            Sink::Ffmpeg { .. } => Some(Payload::Raw {
                width: picture.width,
                height: picture.height,
                rgb: picture.pixels,
            }),
            _ => self.encoded(frame, &picture.rows())?,
        };
        Timers::add(&self.timers.scene, t_scene);
        Timers::add(&self.timers.render, t_render);
        Timers::add(&self.timers.encode, t.elapsed() - t_scene - t_render);
        Ok(payload)
    }
}

impl<F> FrameMaker<'_, F> {
    /// Frame `frame`'s rows for a sink that takes them encoded: written as the sequence's file
    /// (`None`), or PNG-encoded for the APNG writer. Not for ffmpeg (raw rows, top first).
    fn encoded(&self, frame: i64, rows: &PngRows) -> Result<Option<Payload>, MovieError> {
        match &self.job.sink {
            Sink::Discard => Ok(None),
            Sink::Sequence { dir, pattern } => {
                let path = dir.join(pattern.name(frame));
                write_rows(rows, &path, self.job.compression, Durability::Unsynced)
                    .map_err(|source| MovieError::WriteFrame { frame, source })?;
                Ok(None)
            }
            Sink::Apng { path, .. } => {
                let mut png = Vec::with_capacity(rows.pixels.len() / 4);
                let encode_err = |message: String| MovieError::Encode {
                    frame,
                    file: path.display().to_string(),
                    message,
                };
                encode_png_rows(rows, self.job.compression, &mut png)
                    .map_err(|e| encode_err(e.to_string()))?;
                let (ihdr, idat) = png_ihdr_and_idat(&png).map_err(encode_err)?;
                Ok(Some(Payload::Png { ihdr, idat }))
            }
            Sink::Ffmpeg { .. } => unreachable!("ffmpeg frames are raw rows, not encoded"),
        }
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
    run_movie_reusing(
        job,
        |i, scene: &mut Scene| -> Result<RenderOptions, E> {
            let (made, opts) = frame_scene(i)?;
            *scene = made;
            Ok(opts)
        },
        progress,
    )
}

/// [`run_movie`] with a scene function that fills the worker's scene in place: `frame_scene(i,
/// scene)` builds frame `i` into `scene` (with [`crate::scene::build_scene_into`], which keeps
/// the previous frame's memory) and returns its render options. Each worker keeps its scene,
/// renderer and image buffers from frame to frame, so a movie touches no fresh memory after
/// each worker's first frame.
pub fn run_movie_reusing<F, E>(
    job: &MovieJob,
    frame_scene: F,
    progress: &dyn Progress,
) -> Result<MovieReport, MovieError>
where
    F: Fn(i64, &mut Scene) -> Result<RenderOptions, E> + Sync,
    E: Into<BoxError>,
{
    let built = |i, scene: &mut Scene| frame_scene(i, scene).map(FrameScene::Built);
    run_movie_finished(job, &FrameFinish::default(), built, progress)
}

/// What a frame function of [`run_movie_finished`] gives for its frame.
#[derive(Debug, Clone)]
pub enum FrameScene {
    /// The frame's scene was built into the worker's scene: these are its render options.
    Built(RenderOptions),
    /// The frame is drawn already (e.g. in chunks, [`crate::api::view_in_chunks`], for a mesh
    /// too big for one scene per worker): its framebuffer, at the scenes' size.
    Drawn(crate::Framebuffer),
}

impl From<RenderOptions> for FrameScene {
    fn from(opts: RenderOptions) -> FrameScene {
        FrameScene::Built(opts)
    }
}

/// [`run_movie_reusing`] with every frame finished by `finish` (supersampling, transparency,
/// overlay; see the module docs), and frame functions that may draw their frame themselves
/// ([`FrameScene`]): `frame_scene` gives scenes (or frames) at `finish.ssaa` times the
/// picture's size.
pub fn run_movie_finished<F, E>(
    job: &MovieJob,
    finish: &FrameFinish,
    frame_scene: F,
    progress: &dyn Progress,
) -> Result<MovieReport, MovieError>
where
    F: Fn(i64, &mut Scene) -> Result<FrameScene, E> + Sync,
    E: Into<BoxError>,
{
    let t0 = Instant::now();
    job.validate()?;
    finish.validate_for(job)?;
    let prepared = prepare_sink(job)?;
    let planned = job.planned_frames() as usize;
    let skipped = prepared.done.len();
    let total = planned - skipped;
    let threads = match job.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let mut report = MovieReport {
        planned,
        skipped,
        removed_temps: prepared.removed_temps,
        threads,
        ..MovieReport::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("movie-{i}"))
        .build()
        .map_err(|e| MovieError::Threads {
            threads,
            message: e.to_string(),
        })?;
    // Ordered sinks: set up the writer first, so a missing ffmpeg fails before any render.
    let mut writer = match job.sink.is_ordered() && total > 0 {
        true => Some(OrderedWriter::open(
            job,
            total,
            &frame_scene,
            finish.ssaa.max(1),
        )?),
        false => None,
    };
    progress.start(total, skipped);
    if total > 0 {
        let done = prepared.done;
        let frames = Box::new(job.planned().filter(move |f| !done.contains(f)));
        let maker = FrameMaker {
            job,
            finish,
            frame_scene: &frame_scene,
            timers: Timers::default(),
            kits: Mutex::new(Vec::new()),
        };
        let work = Work {
            maker: &maker,
            progress,
            done: AtomicUsize::new(0),
            total,
        };
        report.write = match writer.as_mut() {
            None => work.unordered(&pool, Dispatcher::new(frames, None))?,
            Some(w) => work.ordered(&pool, w, Dispatcher::new(frames, Some(2 * threads + 2)))?,
        };
        report.rendered = work.done.load(Ordering::Relaxed);
        maker.timers.fill(&mut report);
    }
    report.wall = t0.elapsed();
    progress.finish(&report);
    Ok(report)
}

/// The workers' shared state: the frame maker, the progress and the count of frames done.
struct Work<'a, F> {
    maker: &'a FrameMaker<'a, F>,
    progress: &'a dyn Progress,
    done: AtomicUsize,
    total: usize,
}

impl<F, E> Work<'_, F>
where
    F: Fn(i64, &mut Scene) -> Result<FrameScene, E> + Sync,
    E: Into<BoxError>,
{
    /// Sequences and discard: each worker finishes its frames itself. No writer time.
    fn unordered(
        &self,
        pool: &rayon::ThreadPool,
        dispatcher: Dispatcher,
    ) -> Result<Duration, MovieError> {
        let results = pool.broadcast(|_| -> Result<(), MovieError> {
            while let Some((_, frame)) = dispatcher.claim() {
                if let Err(e) = self.maker.make(frame) {
                    dispatcher.fail();
                    return Err(e);
                }
                let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
                self.progress.frame_done(frame, n, self.total);
            }
            Ok(())
        });
        results.into_iter().collect::<Result<(), _>>()?;
        Ok(Duration::ZERO)
    }

    /// APNG and ffmpeg: workers send payloads to the writer thread, which puts them in order.
    /// Returns the writer's busy time.
    fn ordered(
        &self,
        pool: &rayon::ThreadPool,
        writer: &mut OrderedWriter,
        dispatcher: Dispatcher,
    ) -> Result<Duration, MovieError> {
        let window = dispatcher.window.unwrap_or(1);
        let (tx, rx) = mpsc::sync_channel::<(usize, Payload)>(window);
        let (worker_results, writer_result) = std::thread::scope(|scope| {
            let writer_thread = scope.spawn(|| {
                let t = Instant::now();
                let mut frames = InOrder {
                    rx,
                    dispatcher: &dispatcher,
                    work: self,
                    waited: Duration::ZERO,
                };
                let result = writer.run(&mut frames);
                if result.is_err() {
                    dispatcher.fail();
                }
                // Busy time: the writer's life minus its waits for the next frame.
                result.map(|()| t.elapsed().saturating_sub(frames.waited))
            });
            let results = pool.broadcast(|_| -> Result<(), MovieError> {
                let tx = tx.clone();
                while let Some((k, frame)) = dispatcher.claim() {
                    let payload = match self.maker.make(frame) {
                        Ok(p) => p.expect("ordered sinks get a payload"),
                        Err(e) => {
                            dispatcher.fail();
                            return Err(e);
                        }
                    };
                    if tx.send((k, payload)).is_err() {
                        // The writer stopped; it reports why.
                        dispatcher.fail();
                        return Ok(());
                    }
                }
                Ok(())
            });
            drop(tx);
            let writer_result = writer_thread
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            (results, writer_result)
        });
        // A worker's error is the cause; the writer's "incomplete" follows from it.
        worker_results.into_iter().collect::<Result<(), _>>()?;
        writer_result
    }
}

/// The ordered sinks' frames, back in order: from the channel through a small reorder buffer.
struct InOrder<'a, F> {
    rx: mpsc::Receiver<(usize, Payload)>,
    dispatcher: &'a Dispatcher,
    work: &'a Work<'a, F>,
    /// Time spent waiting for the next frame.
    waited: Duration,
}

/// What the writer sees of [`InOrder`] (object-safe, so the writer needs no type parameter).
trait FrameStream {
    /// Feeds every frame in order to `sink(position, payload)`; returns how many it fed (fewer
    /// than the total when the workers stopped).
    fn feed(
        &mut self,
        sink: &mut dyn FnMut(usize, Payload) -> Result<(), MovieError>,
    ) -> Result<usize, MovieError>;
    fn total(&self) -> usize;
}

impl<F> FrameStream for InOrder<'_, F> {
    fn feed(
        &mut self,
        sink: &mut dyn FnMut(usize, Payload) -> Result<(), MovieError>,
    ) -> Result<usize, MovieError> {
        let mut pending = BTreeMap::new();
        let mut next = 0;
        loop {
            let t = Instant::now();
            let Ok((k, payload)) = self.rx.recv() else {
                break;
            };
            self.waited += t.elapsed();
            pending.insert(k, payload);
            while let Some(p) = pending.remove(&next) {
                sink(next, p)?;
                next += 1;
                self.dispatcher.written(next);
                let n = self.work.done.fetch_add(1, Ordering::Relaxed) + 1;
                // Ordered sinks have no shard and no resume: position k is frame first + k.
                self.work.progress.frame_done(
                    self.work.maker.job.first + next as i64 - 1,
                    n,
                    self.work.total,
                );
            }
        }
        Ok(next)
    }

    fn total(&self) -> usize {
        self.work.total
    }
}

/// The writer of an ordered sink: frames in, in any order; the file, in order, out.
enum OrderedWriter {
    Apng {
        path: PathBuf,
        fps: FrameRate,
        /// The frame number of position 0 (ordered sinks have no shard and no resume).
        first: i64,
    },
    Ffmpeg(FfmpegWriter),
}

/// A running ffmpeg that encodes raw frames from its stdin into a temporary file of ours.
struct FfmpegWriter {
    path: PathBuf,
    tmp: Option<TempFile>,
    child: std::process::Child,
    stderr: Option<std::thread::JoinHandle<String>>,
    width: usize,
    height: usize,
    first: i64,
}

impl OrderedWriter {
    /// `ssaa`: the scenes' sides are this many times the frames'.
    fn open<F, E>(
        job: &MovieJob,
        total: usize,
        frame_scene: &F,
        ssaa: usize,
    ) -> Result<Self, MovieError>
    where
        F: Fn(i64, &mut Scene) -> Result<FrameScene, E> + Sync,
        E: Into<BoxError>,
    {
        match &job.sink {
            Sink::Apng { path, fps } => {
                if fps.apng_delay().is_none() || u32::try_from(total).is_err() {
                    return Err(MovieError::TooManyFrames {
                        frames: total as u64,
                    });
                }
                Ok(OrderedWriter::Apng {
                    path: path.clone(),
                    fps: *fps,
                    first: job.first,
                })
            }
            Sink::Ffmpeg { path, bin, fps } => {
                // The frame size, from the first frame's scene (or frame).
                let mut scene = Scene::default();
                let made = frame_scene(job.first, &mut scene).map_err(|e| MovieError::Scene {
                    frame: job.first,
                    source: e.into(),
                })?;
                let (width, height) = match made {
                    FrameScene::Built(_) => (scene.width, scene.height),
                    FrameScene::Drawn(fb) => (fb.width, fb.height),
                };
                let (width, height) = (width / ssaa, height / ssaa);
                drop(scene);
                FfmpegWriter::start(path, bin, *fps, width, height, job.first)
                    .map(OrderedWriter::Ffmpeg)
            }
            Sink::Sequence { .. } | Sink::Discard => unreachable!("not an ordered sink"),
        }
    }

    /// Receives every frame, writes them in order, and finishes the file.
    fn run(&mut self, frames: &mut dyn FrameStream) -> Result<(), MovieError> {
        match self {
            OrderedWriter::Apng { path, fps, first } => write_apng(path, *fps, *first, frames),
            OrderedWriter::Ffmpeg(f) => f.run(frames),
        }
    }
}

/// Assembles the APNG from the frames' zlib streams, inside one atomic write.
fn write_apng(
    path: &Path,
    fps: FrameRate,
    first: i64,
    frames: &mut dyn FrameStream,
) -> Result<(), MovieError> {
    let file = path.display().to_string();
    let total = frames.total();
    let mut failure = None;
    let result = crate::io::atomic::write_atomic(path, |w| {
        let mut apng = ApngWriter::new(w, total as u32, fps);
        let fed = frames.feed(&mut |k, p| {
            let Payload::Png { ihdr, idat } = p else {
                unreachable!("APNG frames are PNG payloads")
            };
            apng.frame(&ihdr, &idat)
                .map_err(|source| MovieError::WriteMovie {
                    frame: first + k as i64,
                    file: file.clone(),
                    source,
                })
        });
        let problem = match fed {
            Ok(n) if n == total => return apng.finish(),
            Ok(written) => MovieError::Incomplete {
                file: file.clone(),
                written: written as u64,
                total: total as u64,
            },
            Err(e) => e,
        };
        failure = Some(problem);
        Err(std::io::Error::other("the movie failed"))
    });
    result.map_err(|source| failure.unwrap_or(MovieError::Io { file, source }))
}

impl FfmpegWriter {
    fn start(
        path: &Path,
        bin: &Path,
        fps: FrameRate,
        width: usize,
        height: usize,
        first: i64,
    ) -> Result<FfmpegWriter, MovieError> {
        let file = path.display().to_string();
        if width % 2 == 1 || height % 2 == 1 {
            return Err(MovieError::OddSize {
                file,
                width,
                height,
            });
        }
        // ffmpeg picks the container by extension: keep it at the end of the temporary's name.
        let ext = path
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let (tmp, handle) = TempFile::new_for(path, &ext).map_err(|source| MovieError::Io {
            file: file.clone(),
            source,
        })?;
        drop(handle);
        let mut child = std::process::Command::new(bin)
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
            .args(["-s", &format!("{width}x{height}")])
            .args(["-r", &fps.to_string()])
            .args(["-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
            .arg(tmp.path())
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => MovieError::FfmpegNotFound {
                    bin: bin.to_path_buf(),
                },
                _ => MovieError::Ffmpeg {
                    file: file.clone(),
                    message: format!("cannot run {}: {e}", bin.display()),
                },
            })?;
        crate::io::atomic::register_child(child.id());
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut buf = Vec::new();
                let _ = s.read_to_end(&mut buf);
                String::from_utf8_lossy(&buf).into_owned()
            })
        });
        Ok(FfmpegWriter {
            path: path.to_path_buf(),
            tmp: Some(tmp),
            child,
            stderr,
            width,
            height,
            first,
        })
    }

    /// Pipes every frame to ffmpeg, waits for it, and renames its output into place (the
    /// temporary is removed on any failure).
    fn run(&mut self, frames: &mut dyn FrameStream) -> Result<(), MovieError> {
        let file = self.path.display().to_string();
        let total = frames.total();
        let (want_w, want_h, first) = (self.width, self.height, self.first);
        let mut stdin = self.child.stdin.take();
        let mut pipe_error = None;
        let fed = frames.feed(&mut |k, p| {
            let Payload::Raw {
                width: got_w,
                height: got_h,
                rgb,
            } = p
            else {
                unreachable!("ffmpeg frames are raw")
            };
            let frame = first + k as i64;
            if (got_w, got_h) != (want_w, want_h) {
                return Err(MovieError::SizeChanged {
                    frame,
                    file: file.clone(),
                    got_w,
                    got_h,
                    want_w,
                    want_h,
                });
            }
            let w = stdin.as_mut().expect("stdin is open while frames arrive");
            w.write_all(&rgb).map_err(|e| {
                let message = format!("frame {frame}: writing to ffmpeg: {e}");
                pipe_error = Some(message.clone());
                MovieError::Ffmpeg {
                    file: file.clone(),
                    message,
                }
            })
        });
        drop(stdin);
        if !matches!(fed, Ok(n) if n == total) {
            let _ = self.child.kill();
        }
        let status = self.child.wait();
        crate::io::atomic::unregister_child(self.child.id());
        let log = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let log = log.trim();
        let with_log = |m: String| MovieError::Ffmpeg {
            file: file.clone(),
            message: if log.is_empty() {
                m
            } else {
                format!("{m}; ffmpeg said: {log}")
            },
        };
        // Dropping the temporary (on every early return) removes it.
        let tmp = self.tmp.take().expect("one run per writer");
        match fed {
            Err(e) => return Err(pipe_error.map(with_log).unwrap_or(e)),
            Ok(written) if written < total => {
                return Err(MovieError::Incomplete {
                    file,
                    written: written as u64,
                    total: total as u64,
                })
            }
            Ok(_) => {}
        }
        match status {
            Ok(s) if s.success() => {}
            Ok(s) => return Err(with_log(format!("ffmpeg failed ({s})"))),
            Err(e) => return Err(with_log(format!("waiting for ffmpeg: {e}"))),
        }
        tmp.persist(&self.path)
            .map_err(|source| MovieError::Io { file, source })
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
            .get(pos + 8..pos.saturating_add(8).saturating_add(len))
            .ok_or("truncated PNG chunk")?;
        match kind {
            b"IHDR" => ihdr = Some(data.to_vec()),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            _ => {}
        }
        pos = pos.saturating_add(12).saturating_add(len);
    }
    Ok((ihdr.ok_or("PNG without IHDR")?, idat))
}

/// An animated PNG assembled from per-frame zlib streams: frame 0 is also the default image.
///
/// The frames arrive already compressed: each movie worker encodes its own frame to PNG
/// (deflate is the costliest stage after rendering: ~1.7 ms for a 1000x1000 frame at `Fast`,
/// ~150 ms at `Default`), and this writer only copies the zlib streams into `IDAT` / `fdAT`
/// chunks. Compressing here, on the one writer thread, would make the whole movie run at one
/// core's compression speed.
struct ApngWriter<'a> {
    w: &'a mut dyn Write,
    frames: u32,
    fps: FrameRate,
    seq: u32,
    written: u32,
    ihdr: Option<Vec<u8>>,
}

impl<'a> ApngWriter<'a> {
    fn new(w: &'a mut dyn Write, frames: u32, fps: FrameRate) -> Self {
        ApngWriter {
            w,
            frames,
            fps,
            seq: 0,
            written: 0,
            ihdr: None,
        }
    }

    /// One chunk: length, type, data (given in parts), CRC-32 of type and data.
    fn chunk(&mut self, kind: &[u8; 4], data: &[&[u8]]) -> std::io::Result<()> {
        let len: usize = data.iter().map(|d| d.len()).sum();
        let len = u32::try_from(len)
            .ok()
            .filter(|&l| l < 1 << 31)
            .ok_or_else(|| std::io::Error::other("PNG chunk too large"))?;
        self.w.write_all(&len.to_be_bytes())?;
        self.w.write_all(kind)?;
        let mut crc = crc32fast::Hasher::new();
        crc.update(kind);
        for d in data {
            self.w.write_all(d)?;
            crc.update(d);
        }
        self.w.write_all(&crc.finalize().to_be_bytes())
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
        let (delay_num, delay_den) = self
            .fps
            .apng_delay()
            .ok_or_else(|| std::io::Error::other("frame rate out of the APNG's range"))?;
        let mut fctl = Vec::with_capacity(26);
        fctl.extend_from_slice(&self.seq.to_be_bytes());
        fctl.extend_from_slice(&ihdr[0..8]); // width, height
        fctl.extend_from_slice(&0u32.to_be_bytes()); // x offset
        fctl.extend_from_slice(&0u32.to_be_bytes()); // y offset
        fctl.extend_from_slice(&delay_num.to_be_bytes()); // delay: num / den seconds
        fctl.extend_from_slice(&delay_den.to_be_bytes());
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
        // The IEND chunk of every PNG ends with AE 42 60 82 (the PNG specification's example).
        let mut out = Vec::new();
        let mut w = ApngWriter::new(&mut out, 0, FrameRate::whole(1));
        w.chunk(b"IEND", &[]).unwrap();
        assert_eq!(
            out,
            [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82]
        );
    }

    #[test]
    fn frame_rates() {
        let r = |s: &str| s.parse::<FrameRate>();
        assert_eq!(r("30"), Ok(FrameRate { num: 30, den: 1 }));
        assert_eq!(
            r("29.97"),
            Ok(FrameRate {
                num: 2997,
                den: 100
            })
        );
        assert_eq!(
            r("30000/1001"),
            Ok(FrameRate {
                num: 30000,
                den: 1001
            })
        );
        assert_eq!(r("0.5"), Ok(FrameRate { num: 1, den: 2 }));
        assert_eq!(r("29.97").unwrap().to_string(), "2997/100");
        for bad in ["0", "-1", "1001", "x", "1e3", "29.97001", "1/0", ""] {
            assert!(r(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn planned_frames_are_counted_and_iterated_without_a_list() {
        let mut job = MovieJob::new(1 << 62, Sink::Discard);
        assert_eq!(job.planned_frames(), 1 << 62);
        assert_eq!(job.planned().take(3).collect::<Vec<_>>(), [0, 1, 2]);
        job.first = 5;
        job.last = 20;
        job.shard = Some(Shard { index: 1, count: 4 });
        let brute: Vec<i64> = (5..=20).filter(|f| f % 4 == 1).collect();
        assert_eq!(job.planned().collect::<Vec<_>>(), brute);
        assert_eq!(job.planned_frames(), brute.len() as u64);
        job.last = i64::MAX - 1;
        job.frames = i64::MAX;
        assert_eq!(job.planned().take(2).collect::<Vec<_>>(), [5, 9]);
    }
}

#[cfg(test)]
mod reuse_tests {
    use super::*;
    use crate::framing::{general_options, CameraSpec, ViewSpec};
    use crate::io::image::{read_image, RgbImage};
    use crate::render::{render, RenderPath};
    use crate::scene::{build_scene, build_scene_into};

    /// Frames made by workers that keep their scene, renderer and buffers (`run_movie_reusing`,
    /// two sizes alternating so that every reused buffer changes size) are the frames the plain
    /// path renders one by one from fresh scenes.
    #[test]
    fn reused_scenes_and_buffers_give_single_renders() {
        let mesh = crate::generate::sphere(10);
        let frames = 8;
        let options = |i: i64| {
            let (w, h) = if i % 2 == 0 { (40, 30) } else { (23, 37) };
            let spec = ViewSpec {
                width: w,
                height: h,
                camera: CameraSpec::Orbit { frame: i, frames },
                ..ViewSpec::default()
            };
            general_options(&mesh, &spec).unwrap()
        };
        let dir = std::env::temp_dir().join(format!("meshshot-reuse-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut job = MovieJob::new(
            frames,
            Sink::Sequence {
                dir: dir.clone(),
                pattern: FramePattern::parse("f%02d.pnm").unwrap(),
            },
        );
        job.threads = 2;
        let report = run_movie_reusing(
            &job,
            |i, scene| -> Result<RenderOptions, BoxError> {
                let (opts, render_opts) = options(i);
                build_scene_into(scene, &mesh, &opts)?;
                Ok(render_opts)
            },
            &NoProgress,
        )
        .unwrap();
        assert_eq!(report.rendered, frames as usize);
        for i in 0..frames {
            let (opts, render_opts) = options(i);
            let scene = build_scene(&mesh, &opts).unwrap();
            let want = RgbImage::from_framebuffer(&render(&scene, &render_opts, RenderPath::Plain));
            let got = read_image(&dir.join(format!("f{i:02}.pnm"))).unwrap();
            assert_eq!(
                (got.width, got.height),
                (want.width, want.height),
                "frame {i}"
            );
            assert!(got.rgb == want.rgb, "frame {i} differs");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
