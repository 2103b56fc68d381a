//! Every board top is lint-clean like the core (Verilator -Wall,
//! Yosys structural checks, GHDL analysis + elaboration with warnings as
//! errors), with lint-only stubs for the vendor primitives; the Arty top
//! also goes through Yosys `synth_xilinx` with Yosys's own 7-series cells.

use std::path::{Path, PathBuf};

use jcservo_hdl::board::{self, files, stubs, BOARD_NAMES};
use jcservo_hdl::emit::{Emitted, Header, Lang};
use jcservo_hdl::flow;
use jcservo_hdl::flow::core_io;
use jcservo_model::config::CoreConfig;

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("board_lint")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// (core files + top) per language, for `name`.
fn sources(name: &str, d: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let cfg = CoreConfig::default();
    let h = Header::jcservo(vec![]);
    let core = core_io::emit_core_all(&cfg, &h).unwrap();
    let b = board::by_name(name).unwrap();
    let set = files::generate(&b, f64::from(cfg.clk_hz), &core, &h).unwrap();
    let lang = |l: Lang, top: &Emitted| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = core
            .iter()
            .find(|e| e.lang == l)
            .unwrap()
            .files
            .iter()
            .map(|f| write(d, &f.name, &f.contents))
            .collect();
        v.push(write(d, &top.files[0].name, &top.files[0].contents));
        v
    };
    (
        lang(Lang::Verilog, &set.verilog),
        lang(Lang::Vhdl, &set.vhdl),
    )
}

#[test]
fn every_board_top_is_lint_clean_in_both_languages() {
    let mut failures = vec![];
    for name in BOARD_NAMES {
        let d = dir(name);
        let (mut v, mut x) = sources(name, &d);
        std::fs::create_dir_all(d.join("lint")).unwrap();
        for (k, (path, text)) in stubs::verilog_files(&board::by_name(name).unwrap())
            .into_iter()
            .enumerate()
        {
            v.insert(k, write(&d, &path, &text));
        }
        let xs = write(
            &d,
            "lint_stubs.vhd",
            &stubs::vhdl(&board::by_name(name).unwrap()),
        );
        x.insert(0, xs);
        for (tool, r) in [
            ("verilator", flow::lint_verilator(&v, "jcservo_top")),
            ("yosys", flow::lint_yosys(&v, "jcservo_top")),
            ("ghdl", flow::lint_ghdl(&x, "jcservo_top")),
        ] {
            if let Err(e) = r {
                failures.push(format!("{name} {tool}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn arty_top_synthesises_with_yosys_synth_xilinx() {
    let d = dir("arty_synth");
    let (v, _) = sources("arty-a7-35", &d);
    let files: Vec<String> = v.iter().map(|p| p.display().to_string()).collect();
    let script = format!(
        "read_verilog -noautowire {}\nsynth_xilinx -top jcservo_top -family xc7\nstat\n",
        files.join(" ")
    );
    let ys = write(&d, "synth.ys", &script);
    let run = flow::run_tool(
        &d,
        "synth.log",
        "yosys",
        &[
            "-q".into(),
            "-s".into(),
            ys.display().to_string(),
            "-p".into(),
            "tee -o stat.txt stat".into(),
        ],
    )
    .unwrap();
    assert!(run.success, "{}", run.tail(40));
    let stat = std::fs::read_to_string(d.join("stat.txt")).unwrap();
    let count = |cell: &str| -> u64 {
        stat.lines()
            .find(|l| l.split_whitespace().next() == Some(cell))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|n| n.parse().ok())
            .unwrap_or(0)
    };
    // The board layer's structure: one MMCM, its BUFG, 32 data-line IOBUFs.
    assert_eq!(count("MMCME2_BASE"), 1, "{stat}");
    assert!(count("BUFG") >= 1, "{stat}");
    assert_eq!(count("IOBUF"), 32, "{stat}");
}
