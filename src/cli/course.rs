//! `meshshot course`: arguments in, exit code out (placeholder).

/// Arguments of `meshshot course`.
#[derive(clap::Args)]
pub struct CourseArgs {}

pub fn run(_args: CourseArgs) -> anyhow::Result<i32> {
    anyhow::bail!("not written yet")
}
