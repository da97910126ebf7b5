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
//! hull contains every point of the mesh, so clearances are conservative), bounded to at
//! most [`LoadOptions::hull_vertices`](crate::LoadOptions::hull_vertices) vertices and
//! dilated to hold the whole mesh ([`crate::hull`]), or triangle meshes
//! ([`MeshMode::TriMesh`]: exact surface, slower), or convex pieces that hold the mesh
//! surface ([`MeshMode::Decomposed`]: for concave links). Each distinct mesh (file content,
//! scale, mode and hull size) is built once per process, however many links, scenes or
//! regression cases name it.

use crate::Isometry;
use crate::climb::Climbing;
use crate::decompose;
use crate::hull;
use k::nalgebra as na;
pub use loadplan_xacro::packages::{package_folder, package_search_paths};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;
use serde::Serialize;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// How a mesh becomes a collision shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshMode {
    /// The convex hull of the mesh's vertices (default).
    #[default]
    ConvexHull,
    /// The triangles themselves.
    TriMesh,
    /// Convex pieces from an approximate convex decomposition (V-HACD), dilated together
    /// by the radius that makes them hold the whole mesh surface ([`crate::decompose`]):
    /// tighter than one hull where a link is concave.
    Decomposed,
}

impl MeshMode {
    /// Every mode, in the order help texts list them.
    pub const ALL: [MeshMode; 3] = [
        MeshMode::ConvexHull,
        MeshMode::TriMesh,
        MeshMode::Decomposed,
    ];

    /// The mode's name wherever a user gives one (command line, task and scene files,
    /// Python): `convex-hull`, `trimesh` or `decomposed`.
    pub fn name(self) -> &'static str {
        match self {
            MeshMode::ConvexHull => "convex-hull",
            MeshMode::TriMesh => "trimesh",
            MeshMode::Decomposed => "decomposed",
        }
    }

    /// What the mode does, in one line (for help texts).
    pub fn summary(self) -> &'static str {
        match self {
            MeshMode::ConvexHull => "Convex hull of each mesh (fast, conservative)",
            MeshMode::TriMesh => "The triangles themselves (exact surface, slower)",
            MeshMode::Decomposed => {
                "Convex pieces of each mesh (V-HACD), dilated to hold its surface: tighter than \
                 one hull where a link is concave, slower to load"
            }
        }
    }

    /// The mode named `name` (see [`MeshMode::name`]); `convex_hull`, the spelling of
    /// earlier task and scene files, is read as `convex-hull`. Else a message that lists
    /// the names.
    pub fn from_name(name: &str) -> Result<MeshMode, String> {
        if name == "convex_hull" {
            return Ok(MeshMode::ConvexHull);
        }
        MeshMode::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                format!(
                    "\"{name}\": use {}",
                    MeshMode::ALL
                        .map(|m| format!("\"{}\"", m.name()))
                        .join(", ")
                )
            })
    }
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
        /// Distinct vertices (an STL file repeats each vertex for every triangle).
        vertices: usize,
        /// Triangles in the file.
        triangles: usize,
        /// How the mesh became a shape.
        representation: MeshMode,
        /// For a convex hull: its size before and after bounding.
        #[serde(skip_serializing_if = "Option::is_none")]
        hull: Option<HullCounts>,
    },
}

/// One `<visual>` element of a link: what a viewer draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// `T_link_element`: the element's `<origin>`.
    pub origin: Isometry,
    /// Its shape, in the element frame.
    pub geometry: VisualGeometry,
    /// RGBA of its material (each 0 to 1): the element's own `<color>`, else that of the
    /// robot-level `<material>` it names; `None` when neither gives one.
    pub color: Option<[f64; 4]>,
}

/// The shape of a `<visual>` element.
#[derive(Clone, Debug, PartialEq)]
pub enum VisualGeometry {
    /// A box, cylinder, capsule or sphere, as for collision (never a mesh).
    Primitive(ShapeSpec),
    /// A mesh file, scaled per axis.
    Mesh {
        /// The `filename` attribute as written.
        uri: String,
        /// The file it resolves to, or why it does not (an unknown package).
        path: Result<PathBuf, String>,
        /// Per-axis scale.
        scale: [f64; 3],
    },
}

/// The size of a mesh's collision hull.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct HullCounts {
    /// Vertices of the full convex hull.
    pub hull_vertices: usize,
    /// Vertices kept in the hull that is checked (at most the bound).
    pub checked_vertices: usize,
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
    /// The radius `shape` is dilated by (metres): the collision body is every point within
    /// this distance of `shape` (a round convex shape). For a mesh hull, the largest
    /// distance of a mesh vertex outside the (bounded) hull, so the body holds the whole
    /// mesh; 0 for every other shape. Every distance query subtracts it.
    pub dilation: f64,
    /// For a convex polyhedron (a mesh hull): its support map by hill climbing, built
    /// with the hull and shared as it is.
    pub climb: Option<Arc<Climbing>>,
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
            dilation: 0.0,
            climb: None,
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

/// A mesh read from a file, scaled, as distinct vertices and triangles (metres).
#[derive(Clone, Debug)]
pub struct MeshData {
    /// Scaled vertices, each once.
    pub vertices: Vec<Vector>,
    /// Vertex indices of each triangle, wound counter-clockwise seen from outside (the
    /// file's winding, reversed when the scale mirrors the mesh); triangles whose corners
    /// coincide are dropped.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads the mesh at `path` (STL, OBJ or COLLADA, told apart by content and extension),
/// merges its parts, multiplies every vertex by `scale` per axis and merges equal
/// vertices. The error is a sentence saying what is wrong.
pub fn read_mesh(path: &Path, scale: [f64; 3]) -> Result<MeshData, String> {
    let bytes = read_mesh_file(path)?;
    parse_mesh(&bytes, path, scale)
}

fn read_mesh_file(path: &Path) -> Result<Vec<u8>, String> {
    if !path.is_file() {
        return Err(format!("file not found: {}", path.display()));
    }
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// A fast hash for vertex coordinates (the bits of three floats): multiply and rotate,
/// as in the Firefox hasher. Not for untrusted keys where collisions matter; a collision
/// here costs only a comparison.
#[derive(Default)]
struct CoordinateHasher(u64);

impl Hasher for CoordinateHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

thread_local! {
    static IN_MESH_READER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Wraps the process's panic hook so that it stays silent (and, under a fuzzer, does
/// not abort) for the panics of the third-party mesh reader, which [`read_mesh`] catches
/// and reports as errors; every other panic reaches the hook as before. Call once, early
/// (the command-line tool does; so do the fuzz targets).
pub fn quiet_mesh_reader_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_MESH_READER.with(std::cell::Cell::get) {
                previous(info);
            }
        }));
    });
}

/// Parses `bytes` with mesh-loader. Its COLLADA reader panics on some malformed files
/// (an index past its accessor, a reference to nothing): such a panic is caught and
/// reported as a malformed file. Counts that would make it allocate more than the file
/// could hold are refused before it runs (an allocation failure cannot be caught).
fn load_scene(bytes: &[u8], path: &Path) -> Result<mesh_loader::Scene, String> {
    let is_collada = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"))
        || bytes.windows(8).take(4096).any(|w| w == b"<COLLADA");
    if is_collada {
        check_collada_counts(bytes, path)?;
    }
    IN_MESH_READER.with(|f| f.set(true));
    let outcome =
        std::panic::catch_unwind(|| mesh_loader::Loader::default().load_from_slice(bytes, path));
    IN_MESH_READER.with(|f| f.set(false));
    match outcome {
        Ok(Ok(scene)) => Ok(scene),
        Ok(Err(e)) => Err(format!("cannot read {}: {e}", path.display())),
        Err(_) => Err(format!(
            "cannot read {}: the file is malformed (its indices or references do not fit its data); re-export it",
            path.display()
        )),
    }
}

/// Refuses COLLADA `count`, `stride`, `offset` and `set` attributes that claim more than
/// a file of this size can hold (each value needs at least a byte), or more inputs per
/// vertex than COLLADA meshes use (16).
fn check_collada_counts(bytes: &[u8], path: &Path) -> Result<(), String> {
    let text = std::str::from_utf8(bytes).map_err(|_| {
        format!(
            "cannot read {}: a COLLADA file must be UTF-8 text",
            path.display()
        )
    })?;
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| format!("cannot read {}: malformed XML: {e}", path.display()))?;
    for node in doc.descendants().filter(|n| n.is_element()) {
        let at = || doc.text_pos_at(node.range().start).row;
        for (attr, most) in [
            ("count", bytes.len() as u64),
            ("stride", 16),
            ("offset", 15),
            ("set", 15),
        ] {
            if let Some(v) = node.attribute(attr) {
                let n = v.trim().parse::<u64>().map_err(|_| {
                    format!(
                        "{}:{}: {attr}=\"{v}\" is not a whole number",
                        path.display(),
                        at()
                    )
                })?;
                if n > most {
                    return Err(format!(
                        "{}:{}: <{}> {attr}=\"{n}\" is more than the file can hold (at most {most})",
                        path.display(),
                        at(),
                        node.tag_name().name()
                    ));
                }
            }
        }
        // A primitive's indices: count x corners x inputs values.
        if let Some(count) = node
            .attribute("count")
            .and_then(|c| c.trim().parse::<u64>().ok())
            && node.children().any(|c| c.has_tag_name("p"))
        {
            let inputs = node
                .children()
                .filter(|c| c.has_tag_name("input"))
                .filter_map(|c| c.attribute("offset")?.trim().parse::<u64>().ok())
                .max()
                .map_or(1, |m| m + 1);
            if count.saturating_mul(3).saturating_mul(inputs) > bytes.len() as u64 {
                return Err(format!(
                    "{}:{}: <{}> count=\"{count}\" needs more indices than the file holds",
                    path.display(),
                    at(),
                    node.tag_name().name()
                ));
            }
        }
    }
    Ok(())
}

/// The triangles of a binary STL: a file is one when its size is 84 + 50 x the triangle
/// count in bytes 80..84, whatever its first bytes say (many exporters write the
/// solid's name, `solid ...`, into the 80-byte header, which readers that go by the
/// first bytes take for ASCII). `None` for any other file. Applies to files named
/// `.stl` (in any case) and to files whose extension names no other format.
fn binary_stl(bytes: &[u8], path: &Path) -> Option<mesh_loader::Mesh> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(extension.as_deref(), Some("obj" | "dae")) || bytes.len() < 84 {
        return None;
    }
    let count = u32::from_le_bytes(bytes[80..84].try_into().ok()?) as usize;
    if bytes.len() != count.checked_mul(50)?.checked_add(84)? {
        return None;
    }
    let mut mesh = mesh_loader::Mesh::default();
    mesh.vertices.reserve(3 * count);
    mesh.faces.reserve(count);
    for (t, record) in bytes[84..].chunks_exact(50).enumerate() {
        for corner in 0..3 {
            let at = 12 + 12 * corner;
            mesh.vertices.push(std::array::from_fn(|k| {
                let b = &record[at + 4 * k..at + 4 * k + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            }));
        }
        let first = 3 * t as u32;
        mesh.faces.push([first, first + 1, first + 2]);
    }
    Some(mesh)
}

fn parse_mesh(bytes: &[u8], path: &Path, scale: [f64; 3]) -> Result<MeshData, String> {
    let meshes = match binary_stl(bytes, path) {
        Some(mesh) => vec![mesh],
        None => load_scene(bytes, path)?.meshes,
    };
    let mut vertices = Vec::new();
    let mut index: HashMap<[u64; 3], u32, std::hash::BuildHasherDefault<CoordinateHasher>> =
        HashMap::default();
    let mut triangles = Vec::new();
    let mirrored = scale[0] * scale[1] * scale[2] < 0.0;
    for mesh in &meshes {
        let mut local = Vec::with_capacity(mesh.vertices.len());
        for v in &mesh.vertices {
            let p = Vector::new(
                f64::from(v[0]) * scale[0],
                f64::from(v[1]) * scale[1],
                f64::from(v[2]) * scale[2],
            );
            if !p.is_finite() {
                return Err(format!("{} holds a non-finite vertex", path.display()));
            }
            let key = [p.x, p.y, p.z].map(|c| (c + 0.0).to_bits());
            let next = u32::try_from(vertices.len())
                .map_err(|_| format!("{} has too many vertices", path.display()))?;
            let id = *index.entry(key).or_insert_with(|| {
                vertices.push(p);
                next
            });
            local.push(id);
        }
        for f in &mesh.faces {
            let corner = |k: usize| {
                local.get(f[k] as usize).copied().ok_or_else(|| {
                    format!(
                        "{}: a face refers to vertex {}, beyond the {} vertices",
                        path.display(),
                        f[k],
                        local.len()
                    )
                })
            };
            let t = [corner(0)?, corner(1)?, corner(2)?];
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                continue;
            }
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

/// The collision shape of a mesh: its bounded convex hull (at most `hull_vertices`
/// vertices) with the dilation that makes it hold every vertex, or its triangles.
#[derive(Clone)]
pub struct MeshShape {
    /// The parry shape (a convex polyhedron, a triangle mesh, or a compound of convex
    /// pieces).
    pub shape: SharedShape,
    /// See [`CollisionGeometry::dilation`].
    pub dilation: f64,
    /// Distinct vertices of the mesh.
    pub vertices: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// For a hull: its size before and after bounding.
    pub hull: Option<HullCounts>,
    /// What it became: the mode asked for, or the convex hull where convex pieces would
    /// need more than [`decompose::MAX_DILATION`] to hold the mesh.
    pub representation: MeshMode,
    /// See [`CollisionGeometry::climb`].
    pub climb: Option<Arc<Climbing>>,
}

/// Builds the collision shape of `mesh`; the error names what is wrong with it (`what`
/// names the mesh).
pub fn mesh_shape(
    mesh: &MeshData,
    mode: MeshMode,
    hull_vertices: usize,
    what: &str,
) -> Result<MeshShape, String> {
    let (shape, dilation, hull) = match mode {
        MeshMode::ConvexHull => {
            let hull = hull::bounded_hull(&mesh.vertices, hull_vertices).ok_or_else(|| {
                format!("{what} is degenerate: its vertices span no area, so it has no convex hull")
            })?;
            let counts = HullCounts {
                hull_vertices: hull.full_vertices,
                checked_vertices: hull.points.len(),
            };
            let shape = SharedShape::convex_mesh(hull.points, &hull.triangles)
                .ok_or_else(|| format!("{what}: its convex hull is not a valid polyhedron"))?;
            (shape, hull.dilation, Some(counts))
        }
        MeshMode::TriMesh => (
            SharedShape::trimesh(mesh.vertices.clone(), mesh.triangles.clone())
                .map_err(|e| format!("{what} is not a valid triangle mesh: {e}"))?,
            0.0,
            None,
        ),
        MeshMode::Decomposed => match decompose::pieces(&mesh.vertices, &mesh.triangles) {
            Some((shape, dilation)) => (shape, dilation, None),
            // Open or inner surfaces the pieces do not follow: the hull holds them.
            None => return mesh_shape(mesh, MeshMode::ConvexHull, hull_vertices, what),
        },
    };
    let climb = shape
        .as_convex_polyhedron()
        .map(|hull| Arc::new(Climbing::new(hull)));
    Ok(MeshShape {
        climb,
        shape,
        dilation,
        vertices: mesh.vertices.len(),
        triangles: mesh.triangles.len(),
        hull,
        representation: mode,
    })
}

/// A mesh's identity for the process-wide cache: its file's content (hash and length),
/// the scale, the mode and the hull bound.
#[derive(Clone, PartialEq, Eq, Hash)]
struct MeshKey {
    content: u64,
    length: usize,
    scale: [u64; 3],
    mode: MeshMode,
    hull_vertices: usize,
}

/// Every mesh shape built in this process.
fn built_meshes() -> &'static Mutex<HashMap<MeshKey, MeshShape>> {
    static BUILT: OnceLock<Mutex<HashMap<MeshKey, MeshShape>>> = OnceLock::new();
    BUILT.get_or_init(Default::default)
}

/// Forgets every mesh built so far in this process, so the next load builds again (for
/// benchmarks of loading; a changed file is never mistaken for the old one, as the cache
/// is keyed by content).
pub fn clear_mesh_cache() {
    built_meshes()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clear();
}

/// Builds the collision element for a mesh file: reads it, scales it and makes a bounded
/// convex hull or a triangle mesh of it. A file whose content, scale, mode and bound were
/// built before in this process is not read again beyond its bytes.
pub fn load_mesh(
    name: Option<String>,
    origin: Isometry,
    uri: &str,
    path: &Path,
    scale: [f64; 3],
    mode: MeshMode,
    hull_vertices: usize,
) -> Result<CollisionGeometry, String> {
    let bytes = read_mesh_file(path)?;
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut hasher);
    let key = MeshKey {
        content: hasher.finish(),
        length: bytes.len(),
        scale: scale.map(f64::to_bits),
        mode,
        hull_vertices,
    };
    let cached = built_meshes()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&key)
        .cloned();
    let built = match cached {
        Some(built) => built,
        None => {
            let mesh = parse_mesh(&bytes, path, scale)?;
            let built = mesh_shape(&mesh, mode, hull_vertices, &path.display().to_string())?;
            built_meshes()
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .insert(key, built.clone());
            built
        }
    };
    Ok(CollisionGeometry {
        name,
        origin,
        spec: ShapeSpec::Mesh {
            uri: uri.to_string(),
            path: path.to_path_buf(),
            scale,
            vertices: built.vertices,
            triangles: built.triangles,
            representation: built.representation,
            hull: built.hull,
        },
        shape: built.shape,
        dilation: built.dilation,
        climb: built.climb,
    })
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
        return package_folder(package, package_paths)
            .map(|found| found.join(relative))
            .ok_or_else(|| UnresolvedPackage {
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
