//! The collision bodies a [`CollisionWorld`] moves: each robot link's collision geometry
//! placed in the link's frame (and each attached object's in its link's), with the
//! bounding box, covering points and proxy spheres that bound it, and [`LinkBodies`], a
//! robot's set of them built once and shared by the worlds of its plans.
//!
//! [`CollisionWorld`]: crate::CollisionWorld

use crate::proxy::Spheres;
use crate::world::Kept;
use loadplan_robot::bridge::to_parry_pose;
use loadplan_robot::climb::Climbing;
use loadplan_robot::geometry::CollisionGeometry;
use loadplan_robot::{Robot, nalgebra as na};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SharedShape;
use std::sync::{Arc, Mutex};

/// One shape placed in a frame (a link's, or the world's for obstacles).
#[derive(Clone)]
pub(crate) struct Placed {
    pub pose: Pose,
    pub shape: SharedShape,
    pub dilation: f64,
    /// For a convex polyhedron: its support map by hill climbing.
    pub climb: Option<Arc<Climbing>>,
}

/// A moving body: a link's collision geometry, or an attached object.
#[derive(Clone)]
pub(crate) struct Body {
    pub name: String,
    pub link: usize,
    pub shapes: Vec<Placed>,
    /// Corners of an axis-aligned box in the link frame that contains the body.
    pub local_box: [Vector; 2],
    /// Covering points in the link frame and their radius (see
    /// [`CollisionGeometry::covering_points`]).
    pub covering: (Vec<na::Point3<f64>>, f64),
    /// Proxy spheres in the link frame that hold the body.
    pub spheres: Spheres,
}

/// A collision element placed in its link's frame (or the world's).
pub(crate) fn placed(g: &CollisionGeometry) -> Placed {
    Placed {
        pose: to_parry_pose(&g.shape_in_link()),
        shape: g.shape.clone(),
        dilation: g.dilation,
        climb: g.climb.clone(),
    }
}

/// The box, in the points' frame, that holds balls of `radius` about `points`.
fn box_of(points: &[na::Point3<f64>], radius: f64) -> [Vector; 2] {
    let mut lo = Vector::splat(f64::INFINITY);
    let mut hi = Vector::splat(f64::NEG_INFINITY);
    for p in points {
        let v = Vector::new(p.x, p.y, p.z);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    [lo - Vector::splat(radius), hi + Vector::splat(radius)]
}

/// The body of `geometry`, fixed to `link` (its frame).
pub(crate) fn body(name: &str, link: usize, geometry: &[CollisionGeometry]) -> Body {
    let mut points = Vec::new();
    let mut radius: f64 = 0.0;
    // Covering points from shapes with different radii: pad each shape's points by its
    // own radius into a common set with the largest radius (conservative).
    let mut parts = Vec::new();
    for g in geometry {
        let (p, r) = g.covering_points();
        radius = radius.max(r);
        points.extend(p.iter().copied());
        parts.push((p, g.covering_edges()));
    }
    Body {
        name: name.to_string(),
        link,
        shapes: geometry.iter().map(placed).collect(),
        local_box: box_of(&points, radius),
        spheres: Spheres::covering(&parts, radius),
        covering: (points, radius),
    }
}

/// True when `a` and `b` are the same collision element as far as bodies go: the same
/// origin and dilation and the very same shape (shared, not an equal copy).
pub(crate) fn same_geometry(a: &CollisionGeometry, b: &CollisionGeometry) -> bool {
    a.origin == b.origin && a.dilation == b.dilation && Arc::ptr_eq(&a.shape.0, &b.shape.0)
}

/// The robot's part of a [`crate::CollisionWorld`], the costly part to build: each link's
/// collision geometry placed in the link's frame, with its bounding box, covering points
/// and proxy spheres. Built once for a robot ([`LinkBodies::new`]) and shared by the
/// worlds of its scenes and plans ([`crate::CollisionWorld::with_links`]), which they
/// also keep: the last world built with them is given again while nothing it was built
/// from has changed.
pub struct LinkBodies {
    pub(crate) bodies: Vec<Body>,
    /// Per body, its link's geometry as it was built from.
    geometry: Vec<Vec<CollisionGeometry>>,
    /// The last world built with them, for the next one of the same robot and scene.
    pub(crate) kept: Mutex<Option<Kept>>,
}

impl Clone for LinkBodies {
    /// The same bodies; the copy keeps no world yet.
    fn clone(&self) -> Self {
        Self {
            bodies: self.bodies.clone(),
            geometry: self.geometry.clone(),
            kept: Mutex::new(None),
        }
    }
}

impl LinkBodies {
    /// The bodies of `robot`'s links that have collision geometry.
    pub fn new(robot: &Robot) -> Self {
        let (bodies, geometry) = robot
            .links()
            .iter()
            .enumerate()
            .filter(|(_, link)| !link.collision.is_empty())
            .map(|(i, link)| (body(&link.name, i, &link.collision), link.collision.clone()))
            .unzip();
        Self {
            bodies,
            geometry,
            kept: Mutex::new(None),
        }
    }

    /// True when `robot`'s links are those the bodies were built from: the same links
    /// with geometry, names, origins and dilations, and the very same shapes (shared, not
    /// equal copies: a robot loaded again builds its bodies again).
    pub(crate) fn fits(&self, robot: &Robot) -> bool {
        let mut built = self.bodies.iter().zip(&self.geometry);
        robot
            .links()
            .iter()
            .enumerate()
            .filter(|(_, link)| !link.collision.is_empty())
            .all(|(i, link)| {
                built.next().is_some_and(|(body, geometry)| {
                    body.link == i
                        && body.name == link.name
                        && geometry.len() == link.collision.len()
                        && geometry
                            .iter()
                            .zip(&link.collision)
                            .all(|(a, b)| same_geometry(a, b))
                })
            })
            && built.next().is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use loadplan_robot::LoadOptions;
    use loadplan_testkit as tk;

    /// A clone of the robot shares its shapes, so the bodies fit it; the same file loaded
    /// again does not (its shapes are new), nor does a robot with other links.
    #[test]
    fn link_bodies_fit_their_robot_and_its_clones_only() {
        let load = |path: &std::path::Path| Robot::load(path, &LoadOptions::default()).unwrap();
        let robot = load(&tk::loader6_urdf());
        let links = LinkBodies::new(&robot);
        assert!(!links.bodies.is_empty());
        assert!(links.fits(&robot));
        assert!(links.fits(&robot.clone()));
        assert!(!links.fits(&load(&tk::loader6_urdf())));
        let dir = tk::TempDir::new("bodies-fit");
        assert!(!links.fits(&load(&dir.write("rod.urdf", tk::ROD_URDF))));
    }
}
