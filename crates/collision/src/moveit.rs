//! MoveIt's `.scene` text format.
//!
//! A name line; then objects, each starting with `* ID` (the rest of the line). The new
//! format follows it with the object's pose (`x y z`, then `qx qy qz qw`) before the
//! number of shapes; the old format has the number of shapes right away (told apart by
//! whether the line after `* ID` contains a space). Each shape: a type line (`box`,
//! `sphere`, `cylinder`, `cone`, `mesh`); its dimensions (`box sx sy sz` full extents;
//! `sphere r`; `cylinder r length` and `cone r length`, radius first, length along z;
//! `mesh V T` then V vertex lines `x y z` and T triangle lines `i j k`); the shape's pose
//! (`x y z`, then `qx qy qz qw`, relative to the object's pose); and a colour line
//! `r g b a`. The new format then has a subframe count and that many `NAME` + pose
//! entries (read and ignored). A line `.` ends the scene. Meshes become convex hulls (a
//! flat mesh, such as a plate, a flat hull).

use crate::scene::{Object, Scene, ShapeDims, shape};
use loadplan_robot::geometry::{CollisionGeometry, MeshData, MeshMode, ShapeSpec, mesh_shape};
use loadplan_robot::hull::DEFAULT_HULL_VERTICES;
use loadplan_robot::{FileError, Isometry, Location, nalgebra as na};
use parry3d_f64::math::Vector;
use std::path::Path;

struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    next: usize,
    path: &'a Path,
}

impl<'a> Lines<'a> {
    fn error(&self, line: usize, message: String) -> FileError {
        FileError::Parse {
            at: Location::new(self.path, u32::try_from(line).ok()),
            message,
        }
    }

    /// The next non-empty line and its number; an error at the end of the file.
    fn line(&mut self, expected: &str) -> Result<(usize, &'a str), FileError> {
        let found = self.lines.get(self.next).copied();
        self.next += 1;
        found.ok_or_else(|| {
            let last = self.lines.last().map_or(1, |l| l.0);
            self.error(last, format!("the file ends where {expected} was expected"))
        })
    }

    fn peek(&self) -> Option<(usize, &'a str)> {
        self.lines.get(self.next).copied()
    }

    /// The next line as exactly `n` finite numbers.
    fn numbers(&mut self, n: usize, expected: &str) -> Result<(usize, Vec<f64>), FileError> {
        let (line, text) = self.line(expected)?;
        let values: Vec<f64> = text
            .split_whitespace()
            .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| self.error(line, format!("expected {expected}, got '{text}'")))?;
        if values.len() != n {
            return Err(self.error(
                line,
                format!("expected {expected} ({n} numbers), got '{text}'"),
            ));
        }
        Ok((line, values))
    }

    fn pose(&mut self, what: &str) -> Result<Isometry, FileError> {
        let (_, p) = self.numbers(3, &format!("the {what} position 'x y z'"))?;
        let (line, q) = self.numbers(4, &format!("the {what} orientation 'qx qy qz qw'"))?;
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(self.error(
                line,
                format!("the quaternion has norm {norm}: give a unit quaternion 'qx qy qz qw'"),
            ));
        }
        Ok(Isometry::from_parts(
            na::Translation3::new(p[0], p[1], p[2]),
            na::UnitQuaternion::from_quaternion(na::Quaternion::new(q[3], q[0], q[1], q[2])),
        ))
    }
}

/// Parses a `.scene` text; `path` names it in messages.
pub fn parse(text: &str, path: &Path) -> Result<Scene, FileError> {
    let mut lines = Lines {
        lines: text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty())
            .collect(),
        next: 0,
        path,
    };
    let (_, name) = lines.line("the scene name")?;
    let mut obstacles = Vec::new();
    loop {
        let (line, text) = lines.line("'* ID' or '.'")?;
        if text == "." {
            break;
        }
        let Some(id) = text.strip_prefix('*').map(str::trim) else {
            return Err(lines.error(line, format!("expected '* ID' or '.', got '{text}'")));
        };
        let new_format = lines
            .peek()
            .is_some_and(|(_, l)| l.contains(char::is_whitespace));
        let object_pose = if new_format {
            lines.pose("object")?
        } else {
            Isometry::identity()
        };
        let (count_line, count) = lines.line("the number of shapes")?;
        let count: usize = count.parse().map_err(|_| {
            lines.error(
                count_line,
                format!("expected the number of shapes, got '{count}'"),
            )
        })?;
        let mut geometry = Vec::new(); // not by the count: the file may claim more than it holds
        for _ in 0..count {
            geometry.push(parse_shape(&mut lines, object_pose, id)?);
        }
        if new_format {
            let (line, n) = lines.line("the number of subframes")?;
            let n: usize = n.parse().map_err(|_| {
                lines.error(line, format!("expected the number of subframes, got '{n}'"))
            })?;
            for _ in 0..n {
                lines.line("a subframe name")?;
                lines.pose("subframe")?;
            }
        }
        obstacles.push(Object {
            name: id.to_string(),
            geometry,
        });
    }
    let scene = Scene {
        source: path.to_path_buf(),
        name: name.to_string(),
        margin: 0.0,
        robot_pose: Isometry::identity(),
        obstacles,
        attached: Vec::new(),
        allowed: Vec::new(),
        matrix_allowed: Vec::new(),
        root_frames: Vec::new(),
        notes: Vec::new(),
    };
    scene.check_names()?;
    Ok(scene)
}

fn parse_shape(
    lines: &mut Lines<'_>,
    object_pose: Isometry,
    id: &str,
) -> Result<CollisionGeometry, FileError> {
    let (type_line, kind) = lines.line("a shape type")?;
    let kind = kind.to_string();
    let invalid_at = |line: usize| {
        let path = lines.path.to_path_buf();
        move |message: String| FileError::Parse {
            at: Location::new(&path, u32::try_from(line).ok()),
            message: format!("object '{id}': {message}"),
        }
    };
    match kind.as_str() {
        "box" | "sphere" | "cylinder" | "cone" => {
            let n = match kind.as_str() {
                "box" => 3,
                "sphere" => 1,
                _ => 2,
            };
            let (dims_line, d) = lines.numbers(n, &format!("the {kind} dimensions"))?;
            let pose = object_pose * lines.pose("shape")?;
            lines.numbers(4, "the colour 'r g b a'")?;
            let dims = match kind.as_str() {
                "box" => ShapeDims {
                    size: Some([d[0], d[1], d[2]]),
                    ..ShapeDims::default()
                },
                "sphere" => ShapeDims {
                    radius: Some(d[0]),
                    ..ShapeDims::default()
                },
                _ => ShapeDims {
                    radius: Some(d[0]),
                    length: Some(d[1]),
                    ..ShapeDims::default()
                },
            };
            shape(&kind, dims, pose, Path::new("."), &invalid_at(dims_line))
        }
        "mesh" => {
            let (counts_line, counts) = lines.numbers(2, "the mesh sizes 'V T'")?;
            let (v, t) = (counts[0] as usize, counts[1] as usize);
            if counts[0].fract() != 0.0 || counts[1].fract() != 0.0 || counts[0] < 3.0 || counts[1] < 1.0 {
                return Err(invalid_at(counts_line)(format!(
                    "a mesh needs whole counts of at least 3 vertices and 1 triangle, got '{} {}'",
                    counts[0], counts[1]
                )));
            }
            // No allocation by the counts: a file may claim more than it holds.
            let mut vertices = Vec::new();
            for _ in 0..v {
                let (_, p) = lines.numbers(3, "a vertex 'x y z'")?;
                vertices.push(Vector::new(p[0], p[1], p[2]));
            }
            let mut triangles = Vec::new();
            for _ in 0..t {
                let (line, tri) = lines.numbers(3, "a triangle 'i j k'")?;
                if tri.iter().any(|&i| i < 0.0 || i.fract() != 0.0 || i as usize >= v) {
                    return Err(invalid_at(line)(format!("triangle indices must be vertex numbers 0..{}", v - 1)));
                }
                triangles.push([tri[0] as u32, tri[1] as u32, tri[2] as u32]);
            }
            let pose = object_pose * lines.pose("shape")?;
            lines.numbers(4, "the colour 'r g b a'")?;
            inline_mesh(id, vertices, triangles, pose, lines.path).map_err(invalid_at(counts_line))
        }
        other => Err(lines.error(type_line, format!("object '{id}': unknown shape type '{other}': use box, sphere, cylinder, cone or mesh"))),
    }
}

/// A mesh given inline in a scene file (object `id`, placed at `origin`) as its convex
/// hull, which contains the mesh; a flat mesh (a plate) gives a flat hull.
pub(crate) fn inline_mesh(
    id: &str,
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    origin: Isometry,
    path: &Path,
) -> Result<CollisionGeometry, String> {
    let mesh = MeshData {
        vertices,
        triangles,
    };
    let built = mesh_shape(
        &mesh,
        MeshMode::ConvexHull,
        DEFAULT_HULL_VERTICES,
        "the mesh",
    )?;
    Ok(CollisionGeometry {
        name: None,
        origin,
        spec: ShapeSpec::Mesh {
            uri: format!("{id} (inline)"),
            path: path.to_path_buf(),
            scale: [1.0; 3],
            vertices: built.vertices,
            triangles: built.triangles,
            representation: MeshMode::ConvexHull,
            hull: built.hull,
        },
        shape: built.shape,
        dilation: built.dilation,
        climb: built.climb,
    })
}
