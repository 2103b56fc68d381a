//! Per-cycle observers of the rig (waveforms, recorders): what a hook sees
//! of a cycle ([`Tap`], with the loop's [`Analog`] values), the
//! [`CycleHook`] trait and several hooks as one ([`Hooks`]). The
//! [`World`](super::world::World) calls them.

use jcservo_model::core::{CoreIn, CoreOut, CoreProbe};

use super::motion::Motion;

/// The analog side at a cycle, and the loop's latest values, for waveforms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Analog {
    /// DAC output voltage, V.
    pub v_dac: f64,
    /// Disturbance, V.
    pub d: f64,
    /// Driver enabled.
    pub drv: bool,
    /// Reference (absolute), rad.
    pub r: f64,
    /// The law's u*, V.
    pub u_star: f64,
    /// The observer's d̂, V.
    pub d_hat: f64,
    /// The JCTOC's ρ.
    pub rho: f64,
    /// The firmware's interrupt handler is running.
    pub isr: bool,
}

/// What a per-cycle observer sees of one cycle.
pub struct Tap<'a> {
    /// The cycle.
    pub cycle: u64,
    /// Core inputs.
    pub i: &'a CoreIn,
    /// Core outputs.
    pub o: &'a CoreOut,
    /// The core's internals, where the backend has them.
    pub probe: Option<&'a CoreProbe>,
    /// The analog side.
    pub analog: &'a Analog,
    /// Plant and encoder (for θ, θ̇ at this cycle).
    pub motion: &'a mut Motion,
}

/// A per-cycle observer of the rig (waveforms).
///
/// With fast-forward the World calls [`cycle`](CycleHook::cycle) only for
/// the first cycle of each run of held cycles; [`next_needed`](CycleHook::next_needed)
/// says which cycles the hook must see one by one, and the World steps
/// those per cycle. The default, every cycle, is always right.
pub trait CycleHook {
    /// Called once per cycle after the core stepped (with fast-forward:
    /// once per run of cycles, for its first one; every cycle the hook
    /// needs is a run of its own).
    fn cycle(&mut self, tap: Tap<'_>);
    /// The first cycle ≥ `c` this hook must see (`u64::MAX`: none). The
    /// default is `c`: every cycle, so a hook that does not say is stepped
    /// per cycle for the whole run.
    fn next_needed(&self, c: u64) -> u64 {
        c
    }
}

/// Several per-cycle observers as one (the World carries a single hook):
/// each sees every cycle, in vector order.
///
/// ```text
/// world.set_hook(Some(Box::new(Hooks(vec![Box::new(waves.clone()), Box::new(rec.clone())]))));
/// ```
#[derive(Default)]
pub struct Hooks(pub Vec<Box<dyn CycleHook>>);

impl CycleHook for Hooks {
    fn cycle(&mut self, tap: Tap<'_>) {
        let Tap {
            cycle,
            i,
            o,
            probe,
            analog,
            motion,
        } = tap;
        for h in &mut self.0 {
            h.cycle(Tap {
                cycle,
                i,
                o,
                probe,
                analog,
                motion: &mut *motion,
            });
        }
    }

    /// The earliest cycle any of them needs.
    fn next_needed(&self, c: u64) -> u64 {
        self.0
            .iter()
            .map(|h| h.next_needed(c))
            .min()
            .unwrap_or(u64::MAX)
    }
}
