"""Scenes built in code: the same scene as its file, and clearances whose witness points
obey the geometry of the shapes placed."""

import struct
import warnings

import numpy as np
import pytest

import loadplan
from conftest import LOADER6

SCENE_TOML = """
name = "coded"
margin = 0.02

[robot]
xyz = [0.1, -0.2, 0.0]
rpy = [0.0, 0.0, 0.3]

[[obstacle]]
name = "crate"
type = "box"
size = [0.4, 0.3, 0.5]
xyz = [1.2, 0.3, 0.25]
quaternion = [0.0, 0.0, 0.3826834323650898, 0.9238795325112867]

[[obstacle]]
name = "post"
type = "cylinder"
radius = 0.05
length = 1.2
xyz = [0.0, 1.0, 0.6]

[[obstacle]]
name = "ball"
type = "sphere"
radius = 0.1
xyz = [0.9, -0.6, 1.1]

[[obstacle]]
name = "wedge"
type = "mesh"
file = "wedge.stl"
scale = [1.0, 1.0, 2.0]
xyz = [-0.9, 0.0, 0.2]

[[attached]]
name = "column"
link = "gripper"
type = "cylinder"
radius = 0.06
length = 0.5
xyz = [0.0, 0.0, 0.31]
touch_links = ["link_6"]

[[allow]]
a = "base_link"
b = "post"
"""


def write_wedge(path):
    """A binary STL tetrahedron: (0,0,0), (0.3,0,0), (0,0.3,0), (0,0,0.3)."""
    v = [(0, 0, 0), (0.3, 0, 0), (0, 0.3, 0), (0, 0, 0.3)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    data = bytearray(b"solid wedge".ljust(80, b" ") + struct.pack("<I", len(faces)))
    for f in faces:
        data += struct.pack("<3f", 0, 0, 0)
        for i in f:
            data += struct.pack("<3f", *v[i])
        data += b"\0\0"
    path.write_bytes(bytes(data))


def pose(xyz, quaternion=(0.0, 0.0, 0.0, 1.0)):
    return [*xyz, *quaternion]


def test_a_scene_built_in_code_is_its_file(tmp_path, cli_json):
    write_wedge(tmp_path / "wedge.stl")
    (tmp_path / "scene.toml").write_text(SCENE_TOML)
    from_file = loadplan.Scene.load(tmp_path / "scene.toml")
    coded = loadplan.Scene()
    coded.margin = 0.02
    c, s = np.cos(0.15), np.sin(0.15)  # yaw 0.3 as a quaternion
    coded.robot_pose = pose([0.1, -0.2, 0.0], (0.0, 0.0, s, c))
    coded.add_box("crate", [0.4, 0.3, 0.5], pose([1.2, 0.3, 0.25], (0.0, 0.0, 0.3826834323650898, 0.9238795325112867)))
    coded.add_cylinder("post", 0.05, 1.2, pose([0.0, 1.0, 0.6]))
    m = np.eye(4)
    m[:3, 3] = [0.9, -0.6, 1.1]
    coded.add_sphere("ball", 0.1, m)  # a 4x4 pose
    coded.add_mesh("wedge", tmp_path / "wedge.stl", pose([-0.9, 0.0, 0.2]), scale=(1.0, 1.0, 2.0))
    coded.attach("column", "gripper", "cylinder", radius=0.06, length=0.5,
                 pose=pose([0.0, 0.0, 0.31]), touch_links=["link_6"])
    coded.allow("base_link", "post")
    assert coded.obstacles == from_file.obstacles == ["crate", "post", "ball", "wedge"]
    assert coded.attached == ["column"]
    np.testing.assert_allclose(coded.robot_pose, from_file.robot_pose, atol=1e-15)
    robot = loadplan.Robot(LOADER6)
    rng = np.random.default_rng(2)
    for q in rng.uniform(-1.5, 1.5, (6, 6)):
        a = loadplan.clearance(robot, coded, q, band=10.0)
        b = loadplan.clearance(robot, from_file, q, band=10.0)
        assert a["clear"] == b["clear"]
        by_pair = lambda r: {tuple(p["pair"]): p["distance"] for p in r["close_pairs"]}
        assert by_pair(a).keys() == by_pair(b).keys()
        for pair, d in by_pair(a).items():
            # The same shapes placed by other rounding: GJK stops within ~1e-7 of the
            # distance (30 nm seen at 0.74 m); the check's tolerance is 1e-5 m.
            assert d == pytest.approx(by_pair(b)[pair], abs=1e-6), pair
        # The command line reads the file to the same numbers.
        cli = cli_json("clearance", "--robot", LOADER6, "--scene", tmp_path / "scene.toml",
                       "--joints", ",".join(repr(float(v)) for v in q), "--band", "10")
        assert cli == b


def test_witness_points_lie_on_the_shapes():
    robot = loadplan.Robot(LOADER6)
    radius = 0.15
    for q in np.random.default_rng(4).uniform(-1.0, 1.0, (5, 6)):
        # A ball 0.4 m beyond the flange along tool0's z: nearer the gripper than any two
        # links are to each other.
        tip = robot.fk(q)
        centre = tip[:3, 3] + 0.4 * tip[:3, 2]
        scene = loadplan.Scene()
        scene.add_sphere("ball", radius, pose(centre))
        near = loadplan.clearance(robot, scene, q)["nearest"]
        assert near["pair"][1] == "ball", near
        on_link, on_ball = (np.array(p) for p in near["witness"])
        assert np.linalg.norm(on_ball - centre) == pytest.approx(radius, abs=1e-9)
        assert np.linalg.norm(on_link - on_ball) == pytest.approx(abs(near["distance"]), abs=1e-9)
        # The nearest point of the ball is on the line from its centre to the link's point.
        assert np.linalg.norm(on_link - centre) == pytest.approx(radius + near["distance"], abs=1e-9)
        # A margin beyond the gap makes the same configuration a collision.
        gap = near["distance"]
        assert loadplan.clearance(robot, scene, q, margin=gap - 1e-3)["clear"]
        assert not loadplan.clearance(robot, scene, q, margin=gap + 1e-3)["clear"]


def test_a_margin_that_replaces_the_scenes_is_said_as_the_cli_says_it(tmp_path):
    """`margin=` replaces the scene's margin; when the scene gave one, a UserWarning says
    so (the CLI's --margin says it on stderr), and the check uses the margin given."""
    robot = loadplan.Robot(LOADER6)
    path = tmp_path / "margin.toml"
    path.write_text('name = "margin"\nmargin = 0.02\n')
    scene = loadplan.Scene.load(path)
    q = np.zeros(6)
    with pytest.warns(UserWarning, match="the margin 0.005 replaces the scene's margin 0.02"):
        report = loadplan.clearance(robot, scene, q, margin=0.005)
    assert report["margin"] == 0.005
    # The scene's own margin, and a scene without one, say nothing.
    empty = loadplan.Scene()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert loadplan.clearance(robot, scene, q)["margin"] == 0.02
        assert loadplan.clearance(robot, empty, q, margin=0.005)["margin"] == 0.005
