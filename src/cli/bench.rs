//! `meshshot bench`: options (threads, repeats, filters, llvmpipe figures) in; a table or JSON of
//! staged timings on stdout and exit code 0 out (progress goes to stderr).

use anyhow::{bail, Context};
use meshshot_core::bench::{
    format_json, format_markdown, format_table, matches_filter, run_workload, standard_workloads,
    BenchOptions, PeerFigures,
};
use std::path::PathBuf;

/// Arguments of `meshshot bench`.
#[derive(clap::Args)]
#[command(
    after_help = "Workloads (2016-edition 1E: orthographic, per-pixel Phong; meshes made in \
memory, the same as gen_mesh.py's): torus 10k, torus 100k, torus 1M, torus 4M, torus 1M 4000x4000, \
heightfield 1M, whole process torus 1M (read binary VTK + scene + render + PNG), and, when \
MESHSHOT_REFDATA is set, movie 1F 100 frames (2021 edition, one frame per worker) with and \
without +png.\n\nExamples:\n  meshshot bench --repeat 5\n  meshshot bench --only 'torus 10k' \
--repeat 1\n  meshshot bench --threads 1 --only '=torus 1M' --peer /tmp/peer_llvmpipe.txt\n  \
scripts/bench_peer.sh /tmp/peer_llvmpipe.txt && meshshot bench --threads 2 --peer \
/tmp/peer_llvmpipe.txt"
)]
pub struct BenchArgs {
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Timed runs per workload, after one untimed warm-up; the median is reported.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Only workloads whose name contains this (case-insensitive; `=NAME` for an exact name).
    /// May be given more than once.
    #[arg(long, value_name = "NAME")]
    pub only: Vec<String>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print a Markdown table (for BENCHMARKS.md) instead of the text table.
    #[arg(long, conflicts_with = "json")]
    pub markdown: bool,
    /// Also write the JSON to FILE (the table still goes to stdout).
    #[arg(long, value_name = "FILE")]
    pub json_out: Option<PathBuf>,
    /// llvmpipe's figures (the key=value file from scripts/bench_peer.sh): adds its time and the
    /// ratio llvmpipe / meshshot.
    #[arg(long, value_name = "FILE")]
    pub peer: Option<PathBuf>,
    /// List the workloads and exit.
    #[arg(long)]
    pub list: bool,
}

pub fn run(args: BenchArgs) -> anyhow::Result<i32> {
    if args.repeat == 0 {
        bail!("--repeat must be at least 1");
    }
    let refdata = std::env::var_os("MESHSHOT_REFDATA").map(PathBuf::from);
    let workloads: Vec<_> = standard_workloads(refdata.as_deref())
        .into_iter()
        .filter(|w| matches_filter(&w.name, &args.only))
        .collect();
    if args.list {
        for w in &workloads {
            println!("{}", w.name);
        }
        return Ok(0);
    }
    if workloads.is_empty() {
        bail!(
            "no workload matches --only {:?} (see `meshshot bench --list`)",
            args.only
        );
    }
    let peer = match &args.peer {
        Some(p) => Some(PeerFigures::parse(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )),
        None => None,
    };
    let opts = BenchOptions {
        threads: args.threads,
        repeat: args.repeat,
    };
    let mut results = Vec::with_capacity(workloads.len());
    for w in &workloads {
        eprint!("bench: {} ...", w.name);
        let r = run_workload(w, &opts).with_context(|| format!("workload {}", w.name))?;
        eprintln!(" {:.2} ms", r.frame_time().as_secs_f64() * 1e3);
        results.push(r);
    }
    if let Some(p) = &args.json_out {
        meshshot_core::io::atomic::write_atomic(p, |w| {
            w.write_all(format_json(&results, peer.as_ref()).as_bytes())
        })
        .with_context(|| format!("writing {}", p.display()))?;
    }
    if args.json {
        print!("{}", format_json(&results, peer.as_ref()));
    } else if args.markdown {
        print!("{}", format_markdown(&results, peer.as_ref()));
    } else {
        print!("{}", format_table(&results, peer.as_ref()));
    }
    Ok(0)
}
