//! Forward and inverse kinematics of a UR arm: the pose of a configuration, its eight
//! solutions back with their branches, the body Jacobian and how far the arm is from a
//! singularity.
//!
//! `cargo run -p ur5-core --example fk_ik [MODEL]` (default `ur5e`; `ur5 robots` lists them).

use ur5_core::{Joints, Robot, UrModel, se3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model: UrModel = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "ur5e".into())
        .parse()?;
    let robot = Robot::ur(model);
    let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.4, 0.3);
    let pose = robot.fk(&q);
    let p = pose.translation.vector;
    let ur = se3::to_ur_pose(&pose);
    println!("{model}: tool0 at ({:.4}, {:.4}, {:.4}) m", p.x, p.y, p.z);
    println!(
        "as the pendant shows it: p[{:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}]",
        ur[0], ur[1], ur[2], ur[3], ur[4], ur[5]
    );
    let solutions = robot.ik(&pose, q[5])?;
    println!("{} solutions:", solutions.len());
    for s in solutions.iter() {
        let error = (robot.fk(&s.q).translation.vector - p).norm();
        let angles: Vec<String> = s.q.iter().map(|x| format!("{x:7.4}")).collect();
        let b = s.branch;
        let branch = format!(
            "shoulder {}, elbow {}, wrist {}",
            b.shoulder.as_str(),
            b.elbow.as_str(),
            b.wrist.as_str()
        );
        println!(
            "  {}  {branch:32}  fk error {error:.1e} m",
            angles.join(" ")
        );
        assert!(error < 1e-9);
    }
    let m = robot.manipulability(&q);
    println!(
        "body Jacobian column 1 (v, w): {:.4?}; sigma_min {:.4}, 1/cond {:.4}",
        robot.body_jacobian(&q).column(0).as_slice(),
        m.sigma_min,
        m.inverse_condition
    );
    Ok(())
}
