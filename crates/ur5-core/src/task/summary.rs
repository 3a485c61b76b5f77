//! What a task run amounts to, the same for the command line, the logs and Python: a line per
//! segment ([`SegmentTable`]), why a run stopped ([`stop_message`]), the course project's error
//! table ([`ErrorTable`]) and the move-and-place figures ([`MovePlaceSummary`]).

use std::fmt;

use super::move_place::{GOAL_SEGMENTS, SEGMENTS, SegmentReport};
use crate::Error;
use crate::control::{Finish, Method, Outcome};

/// How one segment of a task ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SegmentEnd {
    /// Segment index into the task's segment names.
    pub segment: usize,
    /// The controller's finish.
    pub finish: Finish,
    /// Simulated time it took (s).
    pub sim_time: f64,
}

/// The segments of a run as people read them, a line each:
/// `  2  above start -> start           250 steps     2.000 s  converged`, or `not run`.
pub struct SegmentTable<'a> {
    /// Every segment's name, in order.
    pub names: &'a [&'a str],
    /// The segments that ran.
    pub ended: &'a [SegmentEnd],
}

impl fmt::Display for SegmentTable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = self.names.iter().map(|n| n.len()).max().unwrap_or(0);
        for (i, name) in self.names.iter().enumerate() {
            match self.ended.iter().find(|e| e.segment == i) {
                Some(e) => writeln!(
                    f,
                    "  {}  {name:<width$}  {:>6} steps  {:>8.3} s  {}",
                    i + 1,
                    e.finish.steps,
                    e.sim_time,
                    e.finish.outcome
                )?,
                None => writeln!(f, "  {}  {name:<width$}  not run", i + 1)?,
            }
        }
        Ok(())
    }
}

/// Why a run stopped before its end, in one line naming the segment
/// (`segment 2 of 7 (above start -> start) aborted: …`); `None` if every one of `names`
/// converged. `ended` are the segments that ran, `start_error` the segment that could not be
/// started after its predecessor converged, and why.
pub fn stop_message(
    names: &[&str],
    ended: &[SegmentEnd],
    start_error: Option<&(usize, Error)>,
) -> Option<String> {
    let converged = |e: &SegmentEnd| e.finish.outcome == Outcome::Converged;
    if ended.len() == names.len() && ended.iter().all(converged) {
        return None;
    }
    let name = |segment: usize| {
        let segment = segment.min(names.len().saturating_sub(1));
        let title = names.get(segment).copied().unwrap_or("unnamed");
        format!("segment {} of {} ({title})", segment + 1, names.len())
    };
    Some(match ended.iter().find(|e| !converged(e)) {
        Some(e) => match e.finish.outcome {
            Outcome::StepBudget => format!(
                "{} {} after {} steps",
                name(e.segment),
                e.finish.outcome,
                e.finish.steps
            ),
            outcome => format!("{} {outcome}", name(e.segment)),
        },
        None => match start_error {
            Some((segment, e)) => format!("{} could not be started: {e}", name(*segment)),
            None => format!("{} could not be started", name(ended.len())),
        },
    })
}

/// d_SO(3) and d_R3 of the gripper to its goal.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GoalError {
    /// d_SO3 = ‖R − R_d‖_F.
    pub d_so3: f64,
    /// d_R3 = ‖r − r_d‖ (m).
    pub d_r3: f64,
}

/// The course project's error table: the gripper's errors at the start (gst_1) and at the
/// target (gst_2), `None` for a goal not reached. Displayed as
///
/// ```text
///             d_SO(3)      d_R3 (m)
///   gst_1     1.2345e-4    9.8700e-5    (start)
///   gst_2     -            -            (target)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ErrorTable {
    /// At the end of the segment into the start.
    pub start: Option<GoalError>,
    /// At the end of the segment into the target.
    pub target: Option<GoalError>,
}

impl fmt::Display for ErrorTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "            d_SO(3)      d_R3 (m)")?;
        for (label, error, goal) in [
            ("gst_1", self.start, "(start)"),
            ("gst_2", self.target, "(target)"),
        ] {
            let (rot, pos) = match error {
                Some(e) => (format!("{:.4e}", e.d_so3), format!("{:.4e}", e.d_r3)),
                None => ("-".to_owned(), "-".to_owned()),
            };
            writeln!(f, "  {label}     {rot:<13}{pos:<13}{goal}")?;
        }
        Ok(())
    }
}

/// The figures of a move-and-place run, from its segment reports.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MovePlaceSummary {
    /// How the arm was driven.
    pub method: Method,
    /// Whether all seven segments ran and converged.
    pub converged: bool,
    /// The segments that ran.
    pub segments: Vec<SegmentEnd>,
    /// The gripper's errors at the start and the target.
    pub errors: ErrorTable,
    /// The largest horizontal distance of the gripper from the vertical line over the vertical
    /// segments that ran (m).
    pub max_vertical_deviation: Option<f64>,
    /// The smallest manipulability measure over the run.
    pub min_manipulability: Option<f64>,
    /// Ticks of the segments that ran.
    pub steps: usize,
    /// Simulated time of the segments that ran (s).
    pub sim_time: f64,
    /// Why the run stopped early ([`stop_message`]); `None` if it converged.
    pub stopped: Option<String>,
}

impl MovePlaceSummary {
    /// The summary of a run by `method` whose finished segments are `reports`;
    /// `start_error` as for [`stop_message`].
    pub fn new(
        method: Method,
        reports: &[SegmentReport],
        start_error: Option<&(usize, Error)>,
    ) -> Self {
        let segments: Vec<SegmentEnd> = reports.iter().map(SegmentReport::end).collect();
        let error_at = |segment: usize| {
            reports
                .iter()
                .find(|r| r.segment == segment)
                .map(|r| GoalError {
                    d_so3: r.gripper_error.0,
                    d_r3: r.gripper_error.1,
                })
        };
        let stopped = stop_message(&SEGMENTS, &segments, start_error);
        Self {
            method,
            converged: stopped.is_none(),
            errors: ErrorTable {
                start: error_at(GOAL_SEGMENTS[0]),
                target: error_at(GOAL_SEGMENTS[1]),
            },
            max_vertical_deviation: reports
                .iter()
                .filter_map(|r| r.max_vertical_deviation)
                .reduce(f64::max),
            min_manipulability: reports
                .iter()
                .map(|r| r.min_manipulability)
                .filter(|m| m.is_finite())
                .reduce(f64::min),
            steps: reports.iter().map(|r| r.finish.steps).sum(),
            sim_time: reports.iter().map(|r| r.sim_time).sum(),
            segments,
            stopped,
        }
    }

    /// The segment lines.
    pub fn segment_table(&self) -> SegmentTable<'_> {
        SegmentTable {
            names: &SEGMENTS,
            ended: &self.segments,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::AbortReason;

    fn end(segment: usize, outcome: Outcome, steps: usize) -> SegmentEnd {
        SegmentEnd {
            segment,
            finish: Finish {
                outcome,
                d_so3: 0.0,
                d_r3: 0.0,
                steps,
            },
            sim_time: 0.008 * steps as f64,
        }
    }

    #[test]
    fn error_table_has_the_course_layout() {
        let table = ErrorTable {
            start: Some(GoalError {
                d_so3: 1.2345e-4,
                d_r3: 9.87e-5,
            }),
            target: None,
        };
        assert_eq!(
            table.to_string(),
            "            d_SO(3)      d_R3 (m)\n  \
             gst_1     1.2345e-4    9.8700e-5    (start)\n  \
             gst_2     -            -            (target)\n"
        );
    }

    #[test]
    fn stop_message_names_the_first_segment_that_did_not_converge() {
        let names = ["a -> b", "b -> c", "c -> d"];
        let ok = end(0, Outcome::Converged, 10);
        assert_eq!(stop_message(&names, &[ok, ok, ok], None), None);
        let aborted = end(
            1,
            Outcome::Aborted {
                reason: AbortReason::NonFinite,
            },
            3,
        );
        assert_eq!(
            stop_message(&names, &[ok, aborted], None).as_deref(),
            Some("segment 2 of 3 (b -> c) aborted: the update is not finite")
        );
        let spent = end(1, Outcome::StepBudget, 7);
        assert_eq!(
            stop_message(&names, &[ok, spent], None).as_deref(),
            Some("segment 2 of 3 (b -> c) step budget spent after 7 steps")
        );
        let refused = (
            2,
            Error::Unplannable {
                reason: "no".into(),
            },
        );
        assert_eq!(
            stop_message(&names, &[ok, ok], Some(&refused)).as_deref(),
            Some("segment 3 of 3 (c -> d) could not be started: cannot plan the task: no")
        );
    }

    #[test]
    fn segment_table_lists_every_segment() {
        let names = ["a -> b", "longer -> name"];
        let table = SegmentTable {
            names: &names,
            ended: &[end(0, Outcome::Converged, 250)],
        };
        assert_eq!(
            table.to_string(),
            "  1  a -> b             250 steps     2.000 s  converged\n  \
             2  longer -> name  not run\n"
        );
    }
}
