//! A `.gtkw` save file for a trace with scopes and reals: the group
//! markers are balanced (GTKWave's begin/end flags around a named blank
//! trace), every signal it lists exists in the VCD it points at (names from
//! the `vcd` parser), and bad arguments are rejected with exact messages.

mod trace_support;

use std::collections::HashSet;

use jcservo_model::trace::{
    full_name, trace_dir, Analog, Gtkw, SigDef, Trace, Val, DEFAULT_CLOCK_HZ,
};
use trace_support::parse;

/// GTKWave's group flags (`analyzer.h`: TR_BLANK = 1<<9, TR_GRP_BEGIN =
/// 1<<23, TR_GRP_END = 1<<24).
const GRP_BEGIN: u64 = (1 << 23) | (1 << 9);
const GRP_END: u64 = (1 << 24) | (1 << 9);

#[test]
fn gtkw_groups_balance_and_name_signals_of_its_vcd() {
    let sigs = [
        SigDef::wire("", "rst", 1),
        SigDef::wire("encoder", "position", 32),
        SigDef::wire("encoder", "qerr", 1),
        SigDef::real("loop.plant", "theta"),
        SigDef::wire("loop", "dac_code", 16),
    ];
    let vcd = trace_dir().join("trace_gtkw_demo.vcd");
    let mut t = Trace::create_at(&vcd, "cosim", DEFAULT_CLOCK_HZ, &sigs).unwrap();
    for n in 0..3000u64 {
        let theta = (n as f64 / 300.0).sin();
        let pos = (theta * 1000.0).floor() as i64 as u64;
        let code = (0x8000 + (theta * 8000.0) as i64) as u64;
        t.sample(
            n,
            &[
                Val::from(n < 3),
                Val::Bits(pos),
                Val::from(n.is_multiple_of(997)),
                Val::Real(theta),
                Val::Bits(code),
            ],
        )
        .unwrap();
    }
    let (clk, end) = (t.clk_name(), t.end_ps());
    let names = t.full_names();
    t.finish().unwrap();
    let n = |k: usize| names[k].as_str();
    assert_eq!(n(1), full_name("cosim", &sigs[1]));
    let g = Gtkw::new(&vcd)
        .signals(&[&clk, n(0)])
        .group("encoder", &[n(1), n(2)])
        .analog_with(
            "plant",
            n(3),
            Analog {
                interpolated: true,
                ..Analog::default()
            },
        )
        .analog_with(
            "plant",
            n(4),
            Analog {
                signed: false,
                ..Analog::default()
            },
        )
        .time_range(0, end);
    let gtkw = vcd.with_extension("gtkw");
    g.write(&gtkw).unwrap();
    let text = std::fs::read_to_string(&gtkw).unwrap();

    let in_vcd: HashSet<String> = parse(&vcd).full_names().into_iter().collect();
    let mut dumpfile = None;
    let mut flags = 0u64;
    let (mut stack, mut shown, mut groups) = (Vec::new(), Vec::new(), 0);
    for line in text.lines() {
        if let Some(f) = line.strip_prefix("[dumpfile] ") {
            dumpfile = Some(f.trim_matches('"').to_string());
        } else if let Some(hex) = line.strip_prefix('@') {
            flags = u64::from_str_radix(hex, 16).unwrap();
        } else if let Some(name) = line.strip_prefix('-') {
            if flags == GRP_BEGIN {
                stack.push(name.to_string());
                groups += 1;
            } else if flags == GRP_END {
                assert_eq!(
                    stack.pop().as_deref(),
                    Some(name),
                    "group end matches begin"
                );
            }
        } else if !line.starts_with(['[', '*']) {
            assert!(in_vcd.contains(line), "{line} is not in {}", vcd.display());
            shown.push(line.to_string());
        }
    }
    assert!(stack.is_empty(), "unclosed groups {stack:?}");
    assert_eq!(groups, 2);
    assert_eq!(shown, [clk.as_str(), n(0), n(1), n(2), n(3), n(4)]);
    assert_eq!(
        dumpfile.as_deref(),
        Some(std::path::absolute(&vcd).unwrap().to_str().unwrap())
    );
}

#[test]
fn gtkw_rejects_bad_arguments_with_exact_messages() {
    let e = |g: Gtkw| g.render().expect_err("must be rejected").to_string();
    let g = || Gtkw::new("/tmp/x.vcd");
    assert_eq!(
        e(g().group("", &["a.b"])),
        "gtkw group name must be non-empty without a newline, got \"\""
    );
    assert_eq!(
        e(g().group("g", &["a b"])),
        "gtkw signal name must be non-empty without whitespace, got \"a b\""
    );
    let tall = Analog {
        rows: 33,
        ..Analog::default()
    };
    assert_eq!(
        e(g().analog_with("g", "t.x", tall)),
        "gtkw analog \"t.x\": rows must be 1..=32, got 33"
    );
    assert_eq!(
        e(g().time_range(5, 5)),
        "gtkw time_range: start_ps must be below end_ps, got 5..5"
    );
    assert_eq!(
        e(g().size(599, 900)),
        "gtkw size: width must be 600..=8192, got 599"
    );
    assert_eq!(
        e(Gtkw::new("/tmp/a\"b.vcd")),
        "gtkw vcd_path must not contain '\"' or a newline, got \"/tmp/a\\\"b.vcd\""
    );
}
