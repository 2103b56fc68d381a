//! Running the external tools on emitted files: lint, elaboration, yosys
//! structural checks and simulation of a generated test bench.
//!
//! Every function fails with a [`ToolError`] (never silently passes) when the
//! tool is missing, exits non-zero, or prints a warning.
//!
//! | function            | command                                                     |
//! |---------------------|-------------------------------------------------------------|
//! | [`verilator_lint`]  | `verilator --lint-only -Wall --top-module TOP files…`       |
//! | [`yosys_check`]     | `read_verilog; hierarchy -check -top; proc; check -assert`, no latches |
//! | [`ghdl_check`]      | `ghdl -a --std=08 files…; ghdl -e --std=08 TOP`             |
//! | [`ghdl_synth`]      | `ghdl --synth --std=08 TOP` (must succeed)                  |
//! | [`iverilog_run`]    | `iverilog -g2005`, `vvp`; output must contain `PASS`        |
//! | [`ghdl_run`]        | `ghdl -r --std=08 tb`; output must contain `PASS`           |

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{Emitted, Lang};

/// A tool failed (or is missing).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{tool} failed: {msg}")]
pub struct ToolError {
    /// Tool name.
    pub tool: String,
    /// Exit status and output.
    pub msg: String,
}

fn terr(tool: &str, msg: impl Into<String>) -> ToolError {
    ToolError {
        tool: tool.into(),
        msg: msg.into(),
    }
}

/// Writes all files and the compile-order file list into `dir` (created).
/// Returns the paths of the HDL files in compile order.
pub fn write(dir: &Path, e: &Emitted) -> Result<Vec<PathBuf>, ToolError> {
    std::fs::create_dir_all(dir).map_err(|x| terr("write", format!("{}: {x}", dir.display())))?;
    let mut out = vec![];
    for f in &e.files {
        let p = dir.join(&f.name);
        std::fs::write(&p, &f.contents)
            .map_err(|x| terr("write", format!("{}: {x}", p.display())))?;
        out.push(p);
    }
    let l = dir.join(e.lang.file_list_name());
    std::fs::write(&l, e.file_list())
        .map_err(|x| terr("write", format!("{}: {x}", l.display())))?;
    Ok(out)
}

/// Runs a command in `dir`; error if it cannot start or exits non-zero.
/// Returns stdout + stderr.
pub fn run(tool: &str, dir: &Path, args: &[String]) -> Result<String, ToolError> {
    let out = Command::new(tool)
        .args(args)
        .current_dir(dir)
        .output()
        .map_err(|x| {
            terr(
                tool,
                format!("cannot run `{tool}` (is it installed and on PATH?): {x}"),
            )
        })?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if !out.status.success() {
        return Err(terr(
            tool,
            format!("{} `{tool} {}`\n{text}", out.status, args.join(" ")),
        ));
    }
    Ok(text)
}

fn names(e: &Emitted) -> Vec<String> {
    e.files.iter().map(|f| f.name.clone()).collect()
}

fn need(e: &Emitted, lang: Lang) -> Result<(), ToolError> {
    if e.lang != lang {
        return Err(terr(
            "check",
            format!("expected {lang:?} output, got {:?}", e.lang),
        ));
    }
    Ok(())
}

/// `verilator --lint-only -Wall`: must exit 0 and print no `%Warning`.
pub fn verilator_lint(dir: &Path, e: &Emitted) -> Result<String, ToolError> {
    need(e, Lang::Verilog)?;
    write(dir, e)?;
    let mut args: Vec<String> = ["--lint-only", "-Wall", "--top-module"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(e.top.clone());
    args.extend(names(e));
    let out = run("verilator", dir, &args)?;
    if out.contains("%Warning") || out.contains("%Error") {
        return Err(terr("verilator", out));
    }
    Ok(out)
}

/// Yosys: `hierarchy -check`, `proc`, `check -assert` (no undriven or
/// multiply driven nets, no combinational loops) and no latch cells.
pub fn yosys_check(dir: &Path, e: &Emitted) -> Result<String, ToolError> {
    need(e, Lang::Verilog)?;
    write(dir, e)?;
    let script = format!(
        "read_verilog {}; hierarchy -check -top {}; proc; opt_clean; check -assert; select -assert-none t:$dlatch t:$adlatch t:$dlatchsr t:$sr",
        names(e).join(" "),
        e.top
    );
    let out = run("yosys", dir, &["-q".into(), "-p".into(), script])?;
    if out.to_lowercase().contains("warning") {
        return Err(terr("yosys", out));
    }
    Ok(out)
}

/// GHDL analysis (`-a --std=08`) of every file and elaboration of the top.
pub fn ghdl_check(dir: &Path, e: &Emitted) -> Result<String, ToolError> {
    need(e, Lang::Vhdl)?;
    write(dir, e)?;
    let mut a: Vec<String> = ["-a", "--std=08", "--workdir=."]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.extend(names(e));
    let mut out = run("ghdl", dir, &a)?;
    out += &run(
        "ghdl",
        dir,
        &[
            "-e".into(),
            "--std=08".into(),
            "--workdir=.".into(),
            e.top.clone(),
        ],
    )?;
    if out.contains("warning") {
        return Err(terr("ghdl", out));
    }
    Ok(out)
}

/// `ghdl --synth --std=08 TOP` after [`ghdl_check`]; returns the netlist.
pub fn ghdl_synth(dir: &Path, e: &Emitted) -> Result<String, ToolError> {
    ghdl_check(dir, e)?;
    run(
        "ghdl",
        dir,
        &[
            "--synth".into(),
            "--std=08".into(),
            "--workdir=.".into(),
            e.top.clone(),
        ],
    )
}

/// Compiles `tb.v` (in `dir`) with the design under Icarus and runs it;
/// output must contain `PASS`.
pub fn iverilog_run(dir: &Path, e: &Emitted, tb_file: &str) -> Result<String, ToolError> {
    need(e, Lang::Verilog)?;
    write(dir, e)?;
    let mut a: Vec<String> = ["-g2005", "-Wall", "-o", "tb.vvp", "-s", "tb"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.push(tb_file.into());
    a.extend(names(e));
    run("iverilog", dir, &a)?;
    let out = run("vvp", dir, &["-n".into(), "tb.vvp".into()])?;
    if !out.contains("PASS") || out.contains("MISMATCH") {
        return Err(terr("vvp", out));
    }
    Ok(out)
}

/// Analyses `tb.vhd` (in `dir`) with the design under GHDL and runs it;
/// output must contain `PASS`.
pub fn ghdl_run(dir: &Path, e: &Emitted, tb_file: &str) -> Result<String, ToolError> {
    ghdl_check(dir, e)?;
    let w = |s: &str| s.to_string();
    run(
        "ghdl",
        dir,
        &[w("-a"), w("--std=08"), w("--workdir=."), w(tb_file)],
    )?;
    run(
        "ghdl",
        dir,
        &[w("-e"), w("--std=08"), w("--workdir=."), w("tb")],
    )?;
    let out = run(
        "ghdl",
        dir,
        &[w("-r"), w("--std=08"), w("--workdir=."), w("tb")],
    )?;
    if !out.contains("PASS") || out.contains("MISMATCH") {
        return Err(terr("ghdl -r", out));
    }
    Ok(out)
}
