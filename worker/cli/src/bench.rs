//! `pddl-art bench`.

pub const AFTER_HELP: &str = "";

#[derive(clap::Args)]
pub struct BenchArgs {}

pub fn run(_args: BenchArgs) -> u8 {
    crate::exit::INTERNAL
}
