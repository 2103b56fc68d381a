//! Every real jcservo block emitted in both languages: the flow lints
//! (Verilator `-Wall`; Yosys `proc; check -assert`, no latches, no
//! asynchronous flip-flops, no warning; GHDL analysis, elaboration and
//! `ghdl --synth`) all clean. A failure names the block and the tool output.

#[allow(dead_code)] // the rig's simulations are not used here
#[path = "common/emitted.rs"]
mod rig;

use jcservo_hdl::emit::{self, Header, Lang};
use rust_hdl::prelude::Block;

fn lint<B: Block>(b: &B, name: &str) -> Result<(), String> {
    let h = Header {
        generator: "jcservo-hdl emit_blocks test".into(),
        lines: vec![],
    };
    let v = emit::emit(b, name, Lang::Verilog, &h).map_err(|e| e.to_string())?;
    let x = emit::emit(b, name, Lang::Vhdl, &h).map_err(|e| e.to_string())?;
    rig::lint(&v, &x).map_err(|e| e.to_string())
}

#[test]
fn all_blocks_lint_clean_in_both_languages() {
    use jcservo_hdl::*;
    let mut failures = vec![];
    let mut run = |name: &str, r: Result<(), String>| {
        if let Err(e) = r {
            failures.push(format!("== {name} ==\n{e}"));
        }
    };
    run(
        "jcservo_filter",
        lint(&filter::EncFilter::new(3).unwrap(), "jcservo_filter"),
    );
    run(
        "jcservo_filter0",
        lint(&filter::EncFilter::new(0).unwrap(), "jcservo_filter0"),
    );
    run(
        "jcservo_quad",
        lint(&quad::QuadDecoder::new(5).unwrap(), "jcservo_quad"),
    );
    run(
        "jcservo_encoder",
        lint(&encoder::Encoder::new(3).unwrap(), "jcservo_encoder"),
    );
    run(
        "jcservo_timer",
        lint(&timer::SampleTimer::new(8192).unwrap(), "jcservo_timer"),
    );
    run(
        "jcservo_divider",
        lint(&divider::Divider::new(), "jcservo_divider"),
    );
    run(
        "jcservo_velocity",
        lint(
            &velocity::VelocityEstimator::new(8192, 64, 16).unwrap(),
            "jcservo_velocity",
        ),
    );
    run(
        "jcservo_sampler",
        lint(
            &sampler::Sampler::new(8192, 16, 64, 16).unwrap(),
            "jcservo_sampler",
        ),
    );
    run("jcservo_emif", lint(&emif::EmifRegs::new(), "jcservo_emif"));
    run(
        "jcservo_fault",
        lint(&fault::FaultUnit::new(), "jcservo_fault"),
    );
    run(
        "jcservo_dac_master",
        lint(&dac::DacMaster::new(4).unwrap(), "jcservo_dac_master"),
    );
    run(
        "jcservo_dac",
        lint(&dac::DacControl::new(4, 0x0248).unwrap(), "jcservo_dac"),
    );
    let cfg = jcservo_model::config::CoreConfig::default();
    run(
        "jcservo_core",
        lint(&core::JcservoCore::new(&cfg).unwrap(), "jcservo_core"),
    );
    assert!(
        failures.is_empty(),
        "{} block(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
