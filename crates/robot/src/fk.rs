//! Forward kinematics on a reusable workspace: the model stays immutable, the workspace
//! holds the joint values and link poses of the last configuration, and nothing is
//! allocated per call.

use crate::Isometry;
use crate::model::Robot;

/// Scratch space for [`Robot::forward`]: one per thread. Holds the position of every joint
/// and the pose `T_root_link` of every link for the last joint vector given.
#[derive(Clone, Debug)]
pub struct FkWorkspace {
    values: Vec<f64>,
    poses: Vec<Isometry>,
}

impl FkWorkspace {
    /// `T_root_link` of link `link` (index into [`Robot::links`]) for the last joint
    /// vector passed to [`Robot::forward`]. The root frame is the URDF root link's frame.
    pub fn link_pose(&self, link: usize) -> &Isometry {
        &self.poses[link]
    }

    /// `T_root_link` of every link, indexed like [`Robot::links`].
    pub fn link_poses(&self) -> &[Isometry] {
        &self.poses
    }

    /// Position of joint `joint` (index into [`Robot::joints`]) in the last configuration:
    /// the commanded value, the mimicked value, or the held value.
    pub fn joint_value(&self, joint: usize) -> f64 {
        self.values[joint]
    }
}

impl Robot {
    /// A workspace sized for this robot.
    pub fn workspace(&self) -> FkWorkspace {
        FkWorkspace {
            values: self.held.clone(),
            poses: vec![Isometry::identity(); self.links.len()],
        }
    }

    /// Computes `T_root_link` for every link at the joint vector `q` (one entry per active
    /// joint of the planning chain, radians or metres) and stores it in `ws`.
    ///
    /// # Panics
    /// When `q.len()` is not [`Robot::dof`]; callers check lengths of user input first.
    pub fn forward(&self, q: &[f64], ws: &mut FkWorkspace) {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        for (&j, &value) in self.chain.active.iter().zip(q) {
            ws.values[j] = value;
        }
        for &j in &self.mimic_order {
            let m = self.joints[j]
                .mimic
                .as_ref()
                .expect("mimic order holds mimic joints");
            ws.values[j] = m.multiplier * ws.values[m.joint] + m.offset;
        }
        ws.poses[self.root] = Isometry::identity();
        for &j in &self.joint_order {
            let joint = &self.joints[j];
            ws.poses[joint.child] = ws.poses[joint.parent] * joint.in_parent(ws.values[j]);
        }
    }

    /// `T_base_tip`: the pose of the chain's tip link in its base link's frame, for the
    /// configuration last passed to [`Robot::forward`].
    pub fn tip_pose(&self, ws: &FkWorkspace) -> Isometry {
        let tip = &ws.poses[self.chain.tip];
        if self.chain.base == self.root {
            *tip
        } else {
            ws.poses[self.chain.base].inverse() * tip
        }
    }
}
