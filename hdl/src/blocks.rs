//! The catalogue of jcservo's blocks: every rust-hdl description with its
//! model twin, the module it becomes inside the emitted core, and the tests
//! that prove it.
//!
//! ```text
//!   ALL: [Info]  ── metadata: name, model file, description file, core module, tests
//!   for_each(v)  ── the same blocks, built with the core's default
//!                   configuration, handed to a Visit (generic over the block type)
//! ```
//!
//! The emit, simulation, formal and t = 0 tests iterate [`for_each`], so a
//! block added here gets every one of them; `docs/blocks.md` is
//! [`markdown_table`] (a test keeps the two equal), and another test checks
//! that every file this catalogue names exists and that each description
//! file in `hdl/src/` is catalogued.
//!
//! Every block is built as the default core builds it
//! ([`CoreConfig::default`]), so the blocks tested alone are the ones that
//! ship.

use jcservo_model::config::CoreConfig;
use rust_hdl::prelude::Block;

use crate::emit::docs::{field_docs, FieldDocs};
use crate::harness::Clocked;

use crate::{core, dac, divider, emif, encoder, fault, filter, quad, sampler, timer, velocity};

/// One catalogued block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Info {
    /// Short name; a test emits the block alone as `jcservo_<name>`.
    pub name: &'static str,
    /// What the block does, in one line.
    pub summary: &'static str,
    /// Its model twin, relative to the workspace root.
    pub model: &'static str,
    /// Its rust-hdl description, relative to the workspace root.
    pub description: &'static str,
    /// The description's struct (`FaultUnit`).
    pub ty: &'static str,
    /// The description file's text (a test checks it is `description`'s):
    /// where the emitter reads the fields' docs from.
    pub source: &'static str,
    /// Where it sits in `jcservo_core`: the rust-hdl path of its first
    /// instance below the core (`encoder.fa`; `""` for the core itself).
    /// The module there is named after the block ([`Info::core_module`]).
    pub path: &'static str,
    /// The catalogued blocks it instantiates (by name).
    pub parts: &'static [&'static str],
    /// The test files that prove it, relative to the workspace root (beyond
    /// the catalogue-wide emit, simulation, formal and t = 0 tests).
    pub tests: &'static [&'static str],
}

/// Every block, leaves first, the core last.
pub const ALL: &[Info] = &[
    Info {
        name: "filter",
        ty: "EncFilter",
        source: include_str!("filter.rs"),
        summary: "2-flip-flop synchroniser and glitch filter of one encoder channel",
        model: "model/src/filter.rs",
        description: "hdl/src/filter.rs",
        path: "encoder.fa",
        parts: &[],
        tests: &["hdl/tests/filter_next.rs", "hdl/tests/encoder_equiv.rs"],
    },
    Info {
        name: "quad",
        ty: "QuadDecoder",
        source: include_str!("quad.rs"),
        summary: "×4 quadrature decoder with illegal-transition and overspeed flags",
        model: "model/src/quad.rs",
        description: "hdl/src/quad.rs",
        path: "encoder.quad",
        parts: &[],
        tests: &["hdl/tests/encoder_equiv.rs"],
    },
    Info {
        name: "encoder",
        ty: "Encoder",
        source: include_str!("encoder.rs"),
        summary: "filters, decoder, 32-bit position, cycle time `now`, EDGE_TIME",
        model: "model/src/encoder.rs",
        description: "hdl/src/encoder.rs",
        path: "encoder",
        parts: &["filter", "quad"],
        tests: &["hdl/tests/encoder_equiv.rs"],
    },
    Info {
        name: "timer",
        ty: "SampleTimer",
        source: include_str!("timer.rs"),
        summary: "sample-period counter and its capture pulse",
        model: "model/src/timer.rs",
        description: "hdl/src/timer.rs",
        path: "sampler.timer",
        parts: &[],
        tests: &["hdl/tests/sampler_equiv.rs"],
    },
    Info {
        name: "divider",
        ty: "Divider",
        source: include_str!("divider.rs"),
        summary: "sequential restoring divider, 64 / 32 → 32 bits",
        model: "model/src/divider.rs",
        description: "hdl/src/divider.rs",
        path: "sampler.est.div",
        parts: &[],
        tests: &["hdl/tests/sampler_equiv.rs"],
    },
    Info {
        name: "velocity",
        ty: "VelocityEstimator",
        source: include_str!("velocity.rs"),
        summary: "M and M/T velocity estimator, Q16.16 counts per period",
        model: "model/src/velocity.rs",
        description: "hdl/src/velocity.rs",
        path: "sampler.est",
        parts: &["divider"],
        tests: &["hdl/tests/sampler_equiv.rs"],
    },
    Info {
        name: "sampler",
        ty: "Sampler",
        source: include_str!("sampler.rs"),
        summary: "timer, estimator, coherent tick snapshot and `dsp_irq`",
        model: "model/src/sampler.rs",
        description: "hdl/src/sampler.rs",
        path: "sampler",
        parts: &["timer", "velocity"],
        tests: &["hdl/tests/sampler_equiv.rs"],
    },
    Info {
        name: "emif",
        ty: "EmifRegs",
        source: include_str!("emif.rs"),
        summary: "C6713 EMIF slave and the register bank",
        model: "model/src/emif.rs",
        description: "hdl/src/emif.rs",
        path: "regs",
        parts: &[],
        tests: &["hdl/tests/emif_equiv.rs", "hdl/tests/dac_system_equiv.rs"],
    },
    Info {
        name: "fault",
        ty: "FaultUnit",
        source: include_str!("fault.rs"),
        summary: "watchdog, fault latch, sticky status, arming, `drv_pump`, `dac_clr_n`",
        model: "model/src/fault.rs",
        description: "hdl/src/fault.rs",
        path: "fault",
        parts: &[],
        tests: &["hdl/tests/fault_equiv.rs"],
    },
    Info {
        name: "dac_master",
        ty: "DacMaster",
        source: include_str!("dac.rs"),
        summary: "24-bit SPI frame shifter of the AD5761R",
        model: "model/src/dac.rs",
        description: "hdl/src/dac.rs",
        path: "dac.master",
        parts: &[],
        tests: &["hdl/tests/dac_equiv.rs"],
    },
    Info {
        name: "dac",
        ty: "DacControl",
        source: include_str!("dac.rs"),
        summary: "which DAC frame to send: init, clamped code, midscale on a fault",
        model: "model/src/dac.rs",
        description: "hdl/src/dac.rs",
        path: "dac",
        parts: &["dac_master"],
        tests: &["hdl/tests/dac_equiv.rs", "hdl/tests/dac_system_equiv.rs"],
    },
    Info {
        name: "core",
        ty: "JcservoCore",
        source: include_str!("core.rs"),
        summary: "`jcservo_core`: power-on reset and the blocks wired per SPEC §2",
        model: "model/src/core.rs",
        description: "hdl/src/core.rs",
        path: "",
        parts: &["encoder", "sampler", "emif", "fault", "dac"],
        tests: &[
            "tests/tests/core_equiv.rs",
            "tests/tests/core_hdl.rs",
            "tests/tests/core_mutants.rs",
            "hdl/tests/core_power_on.rs",
        ],
    },
];

impl Info {
    /// The module it is emitted as inside `jcservo_core`, named after the
    /// block: `jcservo_core_<name>` (`jcservo_core` for the core). Its file
    /// is `<module>.v` / `<module>.vhd` in `jcservo gen`'s bundle.
    pub fn core_module(&self) -> String {
        if self.path.is_empty() {
            crate::flow::core_io::TOP.to_string()
        } else {
            format!("{}_{}", crate::flow::core_io::TOP, self.name)
        }
    }
}

/// The module names of the emitted core: `(path, module)` of every
/// catalogued block below the core, for [`crate::emit::emit_all_named`].
pub fn core_module_names() -> Vec<(&'static str, String)> {
    ALL.iter()
        .filter(|i| !i.path.is_empty())
        .map(|i| (i.path, i.core_module()))
        .collect()
}

/// The field docs of every catalogued block of the core, by its path
/// below the core (`""`: the core), for [`crate::emit::emit_all_named`].
pub fn core_field_docs() -> Result<Vec<(&'static str, FieldDocs)>, String> {
    ALL.iter()
        .map(|i| {
            let d = field_docs(i.source, i.ty).map_err(|e| format!("{}: {e}", i.description))?;
            Ok((i.path, d))
        })
        .collect()
}

/// The catalogue entry named `name`.
pub fn get(name: &str) -> Option<&'static Info> {
    ALL.iter().find(|i| i.name == name)
}

/// What [`for_each`] hands every block to.
pub trait Visit {
    /// Called once per catalogued block, in [`ALL`]'s order.
    fn block<B: Block + Clocked + 'static>(&mut self, info: &'static Info, block: B);
}

/// Builds every catalogued block with `cfg`'s parameters (as
/// [`core::JcservoCore::new`] builds them) and hands each to `v`.
pub fn for_each_with(cfg: &CoreConfig, v: &mut impl Visit) {
    const OK: &str = "a validated CoreConfig satisfies every block";
    cfg.validate().expect(OK);
    let info = |name| get(name).expect("the name is catalogued");
    let vel_bits = u32::from(cfg.vel_count_bits);
    let overspeed = u32::from(cfg.filter_len) + 2;
    v.block(
        info("filter"),
        filter::EncFilter::new(cfg.filter_len).expect(OK),
    );
    v.block(info("quad"), quad::QuadDecoder::new(overspeed).expect(OK));
    v.block(
        info("encoder"),
        encoder::Encoder::new(cfg.filter_len).expect(OK),
    );
    v.block(
        info("timer"),
        timer::SampleTimer::new(cfg.sample_div).expect(OK),
    );
    v.block(info("divider"), divider::Divider::new());
    let est = velocity::VelocityEstimator::new(cfg.sample_div, cfg.standstill_periods, vel_bits);
    v.block(info("velocity"), est.expect(OK));
    let sampler = sampler::Sampler::new(
        cfg.sample_div,
        cfg.irq_cycles,
        cfg.standstill_periods,
        vel_bits,
    );
    v.block(info("sampler"), sampler.expect(OK));
    v.block(info("emif"), emif::EmifRegs::new());
    v.block(
        info("fault"),
        fault::FaultUnit::with_pump(cfg.pump_half_period).expect(OK),
    );
    v.block(
        info("dac_master"),
        dac::DacMaster::new(cfg.sclk_div).expect(OK),
    );
    let dac = dac::DacControl::new(cfg.sclk_div, cfg.dac_ctrl_word);
    v.block(info("dac"), dac.expect(OK));
    v.block(info("core"), core::JcservoCore::new(cfg).expect(OK));
}

/// [`for_each_with`] the default core configuration.
pub fn for_each(v: &mut impl Visit) {
    for_each_with(&CoreConfig::default(), v)
}

/// The catalogue as a Markdown table (the body of `docs/blocks.md`).
pub fn markdown_table() -> String {
    let code = |s: &str| format!("`{s}`");
    let list = |v: &[&str]| v.iter().map(|s| code(s)).collect::<Vec<_>>().join(", ");
    let mut t = String::from(
        "| block | what it does | model | description | emitted as | parts | tests |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for i in ALL {
        t += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            i.name,
            i.summary,
            code(i.model),
            code(i.description),
            code(&format!("{}.v/.vhd", i.core_module())),
            list(i.parts),
            list(i.tests)
        );
    }
    t
}
