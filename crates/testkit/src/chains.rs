//! Serial chains that are not in `../shared/robots`, written as URDF text for tests and
//! benchmarks of the numeric IK solver, and the configurations IK is tested on (random
//! ones with a share of hard cases: a singular wrist, a joint exactly at a limit).
//!
//! The Panda and the iiwa follow their makers' published URDF descriptions (joint origins
//! and limits); the two six-axis chains are built for the tests. Every link carries a
//! sphere of 3 cm at its origin so the chains can also be planned with, and made-up mass
//! properties for dynamics tests.

use crate::TestRng;
use std::f64::consts::{FRAC_PI_2, PI};

/// One revolute joint of a test chain: its origin in the parent link (`xyz`, metres;
/// `rpy`, radians), its axis and its position limits (radians).
#[derive(Clone, Copy, Debug)]
pub struct ChainJoint {
    /// Origin translation, metres.
    pub xyz: [f64; 3],
    /// Origin rotation (URDF roll, pitch, yaw), radians.
    pub rpy: [f64; 3],
    /// Axis in the joint frame.
    pub axis: [f64; 3],
    /// Lower and upper limit, radians.
    pub limits: [f64; 2],
}

/// A test chain: a name, its revolute joints from the base, and the fixed offset of
/// `tool0` from the last link.
#[derive(Clone, Debug)]
pub struct TestChain {
    /// Name (also the URDF's robot name).
    pub name: &'static str,
    /// The joints, base first.
    pub joints: Vec<ChainJoint>,
    /// `tool0` in the last link's frame, metres.
    pub tool: [f64; 3],
    /// `tool0`'s orientation in the last link's frame (URDF roll, pitch, yaw), radians.
    pub tool_rpy: [f64; 3],
    /// Indices of joints whose value 0 puts the chain at a wrist (or elbow) singularity.
    pub singular_at_zero: Vec<usize>,
}

impl TestChain {
    /// The chain as URDF text: links `base_link`, `link_1`..`link_n`, `tool0`; joints
    /// `joint_1`..`joint_n` (velocity limit 2 rad/s).
    pub fn urdf(&self) -> String {
        let mut s = format!(
            "<robot name=\"{}\">\n  <link name=\"base_link\"/>\n",
            self.name
        );
        let sphere = "<collision><geometry><sphere radius=\"0.03\"/></geometry></collision>";
        for i in 1..=self.joints.len() {
            // Mass properties with an offset centre and a turned inertia frame, so that
            // dynamics tests exercise every term.
            let inertial = format!(
                "<inertial><origin xyz=\"0.01 0.02 0.05\" rpy=\"0.1 0.2 0.3\"/><mass value=\"{}\"/>\
                 <inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"0\" iyy=\"0.025\" iyz=\"0\" izz=\"0.015\"/></inertial>",
                4.0 - 0.4 * i as f64
            );
            s.push_str(&format!(
                "  <link name=\"link_{i}\">{sphere}{inertial}</link>\n"
            ));
        }
        s.push_str("  <link name=\"tool0\"/>\n");
        for (i, j) in self.joints.iter().enumerate() {
            let parent = if i == 0 {
                "base_link".to_string()
            } else {
                format!("link_{i}")
            };
            s.push_str(&format!(
                "  <joint name=\"joint_{n}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"link_{n}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
                 <limit lower=\"{}\" upper=\"{}\" velocity=\"2\" effort=\"0\"/></joint>\n",
                j.xyz[0],
                j.xyz[1],
                j.xyz[2],
                j.rpy[0],
                j.rpy[1],
                j.rpy[2],
                j.axis[0],
                j.axis[1],
                j.axis[2],
                j.limits[0],
                j.limits[1],
                n = i + 1
            ));
        }
        let n = self.joints.len();
        s.push_str(&format!(
            "  <joint name=\"tool\" type=\"fixed\"><parent link=\"link_{n}\"/><child link=\"tool0\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/></joint>\n</robot>\n",
            self.tool[0],
            self.tool[1],
            self.tool[2],
            self.tool_rpy[0],
            self.tool_rpy[1],
            self.tool_rpy[2]
        ));
        s
    }
}

/// A revolute joint about its frame's z axis, at `xyz` and `rpy` (metres, radians) in its
/// parent, within `limits` (radians).
pub fn joint(xyz: [f64; 3], rpy: [f64; 3], limits: [f64; 2]) -> ChainJoint {
    ChainJoint {
        xyz,
        rpy,
        axis: [0.0, 0.0, 1.0],
        limits,
    }
}

/// Franka Emika Panda: seven axes, offsets at the elbow and the wrist (franka_description).
pub fn panda() -> TestChain {
    let l = 2.8973;
    TestChain {
        name: "panda",
        joints: vec![
            joint([0.0, 0.0, 0.333], [0.0, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.0, 0.0], [-FRAC_PI_2, 0.0, 0.0], [-1.7628, 1.7628]),
            joint([0.0, -0.316, 0.0], [FRAC_PI_2, 0.0, 0.0], [-l, l]),
            joint(
                [0.0825, 0.0, 0.0],
                [FRAC_PI_2, 0.0, 0.0],
                [-3.0718, -0.0698],
            ),
            joint([-0.0825, 0.384, 0.0], [-FRAC_PI_2, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], [-0.0175, 3.7525]),
            joint([0.088, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], [-l, l]),
        ],
        tool: [0.0, 0.0, 0.107],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![4],
    }
}

/// KUKA LBR iiwa 14 R820: seven axes, spherical shoulder and wrist (iiwa_description).
pub fn iiwa14() -> TestChain {
    let d = |deg: f64| deg.to_radians();
    TestChain {
        name: "iiwa14",
        joints: vec![
            joint([0.0, 0.0, 0.1575], [0.0, 0.0, 0.0], [-d(170.0), d(170.0)]),
            joint(
                [0.0, 0.0, 0.2025],
                [FRAC_PI_2, 0.0, PI],
                [-d(120.0), d(120.0)],
            ),
            joint(
                [0.0, 0.2045, 0.0],
                [FRAC_PI_2, 0.0, PI],
                [-d(170.0), d(170.0)],
            ),
            joint(
                [0.0, 0.0, 0.2155],
                [FRAC_PI_2, 0.0, 0.0],
                [-d(120.0), d(120.0)],
            ),
            joint(
                [0.0, 0.1845, 0.0],
                [-FRAC_PI_2, PI, 0.0],
                [-d(170.0), d(170.0)],
            ),
            joint(
                [0.0, 0.0, 0.2155],
                [FRAC_PI_2, 0.0, 0.0],
                [-d(120.0), d(120.0)],
            ),
            joint(
                [0.0, 0.081, 0.0],
                [-FRAC_PI_2, PI, 0.0],
                [-d(175.0), d(175.0)],
            ),
        ],
        tool: [0.0, 0.0, 0.045],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![3, 5],
    }
}

/// A six-axis chain with an offset wrist, in the manner of collaborative arms: axis 6 passes
/// 0.1 m beside axis 5, so axes 4, 5 and 6 do not meet (not OPW).
pub fn offset_wrist6() -> TestChain {
    let l = 3.3161;
    TestChain {
        name: "offset_wrist6",
        joints: vec![
            joint([0.0, 0.0, 0.245], [0.0, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.71, 0.0], [0.0, 0.0, 0.0], [-4.7124, 4.7124]),
            joint([0.54, 0.0, -0.15], [0.0, FRAC_PI_2, 0.0], [-3.3161, 3.3161]),
            joint([0.0, 0.0, 0.0], [0.0, -FRAC_PI_2, 0.0], [-l, l]),
            joint([0.16, 0.1, 0.0], [0.0, FRAC_PI_2, 0.0], [-3.9270, 3.9270]),
        ],
        tool: [0.0, 0.0, 0.1],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![4],
    }
}

/// A six-axis chain whose wrist axes meet at 60 degrees instead of 90, in the manner of
/// the Kinova JACO: not OPW, numeric IK only.
pub fn tilted_wrist6() -> TestChain {
    let tilt = 60f64.to_radians();
    TestChain {
        name: "tilted_wrist6",
        joints: vec![
            joint([0.0, 0.0, 0.1535], [PI, 0.0, 0.0], [-2.0 * PI, 2.0 * PI]),
            joint([0.0, 0.0, -0.1185], [-FRAC_PI_2, 0.0, PI], [0.82, 5.46]),
            joint([0.41, 0.0, 0.0], [PI, 0.0, 0.0], [0.33, 5.95]),
            joint(
                [0.207, 0.0, -0.0098],
                [-FRAC_PI_2, 0.0, FRAC_PI_2],
                [-2.0 * PI, 2.0 * PI],
            ),
            joint(
                [0.0, 0.0, -0.1038],
                [PI - tilt, 0.0, 0.0],
                [-2.0 * PI, 2.0 * PI],
            ),
            joint(
                [0.0, 0.0, -0.1038],
                [PI - tilt, 0.0, 0.0],
                [-2.0 * PI, 2.0 * PI],
            ),
        ],
        tool: [0.0, 0.0, -0.16],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![4],
    }
}

/// A six-axis chain in the manner of the Kinova Jaco 2 with a spherical wrist (j2s6s300 in
/// kinova_description): axes 1 and 2 meet, axes 2 and 3 are parallel (0.41 m apart), axes
/// 3 and 4 meet 11.4 mm along axis 3, and axes 4, 5 and 6 meet. Its frames are the
/// maker's: the base and tip frames turned (the tip's z axis against axis 6, so it is not
/// OPW as its URDF gives it), the arm folded at zero, joints 2, 3 and 5 ranging past pi,
/// and joints 1, 4 and 6 over two turns. Its wrist is singular at joint 5
/// = pi.
pub fn jaco_spherical6() -> TestChain {
    let turns = [-2.0 * PI, 2.0 * PI];
    TestChain {
        name: "jaco_spherical6",
        joints: vec![
            joint([0.0, 0.0, 0.15675], [PI, 0.0, 0.0], turns),
            joint([0.0, 0.0016, -0.11875], [-FRAC_PI_2, 0.0, PI], [0.82, 5.46]),
            joint([0.0, -0.41, 0.0], [0.0, PI, 0.0], [0.33, 5.95]),
            joint([0.0, 0.2073, -0.0114], [-FRAC_PI_2, 0.0, PI], turns),
            joint([0.0, 0.0, -0.10375], [FRAC_PI_2, 0.0, PI], [0.52, 5.76]),
            joint([0.0, 0.10375, 0.0], [-FRAC_PI_2, 0.0, PI], turns),
        ],
        tool: [0.0, 0.0, -0.16],
        tool_rpy: [PI, 0.0, FRAC_PI_2],
        singular_at_zero: vec![],
    }
}

/// A six-axis chain built like Universal Robots' arms (axes 2, 3 and 4 parallel, axes 5
/// and 6 meeting beside axis 4), with axes 3 and 4 pointing against axis 2 and turned
/// joint frames, so that the analytic solver for such arms (`loadplan_ik::ur`) meets
/// signs and offsets a real UR model does not have. Its wrist is singular at 0 (axis 6
/// along axis 4).
pub fn parallel_axes6() -> TestChain {
    let l = 2.0 * PI;
    TestChain {
        name: "parallel_axes6",
        joints: vec![
            joint([0.0, 0.0, 0.15], [0.0, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.12, 0.0], [-FRAC_PI_2, 0.0, 0.0], [-l, l]),
            joint([0.0, -0.4, -0.1], [PI, 0.0, 0.0], [-2.8, 2.8]),
            joint([0.0, 0.35, 0.05], [0.0, 0.0, 0.3], [-l, l]),
            joint([0.0, 0.0, 0.09], [FRAC_PI_2, 0.0, 0.0], [-l, l]),
            joint([0.0, 0.0, 0.1], [-FRAC_PI_2, 0.0, 0.0], [-l, l]),
        ],
        tool: [0.0, 0.0, 0.08],
        tool_rpy: [0.0, 0.0, 0.0],
        singular_at_zero: vec![4],
    }
}

/// Every test chain.
pub fn test_chains() -> Vec<TestChain> {
    vec![
        panda(),
        iiwa14(),
        offset_wrist6(),
        tilted_wrist6(),
        jaco_spherical6(),
    ]
}

/// How an IK test configuration was drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseKind {
    /// Uniform within the limits (continuous or wide joints within one turn of 0).
    Random,
    /// A singular joint (joint 5 of a six-axis arm) exactly at 0.
    Singular,
    /// A singular joint within 1e-7 rad of 0.
    NearSingular,
    /// One joint exactly at one of its position limits.
    AtLimit,
}

/// `n` configurations for IK tests within `limits` (lower, upper per joint, radians):
/// nine in ten uniform, one in ten hard: in turn a joint of `singular` at 0, within
/// 1e-7 rad of 0 (either side), and a random joint exactly at a random one of its limits.
/// Deterministic for a given `seed`.
pub fn ik_configurations(
    limits: &[(f64, f64)],
    singular: &[usize],
    n: usize,
    seed: u64,
) -> Vec<(Vec<f64>, PoseKind)> {
    let mut rng = TestRng::new(seed);
    let mut hard = 0usize;
    (0..n)
        .map(|i| {
            let mut q: Vec<f64> = limits
                .iter()
                .map(|&(lo, hi)| rng.range(lo.max(-PI), hi.min(PI)))
                .collect();
            if i % 10 != 9 {
                return (q, PoseKind::Random);
            }
            hard += 1;
            let kind = [
                PoseKind::Singular,
                PoseKind::NearSingular,
                PoseKind::AtLimit,
            ][hard % 3];
            match kind {
                PoseKind::AtLimit => {
                    let j = (rng.unit() * limits.len() as f64) as usize % limits.len();
                    let (lo, hi) = limits[j];
                    q[j] = if rng.unit() < 0.5 && lo.is_finite() {
                        lo
                    } else if hi.is_finite() {
                        hi
                    } else {
                        lo
                    };
                }
                _ if singular.is_empty() => {}
                _ => {
                    let j =
                        singular[(rng.unit() * singular.len() as f64) as usize % singular.len()];
                    let (lo, hi) = limits[j];
                    let near: f64 = if kind == PoseKind::Singular {
                        0.0
                    } else if rng.unit() < 0.5 {
                        1e-7
                    } else {
                        -1e-7
                    };
                    // A joint whose range excludes 0 is singular at the end of its range.
                    q[j] = near.clamp(lo, hi);
                }
            }
            (q, kind)
        })
        .collect()
}
