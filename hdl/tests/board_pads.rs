//! The board tops' pads and what the board bundle states about them: the
//! EMIF timing each board's firmware must program (from SPEC §2, the top's
//! stages, a 10 ns pad budget and the C6713's 6.5 ns read setup), the data
//! bus in I/O-cell registers (SB_IO PIN_TYPE, one IOB T register per pin),
//! the clock on a global-buffer pin (icestorm's chipdb), the XDC's
//! constraint groups and the safety pins' pull resistors in `pins.md`.
//! No tool runs: generation only.

use jcservo_hdl::board::files::TopFile;
use jcservo_hdl::board::{self, emif, files, top, BusClocking, BOARD_NAMES};
use jcservo_hdl::emit::Header;
use jcservo_hdl::flow::core_io;
use jcservo_model::config::CoreConfig;

fn bundle(name: &str) -> Vec<TopFile> {
    let cfg = CoreConfig::default();
    let h = Header::jcservo(vec![]);
    let core = core_io::emit_core_all(&cfg, &h).unwrap();
    let b = board::by_name(name).unwrap();
    files::generate(&b, f64::from(cfg.clk_hz), &core, &h)
        .unwrap()
        .files
}

fn file<'a>(set: &'a [TopFile], path: &str) -> &'a str {
    &set.iter()
        .find(|f| f.path == path)
        .unwrap_or_else(|| panic!("{path} not generated"))
        .contents
}

/// (read setup, strobe, hold, write setup, strobe, hold) of a board.
fn stated(name: &str) -> (u32, u32, u32, u32, u32, u32, f64) {
    let e = board::by_name(name).unwrap().emif(90e6);
    let t = e.timing;
    (
        t.read_setup,
        t.read_strobe,
        t.read_hold,
        t.write_setup,
        t.write_strobe,
        t.write_hold,
        e.emif_hz,
    )
}

#[test]
fn each_board_states_the_emif_timing_its_top_needs() {
    // Asynchronous tops at a 100 MHz EMIF (E = 10 ns), T = 11.11 ns: ARE
    // reaches the core after up to T + 1 more synchroniser stage, the data
    // comes from the core's 3rd strobe cycle and passes one I/O register:
    // strobe > 5T + 10 + 6.5 = 72.1 ns → 8; hold > 4T + 10 = 54.4 ns → 6;
    // the other phases > T → 2.
    for name in ["hx8k-breakout", "arty-a7-35"] {
        assert_eq!(stated(name), (2, 8, 6, 2, 2, 2, 100e6), "{name}");
    }
    // ECLKOUT-clocked, the inputs in the SB_IO input registers (n = 1) and
    // one output register (m = 1), T = 11.11 ns: strobe 4T + 16.5 ns =
    // 60.9 ns → 6; hold 3T + 10 ns = 43.3 ns → 4; writes 1/1/1.
    assert_eq!(stated("hx8k-breakout-eclkout"), (1, 6, 4, 1, 1, 1, 90e6));
    // at the core's own ports: SPEC §2
    let c = emif::CORE_PORTS;
    assert_eq!((c.read_setup, c.read_strobe, c.read_hold), (1, 4, 1));
}

#[test]
fn the_top_has_the_stages_the_timing_is_derived_from() {
    for name in BOARD_NAMES {
        let b = board::by_name(name).unwrap();
        let p = b.pipeline();
        let v = file(&bundle(name), &format!("verilog/{}.v", top::TOP_NAME)).to_string();
        assert_eq!(p.output_stages, 1, "{name}");
        if b.sb_io_input_registers() {
            // one stage, in the I/O cells: no fabric stage at all
            assert_eq!(p.input_stages, 1, "{name}");
            assert!(
                !v.contains("_sync1_q") && !v.contains("ed_in_d1_q"),
                "{name}"
            );
            continue;
        }
        for k in 1..=p.input_stages {
            assert!(v.contains(&format!("are_n_sync{k}_q")), "{name}: stage {k}");
            assert!(v.contains(&format!("ed_in_d{k}_q")), "{name}: stage {k}");
        }
        let extra = p.input_stages + 1;
        assert!(!v.contains(&format!("are_n_sync{extra}_q")), "{name}");
        assert_eq!(b.bus, BusClocking::Asynchronous, "{name}");
        assert_eq!(p.input_stages, emif::SYNC_STAGES, "{name}");
    }
}

#[test]
fn the_eclkout_top_registers_its_bus_inputs_in_the_sb_io() {
    // iCE40 SB_IO PIN_TYPE[1:0] = 00: PIN_INPUT_REGISTERED on INPUT_CLK.
    // Data: [5:2] = 1101 as on every board → 6'b110100; strobes and
    // address: [5:2] = 0000, no output → 6'b000000, one cell per pin.
    let b = board::by_name("hx8k-breakout-eclkout").unwrap();
    assert!(b.sb_io_input_registers());
    let set = bundle("hx8k-breakout-eclkout");
    let v = file(&set, "verilog/jcservo_top.v").to_string();
    assert_eq!(v.matches(".PIN_TYPE(6'b110100)").count(), 32, "{v}");
    assert_eq!(v.matches(".PIN_TYPE(6'b000000)").count(), 4 + 5, "{v}");
    assert_eq!(v.matches(".INPUT_CLK(clk)").count(), 32 + 4 + 5, "{v}");
    for (cell, pin) in [
        ("u_io_ce_n", "pin_ce_n"),
        ("u_io_are_n", "pin_are_n"),
        ("u_io_ea4", "pin_ea4"),
    ] {
        assert!(
            v.contains(&format!(") {cell} (\n        .PACKAGE_PIN({pin}),")),
            "{cell}:\n{v}"
        );
    }
    assert!(v.contains("assign pin_ea4 = emif_ea[4];"), "{v}");
    assert!(v.contains(".D_IN_0(core_ea[4])"), "{v}");
    // the core reads the registered pins, never the ports
    assert!(v.contains(".emif_are_n(core_are_n)"), "{v}");
    assert!(v.contains(".emif_ed_in(pad_in)"), "{v}");
    // the lint stubs have the port the top connects
    assert!(file(&set, "lint/SB_IO.v").contains("input  wire INPUT_CLK"));
    assert!(file(&set, "lint/lint_stubs.vhd").contains("INPUT_CLK : in std_logic"));
    // the asynchronous iCE40 top has no SB_IO input register
    let a = file(&bundle("hx8k-breakout"), "verilog/jcservo_top.v").to_string();
    assert!(!a.contains("INPUT_CLK") && !a.contains("6'b000000"), "{a}");
    assert!(!file(&bundle("hx8k-breakout"), "lint/SB_IO.v").contains("INPUT_CLK"));
}

#[test]
fn ice40_data_pads_register_the_output_and_its_enable() {
    // iCE40 SB_IO PIN_TYPE[5:2] = 1101: PIN_OUTPUT_REGISTERED_ENABLE_REGISTERED
    // (iCE40 Technology Library), [1:0] = 01: PIN_INPUT (unregistered).
    let v = file(&bundle("hx8k-breakout"), "verilog/jcservo_top.v").to_string();
    assert_eq!(v.matches(".PIN_TYPE(6'b110101)").count(), 32, "{v}");
    assert_eq!(v.matches(".OUTPUT_CLK(clk)").count(), 32, "{v}");
    assert!(!v.contains("6'b101001"), "no unregistered data pad left");
}

#[test]
fn xilinx_data_pads_have_one_t_register_per_pin() {
    let set = bundle("arty-a7-35");
    let v = file(&set, "verilog/jcservo_top.v");
    for i in [0, 17, 31] {
        assert!(
            v.contains(&format!(".T(ed_t_q[{i}])")),
            "T of bit {i}:\n{v}"
        );
        assert!(v.contains(&format!(".I(ed_o_q[{i}])")), "I of bit {i}");
    }
    // powers up released (T = 1)
    assert!(v.contains("reg [31:0] ed_t_q = 32'hffffffff"), "{v}");
    let tcl = file(&set, "build.tcl");
    assert!(tcl.contains("-keep_equivalent_registers"), "{tcl}");
}

#[test]
fn the_xdc_constrains_the_clock_inputs_and_outputs() {
    let x = file(&bundle("arty-a7-35"), "jcservo.xdc").to_string();
    // 100 MHz oscillator
    assert!(
        x.contains("create_clock -name clk_in -period 10.000 [get_ports { clk_osc }]"),
        "{x}"
    );
    // the synchronised inputs: bounded to the 10 ns pad budget
    let md = x
        .lines()
        .find(|l| l.starts_with("set_max_delay -datapath_only"))
        .unwrap_or_else(|| panic!("no max delay:\n{x}"));
    for p in [
        "emif_ce_n",
        "emif_are_n",
        "emif_awe_n",
        "emif_ea[*]",
        "emif_ed[*]",
    ] {
        assert!(md.contains(p), "{p}: {md}");
    }
    assert!(md.ends_with(" 10.000"), "{md}");
    // ED/OE valid 10 ns after the 11.111 ns core clock edge: 1.111 ns output delay
    assert!(
        x.contains("set_output_delay -clock $clk_core -max 1.111 [get_ports { emif_ed[*] }]"),
        "{x}"
    );
    assert!(
        x.contains("set_property IOB TRUE [get_ports { emif_ed[*] }]"),
        "{x}"
    );
    // nothing false-paths the EMIF any more
    assert!(
        !x.contains("set_false_path -from [get_ports { emif_"),
        "{x}"
    );
    // a comment before every constraint group
    let mut prev = "";
    for l in x.lines() {
        if l.starts_with("set_") || l.starts_with("create_") {
            assert!(
                prev.starts_with('#') || prev.starts_with("set") || prev.starts_with("create"),
                "{l}"
            );
        }
        if !l.is_empty() {
            prev = l;
        }
    }
}

/// The CT256 balls of the HX8K's global-buffer pins, from icestorm's
/// chipdb (`.gbufpin` tiles looked up in `.pins ct256`).
fn chipdb_gbin_pins() -> Vec<String> {
    let path = "/usr/share/fpga-icestorm/chipdb/chipdb-8k.txt";
    let db = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e} (Debian package fpga-icestorm-chipdb)"));
    let section = |name: &str| -> Vec<Vec<String>> {
        let start = db.find(&format!("\n{name}\n")).unwrap() + name.len() + 2;
        db[start..]
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(String::from).collect())
            .collect()
    };
    let pins = section(".pins ct256");
    section(".gbufpin")
        .iter()
        .filter_map(|g| {
            pins.iter()
                .find(|p| p[1..4] == g[0..3])
                .map(|p| p[0].clone())
        })
        .collect()
}

#[test]
fn the_clock_enters_on_a_global_buffer_pin() {
    let gbin = chipdb_gbin_pins();
    assert_eq!(gbin.len(), 8, "{gbin:?}");
    assert!(!gbin.contains(&"T10".to_string()), "{gbin:?}");
    let mut listed: Vec<String> = board::boards::HX8K_CT256_GBIN
        .iter()
        .map(|p| p.to_string())
        .collect();
    let mut from_db = gbin.clone();
    listed.sort();
    from_db.sort();
    assert_eq!(listed, from_db);
    for name in ["hx8k-breakout", "hx8k-breakout-eclkout"] {
        let b = board::by_name(name).unwrap();
        let pin = b.pin_of(board::clock_port(b.bus)).unwrap();
        assert!(gbin.iter().any(|g| g == pin), "{name}: {pin}");
    }
    // ECLKOUT on the GBIN pad's own global path
    let v = file(&bundle("hx8k-breakout-eclkout"), "verilog/jcservo_top.v").to_string();
    assert!(
        v.contains("SB_GB_IO") && v.contains(".PACKAGE_PIN(eclkout)"),
        "{v}"
    );
}

#[test]
fn a_clock_off_the_global_buffer_pins_is_rejected() {
    let mut b = board::by_name("hx8k-breakout-eclkout").unwrap();
    for p in b.pins.iter_mut() {
        p.pin = match p.pin.as_str() {
            "H16" => "T10".into(),
            "T10" => "H16".into(),
            other => other.into(),
        };
    }
    assert_eq!(
        b.validate(90e6).unwrap_err().to_string(),
        "board parameter `pin of `eclkout``: T10 is not a global-buffer pin of hx8k ct256; \
         choices: H11, J3, C8, K9, G1, H16, R9, F7"
    );
}

#[test]
fn pins_md_states_the_pull_resistors_and_the_timing() {
    for name in BOARD_NAMES {
        let m = file(&bundle(name), "pins.md").to_string();
        let b = board::by_name(name).unwrap();
        // SPEC §2.1: a floating pin means "drive off": the active-low
        // enable pulled up, the pump and the DAC's CLEAR pulled down
        for (port, pull) in [
            ("drv_enable_n", "pull-up ≤ 10 kΩ"),
            ("drv_pump", "pull-down ≤ 4.7 kΩ"),
            ("dac_clr_n", "pull-down ≤ 4.7 kΩ"),
        ] {
            let pin = b.pin_of(port).unwrap();
            assert!(
                m.contains(&format!("| `{port}` | {pin} | {pull} |")),
                "{name} {port}:\n{m}"
            );
        }
        assert!(
            b.pin_of("drv_enable").is_none(),
            "{name}: no active-high enable pin"
        );
        let e = b.emif(90e6).timing;
        assert!(
            m.contains(&format!(
                "| read | {} | {} | {} |",
                e.read_setup, e.read_strobe, e.read_hold
            )),
            "{name}:\n{m}"
        );
        // a bundle points only at what it ships
        assert!(!m.contains("docs/"), "{name}:\n{m}");
    }
}
