//! The one place where nalgebra (kinematics, through `k::nalgebra`) meets glam (parry's
//! geometry). Both represent a rigid transform as a unit quaternion and a translation;
//! these functions copy the components without changing their meaning: a pose `T_a_b`
//! maps coordinates in frame `b` to coordinates in frame `a` on both sides.

use k::nalgebra as na;
use parry3d_f64::math::{Pose, Rotation, Vector};

/// Converts a nalgebra isometry into parry's pose type.
pub fn to_parry_pose(iso: &na::Isometry3<f64>) -> Pose {
    Pose::from_parts(
        to_parry_vector(&iso.translation.vector),
        to_parry_rotation(&iso.rotation),
    )
}

/// Converts parry's pose type into a nalgebra isometry.
pub fn from_parry_pose(pose: &Pose) -> na::Isometry3<f64> {
    na::Isometry3::from_parts(
        na::Translation3::from(from_parry_vector(pose.translation)),
        from_parry_rotation(pose.rotation),
    )
}

/// Converts a nalgebra unit quaternion into parry's rotation (glam `DQuat`).
pub fn to_parry_rotation(q: &na::UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// Converts parry's rotation (glam `DQuat`) into a nalgebra unit quaternion.
pub fn from_parry_rotation(q: Rotation) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::new_normalize(na::Quaternion::new(q.w, q.x, q.y, q.z))
}

/// Converts a nalgebra vector into a glam vector.
pub fn to_parry_vector(v: &na::Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// Converts a glam vector into a nalgebra vector.
pub fn from_parry_vector(v: Vector) -> na::Vector3<f64> {
    na::Vector3::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_pose() -> na::Isometry3<f64> {
        na::Isometry3::from_parts(
            na::Translation3::new(0.3, -1.2, 2.5),
            na::UnitQuaternion::from_euler_angles(0.4, -1.1, 2.9),
        )
    }

    #[test]
    fn both_libraries_map_a_point_to_the_same_place() {
        let iso = sample_pose();
        let pose = to_parry_pose(&iso);
        let p = na::Point3::new(0.7, 0.2, -0.5);
        let by_nalgebra = iso * p;
        let by_glam = pose.transform_point(Vector::new(p.x, p.y, p.z));
        assert!((by_nalgebra.coords - from_parry_vector(by_glam)).norm() < 1e-15);
    }

    #[test]
    fn composition_commutes_with_conversion() {
        let a = sample_pose();
        let b = na::Isometry3::from_parts(
            na::Translation3::new(-0.1, 0.05, 0.9),
            na::UnitQuaternion::from_euler_angles(-2.0, 0.3, 0.1),
        );
        let glam_product = to_parry_pose(&a) * to_parry_pose(&b);
        let back = from_parry_pose(&glam_product);
        let expected = a * b;
        assert!((back.translation.vector - expected.translation.vector).norm() < 1e-14);
        assert!(back.rotation.angle_to(&expected.rotation) < 1e-14);
    }

    #[test]
    fn round_trip_is_exact_up_to_rounding() {
        let iso = sample_pose();
        let back = from_parry_pose(&to_parry_pose(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-14);
    }
}
