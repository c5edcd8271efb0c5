"""Plan an executable path past a box, time it, and write what a controller and a viewer need: the
MCAP log (open it in Foxglove, or ``bezga show run.mcap``) and the trajectory as CSV.

    python examples/python/03_write_log_and_trajectory.py

Files go to the current folder. Only a path whose status is "executable" gets a trajectory.
"""

import bezga
from bezga.io.log import write_log

robot = bezga.Robot.preset("paper-limited")
box = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
scenario = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), obstacles=(box,))
ga = bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")

result = bezga.Planner(robot, scenario, ga).plan(3)
print(f"status: {result.status}: {result.reason}")
if result.status != "executable":
    raise SystemExit("no trajectory: the path is not executable")

trajectory = result.trajectory(robot, scenario=scenario, rate=100)
print(f"trajectory: {trajectory.duration:.3f} s, {len(trajectory.t)} samples at {trajectory.rate:g} Hz")

log = write_log("run.mcap", result, robot=robot, scenario=scenario, ga=ga, trajectory=trajectory)
csv = trajectory.write_csv("run-trajectory.csv")
print(f"wrote {log} and {csv}")

# Reading back gives the same result and trajectory, bit for bit.
assert bezga.read_trajectory(log) == trajectory
print(f"read back: status {bezga.read_log(log).status}, trajectory equal")
