//! `meshshot info`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot info`.
#[derive(clap::Args)]
pub struct InfoArgs {}

pub fn run(_args: InfoArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
