//! Collision geometry: URDF `<collision>` elements as parry shapes.
//!
//! This is the one module where URDF conventions meet parry's:
//! - a URDF cylinder (and capsule) runs along the z axis of its element frame, a parry
//!   cylinder along y: [`CollisionGeometry::shape_in_link`] adds the rotation that maps
//!   parry's y onto URDF's z;
//! - a mesh is scaled per axis by `scale` before anything else;
//! - the element's `<origin>` places the element frame in the link frame.
//!
//! Meshes become convex hulls by default ([`MeshMode::ConvexHull`]: fast queries, and the
//! hull contains every point of the mesh, so clearances are conservative), or triangle
//! meshes ([`MeshMode::TriMesh`]: exact surface, slower).

use crate::model::Isometry;
use k::nalgebra as na;
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How a mesh becomes a collision shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshMode {
    /// The convex hull of the mesh's vertices (default).
    #[default]
    ConvexHull,
    /// The triangles themselves.
    TriMesh,
}

/// What a `<collision>` element describes, with its dimensions in metres, in the element
/// frame (the frame its `<origin>` places in the link).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ShapeSpec {
    /// A box centred on the element frame; `size` is the full extent along x, y, z.
    Box {
        /// Full extents along x, y, z.
        size: [f64; 3],
    },
    /// A cylinder centred on the element frame, its axis along z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length along z.
        length: f64,
    },
    /// A capsule centred on the element frame: a cylinder of `length` along z with
    /// hemispherical caps of `radius` at both ends.
    Capsule {
        /// Radius of the cylinder and the caps.
        radius: f64,
        /// Length of the cylindrical part along z.
        length: f64,
    },
    /// A cone centred on the element frame, its axis along z, apex at `+length / 2`
    /// (MoveIt scenes have cones; URDF does not).
    Cone {
        /// Radius of the base.
        radius: f64,
        /// Full length along z.
        length: f64,
    },
    /// A sphere centred on the element frame.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A triangle mesh from a file, scaled per axis.
    Mesh {
        /// The `filename` attribute as written.
        uri: String,
        /// The file it resolved to.
        path: PathBuf,
        /// Per-axis scale applied to the vertices.
        scale: [f64; 3],
        /// Vertices in the file.
        vertices: usize,
        /// Triangles in the file.
        triangles: usize,
        /// How the mesh became a shape.
        representation: MeshMode,
    },
}

/// One collision element of a link.
#[derive(Clone)]
pub struct CollisionGeometry {
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// `T_link_element`: the element's `<origin>`.
    pub origin: Isometry,
    /// The element's shape and dimensions, as written.
    pub spec: ShapeSpec,
    /// The parry shape in parry's own convention; place it with
    /// [`CollisionGeometry::shape_in_link`].
    pub shape: SharedShape,
    /// How far (metres) the geometry as written may reach outside `shape`: for a convex
    /// hull, the largest distance of a mesh vertex outside the computed hull (rounding in
    /// the hull construction, micrometres at most); 0 for every other shape. A
    /// conservative distance query subtracts it.
    pub hull_excess: f64,
}

impl std::fmt::Debug for CollisionGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionGeometry")
            .field("name", &self.name)
            .field("origin", &self.origin)
            .field("spec", &self.spec)
            .finish_non_exhaustive()
    }
}

impl CollisionGeometry {
    /// A collision element from a primitive spec (anything but [`ShapeSpec::Mesh`], which
    /// [`load_mesh`] builds).
    ///
    /// # Panics
    /// On a mesh spec, or on non-positive dimensions (the loader checks them first).
    pub fn primitive(name: Option<String>, origin: Isometry, spec: ShapeSpec) -> Self {
        let shape = match spec {
            ShapeSpec::Box { size } => {
                SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
            }
            ShapeSpec::Cylinder { radius, length } => SharedShape::cylinder(length / 2.0, radius),
            ShapeSpec::Capsule { radius, length } => SharedShape::capsule_z(length / 2.0, radius),
            ShapeSpec::Cone { radius, length } => SharedShape::cone(length / 2.0, radius),
            ShapeSpec::Sphere { radius } => SharedShape::ball(radius),
            ShapeSpec::Mesh { .. } => panic!("meshes are built by load_mesh"),
        };
        Self {
            name,
            origin,
            spec,
            shape,
            hull_excess: 0.0,
        }
    }

    /// `T_link_shape`: where parry's shape frame sits in the link frame. For a cylinder
    /// (or cone) this is the element's origin followed by a +90 degree rotation about x,
    /// which carries parry's axis (y) onto the URDF axis (z); for every other shape it is
    /// the element's origin.
    pub fn shape_in_link(&self) -> Isometry {
        match self.spec {
            ShapeSpec::Cylinder { .. } | ShapeSpec::Cone { .. } => {
                self.origin
                    * na::UnitQuaternion::from_axis_angle(
                        &na::Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    )
            }
            _ => self.origin,
        }
    }
}

impl CollisionGeometry {
    /// Points in the link frame and a radius that together cover the geometry: every
    /// point of the shape lies within `radius` of the convex hull of the points. A convex
    /// function of position (a distance to a point or a line) is therefore largest over
    /// the shape at most `radius` beyond its largest value over the points. Boxes give
    /// their corners; cylinders and cones a circumscribed 16-gon at each end; spheres and
    /// capsules their centres with their radius; meshes their vertices (a hull adds its
    /// [`CollisionGeometry::hull_excess`]).
    pub fn covering_points(&self) -> (Vec<na::Point3<f64>>, f64) {
        let local: (Vec<na::Point3<f64>>, f64) = match &self.spec {
            ShapeSpec::Box { size } => {
                let h = size.map(|s| s / 2.0);
                let mut corners = Vec::with_capacity(8);
                for x in [-h[0], h[0]] {
                    for y in [-h[1], h[1]] {
                        for z in [-h[2], h[2]] {
                            corners.push(na::Point3::new(x, y, z));
                        }
                    }
                }
                (corners, 0.0)
            }
            ShapeSpec::Cylinder { radius, length } | ShapeSpec::Cone { radius, length } => {
                const SIDES: usize = 16;
                let circumradius = radius / (std::f64::consts::PI / SIDES as f64).cos();
                let mut points = Vec::with_capacity(2 * SIDES);
                for z in [-length / 2.0, length / 2.0] {
                    for k in 0..SIDES {
                        let a = std::f64::consts::TAU * k as f64 / SIDES as f64;
                        points.push(na::Point3::new(
                            circumradius * a.cos(),
                            circumradius * a.sin(),
                            z,
                        ));
                    }
                }
                (points, 0.0)
            }
            ShapeSpec::Capsule { radius, length } => (
                vec![
                    na::Point3::new(0.0, 0.0, -length / 2.0),
                    na::Point3::new(0.0, 0.0, length / 2.0),
                ],
                *radius,
            ),
            ShapeSpec::Sphere { radius } => (vec![na::Point3::origin()], *radius),
            ShapeSpec::Mesh { .. } => {
                let vertices: &[Vector] = if let Some(hull) = self.shape.as_convex_polyhedron() {
                    hull.points()
                } else if let Some(mesh) = self.shape.as_trimesh() {
                    mesh.vertices()
                } else {
                    unreachable!("meshes are hulls or triangle meshes")
                };
                let points = vertices
                    .iter()
                    .map(|v| na::Point3::new(v.x, v.y, v.z))
                    .collect();
                // Mesh vertices are in the parry shape frame, which is the element frame.
                (points, self.hull_excess)
            }
        };
        // Cylinder and cone points are written in the element frame (z axis) above;
        // everything is placed by the element's origin.
        (
            local.0.into_iter().map(|p| self.origin * p).collect(),
            local.1,
        )
    }
}

/// A mesh read from a file, scaled, as vertices and triangles (metres).
#[derive(Clone, Debug)]
pub struct MeshData {
    /// Scaled vertices.
    pub vertices: Vec<Vector>,
    /// Vertex indices of each triangle, wound counter-clockwise seen from outside (the
    /// file's winding, reversed when the scale mirrors the mesh).
    pub triangles: Vec<[u32; 3]>,
}

/// Reads the mesh at `path` (STL, OBJ or COLLADA, told apart by content and extension),
/// merges its parts and multiplies every vertex by `scale` per axis. The error is a
/// sentence saying what is wrong.
pub fn read_mesh(path: &Path, scale: [f64; 3]) -> Result<MeshData, String> {
    if !path.is_file() {
        return Err(format!("file not found: {}", path.display()));
    }
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mirrored = scale[0] * scale[1] * scale[2] < 0.0;
    for mesh in &scene.meshes {
        let first = u32::try_from(vertices.len()).map_err(|_| "too many vertices".to_string())?;
        for v in &mesh.vertices {
            let p = Vector::new(
                f64::from(v[0]) * scale[0],
                f64::from(v[1]) * scale[1],
                f64::from(v[2]) * scale[2],
            );
            if !p.is_finite() {
                return Err(format!("{} holds a non-finite vertex", path.display()));
            }
            vertices.push(p);
        }
        for f in &mesh.faces {
            let t = [f[0] + first, f[1] + first, f[2] + first];
            triangles.push(if mirrored { [t[0], t[2], t[1]] } else { t });
        }
    }
    if triangles.is_empty() {
        return Err(format!("{} holds no triangles", path.display()));
    }
    Ok(MeshData {
        vertices,
        triangles,
    })
}

/// Builds the collision element for a mesh file: reads it, scales it and makes a convex
/// hull or a triangle mesh of it.
pub fn load_mesh(
    name: Option<String>,
    origin: Isometry,
    uri: &str,
    path: &Path,
    scale: [f64; 3],
    mode: MeshMode,
) -> Result<CollisionGeometry, String> {
    let mesh = read_mesh(path, scale)?;
    let (shape, hull_excess) = match mode {
        MeshMode::ConvexHull => {
            let hull = SharedShape::convex_hull(&mesh.vertices).ok_or_else(|| {
                format!(
                    "{} is degenerate: its vertices span no area, so it has no convex hull",
                    path.display()
                )
            })?;
            let excess = hull_excess(&hull, &mesh.vertices);
            (hull, excess)
        }
        MeshMode::TriMesh => (
            SharedShape::trimesh(mesh.vertices.clone(), mesh.triangles.clone())
                .map_err(|e| format!("{} is not a valid triangle mesh: {e}", path.display()))?,
            0.0,
        ),
    };
    Ok(CollisionGeometry {
        name,
        origin,
        spec: ShapeSpec::Mesh {
            uri: uri.to_string(),
            path: path.to_path_buf(),
            scale,
            vertices: mesh.vertices.len(),
            triangles: mesh.triangles.len(),
            representation: mode,
        },
        shape,
        hull_excess,
    })
}

/// The largest distance of any of `vertices` outside `hull` (metres): the rounding of the
/// hull construction, which a conservative query adds back.
pub fn hull_excess(hull: &SharedShape, vertices: &[Vector]) -> f64 {
    vertices
        .iter()
        .map(|v| hull.distance_to_local_point(*v, true))
        .fold(0.0, f64::max)
}

/// Why a mesh URI could not be resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnresolvedPackage {
    /// The package named by `package://NAME/...`.
    pub package: String,
    /// The search paths tried, in order.
    pub searched: Vec<PathBuf>,
}

/// Resolves a mesh `filename` as ROS does: `package://NAME/rest` against the search
/// paths (a search path may be the package folder itself, hold it directly, or hold it a
/// few levels down; a package folder is recognised by its name or by the `<name>` in its
/// `package.xml`), `file://PATH`, and plain paths, relative ones against the URDF's folder.
pub fn resolve_mesh_uri(
    uri: &str,
    urdf_dir: &Path,
    package_paths: &[PathBuf],
) -> Result<PathBuf, UnresolvedPackage> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, relative) = rest.split_once('/').unwrap_or((rest, ""));
        for dir in package_paths {
            if let Some(found) = find_package(dir, package, 3) {
                return Ok(found.join(relative));
            }
        }
        return Err(UnresolvedPackage {
            package: package.to_string(),
            searched: package_paths.to_vec(),
        });
    }
    let plain = uri.strip_prefix("file://").unwrap_or(uri);
    let path = Path::new(plain);
    Ok(if path.is_absolute() {
        path.to_path_buf()
    } else {
        urdf_dir.join(path)
    })
}

/// The search paths in `ROS_PACKAGE_PATH` (colon separated), in order.
pub fn ros_package_path() -> Vec<PathBuf> {
    std::env::var_os("ROS_PACKAGE_PATH")
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

fn find_package(dir: &Path, package: &str, depth: u32) -> Option<PathBuf> {
    if is_package(dir, package) {
        return Some(dir.to_path_buf());
    }
    let direct = dir.join(package);
    if direct.is_dir() {
        return Some(direct);
    }
    if depth == 0 {
        return None;
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    subdirs
        .iter()
        .find_map(|sub| find_package(sub, package, depth - 1))
}

fn is_package(dir: &Path, package: &str) -> bool {
    if dir.file_name().is_some_and(|n| n == package) {
        return true;
    }
    let Ok(manifest) = std::fs::read_to_string(dir.join("package.xml")) else {
        return false;
    };
    roxmltree::Document::parse(&manifest).is_ok_and(|doc| {
        doc.root_element()
            .children()
            .any(|c| c.has_tag_name("name") && c.text().map(str::trim) == Some(package))
    })
}
