"""Derives the data of the scene `scenes/reach/white_river.toml` from a real river survey: the
HEC-RAS 2D example project "Muncie" (the West Fork White River through Muncie, Indiana, USA),
as pyHMT2D ships it (github.com/psu-efd/pyHMT2D, examples/HEC_RAS_Model/Muncie2D, MIT licence;
the HEC-RAS example data are a work of the US Army Corps of Engineers, Hydrologic Engineering
Center). Two files of the project are read:

- `Terrain/TerrainWithChannel.ChannelOnly.tif`: the channel bathymetry of the project's terrain,
  5 ft pixels, elevations in US survey feet, NAD83 / Indiana East State Plane (US feet);
- `Muncie2D.g01`: the geometry file, whose break lines `breakline_leftba` and `breakline_rightb`
  follow the left and right banks.

What it writes into `scenes/reach/white_river/`, in NAD83 / Indiana East in metres (EPSG:26973,
the same projection with its false origin and units in metres: x_m = x_ftUS * 1200 / 3937):

- `bed.tif`: the raster cropped to the sub-reach (1.524 m pixels, elevations in metres,
  -9999 outside the surveyed channel), a deflate-compressed GeoTIFF;
- `banks.geojson`: the left and right edges of the surveyed channel, every 10 m along the
  sub-reach, found along the normals of the banks' midline (the break lines themselves lie
  outside the surveyed channel on about half of their length) and set 1.5 m inside the edge,
  so that every cell of the grid between them lies on surveyed pixels.

The sub-reach is S_FROM .. S_TO m along the midline of the break lines from their upstream end
(the inlet of the project, at the east). Run from the repository root with the folder of the
project (a checkout of pyHMT2D at commit 456d9ea):

    python scripts/make_white_river.py PATH/pyHMT2D/examples/HEC_RAS_Model/Muncie2D

Needs numpy and Pillow (which reads the deflate-compressed, tiled float32 TIFF).
"""
import json
import struct
import sys
import zlib

import numpy as np
from PIL import Image

FT = 1200.0 / 3937.0  # US survey foot [m]
S_FROM, S_TO = 2870.0, 3900.0  # the sub-reach along the break lines' midline [m]
STEP = 10.0  # bank vertices every STEP m
INSET = 1.5  # banks this far inside the edge of the surveyed channel [m]
MARGIN = 30.0  # raster kept this far around the banks [m]
OUT = "scenes/reach/white_river"
NODATA = -9999.0
MANNING_N = 0.03  # the project's land-cover table (ManningNFromZonePolygons.hdf): "channel"


def break_line(g01, name):
    """A break line of a HEC-RAS geometry file: pairs of 16-character fixed-width numbers."""
    lines = g01.splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith("BreakLine Name=" + name))
    while not lines[i].startswith("BreakLine Polyline="):
        i += 1
    n = int(lines[i].split("=")[1])
    vals = []
    while len(vals) < 2 * n:
        i += 1
        l = lines[i]
        vals += [float(l[k : k + 16]) for k in range(0, len(l), 16) if l[k : k + 16].strip()]
    return np.array(vals).reshape(n, 2) * FT


def resample(p, ds):
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    t = np.arange(0.0, s[-1], ds)
    return np.c_[np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])]


def smooth(p, k):
    """Running mean over 2k + 1 points, the ends kept."""
    q = p.copy()
    for i in range(k, len(p) - k):
        q[i] = p[i - k : i + k + 1].mean(axis=0)
    return q


class Raster:
    def __init__(self, z, x0, y0, d):
        # z[r, c] at the pixel centre (x0 + (c + 1/2) d, y0 - (r + 1/2) d); x0, y0 the corner.
        self.z, self.x0, self.y0, self.d = z, x0, y0, d
        self.valid = z > NODATA / 2

    def covered(self, x, y):
        """True where the bilinear stencil of (x, y) is four surveyed pixels."""
        c = (x - self.x0) / self.d - 0.5
        r = (self.y0 - y) / self.d - 0.5
        c0, r0 = int(np.floor(c)), int(np.floor(r))
        h, w = self.z.shape
        if not (0 <= c0 < w - 1 and 0 <= r0 < h - 1):
            return False
        return bool(self.valid[r0 : r0 + 2, c0 : c0 + 2].all())


def edges(raster, mid, reach=150.0, h=0.25):
    """Distances to the channel's edges along the left and right normals of the midline."""
    t = np.gradient(mid, axis=0)
    t /= np.hypot(t[:, 0], t[:, 1])[:, None]
    nrm = np.c_[-t[:, 1], t[:, 0]]  # to the left looking downstream
    out = []
    for p, n in zip(mid, nrm):
        side = []
        for sign in (1.0, -1.0):
            o = 0.0
            while o < reach and raster.covered(*(p + sign * (o + h) * n)):
                o += h
            side.append(o)
        out.append(side)
    return np.array(out), nrm


def sample(raster, p):
    """Bilinear elevation at p, NaN off the surveyed channel."""
    if not raster.covered(*p):
        return np.nan
    c = (p[0] - raster.x0) / raster.d - 0.5
    r = (raster.y0 - p[1]) / raster.d - 0.5
    c0, r0 = int(np.floor(c)), int(np.floor(r))
    fc, fr = c - c0, r - r0
    q = raster.z[r0 : r0 + 2, c0 : c0 + 2]
    return (1 - fr) * ((1 - fc) * q[0, 0] + fc * q[0, 1]) + fr * ((1 - fc) * q[1, 0] + fc * q[1, 1])


def hydraulics(raster, mid_all, lb, rb):
    """The thalweg slope of the whole surveyed channel (a straight line fitted to the lowest
    point of a section every 20 m) and the bankfull discharge of each section of the sub-reach
    (Manning, n = MANNING_N, that slope, the water at the lower of the two bank tops)."""
    mid = resample(mid_all, 20.0)
    e, nrm = edges(raster, mid)
    s, low = [], []
    for k, (p, n) in enumerate(zip(mid, nrm)):
        if e[k].sum() < 5.0:
            continue
        z = [sample(raster, p + o * n) for o in np.linspace(-e[k, 1], e[k, 0], 60)]
        s.append(20.0 * k)
        low.append(np.nanmin(z))
    slope = -np.polyfit(s, low, 1)[0]
    q = []
    for a, b in zip(lb, rb):
        w = np.hypot(*(b - a))
        z = np.array([sample(raster, a + f * (b - a)) for f in np.linspace(0.0, 1.0, 201)])
        depth = np.clip(min(z[0], z[-1]) - z, 0.0, None)
        area = depth.mean() * w
        q.append(area * (area / w) ** (2 / 3) * slope**0.5 / MANNING_N)
    return slope, s, np.array(q)


def write_geotiff(path, z, x0, y0, d, epsg):
    """A single-band float32 GeoTIFF, deflate-compressed strips, PixelIsArea, metres."""
    h, w = z.shape
    rows = 32
    strips = [zlib.compress(z[r : r + rows].astype("<f4").tobytes(), 9) for r in range(0, h, rows)]
    geokeys = [1, 1, 0, 4, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, epsg, 3076, 0, 1, 9001]
    nodata = b"-9999\0"
    entries = []  # (tag, type, count, payload bytes)
    short, long_, double, ascii_ = 3, 4, 12, 2
    entries.append((256, long_, 1, struct.pack("<I", w)))
    entries.append((257, long_, 1, struct.pack("<I", h)))
    entries.append((258, short, 1, struct.pack("<H", 32)))
    entries.append((259, short, 1, struct.pack("<H", 8)))
    entries.append((262, short, 1, struct.pack("<H", 1)))
    entries.append((273, long_, len(strips), None))  # offsets, filled below
    entries.append((277, short, 1, struct.pack("<H", 1)))
    entries.append((278, long_, 1, struct.pack("<I", rows)))
    entries.append((279, long_, len(strips), struct.pack(f"<{len(strips)}I", *map(len, strips))))
    entries.append((284, short, 1, struct.pack("<H", 1)))
    entries.append((339, short, 1, struct.pack("<H", 3)))
    entries.append((33550, double, 3, struct.pack("<3d", d, d, 0.0)))
    entries.append((33922, double, 6, struct.pack("<6d", 0.0, 0.0, 0.0, x0, y0, 0.0)))
    entries.append((34735, short, len(geokeys), struct.pack(f"<{len(geokeys)}H", *geokeys)))
    entries.append((42113, ascii_, len(nodata), nodata))
    ifd_size = 2 + 12 * len(entries) + 4
    extra = 8 + ifd_size  # out-of-line payloads follow the IFD
    blobs, fields = b"", []
    data_at = extra + sum(
        (len(p) + 1) & ~1 for t, ty, c, p in entries if p is not None and len(p) > 4
    ) + 4 * len(strips)
    offsets, o = [], data_at
    for s in strips:
        offsets.append(o)
        o += len(s)
    for tag, ty, count, payload in entries:
        if payload is None:
            payload = struct.pack(f"<{count}I", *offsets)
        if len(payload) <= 4:
            fields.append(struct.pack("<HHI", tag, ty, count) + payload.ljust(4, b"\0"))
        else:
            fields.append(struct.pack("<HHII", tag, ty, count, extra + len(blobs)))
            blobs += payload + (b"\0" if len(payload) % 2 else b"")
    assert extra + len(blobs) == data_at
    with open(path, "wb") as f:
        f.write(b"II*\0" + struct.pack("<I", 8))
        f.write(struct.pack("<H", len(entries)) + b"".join(fields) + struct.pack("<I", 0))
        f.write(blobs)
        for s in strips:
            f.write(s)


def main():
    src = sys.argv[1]
    g01 = open(f"{src}/Muncie2D.g01").read()
    im = Image.open(f"{src}/Terrain/TerrainWithChannel.ChannelOnly.tif")
    scale, tie = im.tag_v2[33550], im.tag_v2[33922]
    z_ft = np.array(im, dtype=np.float64)
    assert scale[0] == scale[1]
    z = np.where(z_ft > NODATA / 2, z_ft * FT, NODATA)
    raster = Raster(z, tie[3] * FT, tie[4] * FT, scale[0] * FT)

    left = break_line(g01, "breakline_leftba")
    right = break_line(g01, "breakline_rightb")
    # Midline of the break lines: each left point with its nearest right point.
    lp, rp = resample(left, 5.0), resample(right, 2.0)
    mid = np.array([(p + rp[np.hypot(*(rp - p).T).argmin()]) / 2 for p in lp])
    mid = resample(smooth(mid, 4), 1.0)
    s = np.arange(len(mid)) * 1.0
    mid_all = mid
    mid = mid[(s >= S_FROM - 50) & (s <= S_TO + 50)]
    # Centre the midline in the surveyed channel, three times.
    for _ in range(3):
        e, nrm = edges(raster, resample(mid, STEP))
        m = resample(mid, STEP)
        mid = resample(smooth(m + 0.5 * (e[:, 0] - e[:, 1])[:, None] * nrm, 2), 1.0)
    mid = resample(mid, STEP)[5:-5]  # the 50 m ends dropped again
    e, nrm = edges(raster, mid)
    # Half widths inside the edge: the smallest of each station and its neighbours, less INSET.
    half = np.minimum.reduce([e, np.roll(e, 1, axis=0), np.roll(e, -1, axis=0)]) - INSET
    half[0], half[-1] = e[0] - INSET, e[-1] - INSET
    lb = mid + half[:, 0:1] * nrm
    rb = mid - half[:, 1:2] * nrm
    for p in np.vstack([lb, rb]):
        assert raster.covered(*p), p

    # Crop the raster around the banks.
    pts = np.vstack([lb, rb])
    lo, hi = pts.min(axis=0) - MARGIN, pts.max(axis=0) + MARGIN
    c0 = int((lo[0] - raster.x0) / raster.d)
    c1 = int(np.ceil((hi[0] - raster.x0) / raster.d))
    r0 = int((raster.y0 - hi[1]) / raster.d)
    r1 = int(np.ceil((raster.y0 - lo[1]) / raster.d))
    crop = z[r0:r1, c0:c1]
    x0, y0 = raster.x0 + c0 * raster.d, raster.y0 - r0 * raster.d
    write_geotiff(f"{OUT}/bed.tif", crop, x0, y0, raster.d, 26973)

    features = [
        {
            "type": "Feature",
            "properties": {"bank": name},
            "geometry": {
                "type": "LineString",
                "coordinates": [[round(x, 2), round(y, 2)] for x, y in line],
            },
        }
        for name, line in (("left", lb), ("right", rb))
    ]
    with open(f"{OUT}/banks.geojson", "w") as f:
        json.dump(
            {
                "type": "FeatureCollection",
                "name": "edges of the surveyed channel of the West Fork White River at Muncie, "
                "Indiana (HEC-RAS example Muncie), EPSG:26973 (NAD83 / Indiana East), metres",
                "features": features,
            },
            f,
        )
        f.write("\n")
    slope, st, q = hydraulics(raster, mid_all, lb, rb)
    print(
        f"thalweg of the surveyed channel ({st[0]:.0f} .. {st[-1]:.0f} m): slope {slope:.5f}; "
        f"bankfull discharge of the sub-reach's sections (n = {MANNING_N}): median {np.median(q):.0f}, "
        f"quartiles {np.percentile(q, 25):.0f} .. {np.percentile(q, 75):.0f} m3/s"
    )
    w = half.sum(axis=1) + 2 * INSET
    zc = crop[crop > NODATA / 2]
    print(
        f"{len(mid)} stations, {(len(mid) - 1) * STEP:.0f} m; channel {w.min():.1f} .. {w.max():.1f} m "
        f"wide (mean {w.mean():.1f}); raster {crop.shape[1]} x {crop.shape[0]} pixels of "
        f"{raster.d:.4f} m, bed {zc.min():.2f} .. {zc.max():.2f} m"
    )


if __name__ == "__main__":
    main()
