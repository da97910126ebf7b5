//! The search's edge check on spheres: each robot body as spheres that hold it, each
//! sphere proven clear over the part of a straight joint-space edge its own clearance
//! and speed allow.
//!
//! The model it checks, the spheres and the bounds on their motion, is
//! [`crate::spheres`].
//!
//! **Order.** Intervals are taken breadth first from the whole edge: the middle first,
//! then what is left on either side, so the edge is checked coarse to fine and a blocked
//! edge is found early. Each checked pair of the world is first a group: one sphere that
//! holds all of a body's against the obstacle (or the other body's such sphere), proven
//! by the same bound; only where that does not prove the whole interval are its sphere
//! pairs measured. At each configuration only what is still open on that interval is
//! measured; what its clearance proves over the whole interval is closed for all of it,
//! and each side left open keeps only what its own clearance does not prove over that
//! whole side. Free space needs a handful of configurations per edge; only the part near
//! contact gets dense.
//!
//! **Lanes.** The middles of up to [`LANES`] intervals, the front of the breadth-first
//! queue, are placed at once: the forward kinematics of every link with spheres in SIMD
//! lanes ([`loadplan_robot::LinkKinematics`]: IEEE double arithmetic per lane, no
//! instruction set chosen at run time), and each sphere's centre in the same lanes the
//! first time any interval of the batch asks for it. The distances are then taken one
//! interval at a time, for the entries open there: the intervals of a batch share few
//! entries (on the UR5's cages, 23% of the distances one interval needs are also needed
//! by another of its batch), so distances in configuration lanes cost more than they
//! save (6% more instructions, measured). The intervals are decided in queue order, as
//! one at a time would decide them: the answer does not depend on the lanes. The lane
//! kinematics agree with the scalar ones to about 1e-15 m per metre of reach, far inside
//! [`ROUNDING`].
//!
//! **Answers.** `Clear` is proven for the spheres, so for the bodies they hold.
//! `Blocked` is final only where the spheres are the geometry and every obstacle was
//! measured exactly ([`SphereModel::exact`]); elsewhere [`CollisionWorld::edge_clear`]
//! asks the exact segment check ([`CollisionWorld::segment_clear`]) before it says so.

use crate::segment::{Probe, SegmentOptions, SegmentResult};
use crate::spheres::{Against, RakeLanes, SphereModel};
use crate::world::{CollisionWorld, WorldWorkspace};
use loadplan_robot::FrameLanes;
use parry3d_f64::math::Vector;
use wide::f64x4;

/// Metres taken off every sphere distance before it proves an interval: covers the
/// rounding of the f64 arithmetic behind it.
pub const ROUNDING: f64 = 1e-9;

/// How many configurations are placed at once.
pub const LANES: usize = FrameLanes::LANES;

impl CollisionWorld<'_> {
    /// The certified check of the straight joint-space edge from `a` to `b` for a search:
    /// on the spheres first (see the [module docs](crate::rake)), then, where they do not
    /// prove it clear and are not the exact geometry, by the exact segment check. Clear
    /// only when every instant is proven clear of the margin.
    pub fn edge_clear(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        match self.rake(a, b, o, ws) {
            SegmentResult::Clear => SegmentResult::Clear,
            other if self.sphere_model().exact() => other,
            _ => self.segment_clear(a, b, o, ws),
        }
    }

    /// The edge check on the spheres alone: `Clear` proven, `Blocked` where a sphere
    /// pair's clearance is within `o.tolerance` of the margin, `Unproven` after
    /// `o.budget` configurations.
    pub fn rake(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        let model = self.sphere_model();
        let mut lanes = std::mem::take(&mut ws.rake);
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        // The groups' rates now; a sphere pair's when its group first opens (NaN before).
        lanes.rates.clear();
        lanes
            .rates
            .extend(model.groups.iter().map(|g| rate(&g.bounds.motion, &delta)));
        let entries = model.groups.len() + model.checks.len();
        lanes.rates.resize(entries, f64::NAN);
        lanes
            .centres
            .resize(model.spheres.len(), (0, [Vector::ZERO; LANES]));
        lanes
            .frames
            .resize(model.kinematics.link_count(), FrameLanes::identity());
        let mut probe = Rake {
            world: self,
            model,
            lanes,
            delta,
            tolerance: o.tolerance,
        };
        let first = (0..model.groups.len() as u32).collect();
        let result = self.bisect(a, b, o.budget, LANES, first, &mut probe);
        ws.rake = probe.lanes;
        result
    }
}

/// How fast a pair with motion terms `motion` approaches along an edge whose joints
/// travel `delta`, metres per unit of the edge.
fn rate(motion: &[(usize, f64)], delta: &[f64]) -> f64 {
    motion.iter().map(|&(j, k)| k * delta[j].abs()).sum()
}

/// The rake of one edge, as [`CollisionWorld::bisect`] asks it.
struct Rake<'a, 'w> {
    world: &'a CollisionWorld<'w>,
    model: &'a SphereModel,
    lanes: RakeLanes,
    delta: Vec<f64>,
    tolerance: f64,
}

impl Rake<'_, '_> {
    /// Sphere `s`'s centre in the world in lane `lane` (placed in every lane when the
    /// batch first asks).
    fn centre(&mut self, s: usize, lane: usize) -> Vector {
        let lanes = &mut self.lanes;
        if lanes.centres[s].0 != lanes.batch {
            let sphere = &self.model.spheres[s];
            let c = sphere.centre;
            let [x, y, z] = lanes.frames[sphere.frame]
                .apply(&[c.x, c.y, c.z])
                .map(f64x4::to_array);
            lanes.centres[s] = (
                lanes.batch,
                std::array::from_fn(|i| Vector::new(x[i], y[i], z[i])),
            );
        }
        lanes.centres[s].1[lane]
    }

    /// Entry `id`'s clearance beyond the margin in lane `lane`, less [`ROUNDING`].
    fn clearance(&mut self, id: usize, lane: usize) -> f64 {
        let groups = self.model.groups.len();
        let c = if id < groups {
            &self.model.groups[id].bounds
        } else {
            &self.model.checks[id - groups]
        };
        let (a, b) = (c.a, c.b);
        let centre = self.centre(a, lane);
        let distance = match b {
            Against::Obstacle(k) => self.model.obstacle_distance(k, centre),
            Against::Sphere(s) => {
                (centre - self.centre(s, lane)).length() - self.model.spheres[s].radius
            }
        };
        distance - self.model.spheres[a].radius - self.world.margin - ROUNDING
    }
}

impl Probe for Rake<'_, '_> {
    fn place(&mut self, qs: &[Vec<f64>]) {
        let q = |i: usize| qs[i.min(qs.len() - 1)].as_slice();
        let lanes = &mut self.lanes;
        lanes.batch += 1;
        self.model.kinematics.place(
            [q(0), q(1), q(2), q(3)],
            &mut lanes.steps,
            &mut lanes.frames,
        );
    }

    fn measure(
        &mut self,
        lane: usize,
        half: f64,
        entries: &[u32],
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        let groups = self.model.groups.len();
        let mut pending = std::mem::take(&mut self.lanes.pending);
        pending.clear();
        for &id in entries {
            let id = id as usize;
            if id >= groups {
                pending.push(id as u32);
                continue;
            }
            if self.clearance(id, lane) < self.lanes.rates[id] * half {
                let g = &self.model.groups[id];
                for c in g.checks.clone() {
                    let slot = groups + c as usize;
                    if self.lanes.rates[slot].is_nan() {
                        self.lanes.rates[slot] =
                            rate(&self.model.checks[c as usize].motion, &self.delta);
                    }
                    pending.push(slot as u32);
                }
            }
        }
        let mut result = Ok(());
        for &id in &pending {
            let d = self.clearance(id as usize, lane);
            if d <= self.tolerance {
                result = Err(self.model.checks[id as usize - groups].pair);
                break;
            }
            let rate = self.lanes.rates[id as usize];
            if d < rate * half {
                still.push((id, d / rate));
            }
        }
        self.lanes.pending = pending;
        result
    }
}
