//! Models from URDF: the shipped UR5 URDF against the built-in DH model, and every way a URDF
//! can be refused.

mod common;

use proptest::prelude::*;
use ur5_core::frames::{base_in_base_link, to_base_link};
use ur5_core::nalgebra::{Isometry3, Matrix4, Translation3, Unit, UnitQuaternion, Vector3};
use ur5_core::robot::UR5_JOINT_NAMES;
use ur5_core::se3::adjoint;
use ur5_core::urdf::{MAX_URDF_BYTES, MAX_URDF_DEPTH, UR5_URDF};
use ur5_core::{Error, Joints, Robot};

fn shipped() -> Robot {
    Robot::from_urdf_str(UR5_URDF, "base_link", "tool0").expect("the shipped URDF loads")
}

proptest! {
    #![proptest_config(common::config(2_000))]

    /// Regression: the chain from `base` to `tool0` was refused ("no chain of joints leads from
    /// `base` to `tool0`") because `base` hangs off `base_link`. Walked up the fixed joint to
    /// `base_link` and down to `tool0`, it is the DH arm in the UR controller's base frame.
    #[test]
    fn regression_urdf_chain_from_base_was_refused(q in common::joints_full_range()) {
        let robot = Robot::from_urdf_str(UR5_URDF, "base", "tool0").unwrap();
        prop_assert!(common::max_diff(&robot.fk(&q).to_homogeneous(), &common::fk_dh(&q)) <= 1e-12);
        prop_assert_eq!(robot.joint_names(), &UR5_JOINT_NAMES.map(String::from));
    }

    /// Moving joints walked upward: the chain from `tool0` to `base` is the inverse of the arm,
    /// its joints in reverse order.
    #[test]
    fn urdf_chain_walked_up_through_moving_joints_is_the_inverse(q in common::joints_full_range()) {
        let robot = Robot::from_urdf_str(UR5_URDF, "tool0", "base").unwrap();
        let reversed = Joints::from_iterator(q.iter().rev().copied());
        let inverse = common::fk_dh(&q).try_inverse().unwrap();
        prop_assert!(common::max_diff(&robot.fk(&reversed).to_homogeneous(), &inverse) <= 1e-12);
        let mut names = UR5_JOINT_NAMES.map(String::from);
        names.reverse();
        prop_assert_eq!(robot.joint_names(), &names);
        // The link frames follow the chain: the last is `base_link` (the link the shoulder pan
        // joint leads to walked up), the fixed joint to `base` after it.
        let frames = robot.frames(&reversed);
        let expected = (robot.fk(&reversed) * base_in_base_link().inverse()).to_homogeneous();
        prop_assert!(common::max_diff(&frames[5].to_homogeneous(), &expected) <= 1e-12);
    }

    /// Between two branches of a tree, up three joints (one fixed) and down four, against the
    /// chain product written out here: each joint's O · e^(âθ), inverted where walked upward.
    #[test]
    fn urdf_chain_between_branches_is_the_chain_product(q in common::joints_full_range()) {
        let robot = Robot::from_urdf_str(&branching_tree(), "c", "g").unwrap();
        let names: Vec<&str> = robot.joint_names().iter().map(String::as_str).collect();
        prop_assert_eq!(names, ["j2", "j1", "j4", "j5", "j6", "j7"]);
        let joint = |k: usize, theta: f64| {
            let (xyz, rpy, axis) = BRANCHES[k];
            let origin = Isometry3::from_parts(
                Translation3::new(xyz[0], xyz[1], xyz[2]),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            );
            let axis = Unit::new_normalize(Vector3::from(axis));
            (origin * UnitQuaternion::from_axis_angle(&axis, theta)).to_homogeneous()
        };
        let inverse = |m: Matrix4<f64>| m.try_inverse().unwrap();
        // j3 (fixed) up, j2 up, j1 up, then j4, j5, j6, j7 down.
        let expected = inverse(joint(2, 0.0))
            * inverse(joint(1, q[0]))
            * inverse(joint(0, q[1]))
            * joint(3, q[2])
            * joint(4, q[3])
            * joint(5, q[4])
            * joint(6, q[5]);
        prop_assert!(common::max_diff(&robot.fk(&q).to_homogeneous(), &expected) <= 1e-12);
    }

    /// fk_urdf(q) = g_base_link_base · fk_dh(q): the same arm, its base turned by π about z.
    #[test]
    fn urdf_model_is_the_built_in_one_turned_by_pi(q in common::joints_full_range()) {
        let (urdf, built_in) = (shipped(), Robot::ur5());
        let expected = to_base_link(&built_in.fk(&q)).to_homogeneous();
        prop_assert!(common::max_diff(&urdf.fk(&q).to_homogeneous(), &expected) <= 1e-12);
        let ad = adjoint(&base_in_base_link());
        prop_assert!((urdf.space_jacobian(&q) - ad * built_in.space_jacobian(&q)).amax() <= 1e-12);
        prop_assert!((urdf.body_jacobian(&q) - built_in.body_jacobian(&q)).amax() <= 1e-12);
    }
}

/// Joints j1…j7 of [`branching_tree`]: origin xyz, origin rpy, axis (not normalised).
const BRANCHES: [([f64; 3], [f64; 3], [f64; 3]); 7] = [
    ([0.1, -0.2, 0.3], [0.3, -0.2, 1.1], [0.0, 0.0, 2.0]),
    ([0.0, 0.25, 0.1], [-1.2, 0.4, 0.0], [1.0, 1.0, 0.0]),
    ([0.05, 0.0, -0.1], [0.0, 1.5, -0.7], [0.0, 0.0, 1.0]),
    ([-0.3, 0.1, 0.2], [0.9, 0.0, 0.2], [0.0, 1.0, 0.0]),
    ([0.0, 0.0, 0.4], [0.0, -0.6, 2.5], [1.0, -2.0, 0.5]),
    ([0.2, 0.2, 0.0], [2.0, 0.1, -0.3], [0.0, 0.0, -1.0]),
    ([0.0, -0.1, 0.05], [-0.4, 0.8, 0.6], [3.0, 0.0, 1.0]),
];

/// A tree rooted at `r` with two branches, r → a → b → c (j1, j2 revolute, j3 fixed) and
/// r → d → e → f → g (j4…j7 continuous), listed out of order.
fn branching_tree() -> String {
    let links = [
        ("r", "a", "revolute"),
        ("a", "b", "revolute"),
        ("b", "c", "fixed"),
        ("r", "d", "continuous"),
        ("d", "e", "continuous"),
        ("e", "f", "continuous"),
        ("f", "g", "continuous"),
    ];
    let mut joints: Vec<String> = links
        .iter()
        .zip(BRANCHES)
        .enumerate()
        .map(|(k, ((parent, child, kind), (xyz, rpy, axis)))| {
            let v = |x: [f64; 3]| format!("{} {} {}", x[0], x[1], x[2]);
            format!(
                r#"<joint name="j{}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
                <origin xyz="{}" rpy="{}"/><axis xyz="{}"/>
                <limit lower="-7" upper="7" effort="1" velocity="1"/></joint>"#,
                k + 1,
                v(xyz),
                v(rpy),
                v(axis)
            )
        })
        .collect();
    joints.reverse();
    let links: String = ["r", "a", "b", "c", "d", "e", "f", "g"]
        .iter()
        .map(|l| format!(r#"<link name="{l}"/>"#))
        .collect();
    format!(r#"<robot name="tree">{links}{}</robot>"#, joints.concat())
}

#[test]
fn urdf_screws_names_and_limits() {
    let (urdf, built_in) = (shipped(), Robot::ur5());
    let ad = adjoint(&base_in_base_link());
    for (a, b) in urdf.screws().iter().zip(built_in.screws()) {
        assert!((a.to_vector() - ad * b.to_vector()).amax() < 1e-12);
    }
    assert_eq!(urdf.joint_names(), built_in.joint_names());
    assert_eq!(urdf.limits(), built_in.limits());
    assert_eq!(urdf.name(), "ur5");
    assert!(urdf.ur_geometry().is_none());
}

#[test]
fn urdf_file_loads_and_missing_file_is_named() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf");
    assert_eq!(
        Robot::from_urdf(path, "base_link", "tool0").unwrap(),
        shipped()
    );
    let err = Robot::from_urdf("/no/such/file.urdf", "base_link", "tool0").unwrap_err();
    assert!(matches!(err, Error::UrdfParse { .. }));
    assert!(err.to_string().contains("/no/such/file.urdf"), "{err}");
}

fn two_link(joint_type: &str, extra: &str) -> String {
    format!(
        r#"<robot name="t"><link name="a"/><link name="b"/>
        <joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/>{extra}</joint></robot>"#
    )
}

#[test]
fn bad_urdfs_are_refused_with_the_bad_part_named() {
    // (document, base link, tip link, expected variant, a word the message must contain)
    type Case = (
        String,
        &'static str,
        &'static str,
        fn(&Error) -> bool,
        &'static str,
    );
    let cases: Vec<Case> = vec![
        (
            "<robot name=".into(),
            "a",
            "b",
            |e| matches!(e, Error::UrdfParse { .. }),
            "URDF",
        ),
        (
            UR5_URDF.into(),
            "base_link",
            "gripper",
            |e| matches!(e, Error::UnknownLink { .. }),
            "gripper",
        ),
        (
            UR5_URDF.into(),
            "nowhere",
            "tool0",
            |e| matches!(e, Error::UnknownLink { .. }),
            "nowhere",
        ),
        (
            r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#
                .into(),
            "b",
            "c",
            |e| matches!(e, Error::NoChain { .. }),
            "separate trees",
        ),
        (
            UR5_URDF.into(),
            "base_link",
            "wrist_2_link",
            |e| matches!(e, Error::JointCount { count: 5, .. }),
            "5 moving joints",
        ),
        (
            two_link("prismatic", ""),
            "a",
            "b",
            |e| matches!(e, Error::UnsupportedJoint { .. }),
            "prismatic",
        ),
        (
            two_link(
                "revolute",
                r#"<axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
            ),
            "a",
            "b",
            |e| matches!(e, Error::InvalidJoint { .. }),
            "axis",
        ),
        (
            two_link(
                "revolute",
                r#"<origin xyz="0 nan 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
            ),
            "a",
            "b",
            |e| matches!(e, Error::InvalidJoint { .. }),
            "origin",
        ),
        (
            two_link(
                "revolute",
                r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
            ),
            "a",
            "b",
            |e| matches!(e, Error::InvalidJoint { .. }),
            "limits",
        ),
        (
            r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
            <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#
                .into(),
            "a",
            "c",
            |e| matches!(e, Error::NotSerial { .. }),
            "several parent joints",
        ),
        (
            r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="fixed"><parent link="b"/><child link="a"/></joint>
            <joint name="j2" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#
                .into(),
            "c",
            "a",
            |e| matches!(e, Error::NotSerial { .. }),
            "loop",
        ),
    ];
    for (xml, base, tip, is_expected, mentions) in cases {
        let err = Robot::from_urdf_str(&xml, base, tip).unwrap_err();
        assert!(is_expected(&err), "{base} -> {tip}: {err:?}");
        assert!(
            err.to_string().contains(mentions),
            "{err} should mention {mentions}"
        );
    }
}

/// `depth` elements nested one per line, `<a>` inside `<a>`, then closed.
fn nested(depth: usize) -> String {
    "<a>\n".repeat(depth) + &"</a>".repeat(depth)
}

/// Regression: a deeply nested document (20,000 levels) overflowed the stack of the XML
/// parser, which recurses once per level, and took the process down.
#[test]
fn regression_deep_urdf_overflowed_the_stack() {
    let err = Robot::from_urdf_str(&nested(20_000), "a", "b").unwrap_err();
    assert!(matches!(err, Error::UrdfTooDeep { .. }), "{err:?}");
    // A file of about 240 KB, the same document read from disk.
    let dir = std::env::temp_dir().join(format!("ur5-deep-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deep.urdf");
    std::fs::write(&path, "<a>".repeat(40_000) + &"</a>".repeat(40_000)).unwrap();
    let err = Robot::from_urdf(&path, "a", "b").unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(err, Error::UrdfTooDeep { line: 1, .. }), "{err:?}");
}

/// The first element deeper than the limit is named by its line; the limit itself passes the
/// check and reaches the parser.
#[test]
fn urdf_depth_limit_names_the_line_of_the_first_element_too_deep() {
    let err = Robot::from_urdf_str(&nested(MAX_URDF_DEPTH + 1), "a", "b").unwrap_err();
    // One element per line: the element at level MAX + 1 opens line MAX + 1.
    assert_eq!(
        err,
        Error::UrdfTooDeep {
            line: MAX_URDF_DEPTH + 1,
            limit: MAX_URDF_DEPTH
        }
    );
    assert!(
        err.to_string().contains(&MAX_URDF_DEPTH.to_string()),
        "{err}"
    );
    // Parsed (the parser takes `<a>` for a robot without links), refused for its links.
    let err = Robot::from_urdf_str(&nested(MAX_URDF_DEPTH), "a", "b").unwrap_err();
    assert_eq!(err, Error::UnknownLink { link: "a".into() });
}

/// What does not open an element does not count towards the depth: empty-element tags, closing
/// tags, comments, CDATA, processing instructions, a DOCTYPE with an internal subset, and `>` or
/// `/>` inside a quoted attribute value.
#[test]
fn urdf_depth_counts_only_open_elements() {
    let deep = MAX_URDF_DEPTH * 4;
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY x \"<a>\">]>\n<robot name=\"r\">",
    );
    xml += &"<a/>".repeat(deep);
    xml += &"<a></a>".repeat(deep);
    xml += &format!("<!-- {} -->", "<a>".repeat(deep));
    xml += &format!("<![CDATA[{}]]>", "<a>".repeat(deep));
    xml += &format!("<?pi {} ?>", "<a>".repeat(deep));
    xml += &"<a b='>' c=\"/>\"></a>".repeat(deep);
    // The shipped model's own elements, inside the root (its declaration dropped).
    let body = UR5_URDF.split_once("<robot name=\"ur5\">").unwrap().1;
    xml += body;
    let robot = Robot::from_urdf_str(&xml, "base_link", "tool0").expect("the document loads");
    assert_eq!(robot.screws(), shipped().screws());
}

/// A document or a file over the size limit is refused, the file read no further than it.
#[test]
fn urdf_size_limit_refuses_documents_and_files() {
    let padded = UR5_URDF.to_owned() + &" ".repeat(MAX_URDF_BYTES + 1 - UR5_URDF.len());
    assert_eq!(padded.len(), MAX_URDF_BYTES + 1);
    let too_large = Error::UrdfTooLarge {
        limit: MAX_URDF_BYTES,
    };
    assert_eq!(
        Robot::from_urdf_str(&padded, "base_link", "tool0").unwrap_err(),
        too_large
    );
    assert_eq!(
        Robot::from_urdf_str(&padded[..MAX_URDF_BYTES], "base_link", "tool0").unwrap(),
        shipped()
    );
    let dir = std::env::temp_dir().join(format!("ur5-large-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("large.urdf");
    std::fs::write(&path, &padded).unwrap();
    let err = Robot::from_urdf(&path, "base_link", "tool0").unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(err, too_large);
    assert!(err.to_string().contains("8 MiB"), "{err}");
    if std::path::Path::new("/dev/zero").exists() {
        assert_eq!(
            Robot::from_urdf("/dev/zero", "base_link", "tool0").unwrap_err(),
            too_large
        );
    }
}
