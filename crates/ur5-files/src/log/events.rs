//! The events of `/events`: each segment's start and end, the end with the segment's outcome
//! as the core words it, at the log level of that outcome.

use foxglove::messages::Log;
use foxglove::messages::log::Level;
use ur5_core::control::Outcome;

use super::{LogError, Out, RunView, SegmentOutcome, timestamp};

/// The start and end events of the segments, emitted as the steps enter each segment.
pub(super) struct Events<'a> {
    segments: &'static [&'static str],
    reports: &'a [SegmentOutcome],
    /// Segments below this one have had their events.
    next: usize,
    /// The segment started and not yet ended.
    open: Option<usize>,
}

impl<'a> Events<'a> {
    pub(super) fn new(view: &'a RunView) -> Self {
        Self {
            segments: view.segments,
            reports: &view.outcomes,
            next: 0,
            open: None,
        }
    }

    fn report(&self, segment: usize) -> Option<&'a SegmentOutcome> {
        self.reports.iter().find(|r| r.segment == segment)
    }

    /// A step of `segment` follows at a time after `ns`: ends the open segment if it is another
    /// one, gives the reported segments skipped without steps their events, and starts `segment`.
    pub(super) fn enter(&mut self, out: &mut Out, segment: usize, ns: u64) -> Result<(), LogError> {
        if self.open == Some(segment) {
            return Ok(());
        }
        self.close(out, ns)?;
        while self.next < segment {
            if self.report(self.next).is_some() {
                self.start(out, self.next, ns)?;
                self.close(out, ns)?;
            }
            self.next += 1;
        }
        self.start(out, segment, ns)?;
        self.next = self.next.max(segment + 1);
        Ok(())
    }

    /// After the last step: ends the open segment and gives the remaining reported segments
    /// their events.
    pub(super) fn finish(&mut self, out: &mut Out, ns: u64) -> Result<(), LogError> {
        self.close(out, ns)?;
        let last = self
            .reports
            .iter()
            .map(|r| r.segment + 1)
            .max()
            .unwrap_or(0);
        while self.next < last {
            if self.report(self.next).is_some() {
                self.start(out, self.next, ns)?;
                self.close(out, ns)?;
            }
            self.next += 1;
        }
        Ok(())
    }

    fn start(&mut self, out: &mut Out, segment: usize, ns: u64) -> Result<(), LogError> {
        self.open = Some(segment);
        let text = format!("{} started: {}", self.label(segment), self.name(segment));
        out.events.log(&event(ns, Level::Info, text), ns)
    }

    /// Ends the open segment with its report's outcome (no event without a report).
    fn close(&mut self, out: &mut Out, ns: u64) -> Result<(), LogError> {
        let Some(segment) = self.open.take() else {
            return Ok(());
        };
        let Some(r) = self.report(segment) else {
            return Ok(());
        };
        let text = format!(
            "{} {}: {} in {} steps ({:.3} s); tool0 error d_SO3 = {:.3e}, d_R3 = {:.3e} m{}",
            self.label(segment),
            r.finish.outcome,
            self.name(segment),
            r.finish.steps,
            r.sim_time,
            r.finish.d_so3,
            r.finish.d_r3,
            r.detail,
        );
        let level = outcome_level(&r.finish.outcome);
        out.events.log(&event(ns, level, text), ns)
    }

    fn name(&self, segment: usize) -> &'static str {
        self.segments
            .get(segment)
            .copied()
            .unwrap_or("unknown segment")
    }

    fn label(&self, segment: usize) -> String {
        format!("segment {}/{}", segment + 1, self.segments.len())
    }
}

/// The log level of a segment's outcome: converged is INFO, a spent step budget WARNING, an
/// abort ERROR.
pub(super) fn outcome_level(outcome: &Outcome) -> Level {
    match outcome {
        Outcome::Converged => Level::Info,
        Outcome::StepBudget => Level::Warning,
        Outcome::Aborted { .. } => Level::Error,
    }
}

/// A `foxglove.Log` from `ur5`, with no source location (empty file, line 0).
fn event(ns: u64, level: Level, message: String) -> Log {
    Log {
        timestamp: Some(timestamp(ns)),
        level: level as i32,
        message,
        name: "ur5".to_owned(),
        file: String::new(),
        line: 0,
    }
}
