#!/usr/bin/env python3
"""Writes the scene library scenes/<group>/<scene>.json: the thesis' ten scene groups (36 scenes),
objects referenced by model name (resources/objects). Format: core/synth/scene_parser.cpp.
The annotation is left out on purpose: the parser computes it left to right from the sensor."""
import json, os

HERE = os.path.dirname(os.path.abspath(__file__))
WOOD = {"texture": "wood", "colors": [[176, 126, 76], [169, 120, 72]], "period": 0.013, "scale": 0.06, "amplitude": 0}
DARK_WOOD = {"texture": "wood", "colors": [[112, 74, 44], [100, 66, 40]], "period": 0.011, "scale": 0.05, "amplitude": 0}
WHITE = {"texture": "noise", "color": [226, 224, 218], "amplitude": 4, "scale": 0.2}
FLOOR = {"texture": "checker", "colors": [[150, 148, 142], [128, 126, 120]], "period": 0.3}
WALL = {"texture": "noise", "color": [222, 216, 200], "amplitude": 5, "scale": 0.25}
CARPET = {"texture": "noise", "color": [96, 84, 72], "amplitude": 14, "scale": 0.01}
RED = {"texture": "noise", "color": [168, 28, 34], "amplitude": 8, "scale": 0.02}
CARDBOARD = {"texture": "noise", "color": [186, 150, 104], "amplitude": 8, "scale": 0.03}

def box(name, pos, size, mat, **kw):
    d = {"name": name, "type": "box", "position": pos, "size": size, "material": mat}; d.update(kw); return d

def plane(name, point, normal, mat):
    return {"name": name, "type": "plane", "point": point, "normal": normal, "material": mat}

def room(wall_y=1.8):
    return [plane("floor", [0, 0, 0], [0, 0, 1], FLOOR), plane("wall", [0, wall_y, 0], [0, -1, 0], WALL)]

def table(top=0.75, size=(1.2, 0.8), y=0.05, mat=WOOD):
    sx, sy = size
    f = [box("table top", [0, y, top - 0.015], [sx, sy, 0.03], mat)]
    for lx in (-sx / 2 + 0.05, sx / 2 - 0.05):
        for ly in (y - sy / 2 + 0.05, y + sy / 2 - 0.05):
            f.append(box("leg", [lx, ly, (top - 0.03) / 2], [0.05, 0.05, top - 0.03], [118, 80, 46]))
    return f

def obj(model, x, y, z, yaw=0, annotate=None, rot=None):
    o = {"model": model, "position": [round(x, 4), round(y, 4), round(z, 4)]}
    if rot is not None: o["rotation_deg"] = rot
    elif yaw: o["yaw_deg"] = yaw
    known = model in ("PRINGLES", "PFANNER", "KAFFEEKANNE", "KAFFEEMASCHINE", "CHOCLAIT-CHIPS")
    if not known or annotate is False: o["in_annotation"] = False
    return o

def cam(target, elev, dist, az=0):
    return {"target": target, "elevation_deg": elev, "distance": dist, "azimuth_deg": az, "up": [0, 0, 1]}

scenes = {}
def add(group, name, comment, camera, furniture, objects, seed):
    scenes[(group, name)] = {"comment": comment, "name": name, "group": group, "seed": seed, "camera": camera,
                             "furniture": furniture, "objects": objects}

# tabletop: kitchen table, sensor 35 deg above horizontal, about 1 m.
T = 0.75
arr = [
    [("PRINGLES", -0.2, 0.0, 0), ("PFANNER", 0.0, 0.02, 8), ("KAFFEEKANNE", 0.21, 0.0, 0)],
    [("KAFFEEMASCHINE", -0.22, 0.08, -10), ("CHOCLAIT-CHIPS", 0.05, -0.05, 20), ("PRINGLES", 0.27, 0.05, 0)],
    [("PFANNER", -0.28, 0.0, -15), ("KAFFEEKANNE", -0.06, 0.06, 30), ("CHOCLAIT-CHIPS", 0.14, -0.08, -5), ("PRINGLES", 0.32, 0.08, 0)],
    [("CHOCLAIT-CHIPS", -0.3, -0.05, 10), ("PRINGLES", -0.1, 0.05, 0), ("KAFFEEMASCHINE", 0.12, 0.12, 5), ("PFANNER", 0.34, -0.02, 25)],
]
for i, a in enumerate(arr):
    add("tabletop", f"tabletop-{i+1}", "kitchen table, sensor at 35 deg elevation, about 1 m from the table centre",
        cam([0, 0.02, T + 0.03], 35, 1.0), room() + table(T), [obj(m, x, y, T, yaw) for m, x, y, yaw in a], 100 + i)

# sideboard: 25 deg; a hutch on the sideboard gives a second, higher shelf that is visible.
S = 0.90
def sideboard():
    f = room(1.2)
    f.append(box("sideboard", [0, 0.1, S / 2], [1.4, 0.5, S], DARK_WOOD, faces={"top": WOOD}))
    f.append(box("hutch back", [0, 0.33, S + 0.3], [1.4, 0.04, 0.6], DARK_WOOD))
    f.append(box("hutch side", [-0.68, 0.25, S + 0.3], [0.04, 0.2, 0.6], DARK_WOOD))
    f.append(box("hutch side", [0.68, 0.25, S + 0.3], [0.04, 0.2, 0.6], DARK_WOOD))
    f.append(box("top shelf", [0, 0.25, S + 0.34], [1.32, 0.2, 0.025], WOOD))
    return f
arr = [
    [("PRINGLES", -0.22, -0.02, 0), ("KAFFEEKANNE", 0.0, 0.0, 20), ("PFANNER", 0.22, -0.03, -10)],
    [("KAFFEEMASCHINE", -0.25, 0.02, 0), ("PRINGLES", 0.0, -0.05, 0), ("CHOCLAIT-CHIPS", 0.24, -0.04, 15)],
    [("CHOCLAIT-CHIPS", -0.32, -0.04, -10), ("PFANNER", -0.1, 0.0, 5), ("KAFFEEKANNE", 0.1, -0.02, 0), ("PRINGLES", 0.3, 0.0, 0)],
]
for i, a in enumerate(arr):
    add("sideboard", f"sideboard-{i+1}", "top of a sideboard with a hutch: stacked surfaces, the hutch's shelf visible; sensor at 25 deg",
        cam([0, 0.0, S + 0.1], 25, 1.1), sideboard(), [obj(m, x, y, S, yaw) for m, x, y, yaw in a], 200 + i)

# drawer: an open drawer below a counter; its front panel hides the bottom of the objects.
D = 0.45
def drawer():
    f = room(1.0)
    f.append(box("cabinet", [0, 0.55, 0.45], [0.9, 0.6, 0.9], WHITE))
    f.append(box("drawer bottom", [0, 0.0, D - 0.01], [0.7, 0.5, 0.02], [214, 206, 190]))
    f.append(box("drawer side", [-0.345, 0.0, D + 0.07], [0.015, 0.5, 0.14], [214, 206, 190]))
    f.append(box("drawer side", [0.345, 0.0, D + 0.07], [0.015, 0.5, 0.14], [214, 206, 190]))
    f.append(box("drawer front", [0, -0.26, D + 0.08], [0.78, 0.02, 0.2], WHITE))
    f.append(box("handle", [0, -0.285, D + 0.12], [0.2, 0.02, 0.02], [170, 172, 176]))
    return f
arr = [
    [("PRINGLES", -0.18, 0.0, 0, [90, 0, 0]), ("CHOCLAIT-CHIPS", 0.05, 0.02, 10, None), ("PFANNER", 0.23, 0.05, -20, None)],
    [("CHOCLAIT-CHIPS", -0.2, 0.04, -20, None), ("PFANNER", 0.0, 0.1, 0, [90, 0, 0]), ("PRINGLES", 0.22, 0.06, 0, None)],
    [("PFANNER", -0.22, 0.06, 0, None), ("PRINGLES", -0.03, -0.03, 0, [90, 0, 15]), ("CHOCLAIT-CHIPS", 0.19, 0.04, 5, None)],
]
def drawer_obj(m, x, y, yaw, rot):
    z = D
    if rot is not None and m == "PRINGLES":  # can lying on its side: base at y - 0.115, radius up
        z = D + 0.0375; return {"model": m, "position": [x, y + 0.115, z], "rotation_deg": rot}
    if rot is not None and m == "PFANNER":  # carton lying on its back
        return {"model": m, "position": [x, y, D + 0.03], "rotation_deg": rot}
    return obj(m, x, y, z, yaw)
for i, a in enumerate(arr):
    add("drawer", f"drawer-{i+1}", "objects inside an open drawer, sensor looking down at 50 deg; the front panel occludes the objects' bottoms",
        cam([0, 0.0, D + 0.05], 50, 0.95), drawer(), [drawer_obj(m, x, y, yaw, rot) for m, x, y, yaw, rot in a], 300 + i)

# shelf: a bookshelf board at 1.0 m with the next board above; sensor nearly level.
H = 1.0
def shelf():
    f = room(0.5)
    f.append(box("shelf back", [0, 0.33, 1.0], [1.0, 0.02, 2.0], DARK_WOOD))
    for z in (0.4, H, H + 0.42, 1.85):
        f.append(box("shelf board", [0, 0.18, z - 0.0125], [0.96, 0.3, 0.025], WOOD))
    f.append(box("shelf side", [-0.49, 0.18, 1.0], [0.02, 0.32, 2.0], DARK_WOOD))
    f.append(box("shelf side", [0.49, 0.18, 1.0], [0.02, 0.32, 2.0], DARK_WOOD))
    return f
arr = [
    [("PFANNER", -0.25, 0.15, 0), ("PRINGLES", 0.0, 0.14, 0), ("KAFFEEKANNE", 0.25, 0.16, 10)],
    [("KAFFEEMASCHINE", -0.22, 0.18, 0), ("PRINGLES", 0.05, 0.12, 0), ("PFANNER", 0.28, 0.15, -10)],
    [("CHOCLAIT-CHIPS", -0.26, 0.12, 0), ("KAFFEEKANNE", -0.02, 0.18, -20), ("PRINGLES", 0.25, 0.14, 0)],
    [("PRINGLES", -0.32, 0.14, 0), ("PFANNER", -0.11, 0.16, 15), ("CHOCLAIT-CHIPS", 0.1, 0.12, -10), ("KAFFEEKANNE", 0.31, 0.17, 0)],
]
for i, a in enumerate(arr):
    add("shelf", f"shelf-{i+1}", "a bookshelf board at 1 m with the next board 42 cm above; sensor at 15 deg elevation",
        cam([0, 0.15, H + 0.12], 15, 1.1), shelf(), [obj(m, x, y, H, yaw) for m, x, y, yaw in a], 400 + i)

# couch: a red couch whose seat is a row of cushion bumps (sphere caps): no planar support.
C = 0.42
BUMPS = [(x, y) for x in (-0.42, -0.14, 0.14, 0.42) for y in (-0.08, 0.16)]
def couch():
    f = room(1.2)
    f.append(box("couch base", [0, 0.0, C / 2], [1.3, 0.7, C], RED))
    for x, y in BUMPS:
        f.append({"name": "seat cushion", "type": "sphere", "position": [x, y, C + 0.05 - 0.3], "radius": 0.3, "material": RED})
    f.append(box("couch back", [0, 0.45, 0.45], [1.5, 0.2, 0.9], RED))
    f.append(box("arm rest", [-0.72, 0.0, 0.3], [0.16, 0.7, 0.6], RED))
    f.append(box("arm rest", [0.72, 0.0, 0.3], [0.16, 0.7, 0.6], RED))
    return f
def seat_z(x, y):
    best = C
    for bx, by in BUMPS:
        d2 = (x - bx) ** 2 + (y - by) ** 2
        if d2 < 0.09: best = max(best, C + 0.05 - 0.3 + (0.09 - d2) ** 0.5)
    return best - 0.004  # base sinks a little into the cushion
arr = [
    [("PRINGLES", -0.3, -0.05, 0, [6, -4, 0]), ("CHOCLAIT-CHIPS", 0.0, -0.1, 10, [3, 0, 10]), ("PFANNER", 0.3, 0.0, -10, [-5, 5, -10])],
    [("PFANNER", -0.36, -0.02, 20, [4, 6, 20]), ("KAFFEEKANNE", -0.05, 0.0, 0, [-3, -5, 0]), ("PRINGLES", 0.25, -0.1, 0, [5, 3, 0])],
    [("CHOCLAIT-CHIPS", -0.35, -0.1, -15, [2, 4, -15]), ("PRINGLES", -0.1, 0.05, 0, [-6, 2, 0]), ("PFANNER", 0.14, -0.05, 5, [4, -3, 5]), ("KAFFEEKANNE", 0.4, 0.02, 0, [0, 6, 0])],
]
for i, a in enumerate(arr):
    add("couch", f"couch-{i+1}", "objects on the warped seat of a red couch (cushion bumps, no planar support); sensor at 35 deg",
        cam([0, 0.0, C + 0.1], 35, 1.1), couch(), [{"model": m, "position": [x, y, round(seat_z(x, y), 4)], "rotation_deg": r} for m, x, y, yaw, r in a], 500 + i)

# desk: keyboards and a mouse (unknown) occlude the desk surface.
K = 0.74
def desk():
    return room(0.6) + table(K, (1.4, 0.7), 0.1, [190, 190, 184]) + [box("monitor", [0, 0.35, K + 0.25], [0.55, 0.04, 0.34], [24, 24, 26])]
arr = [
    [("KEYBOARD", 0.0, -0.12, 0), ("MOUSE", 0.3, -0.12, 5), ("PRINGLES", -0.32, 0.05, 0), ("PFANNER", 0.05, 0.12, 10), ("KAFFEEKANNE", 0.42, 0.1, 0)],
    [("KEYBOARD", -0.1, -0.1, 5), ("KEYBOARD", 0.35, 0.08, -30), ("MOUSE", 0.2, -0.15, 0), ("CHOCLAIT-CHIPS", -0.4, 0.08, 10), ("PFANNER", -0.19, 0.15, 5), ("PRINGLES", 0.0, 0.12, 0)],
    [("KEYBOARD", 0.05, -0.14, -3), ("MOUSE", -0.28, -0.12, 10), ("KAFFEEMASCHINE", -0.42, 0.12, 15), ("PFANNER", 0.35, 0.05, 0), ("PRINGLES", 0.15, 0.14, 0)],
    [("KEYBOARD", -0.05, -0.06, 10), ("MOUSE", 0.28, -0.1, -10), ("BOOK", 0.45, -0.05, 20), ("KAFFEEKANNE", -0.42, 0.06, 0), ("CHOCLAIT-CHIPS", 0.1, 0.14, -10), ("PRINGLES", 0.3, 0.16, 0)],
]
for i, a in enumerate(arr):
    add("desk", f"desk-{i+1}", "office desk with keyboards and a mouse (unknown, not annotated) occluding the surface; sensor at 40 deg",
        cam([0, 0.02, K + 0.03], 40, 1.05), desk(), [obj(m, x, y, K, yaw) for m, x, y, yaw in a], 600 + i)

# stairs: objects on different steps (17 cm rise, 28 cm tread).
def stairs():
    f = [plane("floor", [0, 0, 0], [0, 0, 1], FLOOR), plane("wall", [0, 1.6, 0], [0, -1, 0], WALL)]
    for s in range(5):
        f.append(box("step", [0, 0.14 + 0.28 * s, 0.085 * (s + 1)], [1.0, 0.28, 0.17 * (s + 1)], CARPET))
    f.append(box("stair wall", [-0.52, 0.8, 0.6], [0.04, 1.6, 1.2], WALL))
    return f
def step(y): s = int(y // 0.28); return 0.17 * (s + 1)
arr = [
    [("PRINGLES", -0.25, 0.14, 0), ("PFANNER", 0.0, 0.42, 0), ("KAFFEEKANNE", 0.25, 0.70, 0)],
    [("CHOCLAIT-CHIPS", -0.25, 0.70, 10), ("PRINGLES", 0.0, 0.14, 0), ("PFANNER", 0.25, 0.42, -15)],
    [("KAFFEEKANNE", -0.3, 0.42, 0), ("PRINGLES", -0.08, 0.70, 0), ("CHOCLAIT-CHIPS", 0.14, 0.14, 0), ("PFANNER", 0.32, 0.42, 20)],
]
for i, a in enumerate(arr):
    add("stairs", f"stairs-{i+1}", "objects on the steps of a carpeted staircase; sensor at 35 deg",
        cam([0, 0.4, 0.35], 35, 1.3), stairs(), [obj(m, x, y, step(y), yaw) for m, x, y, yaw in a], 700 + i)

# floor: cluttered floor with unknown distractors.
arr = [
    [("PRINGLES", -0.3, 0.0, 0), ("BOOKS", -0.05, 0.2, 20), ("PFANNER", 0.1, -0.05, 10), ("BOWL", 0.35, 0.15, 0), ("KAFFEEKANNE", 0.4, -0.1, 0)],
    [("MUG", -0.4, 0.1, 0), ("CHOCLAIT-CHIPS", -0.2, -0.05, 30), ("BOOK", 0.05, 0.25, -10), ("PRINGLES", 0.1, -0.1, 0), ("KAFFEEMASCHINE", 0.38, 0.1, -20)],
    [("PFANNER", -0.35, -0.05, -20), ("BOWL", -0.15, 0.2, 0), ("KAFFEEKANNE", 0.0, -0.08, 40), ("BOOKS", 0.22, 0.25, 5), ("PRINGLES", 0.35, -0.1, 0)],
    [("KEYBOARD", -0.1, 0.3, 15), ("PRINGLES", -0.38, 0.0, 0), ("MUG", -0.12, -0.1, 0), ("CHOCLAIT-CHIPS", 0.12, 0.0, -15), ("PFANNER", 0.38, 0.05, 0)],
]
for i, a in enumerate(arr):
    add("floor", f"floor-{i+1}", "cluttered living-room floor (carpet) with books, a bowl, a mug (unknown); sensor about 1 m high at 45 deg",
        cam([0, 0.05, 0.05], 45, 1.3), [plane("floor", [0, 0, 0], [0, 0, 1], CARPET), plane("wall", [0, 1.5, 0], [0, -1, 0], WALL)],
        [obj(m, x, y, 0.0, yaw) for m, x, y, yaw in a], 800 + i)

# cluttered tabletop: the surface largely hidden by known objects, plus unknown ones.
arr = [
    [("KAFFEEMASCHINE", -0.26, 0.12, 10), ("PRINGLES", -0.14, -0.08, 0), ("MUG", -0.02, 0.15, 0), ("PFANNER", 0.04, -0.04, 15), ("CHOCLAIT-CHIPS", 0.2, 0.1, -20), ("KAFFEEKANNE", 0.3, -0.08, 0)],
    [("CHOCLAIT-CHIPS", -0.28, -0.06, 10), ("BOWL", -0.22, 0.16, 0), ("PFANNER", -0.06, 0.02, -10), ("PRINGLES", 0.08, -0.08, 0), ("KAFFEEMASCHINE", 0.22, 0.14, -5), ("BOOK", 0.4, -0.05, 30)],
    [("PRINGLES", -0.3, 0.02, 0), ("KAFFEEKANNE", -0.16, -0.06, 20), ("BOOKS", -0.02, 0.2, 0), ("CHOCLAIT-CHIPS", 0.04, -0.1, 0), ("PFANNER", 0.18, 0.04, 0), ("MUG", 0.32, -0.06, 0)],
    [("PFANNER", -0.3, -0.02, 0), ("PRINGLES", -0.17, 0.1, 0), ("MUG", -0.1, -0.12, 0), ("KAFFEEKANNE", 0.02, 0.0, -30), ("CHOCLAIT-CHIPS", 0.18, -0.09, 20), ("KAFFEEMASCHINE", 0.3, 0.14, 0)],
]
for i, a in enumerate(arr):
    add("cluttered-tabletop", f"cluttered-tabletop-{i+1}", "kitchen table crowded with objects so that little of its surface is visible; unknown objects not annotated; sensor at 35 deg",
        cam([0, 0.02, T + 0.05], 35, 0.95), room() + table(T, (0.9, 0.7)), [obj(m, x, y, T, yaw) for m, x, y, yaw in a], 900 + i)

# box: a cardboard box on the table, its walls around the objects.
def cbox(w=0.6, d=0.4, h=0.15):
    f = room() + table(T)
    f.append(box("box bottom", [0, 0.05, T + 0.005], [w, d, 0.01], CARDBOARD))
    f.append(box("box wall", [0, 0.05 - d / 2, T + h / 2], [w, 0.01, h], CARDBOARD))
    f.append(box("box wall", [0, 0.05 + d / 2, T + h / 2], [w, 0.01, h], CARDBOARD))
    f.append(box("box wall", [-w / 2, 0.05, T + h / 2], [0.01, d, h], CARDBOARD))
    f.append(box("box wall", [w / 2, 0.05, T + h / 2], [0.01, d, h], CARDBOARD))
    return f
arr = [
    [("PRINGLES", -0.17, 0.05, 0), ("PFANNER", 0.0, 0.08, 10), ("KAFFEEKANNE", 0.17, 0.05, 0)],
    [("CHOCLAIT-CHIPS", -0.14, 0.02, 15), ("PRINGLES", 0.06, 0.1, 0), ("PFANNER", 0.2, 0.04, -10)],
    [("KAFFEEKANNE", -0.16, 0.08, 30), ("CHOCLAIT-CHIPS", 0.04, 0.0, -10), ("PRINGLES", 0.22, 0.1, 0)],
    [("PFANNER", -0.2, 0.06, 0), ("PRINGLES", -0.05, 0.1, 0), ("CHOCLAIT-CHIPS", 0.1, -0.02, 5), ("KAFFEEKANNE", 0.22, 0.12, 0)],
]
for i, a in enumerate(arr):
    add("box", f"box-{i+1}", "objects inside an open cardboard box on a table, walls around them; sensor at 45 deg",
        cam([0, 0.05, T + 0.06], 45, 1.0), cbox(), [obj(m, x, y, T + 0.01, yaw) for m, x, y, yaw in a], 1000 + i)

assert len(scenes) == 36, len(scenes)
for (group, name), s in scenes.items():
    os.makedirs(os.path.join(HERE, group), exist_ok=True)
    with open(os.path.join(HERE, group, name + ".json"), "w") as f:
        json.dump(s, f, indent=1); f.write("\n")
print(len(scenes), "scenes")
