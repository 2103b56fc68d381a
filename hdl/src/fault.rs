//! `FaultUnit` in rust-hdl: watchdog, fault latch, sticky status bits,
//! saturating QUAD_ERRORS and `drv_enable`.
//!
//! Twin of `jcservo_model::fault::FaultUnit`; the exact rules (watchdog
//! silent periods, CLEAR vs simultaneous events, re-arming) are in the
//! model's module docs (including the registered WATCHDOG and the
//! two-stage trip comparison `wd_cmp` → `wd_due`).
//!
//! ```text
//!   wd_next_r ─┬─ hi > , hi >= ─► cmp_hgt_r, cmp_hge_r ─┐
//!   wd_q_r ────┴─ lo >=  ───────► cmp_lge_r ────────────┴─ hgt | hge & lge ─► wd_due_r ─► trip
//! ```
//!
//! The model's `wd_cmp` is `cmp_hgt | cmp_hge & cmp_lge` (a 32-bit `>=` split
//! into 16-bit halves: three 16-bit carry chains side by side, each from
//! flip-flops to a flip-flop).

use jcservo_model::params::{check_pump_half_period, PumpHalfPeriodError};
use jcservo_model::regs::{DAC_CLR_CYCLES, PUMP_HALF_PERIOD_DEFAULT};
use rust_hdl::prelude::*;

use crate::harness::Clocked;

/// Watchdog, fault latch, sticky status and QUAD_ERRORS.
#[derive(LogicBlock)]
pub struct FaultUnit {
    // ---- ports ----
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous reset, active high.
    pub rst: Signal<In, Bit>,
    /// Sample tick pulse.
    pub tick: Signal<In, Bit>,
    /// CONTROL.OUT_EN.
    pub out_en: Signal<In, Bit>,
    /// CONTROL.QERR_FAULT.
    pub qerr_fault: Signal<In, Bit>,
    /// Illegal-transition pulse.
    pub qerr: Signal<In, Bit>,
    /// Overspeed pulse.
    pub overspeed: Signal<In, Bit>,
    /// Pulse: DAC_CODE written.
    pub dac_code_wr: Signal<In, Bit>,
    /// Pulse: CONTROL written with CLEAR = 1.
    pub clear: Signal<In, Bit>,
    /// Pulse: CONTROL written.
    pub control_wr: Signal<In, Bit>,
    /// WATCHDOG register.
    pub watchdog: Signal<In, Bits<32>>,
    /// STATUS.FAULT.
    pub fault: Signal<Out, Bit>,
    /// STATUS.QUAD_ERR.
    pub quad_err: Signal<Out, Bit>,
    /// STATUS.WDT_TRIP.
    pub wdt_trip: Signal<Out, Bit>,
    /// STATUS.OVERSPEED.
    pub overspeed_sticky: Signal<Out, Bit>,
    /// QUAD_ERRORS.
    pub quad_errors: Signal<Out, Bits<32>>,
    /// Servo-on: the `armed` flip-flop.
    pub drv_enable: Signal<Out, Bit>,
    /// Output armed.
    pub armed: Signal<Out, Bit>,
    /// `armed` after this edge (combinational: the DAC decides with it).
    pub arm_next: Signal<Out, Bit>,
    /// Charge-pump drive enable: toggles every `pump_half` cycles while armed.
    pub drv_pump: Signal<Out, Bit>,
    /// DAC CLEAR, active low: low for 16 cycles from the cycle the drive disarms.
    pub dac_clr_n: Signal<Out, Bit>,
    // ---- registers ----
    /// STATUS.FAULT: latched fault (watchdog trip, or QUAD_ERR with QERR_FAULT).
    fault_r: DFF<Bit>,
    /// STATUS.QUAD_ERR: an illegal transition was seen (sticky until CLEAR).
    quad_err_r: DFF<Bit>,
    /// STATUS.WDT_TRIP: the watchdog tripped (sticky until CLEAR).
    wdt_trip_r: DFF<Bit>,
    /// STATUS.OVERSPEED: an overspeed change was seen (sticky until CLEAR).
    overspeed_r: DFF<Bit>,
    /// QUAD_ERRORS: saturating count of illegal transitions (zeroed by CLEAR).
    quad_errors_r: DFF<Bits<32>>,
    /// STATUS.ARMED: the drive is enabled (`drv_enable`) and DAC_CODE writes reach the DAC.
    armed_r: DFF<Bit>,
    /// Silent watchdog periods so far + 1 (the model's `wd_count + 1`), in sample periods.
    wd_next_r: DFF<Bits<32>>,
    /// WATCHDOG, registered: the trip threshold in sample periods.
    wd_q_r: DFF<Bits<32>>,
    /// The watchdog runs: ARMED and WATCHDOG ≠ 0 in the cycle before.
    ///
    /// One flip-flop so the 32 watchdog-counter flops do not load `armed_r`.
    wd_run_r: DFF<Bit>,
    /// `wd_next_r[31:16]` > `wd_q_r[31:16]` (part of the model's `wd_cmp`).
    ///
    /// The model's `wd_cmp` is `cmp_hgt | cmp_hge & cmp_lge`: `wd_next ≥ WATCHDOG` in halves.
    cmp_hgt_r: DFF<Bit>,
    /// `wd_next_r[31:16]` ≥ `wd_q_r[31:16]` (part of the model's `wd_cmp`).
    cmp_hge_r: DFF<Bit>,
    /// `wd_next_r[15:0]` ≥ `wd_q_r[15:0]` (part of the model's `wd_cmp`).
    cmp_lge_r: DFF<Bit>,
    /// The model's `wd_due`: the silent count has reached WATCHDOG − 1; a silent tick trips.
    wd_due_r: DFF<Bit>,
    /// A DAC_CODE write (or the arming) was seen in the current watchdog period.
    wd_seen_r: DFF<Bit>,
    /// Armed cycles since the last `drv_pump` toggle.
    pump_cnt: DFF<Bits<16>>,
    /// The `drv_pump` level: toggles every `pump_half` armed cycles, 0 when disarmed.
    pump_r: DFF<Bit>,
    /// `dac_clr_n` is low (the DAC CLEAR pulse after a disarm is running).
    clr_on: DFF<Bit>,
    /// Cycles of the DAC CLEAR pulse so far.
    clr_cnt: DFF<Bits<4>>,
    // ---- parameters ----
    /// Last count of a `drv_pump` half period (pump_half_period − 1).
    pump_last: Constant<Bits<16>>,
    /// Last count of the DAC CLEAR pulse (DAC_CLR_CYCLES − 1 = 15).
    clr_last: Constant<Bits<4>>,
    // ---- locals ----
    /// The `drv_enable` level, straight from the ARMED flip-flop `armed_r`.
    en: Signal<Local, Bit>,
    /// ARMED after this edge: cleared by reset, fault or !OUT_EN, set by a CONTROL write.
    armed_nx: Signal<Local, Bit>,
    /// The watchdog trips at this tick: a whole period with no DAC_CODE write, count due.
    trip: Signal<Local, Bit>,
    /// STATUS.FAULT after this edge: (FAULT & !CLEAR) | trip | (qerr & QERR_FAULT).
    fault_next: Signal<Local, Bit>,
    /// QUAD_ERRORS before this cycle's increment: 0 on CLEAR, else the count.
    qe_base: Signal<Local, Bits<32>>,
    /// WATCHDOG bits 31:16 (`wd_q_r`).
    w_hi: Signal<Local, Bits<16>>,
    /// WATCHDOG bits 15:0 (`wd_q_r`).
    w_lo: Signal<Local, Bits<16>>,
    /// Silent count + 1, bits 31:16 (`wd_next_r`).
    n_hi: Signal<Local, Bits<16>>,
    /// Silent count + 1, bits 15:0 (`wd_next_r`).
    n_lo: Signal<Local, Bits<16>>,
    /// `wd_due_r`: a silent tick now trips the watchdog.
    wd_due: Signal<Local, Bit>,
}

impl FaultUnit {
    /// A new fault unit with the default `drv_pump` half period
    /// (registers at power-up 0; apply `rst`).
    pub fn new() -> FaultUnit {
        FaultUnit::with_pump(PUMP_HALF_PERIOD_DEFAULT).expect("the default half period is valid")
    }

    /// A new fault unit whose `drv_pump` toggles every `pump_half` armed
    /// cycles (1..=65536).
    pub fn with_pump(pump_half: u32) -> Result<FaultUnit, PumpHalfPeriodError> {
        let pump_half = check_pump_half_period(pump_half)?;
        Ok(FaultUnit {
            clock: Default::default(),
            rst: Default::default(),
            tick: Default::default(),
            out_en: Default::default(),
            qerr_fault: Default::default(),
            qerr: Default::default(),
            overspeed: Default::default(),
            dac_code_wr: Default::default(),
            clear: Default::default(),
            control_wr: Default::default(),
            watchdog: Default::default(),
            fault: Default::default(),
            quad_err: Default::default(),
            wdt_trip: Default::default(),
            overspeed_sticky: Default::default(),
            quad_errors: Default::default(),
            drv_enable: Default::default(),
            armed: Default::default(),
            arm_next: Default::default(),
            drv_pump: Default::default(),
            dac_clr_n: Default::default(),
            pump_cnt: Default::default(),
            pump_r: Default::default(),
            clr_on: Default::default(),
            clr_cnt: Default::default(),
            pump_last: Constant::new(u64::from(pump_half - 1).into()),
            clr_last: Constant::new(u64::from(DAC_CLR_CYCLES - 1).into()),
            fault_r: Default::default(),
            quad_err_r: Default::default(),
            wdt_trip_r: Default::default(),
            overspeed_r: Default::default(),
            quad_errors_r: Default::default(),
            armed_r: Default::default(),
            wd_next_r: Default::default(),
            wd_q_r: Default::default(),
            wd_run_r: Default::default(),
            armed_nx: Default::default(),
            cmp_hgt_r: Default::default(),
            cmp_hge_r: Default::default(),
            cmp_lge_r: Default::default(),
            wd_due_r: Default::default(),
            wd_due: Default::default(),
            w_hi: Default::default(),
            w_lo: Default::default(),
            n_hi: Default::default(),
            n_lo: Default::default(),
            wd_seen_r: Default::default(),
            en: Default::default(),
            trip: Default::default(),
            fault_next: Default::default(),
            qe_base: Default::default(),
        })
    }

    /// Test hook: overwrite the QUAD_ERRORS register (the twin of
    /// `jcservo_model::fault::FaultUnit::preset_quad_errors`). Call between
    /// harness steps; takes effect for the next cycle.
    pub fn preset_quad_errors(&mut self, n: u32) {
        self.quad_errors_r.q.next = (n as u64).into();
    }
}

impl Default for FaultUnit {
    fn default() -> Self {
        Self::new()
    }
}

impl Clocked for FaultUnit {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}

impl Logic for FaultUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self,
            clock,
            fault_r,
            quad_err_r,
            wdt_trip_r,
            overspeed_r,
            quad_errors_r,
            armed_r,
            wd_next_r,
            wd_q_r,
            wd_run_r,
            cmp_hgt_r,
            cmp_hge_r,
            cmp_lge_r,
            wd_due_r,
            wd_seen_r,
            pump_cnt,
            pump_r,
            clr_on,
            clr_cnt
        );
        // ---- outputs ----
        // drv_enable straight from the `armed` flip-flop (model docs)
        self.en.next = self.armed_r.q.val();
        self.fault.next = self.fault_r.q.val();
        self.quad_err.next = self.quad_err_r.q.val();
        self.wdt_trip.next = self.wdt_trip_r.q.val();
        self.overspeed_sticky.next = self.overspeed_r.q.val();
        self.quad_errors.next = self.quad_errors_r.q.val();
        self.drv_enable.next = self.en.val();
        self.armed.next = self.armed_r.q.val();
        self.drv_pump.next = self.pump_r.q.val();
        self.dac_clr_n.next = !self.clr_on.q.val();
        // ---- watchdog (against the registered WATCHDOG wd_q_r) ----
        // wd_cmp ← wd_next >= wd_q, as three 16-bit comparisons of
        // registers into registers (a >= w: a_hi > w_hi | a_hi >= w_hi &
        // a_lo >= w_lo); wd_due ← wd_cmp (model docs)
        self.w_hi.next = self.wd_q_r.q.val().get_bits::<16>(16);
        self.w_lo.next = self.wd_q_r.q.val().get_bits::<16>(0);
        self.n_hi.next = self.wd_next_r.q.val().get_bits::<16>(16);
        self.n_lo.next = self.wd_next_r.q.val().get_bits::<16>(0);
        self.cmp_hgt_r.d.next = self.n_hi.val() > self.w_hi.val();
        self.cmp_hge_r.d.next = self.n_hi.val() >= self.w_hi.val();
        self.cmp_lge_r.d.next = self.n_lo.val() >= self.w_lo.val();
        self.wd_due_r.d.next =
            self.cmp_hgt_r.q.val() | (self.cmp_hge_r.q.val() & self.cmp_lge_r.q.val());
        self.wd_due.next = self.wd_due_r.q.val();
        self.wd_q_r.d.next = self.watchdog.val();
        self.trip.next = false;
        if !self.wd_run_r.q.val() {
            self.wd_next_r.d.next = 1.into();
            self.wd_seen_r.d.next = true;
        } else if self.tick.val() {
            if self.wd_seen_r.q.val() | self.dac_code_wr.val() {
                self.wd_next_r.d.next = 1.into();
            } else if self.wd_due.val() {
                // wd_count >= watchdog - 1 (wd_next_r holds wd_count + 1)
                self.trip.next = true;
                self.wd_next_r.d.next = 1.into();
            } else {
                self.wd_next_r.d.next = self.wd_next_r.q.val() + 1;
            }
            self.wd_seen_r.d.next = false;
        } else {
            self.wd_seen_r.d.next = self.wd_seen_r.q.val() | self.dac_code_wr.val();
        }
        // ---- clear, then this cycle's events ----
        self.fault_next.next = (self.fault_r.q.val() & !self.clear.val())
            | self.trip.val()
            | (self.qerr.val() & self.qerr_fault.val());
        self.fault_r.d.next = self.fault_next.val();
        self.quad_err_r.d.next = (self.quad_err_r.q.val() & !self.clear.val()) | self.qerr.val();
        self.wdt_trip_r.d.next = (self.wdt_trip_r.q.val() & !self.clear.val()) | self.trip.val();
        self.overspeed_r.d.next =
            (self.overspeed_r.q.val() & !self.clear.val()) | self.overspeed.val();
        if self.clear.val() {
            self.qe_base.next = 0.into();
        } else {
            self.qe_base.next = self.quad_errors_r.q.val();
        }
        if self.qerr.val() & !self.qe_base.val().all() {
            self.quad_errors_r.d.next = self.qe_base.val() + 1;
        } else {
            self.quad_errors_r.d.next = self.qe_base.val();
        }
        // ---- arming ----
        if self.rst.val() | self.fault_next.val() | !self.out_en.val() {
            self.armed_nx.next = false;
        } else if self.control_wr.val() & !self.clear.val() {
            self.armed_nx.next = true;
        } else {
            self.armed_nx.next = self.armed_r.q.val();
        }
        self.armed_r.d.next = self.armed_nx.val();
        self.arm_next.next = self.armed_nx.val();
        self.wd_run_r.d.next = self.armed_nx.val() & self.watchdog.val().any();
        // ---- drv_pump: toggles every pump_half armed cycles, else 0 ----
        if self.armed_r.q.val() {
            if self.pump_cnt.q.val() == self.pump_last.val() {
                self.pump_cnt.d.next = 0.into();
                self.pump_r.d.next = !self.pump_r.q.val();
            } else {
                self.pump_cnt.d.next = self.pump_cnt.q.val() + 1;
            }
        } else {
            self.pump_cnt.d.next = 0.into();
            self.pump_r.d.next = false;
        }
        // ---- dac_clr_n: 16 cycles low from the cycle armed falls ----
        if self.armed_r.q.val() & !self.armed_nx.val() {
            self.clr_on.d.next = true;
            self.clr_cnt.d.next = 0.into();
        } else if self.clr_on.q.val() {
            if self.clr_cnt.q.val() == self.clr_last.val() {
                self.clr_on.d.next = false;
                self.clr_cnt.d.next = 0.into();
            } else {
                self.clr_cnt.d.next = self.clr_cnt.q.val() + 1;
            }
        }
        // ---- synchronous reset ----
        if self.rst.val() {
            self.fault_r.d.next = false;
            self.quad_err_r.d.next = false;
            self.wdt_trip_r.d.next = false;
            self.overspeed_r.d.next = false;
            self.quad_errors_r.d.next = 0.into();
            self.armed_r.d.next = false;
            self.wd_next_r.d.next = 1.into();
            self.wd_q_r.d.next = 0.into();
            self.wd_run_r.d.next = false;
            self.cmp_hgt_r.d.next = false;
            self.cmp_hge_r.d.next = false;
            self.cmp_lge_r.d.next = false;
            self.wd_due_r.d.next = false;
            self.wd_seen_r.d.next = true;
            self.pump_cnt.d.next = 0.into();
            self.pump_r.d.next = false;
            self.clr_on.d.next = false;
            self.clr_cnt.d.next = 0.into();
        }
    }
}
