//! Runs under `mpirun`/`srun` (the `mpi` feature): the job's ranks in, one image written by rank 0
//! out. Each rank renders its share of the scene's primitives with their global ids, the ranks
//! composite by radix-k (`meshshot_core::composite`, binary swap for powers of two) and rank 0
//! gathers and writes; `movie` gives each rank whole frames. Failures are agreed on, so that one
//! rank's error ends every rank, printed once by rank 0, and nothing waits forever.
//!
//! Without a launcher's environment (a plain `meshshot ...`), MPI is never initialised and every
//! command runs exactly as in the default build.

use anyhow::bail;
use meshshot_core::composite::{
    composite, gather, radix_factors, share_of_scene, CompositeError, Partial, Transport,
};
use meshshot_core::render::{RenderOptions, Renderer, RendererConfig, Simd};
use meshshot_core::scene::Scene;
use meshshot_core::Framebuffer;
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::{CommunicatorCollectives, Destination, Source};
use std::cell::RefCell;
use std::time::{Duration, Instant};

use super::stages::Stages;

/// The largest group radix-k uses (prime factors of the rank count are merged up to this):
/// 2 keeps binary swap for powers of two; 8 is IceT's default `k`.
const MAX_K: usize = 2;

/// The job this process belongs to (main thread only: MPI is initialised single-threaded).
struct Job {
    world: SimpleCommunicator,
    /// Whether this run passed its one agreement on failures ([`checkpoint`]).
    agreed: bool,
}

thread_local! {
    static JOB: RefCell<Option<Job>> = const { RefCell::new(None) };
}

/// Keeps MPI initialised while alive; finalises it when dropped (before the process exits).
pub struct Guard(#[allow(dead_code)] Option<mpi::environment::Universe>);

/// Whether a launcher started this process (Open MPI's `mpirun`, a PMI/PMIx launcher such as
/// Slurm's `srun --mpi=pmix`, MPICH's hydra).
fn launched() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// Initialises MPI when a launcher started this process; call first in `main`, keep the guard
/// until the exit code is known.
pub fn start() -> Guard {
    if !launched() {
        return Guard(None);
    }
    let Some(universe) = mpi::initialize() else {
        return Guard(None);
    };
    let world = universe.world();
    JOB.with(|j| {
        *j.borrow_mut() = Some(Job {
            world,
            agreed: false,
        })
    });
    Guard(Some(universe))
}

/// `(rank, ranks)` of the job, `None` outside one.
pub fn rank_and_size() -> Option<(usize, usize)> {
    JOB.with(|j| {
        j.borrow()
            .as_ref()
            .map(|job| (job.world.rank() as usize, job.world.size() as usize))
    })
}

/// An error another rank had, printed by rank 0: this rank exits with code 2 and says nothing.
#[derive(Debug)]
struct ReportedByRankZero;

impl std::fmt::Display for ReportedByRankZero {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("another rank failed (rank 0 reports it)")
    }
}

impl std::error::Error for ReportedByRankZero {}

/// The one agreement of a run: every rank says whether it got here without an error; when one
/// did not, the lowest failing rank's message goes to rank 0, which returns it, and every other
/// rank returns [`ReportedByRankZero`]. Every rank calls it exactly once per run (before the
/// render's collective steps, or from [`finish`] when it never got there), so no rank waits for
/// one that has given up.
fn checkpoint(world: &SimpleCommunicator, mine: Result<(), String>) -> anyhow::Result<()> {
    let ok = u8::from(mine.is_ok());
    let mut all = vec![0u8; world.size() as usize];
    world.all_gather_into(&ok, &mut all[..]);
    let Some(failed) = all.iter().position(|&o| o == 0) else {
        return Ok(());
    };
    let rank = world.rank() as usize;
    let message = mine.err().unwrap_or_default();
    match (rank, failed) {
        (0, 0) => bail!("{message}"),
        (0, f) => {
            let (bytes, _) = world.process_at_rank(f as i32).receive_vec::<u8>();
            bail!("rank {f}: {}", String::from_utf8_lossy(&bytes))
        }
        (r, f) if r == f => {
            world.process_at_rank(0).send(message.as_bytes());
            Err(ReportedByRankZero.into())
        }
        _ => Err(ReportedByRankZero.into()),
    }
}

/// The command's result agreed over the ranks: a rank whose run ended before the agreement
/// joins it now (with its error, or its success); an error another rank had becomes exit code
/// 2 without a message, so that it is printed once.
pub fn finish(result: anyhow::Result<i32>) -> anyhow::Result<i32> {
    let pending = JOB.with(|j| {
        let mut j = j.borrow_mut();
        let job = j.as_mut()?;
        let pending = !job.agreed;
        job.agreed = true;
        Some(pending)
    });
    let result = match pending {
        None | Some(false) => result,
        Some(true) => {
            let mine = match &result {
                Ok(_) => Ok(()),
                Err(e) => Err(chain(e)),
            };
            let agreed = JOB.with(|j| {
                let j = j.borrow();
                let job = j.as_ref().expect("checked above");
                checkpoint(&job.world, mine)
            });
            // Rank 0 gets the failing rank's message (its own included) to print.
            agreed.and(result)
        }
    };
    match result {
        Err(e) if e.is::<ReportedByRankZero>() => Ok(2),
        other => other,
    }
}

/// The error and its causes on one line, as `main` prints them.
fn chain(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        msg.push_str(&format!(": {cause}"));
    }
    msg
}

/// Messages between the job's ranks.
struct MpiTransport<'a>(&'a SimpleCommunicator);

impl Transport for MpiTransport<'_> {
    fn rank(&self) -> usize {
        self.0.rank() as usize
    }

    fn ranks(&self) -> usize {
        self.0.size() as usize
    }

    fn exchange(
        &mut self,
        send: Vec<(usize, Vec<u8>)>,
        from: &[usize],
    ) -> Result<Vec<Vec<u8>>, CompositeError> {
        if let Some((peer, big)) = send.iter().find(|(_, b)| i32::try_from(b.len()).is_err()) {
            return Err(CompositeError::Transport(format!(
                "a message of {} bytes to rank {peer} is beyond MPI's 2 GB count (use more ranks or a smaller image)",
                big.len()
            )));
        }
        let world = self.0;
        // Non-blocking sends, then blocking receives in order: every rank of a group posts its
        // sends first, so the receives always find them.
        Ok(mpi::request::scope(|scope| {
            let requests: Vec<_> = send
                .iter()
                .map(|(peer, bytes)| {
                    world
                        .process_at_rank(*peer as i32)
                        .immediate_send(scope, &bytes[..])
                })
                .collect();
            let got = from
                .iter()
                .map(|&peer| world.process_at_rank(peer as i32).receive_vec::<u8>().0)
                .collect();
            for r in requests {
                r.wait();
            }
            got
        }))
    }
}

/// Per rank: render, wait for the slowest render, composite and gather times (seconds).
type Times = [f64; 4];

/// The render stage of `render` and `course`: outside a job, [`Stages::render`]; in one, this
/// rank's share rendered with its winners' ids, composited and gathered. Returns the image on
/// rank 0 (and outside a job), `None` on the other ranks (rank 0 writes the file). With
/// `stats`, rank 0 prints `ranks: P` and every rank's times.
pub fn render_stage(
    stages: &mut Stages,
    scene: &Scene,
    opts: &RenderOptions,
    plain: bool,
    threads: usize,
    stats: bool,
) -> anyhow::Result<Option<Framebuffer>> {
    let in_job = JOB.with(|j| j.borrow().is_some());
    if !in_job {
        return Ok(Some(stages.render(scene, opts, plain, threads)));
    }
    JOB.with(|j| {
        let mut j = j.borrow_mut();
        let job = j.as_mut().expect("checked above");
        let mine = if plain && job.world.size() > 1 {
            Err("--plain renders in one process (the plain path reports no winner ids to composite): run it without mpirun".to_string())
        } else if scene.opacity.is_some() && job.world.size() > 1 {
            Err("translucent primitives do not composite by depth alone: render them in one process".to_string())
        } else {
            Ok(())
        };
        job.agreed = true;
        checkpoint(&job.world, mine)?;
        distributed_render(&job.world, stages, scene, opts, plain, threads, stats)
    })
}

fn distributed_render(
    world: &SimpleCommunicator,
    stages: &mut Stages,
    scene: &Scene,
    opts: &RenderOptions,
    plain: bool,
    threads: usize,
    stats: bool,
) -> anyhow::Result<Option<Framebuffer>> {
    let (rank, ranks) = (world.rank() as usize, world.size() as usize);
    if ranks == 1 {
        return Ok(Some(stages.render(scene, opts, plain, threads)));
    }
    let t = Instant::now();
    let (share, map) = share_of_scene(scene, rank, ranks);
    let renderer = Renderer::new(RendererConfig {
        threads,
        ..RendererConfig::default()
    })
    .unwrap_or_else(|_| Renderer::single_threaded(Simd::Auto));
    let mut fb = Framebuffer::new(0, 0);
    let mut ids = Vec::new();
    stages.fast = Some(renderer.render_with_ids(&share, opts, &mut fb, &mut ids));
    drop(share);
    let mut partial = Partial::new(fb, &ids, &map)?;
    drop(ids);
    let render = t.elapsed();
    // The slowest rank's render is everyone's wait: timed apart, so that the composite's time
    // is the exchange's own.
    let t = Instant::now();
    world.barrier();
    let wait = t.elapsed();
    let factors = radix_factors(ranks, MAX_K);
    let mut transport = MpiTransport(world);
    let t = Instant::now();
    let owned = composite(&mut partial, &mut transport, &factors, opts.depth_test)?;
    let composite_time = t.elapsed();
    let t = Instant::now();
    let image = gather(partial, owned, &mut transport, &factors)?;
    let gather_time = t.elapsed();
    // The stage's time as one process would see it: render, composite and gather.
    stages.render = render + wait + composite_time + gather_time;
    let times: Times =
        [render, wait, composite_time, gather_time].map(|d: Duration| d.as_secs_f64());
    let all = gather_times(world, times);
    if stats && rank == 0 {
        eprintln!("stats: ranks: {ranks} (radix-k rounds {factors:?})");
        for (r, t) in all.iter().enumerate() {
            eprintln!(
                "stats: rank {r}: render {:.1} ms, wait {:.1} ms, composite {:.1} ms, gather {:.1} ms",
                t[0] * 1e3,
                t[1] * 1e3,
                t[2] * 1e3,
                t[3] * 1e3
            );
        }
    }
    Ok(image)
}

/// Every rank's times, on every rank.
fn gather_times(world: &SimpleCommunicator, mine: Times) -> Vec<Times> {
    let mut all = vec![0.0f64; 4 * world.size() as usize];
    world.all_gather_into(&mine[..], &mut all[..]);
    all.chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect()
}

/// `movie`'s frames split over the ranks: rank `r` of `P` renders the frames of `--shard r/P`
/// (whole frames, each written by the rank that made it). `None` outside a job of more than one
/// rank. A `--shard` given by hand and a job do not mix.
pub fn movie_shard(given: bool) -> anyhow::Result<Option<(usize, usize)>> {
    match rank_and_size() {
        Some((_, 1)) | None => Ok(None),
        Some(_) if given => {
            bail!("--shard: under mpirun the ranks split the frames themselves; leave it out")
        }
        Some(rs) => Ok(Some(rs)),
    }
}
