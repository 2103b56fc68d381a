//! Fast-forward of the whole core: [`JcservoCore::advance`] and
//! [`JcservoCore::next_event`].
//!
//! The contract, and which blocks still step per cycle, are documented
//! on [`JcservoCore::advance`].

use super::{core_out, dac_in, encoder_in, fault_in, CoreIn, CoreOut, JcservoCore};
use crate::dac::DacFrameTx;
use crate::emif::EmifRegsIn;
use crate::sampler::SamplerIn;

/// What [`JcservoCore::plan_reads`] found: the run's bound and the
/// register bank's inputs over it (`None` when it is one cycle).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadsPlan {
    pub(super) ne: u64,
    pub(super) ri: Option<EmifRegsIn>,
    /// For [`JcservoCore::plan_counts`]: the bound of the blocks but the
    /// encoder and the register bank, when the encoder alone ends the run
    /// before it, and the bank's inputs (module `counts`).
    pub(super) counts: Option<(u64, EmifRegsIn)>,
}

impl ReadsPlan {
    /// The cycles [`JcservoCore::advance_reads_planned`] runs for
    /// `max_cycles` (= [`JcservoCore::advance_reads_len`]); at least
    /// these with a plan of [`JcservoCore::plan_counts`].
    pub fn cycles(&self, max_cycles: u64) -> u64 {
        self.ne.min(max_cycles)
    }
}

impl JcservoCore {
    /// Runs `n` cycles (1 ≤ n ≤ `max_cycles`) with `i` held and returns
    /// `n` and the outputs of the last one; every cycle run has those same
    /// outputs, and the state is that of `n` calls of [`step`](Self::step).
    ///
    /// # Contract
    ///
    /// `advance(i, max)` runs `n` cycles with the inputs `i` held, `1 ≤ n ≤ max`,
    /// and returns `n` and the outputs of the last cycle run:
    ///
    /// ```text
    ///  cycle        0     1    ...   n-1  │  n (next call)
    ///  inputs       i     i    ...    i   │  caller's choice
    ///  outputs      o     o    ...    o   │  may differ from o
    ///               └─ jumped (closed form) ┘└ stepped: o, probe ┘
    ///  returns (n, o); state == n × step(i), probe == that of cycle n-1
    /// ```
    ///
    /// * **Every cycle run shows the same outputs `o`** (all of [`CoreOut`]:
    ///   `emif_ed_*`, the DAC's SCLK/SYNC/SDIN, `dsp_irq`, `drv_enable`). So the
    ///   caller sees every output change: it happens, if at all, in the first
    ///   cycle of a later call.
    /// * `n` is as large as the blocks can prove (see below), but it is a lower
    ///   bound of the constant-output run: the next call may show the same `o`
    ///   again (e.g. after an internal event such as an encoder count or a
    ///   capture, which changes registers but no output).
    /// * The state after the call is bit-identical to `n` calls of
    ///   [`JcservoCore::step`] (registers, trace probe), which stays the
    ///   reference.
    /// * `max ≥ 1`, else a panic `"advance: max_cycles must be at least 1, got 0"`.
    ///
    /// How the co-simulation uses it: between its own events (encoder edge,
    /// firmware bus operation, plant sample) it holds the bus idle and the
    /// encoder levels constant and calls `advance(i, cycles_to_my_next_event)`
    /// until that many cycles have run; it reacts to each returned `o`. Bus
    /// cycles are stepped by the EMIF block (`n = 1` while a strobe moves).
    ///
    /// # How far: [`next_event`](Self::next_event)
    ///
    /// `next_event(i)` is the least of the blocks' own
    /// ([`crate::event`]), each evaluated with its inputs of this cycle (which
    /// stay constant while every block's outputs do; `now` is only latched at a
    /// capture, the sample timer's event):
    ///
    /// ```text
    ///  block        at rest (jumps)                       steps per cycle
    ///  EmifRegs     bus idle / strobe held steady         bus edges, write pulses
    ///  Encoder      A/B/Z/probe filters settled or         decode, index/probe
    ///               counting (N+3 max)                     event + pulse cycles
    ///               now += n, arm count-down
    ///  Sampler      timer to next capture, irq count-down, tick, capture, done
    ///               estimator: divider in closed form      (≈ 7 of the 45 cycles:
    ///               up to its done cycle                   strobes, last 2 div.)
    ///  FaultUnit    no pulse in (watchdog checks at tick)  pulses, WATCHDOG change
    ///  DacControl   master idle / inside an SCLK half      request, frame start,
    ///               period (hcnt += n); frame mode: the    half-period boundaries
    ///               whole SYNC-low part (closed form)      (frame mode: SYNC↑, gap)
    /// ```
    ///
    /// A held reset is not jumped block by block: `advance` steps it and, once
    /// a step leaves every register as it was (a fixed point, reached after a
    /// few reset cycles), returns `n = max` for the rest.
    pub fn advance(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        assert!(
            max_cycles >= 1,
            "advance: max_cycles must be at least 1, got {max_cycles}"
        );
        self.advance_in(i, max_cycles, false)
    }

    /// [`advance`](Self::advance) at transaction level for the DAC (module
    /// [`crate::dac`]'s `frame`): the same contract, except that while
    /// SYNC is low the SCLK and SDIN changes are not events. In a run that
    /// starts with SYNC low, `dac_sclk` and `dac_sdin` follow the frame's
    /// closed form ([`DacFrameTx::pins`], the frame taken from
    /// [`dac_frame_start`](Self::dac_frame_start) in its first cycle); every
    /// other output, SYNC included, is constant over the run as in
    /// `advance`, so SYNC↑ starts a later call. The state is bit-identical
    /// to stepping.
    ///
    /// ```text
    ///  advance:        SYNC↓ │h│h│h│ ... │h│ SYNC↑     50 calls (h = sclk_div/2 cycles)
    ///  advance_frames: SYNC↓ ────────────── SYNC↑     2 calls
    /// ```
    pub fn advance_frames(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        assert!(
            max_cycles >= 1,
            "advance_frames: max_cycles must be at least 1, got {max_cycles}"
        );
        self.advance_in(i, max_cycles, true)
    }

    /// [`advance`](Self::advance) with the read-data exemption: the same
    /// contract, except that `emif_ed_out` and `emif_ed_oe` may change
    /// inside the run (the returned outputs are those of its last cycle,
    /// where a bus master latches read data); every other output is
    /// constant over the run, and the state is bit-identical to stepping.
    ///
    /// The register bank's own cycles of a held bus phase (address, data
    /// and strobes sampled, read data loaded: at most 2 cycles to its fixed
    /// point) are then not events when they commit no write and raise no
    /// pulse ([`EmifRegs::settles`](crate::emif::EmifRegs::settles)): they
    /// change only `emif_ed_*`, which no other block sees, so the bank is
    /// stepped alone with the other blocks' outputs of the run's first
    /// cycle while the others jump.
    ///
    /// ```text
    ///  read (setup 2, strobe 5, hold 2):  advance ≈ 7 calls   advance_reads 3 (one per phase)
    /// ```
    pub fn advance_reads(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        assert!(
            max_cycles >= 1,
            "advance_reads: max_cycles must be at least 1, got {max_cycles}"
        );
        match self.plan_reads(i) {
            Some(p) => self.run_reads(i, max_cycles, p),
            None => self.advance_reset(i, max_cycles),
        }
    }

    /// What [`advance_reads`](Self::advance_reads) finds before it runs
    /// (`None` in reset): the blocks' next event with the read-data
    /// exemption and the register bank's inputs. [`advance_reads_planned`](Self::advance_reads_planned)
    /// runs with it in the same state, so a caller that needs the run's
    /// length first ([`advance_reads_len`](Self::advance_reads_len)) does
    /// not have the core find it twice.
    pub fn plan_reads(&self, i: &CoreIn) -> Option<ReadsPlan> {
        self.plan_with(i, false)
    }

    /// [`plan_reads`](Self::plan_reads), and with `counts` the bound of
    /// a run through the encoder's own events ([`JcservoCore::plan_counts`]).
    pub(super) fn plan_with(&self, i: &CoreIn, counts: bool) -> Option<ReadsPlan> {
        if self.reset_now(i) {
            return None;
        }
        let Some((others, enc, ri)) = self.next_event_split(i, false) else {
            return Some(ReadsPlan {
                ne: 1,
                ri: None,
                counts: None,
            });
        };
        let settles = self.regs.settles(&ri);
        let counts = (counts && !self.probe_on && enc < others && settles).then_some((others, ri));
        let (ne, ri) = match others.min(enc) {
            1 => (1, None),
            n if settles => (n, Some(ri)),
            n => match n.min(self.regs.next_event(&ri)) {
                1 => (1, None),
                n => (n, Some(ri)),
            },
        };
        Some(ReadsPlan { ne, ri, counts })
    }

    /// [`advance_reads`](Self::advance_reads) with the plan
    /// [`plan_reads`](Self::plan_reads) gave in this state for the same
    /// `i` (`None`: as `advance_reads`); with one of
    /// [`plan_counts`](Self::plan_counts), a run that may go on through
    /// the encoder's events (module `counts`).
    pub fn advance_reads_planned(
        &mut self,
        i: &CoreIn,
        max_cycles: u64,
        plan: Option<ReadsPlan>,
    ) -> (u64, CoreOut) {
        match plan {
            Some(p) => {
                assert!(
                    max_cycles >= 1,
                    "advance_reads: max_cycles must be at least 1, got {max_cycles}"
                );
                debug_assert!(
                    self.plan_with(i, p.counts.is_some()) == Some(p),
                    "a plan of another state"
                );
                match p.counts {
                    Some((others, ri)) if others.min(max_cycles) > p.ne => {
                        self.run_counts(i, max_cycles.min(others), others, ri)
                    }
                    _ => self.run_reads(i, max_cycles, p),
                }
            }
            None => self.advance_reads(i, max_cycles),
        }
    }

    /// The run of [`advance_reads`](Self::advance_reads) out of reset, from
    /// its plan.
    fn run_reads(&mut self, i: &CoreIn, max_cycles: u64, plan: ReadsPlan) -> (u64, CoreOut) {
        let ReadsPlan { ne, ri, .. } = plan;
        let n = ne.min(max_cycles);
        // without a probe, a run cut by max_cycles ends without a step
        let skip_last = !self.probe_on && n < ne;
        let Some(ri) = ri.filter(|_| n > 1 || skip_last) else {
            return (n, self.step(i));
        };
        let o0 = skip_last.then(|| self.outputs(i));
        let mut k = 0;
        while k < n - 1 && self.regs.next_event(&ri) == 1 {
            self.regs.step(&ri);
            k += 1;
        }
        let Some(o0) = o0 else {
            self.jump(i, n - 1, false);
            return (n, self.step(i));
        };
        // the bank's outputs in cycle n-1, then its edge ending that cycle
        let r = self.regs.outputs();
        if self.regs.next_event(&ri) == 1 {
            self.regs.step(&ri);
        }
        self.jump(i, n, false);
        let o = CoreOut {
            emif_ed_out: r.emif_ed_out,
            emif_ed_oe: r.emif_ed_oe,
            ..o0
        };
        (n, o)
    }

    /// The `n` that [`advance_reads`](Self::advance_reads)`(i, max_cycles)`
    /// would run now, without running it (`None` for a held reset or the
    /// power-on reset's cycles, which
    /// runs 1 or `max_cycles` cycles depending on where it stands): what a
    /// caller needs to act inside the run beforehand (the co-simulation
    /// applies the disturbance's sub-steps that fall in it to the plant).
    pub fn advance_reads_len(&self, i: &CoreIn, max_cycles: u64) -> Option<u64> {
        assert!(
            max_cycles >= 1,
            "advance_reads_len: max_cycles must be at least 1, got {max_cycles}"
        );
        self.plan_reads(i).map(|p| p.cycles(max_cycles))
    }

    /// The DAC frame whose first cycle (SYNC↓) this is, if any
    /// ([`DacMaster::frame_start`](crate::dac::DacMaster::frame_start)).
    pub fn dac_frame_start(&self) -> Option<DacFrameTx> {
        self.dac.master().frame_start()
    }

    fn advance_in(&mut self, i: &CoreIn, max_cycles: u64, frames: bool) -> (u64, CoreOut) {
        if self.reset_now(i) {
            return self.advance_reset(i, max_cycles);
        }
        let ne = self.next_event_in(i, frames);
        let n = ne.min(max_cycles);
        if !self.probe_on && !frames && n < ne {
            // the last cycle is at rest too: no step (see set_probe)
            let o = self.outputs(i);
            self.jump(i, n, false);
            return (n, o);
        }
        if n > 1 {
            self.jump(i, n - 1, frames);
        }
        (n, self.step(i))
    }

    /// Whether [`probe`](Self::probe) is kept (on after
    /// [`new`](Self::new)). Off, a run of [`advance`](Self::advance) or
    /// [`advance_reads`](Self::advance_reads) that `max_cycles` cuts
    /// before the blocks' next event jumps its last cycle too instead of
    /// stepping it (the registers are the same; the probe then shows
    /// an earlier stepped cycle, and [`CoreCycle::probe`](crate::cycle::CoreCycle::probe)
    /// is `None`). For a caller that never looks at the internals.
    ///
    /// ```text
    ///  probe on:   jump(n−1) + step      probe off, n < next_event:   jump(n), outputs peeked
    /// ```
    pub fn set_probe(&mut self, on: bool) {
        self.probe_on = on;
    }

    /// Whether the probe is kept ([`set_probe`](Self::set_probe)).
    pub fn probe_kept(&self) -> bool {
        self.probe_on
    }

    /// Every register of both cores equal (the probe and whether it is
    /// kept aside): the state a run's future depends on.
    pub fn same_registers(&self, other: &JcservoCore) -> bool {
        self.config_word == other.config_word
            && self.encoder == other.encoder
            && self.sampler == other.sampler
            && self.regs == other.regs
            && self.fault == other.fault
            && self.dac == other.dac
            && self.por_cnt == other.por_cnt
            && self.por_done == other.por_done
    }

    /// The outputs [`step`](Self::step) would return this cycle for `i`,
    /// without stepping: every output is a register or, for `drv_enable`, a
    /// function of registers only (SPEC §2), so this is exact in every
    /// state, reset included. With it a closed loop can look at a cycle's
    /// outputs before choosing how far to [`advance`](Self::advance): a run
    /// of `n` cycles shows exactly these outputs.
    pub fn outputs(&self, i: &CoreIn) -> CoreOut {
        let r = self.regs.outputs();
        let s = self.sampler.outputs();
        let e = self.encoder.outputs();
        let f = self.fault.outputs(&fault_in(i.rst, &e, &r, &s));
        core_out(&r, &s, &f, &self.dac.outputs())
    }

    /// Cycles (from this one) during which the outputs stay those of this
    /// cycle with `i` held, as proven by the blocks (≥ 1; a lower bound;
    /// [`crate::event::NEVER`] when the whole core is at rest). 1 in reset.
    pub fn next_event(&self, i: &CoreIn) -> u64 {
        self.next_event_in(i, false)
    }

    /// [`next_event`](Self::next_event), in frame mode with `frames`
    /// ([`advance_frames`](Self::advance_frames)).
    fn next_event_in(&self, i: &CoreIn, frames: bool) -> u64 {
        self.next_event_others(i, frames)
            .map_or(1, |(n, ri)| n.min(self.regs.next_event(&ri)))
    }

    /// The least of the next events of every block but the register bank,
    /// and the bank's inputs this cycle; `None` when it is 1 (or in reset).
    /// The bank's outputs the others see (CONTROL bits, DAC_CODE, the
    /// pulses, ENC_CONFIG) are its registers of this cycle.
    pub(super) fn next_event_others(&self, i: &CoreIn, frames: bool) -> Option<(u64, EmifRegsIn)> {
        let (n, enc, ri) = self.next_event_split(i, frames)?;
        let n = n.min(enc);
        (n > 1).then_some((n, ri))
    }

    /// [`next_event_others`](Self::next_event_others) in two parts: the
    /// least of the fault unit's, the DAC's and the sampler's next events
    /// (`None` when it is 1, or in reset), the encoder's, and the bank's
    /// inputs.
    pub(super) fn next_event_split(
        &self,
        i: &CoreIn,
        frames: bool,
    ) -> Option<(u64, u64, EmifRegsIn)> {
        if self.reset_now(i) {
            return None;
        }
        let e = self.encoder.outputs();
        let r = self.regs.outputs();
        let s = self.sampler.outputs();
        let fi = fault_in(false, &e, &r, &s);
        let f = self.fault.outputs(&fi);
        let d = self.dac.outputs();
        let mut n = self.fault.next_event(&fi);
        if n == 1 {
            return None;
        }
        let di = dac_in(false, &r, self.fault.arm_next(&fi));
        n = n.min(if frames {
            self.dac.frame_next_event(&di)
        } else {
            self.dac.next_event(&di)
        });
        if n == 1 {
            return None;
        }
        n = n.min(self.sampler.next_event(&SamplerIn {
            rst: false,
            position: e.position,
            count: e.count,
            edge_time: e.edge_time,
            now: e.now,
            vel_mode: r.vel_mode,
        }));
        if n == 1 {
            return None;
        }
        let enc = self.encoder.next_event(&encoder_in(false, i, &r));
        Some((n, enc, self.regs_in(false, i, &e, &s, &f, &d)))
    }

    /// `n` cycles in closed form, `n < next_event(i)`: the blocks that move
    /// at rest (encoder counters and filters, sample timer and irq counter,
    /// DAC half-period counter, the fault unit's comparison pipeline); the
    /// register bank is at a fixed point.
    pub(super) fn jump(&mut self, i: &CoreIn, n: u64, frames: bool) {
        let r = self.regs.outputs();
        self.encoder.jump(&encoder_in(false, i, &r), n);
        self.jump_others(n, frames);
    }

    /// [`jump`](Self::jump) of the sampler, the fault unit and the DAC.
    pub(super) fn jump_others(&mut self, n: u64, frames: bool) {
        self.sampler.jump(n);
        self.fault.jump(n);
        if frames {
            self.dac.frame_jump(n);
        } else {
            self.dac.jump(n);
        }
    }

    /// A held reset (`rst`, or the power-on reset): one step, then
    /// `max_cycles` at once if that step left every register unchanged (a
    /// fixed point: all further cycles repeat it; never while the power-on
    /// reset counts).
    fn advance_reset(&mut self, i: &CoreIn, max_cycles: u64) -> (u64, CoreOut) {
        let before = self.clone();
        let o = self.step(i);
        let fixed = self.same_registers(&before);
        (if fixed { max_cycles } else { 1 }, o)
    }
}
