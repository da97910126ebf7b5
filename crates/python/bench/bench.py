"""Benchmarks of the Python package, each against its baseline in the same run:

- one fk and one ik call from Python against the same work done in Rust's own loop
  (fk_many and ik_many per configuration: the call overhead is the difference);
- fk_many on 10,000 configurations against a Python loop of fk;
- plan on 8 tasks with 1 and 2 threads (8 plans of the example task, and the
  regression cases that plan clear).

Run from anywhere after `pip install ./crates/python`:

    python crates/python/bench/bench.py [--json]

Times are the best of several repeats (wall clock, this machine); nothing here decides
anything, it only measures.
"""

import argparse
import json
import pathlib
import timeit
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import loadplan

ROOT = pathlib.Path(__file__).resolve().parents[3]
LOADER6 = ROOT / "robots" / "loader6" / "loader6.urdf"


def best(f, number, repeat=7):
    """Seconds per call of f: the best of `repeat` runs of `number` calls."""
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number


def overheads(robot):
    rng = np.random.default_rng(1)
    q = rng.uniform(-1.0, 1.0, 6)
    qs = np.tile(q, (10_000, 1))
    fk_python = best(lambda: robot.fk(q), 20_000)
    fk_rust = best(lambda: robot.fk_many(qs), 5) / len(qs)
    pose = robot.fk(q)
    poses = np.tile(pose, (2_000, 1, 1))
    ik_python = best(lambda: robot.ik(pose), 5_000)
    ik_rust = best(lambda: robot.ik_many(poses), 5) / len(poses)
    return {
        "fk_call_us": fk_python * 1e6,
        "fk_in_rust_us": fk_rust * 1e6,
        "fk_overhead_us": (fk_python - fk_rust) * 1e6,
        "ik_call_us": ik_python * 1e6,
        "ik_in_rust_us": ik_rust * 1e6,
        "ik_overhead_us": (ik_python - ik_rust) * 1e6,
    }


def batch(robot):
    qs = np.random.default_rng(2).uniform(-1.5, 1.5, (10_000, 6))
    many = best(lambda: robot.fk_many(qs), 5)
    loop = best(lambda: [robot.fk(q) for q in qs], 1, repeat=5)
    return {"configurations": len(qs), "fk_many_ms": many * 1e3, "python_loop_ms": loop * 1e3, "speedup": loop / many}


def speedup(tasks):
    """Seconds to plan `tasks` on 1 and on 2 threads, and the ratio."""
    out = {"tasks": len(tasks)}
    for workers in (1, 2):
        def run():
            with ThreadPoolExecutor(max_workers=workers) as pool:
                list(pool.map(loadplan.plan, tasks))
        out[f"threads_{workers}_s"] = best(run, 1, repeat=3)
    out["speedup"] = out["threads_1_s"] / out["threads_2_s"]
    return out


def threads():
    """8 independent plans of the example task (one Task shared by the threads), and the
    regression cases that plan clear (unequal lengths: the longest bounds the ratio)."""
    example = loadplan.Task.load(ROOT / "scenes" / "loading_task.toml")
    cases = []
    for case in sorted((ROOT / "tests" / "regress").iterdir()):
        try:
            task = loadplan.Task.load(case / "task.toml")
            loadplan.plan(task)
            cases.append(task)
        except (loadplan.InputError, loadplan.PlanningFailed):
            continue  # a shared arm not beside the project, or the unreachable case
    return {"example_x8": speedup([example] * 8), "regress_cases": speedup(cases)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    robot = loadplan.Robot(LOADER6)
    figures = {"calls": overheads(robot), "fk_many": batch(robot), "plan_threads": threads()}
    if args.json:
        print(json.dumps(figures, indent=2))
        return
    c, b, t = figures["calls"], figures["fk_many"], figures["plan_threads"]
    print(f"fk: {c['fk_call_us']:.2f} us from Python, {c['fk_in_rust_us']:.2f} us in Rust's loop: overhead {c['fk_overhead_us']:.2f} us")
    print(f"ik: {c['ik_call_us']:.2f} us from Python, {c['ik_in_rust_us']:.2f} us in Rust's loop: overhead {c['ik_overhead_us']:.2f} us")
    print(f"fk_many on {b['configurations']} configurations: {b['fk_many_ms']:.2f} ms; a Python loop of fk: {b['python_loop_ms']:.2f} ms ({b['speedup']:.1f}x)")
    for name, r in t.items():
        print(f"plan {name} ({r['tasks']} tasks): {r['threads_1_s']:.3f} s with 1 thread, {r['threads_2_s']:.3f} s with 2 ({r['speedup']:.2f}x)")


if __name__ == "__main__":
    main()
