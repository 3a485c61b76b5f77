//! A reference of one's own: the tool draws a horizontal circle (radius 5 cm, 10 s) by
//! resolved-rate control, its motion fed forward tick by tick, and the run reports how far the
//! tool strayed from the circle.
//!
//! `cargo run -p ur5-core --example circle`

use std::f64::consts::TAU;

use ur5_core::control::{Controller, Reference, ResolvedRate, Settings};
use ur5_core::nalgebra::Vector3;
use ur5_core::{Joints, Pose, Robot};

/// A circle in the horizontal plane through `start`'s position, starting there and keeping its
/// orientation, once around in `period` seconds, from rest to rest.
#[derive(Debug, Clone, Copy)]
struct Circle {
    start: Pose,
    radius: f64,
    period: f64,
}

impl Circle {
    /// The point at time `t` (held at the start before 0 and after one turn).
    fn point(&self, t: f64) -> Vector3<f64> {
        // From rest to rest (a smoothstep of the time), as the joints' acceleration limits need.
        let u = t.clamp(0.0, self.period) / self.period;
        let angle = TAU * u * u * (3.0 - 2.0 * u);
        let offset = Vector3::new(angle.cos() - 1.0, angle.sin(), 0.0) * self.radius;
        self.start.translation.vector + offset
    }
}

impl Reference for Circle {
    fn pose(&self, t: f64) -> Pose {
        Pose::from_parts(self.point(t).into(), self.start.rotation)
    }

    fn end_time(&self) -> f64 {
        self.period
    }
}

fn main() -> Result<(), ur5_core::Error> {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let circle = Circle {
        start: robot.fk(&q0),
        radius: 0.05,
        period: 10.0,
    };
    let mut rr = ResolvedRate::new(robot, &q0, circle, Settings::default())?;
    let mut worst = 0.0_f64;
    let mut ticks = 0;
    for step in rr.by_ref() {
        worst = worst.max((step.pose.translation.vector - circle.point(step.t)).norm());
        ticks += 1;
    }
    let finish = rr.finish().expect("the run has ended");
    println!("{ticks} ticks, {}", finish.outcome);
    println!("largest distance from the circle: {worst:.2e} m");
    if worst > 1e-4 {
        return Err(ur5_core::Error::Unplannable {
            reason: format!("the tool strayed {worst:.2e} m from the circle"),
        });
    }
    Ok(())
}
