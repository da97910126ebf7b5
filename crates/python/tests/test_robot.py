"""Robot: forward and inverse kinematics against the command line's JSON on the shared
arms, the Jacobian against finite differences of fk, and torques against `dynamics`."""

import json

import numpy as np
import pytest

import loadplan
from conftest import LOADER6


def quaternion_matrix(q):
    """The rotation of a unit quaternion [x, y, z, w]."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose_matrix(position, quaternion):
    m = np.eye(4)
    m[:3, :3] = quaternion_matrix(quaternion)
    m[:3, 3] = position
    return m


def configurations(robot, count, seed):
    rng = np.random.default_rng(seed)
    lower = np.array([max(robot.limits[n]["lower"], -3.0) for n in robot.joint_names])
    upper = np.array([min(robot.limits[n]["upper"], 3.0) for n in robot.joint_names])
    return rng.uniform(lower, upper, (count, len(lower)))


def write_csv(path, header, rows):
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")


def test_fk_and_fk_links_equal_the_cli_on_every_shared_arm(shared_urdfs, cli, tmp_path):
    for name, urdf in shared_urdfs.items():
        robot = loadplan.Robot(urdf)
        qs = configurations(robot, 5, seed=len(name))
        csv = tmp_path / f"{name}.csv"
        write_csv(csv, robot.joint_names, qs)
        lines = cli("fk", "--robot", urdf, "--joints-file", csv, "--json").stdout.splitlines()
        assert len(lines) == len(qs), name
        many = robot.fk_many(qs)
        for q, line, from_many in zip(qs, lines, many):
            expected = json.loads(line)
            tip = robot.fk(q)
            np.testing.assert_allclose(
                tip, pose_matrix(expected["position"], expected["quaternion"]), atol=1e-12
            )
            np.testing.assert_allclose(from_many, tip, rtol=0, atol=1e-14)
            links = robot.fk_links(q)
            assert set(links) == set(expected["links"]), name
            for link, pose in expected["links"].items():
                np.testing.assert_allclose(
                    links[link], pose_matrix(pose["position"], pose["quaternion"]), atol=1e-12
                )


def test_ik_equals_the_cli_and_every_solution_reaches_the_pose(shared_urdfs, cli, tmp_path):
    for name, urdf in shared_urdfs.items():
        robot = loadplan.Robot(urdf)
        qs = configurations(robot, 4, seed=100 + len(name))
        targets = robot.fk_many(qs)
        rows = []
        for t in targets:
            x, y, z, w = rotation_quaternion(t[:3, :3])
            rows.append([*t[:3, 3], x, y, z, w])
        csv = tmp_path / f"{name}-poses.csv"
        write_csv(csv, ["x", "y", "z", "qx", "qy", "qz", "qw"], rows)
        lines = cli("ik", "--robot", urdf, "--poses", csv, "--all").stdout.splitlines()
        batch = robot.ik_many(np.array(rows), all=True)
        for q, target, row, line, from_batch in zip(qs, targets, rows, lines, batch):
            expected = np.array(json.loads(line)["solutions"]).reshape(-1, len(q))
            solutions = robot.ik(target, all=True)
            # The same solutions, whichever form the pose takes.
            np.testing.assert_allclose(solutions, expected, atol=1e-9)
            from_row = robot.ik(row, all=True)
            np.testing.assert_allclose(from_row, solutions, atol=1e-9)
            np.testing.assert_array_equal(from_batch, from_row)
            assert len(solutions) >= 1, name
            # The numeric solver (UR arms) meets the pose to 1e-6: the joints to about 1e-5.
            assert np.abs(solutions - q).max(axis=1).min() < 1e-4, name
            for s in solutions:
                np.testing.assert_allclose(robot.fk(s), target, atol=1e-6)
            nearest = robot.ik(target, seed=q)
            assert nearest.shape == (1, len(q))
            np.testing.assert_allclose(nearest[0], q, atol=1e-4)


def rotation_quaternion(r):
    """A unit quaternion [x, y, z, w] of a rotation matrix (Shepperd's method)."""
    trace = np.trace(r)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        return np.array(
            [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
        )
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
    q = np.zeros(4)
    q[i] = s / 4
    q[j] = (r[j, i] + r[i, j]) / s
    q[k] = (r[k, i] + r[i, k]) / s
    q[3] = (r[k, j] - r[j, k]) / s
    return q


def test_the_jacobian_is_the_derivative_of_fk():
    robot = loadplan.Robot(LOADER6)
    h = 1e-6
    for q in configurations(robot, 5, seed=7):
        jacobian = robot.jacobian(q)
        assert jacobian.shape == (6, 6)
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            plus, minus = robot.fk(q + dq), robot.fk(q - dq)
            linear = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
            # The angular velocity from the rotation's derivative: skew(w) = dR R^T.
            skew = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ robot.fk(q)[:3, :3].T
            angular = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
            np.testing.assert_allclose(jacobian[:3, i], linear, atol=1e-6)
            np.testing.assert_allclose(jacobian[3:, i], angular, atol=1e-6)


def test_inverse_dynamics_equals_the_cli(cli, tmp_path):
    robot = loadplan.Robot(LOADER6)
    rng = np.random.default_rng(3)
    states = [(configurations(robot, 1, seed=k)[0], rng.normal(size=6), rng.normal(size=6)) for k in range(4)]
    header = ["t"] + [f"{n}.{w}" for n in robot.joint_names for w in ("pos", "vel", "acc")]
    rows = [
        [0.1 * k] + [v for j in range(6) for v in (q[j], qd[j], qdd[j])]
        for k, (q, qd, qdd) in enumerate(states)
    ]
    csv = tmp_path / "states.csv"
    write_csv(csv, header, rows)
    lines = cli("dynamics", "--robot", LOADER6, "--trajectory", csv, "--json").stdout.splitlines()
    torques = [json.loads(line)["effort"] for line in lines if '"effort"' in line]
    assert len(torques) == len(states)
    for (q, qd, qdd), expected in zip(states, torques):
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), expected, rtol=1e-12, atol=1e-9)
    # Gravity alone, turned upside down, reverses the static torques.
    q = states[0][0]
    zero = np.zeros(6)
    np.testing.assert_allclose(
        robot.inverse_dynamics(q, zero, zero, gravity=(0, 0, 9.81)),
        -robot.inverse_dynamics(q, zero, zero),
        atol=1e-9,
    )


def test_joint_names_limits_and_chain_follow_the_urdf():
    robot = loadplan.Robot(LOADER6, tip="tool0")
    assert robot.joint_names == [f"joint_{i}" for i in range(1, 7)]
    assert (robot.base, robot.tip) == ("base_link", "tool0")
    limits = robot.limits["joint_1"]
    assert set(limits) == {"lower", "upper", "velocity", "acceleration", "jerk", "effort"}
    assert limits["lower"] < 0 < limits["upper"]
    with pytest.raises(loadplan.InputError, match="no_such_link"):
        loadplan.Robot(LOADER6, tip="no_such_link")
