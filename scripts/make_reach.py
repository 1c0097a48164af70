"""Writes the data of the worked example `scenes/reach/`: a 600 m gravel-bed reach with two
bends, as a GIS user has it -- bank lines digitised every ~8 m (GeoJSON, UTM zone 54N,
EPSG:32654) and cross-sections surveyed every 50 m (CSV: station, offset, elevation).

The reach is a sine-generated centreline (theta0 = 30 deg, wavelength 420 m) with a width that
narrows from 38 m to 30 m at the bridge (s = 420 m) and widens again; each section is a
trapezoid 2.6 m deep, deeper by up to 30 % towards the outer bank of each bend. Bank vertices
carry a digitising scatter of +-0.25 m (seeded). Run from the repository root:

    python scripts/make_reach.py
"""
import json
import math
import random

OUT = "scenes/reach"
X0, Y0 = 386_200.0, 3_950_400.0  # upstream end of the centreline [m], EPSG:32654
VALLEY = math.radians(-20.0)  # valley axis, from +x
LENGTH, THETA0, WAVELENGTH = 600.0, math.radians(30.0), 420.0
SLOPE, Z_OUTLET = 1.0 / 800.0, 48.0


def theta(s):
    return VALLEY + THETA0 * math.sin(2 * math.pi * s / WAVELENGTH)


def curvature(s):
    return THETA0 * 2 * math.pi / WAVELENGTH * math.cos(2 * math.pi * s / WAVELENGTH)


def width(s):
    return 38.0 - 8.0 * math.exp(-(((s - 420.0) / 90.0) ** 2))


def centreline(step=0.5):
    pts, x, y, s = [(0.0, X0, Y0)], X0, Y0, 0.0
    while s < LENGTH - 1e-9:
        h = min(step, LENGTH - s)
        t = theta(s + 0.5 * h)
        x, y, s = x + h * math.cos(t), y + h * math.sin(t), s + h
        pts.append((s, x, y))
    return pts


def main():
    rng = random.Random(19)
    line = centreline()
    left, right = [], []
    for s, x, y in line[::16]:  # every 8 m
        t = theta(s)
        nx, ny = -math.sin(t), math.cos(t)
        for bank, sign in ((left, 1.0), (right, -1.0)):
            half = 0.5 * width(s) + rng.uniform(-0.25, 0.25)
            bank.append([round(x + sign * half * nx, 2), round(y + sign * half * ny, 2)])
    features = [
        {
            "type": "Feature",
            "properties": {"bank": name},
            "geometry": {"type": "LineString", "coordinates": coords},
        }
        for name, coords in (("left", left), ("right", right))
    ]
    with open(f"{OUT}/banks.geojson", "w") as f:
        json.dump(
            {
                "type": "FeatureCollection",
                "name": "banks of the example reach, EPSG:32654 (UTM 54N), metres",
                "features": features,
            },
            f,
            indent=1,
        )
        f.write("\n")
    rows = ["station_m,offset_m,elevation_m"]
    for k in range(13):
        s = 50.0 * k
        half = 0.5 * width(s)
        bottom = Z_OUTLET + SLOPE * (LENGTH - s) - 2.6
        # Relative curvature: > 0 where the channel turns left (outer bank on the right).
        c = curvature(s) / (THETA0 * 2 * math.pi / WAVELENGTH)
        for f_off in (-1.15, -1.0, -0.7, -0.35, 0.0, 0.35, 0.7, 1.0, 1.15):
            n = f_off * half
            d = abs(f_off)
            depth = 2.6 * (1.0 - max(0.0, d - 0.35) / 0.65) if d <= 1.0 else -0.4
            if d <= 1.0:
                # Deeper towards the outer bank, shallower (a bar) towards the inner one.
                depth *= 1.0 - 0.3 * c * f_off
            z = bottom + 2.6 - depth
            rows.append(f"{s:.1f},{n:.2f},{z:.3f}")
    with open(f"{OUT}/sections.csv", "w") as f:
        f.write("# surveyed cross-sections of the example reach: s along the centreline [m],\n")
        f.write("# offset n from it [m] (+ = left bank looking downstream), bed elevation [m]\n")
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
