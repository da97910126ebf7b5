//! One module per subcommand: its arguments and its `run`.

pub mod check;
pub mod compare;
pub mod dynamics;
pub mod fit;
pub mod fk;
pub mod ik;
pub mod inspect;
pub mod plan;
pub mod srdf;
pub mod view;
pub mod xacro;

use loadplan_robot::Isometry;
use serde::Serialize;

/// A pose for JSON output: position (m) and unit quaternion `[x, y, z, w]`.
#[derive(Serialize, Debug, Clone)]
pub struct PoseJson {
    /// Position, metres.
    pub position: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub quaternion: [f64; 4],
}

impl From<&Isometry> for PoseJson {
    fn from(iso: &Isometry) -> Self {
        let t = iso.translation.vector;
        let q = iso.rotation;
        Self {
            position: [t.x, t.y, t.z],
            quaternion: [q.i, q.j, q.k, q.w],
        }
    }
}

/// An origin as URDF writes it: `xyz` (m) and `rpy` (rad, fixed-axis roll, pitch, yaw).
#[derive(Serialize, Debug, Clone)]
pub struct OriginJson {
    /// Translation, metres.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw about fixed x, y, z, radians.
    pub rpy: [f64; 3],
}

impl From<&Isometry> for OriginJson {
    fn from(iso: &Isometry) -> Self {
        let t = iso.translation.vector;
        let (r, p, y) = iso.rotation.euler_angles();
        Self {
            xyz: [t.x, t.y, t.z],
            rpy: [r, p, y],
        }
    }
}

/// Prints `value` as pretty JSON on stdout.
pub fn print_json(value: &impl Serialize) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("output types serialize")
    );
}
