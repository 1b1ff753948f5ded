#!/usr/bin/env python3
"""Writes RASOR's malformed-input corpus: small files for every loader (PCD ascii / binary /
binary_compressed, PLY, parameter sets, sweep definitions, scene folders and their annotation,
scene descriptions, selector files, model files) plus special files (FIFO, symlink loop,
folder named like a file). Deterministic (fixed seeds): the corpus is this script, not a pile
of binaries in the repository.

    make_corpus.py OUT_DIR --cli build/app/rasor-cli

Writes OUT_DIR/cases.json: one entry per case with the file, the rasor-cli arguments
({file}, {out}, {seed_pcd}, {seed_labels}, {model} are filled in by run_corpus.py) and whether
the input must be rejected ("reject") or may be accepted ("any").
"""
import argparse
import json
import math
import os
import random
import shutil
import struct
import subprocess
import sys

CASES = []


def case(path, args, expect="reject", note=""):
    CASES.append({"file": path, "args": args, "expect": expect, "note": note})


# --- PCD ---------------------------------------------------------------------------------------

def lzf_literal(data):
    """LZF stream of literal runs only (control byte n-1 followed by n <= 32 bytes): valid input
    for PCL's decompressor without implementing the compressor."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def tabletop_points(w=16, h=12):
    """An organized w x h cloud: a plane at z = 1 m with a box on it, some NaN points."""
    pts = []
    for v in range(h):
        for u in range(w):
            x = (u - w / 2) * 0.02
            y = (v - h / 2) * 0.02
            z = 1.0
            label = 1
            if 5 <= u <= 9 and 3 <= v <= 7:
                z = 0.92
                label = 20
            if (u * 7 + v * 3) % 23 == 0:
                x = y = z = float("nan")
                label = 0
            rgba = (255 << 24) | ((120 + u) << 16) | ((90 + v) << 8) | 60
            pts.append((x, y, z, rgba, label))
    return pts


FIELDS = ["x", "y", "z", "rgba", "label"]
SIZES = [4, 4, 4, 4, 4]
TYPES = ["F", "F", "F", "U", "U"]


def pcd_header(w, h, data, fields=None, sizes=None, types=None, counts=None, points=None, extra=""):
    fields = fields or FIELDS
    sizes = sizes or SIZES
    types = types or TYPES
    counts = counts or [1] * len(fields)
    pts = w * h if points is None else points
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\nTYPE {' '.join(types)}\n"
            f"COUNT {' '.join(map(str, counts))}\nWIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\n"
            f"{extra}POINTS {pts}\nDATA {data}\n")


def ascii_body(pts):
    rows = []
    for x, y, z, rgba, label in pts:
        f = lambda v: "nan" if math.isnan(v) else f"{v:.4f}"
        rows.append(f"{f(x)} {f(y)} {f(z)} {rgba} {label}")
    return "\n".join(rows) + "\n"


def binary_body(pts):
    return b"".join(struct.pack("<fffII", *p) for p in pts)


def compressed_body(pts):
    # PCL stores binary_compressed as struct of arrays: every field's values in a row.
    n = len(pts)
    soa = b"".join(struct.pack("<" + ("f" if k < 3 else "I") * n, *[p[k] for p in pts]) for k in range(5))
    comp = lzf_literal(soa)
    return struct.pack("<II", len(comp), len(soa)) + comp


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def pcd_cases(out):
    d = os.path.join(out, "pcd")
    w, h = 16, 12
    pts = tabletop_points(w, h)
    good = {
        "ascii": pcd_header(w, h, "ascii").encode() + ascii_body(pts).encode(),
        "binary": pcd_header(w, h, "binary").encode() + binary_body(pts),
        "binary_compressed": pcd_header(w, h, "binary_compressed").encode() + compressed_body(pts),
    }
    info = ["info", "{file}"]
    for enc, data in good.items():
        p = os.path.join(d, f"good-{enc}.pcd")
        write(p, data)
        case(p, info, "accept", "valid seed")
        case(p, ["segment", "-a", "euclidean", "-i", "{file}", "-o", "{out}/seg.pcd"], "accept", "valid seed, segmented")

    def hdr_case(name, enc, body, expect="reject", **kw):
        p = os.path.join(d, name + ".pcd")
        write(p, pcd_header(w, h, enc, **kw).encode() + body)
        case(p, info, expect, name)

    bodies = {"ascii": ascii_body(pts).encode(), "binary": binary_body(pts), "binary_compressed": compressed_body(pts)}
    for enc, body in bodies.items():
        e = enc
        hdr_case(f"{e}-count-huge", enc, body, counts=[1, 1, 1, 1, 4611686018427387904])
        hdr_case(f"{e}-count-zero", enc, body, counts=[1, 1, 1, 1, 0])
        hdr_case(f"{e}-count-negative", enc, body, counts=[1, 1, 1, -1, 1])
        hdr_case(f"{e}-count-notint", enc, body, counts=[1, 1, 1, "x", 1])
        hdr_case(f"{e}-points-negative", enc, body, points=-5)
        hdr_case(f"{e}-points-negative-huge", enc, body, points=-9223372036854775807)
        hdr_case(f"{e}-points-toolarge", enc, body, points=w * h + 1)
        hdr_case(f"{e}-points-overflow", enc, body, points=99999999999999999999999)
        hdr_case(f"{e}-type-X", enc, body, types=["X", "F", "F", "U", "U"])
        hdr_case(f"{e}-type-int-x", enc, body, types=["I", "F", "F", "U", "U"])
        hdr_case(f"{e}-type-uint-z", enc, body, types=["F", "F", "U", "U", "U"])
        hdr_case(f"{e}-size2-float", enc, body, sizes=[2, 4, 4, 4, 4])
        hdr_case(f"{e}-size3", enc, body, sizes=[4, 3, 4, 4, 4])
        hdr_case(f"{e}-size8-x", enc, body, sizes=[8, 4, 4, 4, 4])
        hdr_case(f"{e}-size-negative", enc, body, sizes=[4, 4, -4, 4, 4])
        hdr_case(f"{e}-rgba-size2", enc, body, sizes=[4, 4, 4, 2, 4])
        hdr_case(f"{e}-label-size1", enc, body, sizes=[4, 4, 4, 4, 1])
        hdr_case(f"{e}-label-count2", enc, body, counts=[1, 1, 1, 1, 2])
        hdr_case(f"{e}-fields-no-z", enc, body, fields=["x", "y", "w", "rgba", "label"])
        hdr_case(f"{e}-fields-short", enc, body, fields=["x", "y", "z", "rgba"])
        hdr_case(f"{e}-points-explicit", enc, body, "accept", points=w * h)
        hdr_case(f"{e}-data-unknown", "binary_lz4", body)
        for cut in (0, 1, 7, 8, 9, len(body) // 3, len(body) // 2, len(body) - 1):
            # An ASCII file missing only its final newline is still complete.
            hdr_case(f"{e}-truncated-{cut}", enc, body[:cut], "any" if enc == "ascii" and cut == len(body) - 1 else "reject")
        # Width x height overflow and giant but consistent headers.
        p = os.path.join(d, f"{e}-wh-overflow.pcd")
        write(p, pcd_header(4294967296, 4294967296, enc, points=0).encode() + body)
        case(p, info, "reject", "WIDTH x HEIGHT overflows 64 bits")
        p = os.path.join(d, f"{e}-wh-huge.pcd")
        write(p, pcd_header(357913941, 1, enc).encode() + body[:200])
        case(p, info, "reject", "357,913,941 points claimed")
        p = os.path.join(d, f"{e}-empty-cloud.pcd")
        write(p, pcd_header(0, 0, enc).encode())
        case(p, info, "reject", "no points")
        p = os.path.join(d, f"{e}-width-neg.pcd")
        write(p, pcd_header(-16, -12, enc).encode() + body)
        case(p, info, "reject", "negative width and height")
    # Compressed block lies.
    n = w * h
    comp = compressed_body(pts)
    csz, usz = struct.unpack("<II", comp[:8])
    for name, blk in [
        ("cmp-size0-bigger", struct.pack("<II", csz + 1000, usz) + comp[8:]),
        ("cmp-size0-zero", struct.pack("<II", 0, usz) + comp[8:]),
        ("cmp-size1-wrong", struct.pack("<II", csz, usz + 4) + comp[8:]),
        ("cmp-size-max", struct.pack("<II", 0xFFFFFFFF, 0xFFFFFFFF) + comp[8:]),
        ("cmp-garbage", struct.pack("<II", csz, usz) + bytes(random.Random(1).randrange(256) for _ in range(csz))),
        ("cmp-backref-out", struct.pack("<II", 3, usz) + bytes([0xE0, 0xFF, 0xFF])),
        ("cmp-short-expansion", struct.pack("<II", csz - 40, usz) + comp[8:-40]),
    ]:
        p = os.path.join(d, name + ".pcd")
        write(p, pcd_header(w, h, "binary_compressed").encode() + blk)
        case(p, info, "reject", name)
    # 239-byte compressed file claiming 357,913,941 points of 12 bytes.
    big = 357913941
    p = os.path.join(d, "cmp-239-bytes-357M.pcd")
    hdr = pcd_header(big, 1, "binary_compressed", fields=["x", "y", "z"], sizes=[4, 4, 4], types=["F", "F", "F"])
    blk = struct.pack("<II", 239 - len(hdr) - 8, (big * 12) & 0xFFFFFFFF)
    body = blk + bytes([0x1F] + [0] * 32) * 8
    write(p, (hdr.encode() + body)[:239])
    case(p, info, "reject", "239-byte file claiming 357M points")
    # ASCII content problems.
    rows = ascii_body(pts).splitlines()

    def ascii_case(name, lines, expect="reject", **kw):
        p = os.path.join(d, name + ".pcd")
        write(p, pcd_header(w, h, "ascii", **kw) + "\n".join(lines) + "\n")
        case(p, info, expect, name)

    ascii_case("ascii-nonnumeric", rows[:5] + ["a b c d e"] + rows[6:])
    ascii_case("ascii-nonnumeric-all", ["foo bar baz 1 2"] * n)
    ascii_case("ascii-partial-number", rows[:3] + ["0.1x 0.2 0.3 4 5"] + rows[4:])
    ascii_case("ascii-negative-label", rows[:-1] + ["0.1 0.2 1.0 4278190080 -5"])
    ascii_case("ascii-negative-label-int", rows[:-1] + ["0.1 0.2 1.0 4278190080 -5"], types=["F", "F", "F", "U", "I"])
    ascii_case("ascii-negative-rgba", rows[:-1] + ["0.1 0.2 1.0 -1 5"])
    ascii_case("ascii-float-label", rows[:-1] + ["0.1 0.2 1.0 4278190080 2.5"])
    ascii_case("ascii-too-few-tokens", rows[:-1] + ["0.1 0.2 1.0"])
    ascii_case("ascii-too-many-tokens", rows[:-1] + ["0.1 0.2 1.0 1 2 3"])
    ascii_case("ascii-huge-int", rows[:-1] + ["0.1 0.2 1.0 99999999999999999999999 1"])
    ascii_case("ascii-inf", rows[:-1] + ["inf -inf 1.0 4278190080 1"], "any")
    ascii_case("ascii-all-nan", ["nan nan nan 0 0"] * n)
    ascii_case("ascii-1e400", rows[:-1] + ["1e400 0.2 1.0 4278190080 1"], "any")
    ascii_case("ascii-crlf", [r + "\r" for r in rows], "accept")
    ascii_case("ascii-long-token", rows[:-1] + ["1" * 5000 + " 0 1 1 1"])
    ascii_case("ascii-binary-garbage", rows[:4] + ["\x00\x01\x02\xff\xfe"] + rows[5:])
    # Header problems.
    base = pcd_header(w, h, "binary").encode() + binary_body(pts)
    for name, data in [
        ("empty", b""),
        ("one-byte", b"#"),
        ("random-1k", bytes(random.Random(2).randrange(256) for _ in range(1024))),
        ("random-64k-no-newline", bytes(random.Random(3).randrange(1, 256) for _ in range(70000)).replace(b"\n", b"a")),
        ("header-only-no-data", pcd_header(w, h, "binary").encode()[:-12]),
        ("no-fields", pcd_header(w, h, "binary").replace("FIELDS x y z rgba label\n", "").encode() + binary_body(pts)),
        ("no-width", pcd_header(w, h, "binary").replace(f"WIDTH {w}\n", "").encode() + binary_body(pts)),
        ("duplicate-data", pcd_header(w, h, "binary").replace("DATA binary\n", "DATA binary binary\n").encode() + binary_body(pts)),
        ("unknown-key", pcd_header(w, h, "binary", extra="COLOR yes\n").encode() + binary_body(pts)),
        ("width-text", pcd_header(w, h, "binary").replace(f"WIDTH {w}", "WIDTH sixteen").encode() + binary_body(pts)),
        ("width-float", pcd_header(w, h, "binary").replace(f"WIDTH {w}", "WIDTH 16.5").encode() + binary_body(pts)),
        ("nul-in-header", pcd_header(w, h, "binary").replace("VERSION 0.7", "VERSION\x000.7").encode() + binary_body(pts)),
        ("many-comments", ("# c\n" * 100).encode() + base),
        ("viewpoint-garbage", pcd_header(w, h, "binary").replace("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT a b").encode() + binary_body(pts)),
        ("256-fields", pcd_header(w, h, "binary", fields=["x", "y", "z"] + [f"f{i}" for i in range(300)],
                                  sizes=[4] * 303, types=["F"] * 303).encode() + binary_body(pts)),
        ("x-twice", pcd_header(w, h, "binary", fields=["x", "x", "z", "rgba", "label"]).encode() + binary_body(pts)),
    ]:
        p = os.path.join(d, name + ".pcd")
        write(p, data)
        case(p, info, "reject" if name != "many-comments" else "any", name)
    # Seeded mutations of the valid files: byte flips in header and body, truncations.
    rng = random.Random(42)
    for enc, data in good.items():
        for k in range(35):
            b = bytearray(data)
            hdr_len = data.index(b"DATA") + 4
            for _ in range(rng.randint(1, 4)):
                pos = rng.randrange(hdr_len) if rng.random() < 0.7 else rng.randrange(len(b))
                b[pos] = rng.randrange(256)
            p = os.path.join(d, f"mut-{enc}-{k:02d}.pcd")
            write(p, bytes(b))
            case(p, info, "any", "seeded byte flips")
    return good


# --- PLY ---------------------------------------------------------------------------------------

def ply_cases(out):
    d = os.path.join(out, "ply")
    pts = [p for p in tabletop_points(8, 6) if not math.isnan(p[0])]
    n = len(pts)
    info = ["info", "{file}"]

    def header(fmt, props, count=None, extra_elements=""):
        return (f"ply\nformat {fmt} 1.0\ncomment corpus\nelement vertex {n if count is None else count}\n"
                + "".join(f"property {t} {name}\n" for t, name in props) + extra_elements + "end_header\n")

    xyzrgb = [("float", "x"), ("float", "y"), ("float", "z"), ("uchar", "red"), ("uchar", "green"), ("uchar", "blue")]
    asc = "".join(f"{x:.4f} {y:.4f} {z:.4f} 100 120 140\n" for x, y, z, _, _ in pts)
    binb = b"".join(struct.pack("<fffBBB", x, y, z, 100, 120, 140) for x, y, z, _, _ in pts)

    def ply(name, data, expect="reject"):
        p = os.path.join(d, name + ".ply")
        write(p, data)
        case(p, info, expect, name)

    ply("good-ascii", header("ascii", xyzrgb) + asc, "accept")
    ply("good-binary", header("binary_little_endian", xyzrgb).encode() + binb, "accept")
    ply("only-x", header("ascii", [("float", "x")]) + "".join(f"{p[0]:.3f}\n" for p in pts))
    ply("only-xy-binary", header("binary_little_endian", [("float", "x"), ("float", "y")]).encode() + b"\0" * (8 * n))
    ply("double-xyz", header("ascii", [("double", "x"), ("double", "y"), ("double", "z")]) + asc.replace(" 100 120 140", ""))
    ply("int-xyz", header("ascii", [("int", "x"), ("int", "y"), ("int", "z")]) + "1 2 3\n" * n)
    ply("count-huge", header("binary_little_endian", xyzrgb, count=357913941).encode() + binb)
    ply("count-overflow", header("binary_little_endian", xyzrgb, count=4611686018427387904).encode() + binb)
    ply("count-negative", header("ascii", xyzrgb, count=-3) + asc)
    ply("count-text", header("ascii", xyzrgb, count="many") + asc)
    ply("truncated-binary", header("binary_little_endian", xyzrgb).encode() + binb[:len(binb) // 2])
    ply("truncated-ascii", header("ascii", xyzrgb) + asc[:len(asc) // 2])
    ply("no-end-header", header("ascii", xyzrgb).replace("end_header\n", "") + asc)
    ply("no-magic", header("ascii", xyzrgb).replace("ply\n", "plx\n", 1) + asc)
    ply("unknown-format", header("binary_middle_endian", xyzrgb).encode() + binb)
    ply("unknown-type", header("ascii", [("float", "x"), ("float", "y"), ("quad", "z")]) + asc)
    ply("list-on-vertex", header("ascii", xyzrgb[:3]).replace("property float z\n", "property float z\nproperty list uchar int idx\n") + asc)
    ply("nonnumeric-ascii", header("ascii", xyzrgb) + asc.replace("100", "abc", 3))
    ply("faces-after", header("ascii", xyzrgb, extra_elements="element face 2\nproperty list uchar int vertex_indices\n")
        + asc + "3 0 1 2\n3 1 2 3\n", "any")
    ply("faces-huge-binary", header("binary_little_endian", xyzrgb, extra_elements="element face 4000000000\nproperty list uchar int v\n").encode() + binb)
    ply("no-vertex", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int v\nend_header\n3 0 1 2\n")
    ply("empty", "")
    ply("all-nan", header("ascii", xyzrgb[:3]) + "nan nan nan\n" * n)
    ply("zero-vertices", header("ascii", xyzrgb, count=0))
    ply("random", bytes(random.Random(5).randrange(256) for _ in range(600)))
    ply("xyz-twice", header("ascii", [("float", "x"), ("float", "x"), ("float", "z")]) + "1 2 3\n" * n)
    ply("property-before-element", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nproperty float y\nend_header\n1 2\n")
    rng = random.Random(7)
    for k in range(25):
        b = bytearray(header("binary_little_endian", xyzrgb).encode() + binb)
        for _ in range(rng.randint(1, 3)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        ply(f"mut-binary-{k:02d}", bytes(b), "any")
        t = bytearray((header("ascii", xyzrgb) + asc).encode())
        for _ in range(rng.randint(1, 3)):
            t[rng.randrange(len(t))] = rng.choice(b"abc-+.e 0\n\x00")
        ply(f"mut-ascii-{k:02d}", bytes(t), "any")


# --- JSON loaders ------------------------------------------------------------------------------

def json_text(obj):
    return json.dumps(obj, indent=1)


def value_mutations():
    """(name, raw JSON text of a value) replacing one number of a valid file."""
    return [("1e400", "1e400"), ("neg-1e400", "-1e400"), ("nan-token", "NaN"), ("huge-int", "99999999999999999999999"),
            ("negative", "-1"), ("zero", "0"), ("tiny", "1e-9"), ("string", "\"abc\""), ("null", "null"),
            ("array", "[1,2]"), ("object", "{}"), ("bool", "true"), ("big", "1e9")]


def param_cases(out, schema):
    d = os.path.join(out, "params")
    keys = [p["key"] for p in schema["euclidean"]["parameters"]]
    defaults = {p["key"]: p["default"] for p in schema["euclidean"]["parameters"]}
    seg = ["segment", "-a", "euclidean", "--params", "{file}", "-i", "{seed_pcd}", "-o", "{out}/seg.pcd"]

    def pcase(name, text, expect="reject"):
        p = os.path.join(d, name + ".json")
        write(p, text)
        case(p, seg, expect, name)

    good = {"algorithm": "euclidean", "name": "corpus", "params": defaults}
    pcase("good", json_text(good), "accept")
    numeric = [k for k in keys if isinstance(defaults[k], (int, float)) and not isinstance(defaults[k], bool)]
    for k in numeric[:8] + ["leaf_size"]:
        for vn, raw in value_mutations():
            obj = dict(good)
            obj["params"] = dict(defaults)
            obj["params"][k] = "@@"
            text = json_text(obj).replace('"@@"', raw)
            pcase(f"{k}-{vn}", text, "any")
    for name, text in [
        ("empty", ""), ("not-object", "[1,2,3]"), ("truncated", json_text(good)[:40]),
        ("algorithm-number", json_text({**good, "algorithm": 7})), ("algorithm-unknown", json_text({**good, "algorithm": "nope"})),
        ("algorithm-other", json_text({**good, "algorithm": "cbs"})), ("name-number", json_text({**good, "name": 5})),
        ("params-array", json_text({**good, "params": [1]})), ("unknown-key", json_text({**good, "params": {"nope": 1}})),
        ("unknown-top", json_text({**good, "extra": 1})), ("deep", "[" * 100000 + "]" * 100000),
        ("utf8-garbage", b"{\"algorithm\": \"\xff\xfe\"}"), ("nul", "{\"algorithm\": \"euclidean\"\x00}"),
        ("duplicate-keys", '{"algorithm": "euclidean", "algorithm": "cbs", "params": {}}'),
    ]:
        pcase(name, text)


def sweep_cases(out, seed_pcd):
    d = os.path.join(out, "sweep")
    sw = ["sweep", "{file}", "--out", "{out}/sweep", "-q", "--limit", "2"]
    good = {"name": "corpus", "algorithm": "euclidean", "grid": {"cluster_tolerance": [0.02, 0.03]},
            "scenes": [seed_pcd], "scores": ["overlap_f"]}

    def scase(name, obj_or_text, expect="reject"):
        p = os.path.join(d, name + ".json")
        write(p, obj_or_text if isinstance(obj_or_text, (str, bytes)) else json_text(obj_or_text))
        case(p, sw, expect, name)

    scase("good", good, "accept")
    scase("name-number", {**good, "name": 17})
    scase("name-array", {**good, "name": ["a"]})
    scase("description-number", {**good, "description": 3})
    scase("algorithm-unknown", {**good, "algorithm": "nope"})
    scase("algorithm-missing", {k: v for k, v in good.items() if k != "algorithm"})
    scase("grid-unknown-key", {**good, "grid": {"nope": [1]}})
    scase("grid-range-huge", {**good, "grid": {"cluster_tolerance": {"min": 0, "max": 1e300, "step": 1e-300}}})
    scase("grid-range-negative-step", {**good, "grid": {"cluster_tolerance": {"min": 0.01, "max": 0.1, "step": -0.01}}})
    scase("grid-range-zero-step", {**good, "grid": {"cluster_tolerance": {"min": 0.01, "max": 0.1, "step": 0}}})
    scase("grid-empty-list", {**good, "grid": {"cluster_tolerance": []}})
    scase("grid-duplicate", {**good, "grid": {"cluster_tolerance": [0.02, 0.02]}})
    scase("grid-string", {**good, "grid": {"cluster_tolerance": ["abc"]}})
    scase("grid-null", {**good, "grid": {"cluster_tolerance": [None]}})
    scase("grid-out-of-range", {**good, "grid": {"cluster_tolerance": [1e9]}})
    scase("grid-1e400", json_text(good).replace("0.03", "1e400"))
    scase("grid-not-object", {**good, "grid": [1, 2]})
    scase("scenes-missing", {k: v for k, v in good.items() if k != "scenes"})
    scase("scenes-empty", {**good, "scenes": []})
    scase("scenes-number", {**good, "scenes": [5]})
    scase("scenes-nonexistent", {**good, "scenes": ["/nonexistent/scene"]})
    scase("scenes-bad-pcd", {**good, "scenes": [os.path.join(out, "pcd", "empty.pcd")]})
    scase("scenes-fifo", {**good, "scenes": [os.path.join(out, "special", "fifo.pcd")]})
    scase("scans-negative", {**good, "scans_per_scene": -1})
    scase("scans-huge", {**good, "scans_per_scene": 1e20})
    scase("scans-float", {**good, "scans_per_scene": 1.5})
    scase("scores-unknown", {**good, "scores": ["nope"]})
    scase("scores-empty", {**good, "scores": []})
    scase("scores-number", {**good, "scores": [1]})
    scase("scores-twice", {**good, "scores": ["overlap_f", "overlap_f"]})
    scase("scores-recognition-nomodel", {**good, "scores": [{"name": "recognition"}]})
    scase("scores-recognition-badmodel", {**good, "scores": [{"name": "recognition", "model": os.path.join(out, "pcd", "empty.pcd")}]})
    scase("base-missing-file", {**good, "base": "nope.json"})
    scase("base-number", {**good, "base": 3})
    scase("base-bad-key", {**good, "base": {"nope": 1}})
    scase("base-1e400", json_text({**good, "base": {"cluster_tolerance": 7}}).replace(": 7", ": 1e400"))
    scase("unknown-key", {**good, "extra": 1})
    scase("not-object", "[]")
    scase("empty", "")
    scase("truncated", json_text(good)[:50])
    many = {f"k{i}": [i] for i in range(5)}
    scase("grid-many-axes", {**good, "grid": {**{"cluster_tolerance": [0.01, 0.02]}, **many}})


def scene_folder_cases(out, seed_pcd):
    d = os.path.join(out, "scenejson")
    info = ["info", "{file}"]
    good = {"name": "corpus", "group": "g", "up": [0, -1, 0], "annotation": ["A", "B"],
            "object_names": {"1": "A", "2": "B"}, "scans": [os.path.basename(seed_pcd)]}

    def fcase(name, obj_or_text, expect="reject"):
        folder = os.path.join(d, name)
        os.makedirs(folder, exist_ok=True)
        shutil.copy(seed_pcd, os.path.join(folder, os.path.basename(seed_pcd)))
        write(os.path.join(folder, "scene.json"), obj_or_text if isinstance(obj_or_text, (str, bytes)) else json_text(obj_or_text))
        case(os.path.join(folder, "scene.json"), ["info", folder], expect, name)

    fcase("good", good, "accept")
    fcase("name-number", {**good, "name": 3})
    fcase("up-zero", {**good, "up": [0, 0, 0]})
    fcase("up-short", {**good, "up": [0, 1]})
    fcase("up-nan", json_text(good).replace("-1", "NaN", 1))
    fcase("up-1e400", json_text(good).replace("-1", "1e400", 1))
    fcase("annotation-number", {**good, "annotation": 5})
    fcase("annotation-entry-number", {**good, "annotation": ["A", 3]})
    fcase("annotation-huge", {**good, "annotation": ["A"] * 200000}, "any")
    fcase("object-names-array", {**good, "object_names": ["A"]})
    fcase("object-names-badkey", {**good, "object_names": {"x": "A"}})
    fcase("object-names-negkey", {**good, "object_names": {"-1": "A"}})
    fcase("object-names-hugekey", {**good, "object_names": {"99999999999999999999": "A"}})
    fcase("scans-missing", {k: v for k, v in good.items() if k != "scans"})
    fcase("scans-empty", {**good, "scans": []})
    fcase("scans-number", {**good, "scans": [1]})
    fcase("scans-nonexistent", {**good, "scans": ["nope.pcd"]})
    fcase("scans-escape", {**good, "scans": ["../../../../../../etc/passwd"]})
    fcase("scans-bad-file", {**good, "scans": [os.path.join(out, "pcd", "random-1k.pcd")]})
    fcase("empty", "")
    fcase("not-object", "[]")
    fcase("truncated", json_text(good)[:30])


def description_cases(out):
    d = os.path.join(out, "description")
    src = os.path.join(REPO, "scenes", "tabletop", "default.json")
    with open(src) as f:
        good = json.load(f)
    synth = ["synth", "{file}", "--out", "{out}/scene", "--scans", "1"]

    def dcase(name, obj_or_text, expect="reject", args=None):
        p = os.path.join(d, name + ".json")
        write(p, obj_or_text if isinstance(obj_or_text, (str, bytes)) else json_text(obj_or_text))
        case(p, args or synth, expect, name)

    dcase("good", good, "accept")
    dcase("good-info", good, "accept", ["info", "{file}"])
    box = good["furniture"][1]
    dcase("furniture-15000", {**good, "furniture": [box] * 15000})
    dcase("furniture-3000", {**good, "furniture": [box] * 3000}, "any")
    dcase("objects-model-passwd", {**good, "objects": [{"model": "../../../../etc/passwd"}]})
    dcase("objects-model-abs-passwd", {**good, "objects": [{"model": "/etc/passwd"}]})
    dcase("objects-model-dotdot-name", {**good, "objects": [{"model": ".."}]})
    dcase("objects-model-fifo", {**good, "objects": [{"model": os.path.join(out, "special", "fifo.json")}]})
    dcase("objects-model-missing", {**good, "objects": [{"model": "NO_SUCH_MODEL"}]})
    cam = good["camera"]
    for key in ("distance", "elevation_deg"):
        for vn, raw in value_mutations():
            text = json_text({**good, "camera": {**cam, key: "@@"}}).replace('"@@"', raw)
            dcase(f"camera-{key}-{vn}", text, "any")
    for vn, raw in value_mutations():
        t = json_text({**good, "furniture": [{**box, "size": ["@@", 0.1, 0.1]}]}).replace('"@@"', raw)
        dcase(f"box-size-{vn}", t, "any")
        t = json_text({**good, "seed": "@@"}).replace('"@@"', raw)
        dcase(f"seed-{vn}", t, "any")
    dcase("sensor-width-huge", {**good, "sensor": {"width": 100000, "height": 100000}})
    dcase("sensor-unknown", {**good, "sensor": {"nope": 1}})
    dcase("camera-missing", {k: v for k, v in good.items() if k != "camera"})
    dcase("objects-number", {**good, "objects": 3})
    dcase("annotation-unknown-object", {**good, "annotation": ["NOPE"]})
    dcase("primitives-empty", {**good, "objects": [{"name": "x", "primitives": []}]})
    dcase("unknown-type", {**good, "furniture": [{**box, "type": "teapot"}]})
    dcase("empty", "")
    dcase("deep", "{\"camera\": " + "[" * 50000 + "]" * 50000 + "}")


def selector_cases(out, names):
    d = os.path.join(out, "selector")
    sel = ["select", "--selector", "{file}", "-i", "{seed_pcd}", "--write-params", "{out}/chosen.json"]
    nf = len(names)
    cands = [{"algorithm": "euclidean", "name": "e1", "params": {}}, {"algorithm": "euclidean", "name": "e2", "params": {"cluster_tolerance": 0.03}}]
    knn = {"kind": "knn", "k": 1, "standardize": {"mean": [0.0] * nf, "sigma": [1.0] * nf},
           "rows": [[0.0] * nf, [1.0] * nf], "profiles": [[1.0, 0.5], [0.2, 0.9]], "fallback": 0}
    good = {"format": "rasor-selector", "version": 1, "score": "overlap_f", "features": names, "candidates": cands, "classifier": knn}

    def selcase(name, obj_or_text, expect="reject"):
        p = os.path.join(d, name + ".json")
        write(p, obj_or_text if isinstance(obj_or_text, (str, bytes)) else json_text(obj_or_text))
        case(p, sel, expect, name)

    selcase("good-knn", good, "accept")
    selcase("good-single", {**good, "classifier": {"kind": "single", "candidates": 2, "features": nf, "choice": 1}}, "accept")
    cen = {"kind": "centroid", "candidates": 2, "standardize": knn["standardize"], "centroids": [[0.0] * nf], "labels": [1]}
    selcase("good-centroid", {**good, "classifier": cen}, "accept")
    selcase("knn-rows-short", {**good, "classifier": {**knn, "rows": [[0.0] * 3, [1.0] * 3]}})
    selcase("knn-sigma-short", {**good, "classifier": {**knn, "standardize": {"mean": [0.0] * nf, "sigma": [1.0] * 3}}})
    selcase("knn-mean-short", {**good, "classifier": {**knn, "standardize": {"mean": [0.0] * 3, "sigma": [1.0] * 3}, "rows": [[0.0] * 3, [1.0] * 3]}})
    selcase("knn-sigma-zero", {**good, "classifier": {**knn, "standardize": {"mean": [0.0] * nf, "sigma": [0.0] * nf}}})
    for kv in (0, -3, 1e9, 1.5, "3", 1e20):
        selcase(f"knn-k-{kv}", {**good, "classifier": {**knn, "k": kv}})
    selcase("knn-k-1e400", json_text({**good, "classifier": {**knn, "k": 777}}).replace("777", "1e400"))
    selcase("knn-profiles-short", {**good, "classifier": {**knn, "profiles": [[1.0], [0.5]]}})
    selcase("knn-profiles-ragged", {**good, "classifier": {**knn, "profiles": [[1.0, 0.5], [0.5]]}})
    selcase("knn-profiles-nan", json_text({**good, "classifier": {**knn, "profiles": [[1.0, 777], [0.2, 0.9]]}}).replace("777", "NaN"))
    selcase("knn-fallback-out", {**good, "classifier": {**knn, "fallback": 5}})
    selcase("knn-fallback-neg", {**good, "classifier": {**knn, "fallback": -1}})
    selcase("knn-rows-empty", {**good, "classifier": {**knn, "rows": [], "profiles": []}})
    selcase("knn-rows-string", {**good, "classifier": {**knn, "rows": "abc"}})
    selcase("single-choice-out", {**good, "classifier": {"kind": "single", "candidates": 2, "features": nf, "choice": 7}})
    selcase("single-choice-neg", {**good, "classifier": {"kind": "single", "candidates": 2, "features": nf, "choice": -1}})
    selcase("single-features-wrong", {**good, "classifier": {"kind": "single", "candidates": 2, "features": 3, "choice": 0}})
    selcase("single-candidates-mismatch", {**good, "classifier": {"kind": "single", "candidates": 5, "features": nf, "choice": 0}})
    selcase("centroid-label-out", {**good, "classifier": {**cen, "labels": [9]}})
    selcase("centroid-short", {**good, "classifier": {**cen, "centroids": [[0.0] * 2]}})
    selcase("kind-unknown", {**good, "classifier": {"kind": "perceptron"}})
    selcase("kind-number", {**good, "classifier": {"kind": 3}})
    selcase("candidates-empty", {**good, "candidates": []})
    selcase("candidate-unknown-alg", {**good, "candidates": [{"algorithm": "nope", "params": {}}, cands[1]]})
    selcase("candidate-bad-param", {**good, "candidates": [{"algorithm": "euclidean", "params": {"nope": 1}}, cands[1]]})
    selcase("candidate-1e400", json_text({**good, "candidates": [{"algorithm": "euclidean", "params": {"cluster_tolerance": 777}}, cands[1]]}).replace("777", "1e400"))
    selcase("features-other", {**good, "features": names[:-1]})
    selcase("format-number", {**good, "format": 1})
    selcase("format-other", {**good, "format": "rasor-model"})
    selcase("version-2", {**good, "version": 2})
    selcase("version-string", {**good, "version": "1"})
    selcase("score-number", {**good, "score": 3})
    selcase("evaluation-number", {**good, "evaluation": 3}, "any")
    selcase("empty", "")
    selcase("truncated", json_text(good)[:60])


def fnv1a64(data):
    h = 1469598103934665603  # kFnvOffset of core/common/hash.h (as the model files use it)
    for b in data:
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def model_cases(out, model_path):
    d = os.path.join(out, "model")
    rec = ["recognize", "--model", "{file}", "--input", "{seed_pcd}", "--labels", "{seed_labels}"]
    with open(model_path, "rb") as f:
        data = f.read()

    def mcase(name, blob, expect="reject"):
        p = os.path.join(d, name + ".vfh")
        write(p, blob)
        case(p, rec, expect, name)

    mcase("good", data, "accept")
    body = data[:-8]
    hlen = struct.unpack("<I", body[12:16])[0]
    header = json.loads(body[16:16 + hlen])
    records = body[16 + hlen:]

    def rebuild(hdr=None, recs=None, version=None):
        h = json.dumps(hdr if hdr is not None else header).encode()
        v = struct.pack("<I", version) if version is not None else body[8:12]
        b = body[:8] + v + struct.pack("<I", len(h)) + h + (recs if recs is not None else records)
        return b + struct.pack("<Q", fnv1a64(b))

    mcase("rebuilt", rebuild(), "accept")
    for cut in (0, 4, 8, 12, 16, 20, 16 + hlen, len(data) // 2, len(data) - 9, len(data) - 1):
        mcase(f"truncated-{cut}", data[:cut])
    rng = random.Random(11)
    for k in range(15):
        b = bytearray(data)
        b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        mcase(f"flip-{k:02d}", bytes(b))
    mcase("version-99", rebuild(version=99))
    mcase("version-0", rebuild(version=0))
    mcase("header-len-huge", body[:12] + struct.pack("<I", 0xFFFFFFF0) + body[16:] + data[-8:])
    for key, vals in [("descriptors", [0, -1, 10 ** 12, 1.5, "x"]), ("bins", [0, 307, 10 ** 9])]:
        for v in vals:
            mcase(f"hdr-{key}-{v}", rebuild({**header, key: v}))
    desc = header.get("descriptor", {})
    for key, vals in [("leaf", [0, -0.01, 1e9]), ("normal_k", [0, -1, 1e9]), ("min_points", [-1, 1e12])]:
        for v in vals:
            mcase(f"hdr-{key}-{v}", rebuild({**header, "descriptor": {**desc, key: v}}))
    mcase("hdr-objects-empty", rebuild({**header, "objects": []}))
    mcase("hdr-objects-passwd", rebuild({**header, "objects": ["../../../../etc/passwd"] * len(header.get("objects", [1]))}), "any")
    mcase("hdr-background-1e38", rebuild({**header, "background": {"mu": 1e38, "sigma": 1e38}}))
    mcase("hdr-not-json", body[:12] + struct.pack("<I", 5) + b"{{{{{" + records + data[-8:])
    rec_size = len(records) // max(1, header.get("descriptors", 1))
    if header.get("descriptors"):
        nan = struct.pack("<f", float("nan"))
        r = bytearray(records)
        r[rec_size - 308 * 4:rec_size] = nan * 308
        mcase("nan-histogram", rebuild(recs=bytes(r)))
        r = bytearray(records)
        r[12:16] = nan
        mcase("nan-mu0", rebuild(recs=bytes(r)))
        r = bytearray(records)
        r[16:20] = struct.pack("<f", float("inf"))
        mcase("inf-sigma0", rebuild(recs=bytes(r)))
        r = bytearray(records)
        r[0:4] = struct.pack("<i", 99)
        mcase("object-index-out", rebuild(recs=bytes(r)))
        r = bytearray(records)
        r[0:4] = struct.pack("<i", -1)
        mcase("object-index-neg", rebuild(recs=bytes(r)))
        mcase("records-short", rebuild(recs=records[:-10]))
        mcase("records-long", rebuild(recs=records + b"\0" * 10))


def special_cases(out, good_pcd_bytes):
    d = os.path.join(out, "special")
    os.makedirs(d, exist_ok=True)
    fifo = os.path.join(d, "fifo.pcd")
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    case(fifo, ["info", "{file}"], "reject", "FIFO named x.pcd")
    fifo_json = os.path.join(d, "fifo.json")
    if not os.path.exists(fifo_json):
        os.mkfifo(fifo_json)
    case(fifo_json, ["segment", "-a", "euclidean", "--params", "{file}", "-i", "{seed_pcd}", "-o", "{out}/s.pcd"], "reject", "FIFO parameter set")
    case(fifo_json, ["sweep", "{file}", "--out", "{out}/sw"], "reject", "FIFO sweep definition")
    case(fifo_json, ["synth", "{file}", "--out", "{out}/sc"], "reject", "FIFO scene description")
    case(fifo_json, ["select", "--selector", "{file}", "-i", "{seed_pcd}"], "reject", "FIFO selector")
    fifo_vfh = os.path.join(d, "fifo.vfh")
    if not os.path.exists(fifo_vfh):
        os.mkfifo(fifo_vfh)
    case(fifo_vfh, ["recognize", "--model", "{file}", "--input", "{seed_pcd}", "--labels", "{seed_labels}"], "reject", "FIFO model")
    a, b = os.path.join(d, "loop-a.pcd"), os.path.join(d, "loop-b.pcd")
    for x, y in ((a, b), (b, a)):
        if not os.path.lexists(x):
            os.symlink(y, x)
    case(a, ["info", "{file}"], "reject", "symlink loop")
    la, lb = os.path.join(d, "loop-a.json"), os.path.join(d, "loop-b.json")
    for x, y in ((la, lb), (lb, la)):
        if not os.path.lexists(x):
            os.symlink(y, x)
    case(la, ["sweep", "{file}", "--out", "{out}/sw"], "reject", "symlink loop definition")
    case(la, ["segment", "-a", "euclidean", "--params", "{file}", "-i", "{seed_pcd}", "-o", "{out}/s.pcd"], "reject", "symlink loop parameter set")
    case(la, ["select", "--selector", "{file}", "-i", "{seed_pcd}"], "reject", "symlink loop selector")
    dirp = os.path.join(d, "folder.pcd")
    os.makedirs(dirp, exist_ok=True)
    case(dirp, ["segment", "-a", "euclidean", "-i", "{file}", "-o", "{out}/s.pcd"], "reject", "folder named x.pcd")
    dev = os.path.join(d, "zero.pcd")
    if not os.path.lexists(dev):
        os.symlink("/dev/zero", dev)
    case(dev, ["info", "{file}"], "reject", "symlink to /dev/zero")
    dangling = os.path.join(d, "dangling.pcd")
    if not os.path.lexists(dangling):
        os.symlink(os.path.join(d, "nowhere.pcd"), dangling)
    case(dangling, ["info", "{file}"], "reject", "dangling symlink")
    noperm = os.path.join(d, "noread.pcd")
    write(noperm, good_pcd_bytes)
    os.chmod(noperm, 0)
    case(noperm, ["info", "{file}"], "any", "unreadable (root reads it anyway)")
    # Output paths that cannot work.
    case(os.path.join(out, "pcd", "good-binary.pcd"), ["segment", "-a", "euclidean", "-i", "{file}", "-o", "/nonexistent/dir/out.pcd"],
         "reject", "output folder missing")
    case(os.path.join(out, "pcd", "good-binary.pcd"), ["segment", "-a", "euclidean", "-i", "{file}", "-o", "{out}"],
         "reject", "output is a folder")
    case(os.path.join(out, "pcd", "good-binary.pcd"), ["segment", "-a", "nope", "-i", "{file}", "-o", "{out}/x.pcd"],
         "reject", "unknown algorithm on the command line")


REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--cli", required=True, help="rasor-cli binary (for the schemas and a valid model)")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    if os.path.exists(out):
        subprocess.run(["chmod", "-R", "u+rwX", out])
        shutil.rmtree(out)
    os.makedirs(out)
    schema = {s["name"]: s for s in json.loads(subprocess.check_output([a.cli, "algorithms"]))}
    good = pcd_cases(out)
    seed_pcd = os.path.join(out, "pcd", "good-binary.pcd")
    special_cases(out, good["binary"])
    ply_cases(out)
    param_cases(out, schema)
    sweep_cases(out, seed_pcd)
    scene_folder_cases(out, seed_pcd)
    description_cases(out)
    selector_cases(out, FEATURE_NAMES)
    # A small valid model: a few turntable views of one object.
    seeds = os.path.join(out, "seeds")
    os.makedirs(seeds, exist_ok=True)
    subprocess.check_call([a.cli, "synth-turntable", "PRINGLES", "--out", os.path.join(seeds, "views"), "--step-deg", "45",
                           "--elevations", "30"], stdout=subprocess.DEVNULL)
    model = os.path.join(seeds, "model.vfh")
    subprocess.check_call([a.cli, "train", "--views", os.path.join(seeds, "views"), "--out", model], stdout=subprocess.DEVNULL)
    labels = os.path.join(seeds, "labels.pcd")
    subprocess.check_call([a.cli, "segment", "-a", "euclidean", "-i", seed_pcd, "-o", labels], stdout=subprocess.DEVNULL)
    model_cases(out, model)
    with open(os.path.join(out, "cases.json"), "w") as f:
        json.dump({"seed_pcd": seed_pcd, "seed_labels": labels, "model": model, "cases": CASES}, f, indent=1)
    print(f"{len(CASES)} cases, {len(set(c['file'] for c in CASES))} files in {out}")


# SceneFeatures::names() of core/selection/scene_features.cpp: a selector file must list them.
FEATURE_NAMES = [
    "valid fraction (0-1)", "median depth (m)", "depth spread, 10-90 % (m)", "up-facing voxels (0-1)",
    "vertical-facing voxels (0-1)", "dominant support plane (0-1)", "support levels (count)",
    "height range of up-facing voxels (m)", "voxels 1-40 cm above the support (0-1)", "mean colour saturation (0-1)",
    "intensity spread (0-1)", "object clusters above the support (log2 of 1 + count)",
]

if __name__ == "__main__":
    sys.exit(main())
