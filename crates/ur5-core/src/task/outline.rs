//! Outlines to trace: polylines drawn in a plane (or given in the base frame), the built-in
//! Christmas tree, and the CSV form they are read from and written to; the CSV form of a
//! reference to trace (timed tool poses).

use nalgebra::Vector3;

use crate::control::Trajectory;
use crate::{Error, Result};

/// A plane of the base frame to draw in: the drawing's x and y axes and the plane's normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Plane {
    /// Vertical, facing along base y: drawing x = base x, drawing y = base z.
    #[default]
    Xz,
    /// Vertical, facing along base x: drawing x = base y, drawing y = base z.
    Yz,
    /// Horizontal (the table): drawing x = base x, drawing y = base y.
    Xy,
}

impl Plane {
    /// The base-frame directions of the drawing's x and y axes and the plane's normal.
    pub fn axes(&self) -> [Vector3<f64>; 3] {
        match self {
            Self::Xz => [Vector3::x(), Vector3::z(), Vector3::y()],
            Self::Yz => [Vector3::y(), Vector3::z(), Vector3::x()],
            Self::Xy => [Vector3::x(), Vector3::y(), Vector3::z()],
        }
    }
}

impl crate::Choice for Plane {
    const WHAT: &'static str = "plane";
    const ALL: &'static [Self] = &[Self::Xz, Self::Yz, Self::Xy];

    fn name(self) -> &'static str {
        match self {
            Self::Xz => "xz",
            Self::Yz => "yz",
            Self::Xy => "xy",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Xz => "vertical, facing along base y",
            Self::Yz => "vertical, facing along base x",
            Self::Xy => "horizontal",
        }
    }
}
crate::choice::choice_words!(Plane);

/// An outline: at least two finite points, either in a drawing plane (x, y in metres, placed
/// in the base frame by [`Outline::place`]) or already in the base frame (x, y, z).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Outline {
    points: Vec<Vector3<f64>>,
    planar: bool,
}

/// The most points an outline may have: 100,000 (a tree has 25; at the default 2 mm check
/// spacing a million points would take minutes to plan).
pub const MAX_OUTLINE_POINTS: usize = 100_000;

/// The largest CSV text of an outline (bytes): 8 MiB, room for [`MAX_OUTLINE_POINTS`] points of
/// full-precision coordinates with comments. Readers of files stop reading beyond it.
pub const MAX_OUTLINE_BYTES: usize = 8 << 20;

impl Outline {
    /// An outline in a drawing plane from its (x, y) points.
    pub fn planar(points: &[[f64; 2]]) -> Result<Self> {
        Self::checked(
            points
                .iter()
                .map(|p| Vector3::new(p[0], p[1], 0.0))
                .collect(),
            true,
        )
    }

    /// An outline of base-frame points.
    pub fn spatial(points: &[[f64; 3]]) -> Result<Self> {
        Self::checked(points.iter().map(|&p| Vector3::from(p)).collect(), false)
    }

    fn checked(points: Vec<Vector3<f64>>, planar: bool) -> Result<Self> {
        if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(Error::Outline {
                line: None,
                problem: format!("point {} is not finite", i + 1),
            });
        }
        if points.len() < 2 {
            return Err(Error::Outline {
                line: None,
                problem: format!("{} point(s), an outline needs at least two", points.len()),
            });
        }
        if points.len() > MAX_OUTLINE_POINTS {
            return Err(too_many_points(points.len()));
        }
        Ok(Self { points, planar })
    }

    /// Reads an outline from CSV text: one point per line, `x,y` in the drawing plane or
    /// `x,y,z` in the base frame (metres), every line the same kind; `#` starts a comment and
    /// blank lines are skipped; a UTF-8 byte-order mark at the start is skipped too. Errors name
    /// the 1-based line; a text over [`MAX_OUTLINE_BYTES`] or with more than
    /// [`MAX_OUTLINE_POINTS`] points is refused.
    pub fn from_csv_str(text: &str) -> Result<Self> {
        let rows = csv_rows(text, CsvForm::Outline)?;
        let mut points = Vec::with_capacity(rows.len());
        for (line, values) in &rows {
            let bad = |problem: String| Error::Outline {
                line: Some(*line),
                problem,
            };
            if !matches!(values.len(), 2 | 3) {
                return Err(bad(format!(
                    "{} values, a point is x,y or x,y,z",
                    values.len()
                )));
            }
            if values.len() != rows[0].1.len() {
                return Err(bad(format!(
                    "{} values after lines of {}: mixed 2D and 3D points",
                    values.len(),
                    rows[0].1.len()
                )));
            }
            points.push(Vector3::new(
                values[0],
                values[1],
                *values.get(2).unwrap_or(&0.0),
            ));
        }
        Self::checked(points, rows[0].1.len() == 2)
    }

    /// The CSV form read by [`from_csv_str`](Self::from_csv_str), with 17 significant digits
    /// (it reads back exactly).
    pub fn to_csv(&self) -> String {
        self.points
            .iter()
            .map(|p| {
                if self.planar {
                    format!("{:e},{:e}\n", p.x, p.y)
                } else {
                    format!("{:e},{:e},{:e}\n", p.x, p.y, p.z)
                }
            })
            .collect()
    }

    /// The points; planar ones have z = 0.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Whether the points are in a drawing plane (x, y) rather than the base frame.
    pub fn is_planar(&self) -> bool {
        self.planar
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points (never, for a checked outline).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points in the base frame: a planar point (x, y) goes to origin + scale·(x·u + y·v)
    /// with u, v the plane's drawing axes ([`Plane::axes`]); base-frame points are kept as
    /// they are.
    pub fn place(&self, plane: Plane, origin: &Vector3<f64>, scale: f64) -> Vec<Vector3<f64>> {
        if !self.planar {
            return self.points.clone();
        }
        let [u, v, _] = plane.axes();
        self.points
            .iter()
            .map(|p| origin + (u * p.x + v * p.y) * scale)
            .collect()
    }
}

/// What a CSV text is read as: an outline's points, or a reference's timed poses (whose pose
/// may be written `p[…]`, as the teach pendant shows it).
#[derive(Clone, Copy, PartialEq)]
enum CsvForm {
    Outline,
    Reference,
}

impl CsvForm {
    /// The error at `line` (of the whole text if `None`).
    fn error(self, line: Option<usize>, problem: String) -> Error {
        match self {
            Self::Outline => Error::Outline { line, problem },
            Self::Reference => Error::Reference { line, problem },
        }
    }

    /// What a line holds.
    fn items(self) -> &'static str {
        match self {
            Self::Outline => "points",
            Self::Reference => "samples",
        }
    }
}

/// The fields of a line, trimmed; of a reference, `t, p[x, …, rz]` is taken as
/// `t, x, …, rz` (`p[` only opening the second field, `]` only closing the last).
fn fields(line: &str, form: CsvForm) -> std::result::Result<Vec<&str>, String> {
    let mut fields: Vec<&str> = line.split(',').map(str::trim).collect();
    let last = fields.len() - 1;
    if form == CsvForm::Reference
        && last >= 1
        && let Some(first) = fields[1].strip_prefix("p[")
    {
        fields[1] = first.trim_start();
        let Some(end) = fields[last].strip_suffix(']') else {
            return Err("`p[` without the `]` that closes the last field".into());
        };
        fields[last] = end.trim_end();
    }
    Ok(fields)
}

/// The numbers of every line of CSV text that has any, with its 1-based line: `#` starts a
/// comment, blank lines are skipped, so is a UTF-8 byte-order mark at the start. Refused: a
/// text over [`MAX_OUTLINE_BYTES`], more than [`MAX_OUTLINE_POINTS`] lines of numbers, none, or
/// a field that is not a finite number.
fn csv_rows(text: &str, form: CsvForm) -> Result<Vec<(usize, Vec<f64>)>> {
    if text.len() > MAX_OUTLINE_BYTES {
        return Err(form.error(
            None,
            format!(
                "the text is over {} MiB, the largest accepted",
                MAX_OUTLINE_BYTES >> 20
            ),
        ));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if rows.len() == MAX_OUTLINE_POINTS {
            return Err(form.error(None, too_many(MAX_OUTLINE_POINTS + 1, form.items())));
        }
        let values = fields(line, form)
            .and_then(|fields| fields.into_iter().map(parse_coordinate).collect())
            .map_err(|problem| form.error(Some(n + 1), problem))?;
        rows.push((n + 1, values));
    }
    if rows.is_empty() {
        return Err(form.error(
            None,
            format!("no {} (empty, or only comments)", form.items()),
        ));
    }
    Ok(rows)
}

/// Reads a reference to trace ([`Trace::following`](super::Trace::following)) from CSV text:
/// one sample per line, `t, x, y, z, rx, ry, rz` — the time (s, from the start of the run,
/// strictly increasing) and the tool's pose in base as the teach pendant shows it (metres and
/// a rotation vector in radians, [`crate::se3::from_ur_pose`]); `t, p[x, y, z, rx, ry, rz]`,
/// pasted from the pendant, is read the same. Comments, blank lines, the byte-order mark and the
/// limits are those of [`Outline::from_csv_str`]; errors ([`Error::Reference`]) name the
/// 1-based line.
///
/// ```
/// use ur5_core::task::trajectory_from_csv_str;
/// let text = "# t, pose\n0, p[0.3, -0.4, 0.3, 0, 3.1416, 0]\n2.5, 0.3, -0.35, 0.3, 0, 3.1416, 0\n";
/// let reference = trajectory_from_csv_str(text).unwrap();
/// assert_eq!(reference.times(), [0.0, 2.5]);
/// ```
pub fn trajectory_from_csv_str(text: &str) -> Result<Trajectory> {
    let rows = csv_rows(text, CsvForm::Reference)?;
    let mut times = Vec::with_capacity(rows.len());
    let mut poses = Vec::with_capacity(rows.len());
    for (line, values) in &rows {
        let bad = |problem: String| CsvForm::Reference.error(Some(*line), problem);
        let [t, x, y, z, rx, ry, rz] = values[..] else {
            return Err(bad(format!(
                "{} values, a sample is t, x, y, z, rx, ry, rz",
                values.len()
            )));
        };
        if let Some(&before) = times.last()
            && t <= before
        {
            return Err(bad(format!(
                "time {t} after {before}: the times must increase"
            )));
        }
        if t < 0.0 {
            return Err(bad(format!("time {t}: at least 0")));
        }
        if !(rx * rx + ry * ry + rz * rz).is_finite() {
            return Err(bad("the rotation vector's length is not finite".into()));
        }
        times.push(t);
        poses.push(crate::se3::from_ur_pose(&[x, y, z, rx, ry, rz]));
    }
    Trajectory::new(times, poses)
}

/// One CSV field as a finite number, or what is wrong with it.
fn parse_coordinate(field: &str) -> std::result::Result<f64, String> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(x) => Err(format!("`{field}` is {x}, coordinates must be finite")),
        Err(_) => Err(format!("`{field}` is not a number")),
    }
}

/// The built-in Christmas tree, a closed polygon of 25 corners in the drawing plane (metres,
/// x to the right, y up, the trunk's foot centred on the origin): a trunk 4 cm wide and tall,
/// three tiers of branches, and a five-pointed star on top, 0.305 m high in all.
pub fn tree() -> Outline {
    // The star: centre (0, 0.275), outer radius 0.03, inner 0.012, outer points at 90° + k·72°.
    let star = |k: i32| {
        let angle = (270.0 + 36.0 * f64::from(k)).to_radians();
        let r = if k % 2 == 0 { 0.012 } else { 0.03 };
        [r * angle.cos(), 0.275 + r * angle.sin()]
    };
    let right = [
        [0.02, 0.0],
        [0.02, 0.04],
        [0.10, 0.04],
        [0.05, 0.11],
        [0.08, 0.11],
        [0.035, 0.18],
        [0.06, 0.18],
    ];
    let mut points = vec![[-0.02, 0.0]];
    points.extend(right);
    // From the apex (the star's lowest inner corner) once round the star and back to it.
    points.extend((0..=10).map(star));
    // Down the left side, mirrored; the polygon closes back to the first corner.
    points.extend(right.iter().rev().take(6).map(|p| [-p[0], p[1]]));
    Outline {
        points: points
            .iter()
            .map(|p| Vector3::new(p[0], p[1], 0.0))
            .collect(),
        planar: true,
    }
}

/// The error of an outline with `count` points, over [`MAX_OUTLINE_POINTS`].
fn too_many_points(count: usize) -> Error {
    Error::Outline {
        line: None,
        problem: too_many(count, "points"),
    }
}

/// That `count` `items` (or more) are too many.
fn too_many(count: usize, items: &str) -> String {
    format!("{count} {items} or more, at most {MAX_OUTLINE_POINTS} are accepted")
}
