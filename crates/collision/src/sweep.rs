//! Clearance queries: at one configuration, over a whole trajectory with a certificate
//! (conservative advancement), and the sampled baseline.
//!
//! # The certified check
//!
//! Over an interval `[t, t + h]`, no point of a pair's first member moves relative to the
//! second by more than `M = sum_j r_j * travel_j(t, t + h)`: `travel_j` is the largest
//! `|q_j(s) - q_j(t)|` for `s` in the interval, exact from the trajectory's polynomials,
//! and `r_j` bounds the distance from joint `j`'s axis to any point of the moving member
//! in any configuration (prismatic joints: 1). So if the pair's clearance at `t` is `d`,
//! it stays at least `d - M` over the interval. A pair is measured again before `M`
//! since its last measurement passes `(1 - reserve) (d - margin)`, so every step
//! certifies the pair's clearance above the margin, and by `reserve (d - margin)` more.
//! Pairs whose members move alike (a body against each obstacle: the same `r_j`) advance
//! on one clock, each step the longest that fits the smallest budget any of them has
//! left, and a pair's `M` is the sum of the bounds of the steps since its measurement
//! (a joint's largest deviation over an interval is at most the sum over its parts);
//! only pairs that have used more than half their budget are measured again. A clearance
//! below `margin + tolerance` is reported as a collision (conservative: a near miss
//! within the tolerance counts as a collision). Afterwards the steps whose certified
//! lower bound is lowest are split until the bound is within `bound_tolerance` of the
//! smallest clearance measured.
//!
//! Where a pair's bounding boxes are far apart the box distance (a lower bound) stands in
//! for the exact distance; the steps are then shorter, never unsafe.
//!
//! What it assumes: the geometry as modelled (convex hulls contain their meshes, up to
//! the hull rounding that is subtracted), joints that follow the trajectory exactly, and
//! a base fixed in the world. It never reports "clear" when a collision exists.

use crate::world::{CollisionWorld, WorldWorkspace};
use loadplan_trajectory::{Trajectory, Travel, limits};
use serde::Serialize;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Settings of the certified check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckOptions {
    /// A clearance below `margin + tolerance` is a collision, metres (default 1e-5).
    pub tolerance: f64,
    /// Lower bounds (boxes, then proxy spheres) above `margin + box_threshold` are used
    /// instead of exact distances, metres (default 0.05).
    pub box_threshold: f64,
    /// Fraction of the clearance above the margin each step keeps in reserve (default
    /// 0.25).
    pub reserve: f64,
    /// The certified lower bound is refined until within this of the smallest measured
    /// clearance, metres (default 1e-3).
    pub bound_tolerance: f64,
    /// Inside a collision, the motion between probes that find its end, metres (default
    /// 1e-3).
    pub interval_resolution: f64,
    /// Stop at the first collision found (for yes/no questions such as a planner's edge
    /// checks): the report then lists that one only, and overlaps count as distance 0
    /// without the (costly) penetration depth (default false).
    pub stop_at_first: bool,
    /// Pairs (by name, in either order) checked before the others: a planner passes the
    /// pair of its last collision, so that a repeat is found early. It changes which
    /// collision a `stop_at_first` report names, never whether there is one (default
    /// none).
    pub check_first: Vec<[String; 2]>,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            box_threshold: 0.05,
            reserve: 0.25,
            bound_tolerance: 1e-3,
            interval_resolution: 1e-3,
            stop_at_first: false,
            check_first: Vec::new(),
        }
    }
}

/// A time interval in which a pair is closer than the margin (or overlaps).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Collision {
    /// First time found below the margin, seconds.
    pub t_start: f64,
    /// First time found clear again (the trajectory's end if never), seconds.
    pub t_end: f64,
    /// The pair.
    pub pair: [String; 2],
    /// The smallest clearance measured in the interval, metres (negative: overlap).
    pub min_distance: f64,
    /// Time of that measurement.
    pub at_time: f64,
    /// The configuration there: it shows the collision.
    pub configuration: Vec<f64>,
}

/// The result of a trajectory check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// True when no pair comes within the margin (certified check: for any time).
    pub clear: bool,
    /// True for the certified check, false for sampling.
    pub certified: bool,
    /// Certified check, clear: a lower bound on every pair's clearance over the whole
    /// duration. Otherwise the smallest clearance measured. Metres.
    pub min_clearance: f64,
    /// The smallest clearance measured at any instant (the true minimum is at most this).
    pub min_measured: f64,
    /// When `min_measured` was measured, seconds.
    pub at_time: f64,
    /// The pair measured there.
    pub pair: [String; 2],
    /// The margin checked against, metres.
    pub margin: f64,
    /// Exact distance queries (shape pairs).
    pub distance_queries: usize,
    /// Bounding-box distances used instead.
    pub bound_queries: usize,
    /// Collision intervals, by start time.
    pub collisions: Vec<Collision>,
    /// True when the first configuration is already closer than the margin.
    pub start_in_collision: bool,
    /// Checked pairs.
    pub pairs_checked: usize,
}

/// One pair's distance at one configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairDistance {
    /// The pair.
    pub pair: [String; 2],
    /// Signed distance, metres.
    pub distance: f64,
    /// Closest points (world frame), when computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub witness: Option<[[f64; 3]; 2]>,
}

/// Clearance at one configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClearanceReport {
    /// True when every checked pair is farther apart than the margin.
    pub clear: bool,
    /// The smallest signed distance of any checked pair, metres.
    pub min_clearance: f64,
    /// The nearest pair, with witness points.
    pub nearest: Option<PairDistance>,
    /// Pairs within the margin (or overlapping).
    pub colliding: Vec<PairDistance>,
    /// Every pair measured exactly, nearest first (those within `band` of the nearest).
    pub close_pairs: Vec<PairDistance>,
    /// The margin, metres.
    pub margin: f64,
    /// Exact distance queries made.
    pub distance_queries: usize,
    /// Checked pairs.
    pub pairs_checked: usize,
    /// Pairs whose boxes were too far apart to need an exact query.
    pub pairs_culled: usize,
}

/// A step of one pair's advancement: over `[t, t + h]` the clearance is at least `d - m`.
#[derive(Clone, Copy, Debug)]
struct Step {
    pair: usize,
    t: f64,
    h: f64,
    d: f64,
    m: f64,
    exact: bool,
}

impl Step {
    fn lower(&self) -> f64 {
        self.d - self.m
    }
}

impl PartialEq for Step {
    fn eq(&self, other: &Self) -> bool {
        self.lower() == other.lower()
    }
}
impl Eq for Step {}
impl PartialOrd for Step {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Step {
    /// Reversed, so a max-heap pops the lowest bound first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.lower().total_cmp(&self.lower())
    }
}

fn witness(points: Option<[parry3d_f64::math::Vector; 2]>) -> Option<[[f64; 3]; 2]> {
    points.map(|[a, b]| [[a.x, a.y, a.z], [b.x, b.y, b.z]])
}

struct Measure {
    value: f64,
    t: f64,
    pair: usize,
}

/// What a certified check has found so far, shared by its groups of pairs.
struct Sweep<'a, 't> {
    o: &'a CheckOptions,
    travel: &'a Travel<'t>,
    /// The configuration last measured.
    q: Vec<f64>,
    /// Every certified step.
    steps: Vec<Step>,
    /// The collisions, each with its pair's rank in the checking order.
    collisions: Vec<(usize, Collision)>,
    /// The smallest exact clearance measured.
    measured: Measure,
    start_in_collision: bool,
}

/// One pair within its group: measured at `t` (clearance at least `d`, exact or a lower
/// bound), since when its members have moved relative to each other by at most `used`
/// (metres); `open` while it is in a collision.
struct Track {
    rank: usize,
    pair: usize,
    t: f64,
    d: f64,
    exact: bool,
    used: f64,
    open: Option<Collision>,
}

impl CollisionWorld<'_> {
    /// The clearance at `q` (one value per active joint). Pairs are taken nearest box
    /// first, and exact distances computed while a pair's box distance is within `band`
    /// metres of the nearest exact distance found, unless its proxy spheres' distance is
    /// not; the rest are culled (both are lower bounds, so no measured value changes).
    pub fn clearance(&self, q: &[f64], band: f64, ws: &mut WorldWorkspace) -> ClearanceReport {
        self.set_configuration(q, ws);
        let queries_before = ws.distance_queries;
        let mut order: Vec<(f64, usize)> = (0..self.parts.pairs.len())
            .map(|p| (self.box_bound(p, ws), p))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = f64::INFINITY;
        let mut measured = Vec::new();
        let culled = |bound: f64, best: f64| bound > best + band && bound > self.margin;
        for &(bound, pair) in &order {
            if culled(bound, best) {
                break;
            }
            if culled(self.sphere_bound(pair, ws), best) {
                continue;
            }
            let d = self.pair_distance(pair, ws, true, false).0.upper;
            best = best.min(d);
            measured.push((d, pair));
        }
        measured.sort_by(|a, b| a.0.total_cmp(&b.0));
        let as_pair =
            |(d, p): (f64, usize), ws: &mut WorldWorkspace, with_witness: bool| PairDistance {
                pair: self.pair_names(p),
                distance: d,
                witness: if with_witness {
                    witness(self.pair_distance(p, ws, true, true).1)
                } else {
                    None
                },
            };
        let nearest = measured.first().map(|&m| as_pair(m, ws, true));
        let colliding = measured
            .iter()
            .filter(|m| m.0 <= self.margin)
            .map(|&m| as_pair(m, ws, false))
            .collect();
        let close_pairs = measured
            .iter()
            .filter(|m| m.0 <= best + band)
            .map(|&m| as_pair(m, ws, false))
            .collect();
        ClearanceReport {
            clear: best > self.margin,
            min_clearance: best,
            nearest,
            colliding,
            close_pairs,
            margin: self.margin,
            distance_queries: ws.distance_queries - queries_before,
            pairs_checked: self.parts.pairs.len(),
            pairs_culled: self.parts.pairs.len() - measured.len(),
        }
    }

    /// True when every checked pair is farther apart than the margin at `q` (one value
    /// per active joint): the answer of [`CollisionWorld::clearance`]'s `clear`, with
    /// exact distances only where the boxes and proxy spheres (lower bounds) come within
    /// the margin, and none after the first pair found within it.
    pub fn is_clear(&self, q: &[f64], ws: &mut WorldWorkspace) -> bool {
        self.set_configuration(q, ws);
        (0..self.parts.pairs.len()).all(|pair| {
            self.box_bound(pair, ws) > self.margin
                || self.sphere_bound(pair, ws) > self.margin
                || self.pair_distance(pair, ws, false, false).0.lower > self.margin
        })
    }

    /// Records clearance `d` of `pair` at `t` (configuration `q`) in the collision
    /// interval `open`, starting it (until `end`, unless found clear sooner) if there is
    /// none.
    fn note_collision(
        &self,
        open: &mut Option<Collision>,
        pair: usize,
        t: f64,
        end: f64,
        d: f64,
        q: &[f64],
    ) {
        let c = open.get_or_insert_with(|| Collision {
            t_start: t,
            t_end: end,
            pair: self.pair_names(pair),
            min_distance: d,
            at_time: t,
            configuration: q.to_vec(),
        });
        if d < c.min_distance {
            (c.min_distance, c.at_time, c.configuration) = (d, t, q.to_vec());
        }
    }

    /// The names of the pair measured in `m` (empty when there are no pairs).
    fn measured_pair(&self, m: &Measure) -> [String; 2] {
        if self.parts.pairs.is_empty() {
            [String::new(), String::new()]
        } else {
            self.pair_names(m.pair)
        }
    }

    /// The largest speed (m/s) of any point of a checked pair's first member relative to
    /// the second, over the whole trajectory: the rate in the motion bound, with each
    /// joint at its peak speed. A sampled check at `step = resolution / speed` moves no
    /// point by more than `resolution` between samples.
    pub fn max_point_speed(&self, trajectory: &Trajectory) -> f64 {
        let peaks = joint_speed_peaks(trajectory);
        (0..self.parts.pairs.len())
            .map(|p| self.pair_rate(p, &peaks))
            .fold(0.0, f64::max)
    }

    /// The largest relative speed (m/s) of pair `pair`'s members with every joint at
    /// its peak speed `peaks` (rad/s or m/s, per active joint).
    fn pair_rate(&self, pair: usize, peaks: &[f64]) -> f64 {
        self.parts.pairs[pair]
            .motion
            .iter()
            .map(|&(j, c)| c * peaks[j])
            .sum()
    }

    fn motion_bound(&self, pair: usize, travel: &Travel<'_>, ta: f64, tb: f64) -> f64 {
        self.parts.pairs[pair]
            .motion
            .iter()
            .map(|&(j, c)| c * travel.max_deviation(j, ta, tb))
            .sum()
    }

    /// The longest step from `t` (at most to `end`) whose motion bound stays within
    /// `budget`, and that bound: never shorter than the safe step from the peak speeds
    /// (`budget / rate`), otherwise as [`Travel::longest_step`] finds it.
    fn step_from(
        &self,
        pair: usize,
        travel: &Travel<'_>,
        rate: f64,
        t: f64,
        end: f64,
        budget: f64,
    ) -> (f64, f64) {
        let rest = end - t;
        let safe = if rate > 0.0 {
            (budget / rate).min(rest)
        } else {
            rest
        };
        if safe >= rest {
            return (rest, self.motion_bound(pair, travel, t, end));
        }
        travel.longest_step(&self.parts.pairs[pair].motion, t, end, budget, safe)
    }

    /// A lower bound on pair `pair`'s clearance at the configuration in `ws`: the box
    /// distance when it is large, else the proxy spheres' when that is, else GJK's lower
    /// bound on the signed distance, with its upper bound (the clearance measured).
    fn pair_bound(
        &self,
        pair: usize,
        o: &CheckOptions,
        ws: &mut WorldWorkspace,
    ) -> (f64, Option<f64>) {
        let boxes = self.box_bound(pair, ws);
        if boxes > self.margin + o.box_threshold {
            return (boxes, None);
        }
        let spheres = self.sphere_bound(pair, ws);
        if spheres > self.margin + o.box_threshold {
            (spheres, None)
        } else {
            let depth = !o.stop_at_first;
            let gap = self.pair_distance(pair, ws, depth, false).0;
            if gap.lower - self.margin <= o.tolerance && gap.lower < gap.upper {
                // A collision only where the distance itself is within the tolerance.
                let d = self.pair_distance_exact(pair, ws, depth);
                (d, Some(d))
            } else {
                (gap.lower, Some(gap.upper))
            }
        }
    }

    /// Advances the pairs of `group` (rank in the checking order, pair), which share their
    /// motion terms and so their motion bound, on one clock. Each step is the longest
    /// whose bound fits the smallest budget any pair has left (inside a collision:
    /// `interval_resolution`); a pair is measured again where a step ends once more than
    /// half of its budget `(1 - reserve) (d - margin)` is used. A pair's certified step
    /// runs from one measurement to the next, its bound the sum of the group's steps'
    /// (a joint's largest deviation over an interval is at most the sum over its parts).
    fn sweep_group(
        &self,
        group: &[(usize, usize)],
        rate: f64,
        s: &mut Sweep<'_, '_>,
        ws: &mut WorldWorkspace,
    ) {
        let o = s.o;
        let trajectory = s.travel.trajectory();
        let (start, end) = (trajectory.start(), trajectory.end());
        let mut tracks: Vec<Track> = group
            .iter()
            .map(|&(rank, pair)| Track {
                rank,
                pair,
                t: start,
                d: 0.0,
                exact: false,
                used: 0.0,
                open: None,
            })
            .collect();
        let budget_of = |track: &Track| {
            if track.open.is_some() {
                o.interval_resolution
            } else {
                (1.0 - o.reserve) * (track.d - self.margin) - track.used
            }
        };
        let mut due = vec![true; tracks.len()];
        let mut t = start;
        loop {
            trajectory.position_into(t, &mut s.q);
            self.set_configuration(&s.q, ws);
            for (track, &due) in tracks.iter_mut().zip(&due) {
                // At the end only collisions are measured: the other steps reach it.
                if !due || (t >= end && track.open.is_none()) {
                    continue;
                }
                if track.open.is_none() && track.t < t {
                    s.steps.push(Step {
                        pair: track.pair,
                        t: track.t,
                        h: t - track.t,
                        d: track.d,
                        m: track.used,
                        exact: track.exact,
                    });
                }
                let (d, measured) = self.pair_bound(track.pair, o, ws);
                let exact = measured.is_some();
                if let Some(m) = measured
                    && m < s.measured.value
                {
                    s.measured = Measure {
                        value: m,
                        t,
                        pair: track.pair,
                    };
                }
                if d - self.margin <= o.tolerance {
                    s.start_in_collision |= t == start;
                    let until = if o.stop_at_first { t } else { end };
                    self.note_collision(&mut track.open, track.pair, t, until, d, &s.q);
                    if o.stop_at_first {
                        s.collisions
                            .push((track.rank, track.open.take().expect("just noted")));
                        return;
                    }
                } else if let Some(mut c) = track.open.take() {
                    c.t_end = t;
                    s.collisions.push((track.rank, c));
                }
                (track.t, track.d, track.exact, track.used) = (t, d, exact, 0.0);
            }
            if t >= end {
                break;
            }
            let budget = tracks.iter().map(budget_of).fold(f64::INFINITY, f64::min);
            let (h, m) = self.step_from(group[0].1, s.travel, rate, t, end, budget);
            t = if h >= end - t { end } else { t + h };
            for (track, due) in tracks.iter_mut().zip(due.iter_mut()) {
                track.used += m;
                *due = track.open.is_some()
                    || track.used > 0.5 * (1.0 - o.reserve) * (track.d - self.margin);
            }
        }
        for track in tracks {
            match track.open {
                Some(c) => s.collisions.push((track.rank, c)),
                None if track.t < end => s.steps.push(Step {
                    pair: track.pair,
                    t: track.t,
                    h: end - track.t,
                    d: track.d,
                    m: track.used,
                    exact: track.exact,
                }),
                None => {}
            }
        }
    }

    /// The certified check of `trajectory` (one joint per active joint, in order).
    ///
    /// # Panics
    /// When the trajectory's joint count is not the robot's.
    pub fn check(
        &self,
        trajectory: &Trajectory,
        o: &CheckOptions,
        ws: &mut WorldWorkspace,
    ) -> CheckReport {
        assert_eq!(
            trajectory.dof(),
            self.robot.dof(),
            "one trajectory joint per active joint"
        );
        let (queries0, bounds0) = (ws.distance_queries, ws.bound_queries);
        ws.warm_starts(true);
        let peaks = joint_speed_peaks(trajectory);
        let travel = Travel::new(trajectory);
        let start = trajectory.start();
        let mut sweep = Sweep {
            o,
            travel: &travel,
            q: vec![0.0; trajectory.dof()],
            steps: Vec::new(),
            collisions: Vec::new(),
            measured: Measure {
                value: f64::INFINITY,
                t: start,
                pair: 0,
            },
            start_in_collision: false,
        };
        let named: Vec<bool> = if o.check_first.is_empty() {
            vec![false; self.parts.pairs.len()]
        } else {
            (0..self.parts.pairs.len())
                .map(|p| {
                    let [a, b] = self.pair_names(p);
                    o.check_first
                        .iter()
                        .any(|[x, y]| (*x == a && *y == b) || (*x == b && *y == a))
                })
                .collect()
        };
        // Stable: the named pairs first, each part in the world's order.
        let mut order: Vec<usize> = (0..self.parts.pairs.len()).collect();
        order.sort_by_key(|&p| !named[p]);
        // Pairs whose members move alike (a body against each obstacle) advance together;
        // a named pair alone, so that it is checked before any other.
        let mut groups: Vec<Vec<(usize, usize)>> = Vec::new();
        for (rank, &pair) in order.iter().enumerate() {
            let motion = &self.parts.pairs[pair].motion;
            match groups.iter_mut().find(|g| {
                !named[pair] && !named[g[0].1] && self.parts.pairs[g[0].1].motion == *motion
            }) {
                Some(g) => g.push((rank, pair)),
                None => groups.push(vec![(rank, pair)]),
            }
        }
        for group in &groups {
            let rate = self.pair_rate(group[0].1, &peaks);
            self.sweep_group(group, rate, &mut sweep, ws);
            if o.stop_at_first && !sweep.collisions.is_empty() {
                break;
            }
        }
        let Sweep {
            steps,
            mut collisions,
            mut measured,
            start_in_collision,
            ..
        } = sweep;
        // By start, then in the order the pairs were checked.
        collisions.sort_by(|a, b| a.1.t_start.total_cmp(&b.1.t_start).then(a.0.cmp(&b.0)));
        let collisions: Vec<Collision> = collisions.into_iter().map(|(_, c)| c).collect();
        let clear = collisions.is_empty();
        let min_clearance = if clear {
            self.refine(&travel, steps, &mut measured, o, ws)
        } else {
            collisions
                .iter()
                .map(|c| c.min_distance)
                .fold(f64::INFINITY, f64::min)
        };
        ws.warm_starts(false);
        CheckReport {
            clear,
            certified: true,
            min_clearance,
            min_measured: measured.value,
            at_time: measured.t,
            pair: self.measured_pair(&measured),
            margin: self.margin,
            distance_queries: ws.distance_queries - queries0,
            bound_queries: ws.bound_queries - bounds0,
            collisions,
            start_in_collision,
            pairs_checked: self.parts.pairs.len(),
        }
    }

    /// Splits the steps with the lowest certified bound (upgrading box bounds to exact
    /// distances first) until the lowest bound is within `bound_tolerance` of the
    /// smallest measured clearance; returns the certified lower bound.
    fn refine(
        &self,
        travel: &Travel<'_>,
        steps: Vec<Step>,
        measured: &mut Measure,
        o: &CheckOptions,
        ws: &mut WorldWorkspace,
    ) -> f64 {
        let trajectory = travel.trajectory();
        let mut heap: BinaryHeap<Step> = steps.into_iter().collect();
        let mut q = vec![0.0; trajectory.dof()];
        let mut budget = 20_000usize;
        while let Some(step) = heap.pop() {
            if step.lower() >= measured.value - o.bound_tolerance || budget == 0 {
                return step.lower().min(measured.value);
            }
            budget -= 1;
            let mut probe = |t: f64, ws: &mut WorldWorkspace| {
                trajectory.position_into(t, &mut q);
                self.set_configuration(&q, ws);
                let gap = self.pair_distance(step.pair, ws, true, false).0;
                if gap.upper < measured.value {
                    *measured = Measure {
                        value: gap.upper,
                        t,
                        pair: step.pair,
                    };
                }
                gap.lower
            };
            if !step.exact {
                let d = probe(step.t, ws);
                heap.push(Step {
                    d,
                    exact: true,
                    ..step
                });
                continue;
            }
            let half = 0.5 * step.h;
            let mid = step.t + half;
            let d_mid = probe(mid, ws);
            heap.push(Step {
                h: half,
                m: self.motion_bound(step.pair, travel, step.t, mid),
                ..step
            });
            heap.push(Step {
                t: mid,
                h: half,
                d: d_mid,
                m: self.motion_bound(step.pair, travel, mid, step.t + step.h),
                ..step
            });
        }
        measured.value
    }

    /// The baseline: the configuration at `start, start + step, ...` (and the end), each
    /// pair checked exactly when its boxes are within the margin, as sampling checkers do.
    /// Consecutive colliding samples of a pair form one interval.
    pub fn check_sampled(
        &self,
        trajectory: &Trajectory,
        step: f64,
        ws: &mut WorldWorkspace,
    ) -> CheckReport {
        assert!(step > 0.0, "positive step");
        let (queries0, bounds0) = (ws.distance_queries, ws.bound_queries);
        let mut q = vec![0.0; trajectory.dof()];
        let mut measured = Measure {
            value: f64::INFINITY,
            t: trajectory.start(),
            pair: 0,
        };
        let mut open: Vec<Option<Collision>> = vec![None; self.parts.pairs.len()];
        let mut collisions = Vec::new();
        let mut start_in_collision = false;
        let times = trajectory.sample_times(step);
        for (k, &t) in times.iter().enumerate() {
            trajectory.position_into(t, &mut q);
            self.set_configuration(&q, ws);
            for pair in 0..self.parts.pairs.len() {
                if self.box_bound(pair, ws) > self.margin {
                    if let Some(c) = open[pair].take() {
                        collisions.push(Collision { t_end: t, ..c });
                    }
                    continue;
                }
                // Not a warm-started run: the distance is measured exactly.
                let d = self.pair_distance(pair, ws, true, false).0.upper;
                if d < measured.value {
                    measured = Measure { value: d, t, pair };
                }
                if d <= self.margin {
                    start_in_collision |= k == 0;
                    self.note_collision(&mut open[pair], pair, t, trajectory.end(), d, &q);
                } else if let Some(c) = open[pair].take() {
                    collisions.push(Collision { t_end: t, ..c });
                }
            }
        }
        collisions.extend(open.into_iter().flatten());
        collisions.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
        CheckReport {
            clear: collisions.is_empty(),
            certified: false,
            min_clearance: measured.value,
            min_measured: measured.value,
            at_time: measured.t,
            pair: self.measured_pair(&measured),
            margin: self.margin,
            distance_queries: ws.distance_queries - queries0,
            bound_queries: ws.bound_queries - bounds0,
            collisions,
            start_in_collision,
            pairs_checked: self.parts.pairs.len(),
        }
    }
}

/// Peak |velocity| of every joint over the whole trajectory (exact).
fn joint_speed_peaks(trajectory: &Trajectory) -> Vec<f64> {
    (0..trajectory.dof())
        .map(|j| limits::peak(trajectory, j, 1).value)
        .collect()
}
