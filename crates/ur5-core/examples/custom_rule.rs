//! A control rule of one's own run by the library's stepper: Levenberg–Marquardt steps
//! Δq = −K·dt·(JᵀJ + μI)⁻¹Jᵀξ + J⁻¹ζ, with μ growing as the arm nears a singularity. The
//! stepper shapes each command into the speed (and, given, acceleration and jerk) limits,
//! checks it against the joint limits, the floor and the singularity threshold, and yields the
//! `Step`s, exactly as for the built-in controllers.
//!
//! `cargo run -p ur5-core --example custom_rule`

use ur5_core::control::{
    AbortReason, Controller, JacobianController, Outcome, Rule, RuleInput, Settings,
};
use ur5_core::nalgebra::Matrix6;
use ur5_core::{Joints, REAL_ARM_ACCELERATION, REAL_ARM_JERK, Robot};

/// Levenberg–Marquardt with μ = μ₀ / σ_min (damped more near a singularity).
struct LevenbergMarquardt {
    mu0: f64,
}

impl Rule for LevenbergMarquardt {
    fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
        let j = input.jacobian.body();
        let mu = self.mu0 / input.manipulability.sigma_min.max(1e-9);
        let normal = j.transpose() * j + Matrix6::identity() * mu;
        let feedback = normal
            .cholesky()
            .map(|c| c.solve(&(j.transpose() * input.xi)))
            .ok_or(AbortReason::NonFinite)?;
        let feedforward = input.jacobian.solve(input.feedforward).unwrap_or_default();
        Ok(feedforward - feedback * (s.gain * s.dt))
    }
}

fn main() -> Result<(), ur5_core::Error> {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let goal = robot.fk(&Joints::new(0.9, -0.9, 0.8, -1.4, -1.3, 0.6));
    let mut settings = Settings::default();
    settings.safety.max_joint_acceleration = REAL_ARM_ACCELERATION;
    settings.safety.max_joint_jerk = REAL_ARM_JERK;
    let rule = LevenbergMarquardt { mu0: 1e-4 };
    let mut c = JacobianController::with_rule(robot, &q0, goal, settings, rule)?;
    let steps: Vec<_> = c.by_ref().collect();
    let finish = c.finish().expect("the run has ended");
    let peak_acceleration = steps.iter().map(|s| s.qdd.amax()).fold(0.0, f64::max);
    println!(
        "{}: {} ticks, d_R3 = {:.2e} m, peak joint acceleration {peak_acceleration:.3} rad/s²",
        finish.outcome, finish.steps, finish.d_r3
    );
    if finish.outcome != Outcome::Converged || peak_acceleration > REAL_ARM_ACCELERATION {
        return Err(ur5_core::Error::Unplannable {
            reason: format!(
                "the rule did not converge within the limits: {}",
                finish.outcome
            ),
        });
    }
    Ok(())
}
