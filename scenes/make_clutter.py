#!/usr/bin/env python3
"""Writes N random clutter scene descriptions (format: core/synth/scene_parser.cpp) to OUT: a bare
table top with 3-8 boxes and cylinders of random sizes, colours and textures, 70 % of them placed
against one already standing, a quarter of the boxes carrying a smaller box, seen from 28-60 deg
elevation at 0.75-1.25 m. A third domain for dense touching objects, which neither mOSD learn nor
the scene library holds many of: `make clutter-eval` renders and scores it. Nothing is fitted on
it. Deterministic: scene k uses random.Random(SEED + k).

usage: make_clutter.py OUT [N=60] [SEED=5000]"""
import json, math, os, random, sys

T = 0.75  # table height (m)


def colour(r):
    return [r.randint(10, 245) for _ in range(3)]


def material(r):
    t = r.random()
    if t < 0.35:
        return {"texture": "noise", "color": colour(r), "amplitude": r.choice([3, 6, 10]), "scale": 0.02}
    if t < 0.8:
        k = r.randint(2, 5)
        return {"texture": "patches", "scale": r.uniform(0.015, 0.05), "seed": r.randint(1, 10000),
                "colors": [colour(r) for _ in range(k)]}
    return colour(r)


def scene(k, seed0):
    r = random.Random(seed0 + k)
    objs, placed = [], []  # placed: (x, y, footprint radius)
    count = r.randint(3, 8)
    for _ in range(400):
        if len(objs) >= count:
            break
        if r.random() < 0.55:
            sx, sy, sz = r.uniform(0.04, 0.22), r.uniform(0.03, 0.16), r.uniform(0.03, 0.25)
            kind, rad = ("box", sx, sy, sz), 0.5 * math.hypot(sx, sy)
        else:
            rc, h = r.uniform(0.025, 0.07), r.uniform(0.05, 0.25)
            kind, rad = ("cyl", rc, h), rc
        if placed and r.random() < 0.7:  # against (or nearly against) one already standing
            px, py, pr = r.choice(placed)
            a = r.uniform(0, 2 * math.pi)
            d = pr + rad + r.uniform(-0.01, 0.004)
            if kind[0] == "box":  # boxes: footprint circles overlap, corners may touch
                d = 0.8 * (pr + rad) + r.uniform(-0.005, 0.005)
            x, y = px + d * math.cos(a), py + d * math.sin(a)
        else:
            x, y = r.uniform(-0.35, 0.35), r.uniform(-0.2, 0.25)
        if abs(x) > 0.45 or y < -0.28 or y > 0.38:
            continue
        if any(math.hypot(x - qx, y - qy) < 0.85 * (rad + qr) for qx, qy, qr in placed):
            continue
        yaw = r.uniform(-40, 40)
        if kind[0] == "box":
            prim = {"type": "box", "position": [0, 0, kind[3] / 2],
                    "size": [round(kind[1], 3), round(kind[2], 3), round(kind[3], 3)], "material": material(r)}
            if r.random() < 0.4:
                prim["faces"] = {"top": material(r)}
            height = kind[3]
        else:
            prim = {"type": "cylinder", "position": [0, 0, kind[2] / 2], "radius": round(kind[1], 3),
                    "height": round(kind[2], 3), "material": material(r)}
            height = kind[2]
        objs.append({"name": "OBJ%d" % len(objs), "pose": {"position": [round(x, 4), round(y, 4), T], "yaw_deg": round(yaw, 1)},
                     "primitives": [prim], "in_annotation": False})
        placed.append((x, y, rad))
        if kind[0] == "box" and r.random() < 0.25 and len(objs) < count:  # a smaller box on top
            tx, ty = r.uniform(0.6, 1.0) * kind[1], r.uniform(0.6, 1.0) * kind[2]
            tz = r.uniform(0.03, 0.12)
            top_yaw = round(yaw + r.uniform(-15, 15), 1)
            objs.append({"name": "OBJ%d" % len(objs),
                         "pose": {"position": [round(x, 4), round(y, 4), round(T + height, 4)], "yaw_deg": top_yaw},
                         "primitives": [{"type": "box", "position": [0, 0, tz / 2],
                                         "size": [round(tx, 3), round(ty, 3), round(tz, 3)], "material": material(r)}],
                         "in_annotation": False})
    table = r.choice([{"texture": "wood", "colors": [[176, 126, 76], [169, 120, 72]], "period": 0.013, "scale": 0.06, "amplitude": 0},
                      {"texture": "noise", "color": [226, 224, 218], "amplitude": 4, "scale": 0.2},
                      {"texture": "noise", "color": colour(r), "amplitude": 6, "scale": 0.1}])
    furniture = [
        {"name": "floor", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
         "material": {"texture": "checker", "colors": [[150, 148, 142], [128, 126, 120]], "period": 0.3}},
        {"name": "wall", "type": "plane", "point": [0, 1.8, 0], "normal": [0, -1, 0],
         "material": {"texture": "noise", "color": [222, 216, 200], "amplitude": 5, "scale": 0.25}},
        {"name": "table top", "type": "box", "position": [0, 0.05, T - 0.015], "size": [1.2, 0.8, 0.03], "material": table}]
    camera = {"target": [r.uniform(-0.05, 0.05), r.uniform(0.0, 0.08), T + 0.05], "elevation_deg": r.uniform(28, 60),
              "distance": r.uniform(0.75, 1.25), "azimuth_deg": r.uniform(-25, 25), "up": [0, 0, 1]}
    return {"comment": "random clutter (scenes/make_clutter.py)", "name": "clutter-%d" % k, "group": "clutter",
            "seed": seed0 + k, "camera": camera, "furniture": furniture, "objects": objs}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    seed0 = int(sys.argv[3]) if len(sys.argv) > 3 else 5000
    os.makedirs(out, exist_ok=True)
    for k in range(n):
        with open(os.path.join(out, "clutter-%d.json" % k), "w") as f:
            json.dump(scene(k, seed0), f, indent=1)


if __name__ == "__main__":
    main()
