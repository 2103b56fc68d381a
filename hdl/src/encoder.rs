//! `Encoder` (rust-hdl): the encoder front end — two [`EncFilter`]s, a
//! [`QuadDecoder`], the 32-bit wrapping position counter, the free-running
//! cycle timestamp `now` and the last-edge timestamp. Twin of
//! [`jcservo_model::encoder::Encoder`], whose module docs hold the timing
//! diagram.
//!
//! ```text
//!  enc_a ─▶[EncFilter N]─ fa ─┐                         ┌─▶[pos_*]──▶ position
//!                             ├─▶[QuadDecoder OC=N+2]─▶─┼─▶[edge_pulse_r, qerr_r, overspeed_r]
//!  enc_b ─▶[EncFilter N]─ fb ─┘        ▲ rst | arm≠0    └─▶[edge_time_r] ◀── now+1
//!  rst ──▶[arm: N+3 → 0]───────────────┘            [now_r] ──▶ now
//! ```
//!
//! Rules: every output is a register. With `rst`: position, now, edge_time,
//! pulses ← 0, `arm ← N + 3`, filters reset. Otherwise `now ← now + 1`,
//! `arm ← arm − 1` unless 0, pulses ← the decoder's, `position ± 1` on
//! up/dn and then `edge_time ← now + 1` (so `edge_time == now` in the cycle
//! `edge_pulse` is high). The decoder is held in reset while `rst | arm ≠ 0`.
//! Latency enc → position/edge_pulse: N + 3 cycles.
//!
//! Timing: the up/dn/qerr decode is done one edge ahead and
//! registered, so the position and edge-time enables start at a flip-flop.
//! The decoder compares `(a, b)` with `prev`, the `(a, b)` of the cycle
//! before; the filters' `y_next` is the next `(a, b)` and the present `y`
//! the next `prev`, so the decode of the *next* cycle is known now:
//!
//! ```text
//!   fa.y_next, fb.y_next ─┐  decoder rules    ┌───────┐
//!   fa.y,      fb.y ──────┴─▶ & !hold_next ───▶│ up_nx │ dn_nx, qerr_nx ──▶ up, dn, qerr
//!   hold_next = rst | arm > 1 ──┬──────────────└───────┘
//!                               └─────────────▶[hold_r]
//! ```
//!
//! Invariants: `hold_r == (arm ≠ 0)` on every cycle (both 0 at power-up;
//! `arm_init = N + 3 ≠ 0`); `up_nx == single & fwd & !hold_r`, `dn_nx ==
//! single & !fwd & !hold_r`, `qerr_nx == ca & cb & !hold_r` of the decoder's
//! present inputs: the decoder's `run` gate (`!rst & !hold_r`) is folded
//! into the flip-flops, its `!rst` half being the reset branch's priority,
//! so the position, edge-time and pulse enables are flip-flop outputs with
//! no logic in front. The decoder block is kept for OVERSPEED
//! and its `since` counter. Every output is cycle-identical to the model.
//!
//! SPEC §2.2 (rules in the model's module docs): `enc_z` and `probe` pass
//! the same filters (all four on N = `filter`, ENC_CONFIG.FILTER; OC =
//! N + 2); DIR_INVERT swaps the registered up/dn (a mux behind the
//! flip-flops, so a write of it takes effect in its own cycle as in the
//! model); the index level `idx = fz & (!index_gate | fa & fb)` and the
//! probe level are compared with their `_prev` registers in the decoder's
//! cycle, gated by `run = !rst & !hold_r` (its `!rst` half the reset
//! branch's priority, as for the decoder); the latches take `pos_next`,
//! the D side of the position counter before an index zero; `count` is a
//! second counter beside `position`, never zeroed (what the sampler's
//! velocity measures).

use jcservo_model::config::ConfigError;
use rust_hdl::prelude::*;

use crate::filter::EncFilter;
use crate::harness::Clocked;
use crate::quad::QuadDecoder;

/// The encoder front end.
#[derive(LogicBlock)]
pub struct Encoder {
    /// Clock.
    pub clock: Signal<In, Clock>,
    /// Synchronous active-high reset.
    pub rst: Signal<In, Bit>,
    /// Raw encoder channel A (asynchronous).
    pub enc_a: Signal<In, Bit>,
    /// Raw encoder channel B (asynchronous).
    pub enc_b: Signal<In, Bit>,
    /// Raw encoder index Z (asynchronous).
    pub enc_z: Signal<In, Bit>,
    /// Raw probe input (asynchronous).
    pub probe: Signal<In, Bit>,
    /// ENC_CONFIG.DIR_INVERT.
    pub dir_invert: Signal<In, Bit>,
    /// ENC_CONFIG.INDEX_ARM.
    pub index_arm: Signal<In, Bit>,
    /// ENC_CONFIG.INDEX_ZERO.
    pub index_zero: Signal<In, Bit>,
    /// ENC_CONFIG.INDEX_GATE.
    pub index_gate: Signal<In, Bit>,
    /// ENC_CONFIG.PROBE_EDGE.
    pub probe_edge: Signal<In, Bit>,
    /// ENC_CONFIG.FILTER (N of this cycle).
    pub filter: Signal<In, Bits<4>>,
    /// Position count (bits of a wrapping i32).
    pub position: Signal<Out, Bits<32>>,
    /// The count the velocity measures (never zeroed by the index).
    pub count: Signal<Out, Bits<32>>,
    /// Free-running cycle timestamp (0 in the cycle after reset).
    pub now: Signal<Out, Bits<32>>,
    /// One-cycle pulse: a step was counted (`position` includes it).
    pub edge_pulse: Signal<Out, Bit>,
    /// `now` of the last cycle with `edge_pulse = 1`.
    pub edge_time: Signal<Out, Bits<32>>,
    /// One-cycle pulse: an illegal transition.
    pub qerr: Signal<Out, Bit>,
    /// One-cycle pulse: a level change faster than the filter resolves.
    pub overspeed: Signal<Out, Bit>,
    /// INDEX_POS.
    pub index_pos: Signal<Out, Bits<32>>,
    /// PROBE_POS.
    pub probe_pos: Signal<Out, Bits<32>>,
    /// One-cycle pulse: an index event.
    pub index_event: Signal<Out, Bit>,
    /// One-cycle pulse: the armed index event was latched.
    pub index_latched: Signal<Out, Bit>,
    /// One-cycle pulse: a probe event.
    pub probe_event: Signal<Out, Bit>,
    // -- parameters --
    /// Reset value of `arm`: the arming window, filter length + 3 (cycles).
    arm_init: Constant<Bits<5>>,
    // -- sub-blocks --
    /// Synchroniser and glitch filter of channel A.
    fa: EncFilter,
    /// Synchroniser and glitch filter of channel B.
    fb: EncFilter,
    /// Synchroniser and glitch filter of the index Z.
    fz: EncFilter,
    /// Synchroniser and glitch filter of the probe input.
    fp: EncFilter,
    /// The ×4 quadrature decoder (kept for OVERSPEED and its `since` counter).
    quad: QuadDecoder,
    // -- registers --
    /// Arming countdown after reset: N + 3 down to 0; the decoder is held while ≠ 0.
    arm: DFF<Bits<5>>,
    /// `arm` ≠ 0, one edge ahead: holds the decoder and the event logic in reset.
    hold_r: DFF<Bit>,
    /// Registered +1 step decode, computed one edge ahead and gated by `hold_next`.
    up_nx: DFF<Bit>,
    /// Registered −1 step decode, computed one edge ahead and gated by `hold_next`.
    dn_nx: DFF<Bit>,
    /// Registered illegal-transition decode, one edge ahead and gated by `hold_next`.
    qerr_nx: DFF<Bit>,
    /// POSITION bits 15:0.
    ///
    /// POSITION is kept in two 16-bit halves: the high half steps when the low
    /// half wraps (all ones up, all zeros down), so no carry chain exceeds 16 bits;
    /// position = {pos_hi, pos_lo}; the count likewise.
    pos_lo: DFF<Bits<16>>,
    /// POSITION bits 31:16 (steps when `pos_lo` wraps).
    pos_hi: DFF<Bits<16>>,
    /// Velocity count bits 15:0 (like POSITION, but never zeroed by the index).
    cnt_lo: DFF<Bits<16>>,
    /// Velocity count bits 31:16 (steps when `cnt_lo` wraps).
    cnt_hi: DFF<Bits<16>>,
    /// Free-running cycle timestamp `now` (cycles since reset).
    now_r: DFF<Bits<32>>,
    /// `now` of the last counted step (`edge_time`), in cycles.
    edge_time_r: DFF<Bits<32>>,
    /// A step was counted this cycle (the `edge_pulse` output).
    edge_pulse_r: DFF<Bit>,
    /// An illegal transition was decoded (the `qerr` output).
    qerr_r: DFF<Bit>,
    /// The decoder flagged an overspeed change (the `overspeed` output).
    overspeed_r: DFF<Bit>,
    /// Qualified index level `idx` of the previous cycle (for its rising edge).
    idx_prev: DFF<Bit>,
    /// Filtered probe level of the previous cycle (for its edge detection).
    probe_prev: DFF<Bit>,
    /// INDEX_POS: POSITION at the index event INDEX_ARM was waiting for.
    index_pos_r: DFF<Bits<32>>,
    /// PROBE_POS: POSITION at the last probe event.
    probe_pos_r: DFF<Bits<32>>,
    /// An index event (rising edge of `idx`) happened (the `index_event` output).
    index_ev_r: DFF<Bit>,
    /// The armed index event was latched (the `index_latched` output).
    index_hit_r: DFF<Bit>,
    /// A probe event happened (the `probe_event` output).
    probe_ev_r: DFF<Bit>,
    // -- combinational locals --
    /// The next `hold_r`: `rst` or `arm` > 1.
    hold_next: Signal<Local, Bit>,
    /// Count +1 this cycle: `up_nx`, or `dn_nx` with DIR_INVERT.
    up: Signal<Local, Bit>,
    /// Count −1 this cycle: `dn_nx`, or `up_nx` with DIR_INVERT.
    dn: Signal<Local, Bit>,
    /// Channel A changes at the next edge (`fa.y_next` ≠ `fa.y`).
    na: Signal<Local, Bit>,
    /// Channel B changes at the next edge (`fb.y_next` ≠ `fb.y`).
    nb: Signal<Local, Bit>,
    /// The next A and B levels differ (`fa.y_next` ≠ `fb.y_next`).
    nab: Signal<Local, Bit>,
    /// Exactly one channel changes at the next edge (a legal step).
    none: Signal<Local, Bit>,
    /// The next step is +1 (A changes with A ≠ B, or B changes with A = B).
    nfwd: Signal<Local, Bit>,
    /// `now` + 1: the next timestamp, also loaded into `edge_time_r` on a step.
    now1: Signal<Local, Bits<32>>,
    /// Next POSITION bits 15:0 after this cycle's step (before an index zero).
    lo_next: Signal<Local, Bits<16>>,
    /// Next POSITION bits 31:16 after this cycle's step (carry from `pos_lo`).
    hi_next: Signal<Local, Bits<16>>,
    /// Next POSITION {`hi_next`, `lo_next`}: what the index/probe latches take.
    pos_next: Signal<Local, Bits<32>>,
    /// Next velocity count bits 15:0 after this cycle's step.
    clo_next: Signal<Local, Bits<16>>,
    /// Next velocity count bits 31:16 (carry from `cnt_lo`).
    chi_next: Signal<Local, Bits<16>>,
    /// Event detection enabled: not held (`!hold_r`; the `!rst` half is the reset branch).
    run: Signal<Local, Bit>,
    /// Qualified index level: filtered Z, and A = B = 1 when INDEX_GATE is set.
    idx: Signal<Local, Bit>,
    /// An index event this cycle: a rising edge of `idx` while `run`.
    index_ev: Signal<Local, Bit>,
    /// An index event while INDEX_ARM is set: latch INDEX_POS (and zero if INDEX_ZERO).
    index_hit: Signal<Local, Bit>,
    /// A probe event this cycle: a change of the filtered probe to the PROBE_EDGE level.
    probe_ev: Signal<Local, Bit>,
    /// The filtered probe level changed (≠ `probe_prev`).
    p_chg: Signal<Local, Bit>,
    /// The filtered probe is at the level PROBE_EDGE selects (high: rising, low: falling).
    p_sel: Signal<Local, Bit>,
}

impl Encoder {
    /// An encoder front end whose reset filter length is `filter_len`
    /// (0..=15: the arming window `filter_len + 3`; the filters run on the
    /// input `filter`).
    pub fn new(filter_len: u8) -> Result<Encoder, ConfigError> {
        Ok(Encoder {
            clock: Default::default(),
            rst: Default::default(),
            enc_a: Default::default(),
            enc_b: Default::default(),
            enc_z: Default::default(),
            probe: Default::default(),
            dir_invert: Default::default(),
            index_arm: Default::default(),
            index_zero: Default::default(),
            index_gate: Default::default(),
            probe_edge: Default::default(),
            filter: Default::default(),
            position: Default::default(),
            count: Default::default(),
            now: Default::default(),
            edge_pulse: Default::default(),
            edge_time: Default::default(),
            qerr: Default::default(),
            overspeed: Default::default(),
            index_pos: Default::default(),
            probe_pos: Default::default(),
            index_event: Default::default(),
            index_latched: Default::default(),
            probe_event: Default::default(),
            fa: EncFilter::new(filter_len)?,
            fb: EncFilter::new(filter_len)?,
            fz: EncFilter::new(filter_len)?,
            fp: EncFilter::new(filter_len)?,
            quad: QuadDecoder::new(u32::from(filter_len) + 2)?,
            arm_init: Constant::new((u64::from(filter_len) + 3).into()),
            arm: Default::default(),
            hold_r: Default::default(),
            up_nx: Default::default(),
            dn_nx: Default::default(),
            qerr_nx: Default::default(),
            pos_lo: Default::default(),
            pos_hi: Default::default(),
            cnt_lo: Default::default(),
            cnt_hi: Default::default(),
            now_r: Default::default(),
            edge_time_r: Default::default(),
            edge_pulse_r: Default::default(),
            qerr_r: Default::default(),
            overspeed_r: Default::default(),
            idx_prev: Default::default(),
            probe_prev: Default::default(),
            index_pos_r: Default::default(),
            probe_pos_r: Default::default(),
            index_ev_r: Default::default(),
            index_hit_r: Default::default(),
            probe_ev_r: Default::default(),
            hold_next: Default::default(),
            up: Default::default(),
            dn: Default::default(),
            na: Default::default(),
            nb: Default::default(),
            nab: Default::default(),
            none: Default::default(),
            nfwd: Default::default(),
            now1: Default::default(),
            lo_next: Default::default(),
            hi_next: Default::default(),
            pos_next: Default::default(),
            clo_next: Default::default(),
            chi_next: Default::default(),
            run: Default::default(),
            idx: Default::default(),
            index_ev: Default::default(),
            index_hit: Default::default(),
            probe_ev: Default::default(),
            p_chg: Default::default(),
            p_sel: Default::default(),
        })
    }
}

impl Encoder {
    /// Forces the `now` register (`now_r`) to `now`, effective at the next
    /// settle (the next `Harness::step` shows it; nothing else changes). A
    /// test force, twin of `jcservo_model::encoder::Encoder::force_now`;
    /// not part of the emitted HDL.
    pub fn force_now(&mut self, now: u32) {
        self.now_r.q.next = u64::from(now).into();
    }
}

impl Logic for Encoder {
    #[hdl_gen]
    fn update(&mut self) {
        clock!(self, clock, fa, fb, fz, fp, quad);
        dff_setup!(
            self,
            clock,
            arm,
            hold_r,
            up_nx,
            dn_nx,
            qerr_nx,
            pos_lo,
            pos_hi,
            cnt_lo,
            cnt_hi,
            now_r,
            edge_time_r,
            edge_pulse_r,
            qerr_r,
            overspeed_r,
            idx_prev,
            probe_prev,
            index_pos_r,
            probe_pos_r,
            index_ev_r,
            index_hit_r,
            probe_ev_r
        );
        // ---- filters and decoder, all on N = filter ----
        self.fa.rst.next = self.rst.val();
        self.fa.x.next = self.enc_a.val();
        self.fa.n.next = self.filter.val();
        self.fb.rst.next = self.rst.val();
        self.fb.x.next = self.enc_b.val();
        self.fb.n.next = self.filter.val();
        self.fz.rst.next = self.rst.val();
        self.fz.x.next = self.enc_z.val();
        self.fz.n.next = self.filter.val();
        self.fp.rst.next = self.rst.val();
        self.fp.x.next = self.probe.val();
        self.fp.n.next = self.filter.val();
        self.quad.rst.next = self.rst.val() | self.hold_r.q.val();
        self.quad.a.next = self.fa.y.val();
        self.quad.b.next = self.fb.y.val();
        self.quad.oc.next = bit_cast::<5, 4>(self.filter.val()) + 2;
        // ---- decode one edge ahead (the decoder's rules on the next inputs) ----
        self.na.next = self.fa.y_next.val() ^ self.fa.y.val();
        self.nb.next = self.fb.y_next.val() ^ self.fb.y.val();
        self.nab.next = self.fa.y_next.val() ^ self.fb.y_next.val();
        self.none.next = self.na.val() ^ self.nb.val();
        self.nfwd.next = self.na.val() == self.nab.val();
        // arm_init = N + 3 ≠ 0, and arm − 1 ≠ 0 iff arm > 1
        self.hold_next.next = self.rst.val() | (self.arm.q.val() > 1);
        self.up_nx.d.next = self.none.val() & self.nfwd.val() & !self.hold_next.val();
        self.dn_nx.d.next = self.none.val() & !self.nfwd.val() & !self.hold_next.val();
        self.qerr_nx.d.next = self.na.val() & self.nb.val() & !self.hold_next.val();
        // the reset branch below has priority, so `!rst` needs no gate here;
        // DIR_INVERT swaps the directions in its own cycle
        if self.dir_invert.val() {
            self.up.next = self.dn_nx.q.val();
            self.dn.next = self.up_nx.q.val();
        } else {
            self.up.next = self.up_nx.q.val();
            self.dn.next = self.dn_nx.q.val();
        }
        self.now1.next = self.now_r.q.val() + 1;
        // ---- index and probe events, in the decoder's cycle ----
        // run = !rst & !hold_r; its `!rst` half is the reset branch's
        // priority below (every register `run` gates is reset there), so
        // the latch enables do not depend on the reset net
        self.run.next = !self.hold_r.q.val();
        self.idx.next =
            self.fz.y.val() & (!self.index_gate.val() | (self.fa.y.val() & self.fb.y.val()));
        self.index_ev.next = self.run.val() & self.idx.val() & !self.idx_prev.q.val();
        self.index_hit.next = self.index_ev.val() & self.index_arm.val();
        // a change of the filtered probe, to the level PROBE_EDGE does not name
        self.p_chg.next = self.fp.y.val() ^ self.probe_prev.q.val();
        self.p_sel.next = self.fp.y.val() ^ self.probe_edge.val();
        self.probe_ev.next = self.run.val() & self.p_chg.val() & self.p_sel.val();
        self.idx_prev.d.next = self.idx.val();
        self.probe_prev.d.next = self.fp.y.val();
        // ---- the counters' next values (halves, carry from the low half) ----
        self.lo_next.next = self.pos_lo.q.val();
        self.hi_next.next = self.pos_hi.q.val();
        self.clo_next.next = self.cnt_lo.q.val();
        self.chi_next.next = self.cnt_hi.q.val();
        if self.up.val() {
            self.lo_next.next = self.pos_lo.q.val() + 1;
            self.clo_next.next = self.cnt_lo.q.val() + 1;
            if self.pos_lo.q.val().all() {
                self.hi_next.next = self.pos_hi.q.val() + 1;
            }
            if self.cnt_lo.q.val().all() {
                self.chi_next.next = self.cnt_hi.q.val() + 1;
            }
        }
        if self.dn.val() {
            self.lo_next.next = self.pos_lo.q.val() - 1;
            self.clo_next.next = self.cnt_lo.q.val() - 1;
            if !self.pos_lo.q.val().any() {
                self.hi_next.next = self.pos_hi.q.val() - 1;
            }
            if !self.cnt_lo.q.val().any() {
                self.chi_next.next = self.cnt_hi.q.val() - 1;
            }
        }
        self.pos_next.next =
            (bit_cast::<32, 16>(self.hi_next.val()) << 16) | bit_cast::<32, 16>(self.lo_next.val());
        // ---- outputs ----
        self.position.next = (bit_cast::<32, 16>(self.pos_hi.q.val()) << 16)
            | bit_cast::<32, 16>(self.pos_lo.q.val());
        self.count.next = (bit_cast::<32, 16>(self.cnt_hi.q.val()) << 16)
            | bit_cast::<32, 16>(self.cnt_lo.q.val());
        self.now.next = self.now_r.q.val();
        self.edge_pulse.next = self.edge_pulse_r.q.val();
        self.edge_time.next = self.edge_time_r.q.val();
        self.qerr.next = self.qerr_r.q.val();
        self.overspeed.next = self.overspeed_r.q.val();
        self.index_pos.next = self.index_pos_r.q.val();
        self.probe_pos.next = self.probe_pos_r.q.val();
        self.index_event.next = self.index_ev_r.q.val();
        self.index_latched.next = self.index_hit_r.q.val();
        self.probe_event.next = self.probe_ev_r.q.val();
        // ---- registers ----
        self.hold_r.d.next = self.hold_next.val();
        if self.rst.val() {
            self.arm.d.next = self.arm_init.val();
            self.pos_lo.d.next = 0.into();
            self.pos_hi.d.next = 0.into();
            self.cnt_lo.d.next = 0.into();
            self.cnt_hi.d.next = 0.into();
            self.now_r.d.next = 0.into();
            self.edge_time_r.d.next = 0.into();
            self.edge_pulse_r.d.next = false;
            self.qerr_r.d.next = false;
            self.overspeed_r.d.next = false;
            self.index_pos_r.d.next = 0.into();
            self.probe_pos_r.d.next = 0.into();
            self.index_ev_r.d.next = false;
            self.index_hit_r.d.next = false;
            self.probe_ev_r.d.next = false;
        } else {
            self.now_r.d.next = self.now1.val();
            if self.hold_r.q.val() {
                self.arm.d.next = self.arm.q.val() - 1;
            }
            self.edge_pulse_r.d.next = self.up.val() | self.dn.val();
            self.qerr_r.d.next = self.qerr_nx.q.val();
            self.overspeed_r.d.next = self.quad.overspeed.val();
            self.index_ev_r.d.next = self.index_ev.val();
            self.index_hit_r.d.next = self.index_hit.val();
            self.probe_ev_r.d.next = self.probe_ev.val();
            self.cnt_lo.d.next = self.clo_next.val();
            self.cnt_hi.d.next = self.chi_next.val();
            if self.index_hit.val() & self.index_zero.val() {
                self.pos_lo.d.next = 0.into();
                self.pos_hi.d.next = 0.into();
            } else {
                self.pos_lo.d.next = self.lo_next.val();
                self.pos_hi.d.next = self.hi_next.val();
            }
            if self.index_hit.val() {
                self.index_pos_r.d.next = self.pos_next.val();
            }
            if self.probe_ev.val() {
                self.probe_pos_r.d.next = self.pos_next.val();
            }
            if self.up.val() | self.dn.val() {
                self.edge_time_r.d.next = self.now1.val();
            }
        }
    }
}

impl Clocked for Encoder {
    fn clock_mut(&mut self) -> &mut Signal<In, Clock> {
        &mut self.clock
    }
}
