//! The writers every `jcservo` command shares for its output directory.
//!
//! ```text
//!  command ──► results ─┬─► csv::Table / csv::RowWriter ──► trace.csv
//!                       ├─► json::to_pretty ──────────────► summary.json
//!                       ├─► plot::Figure / plot::spectrum ─► *.png
//!                       └─► xy::XyFigure (phase plane, spectra, Bode) ─► *.png
//!                                        │
//!  DIR ◄── rename ◄── staged::StagedDir ◄┘   (progress::Progress on stderr meanwhile)
//! ```
//!
//! # Rules
//! * A command writes every file through one [`StagedDir`], which becomes
//!   the output directory only when all files are complete, and replaces
//!   only a directory that jcservo wrote ([`guard`]; `--force`, [`Force`],
//!   is the one override).
//! * The writers are deterministic: the same data gives the same bytes
//!   (`trace.csv`, `summary.json` and the PNGs), so two runs can be diffed.
//! * Each writer checks its own inputs (column lengths, figure sizes, …) and
//!   says which one is wrong; none of them panics on bad data.

pub(crate) mod csv;
pub(crate) mod guard;
pub(crate) mod json;
pub(crate) mod plot;
pub(crate) mod progress;
pub(crate) mod staged;
pub(crate) mod xy;

pub(crate) use staged::StagedDir;

/// `--force`, the one override of the output-directory rules ([`guard`]).
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub(crate) struct Force {
    /// Replace DIR even though jcservo did not write it (it has no
    /// .jcservo-out). Never the current directory, its ancestors, the home
    /// directory or /: those are refused whatever the flags.
    #[arg(long)]
    pub force: bool,
}
