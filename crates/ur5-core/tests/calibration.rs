//! Calibrated arms and URDF chains near a UR arm: forward kinematics and both Jacobians against
//! a chain product written out here from the calibration's six transforms, inverse kinematics
//! round trips refined to 1e-12, the branches that cannot converge reported, and malformed
//! calibration files refused naming their key.

mod common;

use std::f64::consts::PI;

use proptest::prelude::*;
use ur5_core::calibration::{CALIBRATION_JOINTS, CALIBRATION_KEYS, Calibration};
use ur5_core::frames::base_in_base_link;
use ur5_core::ik::fit::REFINE_TOL;
use ur5_core::metrics::pose_distance;
use ur5_core::nalgebra::{Matrix4, Matrix6, Vector6};
use ur5_core::urdf::UR5_URDF;
use ur5_core::{Choice, Error, Joints, Pose, Robot, Unreachable, UrModel, wrap_angle};

/// A calibration of the size real UR5e arms carry (axis tilts of a few milliradians, offsets of
/// a fraction of a millimetre), written as the driver writes it.
const UR5E_CALIBRATION: &str = include_str!("data/ur5e_calibration.yaml");

/// The calibration as YAML text, in the driver's layout.
fn to_yaml(c: &Calibration) -> String {
    let mut out = String::from("kinematics:\n");
    for (joint, name) in c.joints.iter().zip(CALIBRATION_JOINTS) {
        out += &format!("  {name}:\n");
        for (value, key) in joint.values.iter().zip(CALIBRATION_KEYS) {
            out += &format!("    {key}: {value:?}\n");
        }
    }
    out + "  hash: calib_1\n"
}

/// A UR5e calibration whose offsets along the parallel axes are large and cancel (the forearm
/// 0.574 m up its axis, wrist 1 back by 0.507 m more than its own d₄), with the forearm's axis
/// tilted by 6.6 mrad: the extremes users report.
fn cancelling() -> Calibration {
    let mut c = Calibration::nominal(UrModel::Ur5e);
    c.joints[2].values[2] += 0.574;
    c.joints[3].values[2] -= 0.574;
    c.joints[2].values[3] += 0.0066;
    c.joints[1].values[5] += 2e-4;
    c.joints[4].values[4] += 1e-3;
    c
}

/// T(x, y, z) · Rz(yaw) · Ry(pitch) · Rx(roll) · Rz(q), written out.
fn joint_transform(v: &[f64; 6], q: f64) -> Matrix4<f64> {
    let [x, y, z, roll, pitch, yaw] = *v;
    let rx = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix4::new(1., 0., 0., 0., 0., c, -s, 0., 0., s, c, 0., 0., 0., 0., 1.)
    };
    let ry = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix4::new(c, 0., s, 0., 0., 1., 0., 0., -s, 0., c, 0., 0., 0., 0., 1.)
    };
    let rz = |a: f64| {
        let (s, c) = a.sin_cos();
        Matrix4::new(c, -s, 0., 0., s, c, 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.)
    };
    let t = Matrix4::new(1., 0., 0., x, 0., 1., 0., y, 0., 0., 1., z, 0., 0., 0., 1.);
    t * rz(yaw) * ry(pitch) * rx(roll) * rz(q)
}

/// The chain product of the calibration at q: tool0 in base, and each joint's frame.
fn oracle(c: &Calibration, q: &Joints) -> (Matrix4<f64>, [Matrix4<f64>; 6]) {
    let mut g = Matrix4::identity();
    let mut before = [Matrix4::identity(); 6];
    for i in 0..6 {
        // The joint's frame before its own turn: its axis is that frame's z.
        before[i] = g * joint_transform(&c.joints[i].values, 0.0);
        g *= joint_transform(&c.joints[i].values, q[i]);
    }
    (g, before)
}

/// The space Jacobian of the oracle: column i = (oᵢ × ωᵢ, ωᵢ) for joint i's axis.
fn oracle_space_jacobian(c: &Calibration, q: &Joints) -> Matrix6<f64> {
    let (_, frames) = oracle(c, q);
    Matrix6::from_fn(|r, i| {
        let w = frames[i].fixed_view::<3, 1>(0, 2).into_owned();
        let o = frames[i].fixed_view::<3, 1>(0, 3).into_owned();
        let col = Vector6::new(0., 0., 0., w.x, w.y, w.z);
        let v = o.cross(&w);
        if r < 3 { v[r] } else { col[r] }
    })
}

fn matrix(g: &Pose) -> Matrix4<f64> {
    g.to_homogeneous()
}

/// (d_SO3, d_R3) of a homogeneous matrix from a pose.
fn distance(g: &Matrix4<f64>, goal: &Pose) -> (f64, f64) {
    let h = goal.to_homogeneous();
    (
        (g.fixed_view::<3, 3>(0, 0) - h.fixed_view::<3, 3>(0, 0)).norm(),
        (g.fixed_view::<3, 1>(0, 3) - h.fixed_view::<3, 1>(0, 3)).norm(),
    )
}

fn calibrations() -> Vec<(&'static str, Calibration)> {
    vec![
        (
            "real-sized",
            Calibration::from_yaml_str(UR5E_CALIBRATION).expect("the file parses"),
        ),
        ("cancelling", cancelling()),
    ]
}

#[test]
fn the_nominal_calibration_of_every_model_is_its_dh_arm() {
    for &model in UrModel::ALL {
        let calibrated = Robot::ur_calibrated(model, &Calibration::nominal(model)).unwrap();
        let arm = Robot::ur(model);
        for q in [
            [0.0; 6],
            [0.3, -1.2, 1.4, -1.8, -1.5, 0.2],
            [-2.5, 2.0, -0.4, 1.1, 2.8, -3.0],
        ] {
            let q = Joints::from(q);
            let (so3, r3) = pose_distance(&calibrated.fk(&q), &arm.fk(&q));
            assert!(so3 < 1e-12 && r3 < 1e-12, "{model}: {so3:e} {r3:e}");
        }
        assert!(calibrated.ur_fit().unwrap().is_exact(), "{model}");
        assert_eq!(calibrated.model(), Some(model));
    }
}

proptest! {
    #![proptest_config(common::config(500))]

    #[test]
    fn fk_and_jacobians_are_the_chain_product(q in common::joints_full_range()) {
        for (name, c) in calibrations() {
            let robot = Robot::ur_calibrated(UrModel::Ur5e, &c).unwrap();
            let (g, _) = oracle(&c, &q);
            let fk = matrix(&robot.fk(&q));
            prop_assert!((fk - g).amax() < 1e-12, "{name}: fk off by {:e}", (fk - g).amax());
            let js = oracle_space_jacobian(&c, &q);
            prop_assert!((robot.space_jacobian(&q) - js).amax() < 1e-12, "{name}: J_s");
            let jb = ur5_core::se3::adjoint_inv(&robot.fk(&q)) * js;
            prop_assert!((robot.body_jacobian(&q) - jb).amax() < 1e-12, "{name}: J_b");
        }
    }
}

/// Whether q is well away from the arm's singularities and reach boundaries: the elbow bent
/// (|sin q₃| ≥ 0.2), the wrist off its singularity (|sin q₅| ≥ 0.2) and the wrist centre at
/// least 5 cm beyond the shoulder offset from the base axis.
fn well_conditioned(nominal: &Robot, q: &Joints) -> bool {
    let d4 = nominal.ur_geometry().expect("a UR arm").d4;
    let wrist_centre = nominal.frames(q)[4].translation.vector;
    q[2].sin().abs() >= 0.2 && q[4].sin().abs() >= 0.2 && wrist_centre.xy().norm() >= d4 + 0.05
}

/// Every solution is refined to [`REFINE_TOL`] on the oracle chain and never on a branch reported
/// unconverged; where the solutions are clear of singularities and label boundaries their
/// branches are distinct and those the nominal arm reads off the joints; every well-conditioned
/// configuration comes back (itself, or a solution on its branch), at least 99 % of all do, and
/// every one that does not has its branch reported unconverged.
#[test]
fn ik_round_trips_on_calibrated_arms() {
    use rand::{RngExt, SeedableRng};
    let cases = 2_000;
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(20261218);
    for (name, c) in calibrations() {
        let robot = Robot::ur_calibrated(UrModel::Ur5e, &c).unwrap();
        assert!(!robot.ur_fit().unwrap().is_exact(), "{name}");
        let nominal = Robot::ur(UrModel::Ur5e);
        let (mut found, mut conditioned, mut conditioned_found, mut silent) = (0, 0, 0, 0);
        for _ in 0..cases {
            let q = Joints::from_fn(|_, _| rng.random_range(-PI..PI));
            let goal = robot.fk(&q);
            let solutions = robot.ik(&goal, q[5]).unwrap();
            // A reported branch comes with the reason.
            assert!(
                solutions.unconverged().next().is_none() || solutions.unreachable().is_some(),
                "{name}: branches reported without a reason at {q:?}"
            );
            // Distinct branches where every solution is clear of singularities and of the
            // labels' boundaries (a wrist within 2 cm of level, say: there even the analytic
            // solver may give two solutions one label).
            let branches: std::collections::HashSet<_> =
                solutions.iter().map(|s| s.branch).collect();
            let clear = |s: &ur5_core::IkSolution| {
                well_conditioned(&nominal, &s.q)
                    && common::labels_from_geometry(&nominal, &s.q, 0.02).is_some()
            };
            if solutions.iter().all(clear) {
                assert_eq!(
                    branches.len(),
                    solutions.len(),
                    "{name}: a branch twice at {q:?}"
                );
            }
            for s in &solutions {
                let (g, _) = oracle(&c, &s.q);
                let (so3, r3) = distance(&g, &goal);
                assert!(
                    so3 <= 2.0 * REFINE_TOL && r3 <= 2.0 * REFINE_TOL,
                    "{name}: {so3:e} {r3:e}"
                );
                assert!(
                    !solutions.unconverged().any(|b| b == s.branch),
                    "{name}: {q:?}"
                );
                let labels = common::labels_from_geometry(&nominal, &s.q, 0.02);
                if let Some(labels) = labels.filter(|_| well_conditioned(&nominal, &s.q)) {
                    assert_eq!(
                        labels,
                        (s.branch.shoulder, s.branch.elbow, s.branch.wrist),
                        "{name}: the label of {:?}",
                        s.q
                    );
                }
            }
            // q itself, or, where the solutions are a near-continuum (the wrist nearly
            // singular), one on its branch: every returned solution is exact (checked above).
            let own = nominal.ur_geometry().expect("a UR arm").branch_at(&q);
            let back = solutions
                .iter()
                .any(|s| s.branch == own || (s.q - q).iter().all(|d| wrap_angle(*d).abs() < 1e-8));
            // What does not come back is reported by its branch.
            silent += usize::from(!back && !solutions.unconverged().any(|b| b == own));
            found += usize::from(back);
            if well_conditioned(&nominal, &q) {
                conditioned += 1;
                conditioned_found += usize::from(back);
            }
        }
        // Measured: the real-sized file 1997 of 2000 found, the cancelling one 1988, the others
        // reported; near the shoulder's and the elbow's boundaries some branches of the chain
        // have no solution near the fitted arm's seed.
        assert_eq!(silent, 0, "{name}: neither found nor reported");
        assert!(
            found * 100 >= cases * 99,
            "{name}: {found} of {cases} found again"
        );
        assert_eq!(
            conditioned_found, conditioned,
            "{name}: well-conditioned not found again"
        );
    }
}

/// A pose near the shoulder's reach boundary (the wrist centre close to the cylinder of radius
/// d₄ about the base axis, the elbow nearly folded) on the real-sized calibration: the fitted
/// arm has eight solutions, six of which have no solution of the chain near them. Those are
/// reported by branch, the pose's own configuration is found, every returned one is exact.
#[test]
fn branches_that_cannot_converge_are_reported() {
    let c = Calibration::from_yaml_str(UR5E_CALIBRATION).unwrap();
    let robot = Robot::ur_calibrated(UrModel::Ur5e, &c).unwrap();
    let q = Joints::new(
        -2.1865438587,
        -2.4396967823,
        2.8720500891,
        -0.1220746376,
        -1.3953110968,
        -0.1297781104,
    );
    let goal = robot.fk(&q);
    let solutions = robot.ik(&goal, q[5]).unwrap();
    assert_eq!(solutions.unconverged().count(), 6);
    assert_eq!(solutions.len(), 2);
    assert!(matches!(
        solutions.unreachable(),
        Some(Unreachable::NotConverged { .. })
    ));
    assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-8));
    for s in &solutions {
        let (so3, r3) = pose_distance(&robot.fk(&s.q), &goal);
        assert!(so3 <= 2.0 * REFINE_TOL && r3 <= 2.0 * REFINE_TOL);
    }
}

#[test]
fn a_calibration_file_round_trips_through_its_text() {
    let c = cancelling();
    let parsed = Calibration::from_yaml_str(&to_yaml(&c)).unwrap();
    assert_eq!(parsed.joints, c.joints);
    assert_eq!(parsed.hash.as_deref(), Some("calib_1"));
    let flow = "\u{feff}kinematics:\n".to_owned()
        + &CALIBRATION_JOINTS
            .map(|j| format!("  {j}: {{x: 0, y: 0, z: 1, roll: 0, pitch: 0, yaw: 0}}\n"))
            .concat();
    let parsed = Calibration::from_yaml_str(&flow).unwrap();
    assert_eq!(parsed.joints[3].values, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(parsed.hash, None);
}

/// The file without the forearm's pitch.
fn without_forearm_pitch(text: &str) -> String {
    let forearm = text.find("  forearm:").expect("a forearm entry");
    let pitch = forearm + text[forearm..].find("    pitch:").expect("its pitch");
    let end = pitch + text[pitch..].find('\n').expect("a line") + 1;
    format!("{}{}", &text[..pitch], &text[end..])
}

#[test]
fn malformed_calibrations_are_refused_naming_the_key() {
    let good = to_yaml(&Calibration::nominal(UrModel::Ur5));
    let cases: Vec<(String, &str)> = vec![
        (
            good.replace("  forearm:", "  elbow:"),
            "kinematics.forearm: missing",
        ),
        (
            without_forearm_pitch(&good),
            "kinematics.forearm.pitch: missing",
        ),
        (
            good.replacen("yaw: 0.0", "yaw: .nan", 1),
            "kinematics.shoulder.yaw: not finite",
        ),
        (
            good.replacen("yaw: 0.0", "yaw: .inf", 1),
            "kinematics.shoulder.yaw: not finite",
        ),
        (
            good.replacen("x: 0.0", "x: abc", 1),
            "kinematics.shoulder.x: not a number",
        ),
        (
            good.replacen("x: 0.0", "x: [1, 2]", 1),
            "kinematics.shoulder.x: not a number",
        ),
        ("kinematics: 3".into(), "kinematics: not a mapping"),
        ("other: {}".into(), "kinematics: missing"),
        ("".into(), "kinematics: missing"),
        ("kinematics: [".into(), "calibration: YAML: "),
        // The scanner refuses a deep flow collection on one line itself.
        ("[".repeat(20_000), "calibration: YAML: "),
        // Nesting by `- ` items and across lines is counted too (a deep tree would overflow
        // the stack of the loader's recursion).
        (
            format!("kinematics:\n  x:\n    {}1\n", "- ".repeat(20_000)),
            "collections nest deeper than 16",
        ),
        (
            "[\n".repeat(101) + &"]\n".repeat(101),
            "collections nest deeper than 16",
        ),
        ("#".repeat(70_000), "larger than 65536 bytes"),
    ];
    for (text, expected) in cases {
        let e = Calibration::from_yaml_str(&text).expect_err(expected);
        assert!(matches!(e, Error::Calibration { .. }), "{e}");
        assert!(e.to_string().contains(expected), "{e} lacks {expected}");
    }
    // Far from any UR arm: joint 2 along joint 1.
    let mut c = Calibration::nominal(UrModel::Ur5);
    c.joints[1].values[3] = 0.0;
    let e = Robot::ur_calibrated(UrModel::Ur5, &c).expect_err("no UR arm");
    assert!(e.to_string().contains("no UR arm"), "{e}");
}

/// URDF chains: a UR arm's exactly (the analytic solution, in the frame the chain starts at),
/// one with calibration-sized changes (refined), and one that is no UR arm (a clear error).
#[test]
fn urdf_chains_near_a_ur_arm_get_inverse_kinematics() {
    let q = Joints::new(0.3, -1.2, 1.4, -1.8, -1.5, 0.2);
    let arm = Robot::ur5();
    for (base, in_base) in [
        ("base", Pose::identity()),
        ("base_link", base_in_base_link()),
    ] {
        let robot = Robot::from_urdf_str(UR5_URDF, base, "tool0").unwrap();
        assert!(robot.ur_fit().unwrap().is_exact(), "{base}");
        let (so3, r3) = pose_distance(&robot.fk(&q), &(in_base * arm.fk(&q)));
        assert!(so3 < 1e-12 && r3 < 1e-12, "{base}: fk answers in {base}");
        let solutions = robot.ik(&robot.fk(&q), q[5]).unwrap();
        assert_eq!(solutions.len(), 8);
        assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9));
    }
    // The elbow joint's origin tilted by 3 mrad and moved by 0.4 mm.
    let tilted = UR5_URDF.replacen(
        r#"<origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>"#,
        r#"<origin xyz="0 -0.1197 0.4254" rpy="0.003 0 0"/>"#,
        1,
    );
    assert_ne!(tilted, UR5_URDF, "the elbow joint's origin is in the URDF");
    let robot = Robot::from_urdf_str(&tilted, "base_link", "tool0").unwrap();
    assert!(!robot.ur_fit().unwrap().is_exact());
    let goal = robot.fk(&q);
    let solutions = robot.ik(&goal, q[5]).unwrap();
    assert_eq!(solutions.len(), 8);
    assert!(
        solutions
            .iter()
            .any(|s| (s.q - q).iter().all(|d| wrap_angle(*d).abs() < 1e-9))
    );
    for s in &solutions {
        let (so3, r3) = pose_distance(&robot.fk(&s.q), &goal);
        assert!(so3 <= 2.0 * REFINE_TOL && r3 <= 2.0 * REFINE_TOL);
    }
    // Every joint about z: no UR arm.
    let stack = UR5_URDF.replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 1"/>"#);
    let robot = Robot::from_urdf_str(&stack, "base_link", "tool0").unwrap();
    let e = robot.ik(&robot.fk(&q), 0.0).expect_err("no UR arm");
    assert!(matches!(e, Error::IkUnavailable { .. }), "{e}");
}

/// A URDF in the layout of Universal Robots' ROS 2 description (`base_link` → `base_link_inertia`
/// turned by π, the six joint origins of a calibration file with axes along z, `flange` and
/// `tool0` after `wrist_3_link`), written from `c`.
fn ros2_urdf(c: &Calibration) -> String {
    let links = [
        "base_link",
        "base_link_inertia",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
        "flange",
        "tool0",
    ];
    let joint_names = ur5_core::robot::UR5_JOINT_NAMES;
    let mut xml = String::from("<robot name=\"ur5e\">\n");
    for l in links {
        xml += &format!("  <link name=\"{l}\"/>\n");
    }
    let fixed = |name: &str, parent: &str, child: &str, rpy: &str| {
        format!(
            "  <joint name=\"{name}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"0 0 0\" rpy=\"{rpy}\"/></joint>\n"
        )
    };
    xml += &fixed(
        "base_link-base_link_inertia",
        "base_link",
        "base_link_inertia",
        "0 0 3.141592653589793",
    );
    for i in 0..6 {
        let [x, y, z, roll, pitch, yaw] = c.joints[i].values;
        xml += &format!(
            "  <joint name=\"{}\" type=\"revolute\"><parent link=\"{}\"/><child link=\"{}\"/><origin xyz=\"{x:?} {y:?} {z:?}\" rpy=\"{roll:?} {pitch:?} {yaw:?}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"150\" velocity=\"3.14\"/></joint>\n",
            joint_names[i],
            links[i + 1],
            links[i + 2]
        );
    }
    xml += &fixed(
        "wrist_3-flange",
        "wrist_3_link",
        "flange",
        "0 -1.5707963267948966 -1.5707963267948966",
    );
    xml += &fixed(
        "flange-tool0",
        "flange",
        "tool0",
        "1.5707963267948966 0 1.5707963267948966",
    );
    xml + "</robot>\n"
}

/// The description's own layout, nominal and calibrated: IK from `base_link` to `tool0`, the
/// nominal one exact (the analytic solution), the calibrated one refined, both in `base_link`.
#[test]
fn urdfs_in_the_ros2_layout_get_inverse_kinematics() {
    let q = Joints::new(0.3, -1.2, 1.4, -1.8, -1.5, 0.2);
    let real = Calibration::from_yaml_str(UR5E_CALIBRATION).unwrap();
    for (name, c, exact) in [
        ("nominal", Calibration::nominal(UrModel::Ur5e), true),
        ("calibrated", real, false),
    ] {
        let robot = Robot::from_urdf_str(&ros2_urdf(&c), "base_link", "tool0").unwrap();
        let calibrated = Robot::ur_calibrated(UrModel::Ur5e, &c).unwrap();
        assert_eq!(robot.base_frame(), "base_link");
        // base_link is base turned by π about z; tool0 is wrist_3_link.
        let (so3, r3) = pose_distance(&robot.fk(&q), &(base_in_base_link() * calibrated.fk(&q)));
        assert!(so3 < 1e-12 && r3 < 1e-12, "{name}: {so3:e} {r3:e}");
        assert_eq!(
            robot.ur_fit().expect("near a UR arm").is_exact(),
            exact,
            "{name}"
        );
        let goal = robot.fk(&q);
        let solutions = robot.ik(&goal, q[5]).unwrap();
        assert_eq!(solutions.len(), 8, "{name}");
        assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9), "{name}");
        let tol = if exact { 1e-9 } else { 2.0 * REFINE_TOL };
        for s in &solutions {
            let (so3, r3) = pose_distance(&robot.fk(&s.q), &goal);
            assert!(so3 <= tol && r3 <= tol, "{name}: {so3:e} {r3:e}");
        }
    }
}
