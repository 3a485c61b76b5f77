//! Models from URDF: the shipped UR5 URDF against the built-in DH model, and every way a URDF
//! can be refused.

mod common;

use proptest::prelude::*;
use ur5_core::frames::{base_in_base_link, to_base_link};
use ur5_core::se3::adjoint;
use ur5_core::urdf::{MAX_URDF_BYTES, MAX_URDF_DEPTH, UR5_URDF};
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
