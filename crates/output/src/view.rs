//! The 3D view: one self-contained HTML page that plays a trajectory of a robot in its
//! scene, with the clearance the check found.
//!
//! The page carries everything inline: three.js (a bundle of the parts it uses, see
//! `view/README.md`), its own script, and the data written here. Poses are sampled in
//! frames (every [`FRAME_STEP`] and at every time that matters: keys, the nearest
//! approach, the ends of collision intervals) and the page interpolates between them
//! (positions linearly, rotations by slerp). At each frame the data hold the nearest
//! pair, its distance and its witness points, measured exactly at that configuration.
//!
//! Frames: everything is in the world (scene) frame, z up, metres. Link poses are
//! `T_world_link`; the shapes of a link, and of an object attached to it, are placed in
//! the link frame; obstacles in the world frame.

use loadplan_collision::{CheckReport, CollisionWorld, Scene};
use loadplan_robot::geometry::{MeshData, read_mesh};
use loadplan_robot::{CollisionGeometry, Isometry, ShapeSpec, VisualGeometry, nalgebra as na};
use loadplan_trajectory::Trajectory;
use parry3d_f64::shape::SharedShape;
use serde::Serialize;

/// three.js r187, the parts the page uses, minified (made by `view/bundle-three.sh`).
const THREE: &str = include_str!("../view/three.min.js");
/// The page's own script.
const APP: &str = include_str!("../view/app.js");
/// The page's style sheet.
const STYLE: &str = include_str!("../view/style.css");
/// The page's body: controls, the canvas, the clearance chart.
const BODY: &str = include_str!("../view/body.html");

/// The most triangles of visual meshes, and of collision meshes as drawn, a page
/// carries: above it, each of those meshes is reduced by merging the vertices that share
/// a cell of a grid (the cell grows until the total fits), and the page says so. The
/// checked hulls are never reduced.
pub const TRIANGLE_BUDGET: usize = 300_000;

/// The longest time between two frames of the page, seconds.
pub const FRAME_STEP: f64 = 0.02;

/// What a page shows.
pub struct ViewInput<'a> {
    /// The page's title.
    pub title: &'a str,
    /// The robot in its scene, as checked.
    pub world: &'a CollisionWorld<'a>,
    /// The scene of `world` (obstacles in the world frame, attached objects).
    pub scene: &'a Scene,
    /// The motion, one position per active joint.
    pub trajectory: &'a Trajectory,
    /// `T_tip_tcp`: the TCP whose path is drawn.
    pub tool: Isometry,
    /// Named times to mark with a frame at the TCP (keys), seconds.
    pub keys: &'a [(String, f64)],
    /// The check of `trajectory` in `world`: its nearest approach and collision intervals.
    pub check: &'a CheckReport,
}

/// A written page, what it had to leave out or change (a visual mesh that could not be
/// read, a reduction of large meshes: each also shown on the page), and the clearance it
/// shows.
pub struct Page {
    /// The HTML document.
    pub html: String,
    /// Sentences on what was left out or reduced.
    pub notes: Vec<String>,
    /// The nearest pair's signed distance (m) at each frame's time (s).
    pub clearance: Vec<(f64, f64)>,
}

/// A triangle mesh: vertices (m) and counter-clockwise triangles.
type Triangles = (Vec<[f64; 3]>, Vec<[u32; 3]>);

#[derive(Serialize)]
struct MeshJson {
    /// `T_frame_mesh` as `[x, y, z, qx, qy, qz, qw]`.
    pose: [f64; 7],
    /// Corner of the vertices' box; each vertex is `min + size * q / 65535` per axis.
    min: [f64; 3],
    size: [f64; 3],
    /// Base64 of little-endian `u16` triples.
    positions: String,
    /// Base64 of little-endian indices, `u32` when `wide`, else `u16`.
    indices: String,
    wide: bool,
}

#[derive(Serialize)]
struct BodyJson {
    name: String,
    /// "link", "attached" or "obstacle".
    kind: &'static str,
    /// For links and attached objects: the index of the link among the frames' links.
    link: Option<usize>,
    visual: Vec<MeshJson>,
    collision: Vec<MeshJson>,
    checked: Vec<MeshJson>,
    /// RGBA of the first visual with a colour.
    color: Option<[f64; 4]>,
    /// The largest dilation of a checked hull, metres.
    dilation: f64,
}

#[derive(Serialize)]
struct FramesJson {
    /// Names of the links whose poses the frames hold.
    links: Vec<String>,
    t: Vec<f64>,
    /// Per frame, per link: `T_world_link` as 7 numbers.
    poses: Vec<f64>,
    /// Per frame: TCP position, world frame.
    tcp: Vec<f64>,
    /// Per frame: the smallest distance of any checked pair, metres.
    clearance: Vec<f64>,
    /// Per frame: index of the nearest pair in `pairs`, or -1.
    nearest: Vec<i64>,
    /// Per frame: its witness points, 6 numbers (world frame).
    witness: Vec<f64>,
    pairs: Vec<[String; 2]>,
}

#[derive(Serialize)]
struct KeyJson {
    name: String,
    t: f64,
    /// `T_world_tcp` there.
    pose: [f64; 7],
}

#[derive(Serialize)]
struct IntervalJson {
    t_start: f64,
    t_end: f64,
    pair: [String; 2],
    min_distance: f64,
    at_time: f64,
}

#[derive(Serialize)]
struct CheckJson {
    clear: bool,
    certified: bool,
    min_clearance: f64,
    min_measured: f64,
    at_time: f64,
    pair: [String; 2],
    margin: f64,
    collisions: Vec<IntervalJson>,
}

#[derive(Serialize)]
struct DataJson<'a> {
    title: &'a str,
    start: f64,
    duration: f64,
    bodies: Vec<BodyJson>,
    frames: FramesJson,
    keys: Vec<KeyJson>,
    check: CheckJson,
    notes: &'a [String],
}

/// The bodies the page draws (links with geometry or a carried object, attached objects,
/// obstacles), their visual and collision meshes reduced and encoded, and the links whose
/// frames the frames place, in order. What cannot be shown is said in `notes`.
fn bodies_of(
    robot: &loadplan_robot::Robot,
    scene: &Scene,
    notes: &mut Vec<String>,
) -> (Vec<BodyJson>, Vec<usize>) {
    let mut bodies = Vec::new();
    let mut frame_links: Vec<usize> = Vec::new();
    // Meshes to draw, by body, with their pose in the body's frame, encoded once the
    // large ones are reduced.
    let mut visual_meshes: Vec<(usize, Isometry, Triangles)> = Vec::new();
    let mut collision_meshes: Vec<(usize, Isometry, Triangles)> = Vec::new();
    let mut add = |bodies: &mut Vec<BodyJson>,
                   name: &str,
                   kind: &'static str,
                   link: Option<usize>,
                   geometry: &[CollisionGeometry],
                   color: Option<[f64; 4]>,
                   notes: &mut Vec<String>| {
        let body = bodies.len();
        let (collision, checked, dilation) = geometry_meshes(geometry, notes);
        collision_meshes.extend(collision.into_iter().map(|(pose, t)| (body, pose, t)));
        bodies.push(BodyJson {
            name: name.to_string(),
            kind,
            link,
            visual: Vec::new(),
            collision: Vec::new(),
            checked,
            color,
            dilation,
        });
    };
    for (index, link) in robot.links().iter().enumerate() {
        let carries = scene.attached.iter().any(|a| a.link == link.name);
        if link.collision.is_empty() && link.visual.is_empty() && !carries {
            continue;
        }
        frame_links.push(index);
        // A link shows all its visuals or, when one cannot be read, its collision
        // geometry.
        let visuals: Result<Vec<Triangles>, String> = link
            .visual
            .iter()
            .map(|v| visual_triangles(&v.geometry))
            .collect();
        match visuals {
            Ok(triangles) => visual_meshes.extend(
                link.visual
                    .iter()
                    .zip(triangles)
                    .map(|(v, t)| (bodies.len(), v.origin, t)),
            ),
            Err(why) => notes.push(format!(
                "link '{}': a visual cannot be shown ({why}); its collision geometry is shown instead",
                link.name
            )),
        }
        let color = link.visual.iter().find_map(|v| v.color);
        let at = Some(frame_links.len() - 1);
        add(
            &mut bodies,
            &link.name,
            "link",
            at,
            &link.collision,
            color,
            notes,
        );
    }
    for a in &scene.attached {
        let link = robot
            .link_index(&a.link)
            .and_then(|i| frame_links.iter().position(|&l| l == i));
        let geometry = &a.object.geometry;
        add(
            &mut bodies,
            &a.object.name,
            "attached",
            link,
            geometry,
            None,
            notes,
        );
    }
    for o in &scene.obstacles {
        add(
            &mut bodies,
            &o.name,
            "obstacle",
            None,
            &o.geometry,
            None,
            notes,
        );
    }
    reduce(&mut visual_meshes, "visual", notes);
    reduce(&mut collision_meshes, "collision", notes);
    for (body, origin, (vertices, triangles)) in &visual_meshes {
        bodies[*body]
            .visual
            .push(encode(origin, vertices, triangles));
    }
    for (body, origin, (vertices, triangles)) in &collision_meshes {
        bodies[*body]
            .collision
            .push(encode(origin, vertices, triangles));
    }

    (bodies, frame_links)
}

/// The keys' TCP poses in the world frame, at their times on the trajectory.
fn key_poses(input: &ViewInput<'_>) -> Vec<KeyJson> {
    let robot = input.world.robot();
    let mut fk = robot.workspace();
    let mut q = vec![0.0; robot.dof()];
    input
        .keys
        .iter()
        .map(|(name, t)| {
            input.trajectory.position_into(*t, &mut q);
            robot.forward(&q, &mut fk);
            let tcp = input.scene.robot_pose * fk.link_poses()[robot.chain().tip] * input.tool;
            KeyJson {
                name: name.clone(),
                t: *t,
                pose: pose7(&tcp),
            }
        })
        .collect()
}

impl From<&CheckReport> for CheckJson {
    fn from(c: &CheckReport) -> Self {
        CheckJson {
            clear: c.clear,
            certified: c.certified,
            min_clearance: c.min_clearance,
            min_measured: c.min_measured,
            at_time: c.at_time,
            pair: c.pair.clone(),
            margin: c.margin,
            collisions: c
                .collisions
                .iter()
                .map(|i| IntervalJson {
                    t_start: i.t_start,
                    t_end: i.t_end,
                    pair: i.pair.clone(),
                    min_distance: i.min_distance,
                    at_time: i.at_time,
                })
                .collect(),
        }
    }
}

/// Builds the page of `input`.
pub fn page(input: &ViewInput<'_>) -> Page {
    let mut notes = Vec::new();
    let (bodies, frame_links) = bodies_of(input.world.robot(), input.scene, &mut notes);
    let times = frame_times(input);
    let frames = sample_frames(input, &frame_links, &times);
    let keys = key_poses(input);
    let check = CheckJson::from(input.check);
    let clearance = frames
        .t
        .iter()
        .copied()
        .zip(frames.clearance.iter().copied())
        .collect();
    let data = DataJson {
        title: input.title,
        start: input.trajectory.start(),
        duration: input.trajectory.duration(),
        bodies,
        frames,
        keys,
        check,
        notes: &notes,
    };
    let json = serde_json::to_string(&data)
        .expect("view data serialize")
        .replace("</", "<\\/")
        .replace("<!--", "<\\!--");
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<link rel=\"icon\" href=\"data:,\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{BODY}<script type=\"application/json\" id=\"loadplan-data\">{json}</script>\n<script>\n{THREE}</script>\n<script>\n{APP}</script>\n</body>\n</html>\n",
        quick_xml::escape::escape(input.title)
    );
    Page {
        html,
        notes,
        clearance,
    }
}

/// The frames' times: every [`FRAME_STEP`] or less, and every time that matters (keys,
/// the nearest approach, the collision intervals), sorted, without repeats.
fn frame_times(input: &ViewInput<'_>) -> Vec<f64> {
    let (start, duration) = (input.trajectory.start(), input.trajectory.duration());
    let steps = ((duration / FRAME_STEP).ceil() as usize).max(1);
    let mut times: Vec<f64> = (0..=steps)
        .map(|i| start + duration * i as f64 / steps as f64)
        .collect();
    times.extend(input.keys.iter().map(|(_, t)| *t));
    times.push(input.check.at_time);
    for c in &input.check.collisions {
        times.extend([c.t_start, c.t_end, c.at_time]);
    }
    times.retain(|t| t.is_finite() && (start..=input.trajectory.end()).contains(t));
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    times
}

fn sample_frames(input: &ViewInput<'_>, links: &[usize], times: &[f64]) -> FramesJson {
    let world = input.world;
    let robot = world.robot();
    let mut ws = world.workspace();
    let mut fk = robot.workspace();
    let mut q = vec![0.0; robot.dof()];
    let mut pairs: Vec<[String; 2]> = Vec::new();
    let mut frames = FramesJson {
        links: links
            .iter()
            .map(|&l| robot.links()[l].name.clone())
            .collect(),
        t: times.to_vec(),
        poses: Vec::with_capacity(times.len() * links.len() * 7),
        tcp: Vec::with_capacity(times.len() * 3),
        clearance: Vec::with_capacity(times.len()),
        nearest: Vec::with_capacity(times.len()),
        witness: Vec::with_capacity(times.len() * 6),
        pairs: Vec::new(),
    };
    for &t in times {
        input.trajectory.position_into(t, &mut q);
        robot.forward(&q, &mut fk);
        let poses = fk.link_poses();
        for &l in links {
            frames
                .poses
                .extend(pose7(&(input.scene.robot_pose * poses[l])));
        }
        let tcp = input.scene.robot_pose * poses[robot.chain().tip] * input.tool;
        frames
            .tcp
            .extend(tcp.translation.vector.iter().map(|&x| round(x)));
        let report = world.clearance(&q, 0.0, &mut ws);
        frames.clearance.push(report.min_clearance);
        match report.nearest {
            Some(n) => {
                let index = pairs.iter().position(|p| *p == n.pair).unwrap_or_else(|| {
                    pairs.push(n.pair.clone());
                    pairs.len() - 1
                });
                frames.nearest.push(index as i64);
                let w = n.witness.unwrap_or([[f64::NAN; 3]; 2]);
                frames.witness.extend(w.iter().flatten().map(|&x| round(x)));
            }
            None => {
                frames.nearest.push(-1);
                frames.witness.extend([0.0; 6]);
            }
        }
    }
    frames.pairs = pairs;
    frames
}

/// A visual's triangles in its element frame.
fn visual_triangles(geometry: &VisualGeometry) -> Result<Triangles, String> {
    match geometry {
        VisualGeometry::Primitive(spec) => {
            let dimensions: Vec<f64> = match spec {
                ShapeSpec::Box { size } => size.to_vec(),
                ShapeSpec::Cylinder { radius, length }
                | ShapeSpec::Capsule { radius, length }
                | ShapeSpec::Cone { radius, length } => vec![*radius, *length],
                ShapeSpec::Sphere { radius } => vec![*radius],
                ShapeSpec::Mesh { .. } => unreachable!("visual meshes are VisualGeometry::Mesh"),
            };
            if dimensions.iter().any(|d| !d.is_finite() || *d <= 0.0) {
                return Err(format!("a dimension is not a positive number: {spec:?}"));
            }
            let g = CollisionGeometry::primitive(None, Isometry::identity(), spec.clone());
            Ok(placed(&g.shape_in_link(), shape_triangles(&g.shape)))
        }
        VisualGeometry::Mesh { uri, path, scale } => {
            let path = path.as_ref().map_err(|why| format!("{uri}: {why}"))?;
            let MeshData {
                vertices,
                triangles,
            } = read_mesh(path, *scale)?;
            Ok((
                vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
                triangles,
            ))
        }
    }
}

/// The collision elements' meshes as written (a mesh element's file, read again) with
/// their poses, and as checked (the shapes, hulls included, encoded), each in the frame
/// the elements are placed in, and the largest dilation.
fn geometry_meshes(
    geometry: &[CollisionGeometry],
    notes: &mut Vec<String>,
) -> (Vec<(Isometry, Triangles)>, Vec<MeshJson>, f64) {
    let mut collision = Vec::new();
    let mut checked = Vec::new();
    let mut dilation: f64 = 0.0;
    for g in geometry {
        let shape = placed(&g.shape_in_link(), shape_triangles(&g.shape));
        checked.push(encode(&Isometry::identity(), &shape.0, &shape.1));
        dilation = dilation.max(g.dilation);
        let written = match &g.spec {
            ShapeSpec::Mesh { path, scale, .. } => match read_mesh(path, *scale) {
                Ok(m) => Some((
                    g.origin,
                    (
                        m.vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
                        m.triangles,
                    ),
                )),
                Err(why) => {
                    notes.push(format!(
                        "{}: {why}; its checked hull is shown",
                        path.display()
                    ));
                    None
                }
            },
            _ => None,
        };
        collision.push(written.unwrap_or((Isometry::identity(), shape)));
    }
    (collision, checked, dilation)
}

/// The triangles of a parry shape in its own frame (a hull's without its dilation).
fn shape_triangles(shape: &SharedShape) -> Triangles {
    let (vertices, triangles) =
        if let Some(s) = shape.as_cuboid() {
            s.to_trimesh()
        } else if let Some(s) = shape.as_cylinder() {
            s.to_trimesh(32)
        } else if let Some(s) = shape.as_cone() {
            s.to_trimesh(32)
        } else if let Some(s) = shape.as_ball() {
            s.to_trimesh(32, 16)
        } else if let Some(s) = shape.as_capsule() {
            s.to_trimesh(32, 8)
        } else if let Some(s) = shape.as_convex_polyhedron() {
            s.to_trimesh()
        } else if let Some(s) = shape.as_round_convex_polyhedron() {
            s.inner_shape.to_trimesh()
        } else if let Some(s) = shape.as_trimesh() {
            (s.vertices().to_vec(), s.indices().to_vec())
        } else if let Some(s) = shape.as_compound() {
            // Convex pieces, each placed in the compound's frame, as one set of triangles.
            let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
            for (pose, piece) in s.shapes() {
                let offset = vertices.len() as u32;
                let (v, t) = shape_triangles(piece);
                vertices.extend(v.iter().map(|p| {
                    pose.transform_point(parry3d_f64::math::Vector::new(p[0], p[1], p[2]))
                }));
                triangles.extend(t.iter().map(|t| t.map(|i| i + offset)));
            }
            (vertices, triangles)
        } else {
            (Vec::new(), Vec::new())
        };
    (
        vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
        triangles,
    )
}

/// `triangles` moved by `pose`.
fn placed(pose: &Isometry, (vertices, triangles): Triangles) -> Triangles {
    let moved = vertices
        .iter()
        .map(|v| {
            let p = pose * na::Point3::new(v[0], v[1], v[2]);
            [p.x, p.y, p.z]
        })
        .collect();
    (moved, triangles)
}

/// Reduces the `what` meshes (visual, or collision as drawn) when they hold more than
/// [`TRIANGLE_BUDGET`] triangles: vertices in one cell of a grid merge, cells of 0.5 mm
/// doubling until the total fits.
fn reduce(meshes: &mut [(usize, Isometry, Triangles)], what: &str, notes: &mut Vec<String>) {
    let total = |m: &[(usize, Isometry, Triangles)]| m.iter().map(|(_, _, t)| t.1.len()).sum();
    let before: usize = total(meshes);
    if before <= TRIANGLE_BUDGET {
        return;
    }
    let originals: Vec<Triangles> = meshes.iter().map(|(_, _, t)| t.clone()).collect();
    let mut cell = 0.0005;
    loop {
        for (mesh, original) in meshes.iter_mut().zip(&originals) {
            mesh.2 = cluster(original, cell);
        }
        let after: usize = total(meshes);
        if after <= TRIANGLE_BUDGET || cell > 1.0 {
            notes.push(format!(
                "{what} meshes reduced from {before} to {after} triangles (vertices within cells of {:.1} mm merged) to keep the page small",
                cell * 1e3
            ));
            return;
        }
        cell *= 2.0;
    }
}

/// Vertex clustering: every vertex moves to the mean of the vertices in its grid cell
/// (edge `cell`, metres); triangles that lose a corner, and repeats, are dropped.
fn cluster((vertices, triangles): &Triangles, cell: f64) -> Triangles {
    use std::collections::HashMap;
    let mut cells: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<([f64; 3], f64)> = Vec::new();
    let remap: Vec<u32> = vertices
        .iter()
        .map(|v| {
            let key = v.map(|x| (x / cell).floor() as i64);
            let i = *cells.entry(key).or_insert_with(|| {
                sums.push(([0.0; 3], 0.0));
                (sums.len() - 1) as u32
            });
            let s = &mut sums[i as usize];
            for a in 0..3 {
                s.0[a] += v[a];
            }
            s.1 += 1.0;
            i
        })
        .collect();
    let merged = sums.iter().map(|(s, n)| s.map(|x| x / n)).collect();
    let mut seen = std::collections::HashSet::new();
    let kept = triangles
        .iter()
        .map(|t| t.map(|i| remap[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .filter(|t| {
            let mut key = *t;
            key.sort_unstable();
            seen.insert(key)
        })
        .collect();
    (merged, kept)
}

/// A mesh for the page: positions quantised to 16 bits over their box (an error of at
/// most 1/131070 of the box per axis), indices in 16 bits when they fit.
fn encode(pose: &Isometry, vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> MeshJson {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for v in vertices {
        for a in 0..3 {
            min[a] = min[a].min(v[a]);
            max[a] = max[a].max(v[a]);
        }
    }
    if vertices.is_empty() {
        (min, max) = ([0.0; 3], [0.0; 3]);
    }
    let size = [0, 1, 2].map(|a| max[a] - min[a]);
    let mut positions = Vec::with_capacity(vertices.len() * 6);
    for v in vertices {
        for a in 0..3 {
            let q = if size[a] > 0.0 {
                ((v[a] - min[a]) / size[a] * 65535.0).round() as u16
            } else {
                0
            };
            positions.extend(q.to_le_bytes());
        }
    }
    let wide = vertices.len() > usize::from(u16::MAX);
    let mut indices = Vec::with_capacity(triangles.len() * if wide { 12 } else { 6 });
    for &i in triangles.iter().flatten() {
        if wide {
            indices.extend(i.to_le_bytes());
        } else {
            indices.extend((i as u16).to_le_bytes());
        }
    }
    MeshJson {
        pose: pose7(pose),
        min: min.map(round),
        size: size.map(|s| s.max(0.0)),
        positions: base64(&positions),
        indices: base64(&indices),
        wide,
    }
}

/// `[x, y, z, qx, qy, qz, qw]`, positions to the micrometre.
fn pose7(pose: &Isometry) -> [f64; 7] {
    let t = pose.translation.vector;
    let q = pose.rotation;
    [
        round(t.x),
        round(t.y),
        round(t.z),
        round_unit(q.i),
        round_unit(q.j),
        round_unit(q.k),
        round_unit(q.w),
    ]
}

/// To the micrometre (shorter JSON; far below what a screen shows).
fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// A quaternion component to 1e-9.
fn round_unit(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (k, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> shift) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_4648_test_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn clustering_a_grid_of_squares_merges_cells_and_drops_flat_triangles() {
        // A 10 x 10 grid of unit squares (200 triangles) on cells of 2: each 2 x 2 block
        // of vertices merges, and the last row and column (x = 10, y = 10) fill cells of
        // their own, 6 x 6 cells. Only the squares whose corners fall in four cells (odd i
        // and j) keep their two triangles; the others flatten.
        let n = 10;
        let vertices: Vec<[f64; 3]> = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| [f64::from(i), f64::from(j), 0.0]))
            .collect();
        let at = |i: u32, j: u32| j * (n + 1) + i;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        let (merged, kept) = cluster(&(vertices, triangles), 2.0);
        assert_eq!(merged.len(), 36);
        // 6 x 6 cells in a grid: 5 x 5 squares of two triangles each.
        assert_eq!(kept.len(), 50);
        // The cell from (0,0) to (2,2) holds x, y in {0, 1}: mean 0.5.
        assert_eq!(merged[0], [0.5, 0.5, 0.0]);
    }
}
