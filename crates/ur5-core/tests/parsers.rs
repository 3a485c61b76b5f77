//! Random input for the core's text parsers: CSV outlines, CSV references and URDF documents.
//! Any text gives an answer or a typed error, never a panic; text written from known values
//! reads back exactly.
//! `UR5_RANDOM_CASES` sets the number of cases of each property (default 2,000) for a long run.

mod common;

use proptest::prelude::*;
use ur5_core::nalgebra::{Matrix3, Vector3};
use ur5_core::task::{Outline, trajectory_from_csv_str};
use ur5_core::urdf::MAX_URDF_DEPTH;
use ur5_core::{Error, Robot};

/// The cases of each property: `UR5_RANDOM_CASES`, or 2,000.
fn cases() -> u32 {
    std::env::var("UR5_RANDOM_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000)
}

/// The project's UR5 URDF.
const UR5_URDF: &str = include_str!("../urdf/ur5.urdf");

/// Finite numbers of every size: ordinary ones, extremes and subnormals, both signs.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        -2.0..2.0f64,
        proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        Just(f64::MAX),
        Just(f64::MIN),
        Just(f64::MIN_POSITIVE),
        Just(-0.0),
    ]
}

/// Text made of what outlines are made of (digits, signs, commas, exponents, comments, line
/// ends, a byte-order mark, `nan`/`inf`), mixed with any characters.
fn outline_like_text() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        "[0-9]{1,4}",
        Just(",".to_owned()),
        Just("-".to_owned()),
        Just(".".to_owned()),
        Just("e".to_owned()),
        Just("e-3".to_owned()),
        Just("#".to_owned()),
        Just("\n".to_owned()),
        Just("\r\n".to_owned()),
        Just(" ".to_owned()),
        Just("\u{feff}".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        "\\PC{0,3}",
    ];
    proptest::collection::vec(piece, 0..60).prop_map(|p| p.concat())
}

/// Text made of what references are made of: lines of seven numbers (times mostly
/// increasing), the teach pendant's `p[` and `]` in and out of place, mixed with the pieces of
/// [`outline_like_text`].
fn reference_like_text() -> impl Strategy<Value = String> {
    let sample = (
        0u32..50,
        proptest::collection::vec(-2.0..2.0f64, 6),
        any::<bool>(),
    )
        .prop_map(|(t, pose, pendant)| {
            let pose: Vec<String> = pose.iter().map(f64::to_string).collect();
            if pendant {
                format!("{t}, p[{}]\n", pose.join(", "))
            } else {
                format!("{t},{}\n", pose.join(","))
            }
        });
    let piece = prop_oneof![
        3 => sample,
        1 => Just("p[".to_owned()),
        1 => Just("]".to_owned()),
        1 => Just(", ".to_owned()),
        2 => outline_like_text(),
    ];
    proptest::collection::vec(piece, 0..12).prop_map(|p| p.concat())
}

/// One way of writing a line around its content: spaces, a comment, a line end.
fn decorated(content: &str, style: u8) -> String {
    match style % 4 {
        0 => format!("{content}\n"),
        1 => format!("  {content}\t# a comment\r\n"),
        2 => format!("{content}\n# a comment line\n\n"),
        _ => format!(" {} \n", content.replace(',', " , ")),
    }
}

proptest! {
    #![proptest_config(common::config(cases()))]

    /// Points written with Rust's shortest round-trip formatting, in any of the accepted layouts,
    /// read back bit for bit.
    #[test]
    fn an_outline_written_from_points_reads_back_exactly(
        points in proptest::collection::vec(proptest::array::uniform3(coordinate()), 2..40),
        planar in any::<bool>(),
        bom in any::<bool>(),
        styles in proptest::collection::vec(any::<u8>(), 40),
    ) {
        let mut text = String::from(if bom { "\u{feff}" } else { "" });
        for (p, style) in points.iter().zip(&styles) {
            let line = if planar {
                format!("{},{}", p[0], p[1])
            } else {
                format!("{},{},{}", p[0], p[1], p[2])
            };
            text.push_str(&decorated(&line, *style));
        }
        let outline = Outline::from_csv_str(&text);
        prop_assert!(outline.is_ok(), "{:?}", outline.err());
        let outline = outline.map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(outline.is_planar(), planar);
        let expected: Vec<Vector3<f64>> = points
            .iter()
            .map(|p| Vector3::new(p[0], p[1], if planar { 0.0 } else { p[2] }))
            .collect();
        let same_bits = outline.points().iter().zip(&expected).all(|(a, b)| {
            a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits())
        });
        prop_assert!(same_bits && outline.len() == expected.len());
    }

    /// Timed poses written with Rust's shortest round-trip formatting, plain or in the teach
    /// pendant's `p[…]` form, read back: the times bit for bit, the positions bit for bit, the
    /// rotations as Rodrigues' formula R = I + (sin θ/θ) [r]× + ((1 − cos θ)/θ²) [r]×² gives
    /// them (θ = |r|), to 1e-12.
    #[test]
    fn a_reference_written_from_poses_reads_back(
        samples in proptest::collection::vec(
            (0.001..10.0f64, proptest::array::uniform3(-2.0..2.0f64), proptest::array::uniform3(-1.8..1.8f64)),
            1..30,
        ),
        styles in proptest::collection::vec(any::<u8>(), 30),
    ) {
        let (mut text, mut t) = (String::new(), 0.0);
        let mut times = Vec::new();
        for ((dt, p, r), style) in samples.iter().zip(&styles) {
            t += dt;
            times.push(t);
            let pose = format!("{},{},{},{},{},{}", p[0], p[1], p[2], r[0], r[1], r[2]);
            let line = if style & 4 == 0 { format!("{t},{pose}") } else { format!("{t}, p[{pose}]") };
            text.push_str(&decorated(&line, *style));
        }
        let reference = trajectory_from_csv_str(&text);
        prop_assert!(reference.is_ok(), "{:?}", reference.err());
        let reference = reference.map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(reference.times().iter().zip(&times).all(|(a, b)| a.to_bits() == b.to_bits()));
        for (g, (_, p, r)) in reference.poses().iter().zip(&samples) {
            let position = g.translation.vector;
            prop_assert!((0..3).all(|i| position[i].to_bits() == p[i].to_bits()));
            let r = Vector3::from(*r);
            let theta = r.norm();
            let k = Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
            let rodrigues = Matrix3::identity() + k * (theta.sin() / theta)
                + k * k * ((1.0 - theta.cos()) / (theta * theta));
            prop_assert!((g.rotation.matrix() - rodrigues).amax() < 1e-12);
        }
    }

    /// Any text: a reference of finite samples at increasing times, or a reference error whose
    /// line (if any) is a line of the text.
    #[test]
    fn any_text_gives_a_reference_or_a_reference_error(text in reference_like_text()) {
        match trajectory_from_csv_str(&text) {
            Ok(reference) => {
                prop_assert!(reference.times().windows(2).all(|w| w[0] < w[1]));
                prop_assert!(reference.poses().iter().all(|g| g.to_homogeneous().iter().all(|x| x.is_finite())));
            }
            Err(Error::Reference { line, problem }) => {
                prop_assert!(!problem.is_empty());
                if let Some(line) = line {
                    prop_assert!(line >= 1 && line <= text.lines().count(), "line {}", line);
                }
            }
            Err(other) => prop_assert!(false, "not a reference error: {other:?}"),
        }
    }

    /// Any text: an outline of at least two finite points, or an outline error whose line (if
    /// any) is a line of the text.
    #[test]
    fn any_text_gives_an_outline_or_an_outline_error(text in outline_like_text()) {
        match Outline::from_csv_str(&text) {
            Ok(outline) => {
                prop_assert!(outline.len() >= 2);
                prop_assert!(outline.points().iter().all(|p| p.iter().all(|x| x.is_finite())));
            }
            Err(Error::Outline { line, problem }) => {
                prop_assert!(!problem.is_empty());
                if let Some(line) = line {
                    prop_assert!(line >= 1 && line <= text.lines().count(), "line {}", line);
                }
            }
            Err(other) => prop_assert!(false, "not an outline error: {other:?}"),
        }
    }

    /// The UR5 URDF cut short, with a part deleted or with junk put in anywhere: a chain whose
    /// forward kinematics is finite, or an error; never a panic.
    #[test]
    fn a_damaged_urdf_gives_a_chain_or_an_error(
        cut in 0..UR5_URDF.len(),
        length in 0usize..200,
        junk in "\\PC{0,12}|<[a-z]{1,5}>|</[a-z]{1,5}>|\"|=|-?[0-9.e]{1,8}",
        kind in 0u8..3,
        q in common::joints(),
    ) {
        let at = floor_char_boundary(UR5_URDF, cut);
        let end = floor_char_boundary(UR5_URDF, at + length);
        let text = match kind {
            0 => UR5_URDF[..at].to_owned(),
            1 => format!("{}{}", &UR5_URDF[..at], &UR5_URDF[end..]),
            _ => format!("{}{junk}{}", &UR5_URDF[..at], &UR5_URDF[at..]),
        };
        if let Ok(robot) = Robot::from_urdf_str(&text, "base_link", "tool0") {
            let pose = robot.fk(&q);
            prop_assert!(pose.to_homogeneous().iter().all(|x| x.is_finite()));
        }
    }

    /// Nested elements: refused past the depth limit with the depth error; parsed or refused
    /// otherwise, never a stack overflow.
    #[test]
    fn nesting_is_refused_past_the_limit(depth in 1usize..400, name in "[a-z]{1,6}") {
        let text = format!("{}{}", format!("<{name}>").repeat(depth), format!("</{name}>").repeat(depth));
        let result = Robot::from_urdf_str(&text, "base_link", "tool0");
        prop_assert!(result.is_err());
        if depth > MAX_URDF_DEPTH {
            prop_assert!(
                matches!(result, Err(Error::UrdfTooDeep { .. })),
                "{:?}",
                result.err()
            );
        }
    }
}

/// The largest char boundary of `s` at or below `i`.
fn floor_char_boundary(s: &str, i: usize) -> usize {
    (0..=i.min(s.len()))
        .rev()
        .find(|&k| s.is_char_boundary(k))
        .unwrap_or(0)
}
