//! Branch labels: which of the discrete families of solutions a configuration belongs
//! to, computed from the geometry of the configuration itself (so every solver labels
//! alike, and a planner can keep one branch along a path).

use loadplan_robot::{FkWorkspace, Robot};
use serde::Serialize;

/// Shoulder, elbow and wrist flags, each +1, -1, or 0 at the singularity that separates
/// the two (within 1e-9). With `z_i` and `o_i` the axis and a point of active joint `i`
/// (base frame) and `P` the point of axis 5 nearest axis 4 (the wrist centre of a
/// spherical wrist):
///
/// - shoulder = sign((P - o_1) . (z_2 x z_1)): which side of axis 1 the wrist is on;
/// - elbow = sign(((P - o_2) x (o_3 - o_2)) . z_2): which side of the shoulder-wrist
///   line the elbow is on;
/// - wrist = sign((z_4 x z_6) . z_5): the sign of the wrist bend.
///
/// The signs follow the URDF's axis directions. Defined for chains of six or more
/// joints (using the first three and the last three); all 0 otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
pub struct Branch {
    /// Shoulder flag.
    pub shoulder: i8,
    /// Elbow flag.
    pub elbow: i8,
    /// Wrist flag.
    pub wrist: i8,
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = |s: i8| match s {
            1 => '+',
            -1 => '-',
            _ => '0',
        };
        write!(
            f,
            "S{}E{}W{}",
            c(self.shoulder),
            c(self.elbow),
            c(self.wrist)
        )
    }
}

fn sign(x: f64) -> i8 {
    if x > 1e-9 {
        1
    } else if x < -1e-9 {
        -1
    } else {
        0
    }
}

/// The branch of `q`; `ws` is used for forward kinematics.
pub fn branch_of(robot: &Robot, ws: &mut FkWorkspace, q: &[f64]) -> Branch {
    robot.forward(q, ws);
    branch_at(robot, ws)
}

/// The branch of the configuration last passed to [`Robot::forward`] with `ws`.
pub fn branch_at(robot: &Robot, ws: &FkWorkspace) -> Branch {
    let n = robot.dof();
    if n < 6 {
        return Branch::default();
    }
    let base_inv = ws.link_pose(robot.chain().base).inverse();
    let axis = |i: usize| {
        let joint = &robot.joints()[robot.chain().active[i]];
        let frame = base_inv * ws.link_pose(joint.child);
        (
            frame.translation.vector,
            frame.rotation * joint.axis.into_inner(),
        )
    };
    let (o1, z1) = axis(0);
    let (o2, z2) = axis(1);
    let (o3, _) = axis(2);
    let (o4, z4) = axis(n - 3);
    let (o5, z5) = axis(n - 2);
    let (_, z6) = axis(n - 1);
    // The point of axis 5 nearest axis 4.
    let w = o5 - o4;
    let b = z4.dot(&z5);
    let denominator = 1.0 - b * b;
    let p = if denominator > 1e-12 {
        let s = (z4.dot(&w) * b - z5.dot(&w)) / denominator;
        o5 + z5 * s
    } else {
        o5
    };
    Branch {
        shoulder: sign((p - o1).dot(&z2.cross(&z1))),
        elbow: sign((p - o2).cross(&(o3 - o2)).dot(&z2)),
        wrist: sign(z4.cross(&z6).dot(&z5)),
    }
}
