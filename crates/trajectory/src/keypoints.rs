//! Key points: joint vectors at strictly increasing times, checked once.

use crate::TrajectoryError;

/// Key points `M_0..M_{n-1}` (one value per joint each) at times `t_0 < ... < t_{n-1}`
/// (seconds). Construction checks the count, the times and that every value is finite.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyPoints {
    times: Vec<f64>,
    values: Vec<f64>,
    dof: usize,
}

impl KeyPoints {
    /// Key points from times and one joint vector per time.
    pub fn new(times: Vec<f64>, points: &[Vec<f64>]) -> Result<Self, TrajectoryError> {
        if times.len() < 2 || points.len() < 2 {
            return Err(TrajectoryError::TooFewPoints {
                got: times.len().min(points.len()),
            });
        }
        if times.len() != points.len() {
            return Err(TrajectoryError::WrongLength {
                what: "key points".into(),
                got: points.len(),
                expected: times.len(),
            });
        }
        let dof = points[0].len();
        if dof == 0 {
            return Err(TrajectoryError::WrongLength {
                what: "key point 0".into(),
                got: 0,
                expected: 1,
            });
        }
        check_times(&times)?;
        let mut values = Vec::with_capacity(points.len() * dof);
        for (i, p) in points.iter().enumerate() {
            if p.len() != dof {
                return Err(TrajectoryError::WrongLength {
                    what: format!("key point {i}"),
                    got: p.len(),
                    expected: dof,
                });
            }
            if let Some(j) = p.iter().position(|v| !v.is_finite()) {
                return Err(TrajectoryError::NonFinite {
                    what: format!("key point {i}, joint {j}"),
                });
            }
            values.extend_from_slice(p);
        }
        Ok(Self { times, values, dof })
    }

    /// Number of key points.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Always false: there are at least two key points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The key times, seconds.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Key point `i` (one value per joint).
    pub fn point(&self, i: usize) -> &[f64] {
        &self.values[i * self.dof..(i + 1) * self.dof]
    }

    /// The same points at other times (one per point, which must again strictly
    /// increase).
    pub fn with_times(&self, times: Vec<f64>) -> Result<Self, TrajectoryError> {
        if times.len() != self.len() {
            return Err(TrajectoryError::WrongLength {
                what: "key times".into(),
                got: times.len(),
                expected: self.len(),
            });
        }
        check_times(&times)?;
        Ok(Self {
            times,
            values: self.values.clone(),
            dof: self.dof,
        })
    }
}

/// Checks that every time is finite and each is later than the one before.
fn check_times(times: &[f64]) -> Result<(), TrajectoryError> {
    for (i, t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(TrajectoryError::NonFinite {
                what: format!("the time of key point {i}"),
            });
        }
        if i > 0 && *t <= times[i - 1] {
            return Err(TrajectoryError::TimesNotIncreasing {
                index: i,
                time: *t,
                previous: times[i - 1],
            });
        }
    }
    Ok(())
}

/// Velocities and accelerations at the first and last key point (one value per joint
/// each); `None` means zero, the trajectory starts or ends at rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EndConditions {
    /// Velocity at the first key point.
    pub start_velocity: Option<Vec<f64>>,
    /// Velocity at the last key point.
    pub end_velocity: Option<Vec<f64>>,
    /// Acceleration at the first key point (not for cubic B-splines).
    pub start_acceleration: Option<Vec<f64>>,
    /// Acceleration at the last key point (not for cubic B-splines).
    pub end_acceleration: Option<Vec<f64>>,
}

impl EndConditions {
    /// The four end values for `dof` joints, zeros where not given, checked for length
    /// and finiteness: `[start velocity, end velocity, start acceleration, end acceleration]`.
    pub(crate) fn resolve(&self, dof: usize) -> Result<[Vec<f64>; 4], TrajectoryError> {
        let pick = |v: &Option<Vec<f64>>, what: &str| -> Result<Vec<f64>, TrajectoryError> {
            match v {
                None => Ok(vec![0.0; dof]),
                Some(v) if v.len() != dof => Err(TrajectoryError::WrongLength {
                    what: what.into(),
                    got: v.len(),
                    expected: dof,
                }),
                Some(v) if v.iter().any(|x| !x.is_finite()) => {
                    Err(TrajectoryError::NonFinite { what: what.into() })
                }
                Some(v) => Ok(v.clone()),
            }
        };
        Ok([
            pick(&self.start_velocity, "the start velocity")?,
            pick(&self.end_velocity, "the end velocity")?,
            pick(&self.start_acceleration, "the start acceleration")?,
            pick(&self.end_acceleration, "the end acceleration")?,
        ])
    }
}
