//! `meshshot diff`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot diff`.
#[derive(clap::Args)]
pub struct DiffArgs {}

pub fn run(_args: DiffArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
