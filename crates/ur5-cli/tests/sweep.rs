//! End-to-end tests of `ur5 sweep`: the JSON shape, the CSV rows, bad input.

mod common;

use common::{Program, text};
use serde_json::Value;

/// `ur5 sweep`.
const SWEEP: Program = Program("sweep");

#[test]
fn json_has_the_documented_shape() {
    let o = SWEEP.run(&["--n", "6", "--seed", "2", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: Value = serde_json::from_str(&text(&o.stdout)).expect("one JSON value");
    assert_eq!(v["n"], 6);
    assert_eq!(v["seed"], 2);
    let feasible = v["feasible"].as_u64().expect("a count");
    assert!(feasible <= 6);
    let methods = v["methods"].as_object().expect("methods");
    let names: Vec<&str> = methods.keys().map(String::as_str).collect();
    assert_eq!(names.len(), 4, "{names:?}");
    for name in ["ik", "rr", "tj", "dls"] {
        let m = &methods[name];
        let rate = m["success_rate"].as_f64().expect("a rate");
        assert!((0.0..=1.0).contains(&rate), "{name}: {rate}");
        assert!(m["aborts"].is_object());
        for key in ["d_r3", "d_so3", "steps", "compute_time"] {
            let q = &m[key];
            if !q.is_null() {
                for part in ["median", "p95", "max"] {
                    assert!(q[part].is_number(), "{name}.{key}.{part}: {q}");
                }
            }
        }
    }
}

#[test]
fn the_csv_has_a_row_per_pair_and_method() {
    let path = SWEEP.scratch().join("rows.csv");
    let o = SWEEP.run(&[
        "--n",
        "5",
        "--methods",
        "ik,rr",
        "--csv",
        path.to_str().expect("UTF-8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(&path).expect("written");
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("index,method,outcome,"));
    assert_eq!(lines.len(), 1 + 5 * 2);
    assert!(
        lines[1..].iter().all(|l| l.split(',').count() == 10),
        "{csv}"
    );
    let out = text(&o.stdout);
    assert!(
        out.contains("ik: ") && out.contains("rr: ") && !out.contains("tj: "),
        "{out}"
    );
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_output() {
    for (args, needle) in [
        (vec!["--n", "0"], "--n"),
        (vec!["--n", "x"], "--n"),
        (vec!["--methods", "rr,xx"], "xx"),
        (vec!["--methods", "rr,rr"], "twice"),
        (vec!["--seed", "-1"], "--seed"),
        (vec!["--csv", "no/such/dir/x.csv"], "--csv"),
        (vec!["--home", "nowhere"], "nowhere"),
    ] {
        let o = SWEEP.run(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
