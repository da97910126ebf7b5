"""Type stubs of loadplan's extension module (re-exported by the package ``loadplan``).

Units: metres, radians, seconds. A pose is a 4x4 homogeneous matrix ``T_a_b`` (frame
``b`` in frame ``a``) or ``[x, y, z, qx, qy, qz, qw]`` (a unit quaternion, scalar last).
"""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Vector = Union[npt.ArrayLike, Sequence[float]]
_Pose = npt.ArrayLike
"""A 4x4 homogeneous matrix, or [x, y, z, qx, qy, qz, qw]."""
_Array = npt.NDArray[np.float64]

class InputError(ValueError):
    """Bad input: the message names the file and line (or the argument) and what to do."""

class PlanningFailed(RuntimeError):
    """No trajectory meets the task."""

    stage: str
    """ik, linear, timing, dynamics or collision."""
    message: str
    """What went wrong."""
    report: Dict[str, Any]
    """The report.json dict."""

class Robot:
    """A robot arm from a URDF (or xacro) file, with its planning chain base -> tip.

    Immutable and shareable between threads. Joint vectors are in ``joint_names`` order,
    radians (metres for prismatic joints).
    """

    def __init__(
        self,
        urdf: _Path,
        tip: Optional[str] = None,
        base: Optional[str] = None,
        package_paths: Sequence[_Path] = (),
        limits: Optional[_Path] = None,
        hull_vertices: int = 256,
        mesh: str = "convex-hull",
        xacro_args: Optional[Dict[str, str]] = None,
    ) -> None:
        """Loads ``urdf``; raises InputError naming the file and line. ``mesh`` is
        "convex-hull", "trimesh" or "decomposed" (convex pieces)."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]:
        """The active joints of the chain, in the order of every joint vector."""
    @property
    def tip(self) -> str:
        """The tip link (the frame fk and ik place)."""
    @property
    def base(self) -> str:
        """The link whose frame fk and ik poses are in."""
    @property
    def limits(self) -> Dict[str, Dict[str, float]]:
        """{joint: {lower, upper, velocity, acceleration, jerk, effort}}; inf where unknown."""
    @property
    def notes(self) -> List[str]:
        """What loading noticed (doubtful masses, unknown limits), with file and line."""
    def fk(self, q: _Vector) -> _Array:
        """T_base_tip at q, a (4, 4) array."""
    def fk_many(self, q: npt.ArrayLike) -> _Array:
        """T_base_tip for each row of an (N, n) array: an (N, 4, 4) array (no GIL)."""
    def fk_links(self, q: _Vector) -> Dict[str, _Array]:
        """T_root_link of every link at q (the URDF root's frame), by link name."""
    def jacobian(self, q: _Vector) -> _Array:
        """The tip's geometric Jacobian in the base frame, (6, n): linear rows, then angular."""
    def ik(
        self,
        pose: _Pose,
        seed: Optional[_Vector] = None,
        all: bool = False,
        solver: str = "auto",
    ) -> _Array:
        """Joint vectors reaching pose (T_base_tip), (k, n); k = 0 when unreachable.

        solver: "auto", "opw", "ur", "geo", "numeric" or "k". Without ``all``, the one solution
        nearest ``seed`` (default: the middle of each joint's range).
        """
    def ik_many(
        self,
        poses: npt.ArrayLike,
        seed: Optional[_Vector] = None,
        all: bool = False,
        solver: str = "auto",
    ) -> List[_Array]:
        """ik for each of an (N, 4, 4) or (N, 7) array of poses (no GIL)."""
    def inverse_dynamics(
        self,
        q: _Vector,
        qd: _Vector,
        qdd: _Vector,
        gravity: Tuple[float, float, float] = (0.0, 0.0, -9.81),
    ) -> _Array:
        """Joint torques (N m; N for prismatic joints); gravity in the root frame, m/s^2."""

class Scene:
    """Obstacles (world frame), carried objects (link frames), allowed pairs, the margin."""

    def __init__(self) -> None:
        """An empty scene: margin 0, the robot's root at the world origin."""
    @staticmethod
    def load(path: _Path) -> "Scene":
        """A TOML or JSON scene file, or a MoveIt .scene file."""
    @property
    def name(self) -> str: ...
    @property
    def margin(self) -> float:
        """Clearance every checked pair must keep, metres."""
    @margin.setter
    def margin(self, value: float) -> None: ...
    @property
    def robot_pose(self) -> _Array:
        """T_world_root, (4, 4)."""
    @robot_pose.setter
    def robot_pose(self, value: _Pose) -> None: ...
    @property
    def obstacles(self) -> List[str]: ...
    @property
    def attached(self) -> List[str]: ...
    @property
    def allowed(self) -> List[Tuple[str, str]]: ...
    def add_box(self, name: str, size: Sequence[float], pose: Optional[_Pose] = None) -> None:
        """A box of full extents size (x, y, z), centred on pose (world frame)."""
    def add_cylinder(
        self, name: str, radius: float, length: float, pose: Optional[_Pose] = None
    ) -> None:
        """A cylinder along the pose's z axis, centred on pose."""
    def add_sphere(self, name: str, radius: float, pose: Optional[_Pose] = None) -> None: ...
    def add_mesh(
        self,
        name: str,
        file: _Path,
        pose: Optional[_Pose] = None,
        scale: Tuple[float, float, float] = (1.0, 1.0, 1.0),
        mesh: str = "convex-hull",
    ) -> None:
        """A mesh file (STL, OBJ, COLLADA); mesh "convex_hull" (dilated) or "trimesh"."""
    def attach(
        self,
        name: str,
        link: str,
        shape: str = "cylinder",
        size: Optional[Sequence[float]] = None,
        radius: Optional[float] = None,
        length: Optional[float] = None,
        pose: Optional[_Pose] = None,
        touch_links: Sequence[str] = (),
        mass: Optional[float] = None,
        density: Optional[float] = None,
    ) -> None:
        """An object carried by link, at pose in the link's frame."""
    def allow(self, a: str, b: str) -> None:
        """Never check the pair a, b (links, obstacles, carried objects)."""

class Trajectory:
    """A piecewise-polynomial joint trajectory (seconds; rad, or m for prismatic joints)."""

    @staticmethod
    def load(path: _Path) -> "Trajectory":
        """loadplan's trajectory JSON (plan's trajectory.json)."""
    def save(self, path: _Path) -> None:
        """Writes loadplan's trajectory JSON, atomically."""
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def start(self) -> float: ...
    @property
    def end(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def breaks(self) -> _Array: ...
    def at(self, t: float) -> Tuple[_Array, _Array, _Array]:
        """(position, velocity, acceleration) at time t."""
    def sample(self, dt: float) -> Tuple[_Array, _Array, _Array, _Array]:
        """(t (N,), position (N, n), velocity (N, n), acceleration (N, n)), the end included."""
    def to_joint_trajectory(self, dt: float = 0.01) -> Dict[str, Any]:
        """A dict in the layout of ROS's trajectory_msgs/JointTrajectory."""

class Task:
    """A planning task (a task file's contents); immutable and shareable between threads."""

    @staticmethod
    def load(path: _Path) -> "Task":
        """Reads and checks a task file (TOML)."""
    @staticmethod
    def from_dict(task: Dict[str, Any], base_dir: Optional[_Path] = None) -> "Task":
        """A task from a dict with the TOML's structure; paths relative to base_dir."""
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def keys(self) -> List[str]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def scene(self) -> Scene: ...

class Plan:
    """A successful plan."""

    @property
    def trajectory(self) -> Trajectory:
        """The certified trajectory."""
    @property
    def report(self) -> Dict[str, Any]:
        """The same dict as report.json."""
    def write(self, out: _Path, dt: float = 0.004) -> None:
        """The files `loadplan plan --out OUT --dt DT` writes."""

def clearance(
    robot: Robot,
    scene: Scene,
    q: _Vector,
    margin: Optional[float] = None,
    band: float = 0.1,
    srdf: Optional[_Path] = None,
) -> Dict[str, Any]:
    """The nearest pair with witness points, and the pairs within the margin (clearance --json)."""

def check(
    robot: Robot,
    scene: Scene,
    trajectory: Trajectory,
    margin: Optional[float] = None,
    srdf: Optional[_Path] = None,
    sampled: Optional[float] = None,
) -> Dict[str, Any]:
    """The certified check of a trajectory: the fields of check --json (no GIL).

    Its "trajectory" names the trajectory's method, where the CLI's names its file.
    """

def plan(task: Task, seed: Optional[int] = None) -> Plan:
    """Plans task as `loadplan plan` does; raises PlanningFailed (no GIL)."""
