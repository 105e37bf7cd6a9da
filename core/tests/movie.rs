//! Library movie tests: a small sphere's orbit in; frame sequences, shards, resume, APNG and a
//! stand-in ffmpeg checked against frames rendered one by one.

use meshshot_core::framing::{general_options, CameraSpec, ViewSpec};
use meshshot_core::io::image::{read_image, PngCompression, RgbImage};
use meshshot_core::movie::{
    is_temp_for, run_movie, BoxError, FramePattern, FrameRate, MovieError, MovieJob, NoProgress,
    Shard, Sink,
};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, Scene};
use meshshot_core::Mesh;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const W: usize = 64;
const H: usize = 48;

fn mesh() -> &'static Mesh {
    static M: OnceLock<Mesh> = OnceLock::new();
    M.get_or_init(|| meshshot_core::generate::sphere(12))
}

fn scene_of(
    frame: i64,
    frames: i64,
    w: usize,
    h: usize,
) -> Result<(Scene, RenderOptions), BoxError> {
    let spec = ViewSpec {
        width: w,
        height: h,
        camera: CameraSpec::Orbit { frame, frames },
        ..ViewSpec::default()
    };
    let (opts, render_opts) = general_options(mesh(), &spec)?;
    Ok((build_scene(mesh(), &opts)?, render_opts))
}

/// Frame `frame` of `frames`, rendered on its own (the plain path), top row first.
fn expected(frame: i64, frames: i64) -> RgbImage {
    let (scene, opts) = scene_of(frame, frames, W, H).unwrap();
    RgbImage::from_framebuffer(&render(&scene, &opts, RenderPath::Plain))
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("movie")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sequence(dir: &Path) -> Sink {
    Sink::Sequence {
        dir: dir.to_path_buf(),
        pattern: FramePattern::parse("frame%04d.png").unwrap(),
    }
}

/// An error and its causes, `e: cause: cause` (as the command line prints them).
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(&format!(": {c}"));
        cause = c.source();
    }
    s
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn patterns_parse_and_validate() {
    let p = FramePattern::parse("frame%04d.png").unwrap();
    assert_eq!(p.name(7), "frame0007.png");
    assert_eq!(p.name(12345), "frame12345.png");
    assert_eq!(p.frame_of("frame0007.png"), Some(7));
    assert_eq!(p.frame_of("frame12345.png"), Some(12345));
    assert_eq!(p.frame_of("frame007.png"), None);
    assert_eq!(p.frame_of("frame0007.pnm"), None);
    let q = FramePattern::parse("100%%_%d.pnm").unwrap();
    assert_eq!(q.name(3), "100%_3.pnm");
    assert_eq!(q.format(), meshshot_core::io::image::ImageFormat::Pnm);
    for bad in [
        "frame.png",
        "f%d_%d.png",
        "f%4d.png",
        "f%s.png",
        "f%d.jpg",
        "f%d",
        "sub/f%d.png",
        "f%",
    ] {
        let e = FramePattern::parse(bad).unwrap_err();
        assert!(matches!(e, MovieError::BadPattern { .. }), "{bad}: {e}");
    }
    assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
    assert!(Shard::parse("3/3").is_err());
    assert!(Shard::parse("-1/3").is_err());
    assert!(Shard::parse("0/0").is_err());
    assert!(is_temp_for(".frame0001.png.tmp-12-0", "frame0001.png"));
}

#[test]
fn sequence_frames_equal_single_renders_at_any_thread_count() {
    let frames = 12;
    for threads in [1, 3] {
        let dir = tmp(&format!("seq{threads}"));
        let mut job = MovieJob::new(frames, sequence(&dir));
        job.threads = threads;
        let report = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
        assert_eq!(
            (report.rendered, report.skipped, report.planned),
            (12, 0, 12)
        );
        assert_eq!((report.width, report.height), (W, H));
        let expect: Vec<String> = (0..12).map(|i| format!("frame{i:04}.png")).collect();
        assert_eq!(
            names(&dir),
            expect,
            "exactly the frames, no temporary files"
        );
        assert_ne!(expected(0, frames), expected(3, frames), "the camera moves");
        assert!(
            expected(0, frames).rgb.iter().any(|&b| b != 0),
            "the sphere is drawn"
        );
        for i in 0..frames {
            let got = read_image(&dir.join(format!("frame{i:04}.png"))).unwrap();
            assert_eq!(got, expected(i, frames), "frame {i} at {threads} threads");
        }
    }
}

#[test]
fn shards_partition_the_movie() {
    let frames = 12;
    let full = tmp("shard-full");
    run_movie(
        &MovieJob::new(frames, sequence(&full)),
        |i| scene_of(i, frames, W, H),
        &NoProgress,
    )
    .unwrap();
    let mut seen = Vec::new();
    for index in 0..3 {
        let dir = tmp(&format!("shard{index}"));
        let mut job = MovieJob::new(frames, sequence(&dir));
        job.shard = Some(Shard { index, count: 3 });
        let r = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
        assert_eq!(r.rendered, 4);
        for name in names(&dir) {
            assert_eq!(
                std::fs::read(dir.join(&name)).unwrap(),
                std::fs::read(full.join(&name)).unwrap(),
                "{name}"
            );
            seen.push(name);
        }
    }
    seen.sort();
    assert_eq!(seen, names(&full), "every frame once, none twice");
}

#[test]
fn resume_skips_finished_frames_and_removes_only_our_stale_temporaries() {
    let frames = 12;
    let dir = tmp("resume");
    // Frame 3 "finished" (a whole PNG of another picture, written by the png crate: it must
    // not be rewritten), frames 6 and 7 cut short as a power loss may leave them (empty; a PNG
    // without its IEND chunk: made again), stale temporaries of frame 5 (ours) and of a frame
    // outside the range, and someone else's hidden file.
    let marker = png_by_the_png_crate(2, 1, &[255, 0, 0, 0, 255, 0]);
    std::fs::write(dir.join("frame0003.png"), &marker).unwrap();
    std::fs::write(dir.join("frame0006.png"), b"").unwrap();
    std::fs::write(dir.join("frame0007.png"), &marker[..marker.len() - 12]).unwrap();
    std::fs::write(dir.join(".frame0005.png.tmp-999999-0"), b"half").unwrap();
    std::fs::write(dir.join(".frame0011.png.tmp-999999-1"), b"half").unwrap();
    std::fs::write(dir.join(".notes.txt.tmp-1-0"), b"keep").unwrap();
    let mut job = MovieJob::new(frames, sequence(&dir));
    job.last = 9;
    job.resume = true;
    let r = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
    assert_eq!(
        (r.planned, r.rendered, r.skipped, r.removed_temps),
        (10, 9, 1, 1)
    );
    assert_eq!(std::fs::read(dir.join("frame0003.png")).unwrap(), marker);
    let left = names(&dir);
    assert!(left.contains(&".notes.txt.tmp-1-0".to_string()));
    assert!(
        left.contains(&".frame0011.png.tmp-999999-1".to_string()),
        "frame 11 is not this job's"
    );
    assert!(!left.contains(&".frame0005.png.tmp-999999-0".to_string()));
    for i in (0..10).filter(|&i| i != 3) {
        let got = read_image(&dir.join(format!("frame{i:04}.png"))).unwrap();
        assert_eq!(got, expected(i, frames), "frame {i}");
    }
    // Everything done: a second resume makes nothing.
    let r = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
    assert_eq!((r.rendered, r.skipped), (0, 10));
}

/// A `w` x `h` RGB picture encoded by the png crate (not by meshshot's encoder).
fn png_by_the_png_crate(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().unwrap();
    writer.write_image_data(rgb).unwrap();
    writer.finish().unwrap();
    out
}

/// Every frame of an APNG, decoded with the png crate.
fn decode_apng(path: &Path) -> (u32, Vec<RgbImage>) {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let actl = reader.info().animation_control.expect("an acTL chunk");
    let mut out = Vec::new();
    let mut buf = vec![0; reader.output_buffer_size()];
    for _ in 0..actl.num_frames {
        let info = reader.next_frame(&mut buf).unwrap();
        let fc = reader.info().frame_control.expect("an fcTL per frame");
        assert_eq!((fc.x_offset, fc.y_offset), (0, 0));
        assert_eq!((fc.delay_num, fc.delay_den), (1, 24));
        out.push(RgbImage {
            width: info.width as usize,
            height: info.height as usize,
            rgb: buf[..info.buffer_size()].to_vec(),
        });
    }
    (actl.num_frames, out)
}

#[test]
fn apng_decodes_to_the_same_frames_in_order() {
    let frames = 12;
    let dir = tmp("apng");
    let path = dir.join("movie.png");
    for (threads, compression) in [(3, PngCompression::Fast), (1, PngCompression::Best)] {
        let mut job = MovieJob::new(
            frames,
            Sink::Apng {
                path: path.clone(),
                fps: FrameRate::whole(24),
            },
        );
        job.first = 2;
        job.threads = threads;
        job.compression = compression;
        let r = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
        assert_eq!(r.rendered, 10);
        let (n, decoded) = decode_apng(&path);
        assert_eq!(n, 10);
        for (k, img) in decoded.iter().enumerate() {
            assert_eq!(img, &expected(2 + k as i64, frames), "APNG frame {k}");
        }
        // The first frame is also the default image other viewers show.
        assert_eq!(read_image(&path).unwrap(), expected(2, frames));
        assert_eq!(names(&dir), ["movie.png"], "no temporary files left");
    }
}

#[test]
fn an_error_names_the_frame_and_leaves_no_partial_output() {
    let frames = 12;
    let failing = |i: i64| -> Result<(Scene, RenderOptions), BoxError> {
        if i == 5 {
            return Err("no scene here".into());
        }
        scene_of(i, frames, W, H)
    };
    let dir = tmp("error");
    let e = run_movie(&MovieJob::new(frames, sequence(&dir)), failing, &NoProgress).unwrap_err();
    assert_eq!(chain(&e), "frame 5: no scene here");
    assert!(
        names(&dir).iter().all(|n| !n.starts_with('.')),
        "{:?}",
        names(&dir)
    );
    let path = dir.join("movie.png");
    let job = MovieJob::new(
        frames,
        Sink::Apng {
            path: path.clone(),
            fps: FrameRate::whole(30),
        },
    );
    let e = run_movie(&job, failing, &NoProgress).unwrap_err();
    assert_eq!(chain(&e), "frame 5: no scene here");
    assert!(!path.exists());
    assert!(
        names(&dir).iter().all(|n| !n.starts_with('.')),
        "{:?}",
        names(&dir)
    );
}

#[test]
fn bad_jobs_are_refused() {
    let dir = tmp("bad");
    let apng = Sink::Apng {
        path: dir.join("a.png"),
        fps: FrameRate::whole(30),
    };
    let cases: Vec<(MovieJob, &str)> = vec![
        (MovieJob::new(0, Sink::Discard), "at least 1"),
        (
            MovieJob {
                first: 5,
                last: 4,
                ..MovieJob::new(10, Sink::Discard)
            },
            "range",
        ),
        (
            MovieJob {
                last: 10,
                ..MovieJob::new(10, Sink::Discard)
            },
            "range",
        ),
        (
            MovieJob {
                resume: true,
                ..MovieJob::new(10, apng.clone())
            },
            "resuming works with frame sequences only",
        ),
        (
            MovieJob {
                shard: Some(Shard { index: 0, count: 2 }),
                ..MovieJob::new(10, apng)
            },
            "sharding works with frame sequences only",
        ),
    ];
    for (job, needle) in cases {
        let e = run_movie(&job, |i| scene_of(i, 10, W, H), &NoProgress).unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
    }
}

#[test]
fn discard_renders_without_files() {
    let mut job = MovieJob::new(12, Sink::Discard);
    job.first = 4;
    let r = run_movie(&job, |i| scene_of(i, 12, W, H), &NoProgress).unwrap();
    assert_eq!(r.rendered, 8);
    assert!(r.encode < r.render + r.scene + std::time::Duration::from_millis(5));
}

#[test]
fn ffmpeg_missing_and_odd_sizes_are_clear_errors() {
    let dir = tmp("ffmpeg-errors");
    let job = MovieJob::new(
        4,
        Sink::Ffmpeg {
            path: dir.join("m.mp4"),
            bin: "/nonexistent/ffmpeg".into(),
            fps: FrameRate::whole(30),
        },
    );
    let e = run_movie(&job, |i| scene_of(i, 4, W, H), &NoProgress).unwrap_err();
    assert!(matches!(e, MovieError::FfmpegNotFound { .. }));
    assert!(
        e.to_string()
            .contains("ffmpeg not found at /nonexistent/ffmpeg"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("install it (apt-get install ffmpeg)"),
        "{e}"
    );
    let e = run_movie(&job, |i| scene_of(i, 4, 63, 48), &NoProgress).unwrap_err();
    assert!(
        matches!(
            e,
            MovieError::OddSize {
                width: 63,
                height: 48,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("even width and height"), "{e}");
}

/// A stand-in for ffmpeg: records its arguments and copies stdin to its last argument.
#[cfg(unix)]
fn fake_ffmpeg(dir: &Path, exit: i32) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let bin = dir.join(format!("fake-ffmpeg-{exit}"));
    let script = format!(
        "#!/bin/sh\nfor a; do out=\"$a\"; done\necho \"$@\" > \"{args}\"\n\
         if [ {exit} -eq 3 ]; then echo 'died at once' >&2; exit 3; fi\n\
         if [ {exit} -ne 0 ]; then cat > /dev/null; echo 'Unknown encoder libx264' >&2; exit {exit}; fi\n\
         cat > \"$out\"\n",
        args = dir.join("args.txt").display()
    );
    std::fs::write(&bin, script).unwrap();
    std::fs::set_permissions(&bin, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

#[cfg(unix)]
#[test]
fn ffmpeg_gets_raw_rgb_frames_in_order() {
    let frames = 12;
    let dir = tmp("ffmpeg");
    std::fs::create_dir(dir.join("out")).unwrap();
    let out = dir.join("out").join("movie.mp4");
    let mut job = MovieJob::new(
        frames,
        Sink::Ffmpeg {
            path: out.clone(),
            bin: fake_ffmpeg(&dir, 0),
            fps: FrameRate::whole(25),
        },
    );
    job.threads = 3;
    let r = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap();
    assert_eq!(r.rendered, 12);
    let bytes = std::fs::read(&out).unwrap();
    let want: Vec<u8> = (0..frames).flat_map(|i| expected(i, frames).rgb).collect();
    assert!(
        bytes == want,
        "the pipe carries the frames, top row first, in order"
    );
    let args = std::fs::read_to_string(dir.join("args.txt")).unwrap();
    let needle = "-f rawvideo -pix_fmt rgb24 -s 64x48 -r 25 -i - -c:v libx264 -pix_fmt yuv420p";
    assert!(args.contains(needle), "{args}");
    assert_eq!(
        names(&dir.join("out")),
        ["movie.mp4"],
        "written under a temporary name, renamed"
    );

    // A failing ffmpeg: its message, no output, no temporary file.
    let out2 = dir.join("out").join("fail.mp4");
    let job = MovieJob::new(
        frames,
        Sink::Ffmpeg {
            path: out2.clone(),
            bin: fake_ffmpeg(&dir, 1),
            fps: FrameRate::whole(25),
        },
    );
    let e = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("Unknown encoder libx264"), "{e}");
    assert_eq!(names(&dir.join("out")), ["movie.mp4"]);
    // One that exits before reading: a broken pipe, reported with what it said.
    let job = MovieJob::new(
        frames,
        Sink::Ffmpeg {
            path: out2.clone(),
            bin: fake_ffmpeg(&dir, 3),
            fps: FrameRate::whole(25),
        },
    );
    let e = run_movie(&job, |i| scene_of(i, frames, W, H), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("died at once"), "{e}");
    assert_eq!(names(&dir.join("out")), ["movie.mp4"]);
}

#[test]
fn a_huge_frame_count_starts_at_once() {
    // 10^12 frames: a list of them would be 8 TB. The scene function stops the job at frame 3.
    let frames = 1_000_000_000_000i64;
    let job = MovieJob {
        threads: 1,
        ..MovieJob::new(frames, Sink::Discard)
    };
    let t = std::time::Instant::now();
    let e = run_movie(
        &job,
        |i| -> Result<(Scene, RenderOptions), BoxError> {
            if i == 3 {
                return Err("stop".into());
            }
            scene_of(0, 10, 8, 8)
        },
        &NoProgress,
    )
    .unwrap_err();
    assert_eq!(chain(&e), "frame 3: stop");
    assert!(t.elapsed() < std::time::Duration::from_secs(10));
}

#[test]
fn stale_temporaries_of_live_runs_are_kept() {
    let frames = 4;
    let dir = tmp("live-temps");
    // pid 1 always runs; 4194313 is above Linux's largest pid, so its owner is gone.
    std::fs::write(dir.join(".frame0001.png.tmp-1-abc"), b"live").unwrap();
    std::fs::write(dir.join(".frame0002.png.tmp-4194313-abc"), b"dead").unwrap();
    let r = run_movie(
        &MovieJob::new(frames, sequence(&dir)),
        |i| scene_of(i, frames, W, H),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(r.removed_temps, 1);
    let left = names(&dir);
    assert!(
        left.contains(&".frame0001.png.tmp-1-abc".to_string()),
        "{left:?}"
    );
    assert!(!left.contains(&".frame0002.png.tmp-4194313-abc".to_string()));
}

#[test]
fn output_folders_follow_one_rule() {
    let dir = tmp("folders");
    // A sequence folder is created, but not its missing parent.
    let job = MovieJob::new(2, sequence(&dir.join("new")));
    run_movie(&job, |i| scene_of(i, 2, W, H), &NoProgress).unwrap();
    assert_eq!(names(&dir.join("new")).len(), 2);
    let job = MovieJob::new(2, sequence(&dir.join("missing").join("sub")));
    let e = run_movie(&job, |i| scene_of(i, 2, W, H), &NoProgress).unwrap_err();
    assert!(matches!(e, MovieError::NoFolder { .. }), "{e}");
    assert!(!dir.join("missing").exists());
    // A movie file's folder must exist.
    let apng = |path: PathBuf| {
        MovieJob::new(
            2,
            Sink::Apng {
                path,
                fps: FrameRate::whole(2),
            },
        )
    };
    let e = run_movie(
        &apng(dir.join("nodir").join("a.png")),
        |i| scene_of(i, 2, W, H),
        &NoProgress,
    )
    .unwrap_err();
    assert!(matches!(e, MovieError::NoFolder { .. }), "{e}");
    assert!(e.to_string().contains("does not exist"), "{e}");
    assert!(!dir.join("nodir").exists());
    // An APNG is named .png or .apng.
    let e = run_movie(
        &apng(dir.join("a.gif")),
        |i| scene_of(i, 2, W, H),
        &NoProgress,
    )
    .unwrap_err();
    assert!(matches!(e, MovieError::ApngExtension { .. }), "{e}");
    assert!(!dir.join("a.gif").exists());
}

#[test]
fn fractional_frame_rates_reach_the_apng_delay() {
    let dir = tmp("fps");
    let path = dir.join("m.apng");
    let job = MovieJob::new(
        2,
        Sink::Apng {
            path: path.clone(),
            fps: "29.97".parse().unwrap(),
        },
    );
    run_movie(&job, |i| scene_of(i, 2, W, H), &NoProgress).unwrap();
    let mut reader = png::Decoder::new(std::fs::File::open(&path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut buf).unwrap();
    let fc = reader.info().frame_control.unwrap();
    assert_eq!((fc.delay_num, fc.delay_den), (100, 2997));
}

#[test]
fn messages_name_no_command_line_options() {
    let dir = tmp("messages");
    let apng = Sink::Apng {
        path: dir.join("a.png"),
        fps: FrameRate::whole(30),
    };
    let errors = [
        MovieJob::new(0, Sink::Discard).validate().unwrap_err(),
        MovieJob {
            resume: true,
            ..MovieJob::new(10, apng.clone())
        }
        .validate()
        .unwrap_err(),
        MovieJob {
            shard: Some(Shard { index: 0, count: 2 }),
            ..MovieJob::new(10, apng)
        }
        .validate()
        .unwrap_err(),
        MovieError::FfmpegNotFound {
            bin: "ffmpeg".into(),
        },
        MovieError::OddSize {
            file: "m.mp4".into(),
            width: 3,
            height: 4,
        },
    ];
    for e in errors {
        assert!(!e.to_string().contains("--"), "{e}");
    }
}
