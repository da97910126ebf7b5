//! Mass properties of solid shapes of uniform density, for objects that a robot carries:
//! boxes, cylinders, capsules, cones and spheres by their closed forms, closed triangle
//! meshes by volume integrals (the divergence theorem over the signed tetrahedra that each
//! triangle makes with the origin). Shapes follow [`ShapeSpec`]'s conventions (centred
//! on the element frame, axes along z, a cone's apex at `+length / 2`); the result is in
//! the element frame. Metres, kilograms.

use crate::geometry::{MeshData, ShapeSpec};
use crate::model::Inertial;
use k::nalgebra as na;

/// How heavy a carried object is: its mass, or the density of its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Heft {
    /// Mass, kg.
    Mass(f64),
    /// Density, kg/m^3.
    Density(f64),
}

/// The mass properties of the solid `spec` (its triangles in `mesh` for a mesh), in the
/// element frame. The error says why a mesh has no solid (it is open or wound inward).
pub fn solid_inertial(
    spec: &ShapeSpec,
    mesh: Option<&MeshData>,
    heft: Heft,
) -> Result<Inertial, String> {
    let (volume, com, per_density) = unit_solid(spec, mesh)?;
    let mass = match heft {
        Heft::Mass(m) => m,
        Heft::Density(rho) => rho * volume,
    };
    Ok(Inertial {
        mass,
        com,
        inertia: per_density * (mass / volume),
    })
}

/// Volume (m^3), centre and inertia about the centre at density 1.
fn unit_solid(
    spec: &ShapeSpec,
    mesh: Option<&MeshData>,
) -> Result<(f64, na::Vector3<f64>, na::Matrix3<f64>), String> {
    use std::f64::consts::PI;
    let diag = |x: f64, y: f64, z: f64| na::Matrix3::from_diagonal(&na::Vector3::new(x, y, z));
    let origin = na::Vector3::zeros();
    Ok(match *spec {
        ShapeSpec::Box { size: [a, b, c] } => {
            let m = a * b * c;
            (
                m,
                origin,
                diag(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0),
            )
        }
        ShapeSpec::Cylinder {
            radius: r,
            length: h,
        } => {
            let m = PI * r * r * h;
            let side = m * (3.0 * r * r + h * h) / 12.0;
            (m, origin, diag(side, side, m * r * r / 2.0))
        }
        ShapeSpec::Sphere { radius: r } => {
            let m = 4.0 / 3.0 * PI * r * r * r;
            let i = 0.4 * m * r * r;
            (m, origin, diag(i, i, i))
        }
        ShapeSpec::Capsule {
            radius: r,
            length: h,
        } => {
            // A cylinder and two hemispheres (together a sphere) at its ends.
            let (mc, mh) = (PI * r * r * h, 4.0 / 3.0 * PI * r * r * r);
            let axial = mc * r * r / 2.0 + mh * 0.4 * r * r;
            let side = mc * (3.0 * r * r + h * h) / 12.0
                + mh * (0.4 * r * r + h * h / 4.0 + 3.0 * h * r / 8.0);
            (mc + mh, origin, diag(side, side, axial))
        }
        ShapeSpec::Cone {
            radius: r,
            length: h,
        } => {
            // Base at -h/2, apex at +h/2: the centroid a quarter of the height above the base.
            let m = PI * r * r * h / 3.0;
            let side = m * (3.0 * r * r / 20.0 + 3.0 * h * h / 80.0);
            (
                m,
                na::Vector3::new(0.0, 0.0, -h / 4.0),
                diag(side, side, 0.3 * m * r * r),
            )
        }
        ShapeSpec::Mesh { .. } => {
            let mesh = mesh.ok_or("a mesh's mass properties need its triangles")?;
            mesh_solid(mesh)?
        }
    })
}

/// Volume, centroid and inertia about the centroid (density 1) of a closed mesh wound
/// counter-clockwise seen from outside: for the tetrahedron of the origin and a triangle
/// `a b c`, with `d = a . (b x c)`, the volume is `d / 6`, the first moment
/// `d (a + b + c) / 24` and the second moment `d (a a^T + b b^T + c c^T + s s^T) / 120`
/// (`s = a + b + c`); summed over the triangles, the origin's contributions cancel.
fn mesh_solid(mesh: &MeshData) -> Result<(f64, na::Vector3<f64>, na::Matrix3<f64>), String> {
    let p = |i: u32| {
        let v = mesh.vertices[i as usize];
        na::Vector3::new(v.x, v.y, v.z)
    };
    let (mut volume, mut first, mut second) = (0.0, na::Vector3::zeros(), na::Matrix3::zeros());
    for t in &mesh.triangles {
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let d = a.dot(&b.cross(&c));
        let s = a + b + c;
        volume += d / 6.0;
        first += s * (d / 24.0);
        second += (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose())
            * (d / 120.0);
    }
    let extent = mesh
        .vertices
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max);
    if volume.is_nan() || volume <= 1e-12 * extent * extent * extent {
        return Err(format!(
            "it encloses no volume ({volume:.3e} m^3): a carried mesh must be a closed surface wound counter-clockwise seen from outside"
        ));
    }
    let com = first / volume;
    let about_origin = na::Matrix3::identity() * second.trace() - second;
    let shift = volume * (na::Matrix3::identity() * com.dot(&com) - com * com.transpose());
    Ok((volume, com, about_origin - shift))
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Vector;

    /// A box as a closed triangle mesh, wound outward.
    fn box_mesh(a: f64, b: f64, c: f64, offset: [f64; 3]) -> MeshData {
        let v: Vec<Vector> = (0..8)
            .map(|k| {
                Vector::new(
                    offset[0] + if k & 1 == 0 { -a / 2.0 } else { a / 2.0 },
                    offset[1] + if k & 2 == 0 { -b / 2.0 } else { b / 2.0 },
                    offset[2] + if k & 4 == 0 { -c / 2.0 } else { c / 2.0 },
                )
            })
            .collect();
        let triangles = vec![
            [0, 2, 3],
            [0, 3, 1],
            [4, 5, 7],
            [4, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3],
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5],
        ];
        MeshData {
            vertices: v,
            triangles,
        }
    }

    #[test]
    fn a_box_mesh_has_the_mass_properties_of_the_solid_box() {
        let (a, b, c) = (0.3, 0.5, 0.8);
        let mesh = box_mesh(a, b, c, [0.2, -0.1, 0.4]);
        let spec = ShapeSpec::Mesh {
            uri: String::new(),
            path: Default::default(),
            scale: [1.0; 3],
            vertices: 8,
            triangles: 12,
            representation: Default::default(),
            hull: None,
        };
        let from_mesh = solid_inertial(&spec, Some(&mesh), Heft::Density(7850.0)).unwrap();
        let solid = solid_inertial(
            &ShapeSpec::Box { size: [a, b, c] },
            None,
            Heft::Density(7850.0),
        )
        .unwrap();
        assert!((from_mesh.mass - 7850.0 * a * b * c).abs() < 1e-9);
        assert!((from_mesh.com - na::Vector3::new(0.2, -0.1, 0.4)).norm() < 1e-12);
        assert!(
            (from_mesh.inertia - solid.inertia).amax() < 1e-9,
            "{}",
            from_mesh.inertia
        );
        // Wound inward: no solid.
        let mut inward = mesh.clone();
        for t in &mut inward.triangles {
            t.swap(1, 2);
        }
        assert!(solid_inertial(&spec, Some(&inward), Heft::Mass(1.0)).is_err());
    }

    #[test]
    fn the_closed_forms_are_the_handbook_values() {
        // A steel column of 0.12 m diameter and 0.5 m: 44.4 kg.
        let column = solid_inertial(
            &ShapeSpec::Cylinder {
                radius: 0.06,
                length: 0.5,
            },
            None,
            Heft::Density(7850.0),
        )
        .unwrap();
        assert!((column.mass - 7850.0 * std::f64::consts::PI * 0.06 * 0.06 * 0.5).abs() < 1e-9);
        assert!((column.inertia[(2, 2)] - column.mass * 0.06 * 0.06 / 2.0).abs() < 1e-12);
        assert!(
            (column.inertia[(0, 0)] - column.mass * (3.0 * 0.0036 + 0.25) / 12.0).abs() < 1e-12
        );
        // A capsule shrunk to no length is a sphere.
        let capsule = solid_inertial(
            &ShapeSpec::Capsule {
                radius: 0.1,
                length: 1e-9,
            },
            None,
            Heft::Mass(2.0),
        )
        .unwrap();
        let sphere =
            solid_inertial(&ShapeSpec::Sphere { radius: 0.1 }, None, Heft::Mass(2.0)).unwrap();
        assert!((capsule.inertia - sphere.inertia).amax() < 1e-9);
        // A cone's centroid sits a quarter of its height above its base.
        let cone = solid_inertial(
            &ShapeSpec::Cone {
                radius: 0.1,
                length: 0.4,
            },
            None,
            Heft::Mass(1.0),
        )
        .unwrap();
        assert!((cone.com.z + 0.1).abs() < 1e-15);
    }
}
