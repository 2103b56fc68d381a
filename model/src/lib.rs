//! # jcservo-model
//!
//! A fast, bit-exact, cycle-accurate model of the jcservo FPGA core
//! (`jcservo_core`, SPEC §2). Every block here has a rust-hdl twin of the same
//! name in `jcservo-hdl`, and the two are proven equal cycle by cycle.
//!
//! Convention: `Block::step(&mut self, &BlockIn) -> BlockOut` returns the
//! outputs *during* the current clock cycle (a function of the registers and
//! the inputs) and then advances every register by one rising edge of `clk`.
//! Reset is synchronous and active high (`rst` is an ordinary input).
//!
//! This crate also holds the validated generator configuration ([`config`])
//! that every other layer shares, and re-exports the register map — the
//! single source of truth for the HDL, the docs and the C header, which lives
//! in its own `no_std` crate `jcservo-regs` — as [`regs`], so
//! `jcservo_model::regs::X` keeps working.

#![warn(unreachable_pub)]
pub mod config;
/// The register map (the `jcservo-regs` crate), re-exported.
pub use jcservo_regs as regs;
pub mod trace;

pub mod dac;
pub mod divider;
pub mod emif;
pub mod encoder;
pub mod event;
pub mod fault;
pub mod filter;
pub mod params;
pub mod quad;
pub mod sampler;
pub mod timer;
pub mod velocity;

pub mod core;
pub mod cycle;
