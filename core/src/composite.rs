//! Sort-last compositing: each rank's share of a scene and its partial image (per pixel the
//! winner's depth, global primitive id and colour) in, the one-process image out, by IceT's
//! radix-k (binary swap when every factor is 2) over an abstract [`Transport`], then a gather.
//!
//! # Why the result is the one-process image, byte for byte
//! One process keeps, at every pixel, the fragment with the largest `(z, id)` (ids number every
//! triangle, then every segment, then every point, in the scene's one order; without the depth
//! test the largest id), and the pixel's colour depends on that winner alone (pass 2 re-derives
//! its attributes from the winning primitive). That is an order-free reduction: if every rank
//! renders a disjoint subset of the primitives with the same points, attributes and options, and
//! reports its winners under their *global* ids, the winner over the ranks' winners is the
//! one-process winner, with its colour. [`wins`] is the merge rule; uncovered pixels carry id 0
//! (never depth -1 as a marker: a fragment at z = -1 passes the test).
//!
//! A rank's local ids map to global ids by [`IdMap`]; the map is increasing, so a rank's own
//! local winner is also its winner under global ids.
//!
//! # The schedule
//! `P` factors as `k_0 · k_1 · …` ([`radix_factors`]). In round `i` the ranks that differ only
//! in digit `i` (mixed radix, digit `i` of rank `r` is `(r / (k_0 ⋯ k_{i-1})) % k_i`) form a
//! group of `k_i`; they share one region of the image (a range of pixel indices, rows from the
//! bottom), split it in `k_i` parts, and member `d` receives part `d` from every other member and
//! merges it into its own. After the last round each rank owns `1/P` of the image; rank 0
//! gathers the parts ([`gather`]). Each rank sends and receives `(k_i - 1) / k_i` of its region
//! per round: about `pixels · 19 bytes` in all, over `Σ (k_i - 1)` messages.

use crate::raster::DeviceScene;
use crate::Framebuffer;
use rayon::prelude::*;

/// Bytes one pixel takes in a message: depth (f64), global id (u64), colour (3 bytes).
pub const PIXEL_BYTES: usize = 8 + 8 + 3;

/// Errors of compositing: the transport's, or a message that is not what the schedule expects.
#[derive(Debug, thiserror::Error)]
pub enum CompositeError {
    /// The transport failed.
    #[error("compositing: the transport failed: {0}")]
    Transport(String),
    /// A message from `from` has the wrong length for its region.
    #[error("compositing: rank {from} sent {got} bytes, expected {expected}")]
    BadMessage {
        /// The sender.
        from: usize,
        /// Bytes received.
        got: usize,
        /// Bytes the region needs.
        expected: usize,
    },
    /// The partial images differ in size, or a rank's buffers disagree with its size.
    #[error("compositing: {0}")]
    Mismatch(String),
}

/// Point-to-point messages between the ranks of one job (MPI, or threads in one process).
pub trait Transport {
    /// This rank, `0..ranks()`.
    fn rank(&self) -> usize;
    /// The ranks in the job.
    fn ranks(&self) -> usize;
    /// Sends each `(peer, bytes)` and receives one message from each rank of `from`, returned in
    /// the order of `from`. Must not deadlock when every rank of a group calls it at once with
    /// matching sends and receives (sends are buffered or non-blocking).
    fn exchange(
        &mut self,
        send: Vec<(usize, Vec<u8>)>,
        from: &[usize],
    ) -> Result<Vec<Vec<u8>>, CompositeError>;
}

/// Whether fragment `a = (z, id)` wins over `b` (ids are global; 0 is uncovered): with the
/// depth test the larger `(z, id)`, without it the larger id.
#[inline]
pub fn wins(depth_test: bool, a: (f64, u64), b: (f64, u64)) -> bool {
    if a.1 == 0 {
        return false;
    }
    if b.1 == 0 {
        return true;
    }
    if depth_test {
        a.0 > b.0 || (a.0 == b.0 && a.1 > b.1)
    } else {
        a.1 > b.1
    }
}

/// One run of a rank's local ids that maps onto consecutive global ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IdRun {
    /// The run's first local id (>= 1).
    pub local_first: u32,
    /// Ids in the run.
    pub len: u32,
    /// The global id of `local_first`.
    pub global_first: u64,
}

/// A rank's local primitive ids (what its renderer reports) to global ids: increasing runs,
/// in local order. Local id 0 (uncovered) is global 0.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct IdMap {
    /// The runs, ordered by `local_first`, contiguous and increasing in global id.
    pub runs: Vec<IdRun>,
}

impl IdMap {
    /// The global id of local id `local` (0 for 0, and for an id no run holds).
    #[inline]
    pub fn global(&self, local: u32) -> u64 {
        if local == 0 {
            return 0;
        }
        let k = self.runs.partition_point(|r| r.local_first <= local);
        match k.checked_sub(1).map(|k| self.runs[k]) {
            Some(r) if local - r.local_first < r.len => {
                r.global_first + u64::from(local - r.local_first)
            }
            _ => 0,
        }
    }
}

/// `[n r / P, n (r + 1) / P)`: rank `r`'s even share of `n` items.
pub fn even_range(n: usize, rank: usize, ranks: usize) -> std::ops::Range<usize> {
    let at = |r: usize| ((n as u128 * r as u128) / ranks.max(1) as u128) as usize;
    at(rank)..at(rank + 1)
}

/// Rank `rank`'s share of a whole scene: an even contiguous range of its triangles, of its
/// segments and of its points drawn, with their per-primitive colours, face shades and
/// opacities, and the points they use (copied whole, so normals, colours and shades are the
/// one-process scene's; renumbered in order of first use); and the map from the share's local
/// ids to the whole scene's ids.
pub fn share_of_scene(scene: &DeviceScene, rank: usize, ranks: usize) -> (DeviceScene, IdMap) {
    let (nt, ns, nd) = (
        scene.triangles.len(),
        scene.segments.len(),
        scene.dots.len(),
    );
    let (tr, sr, dr) = (
        even_range(nt, rank, ranks),
        even_range(ns, rank, ranks),
        even_range(nd, rank, ranks),
    );
    let opacity = scene.opacity.as_ref().map(|o| {
        let mut out = o[tr.clone()].to_vec();
        out.extend_from_slice(&o[nt + sr.start..nt + sr.end]);
        out.extend_from_slice(&o[nt + ns + dr.start..nt + ns + dr.end]);
        out
    });
    // Only the points the share draws: copying all of them cost more than rendering the share
    // (1M points of 80 bytes against a 2M-triangle torus split in two).
    let mut remap = vec![u32::MAX; scene.points.len()];
    let mut points = Vec::new();
    let mut take = |k: u32| -> u32 {
        let r = &mut remap[k as usize];
        if *r == u32::MAX {
            *r = points.len() as u32;
            points.push(scene.points[k as usize]);
        }
        *r
    };
    let triangles: Vec<[u32; 3]> = scene.triangles[tr.clone()]
        .iter()
        .map(|t| t.map(&mut take))
        .collect();
    let segments: Vec<[u32; 2]> = scene.segments[sr.clone()]
        .iter()
        .map(|s| s.map(&mut take))
        .collect();
    let dots: Vec<u32> = scene.dots[dr.clone()].iter().map(|&k| take(k)).collect();
    drop(remap);
    let share = DeviceScene {
        width: scene.width,
        height: scene.height,
        points,
        triangles,
        face_shade: scene.face_shade.as_ref().map(|f| f[tr.clone()].to_vec()),
        segments,
        dots,
        flat_color: scene.flat_color,
        cell_colors: scene
            .cell_colors
            .as_ref()
            .map(|c| crate::raster::CellColors {
                triangles: c.triangles[tr.clone()].to_vec(),
                segments: c.segments[sr.clone()].to_vec(),
                dots: c.dots[dr.clone()].to_vec(),
            }),
        shader: scene.shader,
        opacity,
    };
    let mut map = IdMap::default();
    let mut local = 1u64;
    for (range, global_base) in [(tr, 1u64), (sr, 1 + nt as u64), (dr, 1 + (nt + ns) as u64)] {
        if !range.is_empty() {
            // The fast path renders scenes of fewer than u32::MAX primitives; beyond that the
            // ids are all 0 and no run matters.
            if let (Ok(local_first), Ok(len)) = (u32::try_from(local), u32::try_from(range.len())) {
                map.runs.push(IdRun {
                    local_first,
                    len,
                    global_first: global_base + range.start as u64,
                });
            }
        }
        local += range.len() as u64;
    }
    (share, map)
}

/// A rank's partial image: per pixel (row by row from the bottom, like [`Framebuffer`]) its
/// winner's depth, global id (0: uncovered) and colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Partial {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Winner's depth per pixel (the framebuffer's).
    pub depth: Vec<f64>,
    /// Winner's global id per pixel.
    pub ids: Vec<u64>,
    /// Colour bytes, 3 per pixel.
    pub rgb: Vec<u8>,
}

impl Partial {
    /// A rank's render (`fb` and the renderer's local winner ids) under global ids.
    pub fn new(fb: Framebuffer, local_ids: &[u32], map: &IdMap) -> Result<Partial, CompositeError> {
        let n = fb.width * fb.height;
        if local_ids.len() != n || fb.depth.len() != n || fb.rgb.len() != 3 * n {
            return Err(CompositeError::Mismatch(format!(
                "a {}x{} render has {} ids, {} depths and {} colour bytes",
                fb.width,
                fb.height,
                local_ids.len(),
                fb.depth.len(),
                fb.rgb.len()
            )));
        }
        Ok(Partial {
            width: fb.width,
            height: fb.height,
            depth: fb.depth,
            ids: local_ids.iter().map(|&l| map.global(l)).collect(),
            rgb: fb.rgb,
        })
    }

    /// A `width` x `height` picture no fragment covers: `background` everywhere, depth -1,
    /// id 0 (what merging starts from).
    pub fn empty(width: usize, height: usize, background: [u8; 3]) -> Partial {
        Partial {
            width,
            height,
            depth: vec![-1.0; width * height],
            ids: vec![0; width * height],
            rgb: background.repeat(width * height),
        }
    }

    /// Merges in a render of the same size held in memory (`fb`, its winners' local ids
    /// `local`, 0 where uncovered) by [`wins`], each local id taken to its global id by
    /// `global`; rows in parallel. For the chunks of one process ([`crate::chunked`]).
    pub fn absorb(
        &mut self,
        fb: &Framebuffer,
        local: &[u32],
        global: impl Fn(u32) -> u64 + Sync,
        depth_test: bool,
    ) {
        let w = self.width.max(1);
        self.rgb
            .par_chunks_mut(3 * w)
            .zip(self.depth.par_chunks_mut(w))
            .zip(self.ids.par_chunks_mut(w))
            .enumerate()
            .for_each(|(row, ((rgb, depth), ids))| {
                for c in 0..depth.len() {
                    let i = row * w + c;
                    if local[i] == 0 {
                        continue;
                    }
                    let (z, id) = (fb.depth[i], global(local[i]));
                    if wins(depth_test, (z, id), (depth[c], ids[c])) {
                        depth[c] = z;
                        ids[c] = id;
                        rgb[3 * c..3 * c + 3].copy_from_slice(&fb.rgb[3 * i..3 * i + 3]);
                    }
                }
            });
    }

    /// The merged picture's colour and depth.
    pub fn into_framebuffer(self) -> Framebuffer {
        Framebuffer {
            width: self.width,
            height: self.height,
            rgb: self.rgb,
            depth: self.depth,
        }
    }

    fn encode(&self, range: std::ops::Range<usize>) -> Vec<u8> {
        let mut out = Vec::with_capacity(range.len() * PIXEL_BYTES);
        for i in range {
            out.extend_from_slice(&self.depth[i].to_le_bytes());
            out.extend_from_slice(&self.ids[i].to_le_bytes());
            out.extend_from_slice(&self.rgb[3 * i..3 * i + 3]);
        }
        out
    }

    /// Merges a message holding pixels `range` into them, by [`wins`].
    fn merge(
        &mut self,
        range: std::ops::Range<usize>,
        msg: &[u8],
        from: usize,
        depth_test: bool,
    ) -> Result<(), CompositeError> {
        let expected = range.len() * PIXEL_BYTES;
        if msg.len() != expected {
            return Err(CompositeError::BadMessage {
                from,
                got: msg.len(),
                expected,
            });
        }
        for (i, px) in range.zip(msg.chunks_exact(PIXEL_BYTES)) {
            let z = f64::from_le_bytes(px[0..8].try_into().expect("8 bytes"));
            let id = u64::from_le_bytes(px[8..16].try_into().expect("8 bytes"));
            if wins(depth_test, (z, id), (self.depth[i], self.ids[i])) {
                self.depth[i] = z;
                self.ids[i] = id;
                self.rgb[3 * i..3 * i + 3].copy_from_slice(&px[16..19]);
            }
        }
        Ok(())
    }
}

/// `P` as the group sizes of radix-k's rounds: its prime factors, smallest first, multiplied
/// together while the product stays at most `max_k` (`max_k <= 2`: binary swap for powers of
/// two, one factor per prime otherwise). `P = 1` has no round.
pub fn radix_factors(ranks: usize, max_k: usize) -> Vec<usize> {
    let mut primes = Vec::new();
    let mut n = ranks.max(1);
    let mut f = 2;
    while f * f <= n {
        while n.is_multiple_of(f) {
            primes.push(f);
            n /= f;
        }
        f += 1;
    }
    if n > 1 {
        primes.push(n);
    }
    let mut out: Vec<usize> = Vec::new();
    for p in primes {
        match out.last_mut() {
            Some(k) if *k * p <= max_k => *k *= p,
            _ => out.push(p),
        }
    }
    out
}

/// Part `j` of `k` of `range`.
fn part(range: &std::ops::Range<usize>, j: usize, k: usize) -> std::ops::Range<usize> {
    let len = range.len();
    range.start + len * j / k..range.start + len * (j + 1) / k
}

/// Radix-k over `factors` (their product must be the transport's ranks): returns the pixel
/// range this rank owns at the end, composited over every rank, in `partial`.
pub fn composite(
    partial: &mut Partial,
    transport: &mut impl Transport,
    factors: &[usize],
    depth_test: bool,
) -> Result<std::ops::Range<usize>, CompositeError> {
    let (rank, ranks) = (transport.rank(), transport.ranks());
    if factors.iter().product::<usize>() != ranks.max(1) {
        return Err(CompositeError::Mismatch(format!(
            "the factors {factors:?} do not multiply to {ranks} ranks"
        )));
    }
    let mut region = 0..partial.width * partial.height;
    let mut stride = 1;
    for &k in factors {
        let digit = (rank / stride) % k;
        let base = rank - digit * stride;
        let members: Vec<usize> = (0..k).map(|j| base + j * stride).collect();
        let send = (0..k)
            .filter(|&j| j != digit)
            .map(|j| (members[j], partial.encode(part(&region, j, k))))
            .collect();
        let from: Vec<usize> = (0..k).filter(|&j| j != digit).map(|j| members[j]).collect();
        let mine = part(&region, digit, k);
        let got = transport.exchange(send, &from)?;
        for (msg, &peer) in got.iter().zip(&from) {
            partial.merge(mine.clone(), msg, peer, depth_test)?;
        }
        region = mine;
        stride *= k;
    }
    Ok(region)
}

/// Rank 0 collects every rank's composited range (from [`composite`]) into the whole image
/// (`Some` on rank 0, `None` elsewhere).
pub fn gather(
    partial: Partial,
    owned: std::ops::Range<usize>,
    transport: &mut impl Transport,
    factors: &[usize],
) -> Result<Option<Framebuffer>, CompositeError> {
    let (rank, ranks) = (transport.rank(), transport.ranks());
    if rank != 0 {
        let msg = partial.encode(owned);
        transport.exchange(vec![(0, msg)], &[])?;
        return Ok(None);
    }
    let mut whole = partial;
    let from: Vec<usize> = (1..ranks).collect();
    let got = transport.exchange(Vec::new(), &from)?;
    let n = whole.width * whole.height;
    for (msg, &peer) in got.iter().zip(&from) {
        let range = final_range(n, peer, factors);
        let expected = range.len() * PIXEL_BYTES;
        if msg.len() != expected {
            return Err(CompositeError::BadMessage {
                from: peer,
                got: msg.len(),
                expected,
            });
        }
        for (i, px) in range.zip(msg.chunks_exact(PIXEL_BYTES)) {
            whole.depth[i] = f64::from_le_bytes(px[0..8].try_into().expect("8 bytes"));
            whole.rgb[3 * i..3 * i + 3].copy_from_slice(&px[16..19]);
        }
    }
    Ok(Some(Framebuffer {
        width: whole.width,
        height: whole.height,
        rgb: whole.rgb,
        depth: whole.depth,
    }))
}

/// The pixel range rank `rank` owns after [`composite`] over `factors` on `n` pixels.
pub fn final_range(n: usize, rank: usize, factors: &[usize]) -> std::ops::Range<usize> {
    let mut region = 0..n;
    let mut stride = 1;
    for &k in factors {
        region = part(&region, (rank / stride) % k, k);
        stride *= k;
    }
    region
}

/// In-process ranks on threads, for tests and for simulating a job: every rank's transport,
/// joined by channels.
pub struct LocalTransport {
    rank: usize,
    senders: Vec<std::sync::mpsc::Sender<(usize, Vec<u8>)>>,
    inbox: std::sync::mpsc::Receiver<(usize, Vec<u8>)>,
    /// Messages that came before they were asked for, by sender.
    early: Vec<std::collections::VecDeque<Vec<u8>>>,
}

impl LocalTransport {
    /// The transports of `ranks` ranks, rank `r` at index `r`.
    pub fn job(ranks: usize) -> Vec<LocalTransport> {
        let (senders, inboxes): (Vec<_>, Vec<_>) =
            (0..ranks).map(|_| std::sync::mpsc::channel()).unzip();
        inboxes
            .into_iter()
            .enumerate()
            .map(|(rank, inbox)| LocalTransport {
                rank,
                senders: senders.clone(),
                inbox,
                early: vec![std::collections::VecDeque::new(); ranks],
            })
            .collect()
    }
}

impl Transport for LocalTransport {
    fn rank(&self) -> usize {
        self.rank
    }

    fn ranks(&self) -> usize {
        self.senders.len()
    }

    fn exchange(
        &mut self,
        send: Vec<(usize, Vec<u8>)>,
        from: &[usize],
    ) -> Result<Vec<Vec<u8>>, CompositeError> {
        for (peer, bytes) in send {
            self.senders
                .get(peer)
                .ok_or_else(|| CompositeError::Transport(format!("no rank {peer}")))?
                .send((self.rank, bytes))
                .map_err(|_| CompositeError::Transport(format!("rank {peer} is gone")))?;
        }
        let mut out = Vec::with_capacity(from.len());
        for &peer in from {
            let early = self
                .early
                .get_mut(peer)
                .ok_or_else(|| CompositeError::Transport(format!("no rank {peer}")))?;
            if let Some(msg) = early.pop_front() {
                out.push(msg);
                continue;
            }
            loop {
                // A rank that died (a panicking test thread) never sends: time out, not hang.
                let (src, msg) = self
                    .inbox
                    .recv_timeout(std::time::Duration::from_secs(60))
                    .map_err(|e| {
                        CompositeError::Transport(format!("rank {peer} sent nothing: {e}"))
                    })?;
                if src == peer {
                    out.push(msg);
                    break;
                }
                self.early[src].push_back(msg);
            }
        }
        Ok(out)
    }
}
