//! The planar two-link arm of the textbook (Spong, Hutchinson and Vidyasagar, *Robot
//! Modeling and Control*, 7.4) as a URDF, and its torques in closed form: joints about
//! -y, so the arm moves in the x-z plane with gravity along -z and angles from +x
//! upward.

/// Length of the upper link (shoulder to elbow), m.
pub const L1: f64 = 0.9;
/// Centres of mass along each link from its joint, m.
pub const LC1: f64 = 0.4;
/// See [`LC1`].
pub const LC2: f64 = 0.35;
/// Masses, kg.
pub const M1: f64 = 12.0;
/// See [`M1`].
pub const M2: f64 = 7.0;
/// Inertia of each link about its centre of mass, perpendicular to the plane, kg m^2.
pub const I1: f64 = 0.9;
/// See [`I1`].
pub const I2: f64 = 0.4;
/// Gravity, m/s^2 (along -z).
pub const G: f64 = 9.81;

/// The arm as URDF: joints `shoulder` and `elbow`, links `base`, `upper`, `fore`.
pub fn urdf() -> String {
    format!(
        r#"<robot name="two_link">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="{LC1} 0 0"/><mass value="{M1}"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="{I1}" iyz="0" izz="{I1}"/></inertial></link>
  <link name="fore"><inertial><origin xyz="{LC2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.03" ixy="0" ixz="0" iyy="{I2}" iyz="0" izz="{I2}"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 -1 0"/><limit lower="-3" upper="3" velocity="2" effort="500"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 -1 0"/><limit lower="-3" upper="3" velocity="2" effort="300"/></joint>
</robot>"#
    )
}

/// The joint torques (N m) at positions `q`, velocities `qd` and accelerations `qdd`.
pub fn torques(q: [f64; 2], qd: [f64; 2], qdd: [f64; 2]) -> [f64; 2] {
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m11 = M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I1 + I2;
    let m12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
    let m22 = M2 * LC2 * LC2 + I2;
    let h = -M2 * L1 * LC2 * s2;
    let g1 = (M1 * LC1 + M2 * L1) * G * q[0].cos() + M2 * LC2 * G * (q[0] + q[1]).cos();
    let g2 = M2 * LC2 * G * (q[0] + q[1]).cos();
    [
        m11 * qdd[0] + m12 * qdd[1] + h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + g1,
        m12 * qdd[0] + m22 * qdd[1] - h * qd[0] * qd[0] + g2,
    ]
}
