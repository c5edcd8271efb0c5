"""Plan the seed paper's problem (section 4.2, order 3) and print what the planner says of the path.

    python examples/python/01_plan_seed_problem.py

A short GA (30 individuals, 40 generations) so that it runs in seconds; the seed run of the tests
uses ``GAConfig()``'s defaults. The status is the planner's answer: only an "executable" path may
be run by a controller, and the reason says why a path is not.
"""

import bezga

robot = bezga.Robot.preset("paper-limited")
scenario = bezga.Scenario()  # the seed's A (-0.1, 0.2, 0.7) -> B (0.3, -0.1, 0.4), R = I, 1000 points
ga = bezga.GAConfig(population=30, generations=40, seed=0)

result = bezga.Planner(robot, scenario, ga).plan(3)

print(f"status: {result.status}")
print(f"reason: {result.reason}")
for warning in result.warnings:
    print(f"warning: {warning}")
print(f"fitness {result.best_fitness:g} at generation {result.best_generation} of {result.generations_run}")
print(f"{result.total_available} of {4 * len(result.path)} configurations available, {result.gaps} points with none")
print("control points P1, P2:", [tuple(round(float(x), 4) for x in p) for p in result.control_points[1:-1]])
