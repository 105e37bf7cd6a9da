//! `meshshot movie` as a process: options in; frames equal to `meshshot render` / `meshshot
//! course` of the same frame, shards that partition the movie, a killed run resumed to the same
//! frames, an APNG, progress lines, and clear errors (exit 2) out.

mod common;
use common::{fails, meshshot, ok, s, tmp_dir, BIN};

use meshshot_core::io::image::{read_image, RgbImage};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A small, quick demo scene.
const SMALL: [&str; 4] = ["--size", "64x48", "--resolution", "24"];

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn frame(dir: &Path, i: i64) -> RgbImage {
    read_image(&dir.join(format!("frame{i:04}.png"))).unwrap()
}

#[test]
fn general_frames_equal_render_with_the_orbit_camera() {
    let dir = tmp_dir("general");
    let mesh = dir.join("sphere.vtk");
    meshshot_core::io::vtk_write::write_vtk(&meshshot_core::generate::sphere(10), &mesh, true)
        .unwrap();
    let extra = ["--shading", "gouraud", "--background", "10,20,30"];
    // The demo scene (no input), an INPUT and the --input spelling.
    for (name, input) in [
        ("demo", vec![]),
        ("input", vec![s(&mesh)]),
        ("flag", vec!["--input", s(&mesh)]),
    ] {
        let out = dir.join(name);
        let mut args = vec!["movie", "-q", "--frames", "12", "-o", s(&out)];
        args.extend(&input);
        args.extend(SMALL);
        args.extend(extra);
        ok(&args);
        assert_eq!(names(&out).len(), 12, "{name}");
        for i in [0, 5, 11] {
            let png = dir.join(format!("{name}-render{i}.png"));
            let camera = format!("orbit:{i}/12");
            let mut args = vec!["render", "-o", s(&png), "--camera", &camera];
            args.extend(input.iter().filter(|a| **a != "--input"));
            args.extend(SMALL);
            args.extend(extra);
            ok(&args);
            assert_eq!(
                frame(&out, i),
                read_image(&png).unwrap(),
                "{name} frame {i}"
            );
        }
        assert_ne!(frame(&out, 0), frame(&out, 5), "the camera moves");
    }
}

#[test]
fn course_frames_equal_meshshot_course() {
    let Some(vtk) = common::refdata("2021/proj1f_geometry.vtk") else {
        return;
    };
    let dir = tmp_dir("course");
    for project in ["1f", "1e"] {
        let out = dir.join(project);
        ok(&[
            "movie",
            "-q",
            "--course",
            project,
            "--edition",
            "2021",
            "--input",
            s(&vtk),
            "--frames",
            "12",
            "--first",
            "3",
            "--last",
            "5",
            "-o",
            s(&out),
        ]);
        assert_eq!(
            names(&out),
            ["frame0003.png", "frame0004.png", "frame0005.png"]
        );
        for i in 3..=5 {
            let png = dir.join(format!("{project}-course{i}.png"));
            let f = i.to_string();
            ok(&[
                "course",
                project,
                "--edition",
                "2021",
                "--input",
                s(&vtk),
                "--frame",
                &f,
                "--frames",
                "12",
                "-o",
                s(&png),
            ]);
            assert_eq!(
                frame(&out, i),
                read_image(&png).unwrap(),
                "{project} frame {i}"
            );
            // Same encoder settings: the very same file.
            assert!(
                std::fs::read(out.join(format!("frame{i:04}.png"))).unwrap()
                    == std::fs::read(&png).unwrap(),
                "{project} frame {i}: the files differ"
            );
        }
    }
}

#[test]
fn three_shards_make_the_movie_once() {
    let dir = tmp_dir("shards");
    let full = dir.join("full");
    let mut args = vec!["movie", "-q", "--frames", "12", "-o", s(&full)];
    args.extend(SMALL);
    ok(&args);
    let mut seen = Vec::new();
    for i in 0..3 {
        let out = dir.join(format!("shard{i}"));
        let shard = format!("{i}/3");
        let mut args = vec![
            "movie",
            "-q",
            "--frames",
            "12",
            "--shard",
            &shard,
            "-o",
            s(&out),
        ];
        args.extend(SMALL);
        ok(&args);
        let got = names(&out);
        assert_eq!(got.len(), 4, "shard {i}: {got:?}");
        for name in got {
            let f: i64 = name[5..9].parse().unwrap();
            assert_eq!(f % 3, i, "{name} in shard {i}");
            assert!(
                std::fs::read(out.join(&name)).unwrap() == std::fs::read(full.join(&name)).unwrap(),
                "{name}"
            );
            seen.push(name);
        }
    }
    seen.sort();
    assert_eq!(seen, names(&full), "the union is the movie, no frame twice");
}

#[test]
fn a_killed_run_resumes_to_the_same_frames() {
    let dir = tmp_dir("resume");
    let (killed, whole) = (dir.join("killed"), dir.join("whole"));
    let frames = "300";
    let mut args = vec!["movie", "-q", "--frames", frames];
    args.extend(SMALL);
    let mut child = Command::new(BIN)
        .args(&args)
        .args(["--threads", "1"])
        .args(["-o", s(&killed)])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let count = |d: &Path| {
        std::fs::read_dir(d).map_or(0, |r| {
            r.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.file_name().to_string_lossy().starts_with("frame"))
            })
            .count()
        })
    };
    while count(&killed) < 3 {
        assert!(t0.elapsed() < Duration::from_secs(60), "no frames appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = count(&killed);
    assert!(done < 300, "the run was killed part-way ({done} frames)");
    println!("killed after {done} frames, {:?}", t0.elapsed());
    // As a kill in the middle of a write leaves it.
    std::fs::write(killed.join(".frame0299.png.tmp-4242-7"), b"half a frame").unwrap();
    // What a kill leaves is complete frames (and perhaps a hidden temporary file).
    for name in names(&killed).iter().filter(|n| !n.starts_with('.')) {
        read_image(&killed.join(name)).unwrap();
    }
    let out = meshshot(&[&args[..], &["-o", s(&killed), "--resume"]].concat());
    assert_eq!(out.status.code(), Some(0));
    ok(&[&args[..], &["-o", s(&whole), "--threads", "2"]].concat());
    assert_eq!(
        names(&killed),
        names(&whole),
        "every frame, no temporary files"
    );
    assert_eq!(names(&whole).len(), 300);
    for name in names(&whole) {
        assert_eq!(
            read_image(&killed.join(&name)).unwrap(),
            read_image(&whole.join(&name)).unwrap(),
            "{name}"
        );
    }
    // The resumed run reported its skipped frames.
    let loud: Vec<&str> = args.iter().copied().filter(|a| *a != "-q").collect();
    let out = meshshot(&[&loud[..], &["-o", s(&killed), "--resume"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("0 frames in") && err.contains("300 skipped"),
        "{err}"
    );
}

#[test]
fn apng_holds_the_sequence_frames() {
    let dir = tmp_dir("apng");
    let (seq, apng) = (dir.join("seq"), dir.join("movie.png"));
    let mut args = vec!["movie", "-q", "--frames", "12", "--first", "6"];
    args.extend(SMALL);
    ok(&[&args[..], &["-o", s(&seq)]].concat());
    ok(&[
        &args[..],
        &["--apng", s(&apng), "--fps", "12", "--threads", "3"],
    ]
    .concat());
    let dec = png::Decoder::new(std::fs::File::open(&apng).unwrap());
    let mut reader = dec.read_info().unwrap();
    let n = reader.info().animation_control.unwrap().num_frames;
    assert_eq!(n, 6);
    let mut buf = vec![0; reader.output_buffer_size()];
    for i in 6..12 {
        let info = reader.next_frame(&mut buf).unwrap();
        let img = RgbImage {
            width: info.width as usize,
            height: info.height as usize,
            rgb: buf[..info.buffer_size()].to_vec(),
        };
        assert_eq!(img, frame(&seq, i), "APNG frame of {i}");
    }
}

#[test]
fn progress_lines_when_not_a_terminal_and_quiet_means_silent() {
    let dir = tmp_dir("progress");
    let mut args = vec!["movie", "--frames", "20"];
    args.extend(SMALL);
    let out = ok(&[&args[..], &["-o", s(&dir), "--pattern", "f%03d.pnm"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("movie: 20 frames to make, 0 already done"),
        "{err}"
    );
    assert!(err.contains("movie: 10/20 frames, "), "{err}");
    assert!(
        err.contains("movie: 20/20 frames, ") && err.contains(" frames/s"),
        "{err}"
    );
    assert!(err.contains("movie: 20 frames in "), "{err}");
    assert!(err.lines().count() <= 13, "one line per tenth: {err}");
    assert_eq!(names(&dir)[0], "f000.pnm");
    assert!(std::fs::read(dir.join("f019.pnm"))
        .unwrap()
        .starts_with(b"P6\n64 48\n255\n"));
    let out = ok(&[&args[..], &["-q", "--no-output"][..]].concat());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn errors_are_clear() {
    let dir = tmp_dir("errors");
    let mp4 = dir.join("m.mp4");
    let o = s(&dir);
    let ff = ["--ffmpeg", s(&mp4), "--frames", "3"];
    fails(
        &[
            &["movie", "--ffmpeg-bin", "/nonexistent/ffmpeg"],
            &ff[..],
            &SMALL[..],
        ]
        .concat(),
        "ffmpeg not found at /nonexistent/ffmpeg: install it (apt-get install ffmpeg)",
    );
    fails(
        &[&["movie", "--size", "63x48", "--resolution", "24"], &ff[..]].concat(),
        "H.264 (yuv420p) needs an even width and height, and the frames are 63x48",
    );
    assert!(!mp4.exists());
    fails(
        &["movie", "-o", o, "--pattern", "f%d%d.png"],
        "exactly one %d field",
    );
    fails(
        &["movie", "-o", o, "--pattern", "f.png"],
        "exactly one %d field",
    );
    fails(&["movie", "-o", o, "--pattern", "f%d.gif"], "extension");
    fails(&["movie", "-o", o, "--shard", "3/3"], "0 <= I < N");
    fails(
        &["movie", "-o", o, "--first", "5", "--last", "1000"],
        "range",
    );
    fails(&["movie", "-o", o, "--course", "1f"], "--input FILE");
    fails(
        &["movie", "-o", o, "--course", "1f", "--size", "64x48"],
        "cannot be used with",
    );
    fails(&["movie", "-o", o, "--edition", "2021"], "--course");
    fails(&["movie"], "-o DIR");
    fails(&["movie", "--apng", "a.png", "--resume"], "sequences only");
    fails(
        &["movie", "--apng", "a.png", "-o", o],
        "cannot be used with",
    );
    fails(
        &["movie", "-o", o, "/nonexistent/mesh.vtk"],
        "/nonexistent/mesh.vtk",
    );
}

/// A PNG's colour type, size and bytes as stored (RGBA stays RGBA).
fn png_pixels(path: &Path) -> (png::ColorType, u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.color_type, info.width, info.height, buf)
}

/// Supersampling, a transparent background, a scalar bar, a title, a text colour and the
/// three-point lights: movie frame k (a sequence and an APNG) is `render --camera orbit:k/N`
/// byte for byte.
#[test]
fn finished_frames_equal_render_with_ssaa_transparency_and_overlay() {
    let dir = tmp_dir("finished");
    let (seq, apng) = (dir.join("seq"), dir.join("movie.png"));
    let opts = [
        "--ssaa",
        "3",
        "--background",
        "transparent",
        "--scalar-bar",
        "--title",
        "Frame",
        "--text-color",
        "red",
        "--lighting",
        "three-point",
    ];
    let mut args = vec![
        "movie", "-q", "--frames", "8", "--first", "2", "--last", "5",
    ];
    args.extend(SMALL);
    args.extend(opts);
    ok(&[&args[..], &["-o", s(&seq)]].concat());
    ok(&[&args[..], &["--apng", s(&apng), "--threads", "2"]].concat());
    let mut reader = png::Decoder::new(std::fs::File::open(&apng).unwrap())
        .read_info()
        .unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 4);
    let mut buf = vec![0; reader.output_buffer_size()];
    for i in 2..6 {
        let png = dir.join(format!("render{i}.png"));
        let camera = format!("orbit:{i}/8");
        let mut r = vec!["render", "-o", s(&png), "--camera", &camera];
        r.extend(SMALL);
        r.extend(opts);
        ok(&r);
        let want = png_pixels(&png);
        assert_eq!((want.0, want.1, want.2), (png::ColorType::Rgba, 64, 48));
        let got = png_pixels(&seq.join(format!("frame{i:04}.png")));
        assert!(got == want, "sequence frame {i}");
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgba);
        assert!(buf[..info.buffer_size()] == want.3[..], "APNG frame {i}");
    }
    // Some pixels are see-through, some opaque, some (the filtered edges) in between.
    let alpha: Vec<u8> = png_pixels(&seq.join("frame0002.png"))
        .3
        .chunks(4)
        .map(|p| p[3])
        .collect();
    assert!(alpha.contains(&0) && alpha.contains(&255));
    assert!(alpha.iter().any(|&a| a > 0 && a < 255));
    // Frames without alpha are refused before anything is rendered.
    let o = dir.join("pnm");
    fails(
        &[
            "movie",
            "--background",
            "transparent",
            "--pattern",
            "f%d.pnm",
            "-o",
            s(&o),
        ],
        "transparent frames need PNG: a PNM frame sequence",
    );
    let mp4 = dir.join("m.mp4");
    fails(
        &["movie", "--background", "transparent", "--ffmpeg", s(&mp4)],
        "transparent frames need PNG: the ffmpeg video",
    );
    fails(
        &["movie", "-o", s(&o), "--course", "1f", "--ssaa", "2"],
        "cannot be used with",
    );
    fails(
        &["movie", "-o", s(&o), "--ssaa", "9"],
        "--ssaa must be 1 to 8",
    );
}

/// An ffmpeg video of supersampled, annotated frames: the stand-in ffmpeg (it copies its stdin
/// to its last argument) gets each frame's RGB bytes, top row first, equal to `render` of that
/// frame, and is told the picture's size, not the render's.
#[cfg(unix)]
#[test]
fn ffmpeg_gets_the_finished_frames() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tmp_dir("ffmpeg-finished");
    let bin = dir.join("fake-ffmpeg");
    let args_file = dir.join("args.txt");
    let script = format!(
        "#!/bin/sh\nfor a; do out=\"$a\"; done\necho \"$@\" > \"{}\"\ncat > \"$out\"\n",
        args_file.display()
    );
    std::fs::write(&bin, script).unwrap();
    std::fs::set_permissions(&bin, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mp4 = dir.join("m.mp4");
    let opts = [
        "--ssaa",
        "2",
        "--title",
        "T",
        "--scalar-bar",
        "--lighting",
        "three-point",
    ];
    let mut args = vec!["movie", "-q", "--frames", "3", "--ffmpeg", s(&mp4)];
    args.extend(["--ffmpeg-bin", s(&bin)]);
    args.extend(SMALL);
    args.extend(opts);
    ok(&args);
    let mut want = Vec::new();
    for i in 0..3 {
        let png = dir.join(format!("render{i}.png"));
        let camera = format!("orbit:{i}/3");
        let mut r = vec!["render", "-o", s(&png), "--camera", &camera];
        r.extend(SMALL);
        r.extend(opts);
        ok(&r);
        want.extend(read_image(&png).unwrap().rgb);
    }
    assert!(std::fs::read(&mp4).unwrap() == want);
    let told = std::fs::read_to_string(&args_file).unwrap();
    assert!(told.contains("-s 64x48"), "{told}");
}
