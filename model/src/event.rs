//! Fast-forward convention shared by every block: `next_event` / `skip`.
//!
//! Most cycles of the core change nothing but free-running counters. Every
//! block therefore says, for inputs held constant, how many cycles it can be
//! jumped over, and jumps them in closed form:
//!
//! ```text
//!  cycle        0     1     2   ...  E-1 │  E
//!  inputs       i     i     i   ...   i  │  i
//!  outputs      o     o     o   ...   o  │  may differ
//!               └────── E = next_event(i) ┘
//!  skip(i, n), n < E  ==  n × step(i)      (registers bit-identical)
//! ```
//!
//! # Rules (every block, `next_event(&self, &In) -> u64`, `skip(&mut self, &In, n)`)
//!
//! * `E = next_event(i) ≥ 1` counts the cycles, starting with the current
//!   one, whose outputs equal the current cycle's when the block is stepped
//!   with `i` every cycle. The few outputs that are free-running counters
//!   are exempt and say so in their block's docs (the encoder's `now`).
//!   `E` is a lower bound: a block may report 1 ("step me") whenever it is
//!   busy in a way it does not jump, and [`NEVER`] when it is at rest.
//! * `skip(i, n)` with `n < E` leaves every register exactly as `n` calls
//!   of `step(i)` would; it panics with
//!   `"skip: n must be below next_event = E, got n"` otherwise.
//! * A block may report 1 whenever its `rst` input is high (most do; the
//!   quadrature decoder, whose `rst` is also the encoder's arming hold,
//!   jumps it). The core handles a held reset as a whole (its state reaches a fixed point
//!   after a few cycles, see [`crate::core::JcservoCore::advance`]).

/// `next_event` of a block at rest: no output changes for any number of
/// cycles while the inputs stay as they are.
pub const NEVER: u64 = u64::MAX;

/// Panics with the [module](self) message unless `n < e`.
#[inline]
#[track_caller]
pub(crate) fn check_skip(n: u64, e: u64) {
    assert!(n < e, "skip: n must be below next_event = {e}, got {n}");
}
