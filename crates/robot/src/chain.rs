//! Kinematics of the planning chain alone, for solvers that evaluate the tip thousands of
//! times per pose: only the chain's movable joints, fixed joints composed into them once
//! at load time, each joint re-expressed to turn about (or slide along) the z axis of its
//! own frame, rotations as matrices. One pass gives the tip pose and everything the
//! Jacobian needs (the axis and a point of every joint), in the chain's base frame.
//!
//! It computes what [`Robot::forward`] and [`Robot::tip_pose`] compute (tested equal on
//! every model), a few times faster, and nothing else: no link poses.

use crate::Isometry;
use crate::lanes::{FrameLanes, Step, after_z, reduce};
use crate::model::{Chain, Joint, Robot};
use k::nalgebra as na;

/// The planning chain reduced to its movable joints, built once with the robot.
#[derive(Clone, Debug)]
pub(crate) struct ChainKinematics {
    steps: Vec<Step>,
    /// The tip link's frame in the last joint's z frame (the base frame if none).
    tip_rotation: na::Matrix3<f64>,
    tip_translation: na::Vector3<f64>,
}

/// Scratch space for [`Robot::chain_forward`]: the tip pose of the last configuration, and
/// the axis and origin of each of the chain's movable joints, all in the base frame.
#[derive(Clone, Debug)]
pub struct ChainWorkspace {
    axes: Vec<na::Vector3<f64>>,
    origins: Vec<na::Vector3<f64>>,
    tip_rotation: na::Matrix3<f64>,
    tip_translation: na::Vector3<f64>,
}

impl ChainKinematics {
    /// The chain's kinematics from the model's joints (`held`: values of joints that
    /// neither move nor follow).
    pub(crate) fn new(joints: &[Joint], chain: &Chain, held: &[f64]) -> Self {
        let mut steps = Vec::new();
        // The fixed transform accumulated since the last movable joint's z frame, and
        // that frame's `C^T` (none before the first).
        let mut pending = Isometry::identity();
        let mut back = None;
        for &j in &chain.joints {
            let joint = &joints[j];
            pending *= joint.origin;
            if !joint.kind.is_movable() {
                continue;
            }
            let (step, c_t) = reduce(joints, chain, held, j, back.as_ref(), &pending);
            steps.push(step);
            back = Some(c_t);
            pending = Isometry::identity();
        }
        let (tip_rotation, tip_translation) = after_z(back.as_ref(), &pending);
        Self {
            steps,
            tip_rotation,
            tip_translation,
        }
    }
}

impl ChainWorkspace {
    /// `T_base_tip` of the last configuration passed to [`Robot::chain_forward`].
    pub fn tip_pose(&self) -> Isometry {
        Isometry::from_parts(
            na::Translation3::from(self.tip_translation),
            na::UnitQuaternion::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(
                self.tip_rotation,
            )),
        )
    }

    /// The tip's rotation in the base frame (columns: the tip frame's axes).
    pub fn tip_rotation(&self) -> &na::Matrix3<f64> {
        &self.tip_rotation
    }

    /// The tip frame's origin in the base frame, metres.
    pub fn tip_translation(&self) -> &na::Vector3<f64> {
        &self.tip_translation
    }

    /// For each of the chain's movable joints (base first): a point of its axis (its
    /// frame's origin), and the axis's unit direction along the URDF's `<axis>`; base
    /// frame.
    pub fn joint_axes(&self) -> (&[na::Vector3<f64>], &[na::Vector3<f64>]) {
        (&self.origins, &self.axes)
    }
}

impl Robot {
    /// A workspace for [`Robot::chain_forward`].
    pub fn chain_workspace(&self) -> ChainWorkspace {
        let n = self.chain_kinematics.steps.len();
        ChainWorkspace {
            axes: vec![na::Vector3::zeros(); n],
            origins: vec![na::Vector3::zeros(); n],
            tip_rotation: na::Matrix3::identity(),
            tip_translation: na::Vector3::zeros(),
        }
    }

    /// The tip pose `T_base_tip` at `q` (one value per active joint), and the joint axes
    /// for [`Robot::chain_jacobian`], into `ws`. Equal to [`Robot::forward`] followed by
    /// [`Robot::tip_pose`], faster.
    ///
    /// # Panics
    /// When `q.len()` is not [`Robot::dof`].
    pub fn chain_forward(&self, q: &[f64], ws: &mut ChainWorkspace) {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        let kin = &self.chain_kinematics;
        let mut r = na::Matrix3::identity();
        let mut p = na::Vector3::zeros();
        for (i, s) in kin.steps.iter().enumerate() {
            p += r * s.translation;
            r *= s.rotation;
            let value = s.multiplier * s.column.map_or(0.0, |c| q[c]) + s.offset;
            ws.origins[i] = p;
            ws.axes[i] = r.column(2).into_owned();
            if s.prismatic {
                p += ws.axes[i] * value;
            } else {
                let (sin, cos) = value.sin_cos();
                let (x, y) = (r.column(0).into_owned(), r.column(1).into_owned());
                r.set_column(0, &(x * cos + y * sin));
                r.set_column(1, &(y * cos - x * sin));
            }
        }
        ws.tip_translation = p + r * kin.tip_translation;
        ws.tip_rotation = r * kin.tip_rotation;
    }

    /// `T_base_tip` of every configuration in `qs` (`Robot::dof` values each, one after
    /// the other) into `out` (16 values each: a row-major 4x4 homogeneous matrix): the tip pose
    /// of [`Robot::chain_forward`], four configurations at a time in SIMD lanes (and
    /// sines and cosines by a polynomial within 1 ulp of the scalar ones, so the poses
    /// agree with `chain_forward`'s to rounding, about 1e-15). A configuration's result
    /// does not depend on the others in the batch.
    ///
    /// # Panics
    /// When `out.len()` is not a multiple of 16, or `qs` does not hold `out.len() / 16`
    /// configurations.
    pub fn chain_tips(&self, qs: &[f64], out: &mut [f64]) {
        use wide::f64x4;
        let n = self.dof();
        assert_eq!(out.len() % 16, 0, "16 values per output pose");
        assert_eq!(
            16 * qs.len(),
            n * out.len(),
            "one configuration per output pose"
        );
        let kin = &self.chain_kinematics;
        let identity = FrameLanes::splat(&na::Matrix3::identity(), &na::Vector3::zeros());
        for (chunk, poses) in out.chunks_mut(64).enumerate() {
            // Lanes past the end of the batch repeat its last configuration.
            let config = |lane: usize| 4 * chunk + lane.min(poses.len() / 16 - 1);
            let mut frame = identity;
            for s in &kin.steps {
                s.advance(&mut frame, |c| {
                    f64x4::new([0, 1, 2, 3].map(|lane| qs[config(lane) * n + c]))
                });
            }
            frame.then(&kin.tip_rotation, &kin.tip_translation);
            let (r, p) = (
                frame.rotation.map(|row| row.map(f64x4::to_array)),
                frame.translation.map(f64x4::to_array),
            );
            for (lane, pose) in poses.chunks_exact_mut(16).enumerate() {
                pose.copy_from_slice(&[
                    r[0][0][lane],
                    r[0][1][lane],
                    r[0][2][lane],
                    p[0][lane],
                    r[1][0][lane],
                    r[1][1][lane],
                    r[1][2][lane],
                    p[1][lane],
                    r[2][0][lane],
                    r[2][1][lane],
                    r[2][2][lane],
                    p[2][lane],
                    0.0,
                    0.0,
                    0.0,
                    1.0,
                ]);
            }
        }
    }

    /// The geometric Jacobian of the tip in the base frame for the configuration last
    /// passed to [`Robot::chain_forward`]: column `i` holds the linear velocity of the
    /// tip frame's origin (rows 0-2, m per unit of joint `i`) and the angular velocity
    /// (rows 3-5, rad per unit of joint `i`) when active joint `i` moves at unit speed.
    /// Mimic joints on the chain add their share to the column of the joint they follow.
    ///
    /// # Panics
    /// When `out` does not have [`Robot::dof`] columns.
    pub fn chain_jacobian(&self, ws: &ChainWorkspace, out: &mut na::Matrix6xX<f64>) {
        assert_eq!(out.ncols(), self.dof(), "Jacobian columns");
        out.fill(0.0);
        for (i, s) in self.chain_kinematics.steps.iter().enumerate() {
            let Some(column) = s.column else { continue };
            let axis = ws.axes[i];
            let (linear, angular) = if s.prismatic {
                (axis, na::Vector3::zeros())
            } else {
                (axis.cross(&(ws.tip_translation - ws.origins[i])), axis)
            };
            let mut c = out.column_mut(column);
            for r in 0..3 {
                c[r] += s.multiplier * linear[r];
                c[r + 3] += s.multiplier * angular[r];
            }
        }
    }
}
