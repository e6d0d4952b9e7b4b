#!/usr/bin/env python3
"""Writes studio.hdr: drape's bundled studio environment, a 128 x 64 equirectangular
Radiance RGBE image of a photo studio drawn from formulas (no photograph, no licence of
anyone else's): a neutral grey room brighter towards the ceiling, a large overhead
diffuser, three soft boxes where the renderer's key, fill and rim lights stand, and a
light floor. Linear radiance; the image's centre looks along +z (towards a front camera),
its left quarter along -x, its top row at the zenith (render/image/environment.h).

    python3 scenes/environments/make_studio.py scenes/environments/studio.hdr
"""
import math
import sys

W, H = 128, 64

# soft boxes: the direction they light from (towards the box), their angular radius and
# their radiance (linear RGB); the directions are the studio lights' of
# render/scene/draw_list.cpp (studio_lights), reversed
BOXES = [
    ((-0.45, 0.8, 0.55), 18.0, (1.6, 1.55, 1.45)),  # key: front left, above
    ((0.8, 0.35, 0.45), 22.0, (0.35, 0.38, 0.45)),  # fill: front right, low
    ((0.2, 0.45, -0.9), 12.0, (0.9, 0.9, 1.0)),     # rim: behind
]


def normalized(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def radiance(d):
    x, y, z = d
    if y < 0:
        base = (0.16, 0.155, 0.15)  # the floor, lit by the room
    else:
        g = 0.10 + 0.12 * y  # walls, brighter towards the ceiling
        base = (g, g, g * 1.02)
        if y > math.cos(math.radians(35)):  # the overhead diffuser
            base = (0.55, 0.55, 0.56)
    out = list(base)
    for direction, radius_deg, color in BOXES:
        c = sum(a * b for a, b in zip(d, normalized(direction)))
        angle = math.degrees(math.acos(max(-1.0, min(1.0, c))))
        # a soft edge: full inside 80 % of the radius, falling to 0 at the radius
        w = max(0.0, min(1.0, (radius_deg - angle) / (0.2 * radius_deg)))
        out = [o * (1 - w) + k * w for o, k in zip(out, color)]
    return out


def rgbe(rgb):
    m = max(rgb)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    mantissa, exponent = math.frexp(m)
    scale = mantissa * 256.0 / m
    return bytes([int(c * scale) for c in rgb] + [exponent + 128])


def main(path):
    data = bytearray()
    for j in range(H):
        t = math.pi * (j + 0.5) / H
        for i in range(W):
            p = 2 * math.pi * ((i + 0.5) / W - 0.5)
            d = (math.sin(t) * math.sin(p), math.cos(t), math.sin(t) * math.cos(p))
            data += rgbe(radiance(d))
    header = b"#?RADIANCE\n# drape studio environment (scenes/environments/make_studio.py)\nFORMAT=32-bit_rle_rgbe\n\n"
    header += b"-Y %d +X %d\n" % (H, W)
    with open(path, "wb") as f:
        f.write(header + bytes(data))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "studio.hdr")
