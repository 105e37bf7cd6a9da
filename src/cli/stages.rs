//! Timed rendering for the CLI: a scene and the path in (or a render drawn in chunks), the
//! framebuffer and a `--stats` line (time per stage, triangles culled, fragments tested and
//! kept) out.

use meshshot_core::chunked::{ChunkLimits, ChunkedRender};
use meshshot_core::io::atomic::write_atomic;
use meshshot_core::io::image::{
    encode_png_rows, encode_pnm, ImageFormat, PngCompression, PngRows, RgbImage, RowOrder,
};
use meshshot_core::render::{render_plain, renderer_for, FastStats, RenderOptions};
use meshshot_core::scene::{Scene, SceneStats};
use meshshot_core::Framebuffer;
use std::path::Path;
use std::time::{Duration, Instant};

/// Wall time of each stage of one render.
#[derive(Debug, Default)]
pub struct Stages {
    pub read: Duration,
    pub setup: Duration,
    pub render: Duration,
    pub encode: Duration,
    pub write: Duration,
    pub fast: Option<FastStats>,
    /// Chunks the picture was drawn in (0: one scene).
    pub chunks: usize,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The chunks of `--chunk-triangles N`: chunks of N triangles for meshes over N
/// ([`ChunkLimits::of`]); `None` for 0 (one scene); without the option, the default limits.
pub fn chunk_limits(chunk_triangles: Option<usize>) -> Option<ChunkLimits> {
    match chunk_triangles {
        None => Some(ChunkLimits::default()),
        Some(0) => None,
        Some(n) => Some(ChunkLimits::of(n)),
    }
}

/// True when this process is a rank of an MPI job: its ranks share a picture by compositing,
/// not by chunks.
pub fn in_mpi_job() -> bool {
    #[cfg(feature = "mpi")]
    return super::distributed::in_job();
    #[cfg(not(feature = "mpi"))]
    false
}

impl Stages {
    /// Records a render drawn in chunks (see `meshshot_core::chunked`) that took `elapsed`: its
    /// scene builds as setup, the rest as the render. Returns its picture and scene counts.
    pub fn chunked(&mut self, done: ChunkedRender, elapsed: Duration) -> (Framebuffer, SceneStats) {
        self.setup += done.build;
        self.render = elapsed.saturating_sub(done.build);
        self.fast = Some(done.fast);
        self.chunks = done.parts;
        (done.framebuffer, done.scene_stats)
    }

    /// Renders on the plain path or the fast path with `threads` workers, timing it.
    pub fn render(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
        plain: bool,
        threads: usize,
    ) -> Framebuffer {
        let t = Instant::now();
        let fb = if plain {
            render_plain(scene, opts)
        } else {
            // A pool that does not start renders on this thread (the same bytes).
            let renderer = renderer_for(threads);
            let mut fb = Framebuffer::new(0, 0);
            self.fast = Some(renderer.render(scene, opts, &mut fb));
            fb
        };
        self.render = t.elapsed();
        fb
    }

    /// Encodes (PNG or PNM by extension) and writes atomically, timing both.
    pub fn write(
        &mut self,
        fb: &Framebuffer,
        path: &Path,
        compression: PngCompression,
    ) -> anyhow::Result<()> {
        let format = ImageFormat::from_path(path).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: unknown image format (expected .png or .pnm/.ppm)",
                path.display()
            )
        })?;
        let t = Instant::now();
        let mut bytes = Vec::with_capacity(fb.rgb.len() / 2 + 1024);
        match format {
            // The framebuffer's rows (bottom first) are encoded as they are: no flipped copy.
            ImageFormat::Png => {
                let rows = PngRows {
                    width: fb.width,
                    height: fb.height,
                    channels: 3,
                    pixels: &fb.rgb,
                    order: RowOrder::BottomFirst,
                };
                encode_png_rows(&rows, compression, &mut bytes)?
            }
            ImageFormat::Pnm => encode_pnm(&RgbImage::from_framebuffer(fb), &mut bytes)?,
        }
        self.encode = t.elapsed();
        let t = Instant::now();
        write_atomic(path, |w| w.write_all(&bytes))
            .map_err(|e| anyhow::Error::new(e).context(path.display().to_string()))?;
        self.write = t.elapsed();
        Ok(())
    }

    /// The `--stats` report: one line of stage times, one of counts.
    pub fn report(&self, scene: &SceneStats) -> String {
        let mut s = format!(
            "stats: read {:.1} ms, setup {:.1} ms, render {:.1} ms",
            ms(self.read),
            ms(self.setup),
            ms(self.render)
        );
        if self.chunks > 0 {
            s.push_str(&format!(" (in {} chunks)", self.chunks));
        }
        if let Some(f) = &self.fast {
            s.push_str(&format!(
                " (binning {:.1} ms; raster {:.1} ms and shade {:.1} ms busy over {} threads, bands of {} rows)",
                ms(f.setup),
                ms(f.raster),
                ms(f.shade),
                f.threads,
                f.band_height
            ));
        }
        s.push_str(&format!(
            ", encode {:.1} ms, write {:.1} ms\n",
            ms(self.encode),
            ms(self.write)
        ));
        s.push_str(&format!(
            "stats: {} triangles in the mesh, {} behind the eye, {} non-finite",
            scene.input_triangles, scene.behind_eye, scene.nonfinite
        ));
        if let Some(f) = &self.fast {
            s.push_str(&format!(
                "; {} rasterized, {} culled (no pixel centre covered); {} fragments tested, {} kept; \
                 {} minor page faults in the render",
                f.triangles_rasterized,
                f.triangles_culled,
                f.fragments_tested,
                f.fragments_kept,
                f.minor_faults
            ));
        }
        s
    }
}
