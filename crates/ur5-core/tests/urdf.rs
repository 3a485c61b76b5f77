//! Models from URDF: the shipped UR5 URDF against the built-in DH model, and every way a URDF
//! can be refused.

mod common;

use proptest::prelude::*;
use ur5_core::frames::{base_in_base_link, to_base_link};
use ur5_core::se3::adjoint;
use ur5_core::urdf::UR5_URDF;
use ur5_core::{Error, Robot};

fn shipped() -> Robot {
    Robot::from_urdf_str(UR5_URDF, "base_link", "tool0").expect("the shipped URDF loads")
}

proptest! {
    #![proptest_config(common::config(2_000))]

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
            UR5_URDF.into(),
            "tool0",
            "base_link",
            |e| matches!(e, Error::NoChain { .. }),
            "tool0",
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
