//! Velocity estimator: M-method and M/T-method, Q16.16 counts per sample
//! period (SPEC §2 "Velocity"), with the sequential [`Divider`].
//!
//! # Timeline (C = capture cycle, S = `sample_div` = 2^s)
//!
//! ```text
//! cycle     C        C+1      C+2 ... C+33     C+34     C+35
//! capture ‾‾|‾‾‾‾‾‾‾|_____________________________________________
//!           latch P_k, E_k, T_k, vel_mode      (from the inputs in C)
//! start     ________|‾‾‾‾‾‾‾|_____________________________________  divider
//! busy      _________________|‾‾‾‾‾‾‾‾‾‾‾‾‾‾‾|____________________  32 cycles
//! done      _________________________________|‾‾‾‾‾‾‾|____________  rule applied
//! velocity  ======== V_{k-1} ========================|==== V_k =====
//! ```
//!
//! The result is published at the edge ending cycle C+34, i.e. it is visible
//! from cycle C + [`PUBLISH_LATENCY`] = C+35. Captures must be at least
//! `PUBLISH_LATENCY` cycles apart (the sampler guarantees S ≥ 64).
//!
//! # Exact rule
//!
//! At capture k the block latches `P_k = position`, `E_k = edge_time`,
//! `T_k = now` and `vel_mode`, keeping `P_{k−1}`, `E_{k−1}` of the previous
//! capture (all 0 after reset). All arithmetic is on the 32-bit wrapping
//! values:
//!
//! * `Δp = P_k − P_{k−1}` as i32; `had_edge = (E_k ≠ E_{k−1})` — a window
//!   "had an edge" iff the last-edge timestamp moved. No edge pulse is
//!   needed, and the DSP can reproduce the rule bit for bit from the snapshot
//!   registers (POSITION, EDGE_TIME, TICK_TIME) alone (`tests/velocity_rule.rs`
//!   does exactly that). (An edge exactly 2³² cycles
//!   after the previous one, or at `now = 0` right after reset, is not seen.)
//! * **M:** `V_M = Δp · 2¹⁶`, saturated to `i32::MIN` / `i32::MAX` when
//!   `Δp ∉ [−32768, 32767]`.
//! * **M/T:** one unsigned division `q = ⌊n · 2^(16+s) / d⌋` (truncation of
//!   the magnitude toward zero) with
//!   - edge window: `n = |Δp|`, `d = E_k − E_{k−1}` (cycles between the last
//!     edges of the two windows),
//!   - no-edge window: `n = 1`, `d = T_k − E_k` (cycles since the last edge),
//!     i.e. `q` is the decay bound S/(cycles since the last edge).
//!
//!   The magnitude `m = q` saturates to `2³¹ − 1` when the divider overflows
//!   (`q ≥ 2³²` or `d = 0`), when `q ≥ 2³¹`, or in an edge window when
//!   `|Δp| ≥ 2^(vel_count_bits−1)` (Δp does not fit `vel_count_bits` signed
//!   bits; the divider numerator then holds `|Δp| mod 2^(vel_count_bits−1)`,
//!   overridden by the saturation). The registers `V_MT` (last M/T value,
//!   reset 0), `idle` (consecutive no-edge windows, reset 0) and `ref`
//!   (E_{k−1} is a real edge, reset 0) then update:
//!   - edge window: `V_MT = ref ? sign(Δp)·m : 0`; `idle = 0`; `ref = 1`.
//!   - no-edge window: `idle = min(idle + 1, standstill_periods)`; if `idle`
//!     reaches `standstill_periods`: `V_MT = 0`, `ref = 0` (the standstill
//!     timeout; the next edge window re-arms the reference and reads 0);
//!     else `V_MT = sign(V_MT)·min(|V_MT|, m)` — the decay: the magnitude
//!     never exceeds S/(cycles since the last edge).
//! * `velocity = vel_mode ? V_MT : V_M` (vel_mode as latched at capture). The
//!   M/T state is updated every period in both modes, so switching modes
//!   yields a valid value at the next tick.
//!
//! # Error bounds (first principles; asserted by `tests/velocity_bounds.rs`)
//!
//! Let `x(t) = θ(t)·2¹⁸/2π` be the continuous count, the encoder reporting
//! `⌊x⌋` sampled each cycle and `edge_time` = the first cycle showing a new
//! count (a constant pipeline latency shifts every timestamp equally and
//! cancels).
//!
//! * **M** (count quantisation): `Δp = ⌊x(T_k)⌋ − ⌊x(T_{k−1})⌋`, so
//!   `|V_M − v̄| < 1` count/period, where `v̄ = x(T_k) − x(T_{k−1})` is the
//!   mean velocity over the window (= ω·2¹⁸/2π·Ts at constant ω).
//! * **M/T** (edge-timing quantisation): a true crossing lies in `(E−1, E]`,
//!   so the true interval `Δt* ∈ (Δt − 1, Δt + 1)` with `Δt = E_k − E_{k−1}`,
//!   and the mean velocity between the crossings is exactly `Δp·S/Δt*`.
//!   Hence in an edge window
//!   `|V_MT − v̄*| < (|V_MT| + 2⁻¹⁶)/(Δt − 1) + 2⁻¹⁶` (the last term the
//!   truncation) — about `|v|/S` counts/period at speed (≥ 1 count/period),
//!   e.g. 0.046 at 100 rad/s versus 1 for M.
//!   In a no-edge window at constant speed the next crossing is after `T_k`,
//!   so `|v| < S/(T_k − E_k) ≤ m + 2⁻¹⁶`: the decay never cuts below the
//!   true speed by more than 2⁻¹⁶ and the error stays within the bound of
//!   the last edge window. After the timeout the reading is 0 and
//!   `|v| < 1/standstill_periods`.
//! * Under acceleration `a` (counts/period²) add `|a|·lag` with the lag from
//!   the centre of the measured interval to `T_k`: `S/2` cycles for M,
//!   `T_k − (E_{k−1} + E_k)/2 + 1` cycles for M/T (in periods).
//!
//! At the product point (2¹⁸ counts/rev, 90 MHz, S = 8192; v = 3.7975·ω
//! counts/period with ω in rad/s), constant speed:
//!
//! ```text
//!  ω rad/s   v counts/period   M bound   M/T bound (Δt ≈ max(S, S/v))   M/T measured max
//!   0.1          0.37975        < 1       3.3e-5                          1.3e-5
//!   1            3.7975         < 1       4.8e-4                          3.1e-4
//!  10           37.975          < 1       4.7e-3                          3.7e-3
//! 100          379.75           < 1       4.6e-2                          3.7e-2
//! ```

use fixed::types::I16F16;

use crate::divider::{Divider, DividerIn};
use crate::sampler::{check_standstill_periods, check_vel_count_bits, SamplerParamError};
use crate::timer::SampleTimer;

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Cycles from the capture cycle to the first cycle showing the new velocity.
pub const PUBLISH_LATENCY: u32 = crate::divider::DIV_LATENCY + 2;

/// Largest M/T magnitude, Q16.16 bits (saturation value).
pub const VEL_SAT: u32 = 0x7FFF_FFFF;

/// Estimator inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VelocityIn {
    /// Synchronous reset.
    pub rst: bool,
    /// One-cycle pulse closing the window (from [`SampleTimer`]).
    pub capture: bool,
    /// Encoder position (u32 bits of the wrapping i32 count).
    pub position: u32,
    /// Timestamp of the last counted edge.
    pub edge_time: u32,
    /// Free-running cycle timestamp.
    pub now: u32,
    /// 0: M-method, 1: M/T.
    pub vel_mode: bool,
}

/// Estimator outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VelocityOut {
    /// One-cycle pulse (cycle C+34): `velocity` and the sampler's snapshots
    /// take the new values at the end of this cycle.
    pub done: bool,
    /// Published velocity, Q16.16 counts per sample period (register).
    pub velocity: I16F16,
    /// `position` latched at the last capture.
    pub cap_position: u32,
    /// `edge_time` latched at the last capture.
    pub cap_edge_time: u32,
    /// `now` latched at the last capture.
    pub cap_tick_time: u32,
}

// ---------------------------------------------------------------------------
// Registers and cycle behaviour
// ---------------------------------------------------------------------------

/// Cycle model of the velocity estimator.
#[derive(Clone, Debug)]
pub struct VelocityEstimator {
    shift: u32,
    standstill: u32,
    mag_bits: u32,
    cap_pos: u32,
    cap_edge: u32,
    cap_tick: u32,
    cap_mode: bool,
    prev_pos: u32,
    prev_edge: u32,
    start: bool,
    vmt: I16F16,
    idle: u32,
    ref_valid: bool,
    velocity: I16F16,
    div: Divider,
}

/// Applies a sign to a magnitude ≤ 2³¹ − 1.
#[inline]
fn signed(neg: bool, mag: u32) -> I16F16 {
    let m = mag as i32;
    I16F16::from_bits(if neg { m.wrapping_neg() } else { m })
}

impl VelocityEstimator {
    /// `sample_div` power of two in 64..=2²⁴, `standstill_periods` ≥ 1 with
    /// (standstill_periods + 1)·sample_div ≤ 2³², `vel_count_bits` in
    /// 2..=min(32, 49 − log2(sample_div)). Power-up: every register 0.
    pub fn new(
        sample_div: u32,
        standstill_periods: u32,
        vel_count_bits: u32,
    ) -> Result<VelocityEstimator, SamplerParamError> {
        SampleTimer::new(sample_div)?;
        check_standstill_periods(sample_div, standstill_periods)?;
        check_vel_count_bits(sample_div, vel_count_bits)?;
        Ok(VelocityEstimator {
            shift: 16 + sample_div.trailing_zeros(),
            standstill: standstill_periods,
            mag_bits: vel_count_bits - 1,
            cap_pos: 0,
            cap_edge: 0,
            cap_tick: 0,
            cap_mode: false,
            prev_pos: 0,
            prev_edge: 0,
            start: false,
            vmt: I16F16::ZERO,
            idle: 0,
            ref_valid: false,
            velocity: I16F16::ZERO,
            div: Divider::new(),
        })
    }

    /// Outputs during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &VelocityIn) -> VelocityOut {
        // --- combinational: operands and the divider ---
        let dp = self.cap_pos.wrapping_sub(self.prev_pos) as i32;
        let had_edge = self.cap_edge != self.prev_edge;
        let mag_dp = dp.unsigned_abs();
        let num_ovf = (mag_dp >> self.mag_bits) != 0;
        let n = if had_edge { mag_dp } else { 1 };
        let n = n & ((1u32 << self.mag_bits) - 1);
        let divisor = if had_edge {
            self.cap_edge.wrapping_sub(self.prev_edge)
        } else {
            self.cap_tick.wrapping_sub(self.cap_edge)
        };
        let d = self.div.step(&DividerIn {
            rst: i.rst,
            start: self.start,
            dividend: (n as u64) << self.shift,
            divisor,
        });
        let out = VelocityOut {
            done: d.done,
            velocity: self.velocity,
            cap_position: self.cap_pos,
            cap_edge_time: self.cap_edge,
            cap_tick_time: self.cap_tick,
        };

        // --- registers ---
        if i.rst {
            let (shift, standstill, mag_bits) = (self.shift, self.standstill, self.mag_bits);
            *self = VelocityEstimator {
                shift,
                standstill,
                mag_bits,
                cap_pos: 0,
                cap_edge: 0,
                cap_tick: 0,
                cap_mode: false,
                prev_pos: 0,
                prev_edge: 0,
                start: false,
                vmt: I16F16::ZERO,
                idle: 0,
                ref_valid: false,
                velocity: I16F16::ZERO,
                div: std::mem::take(&mut self.div),
            };
            return out;
        }
        if d.done {
            let sat = d.overflow || (had_edge && num_ovf) || d.quotient > VEL_SAT;
            let m = if sat { VEL_SAT } else { d.quotient };
            let v_m = if dp > 32767 {
                I16F16::MAX
            } else if dp < -32768 {
                I16F16::MIN
            } else {
                I16F16::from_bits(dp << 16)
            };
            let vmt = if had_edge {
                self.idle = 0;
                let v = if self.ref_valid {
                    signed(dp < 0, m)
                } else {
                    I16F16::ZERO
                };
                self.ref_valid = true;
                v
            } else {
                let idle = self.idle + 1;
                if idle >= self.standstill {
                    self.idle = self.standstill;
                    self.ref_valid = false;
                    I16F16::ZERO
                } else {
                    self.idle = idle;
                    let neg = self.vmt < 0;
                    let old = self.vmt.to_bits().unsigned_abs();
                    signed(neg, old.min(m))
                }
            };
            self.vmt = vmt;
            self.velocity = if self.cap_mode { vmt } else { v_m };
        }
        if i.capture {
            self.prev_pos = self.cap_pos;
            self.prev_edge = self.cap_edge;
            self.cap_pos = i.position;
            self.cap_edge = i.edge_time;
            self.cap_tick = i.now;
            self.cap_mode = i.vel_mode;
        }
        self.start = i.capture;
        out
    }

    /// Last M/T value (register), for traces.
    pub fn mt_velocity(&self) -> I16F16 {
        self.vmt
    }

    /// Consecutive windows without an edge (saturating), for traces.
    pub fn idle_periods(&self) -> u32 {
        self.idle
    }

    /// `E_{k−1}` is a real edge (M/T reference valid), for traces.
    pub fn reference_valid(&self) -> bool {
        self.ref_valid
    }

    /// The divider, for traces.
    pub fn divider(&self) -> &Divider {
        &self.div
    }
}
