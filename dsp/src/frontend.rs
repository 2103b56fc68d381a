//! The measurement front end: what the law and the observer see, formed from
//! the core's registers (or, in a floating simulation, from an ideal sensor).
//!
//! ```text
//!  POSITION ─► unwrap (i64) ─► + home ─► Counts ──► Frame (origin near θ) ─► θ_rel ──┐
//!  VELOCITY ─► Q16.16 → rad/s ───────────────┐                                       │
//!  EDGE_TIME, TICK_TIME ─► DSP-side M/T ─────┼─► velocity source ─► θ̇ ─────────────┤
//!  u, d̂ (prev. sample) ─► SensorChain ───────┘   (Register | DspMt | Estimator)     ▼
//!                                              Sensed { law: θ_rel, θ̇; observer: θ_rel, θ̇; shift }
//! ```
//!
//! One copy of the sensor arithmetic: the register-level firmware
//! ([`crate::firmware`]) and the floating closed loop of the test bench both
//! call this module.
//!
//! # Rules
//! * POSITION counts from reset; `home` is the absolute count of POSITION = 0
//!   (a homing offset), so the absolute position is `home + unwrapped`.
//! * The law sees positions relative to a [`Frame`] whose origin follows the
//!   machine ([`Frame::follow`]); when it moves, [`Sensed::shift`] reports the
//!   shift so the caller moves the observer ([`crate::Controller::shift`]),
//!   and the estimator here is moved with it. References are mapped with
//!   [`Frontend::reference`].
//! * Velocity sources:
//!   - [`VelocitySource::Register`]: the VELOCITY register (Q16.16 counts per
//!     period, M or M/T per the core's CONTROL.VEL_MODE);
//!   - [`VelocitySource::DspMt`]: the DSP-side M/T from EDGE_TIME/TICK_TIME
//!     ([`MtEstimator`]);
//!   - [`VelocitySource::Estimator`]: the [`SensorChain`]: a fast plant-model
//!     observer (u + d̂ as known input) for the disturbance observer and a
//!     quiet one (a play around a slower observer) for the law; positions
//!     come back relative to the present count and are placed in the frame
//!     here, so no f32 ever holds an absolute position.
//! * The law and the observer may get different measurements
//!   ([`Sensed::law`], [`Sensed::observer`]; the same except with the
//!   chain); pass them to [`crate::Controller::step_split`].
//! * A reading that cannot be formed (an ideal θ that is not finite) is
//!   passed on as NaN; the controller's output stage then latches its fault.

use crate::controller::Measurement;
use crate::params::{Model, ParamError};
use crate::position::{Counts, Frame};
use crate::sensor::{
    velocity_q16_to_rad_s, ChainConfig, MtEstimator, PositionUnwrapper, Registers, SensorChain,
    Snapshot,
};

/// One tick's register snapshot, as the firmware read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RegSample {
    /// POSITION (i32 counts since reset, wraps).
    pub position: i32,
    /// VELOCITY (Q16.16 counts per sample period).
    pub velocity: i32,
    /// STATUS bits.
    pub status: u32,
    /// EDGE_TIME (u32 clock cycles).
    pub edge_time: u32,
    /// TICK_TIME (u32 clock cycles).
    pub tick_time: u32,
}

/// Where θ̇ comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VelocitySource {
    /// The core's VELOCITY register.
    Register,
    /// DSP-side M/T from EDGE_TIME and TICK_TIME.
    DspMt,
    /// The measurement chain ([`SensorChain`]; θ too).
    #[default]
    Estimator,
}

/// Front-end settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontendConfig {
    /// Velocity source.
    pub velocity: VelocitySource,
    /// Absolute count of POSITION = 0.
    pub home: i64,
    /// The measurement chain's design (its `origin` is not used: positions
    /// are placed in the frame here).
    pub chain: ChainConfig,
    /// DSP-side M/T standstill timeout, clock cycles.
    pub mt_timeout: u32,
}

impl Default for FrontendConfig {
    fn default() -> Self {
        Self {
            velocity: VelocitySource::Estimator,
            home: 0,
            chain: ChainConfig::default(),
            mt_timeout: MtEstimator::DEFAULT_TIMEOUT,
        }
    }
}

/// What the law and the observer get for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensed {
    /// For the law: θ relative to the frame's origin (rad) and θ̇ (rad/s).
    pub law: Measurement,
    /// For the disturbance observer (the same as `law` except with the chain).
    pub observer: Measurement,
    /// The measured absolute position (whole counts; fraction 0 from registers).
    pub position: Counts,
    /// The frame moved by this much (rad) before this reading; 0 mostly.
    pub shift: f32,
    /// DSP-side M/T velocity (rad/s), computed for monitoring whatever the source.
    pub mt_omega: f32,
}

/// The measurement front end.
#[derive(Debug, Clone)]
pub struct Frontend {
    cfg: FrontendConfig,
    unwrap: PositionUnwrapper,
    mt: MtEstimator,
    chain: Option<SensorChain>,
    frame: Frame,
    started: bool,
}

impl Frontend {
    /// A front end for the controller's model `m`.
    pub fn new(cfg: FrontendConfig, m: Model) -> Result<Self, ParamError> {
        let chain = match cfg.velocity {
            VelocitySource::Estimator => Some(SensorChain::new(m, cfg.chain)?),
            _ => None,
        };
        Ok(Self {
            cfg,
            unwrap: PositionUnwrapper::new(),
            mt: MtEstimator::new(cfg.mt_timeout),
            chain,
            frame: Frame::default(),
            started: false,
        })
    }

    /// The settings.
    pub fn config(&self) -> &FrontendConfig {
        &self.cfg
    }

    /// The present frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// A reference position in the law's frame, rad.
    pub fn reference(&self, target: Counts) -> f32 {
        self.frame.to_rel(target)
    }

    /// Back to the state before the first reading (after a re-arm).
    pub fn restart(&mut self) {
        self.unwrap = PositionUnwrapper::new();
        self.mt = MtEstimator::new(self.cfg.mt_timeout);
        if let Some(c) = self.chain.as_mut() {
            c.reset();
        }
        self.started = false;
    }

    fn locate(&mut self, present: i64) -> f32 {
        if !self.started {
            self.started = true;
            self.frame = Frame::at(present);
            return 0.0;
        }
        self.frame.follow(present)
    }

    /// One tick from the registers. `u_prev` is the voltage written in the
    /// previous sample (applied from a DAC delay after its tick on; the
    /// chain splits the period itself) and `d_hat_prev` the observer's
    /// estimate then (0 without observer).
    pub fn from_registers(&mut self, s: &RegSample, u_prev: f32, d_hat_prev: f32) -> Sensed {
        let mt_omega = self.mt.update(&Snapshot {
            position: s.position,
            edge_time: s.edge_time,
            tick_time: s.tick_time,
        });
        if let Some(c) = self.chain.as_mut() {
            let regs = Registers {
                position: s.position,
                velocity: s.velocity,
                edge_time: s.edge_time,
                tick_time: s.tick_time,
            };
            let (n, out) = c.update_local(&regs, u_prev, d_hat_prev);
            let counts = self.cfg.home + n;
            let shift = self.locate(counts);
            let base = self.frame.to_rel(Counts::new(counts));
            let at = |m: Measurement| Measurement {
                theta: base + m.theta,
                omega: m.omega,
            };
            return Sensed {
                law: at(out.law),
                observer: at(out.observer),
                position: Counts::new(counts),
                shift,
                mt_omega,
            };
        }
        let counts = self.cfg.home + self.unwrap.update(s.position);
        let shift = self.locate(counts);
        let position = Counts::new(counts);
        let theta = self.frame.to_rel(position);
        let omega = match self.cfg.velocity {
            VelocitySource::DspMt => mt_omega,
            _ => velocity_q16_to_rad_s(s.velocity, crate::params::TS),
        };
        let m = Measurement { theta, omega };
        Sensed {
            law: m,
            observer: m,
            position,
            shift,
            mt_omega,
        }
    }

    /// One tick from an ideal sensor: the absolute position `pos` and θ̇.
    pub fn from_ideal(&mut self, pos: Option<Counts>, omega: f32) -> Sensed {
        let Some(pos) = pos else {
            let m = Measurement {
                theta: f32::NAN,
                omega,
            };
            return Sensed {
                law: m,
                observer: m,
                ..Sensed::default()
            };
        };
        let shift = self.locate(pos.whole);
        let m = Measurement {
            theta: self.frame.to_rel(pos),
            omega,
        };
        Sensed {
            law: m,
            observer: m,
            position: pos,
            shift,
            mt_omega: omega,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::RAD_PER_COUNT;

    fn fe(v: VelocitySource, home: i64) -> Frontend {
        Frontend::new(
            FrontendConfig {
                velocity: v,
                home,
                ..FrontendConfig::default()
            },
            Model::nominal(),
        )
        .unwrap()
    }

    #[test]
    fn register_positions_are_relative_to_a_following_origin() {
        // home at 10⁶ revolutions; POSITION wraps through i32 on the way
        let home = 262_144_000_000i64;
        let mut f = fe(VelocitySource::Register, home);
        let s = f.from_registers(&RegSample::default(), 0.0, 0.0);
        assert_eq!(s.law.theta, 0.0);
        assert_eq!(s.position.whole, home);
        // reference 2 rad ahead, in counts
        let target = Counts::new(home + 83_443);
        assert!((f.reference(target) - 83_443.0 * RAD_PER_COUNT).abs() < 1e-6);
        // one count and a velocity of one count per period
        let s = f.from_registers(
            &RegSample {
                position: 1,
                velocity: 1 << 16,
                ..RegSample::default()
            },
            0.0,
            0.0,
        );
        assert!((s.law.theta - RAD_PER_COUNT).abs() < 1e-9);
        assert!((s.law.omega - RAD_PER_COUNT / crate::params::TS).abs() < 1e-3);
        // far away: the frame re-bases and says by how much
        let far = i32::MAX;
        let s = f.from_registers(
            &RegSample {
                position: far,
                ..RegSample::default()
            },
            0.0,
            0.0,
        );
        assert!(s.shift > 0.0);
        assert_eq!(f.frame().origin(), home + far as i64);
        assert_eq!(s.law.theta, 0.0);
        // past the i32 wrap the count keeps increasing
        let s = f.from_registers(
            &RegSample {
                position: far.wrapping_add(10),
                ..RegSample::default()
            },
            0.0,
            0.0,
        );
        assert_eq!(s.position.whole, home + far as i64 + 10);
        assert!((s.law.theta - 10.0 * RAD_PER_COUNT).abs() < 1e-9);
    }

    #[test]
    fn estimator_is_moved_with_the_frame() {
        let mut f = fe(VelocitySource::Estimator, 0);
        f.from_registers(&RegSample::default(), 0.0, 0.0);
        // settle at the edge of the window (no re-base yet) ...
        let at = |n: i64| RegSample {
            position: n as i32,
            ..RegSample::default()
        };
        let edge = Frame::REBASE_COUNTS;
        for _ in 0..3000 {
            let s = f.from_registers(&at(edge), 0.0, 0.0);
            assert_eq!(s.shift, 0.0);
        }
        // ... then one count further: the frame re-bases, and the estimate
        // stays on the measurement in the new frame instead of jumping by
        // the shift (1.57 rad)
        let s = f.from_registers(&at(edge + 1), 0.0, 0.0);
        assert!((s.shift - (edge + 1) as f32 * RAD_PER_COUNT).abs() < 1e-6);
        for m in [s.law, s.observer] {
            assert!(
                (m.theta - 0.5 * RAD_PER_COUNT).abs() < 2.0 * RAD_PER_COUNT,
                "θ̂ in the new frame: {} rad",
                m.theta
            );
        }
    }

    #[test]
    fn ideal_nan_is_passed_on() {
        let mut f = fe(VelocitySource::Register, 0);
        assert!(f.from_ideal(None, 0.0).law.theta.is_nan());
        let p = Counts::from_f64(1234.5).unwrap();
        // the origin is the first reading's whole count
        let s = f.from_ideal(Some(p), 1.0);
        assert!((s.law.theta - 0.5 * RAD_PER_COUNT).abs() < 1e-9);
        let s = f.from_ideal(Counts::from_f64(1236.0), 1.0);
        assert!((s.law.theta - 2.0 * RAD_PER_COUNT).abs() < 1e-9);
    }
}
