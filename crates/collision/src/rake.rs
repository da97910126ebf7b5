//! The search's edge check on spheres: each robot body as spheres that hold it, each
//! sphere proven clear over the part of a straight joint-space edge its own clearance
//! and speed allow.
//!
//! The model it checks, the spheres and the bounds on their motion, is
//! [`crate::spheres`].
//!
//! **Order.** Intervals are taken breadth first from the whole edge cut in [`LANES`]
//! equal parts: their middles first, then what is left on either side of each, so the
//! edge is checked coarse to fine and a blocked edge is found early. Each checked pair of
//! the world is first a group: one sphere that holds all of a body's against the
//! obstacle (or the other body's such sphere), proven by the same bound; only where that
//! does not prove the whole interval are its sphere pairs measured, at once. At each
//! configuration only what is still open on that interval is measured; what its clearance
//! proves over the whole interval is closed for all of it, and each side left open keeps
//! only what its own clearance does not prove over that whole side. Free space needs a
//! handful of configurations per edge; only the part near contact gets dense.
//!
//! **The last hit first.** A search's edges are blocked mostly by the few pairs near its
//! trees, and a blocked edge costs what is measured before the hit. So the group that
//! blocked the last blocked edge is measured first at every configuration, and the sphere
//! pair that blocked it is tried at every configuration of a batch before anything else
//! is measured there (a hit there is a hit: the edge is blocked at that configuration).
//! On every 10th MotionBenchMaker problem these cut the search's instructions by a
//! third (UR5) and a half (Panda), with the flat entries below.
//!
//! **Lanes.** The middles of up to [`LANES`] intervals, the front of the breadth-first
//! queue, are placed at once: the forward kinematics of every link with spheres in SIMD
//! lanes ([`loadplan_robot::LinkKinematics`]: IEEE double arithmetic per lane, no
//! instruction set chosen at run time); each sphere's centre is placed in the same lanes
//! when it is first measured in the batch. Most edges are blocked, or their far groups
//! proven by the bodies' bounding spheres, before most spheres are measured: placing the
//! centres on first use rather than all at once cut a whole plan's instructions by 4% (UR5)
//! and 8% (Panda) on every 10th problem, 12% on both robots' cages.
//! The distances are then taken one interval at a time, for the entries open there (flat
//! `spheres::Entry` records): the intervals of a batch share few entries past
//! the first batch (on the UR5's cages, 23% of the distances one interval needs are also
//! needed by another of its batch), so distances in configuration lanes cost more than
//! they save (6% more instructions, measured). Whether an edge is clear does not depend
//! on the order the intervals of a batch are measured in; which blocked configuration is
//! reported may. The lane kinematics agree with the scalar ones to about 1e-15 m per
//! metre of reach, far inside [`ROUNDING`].
//!
//! **Answers.** `Clear` is proven for the spheres, so for the bodies they hold.
//! `Blocked` is final only where the spheres are the geometry and every obstacle was
//! measured exactly ([`SphereModel::exact`]); elsewhere [`CollisionWorld::edge_clear`]
//! asks the exact segment check ([`CollisionWorld::segment_clear`]) before it says so.

use crate::segment::{Probe, SegmentOptions, SegmentResult};
use crate::spheres::{Against, Check, RakeLanes, SphereModel};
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
        // Each entry's rate (a group's or a sphere pair's) when it is first measured, and
        // a sphere's speed when a rate first asks for it (NaN before): most edges are
        // blocked after a few groups.
        lanes.sphere_rates.clear();
        lanes.sphere_rates.resize(model.spheres.len(), f64::NAN);
        let entries = model.groups.len() + model.checks.len();
        lanes.rates.clear();
        lanes.rates.resize(entries, f64::NAN);
        lanes.centres.resize(model.spheres.len(), [[0.0; LANES]; 3]);
        lanes.placed.resize(model.spheres.len(), 0);
        let mut probe = Rake {
            model,
            lanes,
            delta,
            tolerance: o.tolerance,
            floor: self.margin + ROUNDING,
        };
        if probe.lanes.order.len() != model.groups.len() {
            probe.lanes.order = (0..model.groups.len() as u32).collect();
            probe.lanes.last = None;
        }
        probe.lanes.last = probe.lanes.last.filter(|&id| id < entries);
        let mut scratch = std::mem::take(&mut ws.bisection);
        scratch.first(probe.lanes.order.iter().copied());
        let result = self.bisect(a, b, o.budget, LANES, &mut probe, &mut scratch);
        ws.bisection = scratch;
        if let SegmentResult::Blocked { pair, .. } = result {
            let order = &mut probe.lanes.order;
            if let Some(at) = order.iter().position(|&g| g as usize == pair) {
                order[..=at].rotate_right(1);
            }
        }
        ws.rake = probe.lanes;
        result
    }
}

/// How fast a pair with motion terms `motion` approaches along an edge whose joints
/// travel `delta`, metres per unit of the edge.
fn rate(motion: &[(usize, f64)], delta: &[f64]) -> f64 {
    motion.iter().map(|&(j, k)| k * delta[j].abs()).sum()
}

/// How fast check `c`'s members approach along the edge: its sphere's speed against an
/// obstacle (kept in `sphere_rates` on first use, NaN before), else by its relative
/// motion terms.
fn check_rate(c: &Check, model: &SphereModel, sphere_rates: &mut [f64], delta: &[f64]) -> f64 {
    match c.relative.as_deref() {
        Some(m) => rate(m, delta),
        None => {
            let speed = &mut sphere_rates[c.a];
            if speed.is_nan() {
                *speed = rate(&model.motions[c.a], delta);
            }
            *speed
        }
    }
}

/// The rake of one edge, as [`CollisionWorld::bisect`] asks it.
struct Rake<'a> {
    model: &'a SphereModel,
    lanes: RakeLanes,
    delta: Vec<f64>,
    tolerance: f64,
    /// The margin and [`ROUNDING`], taken off every distance.
    floor: f64,
}

impl Rake<'_> {
    /// Sphere `s`'s centre in the world in every lane of the batch, placed on first use.
    fn centres(&mut self, s: usize) -> &[[f64; LANES]; 3] {
        let lanes = &mut self.lanes;
        if lanes.placed[s] != lanes.batch {
            let (step, p) = &self.model.in_steps[s];
            let frame = step.map_or(self.model.kinematics.base(), |s| &lanes.steps[s]);
            lanes.centres[s] = frame.apply(p).map(f64x4::to_array);
            lanes.placed[s] = lanes.batch;
        }
        &lanes.centres[s]
    }

    /// Sphere `s`'s centre in the world in lane `lane`.
    fn centre(&mut self, s: usize, lane: usize) -> Vector {
        let [x, y, z] = self.centres(s);
        Vector::new(x[lane], y[lane], z[lane])
    }

    /// Entry `id`'s clearance beyond the margin in lane `lane`, less [`ROUNDING`].
    fn clearance(&mut self, id: usize, lane: usize) -> f64 {
        let e = &self.model.entries[id];
        let centre = self.centre(e.a, lane);
        let distance = match e.b {
            Against::Obstacle(k) => self.model.obstacle_distance(k, centre),
            Against::Sphere(s) => (centre - self.centre(s, lane)).length(),
        };
        distance - e.offset - self.floor
    }

    /// Entry `id`'s clearance as [`Rake::clearance`] in every lane.
    fn clearance_lanes(&mut self, id: usize) -> f64x4 {
        let e = &self.model.entries[id];
        let centre = self.centres(e.a).map(f64x4::new);
        let distance = match e.b {
            Against::Obstacle(k) => self.model.obstacle_distance_lanes(k, &centre),
            Against::Sphere(s) => {
                let [x, y, z] = self.centres(s).map(f64x4::new);
                let [dx, dy, dz] = [centre[0] - x, centre[1] - y, centre[2] - z];
                (dx * dx + dy * dy + dz * dz).sqrt()
            }
        };
        distance - f64x4::splat(e.offset) - f64x4::splat(self.floor)
    }

    /// Opens group `id` in lane `lane`: measures each of its sphere pairs there (see
    /// [`Rake::measure_check`]).
    fn open(
        &mut self,
        id: usize,
        lane: usize,
        half: f64,
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        for c in self.model.groups[id].checks.clone() {
            let slot = self.rate_check(c);
            self.measure_check(slot, lane, half, still)?;
        }
        Ok(())
    }

    /// The slot of the model's sphere pair `c`, its rate set ([`Rake::rate`]).
    fn rate_check(&mut self, c: u32) -> usize {
        let slot = self.model.groups.len() + c as usize;
        self.rate(slot);
        slot
    }

    /// The rate of the entry in slot `slot` (a group's bound, or after the groups a
    /// sphere pair), found on first use.
    fn rate(&mut self, slot: usize) -> f64 {
        if self.lanes.rates[slot].is_nan() {
            let groups = self.model.groups.len();
            let check = match slot.checked_sub(groups) {
                None => &self.model.groups[slot].bounds,
                Some(c) => &self.model.checks[c],
            };
            self.lanes.rates[slot] =
                check_rate(check, self.model, &mut self.lanes.sphere_rates, &self.delta);
        }
        self.lanes.rates[slot]
    }

    /// The checked pair of the world that the sphere pair in slot `id` belongs to.
    fn pair(&self, id: usize) -> usize {
        self.model.checks[id - self.model.groups.len()].pair
    }

    /// Measures the sphere pair in slot `id` (after the groups) in lane `lane`: see
    /// [`Rake::decide`].
    fn measure_check(
        &mut self,
        id: usize,
        lane: usize,
        half: f64,
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        let d = self.clearance(id, lane);
        self.decide(id, d, half, still)
    }

    /// With the clearance `d` of the sphere pair in slot `id`: the checked pair it
    /// belongs to when it is blocked, else into `still` unless `d` proves the whole
    /// interval of half width `half`.
    fn decide(
        &mut self,
        id: usize,
        d: f64,
        half: f64,
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        if d <= self.tolerance {
            self.lanes.last = Some(id);
            return Err(self.pair(id));
        }
        let rate = self.lanes.rates[id];
        if d < rate * half {
            still.push((id as u32, d / rate));
        }
        Ok(())
    }
}

impl Probe for Rake<'_> {
    fn place(&mut self, qs: &[Vec<f64>]) {
        let q = |i: usize| qs[i.min(qs.len() - 1)].as_slice();
        let lanes = &mut self.lanes;
        self.model
            .kinematics
            .place_steps([q(0), q(1), q(2), q(3)], &mut lanes.steps);
        lanes.batch += 1;
    }

    fn quick(&mut self, lane: usize) -> Result<(), usize> {
        let Some(id) = self.lanes.last else {
            return Ok(());
        };
        if self.clearance(id, lane) <= self.tolerance {
            return Err(self.pair(id));
        }
        Ok(())
    }

    fn measure(
        &mut self,
        lane: usize,
        half: f64,
        entries: &[u32],
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        let groups = self.model.groups.len();
        for &id in entries {
            let id = id as usize;
            if id >= groups {
                self.measure_check(id, lane, half, still)?;
            } else if self.clearance(id, lane) < self.rate(id) * half {
                self.open(id, lane, half, still)?;
            }
        }
        Ok(())
    }

    /// Each group's bound in every lane at once (the first batch's intervals share their
    /// entries: all the groups, as [`CollisionWorld::rake`] starts them), then, where it
    /// does not prove a lane's interval, its sphere pairs there: group by group, so that a
    /// hit in any lane ends it early.
    fn measure_shared(
        &mut self,
        half: f64,
        entries: &[u32],
        stills: &mut [Vec<(u32, f64)>],
    ) -> Result<(), (usize, usize)> {
        let mut opened = [false; LANES];
        for &id in entries {
            let id = id as usize;
            let clearances = self.clearance_lanes(id).to_array();
            let need = self.rate(id) * half;
            let mut count = 0;
            for lane in 0..stills.len() {
                opened[lane] = clearances[lane] < need;
                count += usize::from(opened[lane]);
            }
            if count == 0 {
                continue;
            }
            for c in self.model.groups[id].checks.clone() {
                let slot = self.rate_check(c);
                // In lanes where the group opens in more than one.
                let lanes = (count > 1).then(|| self.clearance_lanes(slot).to_array());
                for (lane, still) in stills.iter_mut().enumerate() {
                    if opened[lane] {
                        let d = lanes.map_or_else(|| self.clearance(slot, lane), |d| d[lane]);
                        self.decide(slot, d, half, still)
                            .map_err(|pair| (lane, pair))?;
                    }
                }
            }
        }
        Ok(())
    }
}
