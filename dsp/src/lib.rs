//! The jcservo control law as the TMS320C6713 runs it: `no_std`, `f32`, no heap.
//!
//! See `../shared/SPEC.md` §3–4 for the equations and sign conventions.
#![no_std]

pub mod controller;
pub mod dob;
pub mod jctoc;
pub mod output;
pub mod params;
pub mod pd;
pub mod sensor;
pub mod toc2;
