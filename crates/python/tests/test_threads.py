"""Threads share one model and give what serial calls give: plans, batches and checks
(the long calls release the GIL, so the threads also run at once)."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import loadplan
from conftest import IN_CI, LOADER6, ROOT, SHARED_ROBOTS

REGRESS = ROOT / "tests" / "regress"


def outcome(task):
    """What plan gives for task: the trajectory's JSON and the report without timings, or
    the failure."""
    try:
        plan = loadplan.plan(task)
    except loadplan.PlanningFailed as failed:
        return ("failed", failed.stage, failed.message)
    report = plan.report
    report.pop("timings_ms")
    t = plan.trajectory
    return ("clear", t.breaks.tolist(), [t.at(x)[0].tolist() for x in np.linspace(t.start, t.end, 50)], report)


def regress_tasks():
    if not SHARED_ROBOTS.is_dir() and IN_CI:
        pytest.fail(f"CI=true but {SHARED_ROBOTS} is missing")
    tasks = []
    for case in sorted(REGRESS.iterdir()):
        try:
            tasks.append(loadplan.Task.load(case / "task.toml"))
        except loadplan.InputError:
            assert not SHARED_ROBOTS.is_dir(), case  # only a missing shared arm may fail
    return tasks


def test_plans_in_threads_equal_serial_plans():
    tasks = regress_tasks()
    assert len(tasks) >= 4
    serial = [outcome(t) for t in tasks]
    assert {s[0] for s in serial} == {"clear", "failed"}
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(outcome, tasks + tasks))
    assert threaded == serial + serial


def test_one_robot_shared_by_threads():
    robot = loadplan.Robot(LOADER6)
    rng = np.random.default_rng(11)
    batches = [rng.uniform(-1.5, 1.5, (500, 6)) for _ in range(8)]
    serial_fk = [robot.fk_many(b) for b in batches]
    serial_ik = [robot.ik_many(f, all=True) for f in serial_fk]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded_fk = list(pool.map(robot.fk_many, batches))
        threaded_ik = list(pool.map(lambda f: robot.ik_many(f, all=True), serial_fk))
        threaded_single = list(pool.map(robot.fk, batches[0]))
    for a, b in zip(serial_fk, threaded_fk):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(serial_ik, threaded_ik):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
    np.testing.assert_allclose(np.array(threaded_single), serial_fk[0], rtol=0, atol=1e-14)


def test_checks_in_threads_equal_serial_checks():
    task = loadplan.Task.load(ROOT / "scenes" / "loading_task.toml")
    trajectory = loadplan.plan(task).trajectory
    robot, scene = task.robot, task.scene
    margins = [0.0, 0.005, 0.01, 0.05, 0.1, 0.2]

    def run(m):
        report = loadplan.check(robot, scene, trajectory, margin=m)
        return report

    serial = [run(m) for m in margins]
    assert serial[0]["clear"] and not serial[-1]["clear"]
    with ThreadPoolExecutor(max_workers=3) as pool:
        assert list(pool.map(run, margins)) == serial
