#!/usr/bin/env python3
"""Writes the two pattern files of this scene: skirt_aama.dxf (DXF-AAMA, millimetres) and
skirt_astm.dxf (ASTM D6673 flavoured, inches), the straight skirt of
scenes/skirt_straight (EU size 38) as a garment CAD system would export it: every piece a
BLOCK placed by an INSERT, the sew line (layer 14) inside a cut line (layer 1) with 1 cm
seam allowances at the sides and the waist and a 3 cm hem, turn points (layer 2), curve
points (layer 3), notches at the hip line (layer 4), the grain line (layer 7), piece and
style text; graded in three sizes (S, M, L: 2 cm narrower or wider at every height).

The two files use different encodings of the same lines, so that the scene exercises
each: skirt_aama.dxf writes the front as a half on the fold (a mirror line, layer 6) with
its cut line closed by repeating the first vertex, and the back's cut and sew lines as
chains of open polylines, one per edge, clockwise, the back turned a quarter on the
marker by its INSERT; skirt_astm.dxf has no HEADER or TABLES section, writes each line
as a closed POLYLINE, notches also on their ASTM type layer (80) and a quality-
validation copy of each cut line on layer 84.

Run from this folder: python3 make_pattern_files.py (the files are committed)."""

import math

SEAM = 10.0   # seam allowance at the sides and the waist, mm
HEM = 30.0    # hem allowance, mm
HIP_Y = 382.0  # the hip line, mm above the hem's sew line
SIZES = {"S": -20.0, "M": 0.0, "L": 20.0}  # width change of a whole piece, mm


def cubic(p0, c1, c2, p3, n=12):
    """n points after p0 of a cubic Bezier curve (flattened: AAMA carries no curves)."""
    out = []
    for k in range(1, n + 1):
        t = k / n
        a, b, c, d = (1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3
        out.append((a * p0[0] + b * c1[0] + c * c2[0] + d * p3[0], a * p0[1] + b * c1[1] + c * c2[1] + d * p3[1]))
    return out


def sew_line(dw):
    """The whole piece's sew line, counter-clockwise from the hem's left corner, mm, and
    the indices of its turn points; width 500 + dw at the hip, 370 + dw at the waist."""
    h = dw / 2
    pts = [(-h, 0.0), (500.0 + h, 0.0), (500.0 + h, HIP_Y)]
    pts += cubic((500 + h, HIP_Y), (500 + h, 460), (465 + h, 530), (435 + h, 550))
    pts.append((65.0 - h, 550.0))
    pts += cubic((65 - h, 550), (35 - h, 530), (-h, 460), (-h, HIP_Y))
    turns = [0, 1, 3 + 11, 3 + 12]  # hem corners, the waist's corners
    return pts, turns


def offset(pts, allowance):
    """The polygon pushed out by allowance[i] along side i (from point i), mitred."""
    n = len(pts)
    lines = []
    for i in range(n):
        (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
        L = math.hypot(x1 - x0, y1 - y0)
        nx, ny = (y1 - y0) / L, -(x1 - x0) / L  # outward for counter-clockwise
        d = allowance[i]
        lines.append(((x0 + nx * d, y0 + ny * d), (x1 - x0, y1 - y0)))
    out = []
    for i in range(n):
        (p, u), (q, v) = lines[i - 1], lines[i]
        den = u[0] * v[1] - u[1] * v[0]
        if abs(den) < 1e-12:
            out.append(q)
            continue
        t = ((q[0] - p[0]) * v[1] - (q[1] - p[1]) * v[0]) / den
        out.append((p[0] + t * u[0], p[1] + t * u[1]))
    return out


def allowances(pts):
    """HEM on the hem side, SEAM on every other."""
    return [HEM if i == 0 else SEAM for i in range(len(pts))]


def piece(dw):
    sew, turns = sew_line(dw)
    cut = offset(sew, allowances(sew))
    return sew, cut, turns


class Dxf:
    def __init__(self, scale=1.0):
        self.out = []
        self.handle = 0x30
        self.scale = scale  # file units per mm

    def g(self, code, value):
        self.out.append(f"{code:>3}\n{value}\n")

    def num(self, x):
        return f"{x * self.scale:.6f}"

    def entity(self, kind, layer):
        self.g(0, kind)
        self.g(5, f"{self.handle:X}")
        self.handle += 1
        self.g(8, layer)

    def polyline(self, layer, pts, closed):
        self.entity("POLYLINE", layer)
        self.g(66, 1)
        self.g(70, 1 if closed else 0)
        for x, y in pts:
            self.entity("VERTEX", layer)
            self.g(10, self.num(x))
            self.g(20, self.num(y))
        self.entity("SEQEND", layer)

    def line(self, layer, a, b):
        self.entity("LINE", layer)
        self.g(10, self.num(a[0]))
        self.g(20, self.num(a[1]))
        self.g(11, self.num(b[0]))
        self.g(21, self.num(b[1]))

    def point(self, layer, p, angle=None):
        self.entity("POINT", layer)
        self.g(10, self.num(p[0]))
        self.g(20, self.num(p[1]))
        if angle is not None:
            self.g(50, f"{angle:.3f}")

    def text(self, layer, t, at=(0.0, 0.0)):
        self.entity("TEXT", layer)
        self.g(10, self.num(at[0]))
        self.g(20, self.num(at[1]))
        self.g(40, self.num(8.0))
        self.g(1, t)

    def insert(self, block, at, rotation=0.0):
        self.entity("INSERT", "0")
        self.g(2, block)
        self.g(10, self.num(at[0]))
        self.g(20, self.num(at[1]))
        self.g(41, "1.0")
        self.g(42, "1.0")
        self.g(50, f"{rotation:.1f}")

    def text_of(self):
        return "".join(self.out) + "  0\nEOF\n"


def piece_text(d, name, size):
    d.text("1", f"Piece Name: {name}", (150, 250))
    d.text("1", f"Size: {size}", (150, 235))
    d.text("1", "Quantity: 1", (150, 220))
    d.text("1", "Category: Skirt", (150, 205))
    d.text("1", "Fabric: Cotton shirting", (150, 190))


def hip_notch(cut, side):
    """The cut line's point at the hip line on the right (+1) or left (-1) side."""
    xs = [x for x, y in cut if abs(y - HIP_Y) < 1e-9]
    x = max(p[0] for p in cut) if side > 0 else min(p[0] for p in cut)
    return (x, HIP_Y)


def aama_file():
    d = Dxf()
    d.g(999, "drape scenes/skirt_aama/make_pattern_files.py: DXF-AAMA, millimetres")
    d.g(0, "SECTION"); d.g(2, "HEADER"); d.g(9, "$ACADVER"); d.g(1, "AC1009"); d.g(0, "ENDSEC")
    d.g(0, "SECTION"); d.g(2, "BLOCKS")
    for layout in ("$MODEL_SPACE", "$PAPER_SPACE"):
        d.g(0, "BLOCK"); d.g(8, "0"); d.g(2, layout); d.g(70, 0); d.g(10, "0.0"); d.g(20, "0.0"); d.g(3, layout)
        d.g(0, "ENDBLK")
    inserts = []
    for k, (size, dw) in enumerate(SIZES.items()):
        sew, cut, turns = piece(dw)
        # the front: the right half, folded at the centre front (x = 250), cut line
        # closed by repeating its first vertex, counter-clockwise
        mid = 250.0
        fold_lo, fold_hi = (mid, cut[0][1]), (mid, cut[turns[3]][1])
        half_cut = [fold_lo] + [p for p in cut if p[0] > mid + 1e-9] + [fold_hi]
        half_sew = [(mid, 0.0)] + [p for p in sew if p[0] > mid + 1e-9] + [(mid, 550.0)]
        name = f"FRONT_{size}"
        d.g(0, "BLOCK"); d.g(8, "1"); d.g(2, name); d.g(70, 0); d.g(10, "0.0"); d.g(20, "0.0"); d.g(3, name)
        d.polyline("1", half_cut + [half_cut[0]], False)
        d.polyline("14", half_sew, True)
        d.line("6", fold_lo, fold_hi)
        for p in (fold_lo, cut[turns[1]], cut[turns[2]], fold_hi):
            d.point("2", p)
        for i in range(3, 3 + 11):
            d.point("3", cut[i])
        d.point("4", hip_notch(cut, +1), 180.0)
        d.point("4", fold_hi, 270.0)  # the centre front at the waist
        d.line("7", (375.0, 100.0), (375.0, 450.0))
        piece_text(d, "Front", size)
        d.g(0, "ENDBLK")
        inserts.append((name, (0.0 + 700.0 * k, 0.0), 0.0))
        # the back: the whole piece, its cut and sew lines one open polyline per edge,
        # clockwise (each edge walked backwards, the edges in reverse order)
        name = f"BACK_{size}"
        d.g(0, "BLOCK"); d.g(8, "1"); d.g(2, name); d.g(70, 0); d.g(10, "0.0"); d.g(20, "0.0"); d.g(3, name)
        for line, layer in ((cut, "1"), (sew, "14")):
            ends = turns + [len(line)]
            loop = line + [line[0]]
            for e in reversed(range(4)):
                seg = loop[ends[e]:ends[e + 1] + 1]
                d.polyline(layer, list(reversed(seg)), False)
        for i in turns:
            d.point("2", cut[i])
        d.point("4", hip_notch(cut, +1), 180.0)
        d.point("4", hip_notch(cut, -1), 0.0)
        d.line("7", (250.0, 100.0), (250.0, 450.0))
        piece_text(d, "Back", size)
        d.g(0, "ENDBLK")
        # turned a quarter on the marker: x -> y
        inserts.append((name, (3000.0 + 700.0 * k, 0.0), 90.0))
    d.g(0, "ENDSEC")
    d.g(0, "SECTION"); d.g(2, "ENTITIES")
    d.text("0", "Style Name: Straight skirt EU 38")
    d.text("0", "Sample Size: M")
    d.text("0", "Units: METRIC")
    for name, at, rot in inserts:
        d.insert(name, at, rot)
    d.g(0, "ENDSEC")
    return d.text_of()


def astm_file():
    d = Dxf(scale=1 / 25.4)  # inches
    d.g(999, "drape scenes/skirt_aama/make_pattern_files.py: ASTM D6673, inches")
    d.g(0, "SECTION"); d.g(2, "BLOCKS")
    inserts = []
    for k, (size, dw) in enumerate(SIZES.items()):
        sew, cut, turns = piece(dw)
        for piece_name in ("Front", "Back"):
            name = f"{piece_name.upper()}_{size}"
            d.g(0, "BLOCK"); d.g(8, "1"); d.g(2, name); d.g(70, 0); d.g(10, "0.0"); d.g(20, "0.0"); d.g(3, name)
            d.polyline("1", cut, True)
            d.polyline("84", cut, True)  # quality-validation copy of the cut line
            d.polyline("14", sew, True)
            for i in turns:
                d.point("2", cut[i])
            for side, angle in ((+1, 180.0), (-1, 0.0)):
                d.point("4", hip_notch(cut, side), angle)
                d.point("80", hip_notch(cut, side), angle)  # the notch's ASTM type (a slit)
            d.line("7", (250.0, 100.0), (250.0, 450.0))
            piece_text(d, piece_name, size)
            d.g(0, "ENDBLK")
            inserts.append((name, (700.0 * k, 0.0 if piece_name == "Front" else 800.0)))
    d.g(0, "ENDSEC")
    d.g(0, "SECTION"); d.g(2, "ENTITIES")
    d.text("0", "ASTM/D6673/10")
    d.text("0", "Style Name: Straight skirt EU 38")
    d.text("0", "Sample Size: M")
    d.text("0", "Units: ENGLISH")
    for name, at in inserts:
        d.insert(name, at)
    d.g(0, "ENDSEC")
    return d.text_of()


if __name__ == "__main__":
    with open("skirt_aama.dxf", "w") as f:
        f.write(aama_file())
    with open("skirt_astm.dxf", "w") as f:
        f.write(astm_file())
