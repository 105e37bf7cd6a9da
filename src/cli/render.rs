//! `meshshot render [INPUT]`: a mesh (or, with none, the built-in demo scene) and view options
//! in, an image out.

use super::stages::Stages;
use anyhow::{bail, Context};
use meshshot_core::framing::{general_options, CameraSpec, MapName, ViewSpec};
use meshshot_core::io::image::PngCompression;
use meshshot_core::scene::{build_scene, ShadingMode};
use std::path::PathBuf;
use std::time::Instant;

/// View options shared by `render` and `movie`.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1000x1000", value_parser = parse_size)]
    pub size: (usize, usize),
    /// `orbit:FRAME/N` (the course's path scaled to the mesh) or
    /// `eye=x,y,z:focus=x,y,z:up=x,y,z:angle=deg`.
    #[arg(long, default_value = "orbit:0/1000")]
    pub camera: String,
    /// Shading: per-pixel Phong, per-vertex Gouraud, flat (per face) or none.
    #[arg(long, value_parser = super::named::<ShadingMode>(), default_value = "phong")]
    pub shading: ShadingMode,
    /// Point array to colour by (default: the first scalar, else a colour array).
    #[arg(long, value_name = "ARRAY")]
    pub color_by: Option<String>,
    /// Colour map (default: course when the data lies in [1, 6), else viridis).
    #[arg(long, value_parser = super::named::<MapName>())]
    pub color_map: Option<MapName>,
    /// Scalar range mapped onto the colour map, `lo,hi` (default: the data's range).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<(f64, f64)>,
    /// Light direction `x,y,z` pointing towards the light (default: from the camera).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Option<[f64; 3]>,
    /// Ambient coefficient.
    #[arg(long, default_value_t = 0.3)]
    pub ka: f64,
    /// Diffuse coefficient.
    #[arg(long, default_value_t = 0.7)]
    pub kd: f64,
    /// Specular coefficient.
    #[arg(long, default_value_t = 0.5)]
    pub ks: f64,
    /// Specular exponent.
    #[arg(long, default_value_t = 20.0)]
    pub alpha: f64,
    /// One-sided diffuse `max(0, L.N)` instead of two-sided `|L.N|`.
    #[arg(long)]
    pub one_sided: bool,
    /// Renormalise interpolated normals per pixel (`false` is the course's way).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub renormalize: bool,
    /// Background colour, `r,g,b` bytes or `#rrggbb`.
    #[arg(long, default_value = "0,0,0", value_parser = parse_color)]
    pub background: [u8; 3],
    /// Grid cells per axis of the demo isosurface (used when there is no input).
    #[arg(long, default_value_t = 96)]
    pub resolution: usize,
}

impl ViewArgs {
    /// The library's view spec for camera frame `frame` (orbit cameras only move with it).
    pub fn spec(&self, frame_override: Option<(i64, i64)>) -> anyhow::Result<ViewSpec> {
        let mut camera = parse_camera(&self.camera).map_err(anyhow::Error::msg)?;
        if let (Some((f, n)), CameraSpec::Orbit { .. }) = (frame_override, camera) {
            camera = CameraSpec::Orbit {
                frame: f,
                frames: n,
            };
        }
        Ok(ViewSpec {
            width: self.size.0,
            height: self.size.1,
            camera,
            shading: self.shading,
            color_by: self.color_by.clone(),
            color_map: self.color_map,
            range: self.range,
            light: self.light,
            ka: self.ka,
            kd: self.kd,
            ks: self.ks,
            alpha: self.alpha,
            two_sided: !self.one_sided,
            renormalize: self.renormalize,
            background: self.background,
            // The lead wires --line-width and --point-size here.
            line_width: 1,
            point_size: 1,
        })
    }

    /// The input mesh, or the demo isosurface when there is none.
    pub fn load(&self, input: Option<&std::path::Path>) -> anyhow::Result<meshshot_core::Mesh> {
        match input {
            Some(p) => Ok(meshshot_core::io::read_mesh(p)?),
            None => {
                if !(8..=2048).contains(&self.resolution) {
                    bail!("--resolution must be 8 to 2048");
                }
                Ok(meshshot_core::framing::demo_mesh(self.resolution))
            }
        }
    }
}

/// Arguments of `meshshot render`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  meshshot render -o demo.png                       (the built-in demo scene)\n  meshshot render mesh.vtk -o out.png --size 1920x1080 --camera orbit:250/1000\n  meshshot render mesh.vtk -o out.png --camera eye=0,0,50:focus=0,0,0:up=0,1,0:angle=30 --shading gouraud"
)]
pub struct RenderArgs {
    /// Input mesh (.vtk or the course's .txt triangle format). None: the demo scene.
    pub input: Option<PathBuf>,
    /// Output image (.png or .pnm).
    #[arg(short, long, default_value = "meshshot.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Render on the plain (specification) path.
    #[arg(long)]
    pub plain: bool,
    /// PNG compression.
    #[arg(long, value_parser = super::named::<PngCompression>(), default_value = "fast")]
    pub compression: PngCompression,
    /// Print the time of each stage and the triangle counts.
    #[arg(long)]
    pub stats: bool,
}

pub fn run(args: RenderArgs) -> anyhow::Result<i32> {
    let mut stages = Stages::default();
    let t = Instant::now();
    let mesh = args.view.load(args.input.as_deref())?;
    stages.read = t.elapsed();
    let spec = args.view.spec(None)?;
    let t = Instant::now();
    let (opts, render_opts) = general_options(&mesh, &spec)?;
    let scene = build_scene(&mesh, &opts).context("building the scene")?;
    stages.setup = t.elapsed();
    let fb = stages.render(&scene, &render_opts, args.plain, args.threads);
    stages.write(&fb, &args.output, args.compression)?;
    if args.stats {
        eprintln!("{}", stages.report(&scene));
    }
    if scene.stats.clamped_scalars > 0 {
        eprintln!(
            "warning: {} point scalars outside the colour map's range were clamped",
            scene.stats.clamped_scalars
        );
    }
    eprintln!("wrote {}", args.output.display());
    Ok(0)
}

/// `WIDTHxHEIGHT`, each 1..=32768.
pub fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let w: usize = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in {s:?}"))?;
    let h: usize = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in {s:?}"))?;
    if w == 0 || h == 0 || w > 32768 || h > 32768 {
        return Err(format!("size {s:?}: each side must be 1 to 32768"));
    }
    Ok((w, h))
}

fn parse_floats<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != N {
        return Err(format!("expected {N} comma-separated numbers, got {s:?}"));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a finite number"))?;
    }
    Ok(out)
}

pub fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    parse_floats::<3>(s)
}

pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let [lo, hi] = parse_floats::<2>(s)?;
    if hi <= lo {
        return Err(format!("range {s:?}: hi must be larger than lo"));
    }
    Ok((lo, hi))
}

pub fn parse_color(s: &str) -> Result<[u8; 3], String> {
    if let Some(hex) = s.strip_prefix('#') {
        let v = u32::from_str_radix(hex, 16).map_err(|_| format!("bad colour {s:?}"))?;
        if hex.len() != 6 {
            return Err(format!("bad colour {s:?}: use #rrggbb"));
        }
        return Ok([(v >> 16) as u8, (v >> 8) as u8, v as u8]);
    }
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected r,g,b or #rrggbb, got {s:?}"));
    }
    let mut out = [0u8; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p
            .trim()
            .parse()
            .map_err(|_| format!("{p:?} is not a byte (0-255)"))?;
    }
    Ok(out)
}

/// `orbit:FRAME/N` or `eye=x,y,z:focus=x,y,z:up=x,y,z:angle=deg` (any order, up and angle
/// optional: (0,1,0) and 30).
pub fn parse_camera(s: &str) -> Result<CameraSpec, String> {
    if let Some(rest) = s.strip_prefix("orbit") {
        let rest = rest.strip_prefix(':').unwrap_or("0/1000");
        let (f, n) = rest
            .split_once('/')
            .ok_or_else(|| format!("expected orbit:FRAME/N, got {s:?}"))?;
        let frame: i64 = f
            .trim()
            .parse()
            .map_err(|_| format!("bad frame in {s:?}"))?;
        let frames: i64 = n
            .trim()
            .parse()
            .map_err(|_| format!("bad frame count in {s:?}"))?;
        if frames < 1 || frame < 0 || frame > frames {
            return Err(format!("{s:?}: need 0 <= FRAME <= N and N >= 1"));
        }
        return Ok(CameraSpec::Orbit { frame, frames });
    }
    let (mut eye, mut focus, mut up, mut angle) = (None, None, Some([0.0, 1.0, 0.0]), 30.0);
    for part in s.split(':') {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| format!("expected key=value in {part:?}"))?;
        match k.trim() {
            "eye" => eye = Some(parse_vec3(v)?),
            "focus" => focus = Some(parse_vec3(v)?),
            "up" => up = Some(parse_vec3(v)?),
            "angle" => {
                angle = v
                    .trim()
                    .parse()
                    .ok()
                    .filter(|a: &f64| *a > 0.0 && *a < 180.0)
                    .ok_or_else(|| format!("angle {v:?} must be in (0, 180) degrees"))?
            }
            other => {
                return Err(format!(
                    "unknown camera key {other:?} (eye, focus, up, angle)"
                ))
            }
        }
    }
    Ok(CameraSpec::Explicit {
        eye: eye.ok_or("the camera needs eye=x,y,z")?,
        focus: focus.ok_or("the camera needs focus=x,y,z")?,
        up: up.unwrap_or([0.0, 1.0, 0.0]),
        angle,
    })
}
