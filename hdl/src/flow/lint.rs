//! Lint flows, no waivers.
//!
//! | flow | commands | clean means |
//! |---|---|---|
//! | [`lint_verilator`] | `verilator --lint-only -Wall --top-module TOP files` | exit 0, no `%Warning`/`%Error` line |
//! | [`lint_yosys`] | `read_verilog -noautowire files; hierarchy -check -top TOP; proc; check -assert;` then `select -assert-none` on latch cells (`$dlatch $adlatch $dlatchsr $sr`) and asynchronous-reset flops (`$adff $adffe $aldff $aldffe $dffsr $dffsre`: the project's resets are synchronous) | exit 0 (no undriven, multiply driven or looping nets, no latch, no async flop), no `ERROR`, no warning (but Yosys's note that it stores a black box's real-valued parameter as a string) |
//! | [`lint_ghdl`] | `ghdl -a --std=08 --warn-error files; ghdl -e --std=08 TOP` | exit 0, no warning |
//! | [`lint_ghdl_synth`] | [`lint_ghdl`], then `ghdl --synth --std=08 TOP` (netlist discarded) | as [`lint_ghdl`], and the synthesis exits 0 (its warnings about unmapped vendor attributes such as `ASYNC_REG` are not findings) |

use super::{abs_paths, check_ident, run_tool, FlowError, ToolRun, WorkDir};
use std::path::PathBuf;

/// The findings of a lint that failed; its work directory is kept.
fn findings(tool: &str, top: &str, wd: &WorkDir, run: &ToolRun) -> FlowError {
    wd.mark_keep();
    FlowError::Lint {
        tool: tool.to_string(),
        top: top.to_string(),
        findings: format!("{}\n(work dir {})", run.tail(60), wd.path().display()),
    }
}

fn has_warning(output: &str) -> bool {
    output.to_ascii_lowercase().contains("warning")
}

/// `verilator --lint-only -Wall` over the Verilog `files`.
pub fn lint_verilator(files: &[PathBuf], top: &str) -> Result<(), FlowError> {
    check_ident("top", top)?;
    let wd = WorkDir::new(&format!("lint-verilator-{top}"))?;
    let mut args: Vec<String> = vec![
        "--lint-only".into(),
        "-Wall".into(),
        "--top-module".into(),
        top.into(),
    ];
    args.extend(abs_paths(files)?);
    let run = run_tool(wd.path(), "lint.log", "verilator", &args)?;
    if !run.success || run.output.contains("%Warning") || run.output.contains("%Error") {
        return Err(findings("verilator", top, &wd, &run));
    }
    Ok(())
}

/// Yosys structural checks over the Verilog `files` (see the module table).
pub fn lint_yosys(files: &[PathBuf], top: &str) -> Result<(), FlowError> {
    check_ident("top", top)?;
    let wd = WorkDir::new(&format!("lint-yosys-{top}"))?;
    let files = abs_paths(files)?;
    let script = format!(
        "read_verilog -noautowire {}\nhierarchy -check -top {top}\nproc\ncheck -assert\n\
         select -assert-none t:$dlatch t:$adlatch t:$dlatchsr t:$sr\n\
         select -assert-none t:$adff t:$adffe t:$aldff t:$aldffe t:$dffsr t:$dffsre\n",
        files.join(" ")
    );
    let ys = wd.write("lint.ys", &script)?;
    let run = run_tool(
        wd.path(),
        "lint.log",
        "yosys",
        &["-q".into(), "-s".into(), ys.to_string_lossy().into_owned()],
    )?;
    if !run.success || run.output.contains("ERROR") || run.output.lines().any(yosys_finding) {
        return Err(findings("yosys", top, &wd, &run));
    }
    Ok(())
}

/// Whether a Yosys output line is a finding: every warning but the one
/// Yosys prints for each real-valued parameter of a black-box instance (a
/// vendor primitive such as `MMCME2_BASE`'s `CLKFBOUT_MULT_F`), which its
/// netlist can only hold as a string; it says nothing about the design.
fn yosys_finding(line: &str) -> bool {
    has_warning(line) && !line.contains("Replacing floating point parameter")
}

/// GHDL analysis (all warnings as errors) and elaboration of the VHDL `files`.
pub fn lint_ghdl(files: &[PathBuf], top: &str) -> Result<(), FlowError> {
    check_ident("top", top)?;
    let wd = WorkDir::new(&format!("lint-ghdl-{top}"))?;
    ghdl_analyse_elaborate(&wd, files, top)
}

/// [`lint_ghdl`], then GHDL's synthesiser on the elaborated top.
pub fn lint_ghdl_synth(files: &[PathBuf], top: &str) -> Result<(), FlowError> {
    check_ident("top", top)?;
    let wd = WorkDir::new(&format!("lint-ghdl-synth-{top}"))?;
    ghdl_analyse_elaborate(&wd, files, top)?;
    let run = run_tool(
        wd.path(),
        "synth.log",
        "ghdl",
        &["--synth".into(), "--std=08".into(), top.into()],
    )?;
    // Exit status only: the synthesiser warns about every vendor attribute
    // it does not map (the synchronisers' ASYNC_REG).
    if !run.success {
        return Err(findings("ghdl --synth", top, &wd, &run));
    }
    Ok(())
}

fn ghdl_analyse_elaborate(wd: &WorkDir, files: &[PathBuf], top: &str) -> Result<(), FlowError> {
    let mut args: Vec<String> = vec!["-a".into(), "--std=08".into(), "--warn-error".into()];
    args.extend(abs_paths(files)?);
    let run = run_tool(wd.path(), "analyse.log", "ghdl", &args)?;
    if !run.success || has_warning(&run.output) {
        return Err(findings("ghdl -a", top, wd, &run));
    }
    let run = run_tool(
        wd.path(),
        "elab.log",
        "ghdl",
        &["-e".into(), "--std=08".into(), top.into()],
    )?;
    if !run.success || has_warning(&run.output) {
        return Err(findings("ghdl -e", top, wd, &run));
    }
    Ok(())
}
