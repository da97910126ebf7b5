//! The shared real-arm models load completely, and forward kinematics agrees with the
//! closed-form OPW formula and with the `k` crate.

use loadplan_robot::{LoadOptions, Robot, ShapeSpec};
use loadplan_testkit::{self as tk, TestRng};

fn load(urdf: &std::path::Path, base: Option<&str>) -> Robot {
    let options = LoadOptions {
        base: base.map(str::to_string),
        ..LoadOptions::default()
    };
    Robot::load(urdf, &options).unwrap_or_else(|e| panic!("{e}"))
}

fn random_configuration(robot: &Robot, rng: &mut TestRng) -> Vec<f64> {
    robot
        .active_joints()
        .map(|j| {
            let (lo, hi) = (
                j.limits.lower.max(-2.0 * std::f64::consts::PI),
                j.limits.upper.min(2.0 * std::f64::consts::PI),
            );
            rng.range(lo, hi)
        })
        .collect()
}

#[test]
fn every_shared_model_loads_with_six_dof_and_every_collision_mesh() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let robots = tk::shared_robot_list(&dir);
    assert_eq!(robots.len(), 9, "nine shared models");
    for shared in robots {
        let robot = load(&shared.urdf, None);
        assert_eq!(robot.dof(), 6, "{}", shared.name);
        assert_eq!(
            robot.links()[robot.chain().tip].name,
            "tool0",
            "{}",
            shared.name
        );
        // Count the collision elements and meshes in the file independently of the loader.
        let text = std::fs::read_to_string(&shared.urdf).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let mut meshes_in_file = 0;
        for link in doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("link"))
        {
            let name = link.attribute("name").unwrap();
            let model = &robot.links()[robot.link_index(name).unwrap()];
            let elements: Vec<_> = link
                .children()
                .filter(|n| n.has_tag_name("collision"))
                .collect();
            assert_eq!(
                model.collision.len(),
                elements.len(),
                "{}: {name}",
                shared.name
            );
            for (element, geometry) in elements.iter().zip(&model.collision) {
                if element.descendants().any(|n| n.has_tag_name("mesh")) {
                    meshes_in_file += 1;
                    let ShapeSpec::Mesh {
                        path,
                        vertices,
                        triangles,
                        ..
                    } = &geometry.spec
                    else {
                        panic!(
                            "{}: {name}: a mesh element did not become a mesh",
                            shared.name
                        );
                    };
                    assert!(path.is_file(), "{}", path.display());
                    assert!(*vertices > 3 && *triangles > 3, "{}", path.display());
                }
            }
        }
        assert!(
            meshes_in_file >= 6,
            "{}: only {meshes_in_file} meshes",
            shared.name
        );
    }
}

#[test]
fn every_vertex_of_every_shared_mesh_lies_inside_its_bounded_dilated_hull() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let mut checked = 0;
    for shared in tk::shared_robot_list(&dir) {
        let robot = load(&shared.urdf, None);
        for link in robot.links() {
            for geometry in &link.collision {
                let ShapeSpec::Mesh {
                    path, scale, hull, ..
                } = &geometry.spec
                else {
                    continue;
                };
                let hull = hull.expect("convex hulls by default");
                assert!(
                    hull.checked_vertices <= loadplan_robot::hull::DEFAULT_HULL_VERTICES
                        && hull.checked_vertices <= hull.hull_vertices,
                    "{}: {hull:?}",
                    path.display()
                );
                // A bounded hull of a real link stays within millimetres of the mesh.
                assert!(
                    geometry.dilation < 0.005,
                    "{}: dilation {}",
                    path.display(),
                    geometry.dilation
                );
                // Every vertex, as the file gives it, by parry's own point query (a second
                // algorithm to the dilation's point-to-triangle distances; its GJK
                // projection converges to within a few 1e-7 m, so a vertex of the hull
                // itself can read that far outside: a micrometre of slack, against
                // dilations of millimetres).
                let mesh = loadplan_robot::geometry::read_mesh(path, *scale).unwrap();
                for v in &mesh.vertices {
                    let d = geometry.shape.distance_to_local_point(*v, true);
                    assert!(
                        d <= geometry.dilation + 1e-6,
                        "{}: vertex {v} is {d} m outside the hull, dilated by {}",
                        path.display(),
                        geometry.dilation
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 50, "{checked} meshes");
}

fn rotation_matrix(iso: &loadplan_robot::Isometry) -> [[f64; 3]; 3] {
    let m = iso.rotation.to_rotation_matrix();
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, value) in row.iter_mut().enumerate() {
            *value = m[(i, j)];
        }
    }
    r
}

fn assert_matches_opw(robot: &Robot, opw: &tk::OpwReference, label: &str, samples: usize) {
    let mut rng = TestRng::new(7);
    let mut ws = robot.workspace();
    let mut worst: f64 = 0.0;
    for _ in 0..samples {
        let q = random_configuration(robot, &mut rng);
        robot.forward(&q, &mut ws);
        let tip = robot.tip_pose(&ws);
        let (position, rotation) = tk::opw_forward(opw, &q.clone().try_into().unwrap());
        let r = rotation_matrix(&tip);
        for i in 0..3 {
            worst = worst.max((tip.translation.vector[i] - position[i]).abs());
            for j in 0..3 {
                assert!(
                    (r[i][j] - rotation[i][j]).abs() < 1e-9,
                    "{label}: rotation differs at q = {q:?}"
                );
            }
        }
    }
    assert!(worst < 1e-9, "{label}: position differs by {worst} m");
}

#[test]
fn forward_kinematics_of_the_opw_arms_matches_the_closed_form() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let references = tk::opw_references(&dir);
    assert_eq!(references.len(), 6, "six OPW arms");
    for (name, opw) in &references {
        let urdf = tk::shared_robot_list(&dir)
            .into_iter()
            .find(|r| &r.name == name)
            .unwrap()
            .urdf;
        assert_matches_opw(&load(&urdf, Some("base_link")), opw, name, 300);
    }
}

#[test]
fn loader6_forward_kinematics_matches_its_documented_opw_parameters() {
    assert_matches_opw(
        &load(&tk::loader6_urdf(), None),
        &tk::loader6_opw(),
        "loader6",
        300,
    );
}

/// Pose of every link by the `k` crate, which builds its own tree from `urdf-rs`.
fn k_link_poses(urdf: &std::path::Path, robot: &Robot, q: &[f64]) -> Vec<loadplan_robot::Isometry> {
    let chain = k::Chain::<f64>::from_urdf_file(urdf).unwrap();
    for (name, &value) in robot.active_joint_names().iter().zip(q) {
        chain.find(name).unwrap().set_joint_position(value).unwrap();
    }
    chain.update_transforms();
    robot
        .links()
        .iter()
        .map(|l| {
            chain
                .find_link(&l.name)
                .map(|node| node.world_transform().unwrap())
                .unwrap_or_else(loadplan_robot::Isometry::identity)
        })
        .collect()
}

#[test]
fn forward_kinematics_agrees_with_k_on_every_link_of_every_model() {
    let mut urdfs = vec![tk::loader6_urdf()];
    if let Some(dir) = tk::shared_robots() {
        urdfs.extend(tk::shared_robot_list(&dir).into_iter().map(|r| r.urdf));
    }
    let mut rng = TestRng::new(11);
    for urdf in urdfs {
        let robot = load(&urdf, None);
        let mut ws = robot.workspace();
        for _ in 0..20 {
            let q = random_configuration(&robot, &mut rng);
            robot.forward(&q, &mut ws);
            let expected = k_link_poses(&urdf, &robot, &q);
            for (link, k_pose) in robot.links().iter().zip(&expected) {
                let ours = ws.link_pose(robot.link_index(&link.name).unwrap());
                let dp = (ours.translation.vector - k_pose.translation.vector).norm();
                let dr = ours.rotation.angle_to(&k_pose.rotation);
                assert!(
                    dp < 1e-12 && dr < 1e-9,
                    "{}: {}: {dp} m, {dr} rad",
                    urdf.display(),
                    link.name
                );
            }
        }
    }
}

#[test]
fn the_irb6640_balancing_linkage_follows_joint_2() {
    let Some(dir) = tk::shared_robots() else {
        return;
    };
    let urdf = dir.join("abb_irb6640_185_280/abb_irb6640_185_280.urdf");
    let robot = load(&urdf, None);
    let mut ws = robot.workspace();
    let q = [0.1, 0.4, -0.3, 0.2, 0.5, -0.6];
    robot.forward(&q, &mut ws);
    let cylinder = robot.joint_index("joint_cylinder").unwrap();
    let piston = robot.joint_index("joint_piston").unwrap();
    assert!((ws.joint_value(cylinder) - (-0.25 * 0.4)).abs() < 1e-15);
    assert!((ws.joint_value(piston) - (-1.25 * 0.4)).abs() < 1e-15);
    assert!(
        robot.notes().iter().all(|n| !n.contains("held")),
        "mimic joints follow joint_2 and are not held: {:?}",
        robot.notes()
    );
}

#[test]
fn chain_jacobian_matches_finite_differences_of_forward_kinematics() {
    let mut urdfs = vec![tk::loader6_urdf()];
    if let Some(dir) = tk::shared_robots() {
        urdfs.push(dir.join("ur5/ur5.urdf"));
        urdfs.push(dir.join("abb_irb6640_185_280/abb_irb6640_185_280.urdf"));
    }
    let mut rng = TestRng::new(3);
    for urdf in urdfs {
        let robot = load(&urdf, None);
        let mut ws = robot.workspace();
        let mut chain = robot.chain_workspace();
        let mut jacobian = k::nalgebra::Matrix6xX::zeros(robot.dof());
        for _ in 0..10 {
            let q = random_configuration(&robot, &mut rng);
            robot.chain_forward(&q, &mut chain);
            robot.chain_jacobian(&chain, &mut jacobian);
            robot.forward(&q, &mut ws);
            let center = robot.tip_pose(&ws);
            let h = 1e-6;
            for i in 0..robot.dof() {
                let mut qh = q.clone();
                qh[i] += h;
                robot.forward(&qh, &mut ws);
                let moved = robot.tip_pose(&ws);
                let linear = (moved.translation.vector - center.translation.vector) / h;
                let angular = (moved.rotation * center.rotation.inverse()).scaled_axis() / h;
                for r in 0..3 {
                    assert!(
                        (jacobian[(r, i)] - linear[r]).abs() < 1e-5,
                        "{}: column {i}",
                        urdf.display()
                    );
                    assert!(
                        (jacobian[(r + 3, i)] - angular[r]).abs() < 1e-5,
                        "{}: column {i}",
                        urdf.display()
                    );
                }
            }
        }
    }
}

/// The models the fast kinematics are compared on: loader6 (also from a base above its
/// root's child, so the chain starts mid-tree), the shared models and the test chains,
/// written into `dir`.
fn kinematics_models(dir: &tk::TempDir) -> Vec<(std::path::PathBuf, Option<&'static str>)> {
    let mut urdfs = vec![
        (tk::loader6_urdf(), None),
        (tk::loader6_urdf(), Some("link_2")),
    ];
    if let Some(dir) = tk::shared_robots() {
        urdfs.extend(
            tk::shared_robot_list(&dir)
                .into_iter()
                .map(|r| (r.urdf, None)),
        );
    }
    for chain in tk::chains::test_chains() {
        urdfs.push((
            dir.write(&format!("{}.urdf", chain.name), chain.urdf()),
            None,
        ));
    }
    urdfs
}

/// A tree beside its chain: a joint axis along -z and one slanted, a prismatic joint
/// off the chain that mimics a chain joint, a revolute joint held still, fixed branches.
const BRANCHED_URDF: &str = r#"<robot name="branched">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool0"/>
  <link name="slider"/><link name="slider_tool"/><link name="held"/><link name="flag"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0.3" rpy="0 0 0.4"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.2 0.1" rpy="0.3 -0.2 0.1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tool0"/>
    <origin xyz="0.4 0 0" rpy="0 1.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l1"/><child link="slider"/>
    <origin xyz="0 -0.1 0.05" rpy="0.5 0 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="0.1" offset="0.02"/></joint>
  <joint name="slider_fixed" type="fixed"><parent link="slider"/><child link="slider_tool"/>
    <origin xyz="0.05 0.02 0" rpy="0 0 1"/></joint>
  <joint name="hold" type="revolute"><parent link="base"/><child link="held"/>
    <origin xyz="-0.2 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="0.5" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="flag_fixed" type="fixed"><parent link="held"/><child link="flag"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/></joint>
</robot>"#;

#[test]
fn link_kinematics_in_lanes_equal_the_full_forward_kinematics_on_every_model() {
    // Each placed link's frame, and a point fixed in it through `in_step`.
    let dir = tk::TempDir::new("link-fk");
    let mut urdfs = kinematics_models(&dir);
    urdfs.push((dir.write("branched.urdf", BRANCHED_URDF), None));
    let base = loadplan_robot::Isometry::from_parts(
        loadplan_robot::nalgebra::Translation3::new(0.5, -0.3, 0.2),
        loadplan_robot::nalgebra::UnitQuaternion::from_euler_angles(0.2, -0.4, 1.1),
    );
    let mut rng = TestRng::new(9);
    for (urdf, root) in urdfs {
        let robot = load(&urdf, root);
        // Every link, in an order that is not the tree's.
        let links: Vec<usize> = (0..robot.links().len()).rev().collect();
        let kinematics = robot.link_kinematics(&base, &links);
        let (mut steps, mut frames) = (
            Vec::new(),
            vec![
                loadplan_robot::FrameLanes::splat(&Default::default(), &Default::default());
                links.len()
            ],
        );
        let mut ws = robot.workspace();
        for _ in 0..20 {
            let qs: [Vec<f64>; 4] = std::array::from_fn(|_| random_configuration(&robot, &mut rng));
            kinematics.place([&qs[0], &qs[1], &qs[2], &qs[3]], &mut steps, &mut frames);
            let point = [0.3, -0.1, 0.25];
            for (lane, q) in qs.iter().enumerate() {
                robot.forward(q, &mut ws);
                for (position, (frame, &link)) in frames.iter().zip(&links).enumerate() {
                    // A point fixed in the link, through the frame that carries it.
                    let (step, local) = kinematics.in_step(position, &point);
                    let carrier = step.map_or(kinematics.base(), |s| &steps[s]);
                    let placed = carrier.apply(&local).map(|c| c.to_array()[lane]);
                    let p = base
                        * ws.link_pose(link)
                        * loadplan_robot::nalgebra::Point3::new(point[0], point[1], point[2]);
                    for (got, want) in placed.iter().zip(p.iter()) {
                        assert!((got - want).abs() < 1e-12, "{}: point", urdf.display());
                    }
                    let expected = (base * ws.link_pose(link)).to_homogeneous();
                    for i in 0..3 {
                        let t = frame.translation[i].to_array()[lane];
                        assert!(
                            (t - expected[(i, 3)]).abs() < 1e-12,
                            "{}: link {}",
                            urdf.display(),
                            robot.links()[link].name
                        );
                        for j in 0..3 {
                            let r = frame.rotation[i][j].to_array()[lane];
                            assert!((r - expected[(i, j)]).abs() < 1e-12);
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn chain_kinematics_equal_the_full_forward_kinematics_on_every_model() {
    let dir = tk::TempDir::new("chain-fk");
    let urdfs = kinematics_models(&dir);
    let mut rng = TestRng::new(8);
    for (urdf, base) in urdfs {
        let robot = load(&urdf, base);
        let mut ws = robot.workspace();
        let mut chain = robot.chain_workspace();
        // 50 configurations, and the batch form on 50 (12 chunks of 4 and a last of 2).
        let qs: Vec<Vec<f64>> = (0..50)
            .map(|_| random_configuration(&robot, &mut rng))
            .collect();
        let mut tips = vec![0.0; 16 * qs.len()];
        robot.chain_tips(&qs.concat(), &mut tips);
        for (q, batch) in qs.iter().zip(tips.chunks_exact(16)) {
            robot.forward(q, &mut ws);
            robot.chain_forward(q, &mut chain);
            let full = robot.tip_pose(&ws);
            let fast = chain.tip_pose();
            assert!(
                (full.translation.vector - fast.translation.vector).norm() < 1e-12,
                "{}",
                urdf.display()
            );
            assert!(
                full.rotation.angle_to(&fast.rotation) < 1e-12,
                "{}",
                urdf.display()
            );
            let homogeneous = full.to_homogeneous();
            for (k, value) in batch.iter().enumerate() {
                assert!(
                    (value - homogeneous[(k / 4, k % 4)]).abs() < 1e-12,
                    "{}: entry {k} of the batch pose",
                    urdf.display()
                );
            }
        }
        // A configuration's pose does not depend on its batch.
        let mut alone = [0.0; 16];
        robot.chain_tips(&qs[49], &mut alone);
        assert_eq!(alone[..], tips[49 * 16..], "{}", urdf.display());
    }
}

#[test]
fn loader6_limits_contain_every_key_point_of_table1() {
    let robot = load(&tk::loader6_urdf(), None);
    let text = std::fs::read_to_string(tk::workspace_root().join("docs/table1.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5, "M1..M5");
    for row in rows {
        assert!(robot.within_limits(&row[1..], 0.0), "{row:?}");
    }
}
