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


# Scenes of through traffic end at exits: an agent leaves the world the step after it reaches
# its goal (world.remove_at_goal), as road users leave a drone clip. Otherwise the first to
# arrive stands on the road for the rest of the run, blocking the goals and paths of the rest.
SINK_SCENES = {"car-crossing-pedestrians", "narrow-street", "intersection", "roundabout",
               "bottleneck", "dense-mix", "dense-200"}


# Free cruising speed of each type: v° = v_max / 2 (autorvo.pref_speed_factor) of assets/types.
def cruise_speeds():
    here = os.path.dirname(os.path.abspath(__file__))
    types = os.path.join(here, "..", "assets", "types")
    out = {}
    for f in os.listdir(types):
        t = json.load(open(os.path.join(types, f)))
        out[t["name"]] = 0.5 * t["v_max"]
    return out


# Every agent must be able to arrive in time: the duration is at least 1.5 x the longest
# straight-line start-to-goal time at the type's cruising speed, rounded up to 10 s (dense-mix's
# outer walkers need 62 s alone, so its former 60 s made 95 % arrivals impossible for any method).
DURATION_SLACK = 1.5


def min_duration(agents):
    speed = cruise_speeds()
    worst = max(math.hypot(a["goal"][0] - a["position"][0], a["goal"][1] - a["position"][1]) /
                speed[a["type"]] for a in agents)
    return int(10 * math.ceil(DURATION_SLACK * worst / 10.0))


def scene(name, agents, duration, bounds=50.0, obstacles=None, method="autorvo", seed=1,
          description=""):
    duration = max(duration, min_duration(agents))
    s = {"schema_version": 1, "name": name, "description": description, "seed": seed,
         "dt": 1.0 / 30.0, "control_interval": 0.1, "duration": duration,
         "bounds": {"min": [-bounds, -bounds], "max": [bounds, bounds]},
         "method": method, "obstacles": [{"polygon": o} for o in (obstacles or [])],
         "agents": agents}
    if name in SINK_SCENES:
        s["params"] = {"world.remove_at_goal": True}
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


# --- Approximate CTMAT footprints for placement (body frame, x forward; matches assets/types) ---
SHAPES = {
    "car": ([(0.10, 0, 0.90), (2.80, 0, 0.90), (3.50, 0.70, 0.20), (3.50, -0.70, 0.20),
             (-0.60, 0.70, 0.20), (-0.60, -0.70, 0.20)], [(0, 1), (1, 2), (1, 3), (0, 4), (0, 5)],
            1.45),
    "tricycle": ([(0.0, 0, 0.60), (0.60, 0, 0.60), (1.90, 0, 0.30)], [(0, 1), (1, 2)], 0.8),
    "bicycle": ([(-0.05, 0, 0.30), (1.10, 0, 0.30)], [(0, 1)], 0.525),
    "pedestrian": ([(0, 0.10, 0.15), (0, -0.10, 0.15)], [(0, 1)], 0.0),
}
SPEED = {"car": 4.0, "tricycle": 3.0, "bicycle": 2.5, "pedestrian": 1.2}
TOL = {"car": 1.5, "tricycle": 1.2, "bicycle": 1.0, "pedestrian": 0.5}


def footprint_discs(typ, pos, heading_deg):
    """Discs densely covering the CTMAT (interpolated along each tuple), world frame."""
    circles, edges, centre_x = SHAPES[typ]
    th = math.radians(heading_deg)
    c, s = math.cos(th), math.sin(th)
    out = []
    for i, j in edges:
        for k in range(7):
            t = k / 6
            x = circles[i][0] + t * (circles[j][0] - circles[i][0]) - centre_x
            y = circles[i][1] + t * (circles[j][1] - circles[i][1])
            r = circles[i][2] + t * (circles[j][2] - circles[i][2])
            out.append((pos[0] + c * x - s * y, pos[1] + s * x + c * y, r))
    return out


def clear_of(discs, placed, margin):
    for (x, y, r) in discs:
        for (u, v, q) in placed:
            if (x - u) ** 2 + (y - v) ** 2 < (r + q + margin) ** 2:
                return False
    return True


def point_in_poly(pt, poly):
    x, y = pt
    inside = False
    n = len(poly)
    for i in range(n):
        x1, y1 = poly[i]
        x2, y2 = poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def seg_dist(p, a, b):
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    L = dx * dx + dy * dy
    t = 0 if L == 0 else max(0, min(1, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def clear_of_obstacles(discs, obstacles, margin):
    for (x, y, r) in discs:
        for poly in obstacles:
            if point_in_poly((x, y), poly):
                return False
            n = len(poly)
            if min(seg_dist((x, y), poly[i], poly[(i + 1) % n]) for i in range(n)) < r + margin:
                return False
    return True


# Free road ahead at the start (m): a vehicle whose nose starts against another body cannot
# escape without reversing, which the paper's car model (and ours) does not allow.
LOOKAHEAD = {"car": 6.0, "tricycle": 4.0, "bicycle": 3.0, "pedestrian": 1.0}


def corridor_discs(typ, pos, heading_deg):
    """The footprint swept straight ahead over LOOKAHEAD[typ] metres."""
    th = math.radians(heading_deg)
    out = []
    n = max(2, int(LOOKAHEAD[typ] / 0.5))
    for k in range(1, n + 1):
        d = LOOKAHEAD[typ] * k / n
        out.extend(footprint_discs(typ, (pos[0] + d * math.cos(th), pos[1] + d * math.sin(th)),
                                   heading_deg))
    return out


class Placer:
    """Rejection sampler: random poses that overlap neither placed agents nor obstacles, with a
    free corridor ahead of every agent that no other agent starts in."""

    def __init__(self, seed, obstacles=(), margin=0.8, goal_sep=0.0):
        self.rnd = random.Random(seed)
        self.goal_sep = goal_sep  # m between goals: an agent parked on its goal blocks a neighbour's
        self.placed = []
        self.corridors = []
        self.obstacles = [o for o in obstacles]
        self.margin = margin
        self.agents = []

    def try_add(self, typ, pos, heading, goal, speed=None):
        for a in self.agents:
            if math.hypot(a["goal"][0] - goal[0], a["goal"][1] - goal[1]) < self.goal_sep:
                return False
        discs = footprint_discs(typ, pos, heading)
        if not clear_of(discs, self.placed, self.margin):
            return False
        if not clear_of_obstacles(discs, self.obstacles, 0.3):
            return False
        ahead = corridor_discs(typ, pos, heading)
        if not clear_of(ahead, self.placed, 0.3) or not clear_of(discs, self.corridors, 0.3):
            return False
        self.placed.extend(discs)
        self.corridors.extend(ahead)
        self.agents.append(agent(len(self.agents), typ, pos, heading, goal,
                                 speed=SPEED[typ] if speed is None else speed, tol=TOL[typ]))
        return True

    def add_random(self, typ, start_fn, goal_fn, tries=400):
        for _ in range(tries):
            pos = start_fn(self.rnd)
            goal = goal_fn(self.rnd, pos)
            heading = math.degrees(math.atan2(goal[1] - pos[1], goal[0] - pos[0]))
            heading += self.rnd.uniform(-10, 10)
            if self.try_add(typ, pos, heading, goal):
                return True
        raise RuntimeError("could not place a %s" % typ)


def rect(cx, cy, w, h, angle_deg=0.0):
    th = math.radians(angle_deg)
    c, s = math.cos(th), math.sin(th)
    pts = []
    for (x, y) in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)):
        pts.append([round(cx + c * x - s * y, 3), round(cy + s * x + c * y, 3)])
    return pts


def traffic(k, cars, tricycles, bicycles, pedestrians, seed):
    """Dense lane-free shared space like the paper's drone scenes: crossing flows in a 40 m
    square, vehicles crossing it in all four directions, pedestrians crossing shorter spans."""
    pl = Placer(seed, goal_sep=5.0)
    half = 20.0

    def side_point(rnd, side, inset):
        a = rnd.uniform(-half + 6, half - 6)
        return [(-half + inset, a), (half - inset, a), (a, -half + inset), (a, half - inset)][side]

    def vehicle_start(rnd):
        side = rnd.randrange(4)
        pl._side = side
        return side_point(rnd, side, rnd.uniform(0, 8))

    def vehicle_goal(rnd, pos):
        # opposite side, or turning to a perpendicular side
        side = pl._side
        choice = rnd.random()
        if choice < 0.6:
            target = {0: 1, 1: 0, 2: 3, 3: 2}[side]
        else:
            target = rnd.choice({0: (2, 3), 1: (2, 3), 2: (0, 1), 3: (0, 1)}[side])
        g = side_point(rnd, target, -8)
        return (g[0], g[1])

    def ped_start(rnd):
        return (rnd.uniform(-12, 12), rnd.choice((-1, 1)) * rnd.uniform(9, 13))

    def ped_goal(rnd, pos):
        return (pos[0] + rnd.uniform(-4, 4), -pos[1])

    order = ["car"] * cars + ["tricycle"] * tricycles + ["bicycle"] * bicycles
    for typ in order:
        pl.add_random(typ, vehicle_start, vehicle_goal)
    for _ in range(pedestrians):
        pl.add_random("pedestrian", ped_start, ped_goal)
    v = cars + tricycles + bicycles
    types = sum(1 for n in (cars, tricycles, bicycles, pedestrians) if n)
    return scene("traffic-%d" % k, pl.agents, duration=60, bounds=40,
                 description="Paper Table 1 composition: %d vehicles, %d pedestrians, %d types; "
                             "dense lane-free crossing flows in a 40 m square." % (v, pedestrians, types))


def narrow_street():
    obstacles = []
    for i in range(6):
        obstacles.append(rect(-25 + 10 * i, 5.2, 4.6, 1.9))      # parked cars, north kerb
        obstacles.append(rect(-20 + 10 * i, -5.2, 4.6, 1.9))     # south kerb
    obstacles.append(rect(0, 7.5, 70, 1.0))                        # building lines
    obstacles.append(rect(0, -7.5, 70, 1.0))
    pl = Placer(11, [[tuple(p) for p in o] for o in obstacles])
    # Goals at least 5 m apart: an agent holding its goal must not sit on another's.
    flows = [("car", (-30, 1.8), 0, (30, 1.8)), ("car", (30, -1.8), 180, (-30, -1.8)),
             ("bicycle", (-24, -2.5), 0, (36, -2.5)), ("car", (-42, 1.8), 0, (42, 1.8)),
             ("bicycle", (24, 2.5), 180, (-36, 2.5)), ("tricycle", (40, -1.8), 180, (-42, -1.8)),
             ("pedestrian", (-5, 3.6), -90, (-5, -3.6)), ("pedestrian", (6, -3.6), 90, (6, 3.6)),
             ("pedestrian", (-14, -3.8), 0, (14, -3.8)), ("car", (44, 1.5), 180, (-24, 0))]
    for typ, pos, h, goal in flows:
        assert pl.try_add(typ, pos, h, goal), (typ, pos)
    return scene("narrow-street", pl.agents, duration=60, bounds=50, obstacles=obstacles,
                 description="A 10 m street between building lines with parked cars on both kerbs; "
                             "two-way traffic, cyclists and crossing pedestrians.")


def intersection():
    w = 7.0  # half width of each road
    blocks = []
    # The blocks reach the world's edge (70 m): otherwise a route round a block's outer corner
    # is open ground and shorter than the junction for every turning agent.
    for sx in (-1, 1):
        for sy in (-1, 1):
            cx, cy = sx * (w + 70) / 2, sy * (w + 70) / 2
            blocks.append(rect(cx, cy, 70 - w, 70 - w))
    pl = Placer(13, [[tuple(p) for p in o] for o in blocks], goal_sep=5.0)
    arms = [((-40, 0), 0), ((40, 0), 180), ((0, -40), 90), ((0, 40), -90)]
    rnd = random.Random(5)
    types = ["car", "car", "bicycle", "tricycle", "car", "pedestrian"]
    k = 0
    for rep in range(3):
        for ai, (start, h) in enumerate(arms):
            typ = types[(k + rep) % len(types)]
            k += 1
            th = math.radians(h)
            back = 11.0 * rep  # a car plus its free road ahead
            lateral = rnd.uniform(-4, 4) if typ != "pedestrian" else rnd.choice((-5.5, 5.5))
            pos = (start[0] - math.cos(th) * back - math.sin(th) * lateral,
                   start[1] - math.sin(th) * back + math.cos(th) * lateral)
            target_arm = rnd.choice([a for a in range(4) if a != ai])
            tx, ty = arms[target_arm][0]
            heading = h
            # Goals spread along and across the exit arm, 5 m apart (pl.goal_sep).
            for _ in range(200):
                depth = 1.0 + rnd.uniform(-0.15, 0.4)
                goal = (tx * depth + (rnd.uniform(-4, 4) if tx == 0 else 0),
                        ty * depth + (rnd.uniform(-4, 4) if ty == 0 else 0))
                if typ == "pedestrian":
                    goal = (pos[0] + math.cos(th) * rnd.uniform(26, 34),
                            pos[1] + math.sin(th) * rnd.uniform(26, 34))
                if pl.try_add(typ, pos, heading, goal):
                    break
            else:
                raise AssertionError((typ, pos))
    return scene("intersection", pl.agents, duration=60, bounds=70, obstacles=blocks,
                 description="An unsignalised four-way intersection of 14 m wide roads between "
                             "building blocks; mixed traffic from every arm to every other arm.")


def roundabout():
    island = [[round(6 * math.cos(2 * math.pi * i / 12), 3), round(6 * math.sin(2 * math.pi * i / 12), 3)]
              for i in range(12)]
    pl = Placer(17, [[tuple(p) for p in island]], goal_sep=5.0)
    rnd = random.Random(9)
    arms = [0, 90, 180, 270]
    types = ["car", "bicycle", "car", "tricycle", "pedestrian", "car"]
    k = 0
    for rep in range(3):
        for ai, ang in enumerate(arms):
            typ = types[(k + rep) % len(types)]
            k += 1
            th = math.radians(ang)
            r0 = 22 + 11 * rep  # a car plus its free road ahead
            lateral = rnd.uniform(-3, 3)
            pos = (r0 * math.cos(th) - lateral * math.sin(th), r0 * math.sin(th) + lateral * math.cos(th))
            tgt = math.radians(arms[(ai + rnd.choice((1, 2, 3))) % 4])
            heading = math.degrees(th + math.pi)
            # Goals spread along and across the exit arm, 5 m apart (pl.goal_sep).
            for _ in range(200):
                rg, lg = rnd.uniform(26, 40), rnd.uniform(-4, 4)
                goal = (rg * math.cos(tgt) - lg * math.sin(tgt), rg * math.sin(tgt) + lg * math.cos(tgt))
                if pl.try_add(typ, pos, heading, goal):
                    break
            else:
                raise AssertionError((typ, pos))
    return scene("roundabout", pl.agents, duration=80, bounds=60, obstacles=[island],
                 description="A shared-space roundabout: a 12 m island, four arms, every agent "
                             "leaving by another arm.")


def bottleneck():
    walls = [rect(0, 13, 1.0, 20), rect(0, -13, 1.0, 20)]  # 6 m gap at the origin
    pl = Placer(19, [[tuple(p) for p in o] for o in walls], goal_sep=3.0)
    rnd = random.Random(3)
    types = ["pedestrian", "bicycle", "pedestrian", "car", "pedestrian", "tricycle"]
    k = 0
    while len(pl.agents) < 18:
        typ = types[k % len(types)]
        k += 1
        for _ in range(200):
            pos = (rnd.uniform(-28, -6), rnd.uniform(-10, 10))
            goal = (rnd.uniform(12, 28), rnd.uniform(-9, 9))
            h = math.degrees(math.atan2(goal[1] - pos[1], goal[0] - pos[0]))
            if pl.try_add(typ, pos, h, goal):
                break
    return scene("bottleneck", pl.agents, duration=90, bounds=35, obstacles=walls,
                 description="A wall with a 6 m gap; a mixed group squeezes through it.")


def dense_200():
    pl = Placer(23, goal_sep=3.0)
    rnd = pl.rnd
    types = ["car", "tricycle", "bicycle", "pedestrian"]
    half = 45.0
    k = 0
    while len(pl.agents) < 200:
        typ = types[k % 4]
        k += 1
        side = rnd.randrange(4)
        a = rnd.uniform(-half + 5, half - 5)
        inset = rnd.uniform(0, 18)
        pos = [(-half + inset, a), (half - inset, a), (a, -half + inset), (a, half - inset)][side]
        tgt = {0: 1, 1: 0, 2: 3, 3: 2}[side]
        b = rnd.uniform(-half + 5, half - 5)
        goal = [(-half - 2, b), (half + 2, b), (b, -half - 2), (b, half + 2)][tgt]
        if typ == "pedestrian":
            goal = (pos[0] + (goal[0] - pos[0]) * 0.35, pos[1] + (goal[1] - pos[1]) * 0.35)
        h = math.degrees(math.atan2(goal[1] - pos[1], goal[0] - pos[0]))
        pl.try_add(typ, pos, h, goal)
    return scene("dense-200", pl.agents, duration=90, bounds=60,
                 description="200 agents of all four types crossing a 90 m square from all sides.")


def main():
    os.makedirs("scenes", exist_ok=True)
    write("scenes/head-on.json", head_on())
    write("scenes/car-crossing-pedestrians.json", car_meets_pedestrians())
    write("scenes/dense-mix.json", dense_mix())
    # The paper's Table 1 compositions (vehicles / pedestrians / types).
    comps = [(1, 10, 3, 3, 5), (2, 7, 2, 3, 2), (3, 5, 0, 3, 2), (4, 6, 2, 2, 1), (5, 9, 3, 3, 1),
             (6, 5, 0, 3, 2)]
    for k, cars, tri, bic, ped in comps:
        write("scenes/traffic-%d.json" % k, traffic(k, cars, tri, bic, ped, seed=100 + k))
    write("scenes/narrow-street.json", narrow_street())
    write("scenes/intersection.json", intersection())
    write("scenes/roundabout.json", roundabout())
    write("scenes/bottleneck.json", bottleneck())
    write("scenes/dense-200.json", dense_200())


if __name__ == "__main__":
    main()
