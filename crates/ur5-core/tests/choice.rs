//! The named choices: every word parses back to its value, the words of a choice are distinct,
//! and an unknown word is refused with a message listing the words.

use ur5_core::Choice;
use ur5_core::control::{Method, Preset};
use ur5_core::frames::Frame;
use ur5_core::task::{FreeMotion, HomeRule, Plane};

fn round_trips<T: Choice + std::fmt::Debug + std::str::FromStr<Err = ur5_core::Error>>() {
    let names = T::names();
    for (i, value) in T::ALL.iter().enumerate() {
        assert_eq!(value.name().parse::<T>().ok(), Some(*value), "{value:?}");
        assert!(!value.describe().is_empty(), "{value:?} has a description");
        assert!(
            !names[..i].contains(&value.name()),
            "{value:?}'s word is unique"
        );
    }
    let err = "no-such-word".parse::<T>().err().map(|e| e.to_string());
    let expected: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    let message = err.unwrap_or_default();
    assert!(
        message.starts_with(&format!("{}: expected ", T::WHAT)),
        "{message}"
    );
    assert!(message.ends_with("got 'no-such-word'"), "{message}");
    for word in expected {
        assert!(message.contains(&word), "{message} lists {word}");
    }
}

#[test]
fn every_choice_parses_what_it_prints() {
    round_trips::<Method>();
    round_trips::<Preset>();
    round_trips::<HomeRule>();
    round_trips::<FreeMotion>();
    round_trips::<Plane>();
    round_trips::<Frame>();
}

#[test]
fn the_command_line_words_are_the_documented_ones() {
    assert_eq!(Method::names(), ["ik", "rr", "tj", "dls"]);
    assert_eq!(Preset::names(), ["precise", "course"]);
    assert_eq!(HomeRule::names(), ["average", "upright", "best"]);
    assert_eq!(FreeMotion::names(), ["joint-path", "direct"]);
    assert_eq!(Plane::names(), ["xz", "yz", "xy"]);
    assert_eq!(Frame::names(), ["base", "base_link", "tool0", "gripper"]);
    assert_eq!(Method::TransposeJacobian.to_string(), "tj");
    assert_eq!(
        "x".parse::<Method>().map_err(|e| e.to_string()),
        Err("method: expected 'ik', 'rr', 'tj' or 'dls', got 'x'".to_owned())
    );
}
