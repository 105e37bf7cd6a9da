//! The `meshshot` command line: arguments in, images, movies, reports and exit codes out.
//!
//! Thin by design: each subcommand lives in `cli/<name>.rs` and calls the library.

mod cli;

use clap::{Parser, Subcommand};

/// meshshot: a fast, byte-exact CPU renderer for triangle meshes (CIS 441 Project 1 and beyond).
#[derive(Parser)]
#[command(name = "meshshot", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce a course project (1a, 1b, 1c, 1d, 1e, 1f) exactly.
    Course(cli::course::CourseArgs),
    /// Render a mesh (or, with no input, the built-in demo scene) to an image.
    Render(cli::render::RenderArgs),
    /// Compare two images pixel by pixel (exit 0 identical, 1 different, 2 error).
    Diff(cli::diff::DiffArgs),
    /// Describe a mesh file: format, points, triangles, arrays, bounds.
    Info(cli::info::InfoArgs),
    /// Convert a mesh file: what meshshot draws from it, written in the format of OUT's extension.
    Convert(cli::convert::ConvertArgs),
    /// Write a procedural mesh (isosurface, torus, height field, sphere) as VTK.
    Generate(cli::generate::GenerateArgs),
    /// Render a movie: every frame of the camera path, sharded, resumable, to PNGs, APNG or ffmpeg.
    Movie(cli::movie::MovieArgs),
    /// Time the standard workloads and print a table (frame times, triangles/s, pixels/s).
    Bench(cli::bench::BenchArgs),
}

/// Keeps freed large blocks in glibc's heap instead of unmapping them, so that a movie's or a
/// benchmark's next frame reuses warm memory: a fresh page costs about 2 µs here, and a 4M
/// triangle scene is 224 MB of them (measured on repeated torus 4M frames: `build_scene` 72 -> 36
/// ms in `examples/fast_timing`, 78 -> 67 ms in `meshshot bench`). A choice for the binary, not
/// the library; it changes no pixel.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    extern "C" {
        fn mallopt(param: i32, value: i32) -> i32;
    }
    const M_TRIM_THRESHOLD: i32 = -1;
    const M_MMAP_THRESHOLD: i32 = -3;
    // SAFETY: plain glibc calls with valid parameters; glibc ignores values it does not accept.
    unsafe {
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
        mallopt(M_TRIM_THRESHOLD, i32::MAX);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn keep_freed_memory() {}

/// On SIGINT, SIGTERM or SIGHUP: kill the ffmpeg child, if any, remove every temporary file
/// the library has open (`io::atomic`'s live list), then exit with 128 + the signal's number,
/// as a shell reports a death by that signal. The handler runs on its own thread (signal-hook),
/// so it may lock and remove files; the process-wide state stays in the binary.
#[cfg(unix)]
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            meshshot_core::io::atomic::remove_live_temporaries(|pid| {
                if let Ok(pid) = i32::try_from(pid) {
                    // SAFETY: kill(2) on a child we started; a stale pid gets ESRCH at worst.
                    unsafe {
                        libc::kill(pid, libc::SIGKILL);
                    }
                }
            });
            std::process::exit(128 + signal);
        }
    });
}

#[cfg(not(unix))]
fn clean_up_on_signals() {}

fn main() {
    keep_freed_memory();
    clean_up_on_signals();
    let cli = Cli::parse();
    // Under mpirun/srun (the `mpi` feature): MPI up until the exit code is agreed on.
    #[cfg(feature = "mpi")]
    let mpi = cli::distributed::start();
    let result = match cli.command {
        Command::Course(a) => cli::course::run(a),
        Command::Render(a) => cli::render::run(a),
        Command::Diff(a) => cli::diff::run(a),
        Command::Info(a) => cli::info::run(a),
        Command::Generate(a) => cli::generate::run(a),
        Command::Convert(a) => cli::convert::run(a),
        Command::Movie(a) => cli::movie::run(a),
        Command::Bench(a) => cli::bench::run(a),
    };
    #[cfg(feature = "mpi")]
    let result = cli::distributed::finish(result);
    #[cfg(feature = "mpi")]
    drop(mpi);
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            // One readable line: the error and its causes, each said once (no error type here
            // repeats its source in its own message).
            let mut msg = format!("meshshot: error: {e}");
            for cause in e.chain().skip(1) {
                msg.push_str(&format!(": {cause}"));
            }
            eprintln!("{msg}");
            std::process::exit(2);
        }
    }
}
