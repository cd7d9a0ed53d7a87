"""Reads a `gnssray classify` output with laspy (skips with 77 when laspy is absent) and checks
the LAS 1.4 header, the extra-byte features and the classes against the input's point count.

usage: check_classify_las.py OUT.las|OUT.laz POINTS [SAME.las]
With SAME.las (the same run written as LAS), every point record of OUT must equal SAME's, field
for field, extra bytes included: LAZ compression is lossless, so the tolerance is zero."""
import math
import sys

try:
    import laspy
    import numpy as np
except ImportError:
    print("laspy or numpy not installed; skipping")
    sys.exit(77)

path, expected_points = sys.argv[1], int(sys.argv[2])
las = laspy.read(path)
assert las.header.version.major == 1 and las.header.version.minor == 4, las.header.version
assert las.header.point_format.id == 6, las.header.point_format.id
assert len(las.points) == expected_points, (len(las.points), expected_points)
names = list(las.point_format.extra_dimension_names)
for want in ["delta", "u", "s", "linearity", "planarity", "scattering", "verticality", "normal_x", "normal_y",
             "normal_z", "l1", "l2", "l3", "nn_offset", "height_above_ground"]:
    assert want in names, (want, names)
classes = set(int(c) for c in set(las.classification))
assert classes <= {1, 2, 3, 4, 5, 6}, classes
assert 2 in classes and 5 in classes, classes
bad = 0
for d, u, s in zip(las["delta"][:5000], las["u"][:5000], las["s"][:5000]):
    if not math.isnan(d):
        bad += abs(d - (u - s)) > 1e-5 or not (-1.0001 <= d <= 1.0001)
assert bad == 0, bad
if len(sys.argv) > 3:
    ref = laspy.read(sys.argv[3])
    assert ref.header.point_count == las.header.point_count, (ref.header.point_count, las.header.point_count)
    for d in ref.point_format.dimension_names:
        a, b = np.asarray(las[d]), np.asarray(ref[d])
        same = np.array_equal(a, b, equal_nan=True) if a.dtype.kind == "f" else np.array_equal(a, b)
        assert same, (d, int(np.count_nonzero(a != b)))
    assert list(ref.header.scales) == list(las.header.scales) and list(ref.header.offsets) == list(las.header.offsets)
    print(f"same points as {sys.argv[3]}: {len(list(ref.point_format.dimension_names))} dimensions")
print(f"ok: {len(las.points)} points, classes {sorted(classes)}, {len(names)} extra dimensions")
