//! Branch labels: which of the discrete families of solutions a configuration belongs
//! to, computed from the geometry of the configuration itself (so every solver labels
//! alike, and a planner can keep one branch along a path).

use loadplan_robot::{ChainWorkspace, FkWorkspace, Robot};

type V = loadplan_robot::nalgebra::Vector3<f64>;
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

/// How far a configuration is from each of the three singularities that separate the
/// branches: the quantities whose signs are the [`Branch`] flags (see there), scaled to
/// be comparable. At the singularity a measure passes through 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SingularityMeasures {
    /// The wrist centre's distance in front of axis 1 (metres; 0: on the axis, for arms
    /// without a lateral offset).
    pub shoulder: f64,
    /// The sine of the angle at the elbow between the shoulder-wrist line and the upper
    /// arm (0: the arm stretched or folded).
    pub elbow: f64,
    /// The sine of the wrist bend (0: axes 4 and 6 in line).
    pub wrist: f64,
}

impl SingularityMeasures {
    /// The branch these measures give.
    pub fn branch(&self) -> Branch {
        Branch {
            shoulder: sign(self.shoulder),
            elbow: sign(self.elbow),
            wrist: sign(self.wrist),
        }
    }
}

/// The branch of `q`; `ws` is used for forward kinematics.
pub fn branch_of(robot: &Robot, ws: &mut FkWorkspace, q: &[f64]) -> Branch {
    robot.forward(q, ws);
    branch_at(robot, ws)
}

/// The branch of the configuration last passed to [`Robot::forward`] with `ws`.
pub fn branch_at(robot: &Robot, ws: &FkWorkspace) -> Branch {
    singularity_measures(robot, ws).map_or_else(Branch::default, |m| m.branch())
}

/// The singularity measures of the configuration last passed to [`Robot::forward`] with
/// `ws`; `None` for chains of fewer than six joints.
pub fn singularity_measures(robot: &Robot, ws: &FkWorkspace) -> Option<SingularityMeasures> {
    let n = robot.dof();
    if n < 6 {
        return None;
    }
    let base_inv = ws.link_pose(robot.chain().base).inverse();
    Some(measures(n, |i| {
        let joint = &robot.joints()[robot.chain().active[i]];
        let frame = base_inv * ws.link_pose(joint.child);
        (
            frame.translation.vector,
            frame.rotation * joint.axis.into_inner(),
        )
    }))
}

/// The branch of the configuration last passed to [`Robot::chain_forward`] with `ws`, for
/// a chain whose movable joints are all active (none mimics another): the same as
/// [`branch_at`] after [`Robot::forward`], from the chain's joint axes alone.
pub(crate) fn chain_branch(ws: &ChainWorkspace) -> Branch {
    let (origins, axes) = ws.joint_axes();
    if axes.len() < 6 {
        return Branch::default();
    }
    measures(axes.len(), |i| (origins[i], axes[i])).branch()
}

/// The measures of a chain of `n` joints, joint `i`'s axis a point and a unit direction
/// in the base frame (`axis(i)`).
fn measures(n: usize, axis: impl Fn(usize) -> (V, V)) -> SingularityMeasures {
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
    let forward = z2.cross(&z1);
    // The elbow: the triangle shoulder, elbow, wrist seen along axis 2.
    let (shoulder_wrist, upper_arm) = ((p - o2), (o3 - o2));
    let flat = |v: V| v - z2 * z2.dot(&v);
    let lengths = flat(shoulder_wrist).norm() * flat(upper_arm).norm();
    SingularityMeasures {
        shoulder: (p - o1).dot(&forward) / forward.norm().max(1e-12),
        elbow: if lengths > 0.0 {
            shoulder_wrist.cross(&upper_arm).dot(&z2) / lengths
        } else {
            0.0
        },
        wrist: z4.cross(&z6).dot(&z5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_robot::LoadOptions;
    use loadplan_testkit::{self as tk, TestRng, chains};

    /// The branch from the chain's own kinematics is the one from the whole robot's, on
    /// every arm of six joints or more, and the measures agree to rounding.
    #[test]
    fn the_chain_alone_gives_the_same_branch() {
        let dir = tk::TempDir::new("chain-branch");
        let mut urdfs = vec![tk::loader6_urdf()];
        if let Some(shared) = tk::shared_robots() {
            urdfs.extend(tk::shared_robot_list(&shared).into_iter().map(|r| r.urdf));
        }
        for chain in chains::test_chains() {
            urdfs.push(dir.write(&format!("{}.urdf", chain.name), chain.urdf()));
        }
        let mut rng = TestRng::new(12);
        for urdf in urdfs {
            let robot = Robot::load(&urdf, &LoadOptions::default()).unwrap();
            let (mut full, mut chain) = (robot.workspace(), robot.chain_workspace());
            for _ in 0..300 {
                let q: Vec<f64> = robot
                    .active_joints()
                    .map(|j| rng.range(j.limits.lower.max(-7.0), j.limits.upper.min(7.0)))
                    .collect();
                robot.forward(&q, &mut full);
                robot.chain_forward(&q, &mut chain);
                let (origins, axes) = chain.joint_axes();
                let a = singularity_measures(&robot, &full).unwrap();
                let b = measures(axes.len(), |i| (origins[i], axes[i]));
                for (x, y) in [
                    (a.shoulder, b.shoulder),
                    (a.elbow, b.elbow),
                    (a.wrist, b.wrist),
                ] {
                    assert!((x - y).abs() < 1e-12, "{}: {a:?} {b:?}", urdf.display());
                }
                assert_eq!(branch_at(&robot, &full), chain_branch(&chain));
            }
        }
    }
}
