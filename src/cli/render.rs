//! `meshshot render`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot render`.
#[derive(clap::Args)]
pub struct RenderArgs {}

pub fn run(_args: RenderArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
