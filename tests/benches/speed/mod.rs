//! The independent Verilator speed harness (`harness.cpp`): the same C++
//! main, `-O3`, built against any jcservo_core Verilog with today's input
//! ports, timed over its own loop.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The checked-in Verilog of the generator at 65bde7a (the fixed reference).
pub fn reference_files() -> Result<Vec<PathBuf>, String> {
    files_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/core_65bde7a"))
}

/// The 65bde7a design (`tests/fixtures/design_65bde7a/`) emitted by today's
/// generator into `dir`, in compile order.
pub fn same_design_today(dir: &Path) -> Result<Vec<PathBuf>, String> {
    use jcservo_hdl::emit::{emit, Header, Lang};
    let cfg = jcservo_model::config::CoreConfig {
        dac_ctrl_word: super::design_65bde7a::DAC_CTRL_WORD,
        ..Default::default()
    };
    let core = super::design_65bde7a::jcservo_core::JcservoCore::new(&cfg)
        .map_err(|e| format!("65bde7a design: {e}"))?;
    let header = Header::jcservo(vec![
        "the 65bde7a design (tests/fixtures/design_65bde7a)".into()
    ]);
    let v = emit(&core, "jcservo_core", Lang::Verilog, &header)
        .map_err(|e| format!("65bde7a design: {e}"))?;
    jcservo_hdl::flow::emitted::write_files(&v, dir).map_err(|e| e.to_string())
}

/// The Verilog files `dir/files.f` lists, in order.
pub fn files_in(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let list = std::fs::read_to_string(dir.join("files.f"))
        .map_err(|e| format!("{}/files.f: {e}", dir.display()))?;
    Ok(list.lines().map(|l| dir.join(l.trim())).collect())
}

/// A built harness.
pub struct Built {
    exe: PathBuf,
    /// Verilator + C++ build seconds.
    pub build_s: f64,
    /// Verilator's own count of the instructions one evaluation executes
    /// on its critical (non-slow) path, after every optimisation
    /// (`--stats`: the last column of "Instruction count, fast critical").
    pub instructions: u64,
}

/// Builds the harness against `files` in `dir`.
pub fn build(dir: &Path, files: &[PathBuf]) -> Result<Built, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let main = dir.join("harness.cpp");
    std::fs::write(&main, include_str!("harness.cpp")).map_err(|e| format!("{e}"))?;
    let t0 = Instant::now();
    let out = Command::new("verilator")
        .current_dir(dir)
        .args([
            "--cc",
            "--exe",
            "--build",
            "-j",
            "2",
            "-O3",
            "--x-assign",
            "fast",
            "--stats",
        ])
        .args([
            "-Wno-fatal",
            "--prefix",
            "Vdut",
            "-Mdir",
            "obj",
            "-o",
            "vsim",
        ])
        .args(["--top-module", "jcservo_core"])
        .arg(&main)
        .args(files)
        .output()
        .map_err(|e| format!("verilator: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "verilator build in {} failed:\n{}",
            dir.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(Built {
        exe: dir.join("obj/vsim"),
        build_s: t0.elapsed().as_secs_f64(),
        instructions: fast_instructions(&dir.join("obj/Vdut__stats.txt"))?,
    })
}

/// The final "Instruction count, fast critical" of a `--stats` file.
fn fast_instructions(stats: &Path) -> Result<u64, String> {
    let text = std::fs::read_to_string(stats).map_err(|e| format!("{}: {e}", stats.display()))?;
    text.lines()
        .find(|l| {
            l.trim_start()
                .starts_with("Instruction count, fast critical")
        })
        .and_then(|l| l.split_whitespace().last())
        .and_then(|n| n.parse().ok())
        .ok_or_else(|| {
            format!(
                "{}: no `Instruction count, fast critical` line",
                stats.display()
            )
        })
}

/// One timed run of the harness.
pub struct Run {
    /// Cycles per second.
    pub rate: f64,
    /// The harness's checksum over every output of every cycle.
    pub checksum: String,
}

impl Built {
    /// One run of `cycles`: its rate and its output checksum.
    pub fn run(&self, cycles: u64) -> Result<Run, String> {
        let out = Command::new(&self.exe)
            .arg(cycles.to_string())
            .output()
            .map_err(|e| format!("harness: {e}"))?;
        let text = String::from_utf8_lossy(&out.stdout);
        let mut it = text.split_whitespace();
        let n: f64 = it
            .next()
            .and_then(|s| s.parse().ok())
            .ok_or("harness: no cycle count")?;
        let s: f64 = it
            .next()
            .and_then(|s| s.parse().ok())
            .ok_or("harness: no time")?;
        let checksum = it.next().ok_or("harness: no checksum")?.to_string();
        Ok(Run {
            rate: n / s,
            checksum,
        })
    }
}
