//! The 3D scene of the log in Foxglove's types: the transforms of the arm's chain (`/tf`), the
//! arm drawn with primitives (`/scene/arm`), the gripper's path (`/scene/path`) and the goal
//! poses (`/targets`). The messages sent at every tick are kept and updated in place.

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{
    Color, CylinderPrimitive, Duration, FrameTransform, FrameTransforms, LinePrimitive, Point3,
    Pose as PoseMsg, PosesInFrame, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive,
    Vector3 as Vec3,
};
use ur5_core::Pose;
use ur5_core::frames::base_in_base_link;
use ur5_core::nalgebra::{UnitQuaternion, Vector3};

use super::{LINKS, PATH_MAX_POINTS, PATH_SPACING, timestamp};

/// The transforms of `/tf`: at t = 0 the whole tree, `base_link` → `base`, `base` → the links
/// (DH frames, each in its parent), `tool0`, `gripper` and the goal frames; then at each tick the
/// links, the only transforms that move (Foxglove keeps a transform until it is replaced).
pub(super) struct Tf(FrameTransforms);

impl Tf {
    pub(super) fn new() -> Self {
        let mut parent = "base";
        let transforms = LINKS
            .iter()
            .map(|&link| {
                let t = FrameTransform {
                    parent_frame_id: parent.to_owned(),
                    child_frame_id: link.to_owned(),
                    ..FrameTransform::default()
                };
                parent = link;
                t
            })
            .collect();
        Self(FrameTransforms { transforms })
    }

    /// The links at DH `frames` and log time `ns`.
    pub(super) fn update(&mut self, frames: &[Pose; 6], ns: u64) -> &FrameTransforms {
        let mut parent = Pose::identity();
        for (t, frame) in self.0.transforms.iter_mut().zip(frames) {
            set(t, ns, &(parent.inverse() * frame));
            parent = *frame;
        }
        &self.0
    }

    /// The whole tree at t = 0, the arm at DH `frames` and its `tool` (in tool0), with the goal
    /// frames.
    pub(super) fn at_start(
        &mut self,
        frames: &[Pose; 6],
        tool: &Pose,
        goals: &[(&'static str, Pose)],
    ) -> FrameTransforms {
        let fixed = [
            ("base_link", "base", base_in_base_link()),
            ("wrist_3_link", "tool0", Pose::identity()),
            ("tool0", "gripper", *tool),
        ];
        let goals = goals.iter().map(|&(name, goal)| ("base", name, goal));
        let mut tree = self.update(frames, 0).clone();
        for (parent, child, pose) in fixed.into_iter().chain(goals) {
            let mut t = FrameTransform {
                parent_frame_id: parent.to_owned(),
                child_frame_id: child.to_owned(),
                ..FrameTransform::default()
            };
            set(&mut t, 0, &pose);
            tree.transforms.push(t);
        }
        tree
    }
}

/// Sets `t` to the pose `local` of its child in its parent at log time `ns`.
fn set(t: &mut FrameTransform, ns: u64, local: &Pose) {
    t.timestamp = Some(timestamp(ns));
    t.translation = Some(vec3(&local.translation.vector));
    t.rotation = Some(quaternion(&UnitQuaternion::from_rotation_matrix(
        &local.rotation,
    )));
}

/// Colours of the drawing.
const LINK_COLOR: Color = rgba(0.55, 0.65, 0.75, 1.0);
const JOINT_COLOR: Color = rgba(0.2, 0.25, 0.3, 1.0);
const TIP_COLOR: Color = rgba(1.0, 0.55, 0.0, 1.0);
const PATH_COLOR: Color = rgba(1.0, 0.55, 0.0, 1.0);
const DESIRED_COLOR: Color = rgba(0.1, 0.45, 0.85, 0.8);

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// An empty entity in `base`, shown until it is replaced (lifetime zero).
fn entity(id: &str, frame_locked: bool) -> SceneEntity {
    SceneEntity {
        frame_id: "base".to_owned(),
        id: id.to_owned(),
        lifetime: Some(Duration::new(0, 0)),
        frame_locked,
        ..SceneEntity::default()
    }
}

/// The arm drawing, one entity replaced at each update, and the arm's tool in tool0.
pub(super) struct Arm(SceneUpdate, Pose);

impl Arm {
    /// The drawing of an arm carrying `tool` (the tool centre point in tool0).
    pub(super) fn new(tool: Pose) -> Self {
        Self(
            SceneUpdate {
                deletions: Vec::new(),
                entities: vec![entity("arm", true)],
            },
            tool,
        )
    }

    /// The arm at DH `frames` and log time `ns`: a sphere at the base, at each DH frame's origin
    /// and at the gripper, and a cylinder between each consecutive pair, in `base`.
    pub(super) fn update(&mut self, frames: &[Pose; 6], ns: u64) -> &SceneUpdate {
        // Diameters of the segments from the base up to the gripper (m).
        const DIAMETERS: [f64; 7] = [0.10, 0.09, 0.075, 0.065, 0.06, 0.06, 0.035];
        let gripper = frames[5] * self.1;
        let mut points = [Vector3::zeros(); 8];
        for (p, f) in points[1..7].iter_mut().zip(frames) {
            *p = f.translation.vector;
        }
        points[7] = gripper.translation.vector;
        let e = &mut self.0.entities[0];
        e.timestamp = Some(timestamp(ns));
        e.cylinders.clear();
        for (i, pair) in points.windows(2).enumerate() {
            let (a, b) = (pair[0], pair[1]);
            let length = (b - a).norm();
            if length < 1e-9 {
                continue;
            }
            let axis = (b - a) / length;
            let rotation =
                UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                });
            let d = DIAMETERS[i.min(DIAMETERS.len() - 1)];
            e.cylinders.push(CylinderPrimitive {
                pose: Some(PoseMsg {
                    position: Some(vec3(&((a + b) / 2.0))),
                    orientation: Some(quaternion(&rotation)),
                }),
                size: Some(Vec3 {
                    x: d,
                    y: d,
                    z: length,
                }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(if i + 1 == DIAMETERS.len() {
                    TIP_COLOR
                } else {
                    LINK_COLOR
                }),
            });
        }
        e.spheres.clear();
        for (i, p) in points.iter().enumerate() {
            let last = i + 1 == points.len();
            let d = if last {
                0.04
            } else {
                1.2 * DIAMETERS[i.min(DIAMETERS.len() - 1)]
            };
            e.spheres.push(SpherePrimitive {
                pose: Some(PoseMsg {
                    position: Some(vec3(p)),
                    orientation: Some(quaternion(&UnitQuaternion::identity())),
                }),
                size: Some(Vec3 { x: d, y: d, z: d }),
                color: Some(if last { TIP_COLOR } else { JOINT_COLOR }),
            });
        }
        &self.0
    }
}

/// The gripper's path so far, thinned to at most [`PATH_MAX_POINTS`], and the desired paths,
/// as the line strips of one entity.
pub(super) struct GripperPath {
    points: Vec<Vector3<f64>>,
    /// The newest position when it is closer than [`PATH_SPACING`] to the last kept point.
    tail: Option<Vector3<f64>>,
    message: SceneUpdate,
}

impl GripperPath {
    /// An empty path, drawn with the `desired` paths after it.
    pub(super) fn new(desired: &[Vec<Vector3<f64>>]) -> Self {
        let mut e = entity("gripper_path", false);
        let line = |thickness, points: &[Vector3<f64>], color| LinePrimitive {
            r#type: LineType::LineStrip as i32,
            pose: Some(pose(&Pose::identity())),
            thickness,
            scale_invariant: false,
            points: points.iter().map(point).collect(),
            color: Some(color),
            colors: Vec::new(),
            indices: Vec::new(),
        };
        e.lines.push(line(0.004, &[], PATH_COLOR));
        e.lines
            .extend(desired.iter().map(|p| line(0.002, p, DESIRED_COLOR)));
        Self {
            points: Vec::new(),
            tail: None,
            message: SceneUpdate {
                deletions: Vec::new(),
                entities: vec![e],
            },
        }
    }

    /// Adds the gripper's position `p`.
    pub(super) fn add(&mut self, p: Vector3<f64>) {
        match self.points.last() {
            Some(last) if (p - last).norm() < PATH_SPACING => self.tail = Some(p),
            _ => {
                if self.points.len() >= PATH_MAX_POINTS {
                    // Keep every other point; the first stays.
                    let mut i = 0;
                    self.points.retain(|_| {
                        i += 1;
                        i % 2 == 1
                    });
                }
                self.points.push(p);
                self.tail = None;
            }
        }
    }

    /// The path so far, then each of the desired paths, at log time `ns`.
    pub(super) fn message(&mut self, ns: u64) -> &SceneUpdate {
        let e = &mut self.message.entities[0];
        e.timestamp = Some(timestamp(ns));
        let traced = &mut e.lines[0].points;
        traced.clear();
        traced.extend(self.points.iter().chain(self.tail.iter()).map(point));
        &self.message
    }

    /// The points the path holds (without the tail).
    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.points.len()
    }

    /// The first point of the path.
    #[cfg(test)]
    pub(super) fn first(&self) -> Option<&Vector3<f64>> {
        self.points.first()
    }
}

/// The goal gripper poses in `base`, in the order of the goal frames.
pub(super) fn targets(goals: &[(&'static str, Pose)]) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(timestamp(0)),
        frame_id: "base".to_owned(),
        poses: goals.iter().map(|(_, g)| pose(g)).collect(),
    }
}

fn vec3(v: &Vector3<f64>) -> Vec3 {
    Vec3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn point(v: &Vector3<f64>) -> Point3 {
    Point3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

/// A unit quaternion, w always set.
fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn pose(g: &Pose) -> PoseMsg {
    PoseMsg {
        position: Some(vec3(&g.translation.vector)),
        orientation: Some(quaternion(&UnitQuaternion::from_rotation_matrix(
            &g.rotation,
        ))),
    }
}
