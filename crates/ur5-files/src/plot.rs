//! The figure of a run, a PNG of [`PLOT_SIZE`] pixels drawn with plotters and the embedded
//! DejaVu Sans font (no system fonts are looked up), from the run's [`RunView`].
//!
//! A move-and-place run ([`write_plot`]):
//! Left, a 3D view in `base` (metres, z up) of the arm at the six key moments of the task: home,
//! above the start, at the start, above the target, at the target and home again, each drawn
//! through the base, the origins of the DH frames 1…6 of [`Robot::frames`] and the gripper's
//! tool centre point (as the `/scene/arm` drawing of the MCAP log), with the gripper's path and
//! the goal frames (x red, y green, z blue). Home is the plan's; the other moments are the last
//! step of the segment that ends there, shown if that segment converged, so a run that stopped
//! early shows the moments it reached.
//! Right, against the simulated time, the position error d_R3 (mm) and the rotation error |ω|
//! (degrees) of tool0 to its goal at each step, one colour per segment, on log scales, with the
//! tolerances of convergence.
//!
//! A trace ([`write_trace_plot`]): left, the drawing plane along its first two axes
//! ([`Plane::axes`]) from the drawing's origin (mm, equal scales; an outline given in base, or
//! a reference's, is seen from base's origin across the base axis it spreads least along),
//! with the desired outline
//! (point 1 marked) and the gripper tip's path over the outline segment; right, the 3D view as above,
//! with the arm at home, at the first point, half way along the outline and at the last point,
//! and the desired outline.
//!
//! [`Plane::axes`]: ur5_core::task::Plane::axes
//! [`Robot::frames`]: ur5_core::Robot::frames

use std::fmt;
use std::io::{self, Write};
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use image::ImageEncoder;
use image::codecs::png::PngEncoder;
use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use ur5_core::control::{Outcome, Settings};
use ur5_core::nalgebra::Vector3;
use ur5_core::task::{OUTLINE_SEGMENT, Plane, SegmentReport, TaskStep, TraceReport};
use ur5_core::{Joints, Pose, Robot};

use crate::atomic::{self, Output};
use crate::run::{RunLog, RunView, TraceLog, TrajectoryLog};

/// Width and height of the figure (pixels).
pub const PLOT_SIZE: (u32, u32) = (1600, 900);

/// Why a figure could not be made or written.
#[derive(Debug)]
pub enum PlotError {
    /// The file system refused (creating, writing, syncing or renaming the file).
    Io(io::Error),
    /// The embedded font could not be loaded.
    Font,
    /// Drawing failed.
    Draw(String),
    /// The PNG encoder failed.
    Encode(image::ImageError),
    /// The path names no file.
    Path(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cannot write the plot: {e}"),
            Self::Font => write!(f, "cannot load the embedded font"),
            Self::Draw(e) => write!(f, "cannot draw the plot: {e}"),
            Self::Encode(e) => write!(f, "cannot encode the plot as PNG: {e}"),
            Self::Path(p) => write!(f, "the plot path names no file: {p}"),
        }
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(e),
            Self::Encode(e) => Some(e),
            Self::Font | Self::Draw(_) | Self::Path(_) => None,
        }
    }
}

impl From<io::Error> for PlotError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<image::ImageError> for PlotError {
    fn from(e: image::ImageError) -> Self {
        Self::Encode(e)
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self::Draw(e.to_string())
    }
}

/// Writes the figure of a move-and-place run to `path` as a PNG, atomically: it is drawn in
/// memory, written into a temporary file in the same directory, synced and renamed over `path`.
/// On any error `path` is left as it was (absent, or the previous file) and no temporary file
/// remains.
pub fn write_plot(
    path: &Path,
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
) -> Result<(), PlotError> {
    if atomic::split(path).is_none() {
        return Err(PlotError::Path(path.display().to_string()));
    }
    write_png(path, &render(log, steps, reports)?)
}

/// Writes the figure of a move-and-place run into `w` as a PNG of [`PLOT_SIZE`] and returns it.
pub fn write_plot_to<W: Write>(
    w: W,
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
) -> Result<W, PlotError> {
    encode(&render(log, steps, reports)?, w)
}

/// Writes the figure of a trace to `path` as a PNG, atomically, as [`write_plot`].
pub fn write_trace_plot(
    path: &Path,
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<(), PlotError> {
    if atomic::split(path).is_none() {
        return Err(PlotError::Path(path.display().to_string()));
    }
    write_png(path, &render_trace(log, steps, report)?)
}

/// Writes the figure of a trace into `w` as a PNG of [`PLOT_SIZE`] and returns it.
pub fn write_trace_plot_to<W: Write>(
    w: W,
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<W, PlotError> {
    encode(&render_trace(log, steps, report)?, w)
}

/// The RGB image as a PNG into `path`, whole or not at all.
fn write_png(path: &Path, rgb: &[u8]) -> Result<(), PlotError> {
    // An early return drops the output uncommitted, which leaves `path` as it was.
    let out = encode(rgb, Output::create(path)?)?;
    out.commit()?;
    Ok(())
}

/// The RGB image as a PNG into `w`.
fn encode<W: Write>(rgb: &[u8], mut w: W) -> Result<W, PlotError> {
    let (width, height) = PLOT_SIZE;
    PngEncoder::new(&mut w).write_image(rgb, width, height, image::ColorType::Rgb8)?;
    Ok(w)
}

/// The font family of every text, registered once from the embedded DejaVu Sans.
const FONT: &str = "sans-serif";

/// Registers the embedded font under [`FONT`] (once per process).
fn register_fonts() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = REGISTERED.get_or_init(|| {
        register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if *ok { Ok(()) } else { Err(PlotError::Font) }
}

/// A white canvas of [`PLOT_SIZE`] with `title` on top, the rest drawn by `draw`; its RGB
/// pixels, row by row.
fn canvas(
    title: &str,
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), PlotError>,
) -> Result<Vec<u8>, PlotError> {
    register_fonts()?;
    let (width, height) = PLOT_SIZE;
    let mut rgb = vec![255; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let body = root.titled(title, (FONT, 26, FontStyle::Bold))?;
        draw(&body)?;
        root.present()?;
    }
    Ok(rgb)
}

/// The figure of a move-and-place run.
fn render(
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
) -> Result<Vec<u8>, PlotError> {
    let view = log.view(reports);
    canvas(&title(&view, steps, ""), |body| {
        let (left, right) = body.split_horizontally(900);
        let moments = moments(&view, &MOMENTS, steps);
        draw_arm(
            &left,
            &view,
            &moments,
            steps,
            "The arm at the six key moments, the gripper path and the goal frames",
        )?;
        draw_errors(&right, &log.task.settings, view.segments, steps)
    })
}

/// The figure of a trace.
fn render_trace(
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<Vec<u8>, PlotError> {
    let view = log.view(report);
    canvas(&title(&view, steps, ""), |body| {
        let (left, right) = body.split_horizontally(760);
        draw_plane(&left, log, &view, steps, report)?;
        let moments = moments(&view, &TRACE_MOMENTS, steps);
        draw_arm(
            &right,
            &view,
            &moments,
            steps,
            "The arm, the gripper path, the outline and the goal frames",
        )
    })
}

/// The figure of a trajectory of one's own, errors to its goal within `settings`' tolerances.
fn render_trajectory(
    log: &TrajectoryLog,
    start: Joints,
    steps: &[TaskStep],
    settings: &Settings,
) -> Result<Vec<u8>, PlotError> {
    let view = log.view(start, steps);
    canvas(&title(&view, steps, ""), |body| {
        let (left, right) = body.split_horizontally(900);
        let moments = moments(&view, &TRAJECTORY_MOMENTS, steps);
        draw_arm(
            &left,
            &view,
            &moments,
            steps,
            "The arm at the start and the end, the tool path and the goal",
        )?;
        draw_errors(&right, settings, view.segments, steps)
    })
}

/// Writes the figure of a trajectory of one's own (see [`TrajectoryLog`]) to `path` as a PNG,
/// atomically, as [`write_plot`]; the error plots mark `settings`' tolerances.
pub fn write_trajectory_plot(
    path: &Path,
    log: &TrajectoryLog,
    start: Joints,
    steps: &[TaskStep],
    settings: &Settings,
) -> Result<(), PlotError> {
    if atomic::split(path).is_none() {
        return Err(PlotError::Path(path.display().to_string()));
    }
    write_png(path, &render_trajectory(log, start, steps, settings)?)
}

/// The figure's title: the task and method, the steps and simulated time, how the run ended,
/// and `more`.
fn title(view: &RunView, steps: &[TaskStep], more: &str) -> String {
    let n = view.segments.len();
    let end = match view
        .outcomes
        .iter()
        .find(|r| r.finish.outcome != Outcome::Converged)
    {
        Some(r) => format!(
            "segment {} ({}) {}",
            r.segment + 1,
            view.segments.get(r.segment).copied().unwrap_or("unknown"),
            r.finish.outcome
        ),
        None if view.outcomes.len() == n => "every segment converged".to_owned(),
        None => format!("{} of {n} segments converged", view.outcomes.len()),
    };
    format!(
        "ur5 {}, method {}: {} steps, {:.2} s simulated, {end}{more}",
        view.task,
        view.method,
        steps.len(),
        steps.last().map_or(0.0, |s| s.step.t)
    )
}

/// The name of a base axis: `x`, `y` or `z`, whichever `axis` is along.
fn axis_name(axis: &Vector3<f64>) -> &'static str {
    let i = axis.iamax();
    ["x", "y", "z"][i]
}

/// Colour of the gripper tip's path in the drawing plane.
const TIP_COLOR: RGBColor = RGBColor(31, 119, 180);

/// Margin, x label area and y label area of the drawing plane's chart (pixels).
const PLANE_LAYOUT: (u32, u32, u32) = (20, 50, 80);

/// Ranges of a chart of `size` pixels that hold every finite point of `points` with equal
/// scales on both axes (a margin of 8 % around them); at least 10 units across.
fn equal_aspect(points: &[(f64, f64)], size: (u32, u32)) -> (Range<f64>, Range<f64>) {
    let finite = points
        .iter()
        .filter(|(u, v)| u.is_finite() && v.is_finite());
    let (lo, hi) = finite.fold(
        (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), &(u, v)| ((lo.0.min(u), lo.1.min(v)), (hi.0.max(u), hi.1.max(v))),
    );
    let ((lo, hi), (w, h)) = if lo.0 <= hi.0 {
        ((lo, hi), size)
    } else {
        (((0.0, 0.0), (0.0, 0.0)), size)
    };
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    let span = ((hi.0 - lo.0) / w)
        .max((hi.1 - lo.1) / h)
        .max(10.0 / w.min(h))
        * 1.16;
    let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let half = (span * w / 2.0, span * h / 2.0);
    (
        (centre.0 - half.0)..(centre.0 + half.0),
        (centre.1 - half.1)..(centre.1 + half.1),
    )
}

/// The base plane that shows `points` best: the one across the axis along which they spread
/// least (xz, facing the gripper's default pen along −y, of equals).
fn facing_plane(points: &[Vector3<f64>]) -> Plane {
    let spread = |plane: &Plane| {
        let normal = plane.axes()[2];
        let (low, high) = points
            .iter()
            .map(|p| p.dot(&normal))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(x), h.max(x))
            });
        high - low
    };
    [Plane::Xz, Plane::Yz, Plane::Xy]
        .into_iter()
        .min_by(|a, b| spread(a).total_cmp(&spread(b)))
        .unwrap_or(Plane::Xz)
}

/// The drawing plane of a trace: the desired outline and the gripper tip's path over the
/// outline segment, in mm along the plane's axes from the drawing's origin, with equal scales.
fn draw_plane(
    area: &DrawingArea<BitMapBackend, Shift>,
    log: &TraceLog,
    view: &RunView,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<(), PlotError> {
    let trace = log.trace;
    // An outline given in base is drawn from base's origin, facing it across the axis it
    // spreads least along.
    let (plane, origin) = if trace.outline.is_planar() {
        (trace.plane, trace.origin)
    } else {
        (facing_plane(trace.outline.points()), Vector3::zeros())
    };
    let [u, v, _] = plane.axes();
    let project = |p: &Vector3<f64>| ((p - origin).dot(&u) * 1e3, (p - origin).dot(&v) * 1e3);
    let desired: Vec<(f64, f64)> = view.paths.iter().flatten().map(project).collect();
    let outline_steps: Vec<TaskStep> = steps
        .iter()
        .filter(|s| s.segment == OUTLINE_SEGMENT)
        .copied()
        .collect();
    let tip: Vec<(f64, f64)> = gripper_path(view.robot, &outline_steps)
        .iter()
        .map(project)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let mut caption = if trace.outline.is_planar() {
        format!(
            "Plane {} from ({:.3}, {:.3}, {:.3}) m",
            plane, origin.x, origin.y, origin.z
        )
    } else {
        let along = ["x", "y", "z"][plane.axes()[2].iamax()];
        format!("The outline in base, seen along {along}")
    };
    if !outline_steps.is_empty() {
        caption.push_str(&format!(
            "; tip off the outline: max {:.1} µm, rms {:.1} µm",
            report.max_deviation * 1e6,
            report.rms_deviation * 1e6
        ));
    }
    let area = area.titled(&caption, (FONT, 17))?;
    let (margin, x_labels, y_labels) = PLANE_LAYOUT;
    let (w, h) = area.dim_in_pixel();
    let size = (
        w.saturating_sub(2 * margin + y_labels),
        h.saturating_sub(2 * margin + x_labels),
    );
    let all: Vec<(f64, f64)> = desired.iter().chain(&tip).copied().collect();
    let (ur, vr) = equal_aspect(&all, size);
    let mut chart = ChartBuilder::on(&area)
        .margin(margin)
        .x_label_area_size(x_labels)
        .y_label_area_size(y_labels)
        .build_cartesian_2d(ur, vr)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (mm)", axis_name(&u)))
        .y_desc(format!("{} (mm)", axis_name(&v)))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;
    let desired_style = DESIRED_COLOR.stroke_width(5);
    chart
        .draw_series(LineSeries::new(desired.iter().copied(), desired_style))?
        .label(DESIRED_LABEL)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], desired_style));
    chart.draw_series(
        desired
            .iter()
            .map(|&p| Circle::new(p, 4, DESIRED_COLOR.filled())),
    )?;
    let tip_style = TIP_COLOR.stroke_width(2);
    chart
        .draw_series(LineSeries::new(tip.iter().copied(), tip_style))?
        .label("gripper tip along the outline")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], tip_style));
    if let Some(&first) = desired.first() {
        let label = Text::new("1", (8, -18), (FONT, 15).into_font().color(&BLACK));
        chart
            .plotting_area()
            .draw(&(EmptyElement::at(first) + Circle::new((0, 0), 6, BLACK.filled()) + label))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// A point of `base` in the 3D chart's coordinates, (y, z, x): the chart's vertical axis is its
/// second, and a cyclic permutation keeps the frame right-handed.
fn chart_point(p: &Vector3<f64>) -> (f64, f64, f64) {
    (p.y, p.z, p.x)
}

/// One of the key moments: its name, colour, line width and the arm's configuration.
struct Moment {
    name: &'static str,
    color: RGBColor,
    width: u32,
    q: Joints,
}

/// When a key moment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum At {
    /// The start of the run, at home.
    Home,
    /// The last step of a segment.
    End(usize),
    /// The middle step of a segment.
    Middle(usize),
}

/// A key moment of a task: its name, colour, line width and when it is.
type MomentSpec = (&'static str, RGBColor, u32, At);

/// The key moments of move-and-place. Home is drawn wide, so that home again, narrower on top
/// of it, shows both.
const MOMENTS: [MomentSpec; 6] = [
    ("home", RGBColor(0, 0, 0), 7, At::Home),
    ("above start", RGBColor(31, 119, 180), 3, At::End(0)),
    ("at start", RGBColor(23, 190, 207), 3, At::End(1)),
    ("above target", RGBColor(255, 127, 14), 3, At::End(3)),
    ("at target", RGBColor(214, 39, 40), 3, At::End(4)),
    ("home again", RGBColor(148, 103, 189), 3, At::End(6)),
];

/// The key moments of a trajectory: its start and its end.
const TRAJECTORY_MOMENTS: [MomentSpec; 2] = [
    ("start", RGBColor(0, 0, 0), 7, At::Home),
    ("end", RGBColor(214, 39, 40), 3, At::End(0)),
];

/// The key moments of a trace.
/// They are drawn narrower one after the other, so that the last point of a closed outline shows
/// on top of the first.
const TRACE_MOMENTS: [MomentSpec; 4] = [
    ("home", RGBColor(0, 0, 0), 7, At::Home),
    ("first point", RGBColor(31, 119, 180), 5, At::End(1)),
    (
        "mid-outline",
        RGBColor(44, 160, 44),
        3,
        At::Middle(OUTLINE_SEGMENT),
    ),
    (
        "last point",
        RGBColor(214, 39, 40),
        2,
        At::End(OUTLINE_SEGMENT),
    ),
];

/// The key moments the run reached: home, then each moment in a segment that converged; and, if
/// a segment did not converge, the last step.
fn moments(view: &RunView, specs: &[MomentSpec], steps: &[TaskStep]) -> Vec<Moment> {
    let converged = |s| {
        view.outcomes
            .iter()
            .any(|r| r.segment == s && r.finish.outcome == Outcome::Converged)
    };
    let reached = specs.iter().filter_map(|&(name, color, width, at)| {
        let q = match at {
            At::Home => Some(view.home),
            At::End(s) if converged(s) => steps.iter().rfind(|t| t.segment == s).map(|t| t.step.q),
            At::Middle(s) if converged(s) => {
                let of: Vec<&TaskStep> = steps.iter().filter(|t| t.segment == s).collect();
                of.get(of.len() / 2).map(|t| t.step.q)
            }
            At::End(_) | At::Middle(_) => None,
        };
        q.map(|q| Moment {
            name,
            color,
            width,
            q,
        })
    });
    let stopped = view
        .outcomes
        .iter()
        .find(|r| r.finish.outcome != Outcome::Converged)
        .and(steps.last())
        .map(|t| Moment {
            name: "where it stopped",
            color: STOPPED_COLOR,
            width: 3,
            q: t.step.q,
        });
    reached.chain(stopped).collect()
}

/// Colour of the arm where a run stopped.
const STOPPED_COLOR: RGBColor = RGBColor(140, 86, 75);

/// The arm's polyline at `q`: the base, the DH frame origins and the gripper.
fn arm_points(view: &RunView, q: &Joints) -> Vec<Vector3<f64>> {
    let frames = view.robot.frames(q);
    std::iter::once(Vector3::zeros())
        .chain(frames.iter().map(|f| f.translation.vector))
        .chain(std::iter::once(
            view.robot.tool_pose(&frames[5]).translation.vector,
        ))
        .collect()
}

/// Most points of the gripper path drawn.
const PATH_POINTS: usize = 2000;

/// The tool's positions over the run of `robot`, at most [`PATH_POINTS`] of them, the last
/// included.
fn gripper_path(robot: &Robot, steps: &[TaskStep]) -> Vec<Vector3<f64>> {
    let stride = steps.len().div_ceil(PATH_POINTS).max(1);
    let every = steps.iter().step_by(stride);
    every
        .chain(
            steps
                .last()
                .filter(|_| !(steps.len() - 1).is_multiple_of(stride)),
        )
        .map(|s| robot.tool_pose(&s.step.pose).translation.vector)
        .collect()
}

/// Length of the goal frames' axes (m).
const AXIS_LENGTH: f64 = 0.06;

/// The three axes of a goal frame: the origin and the end of each, x, y, z.
fn triad(g: &Pose) -> [(Vector3<f64>, Vector3<f64>); 3] {
    let o = g.translation.vector;
    let r = g.rotation.matrix();
    [0, 1, 2].map(|i| (o, o + r.column(i) * AXIS_LENGTH))
}

/// A cube around every finite point, in chart coordinates, so that the view keeps the arm's
/// proportions; the floor (z = 0) is always in it.
fn cube(points: &[Vector3<f64>]) -> [Range<f64>; 3] {
    let finite = points.iter().filter(|p| p.iter().all(|c| c.is_finite()));
    let (lo, hi) = finite.fold(
        (Vector3::zeros(), Vector3::zeros()),
        |(lo, hi): (Vector3<f64>, Vector3<f64>), p| (lo.inf(p), hi.sup(p)),
    );
    let half = ((hi - lo).max() / 2.0 * 1.1).clamp(0.1, 10.0);
    let c = (lo + hi) / 2.0;
    let range = |m: f64| (m - half)..(m + half);
    let z = lo.z.min(0.0)..(lo.z.min(0.0) + 2.0 * half);
    [range(c.y), z, range(c.x)]
}

/// Colours of the goal frames' x, y and z axes.
const AXIS_COLORS: [RGBColor; 3] = [
    RGBColor(220, 0, 0),
    RGBColor(0, 160, 0),
    RGBColor(0, 0, 220),
];

/// Colour of the gripper path.
const PATH_COLOR: RGBColor = RGBColor(120, 120, 120);

/// Colour of the desired paths.
const DESIRED_COLOR: RGBColor = RGBColor(255, 127, 14);

/// Legend of the desired paths.
const DESIRED_LABEL: &str = "desired outline";

/// The 3D view: the arm at the key moments, the gripper path, the desired paths and the goal
/// frames.
fn draw_arm(
    area: &DrawingArea<BitMapBackend, Shift>,
    view: &RunView,
    moments: &[Moment],
    steps: &[TaskStep],
    caption: &str,
) -> Result<(), PlotError> {
    let moments: Vec<(&Moment, Vec<Vector3<f64>>)> = moments
        .iter()
        .map(|m| (m, arm_points(view, &m.q)))
        .collect();
    let path = gripper_path(view.robot, steps);
    let goals = &view.goals;
    let all: Vec<Vector3<f64>> = moments
        .iter()
        .flat_map(|(_, p)| p.iter().copied())
        .chain(path.iter().copied())
        .chain(view.paths.iter().flatten().copied())
        .chain(goals.iter().map(|(_, g)| g.translation.vector))
        .collect();
    let [y, z, x] = cube(&all);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 18))
        .margin(10)
        .build_cartesian_3d(y.clone(), z.clone(), x.clone())?;
    chart.with_projection(|mut p| {
        // Seen from the front (−y of base, where the goals are), a little from the right and
        // from above: x to the right, y into the picture, z up.
        p.yaw = -2.1;
        p.pitch = 0.4;
        p.scale = 0.8;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FONT, 13))
        .x_labels(5)
        .y_labels(5)
        .z_labels(5)
        .max_light_lines(1)
        .x_formatter(&tick)
        .y_formatter(&tick)
        .z_formatter(&tick)
        .draw()?;
    axis_names(&mut chart, [&y, &z, &x])?;
    draw_path(&mut chart, &path)?;
    for (k, desired) in view.paths.iter().enumerate() {
        let series = chart.draw_series(LineSeries::new(
            desired.iter().map(chart_point),
            DESIRED_COLOR.stroke_width(2),
        ))?;
        if k == 0 {
            series.label(DESIRED_LABEL).legend(|(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], DESIRED_COLOR.stroke_width(2))
            });
        }
    }
    draw_goals(&mut chart, goals)?;
    for (moment, points) in &moments {
        draw_moment(&mut chart, moment, points)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// A tick label of the 3D view: metres with two decimals, without the sign of a value that
/// rounds to zero.
fn tick(v: &f64) -> String {
    let text = format!("{v:.2}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// The 3D chart of [`draw_arm`].
type Chart3d<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>,
>;

/// The names of the axes of `base` beside the edges that carry their ticks (which depend on
/// the projection only), in chart coordinates (y, z, x): the front and the left edges of the
/// floor, and the front right vertical edge.
fn axis_names(chart: &mut Chart3d, [y, z, x]: [&Range<f64>; 3]) -> Result<(), PlotError> {
    let style = (FONT, 16).into_font().color(&BLACK);
    let middle = |r: &Range<f64>| (r.start + r.end) / 2.0;
    let names = [
        ("x (m)", (y.start, z.start, middle(x)), (10, 45)),
        ("y (m)", (middle(y), z.start, x.start), (-80, 25)),
        ("z (m)", (y.start, z.end, x.end), (-10, -30)),
    ];
    for (name, at, offset) in names {
        chart
            .plotting_area()
            .draw(&(EmptyElement::at(at) + Text::new(name, offset, style.clone())))?;
    }
    Ok(())
}

/// The gripper's path, a thin grey line.
fn draw_path(chart: &mut Chart3d, path: &[Vector3<f64>]) -> Result<(), PlotError> {
    chart
        .draw_series(LineSeries::new(
            path.iter().map(chart_point),
            PATH_COLOR.stroke_width(2),
        ))?
        .label("gripper path")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], PATH_COLOR.stroke_width(2)));
    Ok(())
}

/// The goal frames: three axes each, and the goal's name.
fn draw_goals(chart: &mut Chart3d, goals: &[(&str, Pose)]) -> Result<(), PlotError> {
    for (_, g) in goals {
        for ((a, b), color) in triad(g).iter().zip(AXIS_COLORS) {
            chart.draw_series(std::iter::once(PathElement::new(
                [chart_point(a), chart_point(b)],
                color.stroke_width(2),
            )))?;
        }
    }
    for (name, at) in goal_labels(goals) {
        let label = Text::new(name, (8, -20), (FONT, 13).into_font().color(&BLACK));
        chart
            .plotting_area()
            .draw(&(EmptyElement::at(chart_point(&at)) + label))?;
    }
    Ok(())
}

/// The goal frames' labels: one per place, the names of the goals there (within 1 mm) joined
/// by `=`.
fn goal_labels(goals: &[(&str, Pose)]) -> Vec<(String, Vector3<f64>)> {
    let mut labels: Vec<(String, Vector3<f64>)> = Vec::new();
    for (name, g) in goals {
        let p = g.translation.vector;
        match labels.iter_mut().find(|(_, q)| (p - *q).norm() < 1e-3) {
            Some((text, _)) => {
                text.push_str(" = ");
                text.push_str(name);
            }
            None => labels.push(((*name).to_owned(), p)),
        }
    }
    labels
}

/// The arm at one moment: its links as a line and its joints as dots.
fn draw_moment(
    chart: &mut Chart3d,
    moment: &Moment,
    points: &[Vector3<f64>],
) -> Result<(), PlotError> {
    let style = moment.color.stroke_width(moment.width);
    chart
        .draw_series(LineSeries::new(points.iter().map(chart_point), style))?
        .label(moment.name)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    let radius = moment.width + 1;
    chart.draw_series(
        points
            .iter()
            .map(|p| Circle::new(chart_point(p), radius, moment.color.filled())),
    )?;
    Ok(())
}

/// Colours of the segments in the error plots.
const SEGMENT_COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(23, 190, 207),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(214, 39, 40),
    RGBColor(227, 119, 194),
    RGBColor(148, 103, 189),
];

/// One error plotted against time.
struct ErrorPlot {
    caption: &'static str,
    axis: &'static str,
    /// The error of a step in the plot's unit.
    value: fn(&TaskStep) -> f64,
    /// The tolerance of convergence in the plot's unit.
    tolerance: f64,
}

/// The two error plots, one above the other.
fn draw_errors(
    area: &DrawingArea<BitMapBackend, Shift>,
    s: &Settings,
    segments: &[&str],
    steps: &[TaskStep],
) -> Result<(), PlotError> {
    let plots = [
        ErrorPlot {
            caption: "Position error of tool0 to its goal",
            axis: "d_R3 (mm)",
            value: |s| s.step.d_r3 * 1e3,
            tolerance: s.position_tolerance * 1e3,
        },
        ErrorPlot {
            caption: "Rotation error of tool0 to its goal",
            axis: "|ω| (degrees)",
            value: |s| s.step.xi.w.norm().to_degrees(),
            tolerance: s.rotation_tolerance.to_degrees(),
        },
    ];
    let end = steps
        .last()
        .map(|s| s.step.t)
        .filter(|t| t.is_finite() && *t > 0.0)
        .unwrap_or(1.0);
    let (charts, legend) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(100));
    for (area, plot) in charts.split_evenly((2, 1)).iter().zip(&plots) {
        draw_error(area, plot, steps, end)?;
    }
    draw_segment_legend(&legend, segments)
}

/// Style of the tolerance lines.
fn tolerance_style() -> ShapeStyle {
    BLACK.mix(0.6).stroke_width(1)
}

/// The key of the error plots below them: the segments' colours and the tolerance line, in two
/// columns.
fn draw_segment_legend(
    area: &DrawingArea<BitMapBackend, Shift>,
    segments: &[&str],
) -> Result<(), PlotError> {
    let font = (FONT, 14).into_font().color(&BLACK);
    let entries = segments
        .iter()
        .enumerate()
        .map(|(i, name)| {
            (
                format!("{}  {name}", i + 1),
                SEGMENT_COLORS[i].stroke_width(3),
            )
        })
        .chain([("tolerance".to_owned(), tolerance_style())]);
    for (k, (text, style)) in entries.enumerate() {
        let (column, row) = (k as i32 / 4, k as i32 % 4);
        let (x, y) = (90 + column * 300, 10 + row * 22);
        area.draw(&PathElement::new([(x, y + 8), (x + 28, y + 8)], style))?;
        area.draw(&Text::new(text, (x + 36, y), font.clone()))?;
    }
    Ok(())
}

/// Smallest span of a log axis, as the ratio of its ends.
const MIN_RATIO: f64 = 10.0;

/// Largest span of a log axis, as the ratio of its ends: smaller errors are drawn at its floor.
const MAX_RATIO: f64 = 1e8;

/// The ends of a log axis holding the finite positive `values`.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if hi <= 0.0 {
        return (1e-3, 1.0);
    }
    let hi = hi * 2.0;
    let lo = (lo / 2.0).clamp(hi / MAX_RATIO, hi / MIN_RATIO);
    (lo, hi)
}

/// A log axis label: a power of ten as 10 with a superscript exponent, another value in
/// scientific notation.
fn log_label(v: &f64) -> String {
    let exponent = v.log10().round();
    if v.is_finite() && *v > 0.0 && (v / 10f64.powf(exponent) - 1.0).abs() < 1e-6 {
        format!("10{}", superscript(exponent as i32))
    } else {
        format!("{v:.0e}")
    }
}

/// `n` in superscript digits.
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits = n.unsigned_abs().to_string();
    let sign = (n < 0).then_some('⁻');
    sign.into_iter()
        .chain(digits.bytes().map(|d| DIGITS[usize::from(d - b'0')]))
        .collect()
}

/// One error against time, a line per segment, and the tolerance.
fn draw_error(
    area: &DrawingArea<BitMapBackend, Shift>,
    plot: &ErrorPlot,
    steps: &[TaskStep],
    end: f64,
) -> Result<(), PlotError> {
    let values = steps.iter().map(plot.value).chain([plot.tolerance]);
    let (lo, hi) = log_range(values);
    let mut chart = ChartBuilder::on(area)
        .caption(plot.caption, (FONT, 18))
        .margin(12)
        .margin_right(30)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..end, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("simulated time (s)")
        .y_desc(plot.axis)
        .y_label_formatter(&log_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;
    for (segment, color) in SEGMENT_COLORS.iter().enumerate() {
        let points = steps
            .iter()
            .filter(|s| s.segment == segment)
            .map(|s| (s.step.t, (plot.value)(s)))
            .filter(|(t, v)| t.is_finite() && v.is_finite())
            .map(|(t, v)| (t, v.clamp(lo, hi)));
        chart.draw_series(LineSeries::new(points, color.stroke_width(2)))?;
    }
    let tolerance = plot.tolerance.clamp(lo, hi);
    chart.draw_series(LineSeries::new(
        [(0.0, tolerance), (end, tolerance)],
        tolerance_style(),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use ur5_core::control::Method;
    use ur5_core::task::MovePlace;

    use super::*;
    use crate::fixtures::{MovePlaceRun, default_run, trace_run};

    /// A run that spends the first segment's step budget.
    fn stopped_run() -> MovePlaceRun {
        let mut task = MovePlace::new(Method::ResolvedRate);
        // A fixed goal: its step budget is `max_steps` alone (a path's adds the path's ticks).
        task.free_motion = ur5_core::task::FreeMotion::Direct;
        task.settings.max_steps = 50;
        MovePlaceRun::run(task)
    }

    #[test]
    fn base_outlines_are_seen_across_their_flattest_axis() {
        let points = |spread: [f64; 3]| -> Vec<Vector3<f64>> {
            vec![
                Vector3::zeros(),
                Vector3::from(spread),
                Vector3::from(spread) * 0.5,
            ]
        };
        assert_eq!(facing_plane(&points([0.1, 0.2, 0.001])), Plane::Xy);
        assert_eq!(facing_plane(&points([0.001, 0.2, 0.1])), Plane::Yz);
        assert_eq!(facing_plane(&points([0.1, 0.001, 0.2])), Plane::Xz);
        assert_eq!(facing_plane(&points([0.1, 0.1, 0.1])), Plane::Xz);
    }

    fn decode(png: &[u8]) -> image::RgbImage {
        image::load_from_memory_with_format(png, image::ImageFormat::Png)
            .expect("a PNG")
            .to_rgb8()
    }

    #[test]
    fn the_figure_is_a_png_of_its_size_with_something_drawn() {
        let run = default_run();
        let png = write_plot_to(Vec::new(), &run.log(), &run.steps, &run.reports).expect("drawn");
        let image = decode(&png);
        assert_eq!(image.dimensions(), PLOT_SIZE);
        // The moments' colours are on it.
        for (name, color, _, _) in MOMENTS {
            assert!(
                image.pixels().any(|p| p.0 == [color.0, color.1, color.2]),
                "{name} is not drawn"
            );
        }
        // Twice the same run, the same figure.
        let again = write_plot_to(
            Cursor::new(Vec::new()),
            &run.log(),
            &run.steps,
            &run.reports,
        )
        .expect("drawn");
        assert_eq!(again.into_inner(), png);
    }

    #[test]
    fn the_six_moments_of_a_converged_run() {
        let run = default_run();
        let view = run.log().view(&run.reports);
        let moments = moments(&view, &MOMENTS, &run.steps);
        let names: Vec<&str> = moments.iter().map(|m| m.name).collect();
        assert_eq!(
            names,
            [
                "home",
                "above start",
                "at start",
                "above target",
                "at target",
                "home again"
            ]
        );
        assert_eq!(moments[0].q, run.plan.home);
        // At start the gripper is at the start goal, within the run's tolerances.
        let at_start = arm_points(&view, &moments[2].q);
        let goal = run.plan.gripper_goals[1].translation.vector;
        assert!((at_start[7] - goal).norm() < 1e-3);
        assert_eq!(at_start.len(), 8);
        assert_eq!(at_start[0], Vector3::zeros());
        let title = title(&view, &run.steps, "");
        assert!(title.starts_with("ur5 move-place, method rr: "), "{title}");
        assert!(title.ends_with("every segment converged"));
    }

    #[test]
    fn a_stopped_run_shows_home_and_where_it_stopped() {
        let run = stopped_run();
        let view = run.log().view(&run.reports);
        let moments = moments(&view, &MOMENTS, &run.steps);
        let names: Vec<&str> = moments.iter().map(|m| m.name).collect();
        assert_eq!(names, ["home", "where it stopped"]);
        let last = run.steps.last().expect("steps");
        assert_eq!(moments[1].q, last.step.q);
        let title = title(&view, &run.steps, "");
        assert!(
            title.ends_with("segment 1 (home -> above start) step budget spent"),
            "{title}"
        );
        let png = write_plot_to(Vec::new(), &run.log(), &run.steps, &run.reports).expect("drawn");
        assert_eq!(decode(&png).dimensions(), PLOT_SIZE);
    }

    #[test]
    fn steps_that_are_not_numbers_are_drawn_without_them() {
        let run = default_run();
        let mut steps = run.steps[..200].to_vec();
        for s in &mut steps[50..60] {
            s.step.t = f64::NAN;
            s.step.d_r3 = f64::INFINITY;
            s.step.q[1] = f64::NAN;
        }
        steps.last_mut().expect("steps").step.t = f64::NAN;
        let png = write_plot_to(Vec::new(), &run.log(), &steps, &run.reports[..1]).expect("drawn");
        assert_eq!(decode(&png).dimensions(), PLOT_SIZE);
        // No steps at all: home and the goals only.
        let png = write_plot_to(Vec::new(), &run.log(), &[], &[]).expect("drawn");
        assert_eq!(decode(&png).dimensions(), PLOT_SIZE);
    }

    #[test]
    fn the_path_is_thinned_and_ends_at_the_last_step() {
        // Slow vertical lines: more steps than the path keeps.
        let run = MovePlaceRun::run(MovePlace {
            line_speed: 0.01,
            ..MovePlace::new(Method::ResolvedRate)
        });
        assert!(run.steps.len() > PATH_POINTS);
        let robot = Robot::ur5();
        let path = gripper_path(&robot, &run.steps);
        assert!(path.len() <= PATH_POINTS + 1 && path.len() > PATH_POINTS / 2);
        let last = robot.tool_pose(&run.steps.last().expect("steps").step.pose);
        assert_eq!(path.last(), Some(&last.translation.vector));
        assert_eq!(gripper_path(&robot, &run.steps[..3]).len(), 3);
        assert!(gripper_path(&robot, &[]).is_empty());
    }

    #[test]
    fn log_axes_span_the_values_within_bounds() {
        assert_eq!(log_range(std::iter::empty()), (1e-3, 1.0));
        assert_eq!(log_range([0.0, -1.0, f64::NAN].into_iter()), (1e-3, 1.0));
        let (lo, hi) = log_range([1e-20, 0.5, 2.0, f64::INFINITY].into_iter());
        assert_eq!(hi, 4.0);
        assert!((lo - 4.0 / MAX_RATIO).abs() < 1e-15);
        let (lo, hi) = log_range([1.0, 1.0].into_iter());
        assert!((hi / lo - MIN_RATIO).abs() < 1e-9);
    }

    #[test]
    fn log_labels_are_powers_of_ten() {
        assert_eq!(log_label(&1e-3), "10⁻³");
        assert_eq!(log_label(&1.0), "10⁰");
        assert_eq!(log_label(&100.0), "10²");
        assert_eq!(log_label(&1e12), "10¹²");
        assert_eq!(log_label(&2e-3), "2e-3");
        assert_eq!(log_label(&0.0), "0e0");
        assert_eq!(tick(&-1e-9), "0.00");
        assert_eq!(tick(&-0.25), "-0.25");
    }

    #[test]
    fn the_view_is_a_cube_with_the_floor() {
        let [y, z, x] = cube(&[Vector3::new(0.3, -0.45, 0.05), Vector3::new(-0.3, 0.0, 0.6)]);
        for r in [&x, &y, &z] {
            assert!((r.end - r.start - 0.66).abs() < 1e-12, "{r:?}");
        }
        assert_eq!(z.start, 0.0);
        assert!((x.start + x.end).abs() < 1e-12);
        let [y, ..] = cube(&[Vector3::new(f64::NAN, 0.0, 0.0)]);
        assert!((y.end - y.start - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_written_file_is_the_figure_and_a_failed_write_leaves_nothing() {
        let run = default_run();
        let (log, steps, reports) = (run.log(), &run.steps[..300], &run.reports[..1]);
        let dir = tempfile::tempdir().expect("a directory");
        let path = dir.path().join("run.png");
        write_plot(&path, &log, steps, reports).expect("written");
        let expected = write_plot_to(Vec::new(), &log, steps, reports).expect("drawn");
        assert_eq!(std::fs::read(&path).expect("read"), expected);
        let names = |d: &Path| std::fs::read_dir(d).expect("listed").count();
        assert_eq!(names(dir.path()), 1);
        // A directory that does not exist.
        let missing = dir.path().join("missing").join("run.png");
        let e = write_plot(&missing, &log, steps, reports);
        assert!(matches!(e, Err(PlotError::Io(_))), "{e:?}");
        // Over a directory: the rename fails, the directory stays as it was.
        let taken = dir.path().join("taken.png");
        std::fs::create_dir(&taken).expect("a directory");
        let e = write_plot(&taken, &log, steps, reports);
        assert!(matches!(e, Err(PlotError::Io(_))), "{e:?}");
        assert!(taken.is_dir() && names(&taken) == 0);
        assert_eq!(names(dir.path()), 2);
        // A path that names no file.
        let e = write_plot(Path::new("/"), &log, steps, reports);
        assert!(matches!(e, Err(PlotError::Path(_))), "{e:?}");
    }

    #[test]
    fn the_trace_figure_shows_the_plane_and_the_arm() {
        let run = trace_run();
        let (log, steps, report) = (run.log(), &run.steps, &run.report);
        let png = write_trace_plot_to(Vec::new(), &log, steps, report).expect("drawn");
        let image = decode(&png);
        assert_eq!(image.dimensions(), PLOT_SIZE);
        for (name, color, _, _) in TRACE_MOMENTS {
            assert!(
                image.pixels().any(|p| p.0 == [color.0, color.1, color.2]),
                "{name} is not drawn"
            );
        }
        for (name, color) in [("outline", DESIRED_COLOR), ("tip", TIP_COLOR)] {
            // Both in the plane, left of the 3D view.
            assert!(
                image
                    .enumerate_pixels()
                    .any(|(x, _, p)| x < 700 && p.0 == [color.0, color.1, color.2]),
                "the {name} is not in the plane"
            );
        }
        let again = write_trace_plot_to(Vec::new(), &log, steps, report).expect("drawn");
        assert_eq!(again, png);
        let view = log.view(report);
        let names: Vec<&str> = moments(&view, &TRACE_MOMENTS, steps)
            .iter()
            .map(|m| m.name)
            .collect();
        assert_eq!(names, ["home", "first point", "mid-outline", "last point"]);
        let title = title(&view, steps, "");
        assert!(title.starts_with("ur5 trace, method ik: "), "{title}");
        assert!(title.ends_with("every segment converged"), "{title}");
    }

    #[test]
    fn a_stopped_trace_is_drawn_up_to_where_it_stopped() {
        let run = trace_run();
        let stop = run
            .steps
            .iter()
            .position(|s| s.segment == OUTLINE_SEGMENT)
            .expect("outline steps")
            + 10;
        let report = TraceReport {
            segments: run.report.segments[..2].to_vec(),
            converged: false,
            ..run.report.clone()
        };
        let log = run.log();
        let steps = &run.steps[..stop];
        let view = log.view(&report);
        let names: Vec<&str> = moments(&view, &TRACE_MOMENTS, steps)
            .iter()
            .map(|m| m.name)
            .collect();
        assert_eq!(names, ["home", "first point"]);
        let png = write_trace_plot_to(Vec::new(), &log, steps, &report).expect("drawn");
        assert_eq!(decode(&png).dimensions(), PLOT_SIZE);
        let png = write_trace_plot_to(Vec::new(), &log, &[], &report).expect("drawn");
        assert_eq!(decode(&png).dimensions(), PLOT_SIZE);
    }

    #[test]
    fn the_plane_has_equal_scales() {
        let (u, v) = equal_aspect(&[(-100.0, 0.0), (100.0, 300.0)], (600, 800));
        let (du, dv) = (u.end - u.start, v.end - v.start);
        assert!((du / 600.0 - dv / 800.0).abs() < 1e-12);
        assert!(dv >= 300.0 && u.start <= -100.0 && u.end >= 100.0);
        assert!(((u.start + u.end) / 2.0).abs() < 1e-12);
        // Nothing finite: a small square about the origin.
        let (u, v) = equal_aspect(&[(f64::NAN, 1.0)], (100, 100));
        assert!(u.end > u.start && (u.end - u.start - (v.end - v.start)).abs() < 1e-12);
        assert_eq!(axis_name(&Vector3::z()), "z");
        assert_eq!(axis_name(&-Vector3::y()), "y");
    }

    #[test]
    fn coincident_goals_share_a_label() {
        let at = |x: f64| Pose::from_parts(Vector3::new(x, 0.0, 0.0).into(), Default::default());
        let labels = goal_labels(&[("a", at(0.0)), ("b", at(0.1)), ("c", at(0.0002))]);
        let names: Vec<&str> = labels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a = c", "b"]);
    }

    #[test]
    fn a_trace_figure_is_written_whole_or_not_at_all() {
        let run = trace_run();
        let (log, steps, report) = (run.log(), &run.steps[..500], &run.report);
        let dir = tempfile::tempdir().expect("a directory");
        let path = dir.path().join("trace.png");
        write_trace_plot(&path, &log, steps, report).expect("written");
        let expected = write_trace_plot_to(Vec::new(), &log, steps, report).expect("drawn");
        assert_eq!(std::fs::read(&path).expect("read"), expected);
        let missing = dir.path().join("missing").join("trace.png");
        let e = write_trace_plot(&missing, &log, steps, report);
        assert!(matches!(e, Err(PlotError::Io(_))), "{e:?}");
        let e = write_trace_plot(Path::new("/"), &log, steps, report);
        assert!(matches!(e, Err(PlotError::Path(_))), "{e:?}");
        assert_eq!(std::fs::read_dir(dir.path()).expect("listed").count(), 1);
    }
}
