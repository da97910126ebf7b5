//! Linear moves in a motion: their via points, refined until the fit is certified within
//! the tolerance.

use super::{Failure, LINEAR_VIA_SPACING, Planner, Timed, ms};
use crate::choose::KeySolutions;
use crate::linear::{self, Line, LineCertificate, Tcp};
use crate::task::{LinearTolerance, Motion, Task};
use std::time::Instant;

/// A linear move of a solution sequence, and which of its tracked configurations are
/// via points.
pub(super) struct LinearMove {
    /// The key it ends at (it starts at the key before).
    pub(super) key: usize,
    pub(super) line: Line,
    pub(super) tolerance: LinearTolerance,
    /// Fraction along the line and configuration of each tracked step, from the start
    /// (0) to the key (1).
    pub(super) path: Vec<(f64, Vec<f64>)>,
    /// Indices into `path` of its knots: 0, the via points, the last.
    pub(super) knots: Vec<usize>,
}

impl LinearMove {
    /// The linear moves of `sequence`, via points every [`LINEAR_VIA_SPACING`].
    pub(super) fn of(task: &Task, keys: &[KeySolutions], sequence: &[usize]) -> Vec<LinearMove> {
        let mut moves = Vec::new();
        for (key, k) in task.keys.iter().enumerate() {
            let (Motion::Linear(tolerance), Some(line)) = (k.motion, keys[key].line) else {
                continue;
            };
            let c = &keys[key].candidates[sequence[key]];
            let start = &keys[key - 1].candidates[sequence[key - 1]].q;
            let path: Vec<(f64, Vec<f64>)> = std::iter::once((0.0, start.clone()))
                .chain(c.line.iter().cloned())
                .collect();
            let n = path.len() - 1;
            let parts = (line.length() / LINEAR_VIA_SPACING.0)
                .max(line.angle() / LINEAR_VIA_SPACING.1)
                .ceil()
                .clamp(1.0, n as f64) as usize;
            let mut knots: Vec<usize> = (0..=parts).map(|p| (p * n + parts / 2) / parts).collect();
            knots.dedup();
            moves.push(LinearMove {
                key,
                line,
                tolerance,
                path,
                knots,
            });
        }
        moves
    }

    /// Its via points.
    pub(super) fn vias(&self) -> Vec<Vec<f64>> {
        self.knots[1..self.knots.len() - 1]
            .iter()
            .map(|&k| self.path[k].1.clone())
            .collect()
    }

    /// Halves the knot spans `split` says need it (given the span's index); false when
    /// none of them can be (their knots are neighbouring tracked steps).
    pub(super) fn refine(&mut self, mut split: impl FnMut(usize) -> bool) -> bool {
        let added: Vec<usize> = self
            .knots
            .windows(2)
            .enumerate()
            .filter(|&(w, k)| k[1] - k[0] > 1 && split(w))
            .map(|(_, k)| (k[0] + k[1]) / 2)
            .collect();
        self.knots.extend_from_slice(&added);
        self.knots.sort_unstable();
        !added.is_empty()
    }
}

impl Planner<'_, '_> {
    /// The certificate of each linear move of `timed`.
    pub(super) fn certify(
        &mut self,
        timed: &Timed,
        key_index: &[usize],
        moves: &[LinearMove],
    ) -> Vec<LineCertificate> {
        let stage = Instant::now();
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let lines = moves
            .iter()
            .map(|m| {
                let span = (
                    timed.times[key_index[m.key - 1]],
                    timed.times[key_index[m.key]],
                );
                linear::certify(&mut tcp, &timed.trajectory, span, &m.line, &m.tolerance)
            })
            .collect();
        self.timings.linear += ms(stage);
        lines
    }

    /// More via points where the linear moves leave their tolerance: each knot span that
    /// overlaps the interval the certificate could not prove, or whose midpoint strays
    /// more than half the tolerance. False when no span can be split.
    pub(super) fn refine(
        &mut self,
        timed: &Timed,
        key_index: &[usize],
        moves: &mut [LinearMove],
        lines: &[LineCertificate],
    ) -> bool {
        let stage = Instant::now();
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let mut refined = false;
        for (m, c) in moves.iter_mut().zip(lines) {
            if c.within {
                continue;
            }
            let first = key_index[m.key - 1];
            let times: Vec<f64> = (0..m.knots.len()).map(|k| timed.times[first + k]).collect();
            let outside = c.outside.unwrap_or([times[0], times[times.len() - 1]]);
            let (line, tolerance) = (m.line, m.tolerance);
            refined |= m.refine(|w| {
                let (ta, tb) = (times[w], times[w + 1]);
                let pose = tcp.pose(&timed.trajectory, 0.5 * (ta + tb));
                (tb >= outside[0] && ta <= outside[1])
                    || line.position_error(&pose.translation.vector) > 0.5 * tolerance.position
                    || line.orientation_error(&pose.rotation) > 0.5 * tolerance.orientation
            });
        }
        self.timings.linear += ms(stage);
        refined
    }

    /// The failure of a linear move the fit cannot bring within its tolerance.
    pub(super) fn linear_failure(
        &self,
        timed: &Timed,
        m: &LinearMove,
        c: &LineCertificate,
        why: &str,
    ) -> Box<Failure> {
        let names = [
            self.task.keys[m.key - 1].name.clone(),
            self.task.keys[m.key].name.clone(),
        ];
        let mut tcp = Tcp::new(&self.task.robot, self.task.scene.robot_pose, self.task.tool);
        let outside = c.outside.unwrap_or([timed.trajectory.start(); 2]);
        let p = tcp.pose(&timed.trajectory, 0.5 * (outside[0] + outside[1]));
        let along = m.line.fraction_of(&p.translation.vector);
        Box::new(Failure {
            stage: "linear",
            message: format!(
                "the linear move from '{}' to '{}' leaves its tolerance ({} m, {} rad) about {:.0}% along the line: measured {:.5} m and {:.5} rad, certified at most {:.5} m and {:.5} rad, {why}; loosen linear_tolerance or shorten the move",
                names[0],
                names[1],
                m.tolerance.position,
                m.tolerance.orientation,
                100.0 * along,
                c.position.measured,
                c.orientation.measured,
                c.position.certified,
                c.orientation.certified,
            ),
            key: Some(names[1].clone()),
            segment: Some(names),
            pair: None,
        })
    }
}
