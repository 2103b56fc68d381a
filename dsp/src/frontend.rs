//! The measurement front end: what the law and the observer see, formed from
//! the core's registers (or, in a floating simulation, from an ideal sensor).
//!
//! ```text
//!  POSITION ─► unwrap (i64) ─► + home ─► Counts ──► Frame (origin near θ) ─► θ_rel ──┐
//!  VELOCITY ─► Q16.16 → rad/s ───────────────┐                                       │
//!  EDGE_TIME, TICK_TIME ─► DSP-side M/T ─────┼─► velocity source ─► θ̇ ─────────────┤
//!  applied u (prev. period) ─► StateEstimator ┘   (Register | DspMt | Estimator)     ▼
//!                                                                         Sensed { θ_rel, θ̇, shift }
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
//!   - [`VelocitySource::Estimator`]: θ and θ̇ both from the plant-model
//!     [`StateEstimator`], fed the count's cell centre and the applied voltage.
//! * A reading that cannot be formed (an ideal θ that is not finite) is
//!   passed on as NaN; the controller's output stage then latches its fault.

use crate::params::{Model, ParamError};
use crate::position::{Counts, Frame};
use crate::sensor::{
    velocity_q16_to_rad_s, MtEstimator, PositionUnwrapper, Snapshot, StateEstimator, RAD_PER_COUNT,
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
    /// The plant-model state estimator (θ too).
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
    /// State-estimator bandwidth ω_o, rad/s.
    pub estimator_bandwidth: f32,
    /// DSP-side M/T standstill timeout, clock cycles.
    pub mt_timeout: u32,
}

impl Default for FrontendConfig {
    fn default() -> Self {
        Self {
            velocity: VelocitySource::Estimator,
            home: 0,
            estimator_bandwidth: StateEstimator::DEFAULT_BANDWIDTH,
            mt_timeout: MtEstimator::DEFAULT_TIMEOUT,
        }
    }
}

/// What the law and the observer get for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensed {
    /// θ relative to the frame's origin, rad.
    pub theta: f32,
    /// θ̇, rad/s.
    pub omega: f32,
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
    est: Option<StateEstimator>,
    frame: Frame,
    started: bool,
}

impl Frontend {
    /// A front end for the controller's model `m`.
    pub fn new(cfg: FrontendConfig, m: Model) -> Result<Self, ParamError> {
        let est = match cfg.velocity {
            VelocitySource::Estimator => Some(StateEstimator::new(m, cfg.estimator_bandwidth)?),
            _ => None,
        };
        Ok(Self {
            cfg,
            unwrap: PositionUnwrapper::new(),
            mt: MtEstimator::new(cfg.mt_timeout),
            est,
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
        if let Some(e) = self.est.as_mut() {
            e.reset();
        }
        self.started = false;
    }

    fn locate(&mut self, present: i64) -> f32 {
        if !self.started {
            self.started = true;
            self.frame = Frame::at(present);
            return 0.0;
        }
        let shift = self.frame.follow(present);
        if shift != 0.0 {
            if let Some(e) = self.est.as_mut() {
                e.shift(shift);
            }
        }
        shift
    }

    /// One tick from the registers; `u_applied_prev` is the voltage the plant
    /// got over the period that just ended (for the estimator).
    pub fn from_registers(&mut self, s: &RegSample, u_applied_prev: f32) -> Sensed {
        let counts = self.cfg.home + self.unwrap.update(s.position);
        let shift = self.locate(counts);
        let position = Counts::new(counts);
        let theta_raw = self.frame.to_rel(position);
        let mt_omega = self.mt.update(&Snapshot {
            position: s.position,
            edge_time: s.edge_time,
            tick_time: s.tick_time,
        });
        let (theta, omega) = match (self.cfg.velocity, self.est.as_mut()) {
            (VelocitySource::Register, _) => (
                theta_raw,
                velocity_q16_to_rad_s(s.velocity, crate::params::TS),
            ),
            (VelocitySource::DspMt, _) => (theta_raw, mt_omega),
            (VelocitySource::Estimator, Some(e)) => {
                // the count is a cell [n, n+1)·q: feed its centre
                e.update(theta_raw + 0.5 * RAD_PER_COUNT, u_applied_prev)
            }
            (VelocitySource::Estimator, None) => unreachable!("built with an estimator"),
        };
        Sensed {
            theta,
            omega,
            position,
            shift,
            mt_omega,
        }
    }

    /// One tick from an ideal sensor: the absolute position `pos` and θ̇.
    pub fn from_ideal(&mut self, pos: Option<Counts>, omega: f32) -> Sensed {
        let Some(pos) = pos else {
            return Sensed {
                theta: f32::NAN,
                omega,
                ..Sensed::default()
            };
        };
        let shift = self.locate(pos.whole);
        Sensed {
            theta: self.frame.to_rel(pos),
            omega,
            position: pos,
            shift,
            mt_omega: omega,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let s = f.from_registers(&RegSample::default(), 0.0);
        assert_eq!(s.theta, 0.0);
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
        );
        assert!((s.theta - RAD_PER_COUNT).abs() < 1e-9);
        assert!((s.omega - RAD_PER_COUNT / crate::params::TS).abs() < 1e-3);
        // far away: the frame re-bases and says by how much
        let far = i32::MAX;
        let s = f.from_registers(
            &RegSample {
                position: far,
                ..RegSample::default()
            },
            0.0,
        );
        assert!(s.shift > 0.0);
        assert_eq!(f.frame().origin(), home + far as i64);
        assert_eq!(s.theta, 0.0);
        // past the i32 wrap the count keeps increasing
        let s = f.from_registers(
            &RegSample {
                position: far.wrapping_add(10),
                ..RegSample::default()
            },
            0.0,
        );
        assert_eq!(s.position.whole, home + far as i64 + 10);
        assert!((s.theta - 10.0 * RAD_PER_COUNT).abs() < 1e-9);
    }

    #[test]
    fn estimator_is_moved_with_the_frame() {
        let mut f = fe(VelocitySource::Estimator, 0);
        f.from_registers(&RegSample::default(), 0.0);
        // settle at the edge of the window (no re-base yet) ...
        let at = |n: i64| RegSample {
            position: n as i32,
            ..RegSample::default()
        };
        let edge = Frame::REBASE_COUNTS;
        for _ in 0..3000 {
            let s = f.from_registers(&at(edge), 0.0);
            assert_eq!(s.shift, 0.0);
        }
        // ... then one count further: the frame re-bases, and the estimate
        // stays on the measurement in the new frame instead of jumping by
        // the shift (1.57 rad)
        let s = f.from_registers(&at(edge + 1), 0.0);
        assert!((s.shift - (edge + 1) as f32 * RAD_PER_COUNT).abs() < 1e-6);
        assert!(
            s.theta.abs() < 2.0 * RAD_PER_COUNT,
            "θ̂ in the new frame: {} rad",
            s.theta
        );
    }

    #[test]
    fn ideal_nan_is_passed_on() {
        let mut f = fe(VelocitySource::Register, 0);
        assert!(f.from_ideal(None, 0.0).theta.is_nan());
        let p = Counts::from_f64(1234.5).unwrap();
        // the origin is the first reading's whole count
        let s = f.from_ideal(Some(p), 1.0);
        assert!((s.theta - 0.5 * RAD_PER_COUNT).abs() < 1e-9);
        let s = f.from_ideal(Counts::from_f64(1236.0), 1.0);
        assert!((s.theta - 2.0 * RAD_PER_COUNT).abs() < 1e-9);
    }
}
