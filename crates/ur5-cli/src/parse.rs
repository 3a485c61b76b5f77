//! Numbers and comma-separated number lists from the command line.
//!
//! Every error names the argument (`what`) and, in a list, the position of the bad number, so
//! it can be shown as it is.

use crate::Failure;

/// One number; `what` names it in the error. Any value `f64` parses (including `nan`, `inf`)
/// is accepted, finiteness is checked separately.
pub fn number(text: &str, what: &str) -> Result<f64, Failure> {
    let text = text.trim();
    text.parse()
        .map_err(|_| Failure::Input(format!("{what}: '{text}' is not a number")))
}

/// One finite number.
pub fn finite(text: &str, what: &str) -> Result<f64, Failure> {
    let x = number(text, what)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Failure::Input(format!("{what}: {x} is not finite")))
    }
}

/// Exactly `N` comma-separated numbers (blanks around them allowed), not checked for
/// finiteness.
pub fn list<const N: usize>(text: &str, what: &str) -> Result<[f64; N], Failure> {
    let parts: Vec<&str> = if text.trim().is_empty() {
        Vec::new()
    } else {
        text.split(',').collect()
    };
    if parts.len() != N {
        return Err(Failure::Input(format!(
            "{what}: expected {N} numbers, got {}",
            parts.len()
        )));
    }
    let mut out = [0.0; N];
    for (i, (slot, part)) in out.iter_mut().zip(&parts).enumerate() {
        let part = part.trim();
        *slot = part.parse().map_err(|_| {
            Failure::Input(format!(
                "{what}: number {} ('{part}') is not a number",
                i + 1
            ))
        })?;
    }
    Ok(out)
}

/// Exactly `N` comma-separated finite numbers.
pub fn finite_list<const N: usize>(text: &str, what: &str) -> Result<[f64; N], Failure> {
    let values = list::<N>(text, what)?;
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Failure::Input(format!(
            "{what}: number {} is {}, values must be finite",
            i + 1,
            values[i]
        ))),
        None => Ok(values),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message<T: std::fmt::Debug>(r: Result<T, Failure>) -> String {
        match r {
            Err(Failure::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn lists() {
        assert!(matches!(
            list::<3>("-0.3, 0.2,1e-1", "--xyz"),
            Ok([-0.3, 0.2, 0.1])
        ));
        assert_eq!(
            message(list::<3>("1,2", "--xyz")),
            "--xyz: expected 3 numbers, got 2"
        );
        assert_eq!(
            message(list::<3>("", "--xyz")),
            "--xyz: expected 3 numbers, got 0"
        );
        assert_eq!(
            message(list::<3>("1,x,2", "--xyz")),
            "--xyz: number 2 ('x') is not a number"
        );
        assert_eq!(
            message(finite_list::<3>("1,2,nan", "--xyz")),
            "--xyz: number 3 is NaN, values must be finite"
        );
        assert_eq!(message(finite("-inf", "--q6")), "--q6: -inf is not finite");
        assert_eq!(
            message(number("1.2.3", "Q2")),
            "Q2: '1.2.3' is not a number"
        );
    }
}
