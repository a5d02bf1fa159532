//! `rigsim study …` (the root CLI wires [`StudyCommand`]). Thin: load, run, print, write.

use super::output;
use super::run::{run_study, Study};
use crate::cli::VehicleArgs;
use crate::targets::TargetsFile;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Subcommand)]
pub enum StudyCommand {
    /// The thesis's three cases (weave 210 km/h, turns 3 and 2) with rigsim's MF, TBC and
    /// lateral-only models: steering metrics as thesis Tables 6.1–6.6 beside the real car's
    /// and the thesis's models' values; DIR/study.json and DIR/report.html.
    Thesis(ThesisArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct ThesisArgs {
    #[command(flatten)]
    pub model: VehicleArgs,
    /// The cases and the thesis's values.
    #[arg(long, default_value = "targets/thesis-f312.toml")]
    pub targets: PathBuf,
    /// Output directory (study.json, report.html), written only when everything is computed.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(c: StudyCommand) -> anyhow::Result<()> {
    match c {
        StudyCommand::Thesis(a) => {
            let study = thesis(&a)?;
            print!("{}", output::text(&study));
            for p in output::write(&study, &a.out)? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}

/// Load the targets file and the setup (each refused with its own error), run the study.
pub fn thesis(a: &ThesisArgs) -> anyhow::Result<Study> {
    let file = TargetsFile::load(&a.targets)?;
    let setup = a.model.setup()?;
    run_study(&setup, a.model.vehicle.clone(), &file)
}
