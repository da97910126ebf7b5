"""plan, Task and Trajectory: the same bytes as the command line, the report's layout, and
trajectories sampled, saved and handed to ROS."""

import json
import tomllib

import numpy as np
import pytest

import loadplan
from conftest import EXAMPLE_TASK, ROOT


@pytest.fixture(scope="module")
def example_plan():
    return loadplan.plan(loadplan.Task.load(EXAMPLE_TASK))


@pytest.fixture(scope="module")
def cli_out(cli, tmp_path_factory):
    """The folder `loadplan plan` wrote for the example."""
    out = tmp_path_factory.mktemp("cli") / "plan"
    done = cli("plan", EXAMPLE_TASK, "--out", out)
    assert done.returncode == 0, done.stderr
    return out


def test_plan_writes_the_same_files_as_the_cli(example_plan, cli_out, tmp_path):
    py_out = tmp_path / "py"
    example_plan.write(py_out)
    assert sorted(p.name for p in py_out.iterdir()) == sorted(p.name for p in cli_out.iterdir())
    for name in ("trajectory.json", "trajectory.csv"):
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name
    example_plan.trajectory.save(tmp_path / "saved.json")
    assert (tmp_path / "saved.json").read_bytes() == (cli_out / "trajectory.json").read_bytes()
    # The report is report.json's, but for the measured times.
    written = json.loads((cli_out / "report.json").read_text())
    report = example_plan.report
    for r in (written, report):
        r.pop("timings_ms")
    assert report == written


def test_the_report_and_trajectory_describe_the_plan(example_plan):
    report, trajectory = example_plan.report, example_plan.trajectory
    assert report["outcome"] == "clear"
    assert report["clearance"]["certified"] and report["clearance"]["clear"]
    assert [k["name"] for k in report["keys"]] == loadplan.Task.load(EXAMPLE_TASK).keys
    assert trajectory.duration == pytest.approx(report["duration"], abs=1e-12)
    assert trajectory.joint_names == [f"joint_{i}" for i in range(1, 7)]
    # Every key is passed: at the key's time the TCP (tool0 + 0.56 m along z) is at the
    # key pose the file gives, in the world frame.
    task = loadplan.Task.load(EXAMPLE_TASK)
    robot, world_root = task.robot, task.scene.robot_pose
    tool = np.eye(4)
    tool[2, 3] = 0.56
    given = {k["name"]: k for k in tomllib.loads(EXAMPLE_TASK.read_text())["key"]}
    checked = 0
    for key in report["keys"]:
        q, _, _ = trajectory.at(key["time"])
        np.testing.assert_allclose(q, key["chosen"], atol=1e-9)
        if "rpy" not in given[key["name"]]:
            continue
        tcp = world_root @ robot.fk(q) @ tool
        np.testing.assert_allclose(tcp[:3, 3], given[key["name"]]["xyz"], atol=1e-6)
        np.testing.assert_allclose(tcp[:3, :3], rpy_matrix(*given[key["name"]]["rpy"]), atol=1e-6)
        checked += 1
    assert checked == 4


def rpy_matrix(roll, pitch, yaw):
    """URDF's fixed-axis roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_sample_at_and_the_csv_agree(example_plan, tmp_path):
    trajectory = example_plan.trajectory
    t, q, qd, qdd = trajectory.sample(0.004)
    assert t[0] == trajectory.start and t[-1] == trajectory.end
    assert q.shape == qd.shape == qdd.shape == (len(t), 6)
    for k in (0, len(t) // 3, len(t) - 1):
        p, v, a = trajectory.at(t[k])
        np.testing.assert_array_equal(q[k], p)
        np.testing.assert_array_equal(qd[k], v)
        np.testing.assert_array_equal(qdd[k], a)
    example_plan.write(tmp_path)
    lines = (tmp_path / "trajectory.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    np.testing.assert_allclose(rows[:, header.index("t")], t, atol=1e-12)
    for j, name in enumerate(trajectory.joint_names):
        np.testing.assert_allclose(rows[:, header.index(f"{name}.pos")], q[:, j], atol=1e-9)
        np.testing.assert_allclose(rows[:, header.index(f"{name}.vel")], qd[:, j], atol=1e-9)
    # Velocity is the derivative of position (central differences inside a piece).
    h = 1e-6
    mid = 0.5 * (trajectory.breaks[3] + trajectory.breaks[4])
    (p1, _, _), (p0, _, _) = trajectory.at(mid + h), trajectory.at(mid - h)
    np.testing.assert_allclose((p1 - p0) / (2 * h), trajectory.at(mid)[1], atol=1e-6)


def test_to_joint_trajectory_has_the_ros_layout(example_plan):
    trajectory = example_plan.trajectory
    message = trajectory.to_joint_trajectory(dt=0.01)
    assert message["joint_names"] == trajectory.joint_names
    t, q, qd, qdd = trajectory.sample(0.01)
    assert len(message["points"]) == len(t)
    for point, tk, qk, vk, ak in zip(message["points"], t, q, qd, qdd):
        stamp = point["time_from_start"]
        assert 0 <= stamp["nanosec"] < 1_000_000_000
        assert stamp["sec"] + stamp["nanosec"] * 1e-9 == pytest.approx(tk - t[0], abs=1e-9)
        assert point["positions"] == list(qk)
        assert point["velocities"] == list(vk)
        np.testing.assert_array_equal(point["accelerations"], ak)
    last = message["points"][-1]["time_from_start"]
    assert last["sec"] == int(trajectory.duration)


def test_trajectory_load_reads_what_the_cli_wrote(cli_out, example_plan):
    loaded = loadplan.Trajectory.load(cli_out / "trajectory.json")
    assert loaded.joint_names == example_plan.trajectory.joint_names
    np.testing.assert_array_equal(loaded.breaks, example_plan.trajectory.breaks)
    for t in (0.0, 1.234, loaded.end):
        for a, b in zip(loaded.at(t), example_plan.trajectory.at(t)):
            np.testing.assert_array_equal(a, b)


def test_a_task_from_a_dict_plans_as_its_file(example_plan):
    data = tomllib.loads(EXAMPLE_TASK.read_text())
    task = loadplan.Task.from_dict(data, base_dir=EXAMPLE_TASK.parent)
    assert task.name == "loading cell example"
    from_dict = loadplan.plan(task)
    assert from_dict.trajectory.breaks.tolist() == example_plan.trajectory.breaks.tolist()
    for t in (0.5, 2.0, 3.9):
        np.testing.assert_array_equal(from_dict.trajectory.at(t)[0], example_plan.trajectory.at(t)[0])
    # Another seed replaces the task's; the example needs no random search (no repair),
    # so its plan is the same.
    reseeded = loadplan.plan(task, seed=task.seed + 1)
    assert reseeded.report["repair"] == []
    assert reseeded.trajectory.breaks.tolist() == example_plan.trajectory.breaks.tolist()


def test_check_and_clearance_equal_the_cli(example_plan, cli_json, tmp_path):
    task = loadplan.Task.load(EXAMPLE_TASK)
    example_plan.trajectory.save(tmp_path / "t.json")
    scene_file = ROOT / "scenes" / "loading_cell.toml"
    robot_file = ROOT / "robots" / "loader6" / "loader6.urdf"
    robot, scene = loadplan.Robot(robot_file), loadplan.Scene.load(scene_file)
    report = loadplan.check(robot, scene, example_plan.trajectory)
    expected = cli_json("check", "--robot", robot_file, "--scene", scene_file, "--trajectory", tmp_path / "t.json")
    for r in (report, expected):
        r.pop("trajectory")
    assert report == expected
    assert report["certified"]
    q = example_plan.trajectory.at(1.0)[0]
    near = loadplan.clearance(robot, scene, q)
    expected = cli_json(
        "clearance", "--robot", robot_file, "--scene", scene_file,
        "--joints", ",".join(repr(float(v)) for v in q),
    )
    assert near == expected
    # The task's scene carries the column: the column's clearance is in its check.
    carried = loadplan.check(task.robot, task.scene, example_plan.trajectory)
    assert carried["clear"] and carried["min_clearance"] == pytest.approx(
        example_plan.report["clearance"]["min_clearance"], abs=1e-12
    )
