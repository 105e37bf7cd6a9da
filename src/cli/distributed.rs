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
    /// Whether an agreement ([`checkpoint`]) found a failure: every rank has stopped, no
    /// agreement follows.
    stopped: bool,
}

thread_local! {
    static JOB: RefCell<Option<Job>> = const { RefCell::new(None) };
}

/// Whether this process is a rank of an MPI job (the ranks share a picture by compositing).
pub fn in_job() -> bool {
    JOB.with(|j| j.borrow().is_some())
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
            stopped: false,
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

/// An agreement on failures: every rank says whether it got here without an error; when one
/// did not, the lowest failing rank's message goes to rank 0, which returns it, every other
/// rank returns [`ReportedByRankZero`], and the job is stopped. Runs call the same sequence of
/// agreements on every rank (one before each collective step, and a last one in [`finish`]);
/// a rank that fails skips to [`finish`], whose agreement meets the others' next one, so no
/// rank waits for one that has given up.
fn checkpoint(job: &mut Job, mine: Result<(), String>) -> anyhow::Result<()> {
    let world = &job.world;
    let ok = u8::from(mine.is_ok());
    let mut all = vec![0u8; world.size() as usize];
    world.all_gather_into(&ok, &mut all[..]);
    let Some(failed) = all.iter().position(|&o| o == 0) else {
        return Ok(());
    };
    job.stopped = true;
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
    JOB.with(|j| {
        let mut j = j.borrow_mut();
        let Some(job) = j.as_mut() else {
            return result;
        };
        let result = if job.stopped {
            result
        } else {
            let mine = match &result {
                Ok(_) => Ok(()),
                Err(e) => Err(chain(e)),
            };
            // Rank 0 gets the failing rank's message (its own included) to print.
            checkpoint(job, mine).and(result)
        };
        if !job.stopped {
            return result; // no agreed failure (an error after the last agreement is local)
        }
        // Every rank is here. Rank 0 prints before any rank exits: mpirun ends the whole job
        // when the first rank exits with an error, and might cut rank 0 short.
        if let Err(e) = &result {
            if !e.is::<ReportedByRankZero>() {
                eprintln!("meshshot: error: {}", chain(e));
            }
        }
        job.world.barrier();
        Ok(2)
    })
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

/// Per rank, in seconds: taking its share of the scene, render (with the winners' ids) wall
/// and CPU time, wait for the slowest render, composite wall and CPU time, gather.
type Times = [f64; 7];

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
    render_stage_of(stages, scene, opts, plain, threads, stats, None)
}

/// [`render_stage`] for a scene that is already this rank's share when `pieces` is `Some`
/// (built from [`read_share`]'s mesh), else the whole scene, of which the rank draws an even
/// range of primitives.
pub fn render_stage_of(
    stages: &mut Stages,
    scene: &Scene,
    opts: &RenderOptions,
    plain: bool,
    threads: usize,
    stats: bool,
    pieces: Option<&PieceShare>,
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
        } else if pieces.is_some()
            && scene.stats.dropped_segments + scene.stats.dropped_points > 0
        {
            Err("a .pvtu/.pvtp whose lines or vertices reach behind the eye: render it in one process (or move the camera)".to_string())
        } else {
            Ok(())
        };
        checkpoint(job, mine)?;
        let view = Views { scene, pieces };
        distributed_render(&job.world, stages, view, opts, plain, threads, stats)
    })
}

/// A scene and, when it is already this rank's share, where its pieces sit.
struct Views<'a> {
    scene: &'a Scene,
    pieces: Option<&'a PieceShare>,
}

fn distributed_render(
    world: &SimpleCommunicator,
    stages: &mut Stages,
    view: Views<'_>,
    opts: &RenderOptions,
    plain: bool,
    threads: usize,
    stats: bool,
) -> anyhow::Result<Option<Framebuffer>> {
    let (rank, ranks) = (world.rank() as usize, world.size() as usize);
    let scene = view.scene;
    if ranks == 1 {
        return Ok(Some(stages.render(scene, opts, plain, threads)));
    }
    let t = Instant::now();
    let split;
    let (share, map) = match view.pieces {
        Some(p) => (&scene.device, p.id_map(scene)),
        None => {
            let (share, map) = share_of_scene(scene, rank, ranks);
            split = share;
            (&split, map)
        }
    };
    let share_time = t.elapsed();
    let t = Instant::now();
    let cpu0 = cpu_time();
    let renderer = Renderer::new(RendererConfig {
        threads,
        ..RendererConfig::default()
    })
    .unwrap_or_else(|_| Renderer::single_threaded(Simd::Auto));
    let mut fb = Framebuffer::new(0, 0);
    let mut ids = Vec::new();
    stages.fast = Some(renderer.render_with_ids(share, opts, &mut fb, &mut ids));
    let mut partial = Partial::new(fb, &ids, &map)?;
    drop(ids);
    let render = t.elapsed();
    let render_cpu = cpu_time().saturating_sub(cpu0);
    // The slowest rank's render is everyone's wait: timed apart, so that the composite's time
    // is the exchange's own.
    let t = Instant::now();
    world.barrier();
    let wait = t.elapsed();
    let factors = radix_factors(ranks, MAX_K);
    let mut transport = MpiTransport(world);
    let t = Instant::now();
    let cpu1 = cpu_time();
    let owned = composite(&mut partial, &mut transport, &factors, opts.depth_test)?;
    let composite_time = t.elapsed();
    let composite_cpu = cpu_time().saturating_sub(cpu1);
    let t = Instant::now();
    let image = gather(partial, owned, &mut transport, &factors)?;
    let gather_time = t.elapsed();
    // The stage's time as one process would see it: render, composite and gather.
    stages.render = share_time + render + wait + composite_time + gather_time;
    let times: Times = [
        share_time,
        render,
        render_cpu,
        wait,
        composite_time,
        composite_cpu,
        gather_time,
    ]
    .map(|d: Duration| d.as_secs_f64());
    let all = gather_times(world, times);
    if stats && rank == 0 {
        eprintln!("stats: ranks: {ranks} (radix-k rounds {factors:?})");
        for (r, t) in all.iter().enumerate() {
            eprintln!(
                "stats: rank {r}: share {:.1} ms, render {:.1} ms (cpu {:.1} ms), wait {:.1} ms, composite {:.1} ms (cpu {:.1} ms), gather {:.1} ms",
                t[0] * 1e3,
                t[1] * 1e3,
                t[2] * 1e3,
                t[3] * 1e3,
                t[4] * 1e3,
                t[5] * 1e3,
                t[6] * 1e3
            );
        }
    }
    Ok(image)
}

/// Every rank's times, on every rank.
fn gather_times(world: &SimpleCommunicator, mine: Times) -> Vec<Times> {
    let mut all = vec![0.0f64; 7 * world.size() as usize];
    world.all_gather_into(&mine[..], &mut all[..]);
    all.chunks_exact(7)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect()
}

/// CPU time of the process so far (every thread; zero where the clock is missing): on a
/// machine with fewer cores than ranks, the wall time of a render is mostly waiting for a core.
fn cpu_time() -> Duration {
    // SAFETY: clock_gettime fills the timespec it is given.
    let mut ts: libc::timespec = unsafe { std::mem::zeroed() };
    if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) } != 0 {
        return Duration::ZERO;
    }
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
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

/// Where a rank's pieces of a parallel summary file sit among all the pieces: per piece, its
/// first triangle, segment and point in this rank's mesh, how many, and the first one's index
/// in the whole file's mesh.
#[derive(Debug, Default)]
pub struct PieceShare {
    /// Per piece of this rank, per kind (triangles, segments, points): `(local first, count,
    /// global first)`, pieces in increasing order.
    runs: Vec<[(usize, usize, u64); 3]>,
    /// Triangles and segments of the whole file's mesh.
    totals: [u64; 2],
}

/// Under a job of several ranks, for one `.pvtu`/`.pvtp` input (and no `--contour`): this rank's
/// pieces only (piece `i` goes to rank `i % P`), appended, and two unreferenced points that make
/// the mesh's bounds and colouring range the whole file's (agreed by allreduce), so that
/// `prepare` frames it as one process frames the whole. `None` otherwise (every rank then
/// reads every input and keeps an even range of the scene's primitives).
pub fn read_share(
    inputs: &[std::path::PathBuf],
    view: &super::render::ViewArgs,
) -> anyhow::Result<Option<(meshshot_core::Mesh, PieceShare)>> {
    let [input] = inputs else { return Ok(None) };
    let summary = input
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("pvtu") || e.eq_ignore_ascii_case("pvtp"));
    // Edges follow all of a mesh's own segments in one process, which pieces read apart
    // cannot number alike: with --edges every rank reads the whole file instead.
    if !summary || view.contour.is_some() || view.edges.is_some() {
        return Ok(None);
    }
    JOB.with(|j| {
        let mut j = j.borrow_mut();
        let Some(job) = j.as_mut() else {
            return Ok(None);
        };
        let (rank, ranks) = (job.world.rank() as usize, job.world.size() as usize);
        if ranks == 1 {
            return Ok(None);
        }
        let sources = piece_sources(input);
        checkpoint(job, sources.as_ref().map(|_| ()).map_err(chain))?;
        let sources = sources?;
        if sources.len() < ranks {
            // A rank without a piece could not know the arrays to frame: every rank reads
            // the whole file instead (the same choice everywhere: the same summary).
            return Ok(None);
        }
        let read = read_my_pieces(input, &sources, rank, ranks);
        checkpoint(job, read.as_ref().map(|_| ()).map_err(chain))?;
        let mine = read?;
        let spec = view.spec(None);
        frame_globally(&job.world, mine, &spec).map(Some)
    })
}

/// What a rank read: the number of pieces, its pieces' indices and primitive counts
/// (triangles, segments, points), and its pieces appended in order.
struct MyPieces {
    n_pieces: usize,
    counts: Vec<(usize, [usize; 3])>,
    mesh: meshshot_core::Mesh,
}

/// The `Source` of every `<Piece>` of a parallel summary file, in order.
fn piece_sources(summary: &std::path::Path) -> anyhow::Result<Vec<String>> {
    let name = summary.display().to_string();
    let bytes = meshshot_core::io::read_file_bytes(summary)?;
    let doc = meshshot_core::io::vtk_xml::xml::parse(&bytes)
        .map_err(|e| anyhow::anyhow!("{name}: at byte {}: {}", e.offset, e.message))?;
    let sources: Vec<&str> = doc
        .elements
        .iter()
        .filter(|e| e.name == "Piece")
        .filter_map(|e| e.attr("Source"))
        .collect();
    if sources.is_empty() {
        bail!("{name}: a parallel summary file with no <Piece Source=...>");
    }
    Ok(sources.into_iter().map(str::to_string).collect())
}

/// This rank's pieces of `summary` (of `sources`): every fallible step of the share is here,
/// before the agreement that precedes the collective steps.
fn read_my_pieces(
    summary: &std::path::Path,
    sources: &[String],
    rank: usize,
    ranks: usize,
) -> anyhow::Result<MyPieces> {
    use anyhow::Context;
    let name = summary.display().to_string();
    let dir = summary.parent().unwrap_or(std::path::Path::new("."));
    let mut meshes = Vec::new();
    let mut counts = Vec::new();
    for (i, src) in sources
        .iter()
        .enumerate()
        .filter(|(i, _)| i % ranks == rank)
    {
        let path = dir.join(src);
        let sets = meshshot_core::io::read_datasets(&path)
            .with_context(|| format!("{name}: Piece {i} Source=\"{src}\""))?;
        let before = meshes.len();
        meshes.extend(sets.into_iter().map(meshshot_core::geometry::mesh_of));
        let piece = &meshes[before..];
        let n = |f: fn(&meshshot_core::Mesh) -> usize| piece.iter().map(f).sum::<usize>();
        counts.push((
            i,
            [
                n(|m| m.triangles.len()),
                n(|m| m.lines.len()),
                n(|m| m.vertices.len()),
            ],
        ));
    }
    let mesh = match meshes.len() {
        0 => meshshot_core::Mesh::default(),
        _ => meshshot_core::framing::combine(&meshes).map_err(super::render::with_hint)?,
    };
    Ok(MyPieces {
        n_pieces: sources.len(),
        counts,
        mesh,
    })
}

/// The colouring array one process would choose on this rank's mesh (a point array) and the
/// component it maps; `Err` when it would colour by something a share cannot frame.
fn chosen_array(
    mesh: &meshshot_core::Mesh,
    spec: &meshshot_core::framing::ViewSpec,
) -> Result<Option<(String, meshshot_core::scene::Component)>, String> {
    use meshshot_core::scene::{ArraySelector, Component};
    match (&spec.color, &spec.color_by) {
        (Some(_), _) => Ok(None),
        (None, Some(text)) => {
            let Ok(sel) = text.parse::<ArraySelector>() else {
                return Ok(None); // `prepare` reports it, on every rank alike
            };
            match mesh.point_array(&sel.name) {
                Some(_) => Ok(Some((sel.name, sel.component))),
                None if mesh.positions.is_empty() => Ok(None),
                None => Err(format!(
                    "--color-by {text:?}: under mpirun a .pvtu/.pvtp is coloured by point arrays only (no such point array in this rank's pieces)"
                )),
            }
        }
        (None, None) => Ok(mesh
            .default_scalar()
            .map(|a| (a.name.clone(), Component::Magnitude))),
    }
}

/// The rank's mesh with the whole file's bounds and colour range as two extra points, and
/// where its primitives sit in the whole file's order. Every rank runs the same collective
/// steps; a rank-specific refusal is returned after them (the next agreement reports it).
fn frame_globally(
    world: &SimpleCommunicator,
    mine: MyPieces,
    spec: &meshshot_core::framing::ViewSpec,
) -> anyhow::Result<(meshshot_core::Mesh, PieceShare)> {
    use meshshot_core::scene::Component;
    use mpi::collective::SystemOperation;
    use std::hash::{Hash, Hasher};
    let MyPieces {
        n_pieces,
        counts,
        mut mesh,
    } = mine;
    // Per piece: triangles, segments, points (each rank fills its own), summed over the ranks.
    let mut local = vec![0u64; 3 * n_pieces];
    for (i, c) in &counts {
        for k in 0..3 {
            local[3 * i + k] = c[k] as u64;
        }
    }
    let mut all = vec![0u64; 3 * n_pieces];
    world.all_reduce_into(&local[..], &mut all[..], SystemOperation::sum());
    let mut before = vec![[0u64; 3]; n_pieces + 1];
    for i in 0..n_pieces {
        for k in 0..3 {
            before[i + 1][k] = before[i][k] + all[3 * i + k];
        }
    }
    let mut share = PieceShare {
        totals: [before[n_pieces][0], before[n_pieces][1]],
        ..PieceShare::default()
    };
    let mut at = [0usize; 3];
    for (i, n) in &counts {
        share
            .runs
            .push(std::array::from_fn(|k| (at[k], n[k], before[*i][k])));
        for k in 0..3 {
            at[k] += n[k];
        }
    }
    // The whole file's bounds.
    let (lo, hi) = mesh
        .bounds()
        .unwrap_or(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
    let (mut glo, mut ghi) = ([0.0f64; 3], [0.0f64; 3]);
    world.all_reduce_into(&lo[..], &mut glo[..], SystemOperation::min());
    world.all_reduce_into(&hi[..], &mut ghi[..], SystemOperation::max());
    // The colouring array, the same on every rank that has points, and its range over all.
    let chosen = chosen_array(&mesh, spec);
    let array = chosen.clone().unwrap_or(None);
    let signature = if mesh.positions.is_empty() {
        0
    } else {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        format!("{array:?}").hash(&mut h);
        h.finish() | 1
    };
    let mut signatures = vec![0u64; world.size() as usize];
    world.all_gather_into(&signature, &mut signatures[..]);
    let range = array
        .as_ref()
        .and_then(|(n, c)| mesh.point_array(n).and_then(|a| c.range(a)))
        .unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
    let (mut rlo, mut rhi) = (0.0f64, 0.0f64);
    world.all_reduce_into(&range.0, &mut rlo, SystemOperation::min());
    world.all_reduce_into(&range.1, &mut rhi, SystemOperation::max());
    // Collective steps done: refusals now.
    if let Err(e) = chosen {
        bail!("{e}");
    }
    let mut seen = signatures.iter().filter(|&&s| s != 0);
    if let Some(first) = seen.next() {
        if seen.any(|s| s != first) {
            bail!(
                "the pieces disagree on the array to colour by (their point arrays differ): render the file in one process, or name one with --color-by"
            );
        }
    }
    if glo.iter().zip(&ghi).all(|(a, b)| a <= b) {
        let n = mesh.positions.len();
        mesh.positions.push(glo);
        mesh.positions.push(ghi);
        for a in &mut mesh.point_arrays {
            if a.tuples() != n || a.components == 0 {
                continue;
            }
            let c = a.components;
            let mut proxy = |v: f64| {
                let mut t = vec![0.0; c];
                match array.as_ref() {
                    Some((name, comp)) if *name == a.name && rlo <= rhi => match comp {
                        Component::Index(k) if *k < c => t[*k] = v,
                        Component::Index(_) => {}
                        // |v| = v for a magnitude; the value itself for one component.
                        Component::Magnitude => t[0] = v,
                    },
                    _ => {}
                }
                a.values.extend(t.iter().copied());
            };
            proxy(rlo);
            proxy(rhi);
        }
    }
    Ok((mesh, share))
}

impl PieceShare {
    /// The id map of a scene built from this rank's mesh: its surviving triangles (by
    /// `source_ids`), then its segments and points (none dropped; checked by the caller).
    fn id_map(&self, scene: &Scene) -> meshshot_core::composite::IdMap {
        use meshshot_core::composite::{IdMap, IdRun};
        let mut map = IdMap::default();
        let mut push = |local: u32, global: u64| match map.runs.last_mut() {
            Some(r)
                if r.local_first + r.len == local
                    && r.global_first + u64::from(r.len) == global =>
            {
                r.len += 1
            }
            _ => map.runs.push(IdRun {
                local_first: local,
                len: 1,
                global_first: global,
            }),
        };
        let global_of = |kind: usize, m: usize| -> u64 {
            let k = self.runs.partition_point(|r| r[kind].0 + r[kind].1 <= m);
            let (first, _, global) = self.runs[k][kind];
            global + (m - first) as u64
        };
        let mut local = 1u32;
        for &m in &scene.source_ids {
            push(local, 1 + global_of(0, m as usize));
            local += 1;
        }
        for j in 0..scene.segments.len() {
            push(local, 1 + self.totals[0] + global_of(1, j));
            local += 1;
        }
        for d in 0..scene.dots.len() {
            push(local, 1 + self.totals[0] + self.totals[1] + global_of(2, d));
            local += 1;
        }
        map
    }
}
