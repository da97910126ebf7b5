//! `loadplan inspect`: what a URDF holds and which planning chain it gives.

use super::{OriginJson, print_json};
use crate::args::{RobotOptions, load};
use crate::error::CliResult;
use loadplan_planner::inputs::Inputs;
use loadplan_robot::{Robot, ShapeSpec};
use serde::Serialize;
use std::process::ExitCode;

/// Show the joints (type, axis, limits), links (collision shapes) and planning chain
/// (base, tip, dof) of a URDF. A tree with several leaves and no tool0 is shown whole
/// without a chain unless --tip names one.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub file: crate::args::RobotFile,
    #[command(flatten)]
    pub robot: RobotOptions,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    robot: &'a str,
    urdf: String,
    base: &'a str,
    tip: &'a str,
    dof: usize,
    active_joints: Vec<&'a str>,
    joints: Vec<JointJson<'a>>,
    links: Vec<LinkJson<'a>>,
    opw: OpwJson,
    ur: UrJson,
    geo: GeoJson,
    notes: &'a [String],
}

/// Whether the chain has three parallel axes and axes 5 and 6 meeting (the `ur` solver),
/// or the reason it has not.
#[derive(Serialize)]
struct UrJson {
    ur: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

/// Whether a subproblem family fits the chain (the `geo` solver), with the family in
/// words or the reason none does.
#[derive(Serialize)]
struct GeoJson {
    geo: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    family: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

/// Whether the chain is OPW, with the model or the reason.
#[derive(Serialize)]
struct OpwJson {
    opw: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<loadplan_ik::opw::OpwModel>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

#[derive(Serialize)]
struct JointJson<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    kind: &'static str,
    parent: &'a str,
    child: &'a str,
    axis: [f64; 3],
    origin: OriginJson,
    lower: f64,
    upper: f64,
    velocity: f64,
    acceleration: f64,
    jerk: f64,
    /// N m (N); `None` (null) when unknown.
    effort: Option<f64>,
    active: bool,
    mimic: Option<MimicJson<'a>>,
}

#[derive(Serialize)]
struct MimicJson<'a> {
    joint: &'a str,
    multiplier: f64,
    offset: f64,
}

#[derive(Serialize)]
struct LinkJson<'a> {
    name: &'a str,
    collision: Vec<CollisionJson<'a>>,
    inertial: Option<InertialJson>,
}

/// Mass properties: kg, and metres and kg m^2 in the link frame.
#[derive(Serialize)]
struct InertialJson {
    mass: f64,
    com: [f64; 3],
    /// Row by row, about the centre of mass.
    inertia: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct CollisionJson<'a> {
    name: Option<&'a str>,
    #[serde(flatten)]
    shape: &'a ShapeSpec,
    origin: OriginJson,
    /// The radius the checked shape is dilated by to hold the whole mesh, metres.
    dilation: f64,
}

fn report(robot: &Robot) -> Report<'_> {
    let links = robot.links();
    let chain = robot.chain();
    Report {
        robot: robot.name(),
        urdf: robot.source().display().to_string(),
        base: &links[chain.base].name,
        tip: &links[chain.tip].name,
        dof: robot.dof(),
        active_joints: robot.active_joint_names(),
        joints: robot
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| JointJson {
                name: &j.name,
                kind: j.kind.as_str(),
                parent: &links[j.parent].name,
                child: &links[j.child].name,
                axis: [j.axis.x, j.axis.y, j.axis.z],
                origin: OriginJson::from(&j.origin),
                lower: j.limits.lower,
                upper: j.limits.upper,
                velocity: j.limits.velocity,
                acceleration: j.limits.acceleration,
                jerk: j.limits.jerk,
                effort: j.limits.effort.is_finite().then_some(j.limits.effort),
                active: chain.active.contains(&i),
                mimic: j.mimic.as_ref().map(|m| MimicJson {
                    joint: &robot.joints()[m.joint].name,
                    multiplier: m.multiplier,
                    offset: m.offset,
                }),
            })
            .collect(),
        links: links
            .iter()
            .map(|l| LinkJson {
                name: &l.name,
                collision: l
                    .collision
                    .iter()
                    .map(|c| CollisionJson {
                        name: c.name.as_deref(),
                        shape: &c.spec,
                        origin: OriginJson::from(&c.origin),
                        dilation: c.dilation,
                    })
                    .collect(),
                inertial: l.inertial.map(|i| InertialJson {
                    mass: i.mass,
                    com: [i.com.x, i.com.y, i.com.z],
                    inertia: std::array::from_fn(|r| std::array::from_fn(|c| i.inertia[(r, c)])),
                }),
            })
            .collect(),
        opw: match loadplan_ik::opw::detect(robot) {
            Ok(model) => OpwJson {
                opw: true,
                model: Some(model),
                reason: None,
            },
            Err(reason) => OpwJson {
                opw: false,
                model: None,
                reason: Some(reason),
            },
        },
        ur: match loadplan_ik::ur::detect(robot) {
            Ok(_) => UrJson {
                ur: true,
                reason: None,
            },
            Err(reason) => UrJson {
                ur: false,
                reason: Some(reason),
            },
        },
        geo: match if robot.dof() == 7 {
            loadplan_ik::geo::redundant::detect(robot).map(|m| m.family())
        } else {
            loadplan_ik::geo::detect(robot).map(|m| m.family())
        } {
            Ok(family) => GeoJson {
                geo: true,
                family: Some(family),
                reason: None,
            },
            Err(reason) => GeoJson {
                geo: false,
                family: None,
                reason: Some(reason),
            },
        },
        notes: robot.notes(),
    }
}

fn describe_shape(spec: &ShapeSpec) -> String {
    match spec {
        ShapeSpec::Box { size } => format!("box {} x {} x {} m", size[0], size[1], size[2]),
        ShapeSpec::Cylinder { radius, length } => {
            format!("cylinder r {radius} m, length {length} m (along z)")
        }
        ShapeSpec::Capsule { radius, length } => {
            format!("capsule r {radius} m, length {length} m (along z)")
        }
        ShapeSpec::Cone { radius, length } => {
            format!("cone r {radius} m, length {length} m (along z)")
        }
        ShapeSpec::Sphere { radius } => format!("sphere r {radius} m"),
        ShapeSpec::Mesh {
            path,
            scale,
            vertices,
            triangles,
            representation,
            hull,
            ..
        } => {
            let shape = match (representation, hull) {
                (loadplan_robot::MeshMode::ConvexHull, Some(h)) => format!(
                    "convex hull of {} vertices, {} checked",
                    h.hull_vertices, h.checked_vertices
                ),
                (loadplan_robot::MeshMode::ConvexHull, None) => "convex hull".into(),
                (loadplan_robot::MeshMode::TriMesh, _) => "triangle mesh".into(),
                (loadplan_robot::MeshMode::Decomposed, _) => "convex pieces".into(),
            };
            format!(
                "mesh {} ({triangles} triangles, {vertices} vertices, scale {scale:?}) as {shape}",
                path.display()
            )
        }
    }
}

/// The tree of links and joints, indented, when some link has more than one child.
fn print_tree(r: &Report<'_>) {
    let children = |link: &str| -> Vec<&JointJson<'_>> {
        r.joints.iter().filter(|j| j.parent == link).collect()
    };
    if !r.links.iter().any(|l| children(l.name).len() > 1) {
        return;
    }
    let Some(root) = r
        .links
        .iter()
        .find(|l| r.joints.iter().all(|j| j.child != l.name))
    else {
        return;
    };
    println!("tree:");
    let mut stack = vec![(root.name, 1)];
    while let Some((link, depth)) = stack.pop() {
        let under = r.joints.iter().find(|j| j.child == link);
        match under {
            Some(j) => println!(
                "{:w$}{link} (joint {}, {})",
                "",
                j.name,
                j.kind,
                w = 2 * depth
            ),
            None => println!("{:w$}{link}", "", w = 2 * depth),
        }
        for j in children(link).iter().rev() {
            stack.push((j.child, depth + 1));
        }
    }
}

fn print_text(r: &Report<'_>) {
    println!("robot {} ({})", r.robot, r.urdf);
    if r.dof == 0 && r.base == r.tip {
        println!("planning chain: none chosen (name its tip with --tip LINK)");
    } else {
        println!(
            "planning chain {} -> {}: {} dof ({})",
            r.base,
            r.tip,
            r.dof,
            r.active_joints.join(", ")
        );
    }
    print_tree(r);
    println!("joints:");
    for j in &r.joints {
        let role = if j.active {
            "active"
        } else if let Some(m) = &j.mimic {
            &format!("mimics {} x {} + {}", m.joint, m.multiplier, m.offset)
        } else if j.kind == "fixed" {
            ""
        } else {
            "held"
        };
        if j.kind == "fixed" {
            println!("  {:<16} fixed       {} -> {}", j.name, j.parent, j.child);
            continue;
        }
        let u = if j.kind == "prismatic" { "m" } else { "rad" };
        println!(
            "  {:<16} {:<11} {} -> {}, axis [{} {} {}], position [{}, {}] {u}, velocity {} {u}/s, \
             acceleration {} {u}/s^2, jerk {} {u}/s^3, effort {}  {role}",
            j.name,
            j.kind,
            j.parent,
            j.child,
            j.axis[0],
            j.axis[1],
            j.axis[2],
            j.lower,
            j.upper,
            j.velocity,
            j.acceleration,
            j.jerk,
            j.effort.map_or_else(
                || "unknown".into(),
                |e| format!("{e} {}", if j.kind == "prismatic" { "N" } else { "N m" })
            )
        );
    }
    println!("links:");
    for l in &r.links {
        if let Some(i) = &l.inertial {
            println!(
                "  {:<16} mass {} kg, centre of mass {:?} m",
                l.name, i.mass, i.com
            );
        }
        if l.collision.is_empty() {
            println!("  {:<16} no collision geometry", l.name);
        }
        for c in &l.collision {
            let dilated = if c.dilation > 0.0 {
                format!(", dilated {:.3} mm", 1e3 * c.dilation)
            } else {
                String::new()
            };
            println!(
                "  {:<16} {}{dilated} at xyz {:?} rpy {:?}",
                l.name,
                describe_shape(c.shape),
                c.origin.xyz,
                c.origin.rpy
            );
        }
    }
    match (&r.opw.model, &r.opw.reason) {
        (Some(m), _) => {
            let p = m.parameters;
            let list = |v: &[f64; 6]| {
                v.iter()
                    .map(|x| format!("{:.6}", x + 0.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            println!(
                "OPW: yes: a1 {:.6} a2 {:.6} b {:.6} c1 {:.6} c2 {:.6} c3 {:.6} c4 {:.6} m; offsets [{}] rad; sign corrections [{}]",
                p.a1,
                p.a2,
                p.b,
                p.c1,
                p.c2,
                p.c3,
                p.c4,
                list(&m.offsets),
                list(&m.sign_corrections)
            );
        }
        (None, Some(reason)) => println!("OPW: no: {reason}"),
        (None, None) => {}
    }
    match (r.opw.opw, r.ur.ur, &r.ur.reason) {
        (true, ..) => {}
        (false, true, _) => println!(
            "three parallel axes: yes (axes 2, 3, 4; axes 5 and 6 meet): inverse kinematics is analytic (ur)"
        ),
        (false, false, reason) => {
            println!(
                "three parallel axes: no: {}",
                reason.as_deref().unwrap_or("")
            );
            match (&r.geo.family, &r.geo.reason) {
                (Some(family), _) if r.dof == 7 => println!(
                    "subproblems: yes: {family}: analytic with --solver geo; inverse kinematics \
                     is numeric by default (auto)"
                ),
                (Some(family), _) => {
                    println!("subproblems: yes: {family}: inverse kinematics is analytic (geo)")
                }
                (None, reason) => println!(
                    "subproblems: no: {}; inverse kinematics is numeric",
                    reason.as_deref().unwrap_or("")
                ),
            }
        }
    }
    for n in r.notes {
        println!("note: {n}");
    }
}

/// Runs `loadplan inspect`.
pub fn run(args: &Args) -> CliResult {
    let options = loadplan_robot::LoadOptions {
        require_chain: false,
        ..args.robot.load_options()
    };
    let robot = load(&Inputs::robot(args.file.path(), options))?.robot;
    let r = report(&robot);
    if args.json {
        print_json(&r);
    } else {
        print_text(&r);
    }
    Ok(ExitCode::SUCCESS)
}
