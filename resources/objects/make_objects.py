#!/usr/bin/env python3
"""Writes the analytic object models resources/objects/<NAME>.json (format: core/synth/scene_parser.cpp).
Origin at the base centre, +z up, front (-y) towards a sensor at azimuth 0. Sizes in metres."""
import json, os

HERE = os.path.dirname(os.path.abspath(__file__))

def cyl(pos, r, h, mat, **kw):
    d = {"type": "cylinder", "position": pos, "radius": r, "height": h, "material": mat}
    d.update(kw); return d

def box(pos, size, mat, **kw):
    d = {"type": "box", "position": pos, "size": size, "material": mat}
    d.update(kw); return d

def sph(pos, r, mat):
    return {"type": "sphere", "position": pos, "radius": r, "material": mat}

metal_dark = {"texture": "noise", "color": [46, 46, 52], "amplitude": 3, "scale": 0.05, "specular": 0.35, "dropout": 0.02}
models = {
  "PRINGLES": ("chips can, 7.5 cm x 23 cm, red with a sharp-edged print, plastic lid", True, [0.077, 0.077, 0.242], [
    cyl([0, 0, 0.115], 0.0375, 0.23, {"texture": "patches", "scale": 0.022, "seed": 11,
        "colors": [[196, 22, 28], [196, 22, 28], [196, 22, 28], [250, 206, 40], [244, 240, 232], [110, 12, 16]]}),
    cyl([0, 0, 0.236], 0.0385, 0.012, [186, 30, 32])]),
  "PFANNER": ("ice tea carton, 9 x 6 x 20 cm, large colourful print patches", True, [0.09, 0.06, 0.20], [
    box([0, 0, 0.10], [0.09, 0.06, 0.20], {"texture": "patches", "scale": 0.035, "seed": 7,
        "colors": [[250, 192, 24], [238, 118, 22], [42, 140, 62], [248, 248, 242], [214, 38, 40]]},
        faces={"top": [236, 234, 228]}),
    cyl([0.025, 0, 0.205], 0.008, 0.01, [240, 240, 236])]),
  "KAFFEEKANNE": ("coffee pot: dark reflective metal body, lid with knob, handle, spout", True, [0.18, 0.12, 0.215], [
    cyl([0, 0, 0.085], 0.06, 0.17, metal_dark),
    cyl([0, 0, 0.1825], 0.045, 0.025, {"texture": "solid", "color": [40, 40, 44], "specular": 0.35}),
    sph([0, 0, 0.203], 0.012, [30, 30, 32]),
    box([0.085, 0, 0.09], [0.014, 0.024, 0.11], [34, 34, 38]),
    box([0.07, 0, 0.139], [0.03, 0.02, 0.014], [34, 34, 38]),
    box([0.07, 0, 0.041], [0.03, 0.02, 0.014], [34, 34, 38]),
    cyl([-0.075, 0, 0.14], 0.009, 0.06, [44, 44, 50], rotation_deg=[0, -55, 0])]),
  "KAFFEEMASCHINE": ("drip coffee maker, 22 x 25 x 36 cm: black housing, brushed-metal trim, water tank behind, glass carafe on the hot plate", True, [0.22, 0.25, 0.36], [
    box([0, 0, 0.02], [0.22, 0.25, 0.04], {"texture": "noise", "color": [28, 28, 30], "amplitude": 3, "scale": 0.04}),
    box([0, 0.075, 0.19], [0.22, 0.10, 0.30], {"texture": "noise", "color": [32, 32, 34], "amplitude": 3, "scale": 0.04},
        faces={"front": {"texture": "stripes", "colors": [[30, 30, 32], [150, 152, 156]], "period": 0.06, "axis": "v"}}),
    box([0, 0.0, 0.335], [0.22, 0.25, 0.05], {"texture": "solid", "color": [36, 36, 38], "specular": 0.2},
        faces={"front": [160, 162, 166]}),
    box([0, 0.11, 0.25], [0.16, 0.03, 0.14], {"texture": "solid", "color": [120, 130, 140], "specular": 0.3, "dropout": 0.05}),
    cyl([0, -0.04, 0.105], 0.065, 0.13, {"texture": "stripes", "colors": [[58, 44, 36], [70, 56, 46]], "period": 0.03, "axis": "v", "specular": 0.4, "dropout": 0.05}),
    cyl([0, -0.04, 0.175], 0.055, 0.014, [26, 26, 28]),
    box([0.08, -0.04, 0.11], [0.016, 0.025, 0.09], [26, 26, 28])]),
  "CHOCLAIT-CHIPS": ("box of chocolate biscuits, flat box 19 x 13 x 4.5 cm lying on its large face, busy print", True, [0.19, 0.13, 0.045], [
    box([0, 0, 0.0225], [0.19, 0.13, 0.045], {"texture": "patches", "scale": 0.012, "seed": 23,
        "colors": [[92, 48, 24], [140, 76, 34], [236, 210, 150], [30, 90, 170], [250, 250, 246], [200, 30, 40], [250, 200, 40]]})]),
  "KEYBOARD": ("unknown distractor: computer keyboard 44 x 14 x 2.5 cm, grey keys", False, [0.44, 0.14, 0.025], [
    box([0, 0, 0.008], [0.44, 0.14, 0.016], [60, 60, 64]),
    box([-0.03, 0, 0.019], [0.36, 0.12, 0.008], {"texture": "checker", "colors": [[200, 200, 204], [170, 170, 176]], "period": 0.019}),
    box([0.19, 0, 0.019], [0.06, 0.12, 0.008], {"texture": "checker", "colors": [[200, 200, 204], [170, 170, 176]], "period": 0.019})]),
  "MOUSE": ("unknown distractor: computer mouse 6 x 11 x 3.5 cm", False, [0.06, 0.11, 0.035], [
    box([0, 0, 0.01], [0.06, 0.11, 0.02], [40, 40, 44]),
    cyl([0, 0, 0.028], 0.028, 0.09, [50, 50, 56], rotation_deg=[90, 0, 0])]),
  "BOOK": ("unknown distractor: paperback 17 x 24 x 3 cm lying flat", False, [0.17, 0.24, 0.03], [
    box([0, 0, 0.015], [0.17, 0.24, 0.03], [240, 236, 222],
        faces={"top": {"texture": "patches", "scale": 0.05, "seed": 5, "colors": [[30, 60, 120], [30, 60, 120], [240, 230, 210], [200, 40, 40]]},
               "left": [40, 60, 110]})]),
  "BOOKS": ("unknown distractor: stack of two books", False, [0.21, 0.28, 0.07], [
    box([0, 0, 0.02], [0.21, 0.28, 0.04], [236, 232, 220], faces={"top": [110, 30, 30], "left": [110, 30, 30]}),
    box([0.01, -0.01, 0.055], [0.17, 0.24, 0.03], [240, 236, 222], faces={"top": {"texture": "patches", "scale": 0.05, "seed": 9, "colors": [[20, 90, 60], [230, 220, 200], [230, 180, 40]]}})]),
  "BOWL": ("unknown distractor: cereal bowl 16 cm x 6 cm (analytic: a low cylinder on a foot)", False, [0.16, 0.16, 0.06], [
    cyl([0, 0, 0.005], 0.045, 0.01, [220, 220, 214]),
    cyl([0, 0, 0.035], 0.08, 0.05, {"texture": "solid", "color": [232, 230, 224], "specular": 0.3},
        faces={"top": [200, 170, 120]})]),
  "MUG": ("unknown distractor: mug 8 x 9.5 cm with handle", False, [0.11, 0.08, 0.095], [
    cyl([0, 0, 0.0475], 0.04, 0.095, {"texture": "solid", "color": [40, 110, 190], "specular": 0.2}, faces={"top": [60, 40, 30]}),
    box([0.047, 0, 0.05], [0.012, 0.012, 0.06], [40, 110, 190])]),
}

for name, (comment, known, size, prims) in models.items():
    with open(os.path.join(HERE, name + ".json"), "w") as f:
        json.dump({"comment": comment, "name": name, "known": known, "size": size, "primitives": prims}, f, indent=1)
        f.write("\n")
