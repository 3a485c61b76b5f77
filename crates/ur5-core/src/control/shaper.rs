//! Commanded joint velocities within the speed, acceleration and jerk limits, tick by tick.

use crate::safety::LIMIT_MARGIN;
use crate::{Joints, SafetyLimits};

/// The velocity and acceleration last commanded to each joint, and the shaping of the next
/// command. One shaper serves one run: its limits and tick must be the same on every call, and
/// valid ([`crate::control::Settings::validate`]), for what follows to hold.
///
/// A controller's raw command (the joint velocity its rule asks for) goes through it; it
/// commands, joint by joint, the velocity nearest the raw one that a
/// real arm can follow within [`SafetyLimits`]' speed V, acceleration A and jerk J (the same
/// for every joint): with v and a the last tick's velocity and acceleration (the finite
/// differences v = Δq/h, a = Δv/h of the commanded joints, h the tick), the next acceleration
/// a′ lies within a ± J·h and ±A, and the state (v + a′h, a′) can still come to a steady
/// velocity within ±V.
///
/// **Braking.** From acceleration a′ > 0, lowering it by J·h every tick (and the last remainder
/// in one tick) adds G(a′) = h·Σᵢ₌₁ⁿ (a′ − i·J·h), n = ⌊a′/(J·h)⌋, to the velocity before it is
/// steady. The velocity a state ends at when it brakes is E(a′) = v + a′h + G(a′) (and
/// v + a′h − G(−a′) for a′ < 0), which grows with a′; at the breakpoints a′ = m·J·h it is
/// v + J·h²·m(m+1)/2. The shaper commands the raw velocity r (clamped to ±V) itself where
/// that keeps the limits and r is itself such a motion (a′ = (r − v)/h within a ± J·h and ±A
/// and within J·h of r's own change over the tick, E(a′) within ±V): a smooth command passes
/// unchanged. Otherwise it takes a′ = E⁻¹(r) clamped into a ± J·h and ±A: it
/// moves towards r as fast as the limits allow and lands on it without overshoot when r holds
/// still.
///
/// **Why the limits hold.** Braking from a state is itself a choice of a′ (a − J·h, or 0 once
/// |a| ≤ J·h) that ends at the same E, so once a state ends within ±V every later one can too;
/// the raw command is taken only where its E is within ±V, and the clamped landing a′ lies
/// between that braking choice and E⁻¹(r) (E is monotonic), where E is within ±V. Every commanded velocity is therefore within ±V, every change of it within A·h, every
/// change of the acceleration within J·h, to rounding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct JointShaper {
    velocity: Joints,
    acceleration: Joints,
    /// The last raw velocity, clamped to ±V.
    raw: Joints,
}

impl JointShaper {
    /// A shaper for an arm at rest.
    pub(crate) fn at_rest() -> Self {
        Self::default()
    }

    /// The last commanded joint velocity (rad/s).
    pub(crate) fn velocity(&self) -> &Joints {
        &self.velocity
    }

    /// The last commanded joint acceleration (rad/s²).
    pub(crate) fn acceleration(&self) -> &Joints {
        &self.acceleration
    }

    /// Whether the arm can stop where it is: every velocity and acceleration zero, to a relative
    /// 1e-12 of the limits; always with neither an acceleration nor a jerk limit (it stops in
    /// no time).
    pub(crate) fn is_at_rest(&self, limits: &SafetyLimits) -> bool {
        !limits.limits_acceleration_or_jerk()
            || (self.velocity.amax() <= 1e-12 * limits.max_joint_speed
                && self.acceleration.amax() <= 1e-12 * limits.max_joint_acceleration)
    }

    /// The joint step Δq to command over a tick of `h` seconds for the raw step `raw` (the
    /// rule's, raw velocity `raw`/h); its velocity Δq/h and acceleration become the last
    /// commanded ones. A non-finite raw value commands braking on that joint. With neither an
    /// acceleration nor a jerk limit (both infinite), a raw step faster than V is scaled down
    /// as a whole instead, its direction kept: raw · min(1, V·h / maxᵢ|rawᵢ|).
    pub(crate) fn shape(&mut self, raw: &Joints, limits: &SafetyLimits, h: f64) -> Joints {
        let raw = raw.map(|r| if r.is_finite() { r } else { 0.0 });
        let speed = limits.max_joint_speed;
        let raw_velocity = (raw / h).map(|r| r.max(-speed).min(speed));
        let step = if !limits.limits_acceleration_or_jerk() {
            let largest = raw.amax();
            let allowed = limits.max_joint_speed * h;
            if largest > allowed {
                raw * (allowed / largest)
            } else {
                raw
            }
        } else {
            self.limited(&(raw / h), limits, h) * h
        };
        self.raw = raw_velocity;
        let velocity = step / h;
        self.acceleration = (velocity - self.velocity) / h;
        self.velocity = velocity;
        step
    }

    /// The velocity to command for the raw velocity `raw` within all three limits.
    fn limited(&self, raw: &Joints, limits: &SafetyLimits, h: f64) -> Joints {
        // Aimed just inside the limits, for the rounding of the joints (LIMIT_MARGIN).
        let inside = 1.0 - LIMIT_MARGIN;
        let speed = limits.max_joint_speed * inside;
        let acceleration = limits.max_joint_acceleration * inside;
        let jerk = limits.max_joint_jerk * inside;
        Joints::from_fn(|i, _| {
            // max/min, not clamp: never a panic, whatever the state.
            let target = raw[i].max(-speed).min(speed);
            let (v, a) = (self.velocity[i], self.acceleration[i]);
            let lo = f64::max(a - jerk * h, -acceleration);
            let hi = f64::min(a + jerk * h, acceleration);
            // The raw command itself where it is a motion within the limits (its own
            // acceleration within a tick's jerk of the one it needs) that can still stop within
            // ±V; else the landing on it.
            let direct = (target - v) / h;
            let own = (target - self.raw[i]) / h;
            let next = if (lo..=hi).contains(&direct)
                && (direct - own).abs() <= jerk * h
                && (v + braked_change(direct, jerk, h)).abs() <= speed
            {
                direct
            } else {
                braking_inverse(target - v, jerk, h).max(lo).min(hi)
            };
            v + next * h
        })
    }
}

/// The change of velocity a′h + G(a′) (or a′h − G(−a′)) of a joint that accelerates at a′ for
/// one tick and then brakes at the jerk limit: E(a′) − v.
fn braked_change(a: f64, jerk: f64, h: f64) -> f64 {
    let step = jerk * h;
    let x = a.abs();
    let n = if step.is_finite() {
        (x / step).floor()
    } else {
        0.0
    };
    let g = h * (n * x - step * n * (n + 1.0) / 2.0);
    a * h + g * a.signum()
}

/// The acceleration a′ whose braking ends the velocity `change` away, E(a′) − v = `change`:
/// with D = |change| and m the largest whole number with J·h²·m(m+1)/2 ≤ D,
/// a′ = ±(D + J·h²·m(m+1)/2) / (h·(m+1)).
fn braking_inverse(change: f64, jerk: f64, h: f64) -> f64 {
    if jerk == f64::INFINITY {
        return change / h;
    }
    let d = change.abs();
    let unit = jerk * h * h / 2.0;
    let reached = |m: f64| unit * m * (m + 1.0);
    // m from the quadratic, then corrected by a whole step either way for its rounding.
    let mut m = ((-1.0 + (1.0 + 4.0 * d / unit).sqrt()) / 2.0)
        .floor()
        .max(0.0);
    if reached(m) > d {
        m = (m - 1.0).max(0.0);
    } else if reached(m + 1.0) <= d {
        m += 1.0;
    }
    let a = (d + reached(m)) / (h * (m + 1.0));
    if change < 0.0 { -a } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: SafetyLimits = SafetyLimits {
        singularity_threshold: 0.003,
        floor_margin: 0.01,
        max_joint_speed: 1.0,
        max_joint_acceleration: 5.0,
        max_joint_jerk: 50.0,
    };
    const H: f64 = 0.008;

    /// E(a′) − v by simulating the braking, tick by tick (the independent form of the sum).
    fn simulated_change(a: f64, jerk: f64, h: f64) -> f64 {
        let (mut a, mut dv) = (a, a * h);
        while a.abs() > 0.0 {
            a = if a.abs() <= jerk * h {
                0.0
            } else {
                a - jerk * h * a.signum()
            };
            dv += a * h;
        }
        dv
    }

    #[test]
    fn braking_inverse_lands_on_the_change() {
        for change in [0.0, 1e-9, 3e-4, 0.0032, 0.05, 0.37, -0.8, 1.7, -2.0] {
            let a = braking_inverse(change, LIMITS.max_joint_jerk, H);
            let landed = simulated_change(a, LIMITS.max_joint_jerk, H);
            assert!((braked_change(a, LIMITS.max_joint_jerk, H) - change).abs() <= 1e-12);
            assert!((landed - change).abs() <= 1e-12, "{change}: {landed}");
        }
    }

    /// Random raw commands: every commanded velocity, its change and the change of that, as
    /// finite differences, within the limits.
    #[test]
    fn random_commands_stay_within_the_limits() {
        let mut shaper = JointShaper::at_rest();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut random = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut v, mut a) = (Joints::zeros(), Joints::zeros());
        let mut raw = Joints::zeros();
        for tick in 0..20_000 {
            if tick % 37 == 0 {
                raw = Joints::from_fn(|_, _| (random() - 0.5) * 6.0);
            }
            let next = shaper.shape(&(raw * H), &LIMITS, H) / H;
            let acc = (next - v) / H;
            let jerk = (acc - a) / H;
            assert!(
                next.amax() <= LIMITS.max_joint_speed * (1.0 + 1e-9),
                "{tick}: v {next:?}"
            );
            assert!(
                acc.amax() <= LIMITS.max_joint_acceleration * (1.0 + 1e-9),
                "{tick}"
            );
            assert!(
                jerk.amax() <= LIMITS.max_joint_jerk * (1.0 + 1e-9),
                "{tick}: {jerk:?}"
            );
            (v, a) = (next, acc);
        }
    }

    /// Without acceleration and jerk limits, only the speed: scaled as a whole.
    #[test]
    fn unlimited_scales_the_speed_as_a_whole() {
        let limits = SafetyLimits {
            max_joint_acceleration: f64::INFINITY,
            max_joint_jerk: f64::INFINITY,
            ..LIMITS
        };
        let mut shaper = JointShaper::at_rest();
        let raw = Joints::new(3.0, -1.5, 0.0, 0.6, 0.0, 0.0) * H;
        let step = shaper.shape(&raw, &limits, H);
        assert!((step - raw / 3.0).amax() < 1e-15, "{step:?}");
        let slow = Joints::repeat(0.2) * H;
        assert_eq!(shaper.shape(&slow, &limits, H), slow);
        let change = (slow - raw / 3.0) / (H * H);
        assert!((shaper.acceleration() - change).amax() < 1e-9);
    }

    /// A held raw velocity is reached without overshoot and then kept.
    #[test]
    fn a_held_command_is_reached_exactly() {
        let mut shaper = JointShaper::at_rest();
        let raw = Joints::new(0.9, -0.3, 0.0, 2.0, -5.0, 1e-6);
        // The speed limit is aimed at just inside (LIMIT_MARGIN).
        let speed = 1.0 - LIMIT_MARGIN;
        let target = raw.map(|r| r.clamp(-speed, speed));
        let mut previous = Joints::zeros();
        for _ in 0..200 {
            let v = shaper.shape(&(raw * H), &LIMITS, H) / H;
            for i in 0..6 {
                // Monotonic towards the target and never past it (to rounding).
                assert!(
                    (v[i] - previous[i]) * target[i] >= -1e-12,
                    "{i}: {} {}",
                    v[i],
                    previous[i]
                );
                assert!(v[i].abs() <= target[i].abs() + 1e-12, "{i}: {}", v[i]);
            }
            previous = v;
        }
        assert!((previous - target).amax() <= 1e-12, "{previous:?}");
        // And to rest again.
        for _ in 0..200 {
            shaper.shape(&Joints::zeros(), &LIMITS, H);
        }
        assert!(shaper.is_at_rest(&LIMITS), "{shaper:?}");
    }
}
