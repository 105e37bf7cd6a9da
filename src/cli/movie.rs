//! `meshshot movie`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot movie`.
#[derive(clap::Args)]
pub struct MovieArgs {}

pub fn run(_args: MovieArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
