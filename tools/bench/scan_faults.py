#!/usr/bin/env python3
"""Scan faults: how far the landmarks move when a scan has the faults real scans have.

Generates one hand (`handrig generate`), writes copies of it with one fault each (scanner debris,
a separate support plate, holes, a fingertip cut off, flipped triangles, heavy noise, outlier
spikes), runs `handrig rig COPY --report` on each as a user would, and prints per copy whether it
was accepted and how far its joints lie from the clean scan's (largest and median move, mm).

  tools/bench/scan_faults.py [--handrig build/tools/handrig] [--vertices 500000] [--seed 7] [--work DIR]

Needs NumPy (Debian's python3-numpy, installed by tools/setup.sh).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def read_ply(path):
    """A binary little-endian PLY with float x, y, z and uchar/uint triangle lists (as generate writes)."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    nv = int(header.split("element vertex ")[1].split()[0])
    nf = int(header.split("element face ")[1].split()[0])
    v = np.frombuffer(data[end:end + 12 * nv], dtype="<f4").reshape(nv, 3).astype(np.float64)
    f = np.frombuffer(data[end + 12 * nv:end + 12 * nv + 13 * nf], dtype=np.uint8).reshape(nf, 13)
    f = np.ascontiguousarray(f[:, 1:]).view("<u4").reshape(nf, 3).astype(np.int64)
    return v, f


def write_ply(path, v, f):
    with open(path, "wb") as out:
        out.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                   "property float z\nelement face %d\nproperty list uchar uint vertex_indices\nend_header\n"
                   % (len(v), len(f))).encode())
        out.write(np.ascontiguousarray(v, dtype="<f4").tobytes())
        rows = np.zeros((len(f), 13), np.uint8)
        rows[:, 0] = 3
        rows[:, 1:] = np.ascontiguousarray(f, dtype="<u4").view(np.uint8).reshape(len(f), 12)
        out.write(rows.tobytes())


def keep_vertices(v, f, keep):
    """The mesh without the vertices where keep is False (and their triangles)."""
    new = -np.ones(len(v), np.int64)
    new[keep] = np.arange(int(keep.sum()))
    return v[keep], new[f[keep[f].all(axis=1)]]


def blob(centre, radius, rings=20, around=40):
    """A closed-enough sphere of rings x around vertices: a debris island."""
    th = np.pi * (np.arange(rings) + 0.5) / rings
    ph = 2 * np.pi * np.arange(around) / around
    t, p = np.meshgrid(th, ph, indexing="ij")
    v = centre + radius * np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    f = []
    for i in range(rings - 1):
        for j in range(around):
            a, b = i * around + j, i * around + (j + 1) % around
            f += [(a, a + around, b), (b, a + around, b + around)]
    return v, np.array(f)


def faults(v, f, rng):
    """(name, what, vertices, triangles) per faulty copy."""
    lo, hi = v.min(0), v.max(0)
    mid, ext = (lo + hi) / 2, hi - lo
    out = []
    # Debris: three islands, about half a percent of the vertices.
    vs, fs, off = [v], [f], len(v)
    for c, r in [(mid + [0, 1.5 * ext[1], 0], 4.0), (mid + [0.9 * ext[0], 0, -0.2 * ext[2]], 2.0), (lo - 5, 1.5)]:
        bv, bf = blob(np.array(c), r)
        vs.append(bv)
        fs.append(bf + off)
        off += len(bv)
    out.append(("debris", "3 islands beside the hand (%d vertices)" % (off - len(v)), np.vstack(vs), np.vstack(fs)))
    # A separate support plate under the palm, 3 mm away.
    n = 120
    xs, zs = np.linspace(lo[0] - 30, hi[0] + 30, n), np.linspace(lo[2] - 30, hi[2] + 30, n)
    x, z = np.meshgrid(xs, zs)
    plate = np.stack([x.ravel(), np.full(n * n, lo[1] - 3), z.ravel()], -1)
    pf = [(i * n + j, i * n + j + 1, (i + 1) * n + j) for i in range(n - 1) for j in range(n - 1)]
    pf += [(i * n + j + 1, (i + 1) * n + j + 1, (i + 1) * n + j) for i in range(n - 1) for j in range(n - 1)]
    out.append(("plate", "a flat plate 3 mm below, not touching (%d vertices)" % (n * n),
                np.vstack([v, plate]), np.vstack([f, np.array(pf) + len(v)])))
    # Holes: 25 patches of 4 mm radius gone.
    keep = np.ones(len(v), bool)
    for s in rng.choice(len(v), 25, replace=False):
        keep &= np.linalg.norm(v - v[s], axis=1) > 4.0
    out.append(("holes", "25 holes of 4 mm radius", *keep_vertices(v, f, keep)))
    # A fingertip missing (the distal-most 3 mm of the longest finger).
    tip = v[np.argmax(v[:, 2])]
    out.append(("tip cut", "the longest fingertip's last 3 mm missing", *keep_vertices(v, f, np.linalg.norm(v - tip, axis=1) > 3)))
    # Flipped triangles: a tenth turned the other way.
    g = f.copy()
    flip = rng.random(len(f)) < 0.1
    g[flip] = g[flip][:, [0, 2, 1]]
    out.append(("flipped", "10 % of the triangles flipped", v, g))
    out.append(("noise", "0.3 mm Gaussian noise on every vertex", v + rng.normal(scale=0.3, size=v.shape), f))
    for count, a, b in [(50, 1, 3), (1000, 0.5, 2), (200, 3, 8)]:
        w = v.copy()
        idx = rng.choice(len(v), count, replace=False)
        d = rng.normal(size=(count, 3))
        d /= np.linalg.norm(d, axis=1)[:, None]
        w[idx] += d * rng.uniform(a, b, size=(count, 1))
        out.append(("spikes %d" % count, "%d vertices pushed %g-%g mm out" % (count, a, b), w, f))
    return out


def rig(handrig, ply, report):
    r = subprocess.run([handrig, "rig", ply, "--report", report], capture_output=True, text=True)
    if r.returncode != 0:
        msg = [l for l in r.stderr.splitlines() if l.startswith("error:")]
        return None, (msg[-1][7:] if msg else r.stderr.strip()[-200:])
    return json.load(open(report)), ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--handrig", default=os.path.join(os.path.dirname(__file__), "..", "..", "build", "tools", "handrig"))
    ap.add_argument("--vertices", type=int, default=500000)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--work", default=None, help="keep the copies here (default: a temporary folder)")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="scan_faults-")
    os.makedirs(work, exist_ok=True)
    clean_ply = os.path.join(work, "clean.ply")
    subprocess.run([args.handrig, "generate", "-o", clean_ply, "--vertices", str(args.vertices), "--seed", str(args.seed)],
                   check=True, capture_output=True)
    clean, why = rig(args.handrig, clean_ply, os.path.join(work, "clean.json"))
    if clean is None:
        sys.exit("the clean scan was refused: " + why)
    v, f = read_ply(clean_ply)
    rng = np.random.default_rng(args.seed)
    print("Scan faults on one generated hand (seed %d, %d vertices): joints against the clean scan's, mm\n" % (args.seed, len(v)))
    print("| copy | fault | accepted | largest move (joint) | median move | set aside |")
    print("|---|---|---|---|---|---|")
    for name, what, fv, ff in faults(v, f, rng):
        path = os.path.join(work, name.replace(" ", "_") + ".ply")
        write_ply(path, fv, ff)
        rep, why = rig(args.handrig, path, path[:-4] + ".json")
        if rep is None:
            print("| %s | %s | no: %s | - | - | - |" % (name, what, why))
            continue
        moves = {k: float(np.linalg.norm(np.array(p) - np.array(clean["joints"][k]))) for k, p in rep["joints"].items()}
        worst = max(moves, key=moves.get)
        aside = [n for n in rep.get("notes", []) if n.startswith("read the hand alone")]
        aside_text = aside[0].split(": ")[-1] if aside else "-"
        print("| %s | %s | yes | %.2f (%s) | %.2f | %s |" % (name, what, moves[worst], worst, float(np.median(list(moves.values()))), aside_text))
    if not args.work:
        print("\n(copies in %s)" % work)


if __name__ == "__main__":
    main()
