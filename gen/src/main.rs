//! `jcservo`: generate the FPGA core's HDL, register docs and C header, and
//! run the closed-loop experiments.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use jcservo_model::config::CoreConfig;

mod outdir;
mod regdoc;

/// The jcservo co-design kit command line.
#[derive(Parser, Debug)]
#[command(name = "jcservo", version, about)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Generate the register map (Markdown), the C header and the HDL into DIR.
    Gen(GenArgs),
}

#[derive(clap::Args, Debug)]
struct GenArgs {
    /// Output directory (replaced atomically).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Generator configuration (TOML); defaults are used for missing keys.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

fn load_config(path: Option<&PathBuf>) -> Result<CoreConfig, String> {
    match path {
        None => Ok(CoreConfig::default()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).map_err(|e| format!("--config {}: {e}", p.display()))?;
            CoreConfig::from_toml_str(&text).map_err(|e| format!("--config {}: {e}", p.display()))
        }
    }
}

fn run_gen(args: &GenArgs) -> Result<(), String> {
    let cfg = load_config(args.config.as_ref())?;
    let stage = outdir::StagedDir::new(&args.out)
        .map_err(|e| format!("--out {}: {e}", args.out.display()))?;
    let w = |name: &str, text: String| {
        stage
            .write(name, text)
            .map_err(|e| format!("writing {name}: {e}"))
    };
    w("jcservo_regs.md", regdoc::markdown(&cfg))?;
    w("jcservo_regs.h", regdoc::c_header(&cfg))?;
    let dest = stage
        .commit()
        .map_err(|e| format!("--out {}: {e}", args.out.display()))?;
    println!("wrote {}", dest.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match &cli.cmd {
        Cmd::Gen(a) => run_gen(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("jcservo: error: {e}");
            ExitCode::FAILURE
        }
    }
}
