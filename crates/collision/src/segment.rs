//! The certified check of one straight joint-space segment, for a planner's edges.
//!
//! Along `q(s) = a + s (b - a)`, `s` in `[0, 1]`, joint `j` travels `|b_j - a_j|` per unit
//! of `s`, so no point of a pair's first member moves relative to the second by more
//! than `rate * |s' - s|`, `rate = sum_j r_j |b_j - a_j|` with the motion coefficients
//! `r_j` the trajectory check uses. A lower bound `d` on the pair's distance at `s` thus
//! proves it clear of the margin on `[s - rho, s + rho]`, `rho = (d - margin) / rate`.
//! Intervals are taken breadth first from the whole segment (so a blocked edge is found
//! early): at the middle of each, the forward kinematics once, then per pair still open
//! there the cheaper bound that proves it over the whole interval: the bounding boxes,
//! then the proxy spheres ([`crate::proxy`]), then the exact distance. What no bound
//! proves is split around the part proven: by the exact distance, or by the better of
//! the two lower bounds where that is well above the margin (`bound_threshold`).
//!
//! A segment is clear only when every instant is proven; it is blocked at a
//! configuration where an exact distance is within `tolerance` of the margin, or when the
//! work budget runs out first (not proven, so not clear: the answer stays certified).

use crate::world::{CollisionWorld, WorldWorkspace};
use std::collections::VecDeque;

/// Settings of [`CollisionWorld::segment_clear`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentOptions {
    /// An exact distance below `margin + tolerance` blocks the segment, metres.
    pub tolerance: f64,
    /// A lower bound (boxes, proxy spheres) above `margin + bound_threshold` stands in
    /// for the exact distance where it cannot prove a whole interval: the part it does
    /// prove is cut out, and the rest is checked closer (metres).
    pub bound_threshold: f64,
    /// Configurations placed before the segment counts as not proven.
    pub budget: usize,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            bound_threshold: 0.05,
            budget: 4096,
        }
    }
}

/// What a segment check found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentResult {
    /// Every instant proven clear of the margin.
    Clear,
    /// A configuration at `s` (`q(s) = a + s (b - a)`) within `tolerance` of the margin.
    Blocked {
        /// Where along the segment, in `[0, 1]`.
        s: f64,
        /// The checked pair found there (see [`CollisionWorld::pair_names`]).
        pair: usize,
    },
    /// The budget ran out before every instant was proven.
    Unproven,
}

impl SegmentResult {
    /// True for [`SegmentResult::Clear`].
    pub fn is_clear(&self) -> bool {
        matches!(self, SegmentResult::Clear)
    }
}

/// What [`CollisionWorld::bisect`] asks of an edge check: to place the middles of a
/// batch of intervals, then to measure each of them, in order.
pub(crate) trait Probe {
    /// Places the configurations `qs` (one per interval of the batch, at most the lanes
    /// the search was given).
    fn place(&mut self, qs: &[Vec<f64>]);

    /// At the middle of the batch's interval `lane` (half width `half`, open entries
    /// `entries`): puts in `still` each entry it does not prove over the whole interval,
    /// with the reach about the middle that it does prove; or names the checked pair
    /// found blocked there.
    fn measure(
        &mut self,
        lane: usize,
        half: f64,
        entries: &[u32],
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize>;

    /// Before any interval of a batch is measured: the checked pair found blocked at the
    /// middle of the batch's interval `lane` by a quick test (such as the pair that
    /// blocked the last edge), if any. A hit must mean what a blocked `measure` means: a
    /// pair within the tolerance of the margin there, whatever else is proven.
    fn quick(&mut self, _lane: usize) -> Result<(), usize> {
        Ok(())
    }

    /// [`Probe::measure`] for every interval of a batch that shares its open `entries`
    /// and (at most) its half width `half`, as the first batch does: one `still` per
    /// interval, in lane order; or the first lane found blocked and its pair. The order
    /// of the measures is the probe's.
    fn measure_shared(
        &mut self,
        half: f64,
        entries: &[u32],
        stills: &mut [Vec<(u32, f64)>],
    ) -> Result<(), (usize, usize)> {
        for (lane, still) in stills.iter_mut().enumerate() {
            self.measure(lane, half, entries, still)
                .map_err(|pair| (lane, pair))?;
        }
        Ok(())
    }
}

/// [`CollisionWorld::segment_clear`]'s probe: every pair, by boxes, proxy spheres and
/// exact distances, at one configuration at a time.
struct Segment<'a, 'w> {
    world: &'a CollisionWorld<'w>,
    ws: &'a mut WorldWorkspace,
    rates: Vec<f64>,
    options: &'a SegmentOptions,
}

impl Probe for Segment<'_, '_> {
    fn place(&mut self, qs: &[Vec<f64>]) {
        self.world.set_configuration(&qs[0], self.ws);
    }

    fn measure(
        &mut self,
        _: usize,
        half: f64,
        pairs: &[u32],
        still: &mut Vec<(u32, f64)>,
    ) -> Result<(), usize> {
        let (world, ws, o) = (self.world, &mut *self.ws, self.options);
        for &pair in pairs {
            let p = pair as usize;
            let need = self.rates[p] * half;
            let allowance = |d: f64| d - world.margin;
            let boxes = world.box_bound(p, ws);
            if allowance(boxes) > need {
                continue;
            }
            let bound = boxes.max(world.sphere_bound(p, ws));
            if allowance(bound) > need {
                continue;
            }
            let d = if allowance(bound) > o.bound_threshold {
                bound
            } else {
                let gap = world.pair_distance(p, ws, false, false).0;
                let mut d = gap.lower;
                if allowance(d) <= o.tolerance && d < gap.upper {
                    // Blocked only where the distance itself is within the tolerance.
                    d = world.pair_distance_exact(p, ws, false);
                }
                if allowance(d) <= o.tolerance {
                    return Err(p);
                }
                if allowance(d) > need {
                    continue;
                }
                d
            };
            still.push((pair, allowance(d) / self.rates[p]));
        }
        Ok(())
    }
}

/// The buffers of [`CollisionWorld::bisect`], kept in the workspace from edge to edge.
#[derive(Default)]
pub(crate) struct Bisection {
    /// The entries of the open intervals, from the first parts' ([`Bisection::first`]).
    arena: Vec<u32>,
    /// The open intervals: their ends and their entries' range of `arena`.
    open: VecDeque<(f64, f64, std::ops::Range<usize>)>,
    /// The configurations of a batch.
    qs: Vec<Vec<f64>>,
    /// The intervals of a batch.
    batch: Vec<(f64, f64, std::ops::Range<usize>)>,
    /// Per lane of a batch, the entries it did not prove and their reaches.
    stills: Vec<Vec<(u32, f64)>>,
}

impl Bisection {
    /// Sets the entries of the first parts of the next search: `first`.
    pub(crate) fn first(&mut self, first: impl IntoIterator<Item = u32>) {
        self.arena.clear();
        self.arena.extend(first);
    }
}

impl CollisionWorld<'_> {
    /// The certified check of the straight joint-space segment from `a` to `b` (one value
    /// per active joint each): see the [module docs](crate::segment).
    pub fn segment_clear(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        ws.warm_starts(true);
        let result = self.segment_search(a, b, o, ws);
        ws.warm_starts(false);
        result
    }

    /// [`CollisionWorld::segment_clear`]'s search: every pair through
    /// [`CollisionWorld::bisect`], one configuration at a time.
    fn segment_search(
        &self,
        a: &[f64],
        b: &[f64],
        o: &SegmentOptions,
        ws: &mut WorldWorkspace,
    ) -> SegmentResult {
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let rates = self
            .parts
            .pairs
            .iter()
            .map(|p| p.motion.iter().map(|&(j, c)| c * delta[j].abs()).sum())
            .collect();
        let mut scratch = std::mem::take(&mut ws.bisection);
        scratch.first(0..self.parts.pairs.len() as u32);
        let mut probe = Segment {
            world: self,
            ws,
            rates,
            options: o,
        };
        let result = self.bisect(a, b, o.budget, 1, &mut probe, &mut scratch);
        ws.bisection = scratch;
        result
    }

    /// The breadth-first search along `q(s) = a + s (b - a)` that the edge checks share:
    /// the middles of `lanes` equal parts of the segment first, then what is left on
    /// either side of each. The intervals are taken from the front of the queue up to
    /// `lanes` at a time: `probe` places their middles (at most `budget` in all), tries its
    /// quick test at each, then measures each in order, given its half width and its open
    /// entries (for each first part, those set by [`Bisection::first`]). What no entry
    /// leaves open is proven; each side beyond the shortest reach is searched again with
    /// the entries whose own reach does not cover it. The buffers are `scratch`'s.
    pub(crate) fn bisect(
        &self,
        a: &[f64],
        b: &[f64],
        budget: usize,
        lanes: usize,
        probe: &mut dyn Probe,
        scratch: &mut Bisection,
    ) -> SegmentResult {
        // Each open interval: its ends and its entries, a range of `arena` (which grows
        // by the entries of each interval pushed, and is cleared with the next edge).
        let Bisection {
            arena,
            open,
            qs,
            batch,
            stills,
        } = scratch;
        open.clear();
        for i in 0..lanes {
            let (lo, hi) = (i as f64 / lanes as f64, (i + 1) as f64 / lanes as f64);
            open.push_back((lo, hi, 0..arena.len()));
        }
        qs.resize_with(lanes, Vec::new);
        for q in qs.iter_mut() {
            q.clear();
            q.extend_from_slice(a);
        }
        stills.resize_with(lanes, Vec::new);
        let mut placed = 0;
        while !open.is_empty() {
            if placed == budget {
                return SegmentResult::Unproven;
            }
            let k = lanes.min(open.len()).min(budget - placed);
            let shared = placed == 0;
            placed += k;
            batch.clear();
            batch.extend(open.drain(..k));
            for ((lo, hi, _), q) in batch.iter().zip(qs.iter_mut()) {
                let mid = 0.5 * (lo + hi);
                for (x, (start, end)) in q.iter_mut().zip(a.iter().zip(b)) {
                    *x = start + mid * (end - start);
                }
            }
            probe.place(&qs[..k]);
            let blocked = |(lo, hi, _): &(f64, f64, _), pair| SegmentResult::Blocked {
                s: 0.5 * (lo + hi),
                pair,
            };
            for (lane, interval) in batch.iter().enumerate() {
                if let Err(pair) = probe.quick(lane) {
                    return blocked(interval, pair);
                }
            }
            stills.iter_mut().for_each(Vec::clear);
            if shared {
                // The first batch: equal parts, each with every entry.
                let half = batch
                    .iter()
                    .map(|(lo, hi, _)| 0.5 * (hi - lo))
                    .fold(0.0, f64::max);
                let entries = &arena[batch[0].2.clone()];
                if let Err((lane, pair)) = probe.measure_shared(half, entries, &mut stills[..k]) {
                    return blocked(&batch[lane], pair);
                }
            } else {
                for (lane, interval) in batch.iter().enumerate() {
                    let (lo, hi, entries) = interval;
                    let half = 0.5 * (hi - lo);
                    if let Err(pair) =
                        probe.measure(lane, half, &arena[entries.clone()], &mut stills[lane])
                    {
                        return blocked(interval, pair);
                    }
                }
            }
            for ((lo, hi, _), still) in batch.drain(..).zip(stills.iter()) {
                let mid = 0.5 * (lo + hi);
                let reach = still.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
                if mid - reach > lo {
                    let start = arena.len();
                    arena.extend(still.iter().filter(|c| mid - c.1 > lo).map(|c| c.0));
                    open.push_back((lo, mid - reach, start..arena.len()));
                }
                if mid + reach < hi {
                    let start = arena.len();
                    arena.extend(still.iter().filter(|c| mid + c.1 < hi).map(|c| c.0));
                    open.push_back((mid + reach, hi, start..arena.len()));
                }
            }
        }
        SegmentResult::Clear
    }
}
