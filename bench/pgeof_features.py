"""pgeof 0.3.4's k = 50 neighbour search and features on fusa.laz, for the ratio of
docs/benchmarks.md ("Geometry features and classification"). Wall and process CPU time.

usage: python bench/pgeof_features.py [path/to/fusa.laz]   (needs pgeof==0.3.4, laspy, lazrs)
"""
import os
import sys
import time

import laspy
import numpy as np
import pgeof

# The shared data beside the repository, as the tests find it.
DEFAULT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data", "lidar", "fusa.laz")
path = sys.argv[1] if len(sys.argv) > 1 else DEFAULT
las = laspy.read(path)
xyz = np.vstack([las.x, las.y, las.z]).T
xyz = (xyz - xyz.mean(axis=0)).astype(np.float32)  # metres about the centroid
for repeat in range(3):
    wall, cpu = time.perf_counter(), time.process_time()
    nn, _ = pgeof.knn_search(xyz, xyz, 50)
    nn_ptr = np.arange(0, 50 * (xyz.shape[0] + 1), 50, dtype=np.uint32)
    features = pgeof.compute_features(xyz, nn.astype(np.uint32).ravel(), nn_ptr, 50, verbose=False)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    print(f"pgeof knn_search(k=50) + compute_features: {xyz.shape[0]} points, wall {wall:.3f} s, "
          f"CPU {cpu:.3f} s, {xyz.shape[0] / wall / 1e6:.3f} M points/s wall, "
          f"{xyz.shape[0] / cpu / 1e6:.3f} M points per CPU second")
