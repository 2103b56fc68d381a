//! Velocity estimator: M-method and M/T-method, Q16.16 counts per sample
//! period (SPEC §2 "Velocity"), with the sequential [`Divider`].
//!
//! # Timeline (C = capture cycle, S = `sample_div` = 2^s)
//!
//! The arithmetic is pipelined so that every register stage holds at most
//! one adder/comparator (for Fmax ≥ 90 MHz on an iCE40 HX8K). The
//! operand and result stages are free-running registers computed from
//! registers that are stable between captures; only the one-bit strobes
//! below carry the timing.
//!
//! ```text
//! cycle     C      C+1    C+2    C+3    C+4 .. C+35  C+36   C+37   C+38   C+39   C+40
//! capture ‾‾|‾‾‾‾‾|____________________________________________________________________
//!           latch P_k, E_k, T_k, vel_mode (inputs in C)
//! stage 1   ______ Δp, had_edge, E_k−E_{k−1}, T_k−E_k (regs, valid from C+2)
//! stage 2   _____________ |Δp|, sign, divisor, V_M (valid from C+3)
//! start     ____________________|‾‾‾‾‾|____________________________________________  divider
//! busy      __________________________|‾‾ 32 cycles ‾‾|________________________________
//! div done  __________________________________________|‾‾‾‾‾|__________________________
//! stage R1  ______________________________________________ m = saturated q (from C+37)
//! stage R2  ______________________________________________ |V_MT| < m, −m, −|V_MT| (from C+38)
//! update    ________________________________________________________|‾‾‾‾‾|____________  V_MT, idle, ref
//! done      _______________________________________________________________|‾‾‾‾‾|_____  velocity reg
//! velocity  ======== V_{k-1} ===================================================|= V_k =
//! ```
//!
//! The result is published at the edge ending cycle C+39 (`done`), i.e. it
//! is visible from cycle C + [`PUBLISH_LATENCY`] = C+40
//! (= [`OPERAND_STAGES`] + [`DIV_LATENCY`] + [`RESULT_STAGES`] + 1).
//! Captures must be at least `PUBLISH_LATENCY` cycles apart (the sampler
//! guarantees S ≥ 64).
//!
//! [`DIV_LATENCY`]: crate::divider::DIV_LATENCY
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

use crate::divider::{Divider, DividerIn, DividerOut};
use crate::params::{check_standstill_periods, check_vel_count_bits, SamplerParamError};
use crate::timer::SampleTimer;

mod fast;

// ---------------------------------------------------------------------------
// Ports
// ---------------------------------------------------------------------------

/// Cycles from the capture cycle to the divider's `start` cycle (two operand
/// register stages, then the start strobe).
pub const OPERAND_STAGES: u32 = 3;

/// Cycles from the divider's `done` cycle to the estimator's `done` cycle
/// (saturation, comparison, state update).
pub const RESULT_STAGES: u32 = 3;

/// Cycles from the capture cycle to the first cycle showing the new velocity.
pub const PUBLISH_LATENCY: u32 = OPERAND_STAGES + crate::divider::DIV_LATENCY + RESULT_STAGES + 1;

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
    /// One-cycle pulse (cycle C+39): `velocity` and the sampler's snapshots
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
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VelocityEstimator {
    shift: u32,
    standstill: u32,
    mag_bits: u32,
    // capture registers
    cap_pos: u32,
    cap_edge: u32,
    cap_tick: u32,
    cap_mode: bool,
    prev_pos: u32,
    prev_edge: u32,
    // strobes: capture delayed by 1, 2, 3 (= divider start) cycles
    st1: bool,
    st2: bool,
    st3: bool,
    // operand stage 1 (free-running)
    dp: u32,
    had_edge: bool,
    de: u32,
    dt: u32,
    // operand stage 2 (free-running)
    mag_dp: u32,
    dp_neg: bool,
    divisor: u32,
    v_m: I16F16,
    // operand stage 3 (free-running)
    edge_ovf: bool,
    // result stages (free-running) and strobes: divider done delayed 1, 2, 3
    mag: u32,
    lt: bool,
    idle_hit: bool,
    neg_mag: u32,
    neg_vmt: u32,
    dn1: bool,
    dn2: bool,
    dn3: bool,
    // M/T state (sign and magnitude of V_MT)
    vmt_neg: bool,
    vmt_mag: u32,
    vmt_sig: I16F16,
    idle: u32,
    ref_valid: bool,
    velocity: I16F16,
    div: Divider,
}

/// `neg ? neg_value : value` as Q16.16 bits (a mux; `neg_value` is the
/// precomputed two's complement of `value`, a magnitude ≤ 2³¹ − 1).
#[inline]
fn pick(neg: bool, value: u32, neg_value: u32) -> I16F16 {
    I16F16::from_bits(if neg { neg_value } else { value } as i32)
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
        Ok(VelocityEstimator::zeroed(
            16 + sample_div.trailing_zeros(),
            standstill_periods,
            vel_count_bits - 1,
            Divider::new(),
        ))
    }

    /// Every register 0 (power-up and reset state).
    fn zeroed(shift: u32, standstill: u32, mag_bits: u32, div: Divider) -> VelocityEstimator {
        VelocityEstimator {
            shift,
            standstill,
            mag_bits,
            cap_pos: 0,
            cap_edge: 0,
            cap_tick: 0,
            cap_mode: false,
            prev_pos: 0,
            prev_edge: 0,
            st1: false,
            st2: false,
            st3: false,
            dp: 0,
            had_edge: false,
            de: 0,
            dt: 0,
            mag_dp: 0,
            dp_neg: false,
            divisor: 0,
            v_m: I16F16::ZERO,
            edge_ovf: false,
            mag: 0,
            lt: false,
            idle_hit: false,
            neg_mag: 0,
            neg_vmt: 0,
            dn1: false,
            dn2: false,
            dn3: false,
            vmt_neg: false,
            vmt_mag: 0,
            vmt_sig: I16F16::ZERO,
            idle: 0,
            ref_valid: false,
            velocity: I16F16::ZERO,
            div,
        }
    }

    /// Outputs during this cycle, then one rising clock edge.
    #[inline]
    pub fn step(&mut self, i: &VelocityIn) -> VelocityOut {
        // --- combinational: divider operands (an AND and a mux) ---
        let n = if self.had_edge { self.mag_dp } else { 1 };
        let n = n & ((1u32 << self.mag_bits) - 1);
        let d = self.div.step(&DividerIn {
            rst: i.rst,
            start: self.st3,
            dividend: (n as u64) << self.shift,
            divisor: self.divisor,
        });
        let out = VelocityOut {
            done: self.dn3,
            velocity: self.velocity,
            cap_position: self.cap_pos,
            cap_edge_time: self.cap_edge,
            cap_tick_time: self.cap_tick,
        };

        // --- registers ---
        if i.rst {
            let div = std::mem::take(&mut self.div);
            *self = VelocityEstimator::zeroed(self.shift, self.standstill, self.mag_bits, div);
            return out;
        }
        // result stage R2 (from the present registers): one comparator each
        let lt = self.vmt_mag < self.mag;
        let idle_hit = self.idle >= self.standstill - 1;
        let neg_mag = self.mag.wrapping_neg();
        let neg_vmt = self.vmt_mag.wrapping_neg();
        // publish (dn3): a mux
        if self.dn3 {
            self.velocity = if self.cap_mode {
                self.vmt_sig
            } else {
                self.v_m
            };
        }
        // M/T state update (dn2), from the result stages
        if self.dn2 {
            self.update_mt();
        }
        self.lt = lt;
        self.idle_hit = idle_hit;
        self.neg_mag = neg_mag;
        self.neg_vmt = neg_vmt;
        self.advance(i, &d);
        out
    }

    /// The M/T state update at `dn2`, from the present result stages: an
    /// edge window takes the new magnitude (or re-arms the reference), a
    /// no-edge window decays it or hits the standstill timeout.
    #[inline]
    fn update_mt(&mut self) {
        if self.had_edge {
            self.idle = 0;
            if self.ref_valid {
                self.vmt_neg = self.dp_neg;
                self.vmt_mag = self.mag;
                self.vmt_sig = pick(self.dp_neg, self.mag, self.neg_mag);
            } else {
                self.vmt_neg = false;
                self.vmt_mag = 0;
                self.vmt_sig = I16F16::ZERO;
            }
            self.ref_valid = true;
        } else if self.idle_hit {
            self.idle = self.standstill;
            self.ref_valid = false;
            self.vmt_neg = false;
            self.vmt_mag = 0;
            self.vmt_sig = I16F16::ZERO;
        } else {
            self.idle += 1;
            if self.lt {
                self.vmt_sig = pick(self.vmt_neg, self.vmt_mag, self.neg_vmt);
            } else {
                self.vmt_mag = self.mag;
                self.vmt_sig = pick(self.vmt_neg, self.mag, self.neg_mag);
            }
        }
    }

    /// Result stage R1, the operand stages, the capture and the strobes: the
    /// pipeline registers below the M/T state, each from the present values.
    #[inline]
    fn advance(&mut self, i: &VelocityIn, d: &DividerOut) {
        // result stage R1: saturation (a mux)
        let sat = d.overflow || d.quotient > VEL_SAT || self.edge_ovf;
        self.mag = if sat { VEL_SAT } else { d.quotient };
        // operand stage 3
        self.edge_ovf = self.had_edge && (self.mag_dp >> self.mag_bits) != 0;
        // operand stage 2: one negation; M saturation (a mux)
        let dps = self.dp as i32;
        self.mag_dp = dps.unsigned_abs();
        self.dp_neg = dps < 0;
        self.divisor = if self.had_edge { self.de } else { self.dt };
        self.v_m = Self::m_velocity(dps);
        // operand stage 1: one subtractor / comparator each
        self.dp = self.cap_pos.wrapping_sub(self.prev_pos);
        self.had_edge = self.cap_edge != self.prev_edge;
        self.de = self.cap_edge.wrapping_sub(self.prev_edge);
        self.dt = self.cap_tick.wrapping_sub(self.cap_edge);
        // capture
        if i.capture {
            self.prev_pos = self.cap_pos;
            self.prev_edge = self.cap_edge;
            self.cap_pos = i.position;
            self.cap_edge = i.edge_time;
            self.cap_tick = i.now;
            self.cap_mode = i.vel_mode;
        }
        // strobes
        self.dn3 = self.dn2;
        self.dn2 = self.dn1;
        self.dn1 = d.done;
        self.st3 = self.st2;
        self.st2 = self.st1;
        self.st1 = i.capture;
    }

    /// The M velocity of a count change (saturating Q16.16).
    #[inline]
    fn m_velocity(dps: i32) -> I16F16 {
        if dps > 32767 {
            I16F16::MAX
        } else if dps < -32768 {
            I16F16::MIN
        } else {
            I16F16::from_bits(dps << 16)
        }
    }

    /// The published velocity register (the `velocity` output).
    #[inline]
    pub fn velocity_reg(&self) -> I16F16 {
        self.velocity
    }

    /// Last M/T value (register), for traces.
    pub fn mt_velocity(&self) -> I16F16 {
        self.vmt_sig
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
