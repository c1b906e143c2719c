#!/usr/bin/env python3
"""Writes fixtures/pixels/concourse.{geom,types,activities}.yml and concourse.krtd.

A KPF annotation in the format KWIVER documents (arrows/kpf, "DIVA Specific Schemas")
and MEVA ships (`- { geom: {...} }` records, one a line), of people seen through a camera
model in KRTD form (K, R, t, distortion k1 k2 p1 p2), with its ground truth in metres
(concourse.truth.csv) so that the reader can be checked against it. The projection here
is written independently of crowdfit's (crates/traj/src/camera.rs).

    python3 tools/make-kpf-fixture.py   # from the repository's root
"""

import math
import os

OUT = os.path.join(os.path.dirname(__file__), "..", "fixtures", "pixels")
FPS = 10
HEIGHT_M = 1.75

# The camera: 6 m up, 10 m behind the origin along -y, pitched 30 degrees down, looking
# along +y; 1280 x 720 pixels, focal length 1000 pixels; a mild barrel distortion.
PITCH = math.radians(30.0)
CENTRE = (0.0, -10.0, 6.0)
K = [[1000.0, 0.0, 640.0], [0.0, 1000.0, 360.0], [0.0, 0.0, 1.0]]
DIST = [-0.05, 0.01, 0.0, 0.0]
# Rows of R: the camera's x (right), y (down) and z (forward) axes in the world.
ZC = (0.0, math.cos(PITCH), -math.sin(PITCH))
XC = (1.0, 0.0, 0.0)
YC = (
    ZC[1] * XC[2] - ZC[2] * XC[1],
    ZC[2] * XC[0] - ZC[0] * XC[2],
    ZC[0] * XC[1] - ZC[1] * XC[0],
)
R = [XC, YC, ZC]
T = [-sum(R[i][j] * CENTRE[j] for j in range(3)) for i in range(3)]


def project(p):
    x = [sum(R[i][j] * p[j] for j in range(3)) + T[i] for i in range(3)]
    u, v = x[0] / x[2], x[1] / x[2]
    r2 = u * u + v * v
    k1, k2, p1, p2 = DIST
    radial = 1 + k1 * r2 + k2 * r2 * r2
    ud = u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u)
    vd = v * radial + p1 * (r2 + 2 * v * v) + 2 * p2 * u * v
    return K[0][0] * ud + K[0][1] * vd + K[0][2], K[1][1] * vd + K[1][2]


def box(x, y):
    """A person standing at (x, y): the box from the head's row down to the foot, centred
    on the foot (as an annotator draws it from the feet up)."""
    fc, fr = project((x, y, 0.0))
    _, hr = project((x, y, HEIGHT_M))
    half = 0.2 * (fr - hr)
    return (fc - half, hr, fc + half, fr)


def walk(x0, y0, vx, vy, f0, f1):
    return {f: (x0 + vx * (f - f0) / FPS, y0 + vy * (f - f0) / FPS) for f in range(f0, f1 + 1)}


# Two friends walking in together (1, 2), talking; one person crossing while on the
# phone whom the annotator lost for 0.8 s and took up again under a new id (3 then 13);
# one person standing (4), looking around; a car (9), which is not a person.
TRACKS = {
    1: walk(-1.0, 0.0, 0.0, 0.8, 0, 99),
    2: walk(-0.4, 0.0, 0.0, 0.8, 0, 99),
    3: walk(4.0, 5.0, -1.0, 0.0, 0, 29),
    13: walk(4.0 - 3.8, 5.0, -1.0, 0.0, 38, 79),
    4: walk(2.5, 2.0, 0.0, 0.0, 0, 99),
    9: walk(-4.0, 9.0, 3.0, 0.0, 0, 29),
}
TYPES = {1: "person", 2: "person", 3: "person", 13: "person", 4: "person", 9: "vehicle"}
ACTIVITIES = [
    ("person_talks_to_person", [(1, 20, 70), (2, 25, 70)]),
    ("person_texts_on_phone", [(3, 5, 29)]),
    ("person_texts_on_phone", [(13, 38, 60)]),
    ("person_looks_around", [(4, 40, 60)]),
]


def main():
    source = (
        '- { meta: "crowdfit fixture (tools/make-kpf-fixture.py): the KPF layout of '
        'KWIVER arrows/kpf and MEVA, seen through concourse.krtd" }\n'
    )
    geom = [source]
    truth = ["frame,id,kind,x,y,action\n"]
    det = 0
    for tid, pts in TRACKS.items():
        for f, (x, y) in sorted(pts.items()):
            b = box(x, y)
            g0 = " ".join(f"{v:.2f}" for v in b)
            geom.append(
                f"- {{ geom: {{ id0: {det}, id1: {tid}, ts0: {f}, ts1: {f / FPS:.2f}, "
                f"g0: {g0}, src: truth, keyframe: true }} }}\n"
            )
            det += 1
            if TYPES[tid] == "person":
                truth.append(f"{f},{tid},person,{x:.4f},{y:.4f},\n")
    types = [source] + [
        f"- {{ types: {{ id1: {tid}, cset3: {{ {kind}: 1.0 }} }} }}\n" for tid, kind in TYPES.items()
    ]
    acts = [source]
    for k, (name, actors) in enumerate(ACTIVITIES):
        lo = min(a[1] for a in actors)
        hi = max(a[2] for a in actors)
        who = ", ".join(
            f"{{ id1: {tid}, timespan: [{{ tsr0: [{a}, {b}] }}] }}" for tid, a, b in actors
        )
        acts.append(
            f"- {{ act: {{ act2: {{ {name}: 1.0 }}, id2: {k}, timespan: [{{ tsr0: [{lo}, {hi}] }}], "
            f"src: truth, actors: [{who}] }} }}\n"
        )
    krtd = "".join(" ".join(f"{v:.12g}" for v in row) + "\n" for row in K)
    krtd += "\n" + "".join(" ".join(f"{v:.12g}" for v in row) + "\n" for row in R)
    krtd += "\n" + " ".join(f"{v:.12g}" for v in T) + "\n"
    krtd += "\n" + " ".join(f"{v:.12g}" for v in DIST) + "\n"
    for name, lines in [
        ("concourse.geom.yml", geom),
        ("concourse.types.yml", types),
        ("concourse.activities.yml", acts),
        ("concourse.truth.csv", truth),
        ("concourse.krtd", [krtd]),
    ]:
        with open(os.path.join(OUT, name), "w") as f:
            f.write("".join(lines))


if __name__ == "__main__":
    main()
