"""Bad input raises InputError (or TypeError for values that are not numbers) with the
message the command line prints; a task with no solution raises PlanningFailed."""

import tomllib

import numpy as np
import pytest

import loadplan
from conftest import EXAMPLE_TASK, LOADER6, ROOT


@pytest.fixture(scope="module")
def robot():
    return loadplan.Robot(LOADER6)


def test_file_errors_name_the_file_and_line(cli, tmp_path):
    with pytest.raises(loadplan.InputError, match="nope.urdf: cannot read the file"):
        loadplan.Robot(tmp_path / "nope.urdf")
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="r">\n  <link name="a"/>\n  <joint name="j" type="revolute">\n</robot>\n')
    with pytest.raises(loadplan.InputError) as raised:
        loadplan.Robot(broken)
    # The CLI's message, word for word.
    done = cli("inspect", "--robot", broken, check=False)
    assert done.returncode == 2
    assert done.stderr.strip() == f"error: {raised.value}"
    assert "broken.urdf:" in str(raised.value)
    task = tmp_path / "task.toml"
    task.write_text('name = "t"\nrobot = 3\n')
    with pytest.raises(loadplan.InputError, match=r"task.toml:2"):
        loadplan.Task.load(task)
    with pytest.raises(loadplan.InputError, match="scene"):
        loadplan.Scene.load(tmp_path / "missing_scene.toml")
    (tmp_path / "t.json").write_text('{"format": "other", "version": 1}')
    with pytest.raises(loadplan.InputError, match="t.json: invalid trajectory: missing field `method`"):
        loadplan.Trajectory.load(tmp_path / "t.json")


def test_shapes_and_types_are_named(robot):
    with pytest.raises(loadplan.InputError, match=r"q: expected shape \(6,\), one value per joint \(joint_1, .*got shape \(5,\)"):
        robot.fk(np.zeros(5))
    with pytest.raises(loadplan.InputError, match=r"got shape \(2, 6\)"):
        robot.fk(np.zeros((2, 6)))
    with pytest.raises(TypeError, match="q: expected numbers"):
        robot.fk(["a"] * 6)
    with pytest.raises(loadplan.InputError, match="q: value 2 is NaN; give finite numbers"):
        robot.fk([0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(loadplan.InputError, match=r"Q: expected shape \(N, 6\)"):
        robot.fk_many(np.zeros((10, 5)))
    # Other dtypes and sequences are converted: ints, float32, lists.
    np.testing.assert_array_equal(robot.fk([0, 0, 0, 0, 0, 0]), robot.fk(np.zeros(6, dtype=np.float32)))
    with pytest.raises(loadplan.InputError, match=r"pose: expected a 4x4 homogeneous matrix or \[x, y, z, qx, qy, qz, qw\], got shape \(3, 3\)"):
        robot.ik(np.eye(3))
    with pytest.raises(loadplan.InputError, match="norm 2"):
        robot.ik([1, 0, 1, 0, 0, 0, 2])
    skewed = np.eye(4)
    skewed[0, 1] = 0.1
    with pytest.raises(loadplan.InputError, match="not a rotation"):
        robot.ik(skewed)
    with pytest.raises(loadplan.InputError, match="solver='fast'"):
        robot.ik(robot.fk(np.zeros(6)), solver="fast")
    with pytest.raises(loadplan.InputError, match=r"poses: expected shape \(N, 4, 4\) or \(N, 7\)"):
        robot.ik_many(np.zeros((3, 6)))
    with pytest.raises(loadplan.InputError, match="dt=0"):
        loadplan.plan(loadplan.Task.load(EXAMPLE_TASK)).trajectory.sample(0.0)


def test_an_unreachable_key_raises_planning_failed_with_the_report(tmp_path):
    data = tomllib.loads(EXAMPLE_TASK.read_text())
    data["key"][2]["xyz"] = [5.0, 0.0, 0.9]  # 'over the fence', out of reach
    task = loadplan.Task.from_dict(data, base_dir=EXAMPLE_TASK.parent)
    with pytest.raises(loadplan.PlanningFailed) as raised:
        loadplan.plan(task)
    failed = raised.value
    assert failed.stage == "ik"
    assert "over the fence" in failed.message
    assert str(failed) == f"ik: {failed.message}"
    assert failed.report["outcome"] == "failed"
    assert failed.report["failure"]["stage"] == "ik"
    assert isinstance(failed, RuntimeError)


def test_a_bad_task_dict_names_the_element():
    data = tomllib.loads(EXAMPLE_TASK.read_text())
    data["method"] = "cubic"
    with pytest.raises(loadplan.InputError, match="unknown method 'cubic'"):
        loadplan.Task.from_dict(data, base_dir=EXAMPLE_TASK.parent)
    with pytest.raises(loadplan.InputError, match="not plain data"):
        loadplan.Task.from_dict({"robot": object()})


def test_scene_building_errors(robot):
    scene = loadplan.Scene()
    scene.add_box("crate", [0.2, 0.2, 0.2])
    with pytest.raises(loadplan.InputError, match="object 'crate'.*used twice"):
        scene.add_sphere("crate", 0.1)
    assert scene.obstacles == ["crate"]
    with pytest.raises(loadplan.InputError, match="radius must be a positive number"):
        scene.add_cylinder("post", -1.0, 1.0)
    with pytest.raises(loadplan.InputError, match="margin=-1"):
        scene.margin = -1.0
    scene.attach("column", link="no_such_link", radius=0.05, length=0.4)
    with pytest.raises(loadplan.InputError, match="no_such_link"):
        loadplan.clearance(robot, scene, np.zeros(6))
