//! Meshes as convex pieces (`MeshMode::Decomposed`): an L-shaped block, whose single hull
//! fills the notch between its arms, and the UR5's folded wrist.

use loadplan_robot::geometry::{MeshData, mesh_shape};
use loadplan_robot::{LoadOptions, MeshMode, Robot};
use loadplan_testkit as tk;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SharedShape;

/// An L of two 1 m x 0.2 m arms, 0.2 m thick: the outline p0..p5 extruded along z.
fn l_block() -> MeshData {
    let outline = [
        (0.0, 0.0),
        (1.0, 0.0),
        (1.0, 0.2),
        (0.2, 0.2),
        (0.2, 1.0),
        (0.0, 1.0),
    ];
    let mut vertices = Vec::new();
    for z in [0.0, 0.2] {
        vertices.extend(outline.iter().map(|&(x, y)| Vector::new(x, y, z)));
    }
    // The outline in triangles (each inside the L), bottom facing down, top up.
    let fan = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]];
    let mut triangles: Vec<[u32; 3]> = fan.iter().map(|t| [t[0], t[2], t[1]]).collect();
    triangles.extend(fan.iter().map(|t| t.map(|i| i + 6)));
    for i in 0..6u32 {
        let j = (i + 1) % 6;
        triangles.push([i, j, j + 6]);
        triangles.push([i, j + 6, i + 6]);
    }
    MeshData {
        vertices,
        triangles,
    }
}

/// The distance from `p` to the nearest piece of `shape` (0 inside one).
fn to_union(shape: &SharedShape, p: Vector) -> f64 {
    shape.distance_to_point(&Pose::IDENTITY, p, true)
}

#[test]
fn convex_pieces_hold_the_surface_and_leave_the_notch_free() {
    let mesh = l_block();
    let hull = mesh_shape(&mesh, MeshMode::ConvexHull, 256, "the L").unwrap();
    let pieces = mesh_shape(&mesh, MeshMode::Decomposed, 256, "the L").unwrap();
    let count = pieces.shape.as_compound().unwrap().shapes().len();
    assert!(count >= 2, "{count} piece(s)");
    // Every point of every triangle (a grid of 21 x 21 per triangle) lies within the
    // dilation of the pieces.
    let mut worst: f64 = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        for i in 0..=20 {
            for j in 0..=20 - i {
                let (u, v) = (i as f64 / 20.0, j as f64 / 20.0);
                let p = a + (b - a) * u + (c - a) * v;
                worst = worst.max(to_union(&pieces.shape, p));
            }
        }
    }
    assert!(
        worst <= pieces.dilation + 1e-12,
        "{worst} outside, dilation {}",
        pieces.dilation
    );
    assert!(pieces.dilation < 0.02, "dilation {}", pieces.dilation);
    // In the notch, 0.25 m from either arm: inside the hull, clear of the pieces by
    // about as much (never more: the dilated pieces hold the surface).
    let notch = Vector::new(0.45, 0.45, 0.1);
    assert_eq!(to_union(&hull.shape, notch), 0.0);
    let clear = to_union(&pieces.shape, notch) - pieces.dilation;
    assert!(clear > 0.15 && clear <= 0.25 + 1e-9, "{clear}");
}

#[test]
fn a_folded_ur5_wrist_is_apart_with_pieces_where_its_hulls_overlap() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let urdf = dir.join("ur5/ur5.urdf");
    let load = |mode| {
        Robot::load(
            &urdf,
            &LoadOptions {
                mesh_mode: mode,
                ..LoadOptions::default()
            },
        )
        .unwrap()
    };
    let (hulls, pieces, meshes) = (
        load(MeshMode::ConvexHull),
        load(MeshMode::Decomposed),
        load(MeshMode::TriMesh),
    );
    let pair = |robot: &Robot, q: &[f64]| {
        let mut ws = robot.workspace();
        robot.forward(q, &mut ws);
        let shape = |name: &str| {
            let i = robot.link_index(name).unwrap();
            let g = &robot.links()[i].collision[0];
            (
                loadplan_robot::bridge::to_parry_pose(&(ws.link_pose(i) * g.shape_in_link())),
                g.shape.clone(),
                g.dilation,
            )
        };
        let (pa, a, da) = shape("forearm_link");
        let (pb, b, db) = shape("wrist_2_link");
        parry3d_f64::query::distance(&pa, a.as_ref(), &pb, b.as_ref())
            .unwrap()
            .distance
            - da
            - db
    };
    // Each mesh is in convex pieces, or a note says why it kept its hull.
    for link in pieces.links().iter().filter(|l| !l.collision.is_empty()) {
        let compound = link.collision[0].shape.as_compound().is_some();
        let noted = pieces.notes().iter().any(|n| {
            n.contains(&format!("link '{}'", link.name)) && n.contains("convex hull is used")
        });
        assert!(
            compound != noted,
            "{}: pieces {compound}, noted {noted}",
            link.name
        );
    }
    // The elbow folded and the wrist turned back toward the forearm.
    let mut found = false;
    for elbow in [2.6, 2.8, 3.0] {
        for wrist in [-2.5, -2.0, -1.5, 1.5, 2.0, 2.5] {
            let q = [0.0, -1.0, elbow, wrist, 0.0, 0.0];
            let (h, p, m) = (pair(&hulls, &q), pair(&pieces, &q), pair(&meshes, &q));
            // Pieces are never optimistic: at most the meshes' own distance.
            assert!(p <= m + 1e-9, "q {q:?}: pieces {p}, meshes {m}");
            found |= h <= 0.0 && p > 0.002;
        }
    }
    assert!(
        found,
        "no folded wrist where the hulls overlap and the pieces are apart"
    );
}
