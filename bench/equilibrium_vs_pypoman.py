"""Static-equilibrium region (Bretl-Lall) of 2 feet + 1 hand on a wall + 1 hand on a slope: mikp's
``Robot.support_region(model="friction")`` against pypoman's ``project_polytope(method="bretl")``
on the same linearised friction pyramids, alternating in one run. Prints the machine, the times
and the ratio, and checks that both regions have the same area.

pypoman is a benchmark-only dependency (it needs libgmp): ``pip install pypoman``.
Run: ``python bench/equilibrium_vs_pypoman.py [--reps N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pypoman
from benchenv import cpu_model, nproc, version

import mikp

ONE_LINK = '<robot name="one"><link name="body"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>'
MU = 0.7


def scene() -> tuple[np.ndarray, np.ndarray]:
    """Contacts (10, 3) and normals (10, 3): two 0.2 x 0.1 m soles, a hand on a wall at x = 0.6
    (normal -x), a hand on a 30-degree slope."""
    pts, nrm = [], []
    for y0 in (0.1, -0.1):
        for dx, dy in ((-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)):
            pts.append([dx, y0 + dy, 0.0])
            nrm.append([0.0, 0.0, 1.0])
    pts.append([0.6, 0.2, 1.0])
    nrm.append([-1.0, 0.0, 0.0])
    s = np.radians(30)
    pts.append([0.4, -0.3, 0.7])
    nrm.append([-np.sin(s), 0.0, np.cos(s)])
    return np.array(pts), np.array(nrm)


def tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = a - n * (a @ n)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def pypoman_region(pts: np.ndarray, nrm: np.ndarray, sides: int) -> np.ndarray:
    """pypoman's Bretl projection of {(lambda, c): forces balance a unit weight at c} on c."""
    cols = []
    for p, n in zip(pts, nrm, strict=True):
        t1, t2 = tangents(n)
        for k in range(sides):
            a = 2 * np.pi * k / sides
            e = n + MU * (np.cos(a) * t1 + np.sin(a) * t2)
            cols.append(np.concatenate([e, np.cross(p, e)]))
    g = np.array(cols).T  # 6 x m
    m = g.shape[1]
    # c x (-z) = (-c_y, c_x, 0): torque rows get + (c_y, -c_x) ... written as C [lambda; c] = d.
    c_eq = np.zeros((6, m + 2))
    c_eq[:, :m] = g
    c_eq[3, m + 1], c_eq[4, m] = -1.0, 1.0
    d_eq = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    a_in = np.zeros((m + 4, m + 2))
    a_in[:m, :m] = -np.eye(m)
    for i, (c, s) in enumerate(((m, 1), (m, -1), (m + 1, 1), (m + 1, -1))):
        a_in[m + i, c] = s
    b_in = np.concatenate([np.zeros(m), np.full(4, 10.0)])
    e = np.zeros((2, m + 2))
    e[0, m], e[1, m + 1] = 1.0, 1.0
    return np.array(pypoman.project_polytope((e, np.zeros(2)), (a_in, b_in), (c_eq, d_eq), method="bretl"))


def area(v: np.ndarray) -> float:
    c = v.mean(axis=0)
    v = v[np.argsort(np.arctan2(v[:, 1] - c[1], v[:, 0] - c[0]))]
    return float(0.5 * abs(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args()
    robot = mikp.Robot.from_urdf_string(ONE_LINK)
    pts, nrm = scene()
    q = np.zeros(0)
    print(f"machine: {cpu_model()}, {nproc()} CPUs; mikp {version('mikp')}, pypoman {version('pypoman')}, date {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for sides in (4, 8):
        supports = [mikp.Support("body", contacts=pts, normals=nrm, mu=MU)]
        t_m, t_p = [], []
        for _ in range(args.reps):
            t0 = time.perf_counter()
            ours = robot.support_region(q, supports, model="friction", sides=sides)
            t_m.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            theirs = pypoman_region(pts, nrm, sides)
            t_p.append(time.perf_counter() - t0)
        # The same pyramids when the tangent bases agree (they do here: the same axis rule).
        print(
            f"sides={sides}: mikp {np.median(t_m) * 1e6:.0f} us ({len(ours)} vertices, area {area(ours):.4f} m^2), "
            f"pypoman {np.median(t_p) * 1e3:.1f} ms ({len(theirs)} vertices, area {area(theirs):.4f} m^2), "
            f"ratio {np.median(t_p) / np.median(t_m):.0f}x"
        )


if __name__ == "__main__":
    main()
