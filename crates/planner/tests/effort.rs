//! Torque peaks sampled along the trajectory's pieces ([`Sampling::Pieces`], what `plan`
//! and `dynamics` use) against a dense uniform sampling of the same trajectory (a second
//! placement of the samples, 20 times finer than the old 4 ms step), on the example cell
//! (a fitted B-spline carrying the steel column) and on the repair case (jerk-limited
//! moves from rest to rest along a searched path). They agree to a millionth: a peak at a
//! break, where the acceleration has a kink, is a sample of the pieces' placement and is
//! found by the dense one's refinement to within its 1 µs bracket.

use loadplan_planner::effort::{self, Sampling};
use loadplan_planner::{Task, plan};
use loadplan_testkit::{self as tk, TempDir};

/// Each joint's refined peak from both samplings, and the number of samples of each.
fn peaks_both_ways(task: &Task) -> (Vec<f64>, Vec<f64>, usize, usize) {
    let planned = plan(task);
    let trajectory = planned.trajectory.expect("the case plans clear");
    let (dynamics, gravity) = effort::dynamics_of(&task.robot, &task.scene, task.gravity);
    let run = |sampling| {
        let samples = effort::sample(&dynamics, gravity, &trajectory, sampling);
        let report = effort::check(&dynamics, gravity, task.gravity, &trajectory, &samples);
        let peaks = report.joints.iter().map(|j| j.peak).collect::<Vec<_>>();
        (peaks, samples.times.len())
    };
    let (pieces, n_pieces) = run(Sampling::Pieces);
    let (dense, n_dense) = run(Sampling::Every(2e-4));
    (pieces, dense, n_pieces, n_dense)
}

fn assert_same_peaks(case: &str, task: &Task) {
    let (pieces, dense, n_pieces, n_dense) = peaks_both_ways(task);
    for (j, (a, b)) in pieces.iter().zip(&dense).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6 * b.abs().max(1.0),
            "{case}: joint {j}: {a} N m from the pieces' samples, {b} N m from dense ones"
        );
    }
    assert!(
        n_pieces * 20 < n_dense,
        "{case}: {n_pieces} samples along the pieces, {n_dense} dense ones"
    );
}

#[test]
fn the_example_cells_peaks_from_its_pieces_equal_those_of_dense_sampling() {
    let dir = TempDir::new("effort-example");
    let task = Task::load(&dir.write("task.toml", tk::example_task_text())).unwrap();
    assert_same_peaks("example", &task);
}

#[test]
fn a_repaired_motions_peaks_from_its_pieces_equal_those_of_dense_sampling() {
    let task =
        Task::load(&tk::workspace_root().join("tests/regress/loader6_repair/task.toml")).unwrap();
    assert_same_peaks("loader6_repair", &task);
}
