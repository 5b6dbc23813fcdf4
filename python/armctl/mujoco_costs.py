"""What the MuJoCo closed loop costs on a robot: the C++ loop (armctl_mujoco) against the
Python loop of :func:`armctl.mujoco_plant.simulate_mujoco`, on the Panda at 1 kHz with the
study's plant (RK4, 2 substeps, joint damping and friction loss), FV and backstepping.

The two loops run in interleaved rounds (Python, C++, C++, Python, ...) so that a machine's
changing load falls on both alike; each run's CPU time (``time.process_time``: this process
only, what other jobs on the machine take is not counted) and wall time are divided by its
periods. Only the loop is timed (its objects are built before). docs/ROBOTS.md, "MuJoCo as the
plant".

Run: ``python -m armctl.mujoco_costs [seconds per run] [rounds]`` (default 1 s, 5 rounds);
prints JSON.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["robot_loop_costs"]


def _loop_run(controller: str, loop: str, duration: float, dt: float, substeps: int,
              damping: float, frictionloss: float) -> tuple[float, float, str]:
    """(CPU s, wall s, loop that ran) of one closed loop on the Panda."""
    from armctl import robot_sim
    from armctl.mujoco_plant import MujocoPlant, simulate_mujoco
    from armctl.robots import mujoco_model_from_urdf

    o = robot_sim.robot_objects(controller, robot="panda", plant="mujoco", dt=dt,
                                substeps=substeps, duration=duration)
    loaded = o["loaded"]
    plant = MujocoPlant(mujoco_model_from_urdf(loaded.urdf, armature=loaded.armature,
                                               damping=damping, frictionloss=frictionloss,
                                               gravity=loaded.gravity,
                                               timestep=dt / substeps))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    run = simulate_mujoco(o["controller"], plant, o["sampler"], dt=dt, substeps=substeps,
                          duration=duration, q0=o["q0"], qd0=o["qd0"],
                          disturbance=o["disturbance"], loop=loop, record_internals=True)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if not run.ok:
        raise RuntimeError(f"{controller} ({loop} loop): {run.status} at step "
                           f"{run.failed_step}")
    return cpu, wall, run.config["loop"]


def robot_loop_costs(duration: float = 1.0, rounds: int = 5, dt: float = 1e-3,
                     substeps: int = 2, damping: float = 0.1,
                     frictionloss: float = 0.2) -> dict:
    """Median CPU and wall µs per control period of the Python and the C++ loop for FV and
    backstepping on the Panda (``rounds`` interleaved rounds of ``duration`` s each), and the
    ratio Python / C++ of the CPU medians."""
    import mujoco

    periods = round(duration / dt) + 1
    out: dict = {"robot": "panda", "dt": dt, "substeps": substeps, "duration": duration,
                 "rounds": rounds, "periods": periods, "damping": damping,
                 "frictionloss": frictionloss, "mujoco": mujoco.__version__, "controllers": {}}
    for controller in ("fv", "backstepping"):
        cpu: dict[str, list] = {"python": [], "cpp": []}
        wall: dict[str, list] = {"python": [], "cpp": []}
        for r in range(rounds):
            for loop in (("python", "cpp") if r % 2 == 0 else ("cpp", "python")):
                c, w, ran = _loop_run(controller, loop, duration, dt, substeps, damping,
                                      frictionloss)
                if ran != loop:
                    raise RuntimeError(f"{controller}: asked for the {loop} loop, {ran} ran")
                cpu[loop].append(1e6 * c / periods)
                wall[loop].append(1e6 * w / periods)
        row = {f"{loop}_cpu_us": float(np.median(cpu[loop])) for loop in cpu}
        row.update({f"{loop}_wall_us": float(np.median(wall[loop])) for loop in wall})
        row["cpu_ratio"] = row["python_cpu_us"] / row["cpp_cpu_us"]
        out["controllers"][controller] = row
    return out


if __name__ == "__main__":  # python -m armctl.mujoco_costs [seconds] [rounds]
    import json
    import sys

    args = sys.argv[1:]
    print(json.dumps(robot_loop_costs(float(args[0]) if args else 1.0,
                                      int(args[1]) if len(args) > 1 else 5), indent=1))
