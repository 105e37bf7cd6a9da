//! No silent failures, safe files, bounded resources, as a process: options that cannot make a
//! picture are refused (exit 2, naming the option); an empty image warns; options that do
//! nothing are refused; outputs are checked before any work and follow one folder rule; OS
//! errors are said once; memory limits give an error with the estimate instead of an abort; a
//! signal leaves no temporary file; the course's own trace text comes out line for line.

mod common;

use common::{meshshot, refdata, s, stderr, tmp_dir, BIN};
use meshshot_core::io::image::read_image;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Exit 2 with a message containing every needle; returns the message.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = meshshot(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "meshshot {args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "meshshot {args:?}: {e:?} lacks {n:?}");
    }
    e
}

/// A one-triangle legacy VTK file with the given corner coordinates.
fn triangle_vtk(dir: &Path, name: &str, corners: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!(
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 double\n{corners}\n\
             POLYGONS 1 4\n3 0 1 2\nPOINT_DATA 3\nSCALARS v double\nLOOKUP_TABLE default\n0 1 2\n"
        ),
    )
    .unwrap();
    p
}

#[test]
fn views_that_cannot_make_a_picture_are_refused_naming_the_option() {
    let dir = tmp_dir("refuse");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    let out = dir.join("x.png");
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--camera", "eye=0,0,50:focus=0,0,0:up=0,0,1"],
            &["--camera", "parallel"],
        ),
        (
            &["--camera", "eye=0,0,50:focus=0,0,0:up=0,0,0"],
            &["--camera", "zero"],
        ),
        (&["--ka", "nan"], &["--ka", "finite"]),
        (&["--alpha", "inf"], &["--alpha", "finite"]),
        (&["--light", "0,0,0"], &["--light", "no direction"]),
        (&["--ks", "-1"], &["--ks", "negative"]),
        (&["--kd", "-0.5"], &["--kd", "negative"]),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["render", s(&mesh), "-o", s(&out), "--size", "32x32"];
        args.extend_from_slice(extra);
        let e = refused(&args, needles);
        assert!(!e.contains("use '--"), "no misleading clap tip: {e}");
        assert!(!out.exists(), "{extra:?}: no image written");
    }
    for (name, corners, needle) in [
        ("huge.vtk", "1e155 0 0 0 1e155 0 0 0 1e155", "too large"),
        ("tiny.vtk", "1e-200 0 0 0 1e-200 0 0 0 1e-200", "too small"),
    ] {
        let m = triangle_vtk(&dir, name, corners);
        refused(
            &["render", s(&m), "-o", s(&out), "--size", "32x32"],
            &[needle],
        );
        assert!(!out.exists());
    }
}

#[test]
fn an_empty_image_warns_and_the_data_range_never_counts_as_clamped() {
    let dir = tmp_dir("empty");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    let out = dir.join("x.png");
    // A camera looking away from the mesh.
    let o = meshshot(&[
        "render",
        s(&mesh),
        "-o",
        s(&out),
        "--size",
        "32x32",
        "--camera",
        "eye=0,0,5:focus=0,0,10",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: the image is empty"),
        "{}",
        stderr(&o)
    );
    // The default orbit frames the mesh: no warning, and the scalars 0, 1, 2 lie in their own
    // range [0, 2], so none is clamped.
    let o = meshshot(&["render", s(&mesh), "-o", s(&out), "--size", "32x32"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // A narrower range does clamp: the scalar 2 is above [0, 1.5].
    let o = meshshot(&[
        "render",
        s(&mesh),
        "-o",
        s(&out),
        "--size",
        "32x32",
        "--range",
        "0,1.5",
    ]);
    assert!(
        stderr(&o).contains(
            "warning: 1 point scalars outside the colour map's range [0, 1.5] were clamped"
        ),
        "{}",
        stderr(&o)
    );
}

#[test]
fn options_that_do_nothing_are_refused() {
    let dir = tmp_dir("unused");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 100 0 0 0 100 0");
    let out = dir.join("x.png");
    let trace = dir.join("t.txt");
    refused(
        &["course", "1a", "--input", s(&mesh), "-o", s(&out)],
        &["1a", "--input"],
    );
    refused(
        &[
            "course",
            "1f",
            "--input",
            s(&mesh),
            "--phase",
            "2",
            "-o",
            s(&out),
        ],
        &["--phase"],
    );
    refused(
        &[
            "course",
            "1d",
            "--input",
            s(&mesh),
            "--edition",
            "2021",
            "-o",
            s(&out),
        ],
        &["--edition"],
    );
    refused(
        &[
            "course",
            "1d",
            "--input",
            s(&mesh),
            "--trace-triangles",
            "0..5",
            "-o",
            s(&out),
        ],
        &["--trace"],
    );
    refused(
        &[
            "course",
            "1d",
            "--input",
            s(&mesh),
            "--trace-format",
            "2023",
            "-o",
            s(&out),
        ],
        &["--trace"],
    );
    refused(
        &[
            "course",
            "1d",
            "--input",
            s(&mesh),
            "--trace",
            s(&trace),
            "--trace-triangles",
            "10..5",
            "-o",
            s(&out),
        ],
        &["--trace-triangles", "no triangle"],
    );
    refused(
        &[
            "course",
            "1d",
            "--input",
            s(&mesh),
            "--trace",
            s(&trace),
            "--trace-triangles",
            "1..4",
            "-o",
            s(&out),
        ],
        &["--trace-triangles", "1 triangles"],
    );
    assert!(!out.exists() && !trace.exists());
}

#[test]
fn diff_counts_different_sizes_as_different_and_reads_ascii_pnm() {
    let dir = tmp_dir("diff");
    let (a, b, c) = (dir.join("a.ppm"), dir.join("b.pnm"), dir.join("c.pgm"));
    std::fs::write(&a, b"P3\n2 1\n255\n255 0 0   7 7 7\n").unwrap();
    let mut p6 = b"P6\n2 1\n255\n".to_vec();
    p6.extend_from_slice(&[255, 0, 0, 7, 7, 7]);
    std::fs::write(&b, &p6).unwrap();
    std::fs::write(&c, b"P2\n1 2\n255\n7\n7\n").unwrap();
    let o = meshshot(&["diff", s(&a), s(&b)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = meshshot(&["diff", s(&a), s(&c)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("2x1") && out.contains("1x2"), "{out}");
}

#[test]
fn output_names_must_match_their_format() {
    let dir = tmp_dir("names");
    let obj = dir.join("t.obj");
    refused(
        &["generate", "torus", "-o", s(&obj), "--resolution", "8"],
        &["t.obj", ".vtk"],
    );
    assert!(!obj.exists());
    let gif = dir.join("a.gif");
    refused(
        &[
            "movie",
            "--apng",
            s(&gif),
            "--frames",
            "2",
            "--size",
            "8x8",
            "--resolution",
            "8",
        ],
        &["a.gif", ".png"],
    );
    assert!(!gif.exists());
    // The extension is checked before the input is read: a missing input is not reached.
    refused(
        &[
            "render",
            "/nonexistent/huge.vtk",
            "-o",
            s(&dir.join("x.jpg")),
        ],
        &["x.jpg", "unknown image format"],
    );
}

#[test]
fn one_folder_rule_for_every_command() {
    let dir = tmp_dir("folders");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    let nodir = dir.join("nodir");
    // Output files: the folder must exist.
    refused(
        &["render", s(&mesh), "-o", s(&nodir.join("x.png"))],
        &["does not exist"],
    );
    refused(
        &[
            "movie",
            "--apng",
            s(&nodir.join("a.png")),
            "--frames",
            "2",
            "--size",
            "8x8",
            "--resolution",
            "8",
        ],
        &["does not exist"],
    );
    refused(
        &["generate", "torus", "-o", s(&nodir.join("t.vtk"))],
        &["does not exist"],
    );
    // Output folders: created, but not their missing parents.
    refused(
        &[
            "movie",
            "-o",
            s(&nodir.join("sub")),
            "--frames",
            "2",
            "--size",
            "8x8",
            "--resolution",
            "8",
        ],
        &["parent folder"],
    );
    assert!(!nodir.exists(), "no folder was created");
    let frames = dir.join("frames");
    let o = meshshot(&[
        "movie",
        "-o",
        s(&frames),
        "--frames",
        "2",
        "--size",
        "8x8",
        "--resolution",
        "8",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(frames.join("frame0001.png").is_file());
    // The rule is in the help.
    let help = String::from_utf8_lossy(&meshshot(&["movie", "--help"]).stdout).into_owned();
    assert!(help.contains("its parent must exist"), "{help}");
}

#[test]
fn os_errors_are_said_once() {
    let o = meshshot(&["diff", "/nonexistent/a.png", "/nonexistent/b.png"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
    assert_eq!(e.matches("/nonexistent/a.png").count(), 1, "{e}");
}

#[test]
fn decimal_rates_negative_numbers_and_colour_names_are_understood() {
    let dir = tmp_dir("values");
    let apng = dir.join("m.png");
    let o = meshshot(&[
        "movie",
        "--apng",
        s(&apng),
        "--fps",
        "29.97",
        "--frames",
        "2",
        "--size",
        "8x8",
        "--resolution",
        "8",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(apng.is_file());
    // A named background: the corners of a small centred triangle stay background.
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    for (name, rgb) in [
        ("red", [255, 0, 0]),
        ("steelblue", [70, 130, 180]),
        ("#0a0b0c", [10, 11, 12]),
    ] {
        let out = dir.join(format!("bg-{}.png", name.trim_start_matches('#')));
        let o = meshshot(&[
            "render",
            s(&mesh),
            "-o",
            s(&out),
            "--size",
            "32x32",
            "--background",
            name,
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(read_image(&out).unwrap().get(0, 0), rgb, "{name}");
    }
    // A light with negative components is a value, not an option.
    let o = meshshot(&[
        "render",
        s(&mesh),
        "-o",
        s(&dir.join("l.png")),
        "--size",
        "32x32",
        "--light",
        "-1,-1,1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn standard_input_is_a_mesh_for_info_and_render() {
    let dir = tmp_dir("stdin");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    let out = dir.join("x.png");
    for args in [
        vec!["info", "-"],
        vec!["render", "-", "-o", s(&out), "--size", "16x16"],
    ] {
        let o = Command::new(BIN)
            .args(&args)
            .stdin(std::fs::File::open(&mesh).unwrap())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
    assert!(String::from_utf8_lossy(
        &Command::new(BIN)
            .args(["info", "-"])
            .stdin(std::fs::File::open(&mesh).unwrap())
            .output()
            .unwrap()
            .stdout
    )
    .contains("triangles:  1"));
    assert!(out.is_file());
}

/// Runs meshshot with its address space limited to `bytes` (RLIMIT_AS), as on a small machine.
#[cfg(unix)]
fn meshshot_limited(args: &[&str], bytes: u64) -> Output {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(BIN);
    cmd.args(args);
    // SAFETY: setrlimit is async-signal-safe; the closure touches nothing else.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes as libc::rlim_t,
                rlim_max: bytes as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.output().unwrap()
}

#[cfg(unix)]
#[test]
fn out_of_memory_is_an_error_with_the_estimate_not_an_abort() {
    let dir = tmp_dir("memory");
    let mesh = triangle_vtk(&dir, "t.vtk", "0 0 0 1 0 0 0 1 0");
    let o = meshshot_limited(
        &[
            "render",
            s(&mesh),
            "-o",
            s(&dir.join("x.png")),
            "--size",
            "32768x32768",
        ],
        2 << 30,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("32768x32768") && stderr(&o).contains("GB"),
        "{}",
        stderr(&o)
    );
    // A PNG whose header claims 60000x60000 pixels (10.8 GB decoded) over a few bytes of data.
    let mut png = Vec::new();
    let img = meshshot_core::io::image::RgbImage {
        width: 2,
        height: 2,
        rgb: vec![0; 12],
    };
    meshshot_core::io::image::encode_png(&img, Default::default(), &mut png).unwrap();
    png[16..20].copy_from_slice(&60000u32.to_be_bytes());
    png[20..24].copy_from_slice(&60000u32.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    let huge = dir.join("huge.png");
    std::fs::write(&huge, &png).unwrap();
    let o = meshshot_limited(&["diff", s(&huge), s(&huge)], 2 << 30);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("60000x60000"), "{}", stderr(&o));
}

/// CRC-32 as PNG uses it (bitwise, from the PNG specification's sample code).
fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    c ^ 0xFFFF_FFFF
}

/// Waits until `dir` holds a frame file, or panics after `limit`.
fn wait_for_a_frame(dir: &Path, limit: Duration) {
    let t = Instant::now();
    loop {
        let any = std::fs::read_dir(dir)
            .map(|d| {
                d.flatten()
                    .any(|e| e.file_name().to_string_lossy().starts_with("frame"))
            })
            .unwrap_or(false);
        if any {
            return;
        }
        assert!(t.elapsed() < limit, "no frame in {}", dir.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[cfg(unix)]
#[test]
fn a_terminated_movie_leaves_no_temporary_files() {
    let dir = tmp_dir("sigterm");
    let frames = dir.join("frames");
    // Big frames at the best compression: most of the time a frame's temporary file is open.
    let mut child = Command::new(BIN)
        .args([
            "movie",
            "-o",
            s(&frames),
            "--frames",
            "100000",
            "--size",
            "600x600",
            "--resolution",
            "24",
            "--compression",
            "best",
            "--threads",
            "2",
            "-q",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_a_frame(&frames, Duration::from_secs(60));
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: a signal to our own child.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(128 + libc::SIGTERM), "{status:?}");
    let hidden: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "temporary files left: {hidden:?}");
}

#[test]
fn a_huge_frame_count_starts_at_once() {
    let dir = tmp_dir("huge-frames");
    let frames = dir.join("frames");
    let mut child = Command::new(BIN)
        .args([
            "movie",
            "-o",
            s(&frames),
            "--frames",
            "1000000000000",
            "--size",
            "8x8",
            "--resolution",
            "8",
            "-q",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = (|| {
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(30) {
            if let Some(status) = child.try_wait().unwrap() {
                return Err(format!("exited early: {status:?}"));
            }
            if frames.join("frame0000.png").is_file() {
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        Err("no first frame in 30 s".to_string())
    })();
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    assert!(started.is_ok(), "{started:?}: {}", stderr(&out));
}

/// Trailing blanks aside, the two texts are the same, line for line.
fn assert_same_text(ours: &str, course: &str, what: &str) {
    let a: Vec<&str> = ours.lines().map(str::trim_end).collect();
    let b: Vec<&str> = course.lines().map(str::trim_end).collect();
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x, y, "{what}: line {} differs", i + 1);
    }
    assert_eq!(a.len(), b.len(), "{what}: line count");
}

#[test]
fn course_traces_in_the_course_format_diff_clean() {
    let dir = tmp_dir("traces");
    let cases = [
        (
            "1d",
            None,
            "2016/1d/proj1d_geometry.vtk",
            "2023",
            "2023/1d/first10.txt",
        ),
        (
            "1f",
            Some("2021"),
            "2023/ws_tris.txt",
            "2023",
            "2023/1f/first_ten_shading.txt",
        ),
        (
            "1f",
            Some("2021"),
            "2021/proj1f_geometry.vtk",
            "2021",
            "2021/1f/first_ten_shading.txt",
        ),
    ];
    for (project, edition, input, format, expected) in cases {
        let (Some(input), Some(expected)) = (refdata(input), refdata(expected)) else {
            return;
        };
        let trace = dir.join(format!("{project}-{format}.txt"));
        let img = dir.join("img.png");
        let mut args = vec![
            "course",
            project,
            "--input",
            s(&input),
            "-o",
            s(&img),
            "--trace",
            s(&trace),
            "--trace-triangles",
            "0..10",
            "--trace-format",
            format,
        ];
        if let Some(e) = edition {
            args.extend(["--edition", e]);
        }
        let o = meshshot(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert_same_text(
            &std::fs::read_to_string(&trace).unwrap(),
            &std::fs::read_to_string(&expected).unwrap(),
            &expected.display().to_string(),
        );
    }
}
