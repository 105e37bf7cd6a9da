//! `meshshot generate`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot generate`.
#[derive(clap::Args)]
pub struct GenerateArgs {}

pub fn run(_args: GenerateArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
