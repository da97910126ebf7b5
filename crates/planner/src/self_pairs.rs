//! Which link pairs an SRDF may disable, found as MoveIt's Setup Assistant finds them
//! (`loadplan srdf`): pairs of links that are adjacent, always in collision, or never in
//! collision over seeded random configurations within the joint limits.
//!
//! - **Adjacent**: a link with collision geometry and the nearest link above it that has
//!   some (links without geometry are passed through, as the Setup Assistant does).
//! - **Always**: in contact at the default pose and in every sample.
//! - **Never**: in contact in no sample and not at the default pose.
//! - A pair in contact at the default pose but not in every sample (the Setup Assistant's
//!   "Default") stays enabled, and is listed: disabling it could hide a real collision.
//!
//! The default pose is every joint at 0, or at the limit nearest 0. Contact means a
//! signed distance of at most 0 between the link bodies as loadplan checks them (the
//! dilated hulls or triangle meshes of the URDF's collision geometry). A pair that
//! collides in a fraction `p` of the configurations is seen in `n` samples with
//! probability `1 - (1 - p)^n`: for the default 10,000 and `p` = 1%, all but 2e-44.
//!
//! The samples are drawn from a seeded generator, so the result is the same on every
//! machine. Every movable joint must be on the planning chain: a joint held still would
//! make "never" mean "never at this joint's one position".

use loadplan_collision::{CollisionWorld, DisabledPair};
use loadplan_robot::Robot;
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;

/// Why a pair is disabled, as MoveIt's SRDF files name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    /// The links are joined by a joint (passing through links without geometry).
    Adjacent,
    /// In contact in every configuration tried.
    Always,
    /// In contact in no configuration tried.
    Never,
}

impl Reason {
    /// The `reason` attribute's value.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Adjacent => "Adjacent",
            Reason::Always => "Always",
            Reason::Never => "Never",
        }
    }
}

/// How the configurations are drawn.
#[derive(Clone, Copy, Debug)]
pub struct SampleOptions {
    /// Random configurations within the limits (continuous joints over one turn).
    pub samples: usize,
    /// Seed of the generator.
    pub seed: u64,
}

impl Default for SampleOptions {
    fn default() -> Self {
        SampleOptions {
            samples: 10_000,
            seed: 1,
        }
    }
}

/// What the sampling found: the pairs to disable (in name order) and the pairs in contact
/// at the default pose that stay enabled.
#[derive(Clone, Debug)]
pub struct SelfPairs {
    /// The pairs to disable, each with its reason.
    pub disabled: Vec<([String; 2], Reason)>,
    /// In contact at the default pose but not always: left enabled.
    pub default_contacts: Vec<[String; 2]>,
    /// Pairs that collide in some samples only: left enabled.
    pub sometimes: usize,
    /// The samples drawn.
    pub samples: usize,
}

/// A disabled pair of an SRDF that collided in a sample, with that configuration (the
/// chain's active joints, rad or m).
#[derive(Clone, Debug)]
pub struct AuditFinding {
    /// The pair as the SRDF disables it.
    pub pair: DisabledPair,
    /// A configuration where its links are in contact.
    pub q: Vec<f64>,
    /// Their signed distance there, metres.
    pub distance: f64,
}

/// The movable joints that are not active on `robot`'s chain, by name: sampling the chain
/// would hold them still.
fn held_joints(robot: &Robot) -> Vec<&str> {
    let active = robot.active_joint_names();
    robot
        .joints()
        .iter()
        .filter(|j| j.kind.is_movable() && j.mimic.is_none())
        .map(|j| j.name.as_str())
        .filter(|n| !active.contains(n))
        .collect()
}

/// Draws the default pose, then `options.samples` configurations, and calls `visit` with
/// whether it is the default pose, the configuration and the link pairs in contact there
/// (in name order), with their distances. An error names the movable joints off the chain.
fn sample_contacts(
    robot: &Robot,
    options: SampleOptions,
    mut visit: impl FnMut(bool, &[f64], &[([String; 2], f64)]),
) -> Result<(), String> {
    let held = held_joints(robot);
    if !held.is_empty() {
        return Err(format!(
            "joint(s) {} move but are not on the planning chain, so sampling would hold them still: give --tip (and --base) so that the chain holds every movable joint",
            held.join(", ")
        ));
    }
    let world = CollisionWorld::every_link_pair(robot);
    let mut ws = world.workspace();
    let ranges: Vec<(f64, f64)> = robot
        .active_joints()
        .map(|j| j.limits.sampling_range())
        .collect();
    let contacts = |q: &[f64], ws: &mut loadplan_collision::WorldWorkspace| {
        world
            .clearance(q, 0.0, ws)
            .colliding
            .into_iter()
            .map(|c| (ordered(&c.pair[0], &c.pair[1]), c.distance))
            .collect::<Vec<_>>()
    };
    let default: Vec<f64> = ranges
        .iter()
        .map(|&(lo, hi)| 0.0_f64.clamp(lo, hi))
        .collect();
    visit(true, &default, &contacts(&default, &mut ws));
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(options.seed);
    let mut q = vec![0.0; ranges.len()];
    for _ in 0..options.samples {
        for (v, &(lo, hi)) in q.iter_mut().zip(&ranges) {
            *v = if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            };
        }
        visit(false, &q, &contacts(&q, &mut ws));
    }
    Ok(())
}

/// The pair of `a` and `b` in name order.
fn ordered(a: &str, b: &str) -> [String; 2] {
    if a <= b {
        [a.to_string(), b.to_string()]
    } else {
        [b.to_string(), a.to_string()]
    }
}

/// The adjacent pairs of `robot`: each link with collision geometry and the nearest link
/// above it that has some.
fn adjacent_pairs(robot: &Robot) -> Vec<[String; 2]> {
    let links = robot.links();
    let solid = |l: usize| !links[l].collision.is_empty();
    let parent = |l: usize| links[l].parent_joint.map(|j| robot.joints()[j].parent);
    let mut pairs = Vec::new();
    for l in (0..links.len()).filter(|&l| solid(l)) {
        let mut above = parent(l);
        while let Some(p) = above.filter(|&p| !solid(p)) {
            above = parent(p);
        }
        if let Some(p) = above {
            pairs.push(ordered(&links[l].name, &links[p].name));
        }
    }
    pairs
}

/// Samples `robot`'s self contacts and classifies its link pairs (see the module docs).
pub fn find(robot: &Robot, options: SampleOptions) -> Result<SelfPairs, String> {
    // Per pair: whether in contact at the default pose, and in how many samples.
    let mut seen: BTreeMap<[String; 2], (bool, usize)> = BTreeMap::new();
    sample_contacts(robot, options, |at_default, _, contacts| {
        for (pair, _) in contacts {
            let entry = seen.entry(pair.clone()).or_default();
            if at_default {
                entry.0 = true;
            } else {
                entry.1 += 1;
            }
        }
    })?;
    let adjacent = adjacent_pairs(robot);
    let bodies: Vec<&str> = robot
        .links()
        .iter()
        .filter(|l| !l.collision.is_empty())
        .map(|l| l.name.as_str())
        .collect();
    let mut found = SelfPairs {
        disabled: Vec::new(),
        default_contacts: Vec::new(),
        sometimes: 0,
        samples: options.samples,
    };
    for (i, a) in bodies.iter().enumerate() {
        for b in &bodies[i + 1..] {
            let pair = ordered(a, b);
            let (at_default, count) = seen.get(&pair).copied().unwrap_or_default();
            if adjacent.contains(&pair) {
                found.disabled.push((pair, Reason::Adjacent));
            } else if at_default && count == options.samples {
                found.disabled.push((pair, Reason::Always));
            } else if !at_default && count == 0 {
                found.disabled.push((pair, Reason::Never));
            } else if at_default {
                found.default_contacts.push(pair);
            } else {
                found.sometimes += 1;
            }
        }
    }
    found.disabled.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(found)
}

/// The pairs of `disabled` (an SRDF's) that are in contact in a sample, the first such
/// configuration of each; pairs that loadplan never checks anyway (adjacent through one
/// joint, or rigidly connected) are left out.
pub fn audit(
    robot: &Robot,
    disabled: &[DisabledPair],
    options: SampleOptions,
) -> Result<Vec<AuditFinding>, String> {
    let structural: Vec<[String; 2]> =
        CollisionWorld::new(robot, &loadplan_collision::Scene::empty(), &[], None)
            .map_err(|e| e.to_string())?
            .allowed_pairs()
            .iter()
            .map(|p| ordered(&p.a, &p.b))
            .collect();
    let keys: Vec<[String; 2]> = disabled
        .iter()
        .map(|d| ordered(&d.link1, &d.link2))
        .collect();
    let mut findings: Vec<Option<AuditFinding>> = vec![None; disabled.len()];
    sample_contacts(robot, options, |_, q, contacts| {
        for (pair, distance) in contacts {
            if structural.contains(pair) {
                continue;
            }
            for ((d, key), slot) in disabled.iter().zip(&keys).zip(findings.iter_mut()) {
                if slot.is_none() && key == pair {
                    *slot = Some(AuditFinding {
                        pair: d.clone(),
                        q: q.to_vec(),
                        distance: *distance,
                    });
                }
            }
        }
    })?;
    Ok(findings.into_iter().flatten().collect())
}

/// The SRDF of `found` for the robot named `robot_name`: one `<disable_collisions>` per
/// pair, written by quick-xml.
pub fn srdf_text(robot_name: &str, found: &SelfPairs) -> String {
    use quick_xml::Writer;
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    let written: std::io::Result<()> = (|| {
        writer
            .create_element("robot")
            .with_attribute(("name", robot_name))
            .write_inner_content(|w| {
                for (pair, reason) in &found.disabled {
                    w.create_element("disable_collisions")
                        .with_attributes([
                            ("link1", pair[0].as_str()),
                            ("link2", pair[1].as_str()),
                            ("reason", reason.as_str()),
                        ])
                        .write_empty()?;
                }
                Ok(())
            })?;
        Ok(())
    })();
    written.expect("writing to memory cannot fail");
    let body = String::from_utf8(writer.into_inner()).expect("quick-xml writes UTF-8");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}
