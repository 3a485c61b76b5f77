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

/// The most ticks a sampled profile holds (8 bytes each): a move longer than that at its tick
/// (a tick far below a controller's) is timed by the quintic instead.
pub(crate) const MAX_PROFILE_TICKS: usize = 1 << 22;

impl TimeLaw {
    /// The law of a move by `distance` (rad, the largest joint's) within `limits` at the tick
    /// `dt`, with its number of ticks n ≥ 1: the quintic stretched to whole ticks when neither
    /// an acceleration nor a jerk limit is set; else Ruckig's time-optimal rest-to-rest profile
    /// of s within V/D, A/D and J/D (D = `distance`, so that every joint keeps V, A and J),
    /// sampled at the ticks, or the quintic of [`quintic_duration`] if Ruckig finds none (or
    /// one with a sample that is not finite, or one of more than [`MAX_PROFILE_TICKS`] ticks,
    /// which the quintic times without samples).
    pub(crate) fn for_move(distance: f64, limits: &SafetyLimits, dt: f64) -> (Self, usize) {
        let quintic_law = || {
            let ticks = super::whole_ticks(quintic_duration(distance, limits).max(dt) / dt);
            let duration = ticks as f64 * dt;
            (Self::Quintic { duration }, ticks)
        };
        if !limits.limits_acceleration_or_jerk() || distance == 0.0 {
            return quintic_law();
        }
        let Some(trajectory) = time_optimal(distance, limits) else {
            return quintic_law();
        };
        let ticks = trajectory.get_duration().max(dt) / dt;
        if ticks.is_nan() || ticks > MAX_PROFILE_TICKS as f64 {
            return quintic_law();
        }
        let ticks = super::whole_ticks(ticks);
        let samples: Arc<[f64]> = (0..=ticks)
            .map(|k| {
                if k == ticks {
                    1.0
                } else {
                    // Ruckig's samples may pass 0 or 1 by rounding.
                    trajectory.at_time(k as f64 * dt).0[0].clamp(0.0, 1.0)
                }
            })
            .collect();
        if !samples.iter().all(|s| s.is_finite()) {
            return quintic_law();
        }
        (Self::Profile { dt, samples }, ticks)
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
                // Not NaN (max drops it); compared before the cast, so that a huge or infinite
                // t is past the end.
                let x = (t / dt).max(0.0);
                if x >= (samples.len() - 1) as f64 {
                    return 1.0;
                }
                let k = x.floor() as usize;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A profile's progress rises from 0 to 1 and stays there at any time after, however late.
    #[test]
    fn progress_is_defined_at_any_time() {
        let limits = SafetyLimits {
            max_joint_acceleration: 5.0,
            max_joint_jerk: 50.0,
            ..SafetyLimits::default()
        };
        let (law, ticks) = TimeLaw::for_move(0.7, &limits, 0.008);
        assert!(matches!(law, TimeLaw::Profile { .. }));
        let mut last = 0.0;
        for k in 0..=ticks {
            let s = law.progress(k as f64 * 0.008);
            assert!((0.0..=1.0).contains(&s) && s >= last, "{k}: {s}");
            last = s;
        }
        assert_eq!(law.progress(-1.0), 0.0);
        for t in [ticks as f64 * 0.008, 1e300, f64::INFINITY] {
            assert_eq!(law.progress(t), 1.0, "{t}");
        }
        assert_eq!(law.progress(f64::NAN), 0.0);
    }
}
