//! Forward kinematics in SIMD lanes: four configurations at once, for checks that place
//! the same points (a robot's collision spheres) at many configurations.
//!
//! The model is reduced as [`crate::chain`] reduces the planning chain, but over the tree
//! of every link asked for: only movable joints remain, the fixed joints between them
//! composed into them once, each joint re-expressed to turn about (or slide along) the z
//! axis of its own frame, rotations as matrices. A link's frame is then its nearest movable
//! ancestor's frame times a constant transform.
//!
//! Lanes are [`wide::f64x4`]: IEEE double arithmetic in each lane (two SSE2 halves on a
//! baseline x86-64 target; no instruction set is chosen at run time), so a lane's result
//! does not depend on the machine or on the other lanes. Sines and cosines come from
//! `wide`'s polynomial, within 1 ulp of the scalar ones; the frames agree with
//! [`Robot::forward`]'s to rounding (tested to 1e-12 on every model; about 1e-15 m per
//! metre of reach).

use crate::Isometry;
use crate::model::{JointKind, Robot, drive};
use k::nalgebra as na;
use wide::f64x4;

/// A rotation that carries z onto the unit vector `axis`.
pub(crate) fn z_onto(axis: &na::Unit<na::Vector3<f64>>) -> na::Matrix3<f64> {
    na::Rotation3::rotation_between(&na::Vector3::z(), axis)
        .unwrap_or_else(|| {
            // axis = -z: half a turn about x.
            na::Rotation3::from_axis_angle(&na::Vector3::x_axis(), std::f64::consts::PI)
        })
        .into_inner()
}

/// Four rigid transforms, one per lane: a point `x` maps to `rotation * x + translation`
/// (`rotation[i][j]`: row `i`, column `j`). Units: metres. Each lane is IEEE double
/// arithmetic (no instruction set chosen at run time), so its result depends neither on
/// the machine nor on the other lanes.
#[derive(Clone, Copy, Debug)]
pub struct FrameLanes {
    /// Rotation rows, per lane.
    pub rotation: [[f64x4; 3]; 3],
    /// Translation, per lane.
    pub translation: [f64x4; 3],
}

impl FrameLanes {
    /// How many frames one holds (the lanes of an `f64x4`).
    pub const LANES: usize = 4;

    /// The identity in every lane.
    pub fn identity() -> FrameLanes {
        FrameLanes::splat(&na::Matrix3::identity(), &na::Vector3::zeros())
    }

    /// Lane `i`'s transform: its rotation and translation.
    pub fn lane(&self, i: usize) -> (na::Matrix3<f64>, na::Vector3<f64>) {
        let at = |x: f64x4| x.to_array()[i];
        (
            na::Matrix3::from_fn(|r, c| at(self.rotation[r][c])),
            na::Vector3::from_fn(|r, _| at(self.translation[r])),
        )
    }

    /// The same transform in every lane.
    pub fn splat(rotation: &na::Matrix3<f64>, translation: &na::Vector3<f64>) -> FrameLanes {
        FrameLanes {
            rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| f64x4::splat(rotation[(i, j)]))),
            translation: [0, 1, 2].map(|i| f64x4::splat(translation[i])),
        }
    }

    /// `self * (rotation, translation)`: the transform followed, inside, by a constant one.
    pub(crate) fn then(&mut self, rotation: &na::Matrix3<f64>, translation: &na::Vector3<f64>) {
        let splat = f64x4::splat;
        for i in 0..3 {
            let row = self.rotation[i];
            self.translation[i] += row[0] * splat(translation.x)
                + row[1] * splat(translation.y)
                + row[2] * splat(translation.z);
            for j in 0..3 {
                self.rotation[i][j] = row[0] * splat(rotation[(0, j)])
                    + row[1] * splat(rotation[(1, j)])
                    + row[2] * splat(rotation[(2, j)]);
            }
        }
    }

    /// `self * motion(value)`: a turn about the local z axis, or a slide along it.
    pub(crate) fn move_z(&mut self, prismatic: bool, value: f64x4) {
        if prismatic {
            for i in 0..3 {
                self.translation[i] += self.rotation[i][2] * value;
            }
        } else {
            let (sin, cos) = value.sin_cos();
            for row in self.rotation.iter_mut() {
                let (x, y) = (row[0], row[1]);
                row[0] = x * cos + y * sin;
                row[1] = y * cos - x * sin;
            }
        }
    }

    /// The point `p` (the same in every lane) mapped by each lane's transform.
    pub fn apply(&self, p: &[f64; 3]) -> [f64x4; 3] {
        let [x, y, z] = p.map(f64x4::splat);
        let (r, t) = (&self.rotation, &self.translation);
        [
            r[0][0] * x + r[0][1] * y + r[0][2] * z + t[0],
            r[1][0] * x + r[1][1] * y + r[1][2] * z + t[1],
            r[2][0] * x + r[2][1] * y + r[2][2] * z + t[2],
        ]
    }
}

/// One movable joint, reduced: its z frame is its parent's times the constant
/// `(rotation, translation)`, times its motion (a turn about z, or a slide along it) by
/// `value = multiplier * q[column] + offset` (`column` `None`: a constant `offset`).
#[derive(Clone, Debug)]
pub(crate) struct Step {
    pub(crate) rotation: na::Matrix3<f64>,
    pub(crate) translation: na::Vector3<f64>,
    pub(crate) prismatic: bool,
    pub(crate) column: Option<usize>,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
}

impl Step {
    /// Advances `frame`, its parent's z frame in each lane, to its own, with the values of
    /// active joint `c` in the lanes given by `column(c)`.
    pub(crate) fn advance(&self, frame: &mut FrameLanes, column: impl Fn(usize) -> f64x4) {
        frame.then(&self.rotation, &self.translation);
        let q = self.column.map_or(f64x4::splat(0.0), column);
        frame.move_z(
            self.prismatic,
            f64x4::splat(self.multiplier) * q + f64x4::splat(self.offset),
        );
    }
}

/// A constant transform `pending` that follows a movable joint's z frame, expressed in
/// that z frame: `back` is the joint's `C^T` (the z frame's rotation back to its child
/// link's axes); `None` where it follows the base, whose axes it already has.
pub(crate) fn after_z(
    back: Option<&na::Matrix3<f64>>,
    pending: &Isometry,
) -> (na::Matrix3<f64>, na::Vector3<f64>) {
    let (rotation, translation) = (
        pending.rotation.to_rotation_matrix().into_inner(),
        pending.translation.vector,
    );
    match back {
        Some(b) => (b * rotation, b * translation),
        None => (rotation, translation),
    }
}

/// Movable joint `j` of `robot`'s model reduced to a [`Step`], where `fixed` is the
/// constant transform from the previous z frame (whose `C^T` is `back`, see
/// [`after_z`]) to the joint's frame; and the joint's own `C^T`.
pub(crate) fn reduce(
    joints: &[crate::model::Joint],
    chain: &crate::model::Chain,
    held: &[f64],
    j: usize,
    back: Option<&na::Matrix3<f64>>,
    fixed: &Isometry,
) -> (Step, na::Matrix3<f64>) {
    let joint = &joints[j];
    let c = z_onto(&joint.axis);
    let mut rotation = fixed.rotation.to_rotation_matrix().into_inner() * c;
    let mut translation = fixed.translation.vector;
    if let Some(b) = back {
        rotation = b * rotation;
        translation = b * translation;
    }
    let (column, multiplier, offset) = drive(joints, chain, held, j);
    let step = Step {
        rotation,
        translation,
        prismatic: joint.kind == JointKind::Prismatic,
        column,
        multiplier,
        offset,
    };
    (step, c.transpose())
}

/// A movable joint of a tree: its step, the step of its nearest movable ancestor (`None`:
/// the base) and its index into [`Robot::joints`].
#[derive(Clone, Debug)]
struct TreeStep {
    parent: Option<usize>,
    joint: usize,
    step: Step,
}

/// Forward kinematics of a chosen set of links in lanes, four configurations at once (the
/// tree reduced to its movable joints, each turning about or sliding along its own z
/// axis, fixed joints composed into them; lanes as [`FrameLanes`] computes them):
/// each link's frame `T_base_link`, where the base is a given transform of the URDF's
/// root link (a robot's placement in the world, say). Built once by
/// [`Robot::link_kinematics`].
#[derive(Clone, Debug)]
pub struct LinkKinematics {
    base: FrameLanes,
    steps: Vec<TreeStep>,
    /// Per link asked for: its nearest movable ancestor step (`None`: the base) and its
    /// frame in that step's z frame.
    links: Vec<(Option<usize>, na::Matrix3<f64>, na::Vector3<f64>)>,
    dof: usize,
}

impl Robot {
    /// The lane kinematics of `links` (indices into [`Robot::links`]), with the root link
    /// at `base` (`T_base_root`).
    pub fn link_kinematics(&self, base: &Isometry, links: &[usize]) -> LinkKinematics {
        let joints = self.joints();
        let mut steps: Vec<TreeStep> = Vec::new();
        // Per joint already reduced: the step of its z frame (movable) or the step and
        // constant transform its child link hangs from (fixed).
        let mut reduced: Vec<Option<(Option<usize>, Isometry)>> = vec![None; joints.len()];
        // Per step, `C^T`: its z frame's rotation back to its child link's axes.
        let mut back: Vec<na::Matrix3<f64>> = Vec::new();
        let mut out = Vec::new();
        for &link in links {
            // Where the link hangs: a step (its z frame) and the link's frame in it.
            let mut at: (Option<usize>, Isometry) = (None, Isometry::identity());
            for j in self.joints_to_link(link) {
                if let Some(known) = &reduced[j] {
                    at = *known;
                    continue;
                }
                let joint = &joints[j];
                let (parent, pending) = &at;
                if !joint.kind.is_movable() {
                    at = (*parent, pending * joint.origin);
                    reduced[j] = Some(at);
                    continue;
                }
                let fixed = pending * joint.origin;
                let (step, c_t) = reduce(
                    joints,
                    &self.chain,
                    &self.held,
                    j,
                    parent.map(|p| &back[p]),
                    &fixed,
                );
                steps.push(TreeStep {
                    parent: *parent,
                    joint: j,
                    step,
                });
                back.push(c_t);
                at = (Some(steps.len() - 1), Isometry::identity());
                reduced[j] = Some(at);
            }
            let (step, pending) = at;
            let (rotation, translation) = after_z(step.map(|s| &back[s]), &pending);
            out.push((step, rotation, translation));
        }
        LinkKinematics {
            base: FrameLanes::splat(
                base.rotation.to_rotation_matrix().matrix(),
                &base.translation.vector,
            ),
            steps,
            links: out,
            dof: self.dof(),
        }
    }
}

/// A movable joint on the path to a placed link (see [`LinkKinematics::path`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathStep {
    /// Its index among the kinematics' steps: [`LinkKinematics::place`] leaves its z
    /// frame there (origin on the joint's axis, z along it).
    pub step: usize,
    /// Its index into [`Robot::joints`].
    pub joint: usize,
    /// True when an active joint drives it (itself, or as a mimic joint); false for a
    /// joint held still.
    pub driven: bool,
    /// True for a prismatic joint.
    pub prismatic: bool,
}

impl LinkKinematics {
    /// The movable joints from the root down to the `position`-th placed link, root first.
    pub fn path(&self, position: usize) -> Vec<PathStep> {
        let mut path = Vec::new();
        let mut at = self.links[position].0;
        while let Some(i) = at {
            let s = &self.steps[i];
            path.push(PathStep {
                step: i,
                joint: s.joint,
                driven: s.step.column.is_some(),
                prismatic: s.step.prismatic,
            });
            at = s.parent;
        }
        path.reverse();
        path
    }

    /// How many links it places.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// The robot's active joints: the length of each configuration [`LinkKinematics::place`]
    /// takes.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The frames `T_base_link` of the links asked for (in their order) into `out`, lane
    /// `i` at the configuration `qs[i]` (one value per active joint of the robot). `steps`
    /// is its scratch space (any vector; it keeps the frame of every movable joint).
    ///
    /// # Panics
    /// When a configuration's length is not the robot's [`Robot::dof`], or `out` does not
    /// hold one entry per link.
    pub fn place(&self, qs: [&[f64]; 4], steps: &mut Vec<FrameLanes>, out: &mut [FrameLanes]) {
        assert_eq!(out.len(), self.links.len(), "one frame per link");
        self.place_steps(qs, steps);
        for (frame, (step, rotation, translation)) in out.iter_mut().zip(&self.links) {
            *frame = step.map_or(self.base, |s| steps[s]);
            frame.then(rotation, translation);
        }
    }

    /// The first half of [`LinkKinematics::place`]: the z frame `T_base_z` of every
    /// movable joint into `steps`, lane `i` at `qs[i]`. A point fixed in a placed link is
    /// then mapped by its step's frame from where [`LinkKinematics::in_step`] puts it, one
    /// transform fewer per link.
    ///
    /// # Panics
    /// When a configuration's length is not the robot's [`Robot::dof`].
    pub fn place_steps(&self, qs: [&[f64]; 4], steps: &mut Vec<FrameLanes>) {
        assert!(
            qs.iter().all(|q| q.len() == self.dof),
            "joint vector length"
        );
        steps.resize(self.steps.len(), self.base);
        for (i, s) in self.steps.iter().enumerate() {
            let mut frame = s.parent.map_or(self.base, |p| steps[p]);
            s.step.advance(&mut frame, |c| f64x4::new(qs.map(|q| q[c])));
            steps[i] = frame;
        }
    }

    /// The point `p`, fixed in the `position`-th placed link's frame, in the frame that
    /// carries it: the z frame of its nearest movable ancestor (that step's index, as
    /// [`LinkKinematics::place_steps`] fills them), or `None` and the base frame
    /// ([`LinkKinematics::base`]) where no movable joint carries it.
    pub fn in_step(&self, position: usize, p: &[f64; 3]) -> (Option<usize>, [f64; 3]) {
        let (step, rotation, translation) = &self.links[position];
        let q = rotation * na::Vector3::new(p[0], p[1], p[2]) + translation;
        (*step, [q.x, q.y, q.z])
    }

    /// The root's frame in the base frame, `T_base_root`, in every lane.
    pub fn base(&self) -> &FrameLanes {
        &self.base
    }
}
