//! `meshshot bench`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot bench`.
#[derive(clap::Args)]
pub struct BenchArgs {}

pub fn run(_args: BenchArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
