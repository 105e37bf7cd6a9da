//! The fast path: a [`DeviceScene`] and [`RenderOptions`] in, the plain path's [`Framebuffer`]
//! (the same colour bytes and depth bits) out, from bands of rows rendered in parallel,
//! visibility first and one shade per covered pixel, by a [`Renderer`] that owns its thread
//! pool, its memory and its choice of SIMD code ([`Renderer::render_rgb`]: the colour alone,
//! each band's depth kept in its worker's cache).
//!
//! # The stages
//! - **Points** (parallel, `front.rs`): every point reduced to x, y, z and the integer bounds of
//!   its rows and columns (`FrontPt`); a point with a non-finite value, a huge coordinate or a y
//!   within 1e-5 of an integer is marked so that its triangles take the exact path.
//! - **Front end** (parallel over chunks of triangles, `front.rs`): the row range `ceil441(y_lo)
//!   ..= floor441(y_hi)` and a column range that holds every span come from integer min/max of
//!   the corners' bounds, so most empty triangles cost no division. The others are sorted by y
//!   with `sort_by_y`'s swaps and, when at most `SMALL_ROWS` rows tall, scan-converted right
//!   there with the plain path's formulas (the same `t`s, the same edge choice,
//!   `clipped_range`) into records holding x and z only: a `Frag` for a one-column span (its z
//!   computed), a `Span` otherwise. Taller triangles go as a `BigTri` to every band they cross.
//!   Triangles with a marked corner are read through [`DeviceScene::triangle`] and checked like
//!   the plain path checks them.
//! - **Pass 1** (parallel over bands, dynamically scheduled, `bands.rs`): every record's
//!   fragments get the plain path's z and are depth-tested into the band's depth buffer,
//!   keeping the id of the winning triangle.
//! - **Pass 2** (the same band, right after, while its buffers are in cache): every covered
//!   pixel re-derives its winning fragment's attributes exactly as the plain path does
//!   (`row_intercepts` on the winner, then `a + t (b - a)` with the same `t`), for the slots the
//!   shader reads, and calls the scene's one shading function, [`crate::raster::PixelShader::color_of`].
//!   Neighbouring pixels of a row won by the same triangle share the row's two ends. With AVX2
//!   and Phong shading, pixels go 4 to a batch (a run's next pixels fill the free lanes, so
//!   one-pixel runs share a batch too): `t`, the slots and Phong's terms 4 lanes wide
//!   ([`crate::shade::PhongLanes`]), the lanes the power's bracket cannot decide by the scalar
//!   [`crate::shade::phong_pixel`].
//!
//! # Why the order of fragments does not matter
//! With the depth test, the plain path keeps a fragment when `z >= zbuf`, so the depth buffer is
//! the running maximum and the final pixel is the *last* fragment whose z equals the maximum
//! (fragments with NaN z or z below -1 never pass). That is the largest `(z, triangle index)`
//! in lexicographic order, an order-free reduction: a fragment wins over the stored one when
//! `z > zbuf || (z == zbuf && id > idbuf)`. Without the depth test the largest index wins. So
//! a band may apply its records in any order (it applies them chunk by chunk, kind by kind).
//!
//! # Exactness of the shortcuts
//! Every value that decides a pixel is computed by the plain path's expression in `f64`, in its
//! order; vector lanes (AVX2, chosen when the renderer is made, or the compiler's) do the same
//! IEEE operations per lane, and `ceil`/`floor` compile to `roundsd`/`roundpd`. The integer
//! column cull is conservative: with every row inside the triangle's y range, each intercept
//! lies within the corners' x range up to a few ulps, covered by `MARGIN`.
//! `tests/fast_path.rs` renders random scenes on both paths, at several thread counts and band
//! heights, with the AVX2 and the portable code.
//!
//! # What a renderer keeps between frames
//! Nothing lives in the process: a [`Renderer`] holds the front end's point array and record
//! lists (page faults on fresh memory cost about 2 µs per 4 KB page on the machines measured,
//! more than filling the lists; at most 512 MB of lists are kept), each worker's band scratch
//! (one band's ids, runs, spans and, without a caller's depth buffer, depth), and its rayon
//! pool; [`FastStats::minor_faults`] shows what is
//! left. Dropping it (or [`Renderer::release_memory`]) frees them. The
//! framebuffer is the caller's: [`Renderer::render`] reuses the one it is given.

mod bands;
mod blend;
mod front;
mod kernels;

use std::mem::MaybeUninit;
use std::time::{Duration, Instant};

use bands::{band_phase, BandJob, BandStats, PixelWriter, RgbWriter, ScratchPool, ShadeWriter};
use front::{front_end, FrontPools};

use super::{DeviceScene, RenderOptions};
use crate::Framebuffer;

/// Which code the hot loops run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Simd {
    /// The AVX2-compiled copies when the CPU has AVX2 (checked once, when the renderer is
    /// made), the portable code otherwise.
    #[default]
    Auto,
    /// The portable code, always (what runs without AVX2; for tests and comparisons). The bytes
    /// are the same either way.
    Portable,
}

crate::named::named_enum!(Simd, "SIMD choice", {
    Auto => "auto",
    Portable => "portable",
});

/// The code a renderer resolved [`Simd`] to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    /// The CPU has AVX2 (checked by [`Isa::resolve`]: the only place this is made).
    Avx2,
    Portable,
}

impl Isa {
    fn resolve(simd: Simd) -> Isa {
        match simd {
            Simd::Portable => Isa::Portable,
            Simd::Auto => {
                #[cfg(target_arch = "x86_64")]
                {
                    if std::arch::is_x86_feature_detected!("avx2") {
                        return Isa::Avx2;
                    }
                }
                Isa::Portable
            }
        }
    }
}

/// How a [`Renderer`] splits the work and which code it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RendererConfig {
    /// Worker threads: 0 = the rayon pool current at each render (the global one, all cores,
    /// unless called inside `install`), 1 = the calling thread only, n = a pool of n threads
    /// the renderer starts and owns.
    pub threads: usize,
    /// Rows per band; 0 = chosen from the image size (32 rows).
    pub band_height: usize,
    /// AVX2 or portable code.
    pub simd: Simd,
}

/// A renderer that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RendererError {
    /// The thread pool did not start.
    #[error("cannot start the renderer's {threads} worker threads: {source}")]
    ThreadPool {
        /// The threads asked for.
        threads: usize,
        /// Rayon's reason.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
}

/// What one fast render did and where its time went.
///
/// `setup` and `total` are wall-clock; `raster` and `shade` are summed over the workers (busy
/// time), since every band runs pass 1 and pass 2 back to back while its buffers are in cache;
/// `bands` is the wall-clock of that band phase.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FastStats {
    /// Front end: triangle setup, culling, scan conversion of small triangles, binning.
    pub setup: Duration,
    /// Pass 1: fragments' z and the depth test (summed over workers).
    pub raster: Duration,
    /// Pass 2: attributes of the winning fragment and the shading function (summed over workers).
    pub shade: Duration,
    /// Wall-clock of the band phase (pass 1 and pass 2 of every band).
    pub bands: Duration,
    /// The whole call, the framebuffer's allocation included.
    pub total: Duration,
    /// Workers used.
    pub threads: usize,
    /// Rows per band used.
    pub band_height: usize,
    /// `scene.triangles.len()`.
    pub triangles_input: usize,
    /// Triangles that produced no fragment: non-finite, degenerate (no height), off-screen, or
    /// covering no pixel centre.
    pub triangles_culled: usize,
    /// Of the culled, those skipped for a non-finite coordinate or attribute.
    pub triangles_nonfinite: usize,
    /// Triangles that produced at least one fragment.
    pub triangles_rasterized: usize,
    /// Segments that produced at least one fragment.
    pub segments_drawn: usize,
    /// Points that produced at least one fragment.
    pub points_drawn: usize,
    /// Fragments generated and depth-tested, of every primitive (the plain path's number of
    /// fragments).
    pub fragments_tested: u64,
    /// Minor page faults of the process during the call (`getrusage`'s `ru_minflt`; 0 where
    /// that is not available): mostly first touches of fresh memory, about 2 µs each. Counts
    /// the faults of every thread of the process, the caller's other work included.
    pub minor_faults: u64,
    /// Fragments that are visible in the final image (covered pixels). The plain path may write
    /// more than these (a pixel can be overwritten); which of those writes happen depends on the
    /// order, the final winners do not.
    pub fragments_kept: u64,
}

/// Where the work runs: the calling thread, the current rayon pool, or the renderer's own.
enum Exec {
    /// One thread: the caller's, no rayon at all (also safe inside another pool's worker).
    Seq,
    /// The rayon pool current at the call (the global one unless called inside `install`).
    Current,
    /// A pool the renderer started.
    Pool(rayon::ThreadPool),
}

impl Exec {
    fn threads(&self) -> usize {
        match self {
            Exec::Seq => 1,
            Exec::Current => rayon::current_num_threads(),
            Exec::Pool(p) => p.current_num_threads(),
        }
    }

    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match self {
            Exec::Pool(p) => p.install(f),
            _ => f(),
        }
    }

    fn is_seq(&self) -> bool {
        matches!(self, Exec::Seq)
    }
}

/// The fast rasterizer as an owned context: its thread pool, its memory pools and its SIMD
/// choice, kept from one frame to the next and freed when it is dropped. One renderer may
/// serve several threads at once (`&self`; each render takes what it needs from the pools).
///
/// Every render gives the bytes of [`crate::raster::plain::render_plain`], whatever the
/// configuration.
///
/// ```
/// use meshshot_core::render::{render_plain, Renderer, RendererConfig, RenderOptions};
/// use meshshot_core::scene::{build_scene, ColorSource, Projection, SceneOptions};
/// use meshshot_core::{Framebuffer, Mesh};
///
/// // One triangle in pixel coordinates on a 64x48 image.
/// let mesh = Mesh {
///     positions: vec![[4.0, 4.0, 0.0], [60.0, 10.0, 0.0], [20.0, 44.0, 0.0]].into(),
///     triangles: vec![[0, 1, 2]],
///     ..Mesh::default()
/// };
/// let scene = build_scene(&mesh, &SceneOptions {
///     width: 64,
///     height: 48,
///     projection: Projection::Identity,
///     colors: ColorSource::Constant([1.0, 0.5, 0.25]),
///     ..SceneOptions::course_1d()
/// })?;
/// let opts = RenderOptions::default();
///
/// let renderer = Renderer::new(RendererConfig { threads: 2, ..RendererConfig::default() })?;
/// let mut fb = Framebuffer::new(0, 0); // resized by the render, reused by the next one
/// let stats = renderer.render(&scene, &opts, &mut fb);
/// assert_eq!(stats.triangles_rasterized, 1);
/// assert_eq!(fb, render_plain(&scene, &opts));
/// assert_eq!(fb.get(20, 20), [255, 128, 64]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Renderer {
    config: RendererConfig,
    exec: Exec,
    isa: Isa,
    front: FrontPools,
    scratch: ScratchPool,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("config", &self.config)
            .field("threads", &self.threads())
            .field("avx2", &self.uses_avx2())
            .finish_non_exhaustive()
    }
}

impl Default for Renderer {
    /// The current rayon pool's threads, automatic band height and SIMD choice.
    fn default() -> Self {
        Renderer::with_exec(RendererConfig::default(), Exec::Current)
    }
}

impl Renderer {
    /// A renderer for `config`; starts its thread pool when `config.threads > 1`.
    pub fn new(config: RendererConfig) -> Result<Renderer, RendererError> {
        let exec = match config.threads {
            0 => Exec::Current,
            1 => Exec::Seq,
            threads => Exec::Pool(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("meshshot-render-{i}"))
                    .build()
                    .map_err(|source| RendererError::ThreadPool { threads, source })?,
            ),
        };
        Ok(Renderer::with_exec(config, exec))
    }

    /// A renderer on the calling thread only (it cannot fail: it starts no thread).
    pub fn single_threaded(simd: Simd) -> Renderer {
        let config = RendererConfig {
            threads: 1,
            band_height: 0,
            simd,
        };
        Renderer::with_exec(config, Exec::Seq)
    }

    fn with_exec(config: RendererConfig, exec: Exec) -> Renderer {
        Renderer {
            config,
            exec,
            isa: Isa::resolve(config.simd),
            front: FrontPools::default(),
            scratch: ScratchPool::default(),
        }
    }

    /// The configuration it was made with.
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The workers a render called now would use.
    pub fn threads(&self) -> usize {
        self.exec.threads()
    }

    /// Whether it runs the AVX2-compiled code.
    pub fn uses_avx2(&self) -> bool {
        self.isa == Isa::Avx2
    }

    /// Frees the memory kept between frames (the next render allocates afresh).
    pub fn release_memory(&self) {
        self.front.clear();
        self.scratch.clear();
    }

    /// Renders `scene` into `fb`, which is resized to the scene and fully overwritten; its
    /// memory is reused (for frame sequences: a fresh 4000x4000 framebuffer costs about 50 ms
    /// of page faults on the machines measured, whatever the thread count). Byte-identical to
    /// the plain path; returns where the time went and what was culled.
    pub fn render(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        fb: &mut Framebuffer,
    ) -> FastStats {
        if super::blend::is_blended(scene) {
            return self.render_blended(scene, opts, fb);
        }
        let t0 = Instant::now();
        if scene.primitives() >= u32::MAX as usize {
            // Ids are `u32`: a scene of more than 4 billion primitives renders on the plain path.
            *fb = super::plain::render_plain(scene, opts);
            return FastStats {
                total: t0.elapsed(),
                ..FastStats::default()
            };
        }
        self.render_framebuffer(scene, opts, t0, fb, None)
    }

    /// [`Renderer::render`], also filling `ids` (resized to `width * height`, row by row like
    /// the framebuffer) with each pixel's winning primitive id in the scene's one order
    /// (triangle `i` is `i + 1`, then segments, then points; 0: uncovered): the visibility key
    /// `(z, id)` that sort-last compositing ([`crate::composite`]) merges across ranks. The
    /// framebuffer's bytes are [`Renderer::render`]'s. A scene of 4 billion primitives or more
    /// (whose ids do not fit) renders on the plain path and gets every id 0.
    pub fn render_with_ids(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        fb: &mut Framebuffer,
        ids: &mut Vec<u32>,
    ) -> FastStats {
        let t0 = Instant::now();
        if scene.primitives() >= u32::MAX as usize {
            ids.clear();
            ids.resize(scene.width * scene.height, 0);
            return self.render(scene, opts, fb);
        }
        self.render_framebuffer(scene, opts, t0, fb, Some(ids))
    }

    /// The fast path of the blending rule of [`crate::raster::blend`] (what
    /// [`Renderer::render`] runs when some opacity is below 1), here for any scene, an opaque
    /// one included: the bytes of [`crate::raster::blend::render_blended`], from bands blended
    /// in parallel (see `fast/blend.rs`).
    pub fn render_blended(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        fb: &mut Framebuffer,
    ) -> FastStats {
        blend::render_blended(self, scene, opts, fb, blend::BAND_FRAGMENT_LIMIT)
    }

    /// The colour bytes of [`Renderer::render`] alone, into `rgb` (resized to `3 * width *
    /// height` and fully overwritten, its memory reused; row 0 at the bottom, as
    /// [`Framebuffer::rgb`]): no depth buffer is written, each band's depth stays in its
    /// worker's cache (a 4000x4000 depth buffer is 128 MB). For frames whose depth nobody reads
    /// (movies).
    pub fn render_rgb(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        rgb: &mut Vec<u8>,
    ) -> FastStats {
        if super::blend::is_blended(scene) {
            // The blending rule writes a whole framebuffer (its bands are not depth-local).
            let mut fb = Framebuffer::new(0, 0);
            let stats = self.render_blended(scene, opts, &mut fb);
            *rgb = fb.rgb;
            return stats;
        }
        let t0 = Instant::now();
        if scene.primitives() >= u32::MAX as usize {
            let fb = super::plain::render_plain(scene, opts);
            *rgb = fb.rgb;
            return FastStats {
                total: t0.elapsed(),
                ..FastStats::default()
            };
        }
        let write = RgbWriter::new(scene.shader, opts.background);
        let planes = Planes {
            color: rgb,
            per_px: 3,
            depth: None,
            ids: None,
        };
        self.fill(scene, opts, t0, write, planes)
    }

    /// [`Renderer::render`] into a new framebuffer.
    pub fn render_new(&self, scene: &DeviceScene, opts: &RenderOptions) -> Framebuffer {
        let mut fb = Framebuffer::new(0, 0);
        self.render(scene, opts, &mut fb);
        fb
    }

    /// The fast path's [`crate::raster::plain::render_shade_map`]: the total shade of the
    /// visible fragment at every pixel (NaN where nothing is drawn), identical to the plain
    /// path's.
    pub fn render_shade_map(&self, scene: &DeviceScene, opts: &RenderOptions) -> Vec<f32> {
        if scene.primitives() >= u32::MAX as usize {
            return super::plain::render_shade_map(scene, opts);
        }
        let mut shade: Vec<f32> = Vec::new();
        let write = ShadeWriter {
            shader: scene.shader,
        };
        // The depth is scratch here: band-local.
        let planes = Planes {
            color: &mut shade,
            per_px: 1,
            depth: None,
            ids: None,
        };
        self.fill(scene, opts, Instant::now(), write, planes);
        shade
    }

    /// [`Renderer::render`]'s opaque fast path into `fb` (and `ids`, when given), from `t0`.
    fn render_framebuffer(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        t0: Instant,
        fb: &mut Framebuffer,
        ids: Option<&mut Vec<u32>>,
    ) -> FastStats {
        let write = RgbWriter::new(scene.shader, opts.background);
        let planes = Planes {
            color: &mut fb.rgb,
            per_px: 3,
            depth: Some(&mut fb.depth),
            ids,
        };
        let stats = self.fill(scene, opts, t0, write, planes);
        fb.width = scene.width;
        fb.height = scene.height;
        stats
    }

    /// Runs the front end and the band phase ([`Renderer::run`]) into `planes`, each emptied
    /// and given the image's length, its memory reused. Not zeroed first: every band writes
    /// each of its values exactly once (no memset, and the first touch of fresh pages happens
    /// in parallel, in the bands). `write` writes the colour values; the ids are copied beside.
    fn fill<C: Send, W>(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        t0: Instant,
        write: W,
        planes: Planes<'_, C>,
    ) -> FastStats
    where
        W: for<'a> PixelWriter<&'a mut [MaybeUninit<C>]> + Send,
    {
        let Planes {
            color,
            per_px,
            mut depth,
            mut ids,
        } = planes;
        let px = scene.width * scene.height;
        let n = per_px * px;
        color.clear();
        color.reserve(n);
        if let Some(d) = depth.as_deref_mut() {
            d.clear();
            d.reserve(px);
        }
        if let Some(v) = ids.as_deref_mut() {
            v.clear();
            v.reserve(px);
        }
        let stats = self.run(scene, opts, t0, WithIds(write), |geo| {
            let band_px = geo.band_px().max(1);
            let colors = color.spare_capacity_mut()[..n].chunks_mut(per_px * band_px);
            let outs: Vec<BandOut<'_, C>> = match ids.as_deref_mut() {
                Some(v) => colors
                    .zip(v.spare_capacity_mut()[..px].chunks_mut(band_px).map(Some))
                    .collect(),
                None => colors.map(|c| (c, None)).collect(),
            };
            let depth = depth
                .as_deref_mut()
                .map(|d| &mut d.spare_capacity_mut()[..px]);
            (depth, outs)
        });
        // SAFETY: `run` returned, so the band phase wrote the first `n` colour values and,
        // when given, the first `px` depths and ids: each band's pass 2 writes every one of
        // its pixels, its pass 1 fills its depth, and `WithIds::winners` copies its ids (the
        // bands' pieces cover the image). On a panic we never get here.
        unsafe {
            color.set_len(n);
            if let Some(d) = depth {
                d.set_len(px);
            }
            if let Some(v) = ids {
                v.set_len(px);
            }
        }
        stats
    }

    /// Runs the front end, then the band phase into the buffers `buffers` splits out (every
    /// band's depth, one after the other, or `None` for band-local depth, and one output per
    /// band), in the renderer's pool.
    fn run<'b, O: Send, W: PixelWriter<O> + Send>(
        &self,
        scene: &DeviceScene,
        opts: &RenderOptions,
        t0: Instant,
        write: W,
        buffers: impl FnOnce(Geometry) -> (Option<&'b mut [MaybeUninit<f64>]>, Vec<O>) + Send,
    ) -> FastStats {
        let faults0 = minor_faults();
        let band_height = if self.config.band_height == 0 {
            auto_band_height(scene.height)
        } else {
            self.config.band_height.min(scene.height.max(1))
        };
        let geo = Geometry {
            width: scene.width,
            height: scene.height,
            band_height,
            bands: scene.height.div_ceil(band_height),
        };
        let mut st = self.exec.install(|| {
            let mut st = FastStats {
                threads: self.exec.threads(),
                band_height,
                triangles_input: scene.triangles.len(),
                ..FastStats::default()
            };
            let bins = front_end(&self.exec, self.isa, &self.front, scene, opts, geo);
            st.setup = t0.elapsed();
            for b in &bins {
                st.triangles_nonfinite += b.nonfinite;
                st.triangles_rasterized += b.rasterized;
                st.segments_drawn += b.segments;
                st.points_drawn += b.dots;
                st.fragments_tested += b.fragments;
            }
            st.triangles_culled = st.triangles_input - st.triangles_rasterized;
            let tb = Instant::now();
            let (depth, outs) = buffers(geo);
            let job = BandJob {
                scene,
                geo,
                bins: &bins,
                depth_test: opts.depth_test,
                write,
            };
            let b: BandStats = band_phase(&self.exec, self.isa, &self.scratch, &job, depth, outs);
            st.raster += b.raster;
            st.shade += b.shade;
            st.fragments_tested += b.fragments;
            st.fragments_kept += b.kept;
            st.bands = tb.elapsed();
            self.front.give_back_bins(bins);
            st
        });
        st.total = t0.elapsed();
        st.minor_faults = minor_faults().saturating_sub(faults0);
        st
    }
}

/// The whole-image buffers one render fills in place: `color` (`per_px` values a pixel: the 3
/// colour bytes, or one shade) and, when given, every pixel's depth and winning id.
struct Planes<'v, C> {
    color: &'v mut Vec<C>,
    per_px: usize,
    depth: Option<&'v mut Vec<f64>>,
    ids: Option<&'v mut Vec<u32>>,
}

/// One band's pieces of the colour and, when kept, the ids of [`Planes`] (the depth goes to
/// the band phase whole).
type BandOut<'a, C> = (&'a mut [MaybeUninit<C>], Option<&'a mut [MaybeUninit<u32>]>);

/// The colour writer `W` on a [`BandOut`]: its colour values, and the band's winning ids
/// copied beside them when they are kept.
struct WithIds<W>(W);

impl<'a, C, W: PixelWriter<&'a mut [MaybeUninit<C>]>> PixelWriter<BandOut<'a, C>> for WithIds<W> {
    #[inline(always)]
    fn write(&self, out: &mut BandOut<'a, C>, i: usize, attrs: Option<&super::Attrs>) {
        self.0.write(&mut out.0, i, attrs);
    }

    #[inline(always)]
    fn write_unlit(&self, out: &mut BandOut<'a, C>, i: usize, attrs: &super::Attrs) {
        self.0.write_unlit(&mut out.0, i, attrs);
    }

    #[inline(always)]
    fn background(&self, out: &mut BandOut<'a, C>, i: usize, n: usize) {
        self.0.background(&mut out.0, i, n);
    }

    #[inline(always)]
    fn phong_lanes(&self) -> Option<&crate::shade::PhongLanes> {
        self.0.phong_lanes()
    }

    #[inline(always)]
    fn write_rgb(&self, out: &mut BandOut<'a, C>, i: usize, c: [u8; 3]) {
        self.0.write_rgb(&mut out.0, i, c);
    }

    #[inline(always)]
    fn lanes(&self) -> Option<bands::ColourLanes<'_>> {
        self.0.lanes()
    }

    #[inline(always)]
    fn write_rgb4(&self, out: &mut BandOut<'a, C>, i: usize, c: &[[u8; 3]; 4]) {
        self.0.write_rgb4(&mut out.0, i, c);
    }

    #[inline(always)]
    fn winners(&self, out: &mut BandOut<'a, C>, ids: &[u32]) {
        if let Some(kept) = out.1.as_deref_mut() {
            for (o, &id) in kept.iter_mut().zip(ids) {
                o.write(id);
            }
        }
    }
}

/// The process's minor page faults so far (0 where `getrusage` is not available).
fn minor_faults() -> u64 {
    #[cfg(unix)]
    {
        // SAFETY: `getrusage` fills the zeroed struct it is given and reads nothing else.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } == 0 {
            return u64::try_from(usage.ru_minflt).unwrap_or(0);
        }
    }
    0
}

/// The image split into bands.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    width: usize,
    height: usize,
    band_height: usize,
    bands: usize,
}

impl Geometry {
    fn band_px(&self) -> usize {
        self.band_height * self.width
    }
}

/// Band height when not given: 32 rows. Measured on 1000x1000 and 4000x4000 with 2 threads,
/// 16 to 64 are within noise of each other; 8 costs the front end more lists, and much more
/// than 64 leaves too few bands (31 here) to balance the torus's uneven rows across workers.
/// A band's depth, ids and colour (12 + 3 bytes a pixel) stay in the L2 cache up to ~4000
/// columns.
fn auto_band_height(height: usize) -> usize {
    32.min(height.max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renderer_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Renderer>();
    }

    #[test]
    fn portable_is_portable() {
        assert!(!Renderer::single_threaded(Simd::Portable).uses_avx2());
        assert_eq!(Renderer::single_threaded(Simd::Auto).threads(), 1);
    }
}
