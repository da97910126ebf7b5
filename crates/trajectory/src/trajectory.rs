//! The trajectory: per joint, one polynomial piece per interval between break times,
//! evaluated exactly. Every method (B-splines, quintic segments, straight segments
//! between samples) produces this form, and the JSON file stores it.

use crate::TrajectoryError;
use crate::poly::{Poly, Roots};
use serde::{Deserialize, Serialize};

/// A joint trajectory `q(t)`: break times `t_0 < ... < t_m` (seconds) and, for each of
/// the `m` pieces and each joint, the coefficients of a polynomial in the local time
/// `tau = t - t_i` (lowest power first). Positions are in radians (metres for prismatic
/// joints). Outside `[t_0, t_m]` the trajectory holds its end positions at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    joint_names: Vec<String>,
    label: String,
    degree: usize,
    breaks: Vec<f64>,
    /// `coefficients[((piece * dof) + joint) * (degree + 1) + k]`.
    coefficients: Vec<f64>,
}

/// Position, velocity, acceleration and jerk of every joint at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time, seconds.
    pub t: f64,
    /// Positions, rad or m.
    pub position: Vec<f64>,
    /// Velocities, rad/s or m/s.
    pub velocity: Vec<f64>,
    /// Accelerations, rad/s^2 or m/s^2.
    pub acceleration: Vec<f64>,
    /// Jerks, rad/s^3 or m/s^3.
    pub jerk: Vec<f64>,
}

impl Trajectory {
    /// A trajectory from its parts, checked: at least one piece, strictly increasing
    /// finite breaks, one name per joint, finite coefficients of the right count.
    pub fn new(
        joint_names: Vec<String>,
        label: &str,
        degree: usize,
        breaks: Vec<f64>,
        coefficients: Vec<f64>,
    ) -> Result<Self, TrajectoryError> {
        let invalid = |m: String| Err(TrajectoryError::Invalid(m));
        if degree > 5 {
            return invalid(format!("degree {degree}: at most 5"));
        }
        if breaks.len() < 2 {
            return invalid(format!(
                "{} break time(s): at least two are needed",
                breaks.len()
            ));
        }
        if let Some(i) = breaks.iter().position(|t| !t.is_finite()) {
            return invalid(format!("break time {i} is not a finite number"));
        }
        if let Some(i) = (1..breaks.len()).find(|&i| breaks[i] <= breaks[i - 1]) {
            return invalid(format!(
                "break time {i} ({}) is not after the previous one ({})",
                breaks[i],
                breaks[i - 1]
            ));
        }
        if joint_names.is_empty() {
            return invalid("no joints".into());
        }
        let expected = (breaks.len() - 1) * joint_names.len() * (degree + 1);
        if coefficients.len() != expected {
            return invalid(format!(
                "{} coefficients where {expected} are needed",
                coefficients.len()
            ));
        }
        if coefficients.iter().any(|c| !c.is_finite()) {
            return invalid("a coefficient is not a finite number".into());
        }
        Ok(Self {
            joint_names,
            label: label.to_string(),
            degree,
            breaks,
            coefficients,
        })
    }

    /// Straight segments in joint space between samples `positions[i]` at `times[i]`:
    /// the reading of a CSV of samples.
    pub fn from_samples(
        joint_names: Vec<String>,
        times: &[f64],
        positions: &[Vec<f64>],
    ) -> Result<Self, TrajectoryError> {
        let key = crate::KeyPoints::new(times.to_vec(), positions)?;
        if key.dof() != joint_names.len() {
            return Err(TrajectoryError::WrongLength {
                what: "joint names".into(),
                got: joint_names.len(),
                expected: key.dof(),
            });
        }
        let mut coefficients = Vec::with_capacity((key.len() - 1) * key.dof() * 2);
        for i in 0..key.len() - 1 {
            let h = times[i + 1] - times[i];
            for j in 0..key.dof() {
                let (a, b) = (key.point(i)[j], key.point(i + 1)[j]);
                coefficients.push(a);
                coefficients.push((b - a) / h);
            }
        }
        Self::new(joint_names, "linear", 1, times.to_vec(), coefficients)
    }

    /// Joint names, in joint order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// What produced the trajectory (`bspline`, `quintic`, `linear`, ...).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Polynomial degree of the pieces.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Break times `t_0..t_m`, seconds.
    pub fn breaks(&self) -> &[f64] {
        &self.breaks
    }

    /// Number of pieces.
    pub fn pieces(&self) -> usize {
        self.breaks.len() - 1
    }

    /// Start time `t_0`.
    pub fn start(&self) -> f64 {
        self.breaks[0]
    }

    /// End time `t_m`.
    pub fn end(&self) -> f64 {
        self.breaks[self.breaks.len() - 1]
    }

    /// `t_m - t_0`, seconds.
    pub fn duration(&self) -> f64 {
        self.end() - self.start()
    }

    /// Piece `piece` of joint `joint`, a polynomial in local time from `breaks[piece]`.
    pub fn piece(&self, piece: usize, joint: usize) -> Poly {
        let stride = self.degree + 1;
        let at = (piece * self.dof() + joint) * stride;
        Poly::new(&self.coefficients[at..at + stride])
    }

    /// Index of the piece containing `t` (the last piece for `t >= t_m`, the first for
    /// `t < t_0`).
    pub fn piece_index(&self, t: f64) -> usize {
        let upper = self.breaks.partition_point(|&b| b <= t);
        upper.clamp(1, self.pieces()) - 1
    }

    /// Derivative `order` (0 position, 1 velocity, ...) of joint `joint` at `t`; outside
    /// `[t_0, t_m]` the end position, with zero derivatives.
    pub fn value(&self, joint: usize, order: usize, t: f64) -> f64 {
        let clamped = t.clamp(self.start(), self.end());
        if clamped != t && order > 0 {
            return 0.0;
        }
        let i = self.piece_index(clamped);
        let mut p = self.piece(i, joint);
        for _ in 0..order {
            p = p.derivative();
        }
        p.eval(clamped - self.breaks[i])
    }

    /// Writes the positions at `t` into `out` (one per joint), without allocating.
    pub fn position_into(&self, t: f64, out: &mut [f64]) {
        let clamped = t.clamp(self.start(), self.end());
        let i = self.piece_index(clamped);
        let tau = clamped - self.breaks[i];
        for (j, slot) in out.iter_mut().enumerate().take(self.dof()) {
            *slot = self.piece(i, j).eval(tau);
        }
    }

    /// Position, velocity, acceleration and jerk of every joint at `t`.
    pub fn state(&self, t: f64) -> State {
        let zeros = vec![0.0; self.dof()];
        let mut state = State {
            t,
            position: zeros.clone(),
            velocity: zeros.clone(),
            acceleration: zeros.clone(),
            jerk: zeros,
        };
        self.state_into(t, &mut state);
        state
    }

    /// Writes the state at `t` into `out` (whose vectors have one entry per joint),
    /// without allocating; outside `[t_0, t_m]` the end position at rest.
    pub fn state_into(&self, t: f64, out: &mut State) {
        let clamped = t.clamp(self.start(), self.end());
        let inside = clamped == t;
        let i = self.piece_index(clamped);
        let tau = clamped - self.breaks[i];
        out.t = t;
        for j in 0..self.dof() {
            let [q, v, a, jerk] = self.piece(i, j).eval_with_derivatives(tau);
            out.position[j] = q;
            (out.velocity[j], out.acceleration[j], out.jerk[j]) = if inside {
                (v, a, jerk)
            } else {
                (0.0, 0.0, 0.0)
            };
        }
    }

    /// The state at the end of piece `piece`, at `breaks[piece + 1]` approached from
    /// before: where a derivative jumps at that break, it differs from [`Trajectory::state`]
    /// there, which takes the next piece.
    pub fn state_at_piece_end(&self, piece: usize) -> State {
        let h = self.breaks[piece + 1] - self.breaks[piece];
        let mut out = self.state(self.breaks[piece + 1]);
        for j in 0..self.dof() {
            let p = self.piece(piece, j);
            let v = p.derivative();
            let a = v.derivative();
            out.position[j] = p.eval(h);
            out.velocity[j] = v.eval(h);
            out.acceleration[j] = a.eval(h);
            out.jerk[j] = a.derivative().eval(h);
        }
        out
    }

    /// The sample times `t_0, t_0 + dt, ...`, ending with `t_m` (always included, once).
    pub fn sample_times(&self, dt: f64) -> Vec<f64> {
        assert!(dt > 0.0 && dt.is_finite(), "positive step");
        let steps = (self.duration() / dt).floor() as usize;
        let mut times: Vec<f64> = (0..=steps).map(|k| self.start() + k as f64 * dt).collect();
        if self.end() - times[times.len() - 1] > 1e-9 * dt {
            times.push(self.end());
        } else {
            *times.last_mut().expect("at least one sample") = self.end();
        }
        times
    }

    /// `(min, max)` of joint `joint`'s position over `[ta, tb]` (within `[t_0, t_m]`),
    /// exactly: from the ends and the roots of the velocity in each piece.
    pub fn position_range(&self, joint: usize, ta: f64, tb: f64) -> (f64, f64) {
        self.range(joint, 0, ta, tb)
    }

    /// `(min, max)` of joint `joint`'s velocity over `[ta, tb]` (within `[t_0, t_m]`),
    /// exactly: from the ends and the roots of the acceleration in each piece.
    pub fn velocity_range(&self, joint: usize, ta: f64, tb: f64) -> (f64, f64) {
        self.range(joint, 1, ta, tb)
    }

    /// `(min, max)` of derivative `order` of joint `joint` over `[ta, tb]`.
    fn range(&self, joint: usize, order: usize, ta: f64, tb: f64) -> (f64, f64) {
        let (ta, tb) = (
            ta.clamp(self.start(), self.end()),
            tb.clamp(self.start(), self.end()),
        );
        let (first, last) = (self.piece_index(ta), self.piece_index(tb));
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for i in first..=last {
            let (l, h) = self.piece_range(i, joint, order, (ta, tb));
            lo = lo.min(l);
            hi = hi.max(h);
        }
        (lo, hi)
    }

    /// `(min, max)` of derivative `order` of joint `joint` over the part of piece `i`
    /// within `[ta, tb]`.
    fn piece_range(
        &self,
        i: usize,
        joint: usize,
        order: usize,
        (ta, tb): (f64, f64),
    ) -> (f64, f64) {
        let a = ta.max(self.breaks[i]) - self.breaks[i];
        let b = tb.min(self.breaks[i + 1]) - self.breaks[i];
        let mut p = self.piece(i, joint);
        for _ in 0..order {
            p = p.derivative();
        }
        p.range(a, b.max(a))
    }

    /// The largest `|q_j(t) - q_j(ta)|` over `t` in `[ta, tb]`: how far joint `joint`
    /// travels from where it is at `ta` (exact, see [`Trajectory::position_range`]).
    pub fn max_deviation(&self, joint: usize, ta: f64, tb: f64) -> f64 {
        let start = self.value(joint, 0, ta);
        let (lo, hi) = self.range(joint, 0, ta, tb);
        (hi - start).max(start - lo)
    }

    /// The same trajectory with its joints in the order of `names` (each a joint of this
    /// trajectory; joints not named are dropped).
    pub fn with_joint_order(&self, names: &[&str]) -> Result<Trajectory, TrajectoryError> {
        let index: Vec<usize> = names
            .iter()
            .map(|n| {
                self.joint_names.iter().position(|j| j == n).ok_or_else(|| {
                    TrajectoryError::Invalid(format!(
                        "it has no joint '{n}' (its joints: {})",
                        self.joint_names.join(", ")
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        let stride = self.degree + 1;
        let mut coefficients = Vec::with_capacity(self.pieces() * names.len() * stride);
        for piece in 0..self.pieces() {
            for &j in &index {
                let at = (piece * self.dof() + j) * stride;
                coefficients.extend_from_slice(&self.coefficients[at..at + stride]);
            }
        }
        Trajectory::new(
            names.iter().map(|n| n.to_string()).collect(),
            &self.label,
            self.degree,
            self.breaks.clone(),
            coefficients,
        )
    }

    /// The trajectories `parts` one after another: each part's breaks shifted so that
    /// it starts where the previous one ends (the first keeps its times), in the highest
    /// degree among them (a lower one's pieces padded with zero coefficients). The parts
    /// must share joint names; the result is continuous in a derivative only where the
    /// parts meet with equal values of it (at rest, say). Labelled as the first.
    pub fn concatenate(parts: &[Trajectory]) -> Result<Trajectory, TrajectoryError> {
        let Some(first) = parts.first() else {
            return Err(TrajectoryError::Invalid(
                "no trajectories to concatenate".into(),
            ));
        };
        let degree = parts.iter().map(|p| p.degree).max().unwrap_or(0);
        let mut breaks = vec![first.start()];
        let mut coefficients = Vec::new();
        for (i, part) in parts.iter().enumerate() {
            if part.joint_names != first.joint_names {
                return Err(TrajectoryError::Invalid(format!(
                    "part {i} has other joints than the first"
                )));
            }
            let shift = breaks[breaks.len() - 1] - part.start();
            breaks.extend(part.breaks[1..].iter().map(|t| t + shift));
            for piece in part.coefficients.chunks(part.degree + 1) {
                coefficients.extend_from_slice(piece);
                coefficients.extend(std::iter::repeat_n(0.0, degree - part.degree));
            }
        }
        Trajectory::new(
            first.joint_names.clone(),
            &first.label,
            degree,
            breaks,
            coefficients,
        )
    }

    /// The pieces from break `from` to break `to` (`from < to <= pieces()`), on their
    /// own times.
    pub fn between_breaks(&self, from: usize, to: usize) -> Trajectory {
        assert!(from < to && to <= self.pieces(), "breaks {from} to {to}");
        let stride = self.dof() * (self.degree + 1);
        Trajectory {
            joint_names: self.joint_names.clone(),
            label: self.label.clone(),
            degree: self.degree,
            breaks: self.breaks[from..=to].to_vec(),
            coefficients: self.coefficients[from * stride..to * stride].to_vec(),
        }
    }

    /// The same path `k` times slower: `q_new(t_0 + k (t - t_0)) = q(t)`, so velocities
    /// divide by `k`, accelerations by `k^2`, jerks by `k^3`.
    pub fn time_scaled(&self, k: f64) -> Trajectory {
        assert!(k > 0.0 && k.is_finite(), "positive scale");
        let t0 = self.start();
        let breaks = self.breaks.iter().map(|t| t0 + k * (t - t0)).collect();
        let stride = self.degree + 1;
        let coefficients = self
            .coefficients
            .iter()
            .enumerate()
            .map(|(i, c)| c / k.powi((i % stride) as i32))
            .collect();
        Trajectory {
            joint_names: self.joint_names.clone(),
            label: self.label.clone(),
            degree: self.degree,
            breaks,
            coefficients,
        }
    }
}

/// The JSON form of a trajectory file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrajectoryFile {
    /// Always "loadplan-trajectory".
    format: String,
    /// Format version, 1.
    version: u32,
    /// What produced it.
    method: String,
    /// Polynomial degree of every piece.
    degree: usize,
    /// Units of the joint values and times.
    units: String,
    joint_names: Vec<String>,
    /// Break times, seconds.
    breaks: Vec<f64>,
    /// `coefficients[piece][joint][k]`, the power-basis coefficients in local time
    /// `t - breaks[piece]`, lowest power first.
    coefficients: Vec<Vec<Vec<f64>>>,
}

const FORMAT: &str = "loadplan-trajectory";

impl Trajectory {
    /// The trajectory as JSON (format `loadplan-trajectory`, version 1).
    pub fn to_json(&self) -> String {
        let stride = self.degree + 1;
        let coefficients = (0..self.pieces())
            .map(|i| {
                (0..self.dof())
                    .map(|j| {
                        let at = (i * self.dof() + j) * stride;
                        self.coefficients[at..at + stride].to_vec()
                    })
                    .collect()
            })
            .collect();
        let file = TrajectoryFile {
            format: FORMAT.into(),
            version: 1,
            method: self.label.clone(),
            degree: self.degree,
            units: "time s; joints rad (m for prismatic)".into(),
            joint_names: self.joint_names.clone(),
            breaks: self.breaks.clone(),
            coefficients,
        };
        serde_json::to_string_pretty(&file).expect("trajectories serialize")
    }

    /// Reads a trajectory written by [`Trajectory::to_json`], checking its shape.
    pub fn from_json(text: &str) -> Result<Self, TrajectoryError> {
        let file: TrajectoryFile =
            serde_json::from_str(text).map_err(|e| TrajectoryError::Invalid(format!("{e}")))?;
        if file.format != FORMAT || file.version != 1 {
            return Err(TrajectoryError::Invalid(format!(
                "format '{}' version {}: expected '{FORMAT}' version 1",
                file.format, file.version
            )));
        }
        let mut flat = Vec::new();
        for (i, piece) in file.coefficients.iter().enumerate() {
            if piece.len() != file.joint_names.len() {
                return Err(TrajectoryError::Invalid(format!(
                    "piece {i} has {} joints where joint_names has {}",
                    piece.len(),
                    file.joint_names.len()
                )));
            }
            for (j, c) in piece.iter().enumerate() {
                if c.len() != file.degree + 1 {
                    return Err(TrajectoryError::Invalid(format!(
                        "piece {i}, joint {j}: {} coefficients for degree {}",
                        c.len(),
                        file.degree
                    )));
                }
                flat.extend_from_slice(c);
            }
        }
        if file.coefficients.len() + 1 != file.breaks.len() {
            return Err(TrajectoryError::Invalid(format!(
                "{} pieces for {} break times (need one fewer pieces than breaks)",
                file.coefficients.len(),
                file.breaks.len()
            )));
        }
        Self::new(
            file.joint_names,
            &file.method,
            file.degree,
            file.breaks,
            flat,
        )
    }
}

/// [`Trajectory::max_deviation`] over many intervals of one trajectory: the position
/// range of every whole piece and the critical points of every piece (the roots of its
/// derivative, where its extrema lie) are found once, so an interval costs a few
/// evaluations of the partial pieces at its ends, however many pieces it spans. The
/// values are those of [`Trajectory::max_deviation`] to rounding (bit for bit where the
/// pieces are cubic or less: their critical points have a closed form).
pub struct Travel<'a> {
    trajectory: &'a Trajectory,
    /// Position range of each whole piece, `piece * dof + joint`.
    whole: Vec<(f64, f64)>,
    /// Critical points of each piece over its whole span, in the piece's own time
    /// (from its break), `piece * dof + joint`.
    critical: Vec<Roots>,
}

impl<'a> Travel<'a> {
    /// The ranges and critical points of `trajectory`'s pieces.
    pub fn new(trajectory: &'a Trajectory) -> Self {
        let spans = |i: usize| trajectory.breaks[i + 1] - trajectory.breaks[i];
        let critical: Vec<Roots> = (0..trajectory.pieces())
            .flat_map(|i| {
                (0..trajectory.dof())
                    .map(move |j| trajectory.piece(i, j).derivative().roots_in(0.0, spans(i)))
            })
            .collect();
        let mut travel = Travel {
            trajectory,
            whole: Vec::new(),
            critical,
        };
        travel.whole = (0..trajectory.pieces())
            .flat_map(|i| {
                let span = (trajectory.breaks[i], trajectory.breaks[i + 1]);
                (0..trajectory.dof()).map(move |j| (i, j, span))
            })
            .map(|(i, j, span)| travel.piece_range(i, j, span))
            .collect();
        travel
    }

    /// `(min, max)` of the position of joint `joint` over the part of piece `i` within
    /// `[ta, tb]`, from the piece's ends there and its cached critical points.
    fn piece_range(&self, i: usize, joint: usize, (ta, tb): (f64, f64)) -> (f64, f64) {
        let tr = self.trajectory;
        let a = ta.max(tr.breaks[i]) - tr.breaks[i];
        let b = (tb.min(tr.breaks[i + 1]) - tr.breaks[i]).max(a);
        let p = tr.piece(i, joint);
        let (pa, pb) = (p.eval(a), p.eval(b));
        let (mut lo, mut hi) = (pa.min(pb), pa.max(pb));
        for &x in self.critical[i * tr.dof() + joint].as_slice() {
            if x > a && x < b {
                let v = p.eval(x);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo, hi)
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &'a Trajectory {
        self.trajectory
    }

    /// The largest `|q_joint(s) - q_joint(ta)|` for `s` in `[ta, tb]`, from the cached
    /// ranges of the whole pieces it spans and the cached critical points of the others.
    pub fn max_deviation(&self, joint: usize, ta: f64, tb: f64) -> f64 {
        let tr = self.trajectory;
        let (ta, tb) = (
            ta.clamp(tr.start(), tr.end()),
            tb.clamp(tr.start(), tr.end()),
        );
        let start = tr.value(joint, 0, ta);
        let (mut lo, mut hi) = (start, start);
        for i in tr.piece_index(ta)..=tr.piece_index(tb) {
            let (l, h) = if ta <= tr.breaks[i] && tb >= tr.breaks[i + 1] {
                self.whole[i * tr.dof() + joint]
            } else {
                self.piece_range(i, joint, (ta, tb))
            };
            lo = lo.min(l);
            hi = hi.max(h);
        }
        (hi - start).max(start - lo)
    }

    /// The longest step `h` from `t` (at most to `end`, and at least `floor`, a step the
    /// caller knows to be within `budget`) whose motion bound `sum c * max_deviation(j, t,
    /// t + h)` over `weights` (`(joint, c)`, `c >= 0`) stays within `budget`, with that
    /// bound. The pieces are walked from `t`, each whole one by its cached range; within
    /// the piece where the bound passes `budget` the step is bisected (geometrically while
    /// the bracket spans more than a factor of two) until it is known to within a
    /// sixteenth of itself. The bound is exact, as `max_deviation`'s is.
    pub fn longest_step(
        &self,
        weights: &[(usize, f64)],
        t: f64,
        end: f64,
        budget: f64,
        floor: f64,
    ) -> (f64, f64) {
        let tr = self.trajectory;
        let end = end.min(tr.end());
        let start: Vec<f64> = weights.iter().map(|&(j, _)| tr.value(j, 0, t)).collect();
        let bound = |range: &[(f64, f64)]| -> f64 {
            weights
                .iter()
                .zip(&start)
                .zip(range)
                .map(|((&(_, c), q), (lo, hi))| c * (hi - q).max(q - lo))
                .sum()
        };
        // The ranges so far merged with those of piece `i` over `[a, b]`, into `out`.
        let merge =
            |so_far: &[(f64, f64)], i: usize, (a, b): (f64, f64), out: &mut [(f64, f64)]| {
                let whole = a <= tr.breaks[i] && b >= tr.breaks[i + 1];
                for ((&(j, _), &(lo, hi)), slot) in weights.iter().zip(so_far).zip(out.iter_mut()) {
                    let (l, h) = if whole {
                        self.whole[i * tr.dof() + j]
                    } else {
                        self.piece_range(i, j, (a, b))
                    };
                    *slot = (lo.min(l), hi.max(h));
                }
            };
        let mut range: Vec<(f64, f64)> = start.iter().map(|&q| (q, q)).collect();
        let mut through = range.clone();
        for i in tr.piece_index(t)..tr.pieces() {
            let a = t.max(tr.breaks[i]);
            let b = end.min(tr.breaks[i + 1]);
            merge(&range, i, (a, b), &mut through);
            let m = bound(&through);
            if m > budget {
                // Each probe of the bisection ends within piece `i`: its joints'
                // polynomials, values at `a` and critical points after `a` (with their
                // values) are found once, and a probe evaluates only its own end. The
                // same arithmetic as `piece_range`, so the same ranges.
                let t0 = tr.breaks[i];
                let local: Vec<_> = weights
                    .iter()
                    .map(|&(j, _)| {
                        let p = tr.piece(i, j);
                        let critical = self.critical[i * tr.dof() + j]
                            .as_slice()
                            .iter()
                            .filter(|&&x| x > a - t0)
                            .map(|&x| (x, p.eval(x)))
                            .collect::<Vec<(f64, f64)>>();
                        (p, p.eval(a - t0), critical)
                    })
                    .collect();
                let merge_to = |s: f64, out: &mut [(f64, f64)]| {
                    let s = (s - t0).max(a - t0);
                    for ((&(lo, hi), slot), (p, pa, critical)) in
                        range.iter().zip(out.iter_mut()).zip(&local)
                    {
                        let ps = p.eval(s);
                        let (mut l, mut h) = (pa.min(ps), pa.max(ps));
                        for &(_, v) in critical.iter().filter(|&&(x, _)| x < s) {
                            l = l.min(v);
                            h = h.max(v);
                        }
                        *slot = (lo.min(l), hi.max(h));
                    }
                };
                let mut measure = |s: f64| {
                    merge_to(s, &mut through);
                    bound(&through)
                };
                return search_step(t, floor, budget, (a, b), m, &mut measure);
            }
            std::mem::swap(&mut range, &mut through);
            if b >= end {
                return (end - t, m);
            }
        }
        (end - t, bound(&range))
    }
}

/// The longest step from `t` within `[a, b]` (a bracket of one piece: the bound at `b` is
/// `m`, over `budget`) whose bound `measure(t + step)` stays within `budget`, at least
/// `floor`, with that bound: probes placed by the secant where they can be, else by
/// halving, until the step is known to within a sixteenth of itself.
fn search_step(
    t: f64,
    floor: f64,
    budget: f64,
    (a, b): (f64, f64),
    m: f64,
    measure: &mut impl FnMut(f64) -> f64,
) -> (f64, f64) {
    let mut good = a.max(t + floor).min(b);
    let mut good_m = measure(good);
    let (mut bad, mut bad_m) = (b, m);
    // How the next probe is placed: where the bound, were it linear across
    // the bracket, reaches the budget, less a 64th of the step (so that it
    // tends to land inside); after such a probe inside, a 17th of the step
    // further (so that the bracket is done if that one is outside); after
    // one outside, by halving.
    #[derive(PartialEq)]
    enum Probe {
        Secant,
        Past,
        Halve,
    }
    let mut next = Probe::Secant;
    for _ in 0..60 {
        if bad - good <= (good - t) / 16.0 {
            break;
        }
        let halve = || {
            // Halve the step's ratio while the bracket spans more than a
            // factor of two, then the bracket itself.
            if bad - t > 2.0 * (good - t) {
                t + ((good - t) * (bad - t)).sqrt()
            } else {
                0.5 * (good + bad)
            }
        };
        let mid = match next {
            Probe::Secant if bad_m > good_m => {
                let x = good + (bad - good) * ((budget - good_m) / (bad_m - good_m));
                let inset = (bad - good) / 64.0;
                (x - (x - t) / 64.0).clamp(good + inset, bad - inset)
            }
            Probe::Past => (good + (good - t) / 17.0).min(0.5 * (good + bad)),
            _ => halve(),
        };
        let mid_m = measure(mid);
        if mid_m <= budget {
            (good, good_m) = (mid, mid_m);
            next = if next == Probe::Secant {
                Probe::Past
            } else {
                Probe::Secant
            };
        } else {
            (bad, bad_m) = (mid, mid_m);
            next = if next == Probe::Secant {
                Probe::Halve
            } else {
                Probe::Secant
            };
        }
    }
    (good - t, good_m)
}
