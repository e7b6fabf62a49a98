#!/usr/bin/env python3
"""Generates the committed scenes in scenes/ (deterministic; run from the repo root).

Scenes are data: this script only exists so their layouts are reproducible and documented.
Positions are footprint centres (m); headings in degrees.
"""
import json
import math
import os
import random

TYPES = ["car", "tricycle", "bicycle", "pedestrian"]


def agent(i, typ, pos, heading_deg, goal, speed=0.0, tol=None):
    a = {"id": i, "type": typ, "position": [round(pos[0], 3), round(pos[1], 3)],
         "heading_deg": round(heading_deg, 3), "speed": speed,
         "goal": [round(goal[0], 3), round(goal[1], 3)]}
    if tol is not None:
        a["goal_tolerance"] = tol
    return a


def scene(name, agents, duration, bounds=50.0, obstacles=None, method="autorvo", seed=1,
          description=""):
    s = {"schema_version": 1, "name": name, "description": description, "seed": seed,
         "dt": 1.0 / 30.0, "control_interval": 0.1, "duration": duration,
         "bounds": {"min": [-bounds, -bounds], "max": [bounds, bounds]},
         "method": method, "obstacles": obstacles or [], "agents": agents}
    return s


def write(path, s):
    with open(path, "w") as f:
        json.dump(s, f, indent=1)
        f.write("\n")


def head_on():
    return scene("head-on", [
        agent(0, "car", (-20, 0), 0, (20, 0), speed=5.0, tol=1.5),
        agent(1, "car", (20, 0), 180, (-20, 0), speed=5.0, tol=1.5),
    ], duration=20, description="Two cars driving head-on along the same line; goals swapped.")


def car_meets_pedestrians():
    agents = [agent(0, "car", (-25, 0), 0, (25, 0), speed=5.0, tol=1.5)]
    k = 1
    for row in range(2):
        for col in range(3):
            x = -1.5 + 1.5 * col
            y = 8 + 1.2 * row
            agents.append(agent(k, "pedestrian", (x, y), -90, (x, -10 - 1.2 * row), speed=1.2,
                                tol=0.5))
            k += 1
    return scene("car-crossing-pedestrians", agents, duration=30,
                 description="A car meets a group of six pedestrians crossing its path.")


def dense_mix():
    rnd = random.Random(7)
    agents = []
    k = 0
    offsets = [-12.5 + 5 * j for j in range(6)]
    # (start direction heading, position function)
    sides = [
        (0, lambda along, depth: (-30 - depth, along), lambda along, depth: (34 + depth, along)),
        (180, lambda along, depth: (30 + depth, -along), lambda along, depth: (-34 - depth, -along)),
        (90, lambda along, depth: (-along, -30 - depth), lambda along, depth: (-along, 34 + depth)),
        (-90, lambda along, depth: (along, 30 + depth), lambda along, depth: (along, -34 - depth)),
    ]
    for heading, start, goal in sides:
        for row, depth in enumerate((0.0, 7.0)):
            for j, along in enumerate(offsets):
                typ = TYPES[(k + row) % 4]
                jitter = rnd.uniform(-0.6, 0.6)
                speed = {"car": 4.0, "tricycle": 3.0, "bicycle": 2.5, "pedestrian": 1.2}[typ]
                tol = 0.5 if typ == "pedestrian" else 1.5
                agents.append(agent(k, typ, start(along + jitter, depth), heading,
                                    goal(along + jitter, depth), speed=speed, tol=tol))
                k += 1
    return scene("dense-mix", agents, duration=60,
                 description="48 cars, tricycles, bicycles and pedestrians crossing a 60 m square "
                             "from all four sides at once, lane-free.")


def main():
    os.makedirs("scenes", exist_ok=True)
    write("scenes/head-on.json", head_on())
    write("scenes/car-crossing-pedestrians.json", car_meets_pedestrians())
    write("scenes/dense-mix.json", dense_mix())


if __name__ == "__main__":
    main()
