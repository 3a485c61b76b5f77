//! The time law of a joint move: its progress s(t) from 0 to 1 along the straight line in joint
//! space, the quintic at the speed limit, or with acceleration and jerk limits Ruckig's
//! time-optimal jerk-limited profile.

use std::sync::Arc;

use ruckig::{InputParameter, Ruckig, Trajectory};

use super::joint_move::{quintic, quintic_duration};
use crate::SafetyLimits;

/// How a joint move's progress s runs from 0 to 1.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TimeLaw {
    /// s = quintic(t/T) over the duration T.
    Quintic {
        /// T (s).
        duration: f64,
    },
    /// Ruckig's profile sampled at every tick: s at t = k·dt for k = 0 … n, the last 1.
    Profile {
        /// The tick (s).
        dt: f64,
        /// s at each tick.
        samples: Arc<[f64]>,
    },
}

impl TimeLaw {
    /// The law of a move by `distance` (rad, the largest joint's) within `limits` at the tick
    /// `dt`, with its number of ticks n ≥ 1: the quintic stretched to whole ticks when neither
    /// an acceleration nor a jerk limit is set; else Ruckig's time-optimal rest-to-rest profile
    /// of s within V/D, A/D and J/D (D = `distance`, so that every joint keeps V, A and J),
    /// sampled at the ticks, or the quintic of [`quintic_duration`] if Ruckig finds none.
    pub(crate) fn for_move(distance: f64, limits: &SafetyLimits, dt: f64) -> (Self, usize) {
        let quintic_law = || {
            let ticks = super::whole_ticks(quintic_duration(distance, limits).max(dt) / dt);
            let duration = ticks as f64 * dt;
            (Self::Quintic { duration }, ticks)
        };
        let unlimited = limits.max_joint_acceleration == f64::INFINITY
            && limits.max_joint_jerk == f64::INFINITY;
        if unlimited || distance == 0.0 {
            return quintic_law();
        }
        match time_optimal(distance, limits) {
            Some(trajectory) => {
                let ticks = super::whole_ticks(trajectory.get_duration().max(dt) / dt);
                let samples: Arc<[f64]> = (0..=ticks)
                    .map(|k| {
                        if k == ticks {
                            1.0
                        } else {
                            trajectory.at_time(k as f64 * dt).0[0].clamp(0.0, 1.0)
                        }
                    })
                    .collect();
                (Self::Profile { dt, samples }, ticks)
            }
            None => quintic_law(),
        }
    }

    /// The progress at tick k of n: quintic(k/n), or the profile's sample.
    pub(crate) fn at_tick(&self, k: usize, ticks: usize) -> f64 {
        match self {
            Self::Quintic { .. } => quintic(k as f64 / ticks as f64),
            Self::Profile { samples, .. } => samples[k.min(samples.len() - 1)],
        }
    }

    /// The progress at time `t` (s), 0 before the start and 1 from the end on; between the
    /// ticks of a profile, its samples joined linearly.
    pub(crate) fn progress(&self, t: f64) -> f64 {
        match self {
            Self::Quintic { duration } => {
                if *duration > 0.0 {
                    quintic(t / duration)
                } else {
                    1.0
                }
            }
            Self::Profile { dt, samples } => {
                let x = (t / dt).max(0.0);
                let k = x.floor() as usize;
                if k + 1 >= samples.len() {
                    return 1.0;
                }
                let f = x - k as f64;
                samples[k] + (samples[k + 1] - samples[k]) * f
            }
        }
    }
}

/// Ruckig's time-optimal profile of s from rest at 0 to rest at 1 within V/D, A/D, J/D (less
/// [`crate::LIMIT_MARGIN`]), or `None` where it reports none.
fn time_optimal(distance: f64, limits: &SafetyLimits) -> Option<Trajectory> {
    // Aimed just inside the limits, for the rounding of the joints (LIMIT_MARGIN).
    let scale = (1.0 - crate::safety::LIMIT_MARGIN) / distance.abs();
    let mut input = InputParameter::new(1);
    input.target_position = vec![1.0];
    input.max_velocity = vec![limits.max_joint_speed * scale];
    input.max_acceleration = vec![limits.max_joint_acceleration * scale];
    input.max_jerk = vec![limits.max_joint_jerk * scale];
    let mut trajectory = Trajectory::new_direct(1);
    let result = Ruckig::new_direct_and_offline(1).calculate(&mut input, &mut trajectory);
    let finished = matches!(result, ruckig::Result::Working | ruckig::Result::Finished);
    (finished && trajectory.get_duration().is_finite()).then_some(trajectory)
}
