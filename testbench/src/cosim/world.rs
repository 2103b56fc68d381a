//! The rig around the core, one FPGA clock cycle at a time: encoder A/B from
//! the plant, the core, the DAC and the driver, and a bus-functional C6713
//! EMIF master the firmware's [`Bus`](jcservo_dsp::bus::Bus) calls run on.
//!
//! ```text
//!   Motion.pins(c) ─enc_a/b/z, probe─► core.cycle(CoreIn) ─dac_*─► DacReceiver ─frame@SYNC↑─► v_dac
//!        ▲                         │  ▲ emif_*                                         │
//!        │                         │  └─ EmifMaster (Bus) ◄─ firmware                   │
//!        │                         └─ dsp_irq, drv_enable                               ▼
//!   Motion.set_input(c, drive + d) ◄── driver: drv_enable ? clamp(v_dac, ±u_max) : 0 ◄──┘
//!                                       d: the disturbance, piecewise constant per Ts/16
//! ```
//!
//! # Rules
//! * Cycle c is the instant c/f_clk; the inputs of cycle c are the levels the
//!   core samples at the edge that ends it.
//! * The DAC output changes at the SYNC rising edge that completes a
//!   write-and-update frame (AD5761R); control frames change nothing. The
//!   falling edge of `dac_clr_n` (the DAC's CLEAR input; the core's default
//!   control word selects midscale as the clear code) sets it to 0 V at
//!   once, without a frame (SPEC §2.1). With a
//!   settling time τ > 0 the output approaches the new code's voltage as a
//!   staircase of 20 steps of τ/4 (exact ZOH per step), then holds it.
//! * The driver produces no torque while `drv_enable` is low: the plant
//!   coasts, the disturbance (a load) still acts.
//! * The disturbance is held over sub-steps of Ts/16 at its value at the
//!   sub-step midpoint (the floating plant's rule), when it is not zero.
//! * The EMIF master drives CE, AOE, ARE/AWE, EA and ED cycle by cycle with
//!   the configured setup/strobe/hold; a read latches `emif_ed_out` in the
//!   last strobe cycle and records a bus error if `emif_ed_oe` is low there.
//!
//! # Fast-forward
//! With [`World::set_fast_forward`] (the co-simulation's default) the idle
//! waits ([`World::idle`], [`World::wait_irq`]) hold the inputs and advance
//! the core ([`CoreCycle::advance`]) straight to the earliest of the rig's
//! own events ([`World::next_event`]).
//!
//! ```text
//!  cycle c:  disturbance / settling step due? → A/B of c → limit = next_event − c
//!            outputs(c) peeked: SYNC↑, drv_enable change or dsp_irq↑ → 1 cycle
//!            else core.advance(i, limit): n cycles, all with outputs o
//!            receiver, DAC update, driver, irq, hook: for cycle c, as stepped
//!  events:   Motion::next_event (A/B/Z/probe change) · disturbance sub-step · DAC
//!            settling step · CycleHook::next_needed (a VCD window: every cycle)
//! ```
//!
//! The outputs are constant over a run, so the receiver sees the first
//! cycle of every new value, as when stepped — except in a DAC frame,
//! which runs at transaction level from SYNC↓ to SYNC↑
//! ([`CoreCycle::advance_frames`]; the receiver gets its pin changes from
//! the word, [`super::frames`]); bus accesses run their phases with
//! [`World::advance`] ([`super::bus`]). Without a disturbance the
//! skipped sub-steps are booked (a mean of zeros). The results are
//! identical with and without it (`tests/cosim_fast_forward.rs`).
//!
//! Without a hook, or once the hook needs no more cycles (a waveform window
//! that has passed), nothing looks at single cycles and three more rules hold:
//! * runs use [`CoreCycle::advance_reads`]: the EMIF data pins may change
//!   inside a run (the master looks at them in a phase's last cycle
//!   only), so a bus phase is one call; planned with
//!   [`CoreCycle::plan_counts`], a run also goes on through the core's
//!   encoder counts, which change no output;
//! * the core keeps no probe ([`CoreCycle::set_probe`]): a run cut by the
//!   rig's next event ends without a step;
//! * disturbance sub-steps inside the run the core would make
//!   ([`CoreCycle::plan_reads`]) are applied to the plant before it,
//!   each at its own cycle, while the A/B cannot change up to it: the
//!   disturbance is known ahead, and no output of the run reacts to it.
//!
//! With a disturbance the next sub-step is also the encoder's search
//! horizon ([`Motion::set_horizon`]), hook or not.
//!
//! ```text
//!  c ── s1 ── s2 ── s3 ── A/B change     stepped: 4 runs · here: 1 run, the input set at s1, s2, s3
//! ```

use jcservo_model::core::{CoreIn, CoreOut, ReadsPlan};
use jcservo_model::cycle::CoreCycle;

pub use super::bus::{BusOp, EmifMaster};
use super::dac_out::DacOutput;
use super::dist_clock::DisturbanceClock;
use super::edges::EdgeMarks;
use super::frames::FrameReplay;
pub use super::hooks::{Analog, CycleHook, Hooks, Tap};
use super::motion::Motion;
use crate::disturbance::Disturbance;
use crate::fpga::{DacFrame, DacReceiver};

mod read;

/// The rig.
pub struct World<C: CoreCycle> {
    core: C,
    motion: Motion,
    dac: DacReceiver,
    /// Next cycle to run.
    cycle: u64,
    /// Outputs of the last cycle.
    last: CoreOut,
    /// Cycle at which `dsp_irq` rose and the handler has not yet taken it.
    irq_pending: Option<u64>,
    irqs: u64,
    bus_errors: Vec<String>,
    out: DacOutput,
    /// Write-and-update frames (with the cycle of their SYNC↑) not yet claimed.
    updates: Vec<(u64, DacFrame)>,
    analog: Analog,
    u_max: f64,
    dist: DisturbanceClock,
    clock_hz: f64,
    hook: Option<Box<dyn CycleHook>>,
    /// Whether the core keeps its probe (see `keep_probe`).
    probe_on: bool,
    drv_fell: Vec<u64>,
    /// Cycles in which `dac_clr_n` fell (the DAC output cleared to 0 V).
    dac_cleared: Vec<u64>,
    frames_seen: usize,
    fast: bool,
    /// The DAC frame in flight as a transaction (fast-forward only).
    frame: Option<FrameReplay>,
    core_calls: u64,
    edges: EdgeMarks,
}

impl<C: CoreCycle> World<C> {
    /// A rig around `core`; `d_sub` is the disturbance hold in cycles.
    pub fn new(
        core: C,
        motion: Motion,
        dist: Disturbance,
        u_max: f64,
        d_sub: u64,
        clock_hz: f64,
    ) -> Self {
        let mut w = Self {
            core,
            motion,
            dac: DacReceiver::default(),
            cycle: 0,
            last: CoreOut::default(),
            irq_pending: None,
            irqs: 0,
            bus_errors: Vec::new(),
            out: DacOutput::default(),
            updates: Vec::new(),
            analog: Analog::default(),
            u_max,
            dist: DisturbanceClock::new(dist, d_sub, clock_hz),
            clock_hz,
            hook: None,
            probe_on: true,
            drv_fell: Vec::new(),
            dac_cleared: Vec::new(),
            frames_seen: 0,
            edges: EdgeMarks::default(),
            fast: false,
            frame: None,
            core_calls: 0,
        };
        w.apply(0);
        w
    }

    /// Installs a per-cycle observer; returns the previous one.
    pub fn set_hook(&mut self, hook: Option<Box<dyn CycleHook>>) -> Option<Box<dyn CycleHook>> {
        let old = std::mem::replace(&mut self.hook, hook);
        self.keep_probe();
        old
    }

    /// The core keeps its probe only for a hook (or without fast-forward):
    /// a fast-forwarded run without one ends a run cut by the rig's next
    /// event without a step ([`CoreCycle::set_probe`]).
    fn keep_probe(&mut self) {
        self.probe_on = !self.fast || !self.hook_done();
        self.core.set_probe(self.probe_on);
    }

    /// No hook, or one that needs no cycle from now on
    /// ([`CycleHook::next_needed`] = `u64::MAX`, e.g. a waveform whose
    /// window has passed): the rules for runs nothing looks at apply.
    fn hook_done(&self) -> bool {
        self.hook
            .as_ref()
            .is_none_or(|h| h.next_needed(self.cycle) == u64::MAX)
    }

    /// Fast-forward on or off (off after [`World::new`]): with it,
    /// [`idle`](Self::idle) and [`wait_irq`](Self::wait_irq) advance the
    /// core straight to the rig's next event (see [`World::advance`]).
    pub fn set_fast_forward(&mut self, on: bool) {
        self.fast = on;
        self.keep_probe();
    }

    /// Whether fast-forward is on.
    pub fn fast_forward(&self) -> bool {
        self.fast
    }

    /// The loop's values shown in waveforms.
    pub fn analog_mut(&mut self) -> &mut Analog {
        &mut self.analog
    }

    /// Time of cycle c, s.
    pub fn time(&self, c: u64) -> f64 {
        c as f64 / self.clock_hz
    }

    /// The analog side now.
    pub fn analog(&self) -> Analog {
        self.analog
    }

    /// The next cycle to run (the cycles run so far).
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The core.
    pub fn core(&self) -> &C {
        &self.core
    }

    /// The core, the rig done with.
    pub fn into_core(self) -> C {
        self.core
    }

    /// Plant and encoder (their state; a test's input by hand).
    pub fn motion_mut(&mut self) -> &mut Motion {
        &mut self.motion
    }

    /// Every frame the DAC's receiver decoded so far, in order.
    pub fn frames(&self) -> &[DacFrame] {
        &self.dac.frames
    }

    /// The decoded frames, taken out of the receiver (at the end of a run).
    pub fn take_frames(&mut self) -> Vec<DacFrame> {
        self.frames_seen = 0;
        std::mem::take(&mut self.dac.frames)
    }

    /// The DAC protocol violations the receiver saw.
    pub fn dac_errors(&self) -> &[String] {
        &self.dac.errors
    }

    /// Frames the DAC's receiver saw end before their 24th bit (SYNC raised
    /// early: a reset or a disarm cut them; the DAC ignores them).
    pub fn dac_aborted(&self) -> u64 {
        self.dac.aborted
    }

    /// `dsp_irq` rising edges so far.
    pub fn irqs(&self) -> u64 {
        self.irqs
    }

    /// EMIF read-data errors (data not driven when the master latched it).
    pub fn bus_errors(&self) -> &[String] {
        &self.bus_errors
    }

    /// Cycles in which `drv_enable` was first seen low after being high.
    pub fn drv_fell(&self) -> &[u64] {
        &self.drv_fell
    }

    /// Cycles in which `dac_clr_n` fell: the DAC's CLEAR set its output to
    /// midscale (0 V).
    pub fn dac_cleared(&self) -> &[u64] {
        &self.dac_cleared
    }

    /// Counts the A/B edges and keeps the cycles of edges `marks` (see
    /// [`CosimConfig::edge_marks`](super::config::CosimConfig::edge_marks)).
    pub fn set_edge_marks(&mut self, marks: &[u64]) {
        self.edges = EdgeMarks::new(marks);
    }

    /// The A/B edges seen so far.
    pub(crate) fn edges(&self) -> &EdgeMarks {
        &self.edges
    }

    /// Core calls so far (one per cycle without fast-forward).
    pub fn core_calls(&self) -> u64 {
        self.core_calls
    }

    /// The write-and-update frames since the last call, each with the cycle
    /// of its SYNC↑.
    pub fn take_updates(&mut self) -> std::vec::Drain<'_, (u64, DacFrame)> {
        self.updates.drain(..)
    }

    /// Mean disturbance since the last call, V (the value held now when
    /// no sub-step was since).
    pub fn take_mean_d(&mut self) -> f64 {
        self.dist.take_mean()
    }

    fn apply(&mut self, c: u64) {
        let v_dac = self.out.volts();
        let drive = if self.analog.drv {
            v_dac.clamp(-self.u_max, self.u_max)
        } else {
            0.0
        };
        self.analog.v_dac = v_dac;
        // the next sub-step is the next input change known ahead
        self.motion.set_horizon(self.dist.horizon());
        self.motion.set_input(c, drive + self.dist.held());
    }

    /// One clock cycle with the given reset and bus inputs.
    pub fn step(&mut self, i: CoreIn) -> CoreOut {
        self.run_cycles(i, 1).1
    }

    /// Up to `max` cycles (≥ 1) with the given reset and bus inputs held:
    /// per cycle without fast-forward, else as many as run before the rig's
    /// next event (see [`next_event`](Self::next_event)) and the core's
    /// next output change. Returns the cycles run and their outputs.
    pub fn advance(&mut self, i: CoreIn, max: u64) -> (u64, CoreOut) {
        assert!(max >= 1, "World::advance: max must be at least 1, got 0");
        self.run_cycles(i, if self.fast { max } else { 1 })
    }

    /// The first cycle after the current one (`self.cycle`, whose
    /// disturbance and settling steps are done and whose A/B were sampled)
    /// at which the rig itself must act: the next encoder A/B change, the
    /// next disturbance sub-step (when there is a disturbance), the next
    /// DAC settling step, or the next cycle the hook needs.
    pub fn next_event(&self) -> u64 {
        let c = self.cycle;
        let mut e = self.motion.next_event().min(self.dist.horizon());
        if let Some(s) = self.out.next_step() {
            e = e.min(s);
        }
        if let Some(h) = &self.hook {
            e = e.min(h.next_needed(c + 1));
        }
        e.max(c + 1)
    }

    /// Cycles from `self.cycle`, at most `max`: one cycle, or a run of held
    /// cycles up to the next event; the outputs seen are processed for the
    /// run's first cycle only, which is exact because the core shows the
    /// same outputs in all of them ([`CoreCycle::advance`]), and a run starts
    /// with an output the rig reacts to only when it is a single cycle
    /// (peeked with [`CoreCycle::outputs`]; a backend that cannot tell is
    /// stepped per cycle).
    fn run_cycles(&mut self, mut i: CoreIn, max: u64) -> (u64, CoreOut) {
        let c = self.cycle;
        self.own_steps(c);
        let p = self.motion.pins(c);
        (i.enc_a, i.enc_b, i.enc_z, i.probe) = (p.a, p.b, p.z, p.probe);
        self.edges.observe(c, (i.enc_a, i.enc_b));
        let limit = self.run_limit(c, max);
        let framed = self.frame_in_flight(c, &i);
        let (n, o) = self.run_core(&i, limit, max, framed.is_some());
        self.core_calls += 1;
        self.receive(c, n, &i, &o, framed);
        self.react(c, &i, &o);
        if n > 1 {
            // only without a disturbance, whose sub-steps are otherwise events
            self.dist.skip_to(c + n);
        }
        self.last = o;
        self.cycle += n;
        (n, o)
    }

    /// The rig's own steps due in cycle `c`: the disturbance sub-step and
    /// the DAC settling step, the plant's input re-applied when they
    /// change it.
    fn own_steps(&mut self, c: u64) {
        let mut changed = false;
        if c >= self.dist.next() {
            changed = self.substep(c);
        }
        changed |= self.out.step_due(c);
        if changed {
            self.apply(c);
        }
    }

    /// The longest run from cycle `c` (at most `max`): up to the next
    /// event, or 1 when the hook needs cycle `c` itself.
    fn run_limit(&mut self, c: u64, max: u64) -> u64 {
        let hook_now = self.hook.as_ref().is_some_and(|h| h.next_needed(c) == c);
        if self.probe_on && self.fast && self.hook_done() {
            self.keep_probe(); // the hook's last needed cycle has passed
        }
        if max > 1 && !hook_now {
            (self.next_event() - c).min(max)
        } else {
            1
        }
    }

    /// The DAC frame in flight that covers cycle `c` (fast-forward only; a
    /// frame starting now is taken as a transaction).
    fn frame_in_flight(&mut self, c: u64, i: &CoreIn) -> Option<FrameReplay> {
        if self.fast && self.frame.is_none() && !i.rst {
            self.frame = self
                .core
                .dac_frame_start()
                .map(|tx| FrameReplay { first: c, tx });
        }
        // a frame aborted by a disarm (SPEC §2.1) ends before the closed
        // form's SYNC rise: SYNC is high again
        if self.frame.is_some() && self.core.outputs(i).is_some_and(|o| o.dac_sync_n) {
            self.frame = None;
        }
        self.frame.filter(|f| f.covers(c))
    }

    /// One core call for a run of at most `limit` cycles with inputs `i`:
    /// a single cycle when the run's first outputs make the rig react.
    fn run_core(&mut self, i: &CoreIn, limit: u64, max: u64, framed: bool) -> (u64, CoreOut) {
        // a run may start with an output change only if the rig's reaction
        // to it (SYNC↑: a DAC update; drv_enable; dsp_irq↑) cannot change
        // the inputs of the cycles after it
        match (limit > 1).then(|| self.core.outputs(i)).flatten() {
            Some(p) if !self.reacts_to(&p) => {
                if framed {
                    self.core.advance_frames(i, limit)
                } else if self.hook_done() {
                    // the EMIF data pins matter in a run's last cycle only
                    // (the master latches there), unless a hook records them
                    let plan = self.core.plan_counts(i);
                    let limit = self.substeps_ahead(plan, limit, max);
                    self.core.advance_reads_planned(i, limit, plan)
                } else {
                    self.core.advance(i, limit)
                }
            }
            _ => (1, self.core.cycle(i)),
        }
    }

    /// The receiver over the run [c, c + n) (replayed from the frame in
    /// flight, or its first cycle observed); a write-and-update frame it
    /// completed updates the DAC output.
    fn receive(&mut self, c: u64, n: u64, i: &CoreIn, o: &CoreOut, framed: Option<FrameReplay>) {
        match framed {
            Some(f) => {
                f.replay(&mut self.dac, c, c + n);
                if i.rst || c + n >= f.rise() {
                    self.frame = None;
                }
            }
            None => {
                self.frame = None;
                self.dac.observe(c, o);
            }
        }
        if self.dac.frames.len() > self.frames_seen {
            self.frames_seen = self.dac.frames.len();
            let f = *self.dac.frames.last().expect("a frame");
            if f.cmd == jcservo_regs::DAC_CMD_WRITE_UPDATE {
                self.updates.push((c, f));
                if self.out.update(c, f.volts()) {
                    self.apply(c);
                }
            }
        }
    }

    /// The driver, the interrupt and the hook on the outputs `o` of cycle `c`.
    fn react(&mut self, c: u64, i: &CoreIn, o: &CoreOut) {
        if o.drv_enable != self.analog.drv {
            self.analog.drv = o.drv_enable;
            if !o.drv_enable {
                self.drv_fell.push(c);
            }
            self.apply(c);
        }
        if !o.dac_clr_n && self.last.dac_clr_n {
            self.dac_cleared.push(c);
            if self.out.update(c, 0.0) {
                self.apply(c);
            }
        }
        if o.dsp_irq && !self.last.dsp_irq {
            self.irq_pending = Some(c);
            self.irqs += 1;
        }
        if let Some(h) = self.hook.as_mut() {
            h.cycle(Tap {
                cycle: c,
                i,
                o,
                probe: self.core.probe(),
                analog: &self.analog,
                motion: &mut self.motion,
            });
        }
    }

    /// The disturbance sub-step due in cycle `c`: the value held from now
    /// on (also shown in waveforms); whether the plant input must be
    /// re-applied (there is a disturbance).
    fn substep(&mut self, c: u64) -> bool {
        let changed = self.dist.substep(c);
        self.analog.d = self.dist.held();
        changed
    }

    /// A run from `self.cycle` of `limit` cycles that a disturbance
    /// sub-step cuts: the sub-steps inside the run the core would make
    /// with `max` (at least [`ReadsPlan::cycles`]) are applied to the
    /// plant now, each at its cycle, as long as the encoder's A/B cannot
    /// change up to it; returns the run's new limit (the next sub-step,
    /// A/B change or other event after them). The disturbance is known
    /// ahead and no output of the run reacts to it, so the plant and the
    /// booking see every sub-step at its own cycle, as when stepped.
    ///
    /// ```text
    ///  c ─── s1 ─── s2 ─── s3 ──── A/B change    one core run, the plant's input set at s1, s2, s3
    /// ```
    fn substeps_ahead(&mut self, plan: Option<ReadsPlan>, mut limit: u64, max: u64) -> u64 {
        let c = self.cycle;
        // (a DAC settling step in flight keeps them events: one input change per cycle)
        if !self.dist.active()
            || self.out.settling()
            || c + limit != self.dist.next()
            || limit >= max
        {
            return limit;
        }
        let Some(run) = plan.map(|p| p.cycles(max)) else {
            return limit;
        };
        while c + limit == self.dist.next()
            && limit < run
            && self.motion.next_event() > self.dist.next()
        {
            let s = self.dist.next();
            self.substep(s);
            self.apply(s);
            limit = (self.next_event() - c).min(max);
        }
        limit
    }

    /// Whether outputs `o` after [`World::last`] make the rig act in their
    /// first cycle in a way that can change the following cycles' inputs:
    /// SYNC rising (a frame ends: a DAC update moves the plant),
    /// `drv_enable` changing (the driver), `dac_clr_n` falling (the DAC's
    /// CLEAR), `dsp_irq` rising (the firmware wakes). The other pins (SCLK,
    /// SDIN, SYNC falling, the EMIF data, `drv_pump`) are only recorded by
    /// the receiver, which needs their first cycle alone.
    fn reacts_to(&self, o: &CoreOut) -> bool {
        let l = &self.last;
        (o.dac_sync_n && !l.dac_sync_n)
            || o.drv_enable != l.drv_enable
            || (!o.dac_clr_n && l.dac_clr_n)
            || (o.dsp_irq && !l.dsp_irq)
    }

    /// The settling time constant of the DAC output, cycles (0: steps).
    pub fn set_settling(&mut self, tau_cycles: u64) {
        self.out.set_settling(tau_cycles);
    }

    /// `n` idle bus cycles.
    pub fn idle(&mut self, n: u64) {
        let end = self.cycle + n;
        while self.cycle < end {
            self.advance(CoreIn::default(), end - self.cycle);
        }
    }

    /// Idles until `dsp_irq` has risen (or `limit` cycles); takes it.
    pub fn wait_irq(&mut self, limit: u64) -> Option<u64> {
        let end = self.cycle + limit;
        while self.irq_pending.is_none() && self.cycle < end {
            self.advance(CoreIn::default(), end - self.cycle);
        }
        self.irq_pending.take()
    }
}
