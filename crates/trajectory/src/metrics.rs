//! Per-joint measurements of a trajectory, as the paper's comparison needs them.

use crate::keypoints::KeyPoints;
use crate::limits::{Peak, peak};
use crate::trajectory::Trajectory;
use serde::Serialize;

/// The largest jump of each derivative across the interior break times (left limit
/// minus right limit, absolute): 0 up to rounding for the derivatives a method keeps
/// continuous.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Jumps {
    /// Position jump, rad (m).
    pub position: f64,
    /// Velocity jump, rad/s.
    pub velocity: f64,
    /// Acceleration jump, rad/s^2.
    pub acceleration: f64,
    /// Jerk jump, rad/s^3.
    pub jerk: f64,
}

/// Measurements of one joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointMetrics {
    /// Joint name.
    pub name: String,
    /// Peak |velocity|.
    pub peak_velocity: Peak,
    /// Peak |acceleration|.
    pub peak_acceleration: Peak,
    /// Peak |jerk|.
    pub peak_jerk: Peak,
    /// Largest |q(t_i) - M_i| over the key points, rad (m).
    pub key_point_error: f64,
    /// Largest jumps across interior breaks.
    pub max_jump: Jumps,
    /// Acceleration at the start and at the end: the jump from rest (and back) when the
    /// motion starts and stops.
    pub end_accelerations: [f64; 2],
    /// Integral of jerk squared over the duration, rad^2/s^5.
    pub jerk_squared_integral: f64,
}

/// Measurements of a whole trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// What produced it.
    pub method: String,
    /// Duration, seconds.
    pub duration: f64,
    /// Per joint, in joint order.
    pub joints: Vec<JointMetrics>,
}

/// Measures `trajectory`; `key` gives the key points it should pass (at their times).
pub fn measure(trajectory: &Trajectory, key: Option<&KeyPoints>) -> Metrics {
    let breaks = trajectory.breaks();
    let joints = (0..trajectory.dof())
        .map(|j| {
            let key_point_error = key.map_or(0.0, |k| {
                (0..k.len())
                    .map(|i| (trajectory.value(j, 0, k.times()[i]) - k.point(i)[j]).abs())
                    .fold(0.0, f64::max)
            });
            let mut jumps = Jumps::default();
            for i in 1..trajectory.pieces() {
                let h = breaks[i] - breaks[i - 1];
                let mut left = trajectory.piece(i - 1, j);
                let mut right = trajectory.piece(i, j);
                let mut jump = [0.0; 4];
                for slot in &mut jump {
                    *slot = (left.eval(h) - right.eval(0.0)).abs();
                    left = left.derivative();
                    right = right.derivative();
                }
                jumps.position = jumps.position.max(jump[0]);
                jumps.velocity = jumps.velocity.max(jump[1]);
                jumps.acceleration = jumps.acceleration.max(jump[2]);
                jumps.jerk = jumps.jerk.max(jump[3]);
            }
            let jerk_squared_integral = (0..trajectory.pieces())
                .map(|i| {
                    let jerk = trajectory
                        .piece(i, j)
                        .derivative()
                        .derivative()
                        .derivative();
                    jerk.integral_of_square(0.0, breaks[i + 1] - breaks[i])
                })
                .sum();
            JointMetrics {
                name: trajectory.joint_names()[j].clone(),
                peak_velocity: peak(trajectory, j, 1),
                peak_acceleration: peak(trajectory, j, 2),
                peak_jerk: peak(trajectory, j, 3),
                key_point_error,
                max_jump: jumps,
                end_accelerations: [
                    trajectory.value(j, 2, trajectory.start()),
                    trajectory.value(j, 2, trajectory.end()),
                ],
                jerk_squared_integral,
            }
        })
        .collect();
    Metrics {
        method: trajectory.label().to_string(),
        duration: trajectory.duration(),
        joints,
    }
}
