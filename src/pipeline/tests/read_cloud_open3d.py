#!/usr/bin/env python3
"""Reads point clouds with Open3D (Debian's python3-open3d) and prints what it
found as JSON, one object per file: point count, whether it has colours, the
points and colours (0..1)."""
import json
import sys

import open3d as o3d

out = []
for path in sys.argv[1:]:
    cloud = o3d.io.read_point_cloud(path)
    out.append({"points": len(cloud.points), "has_colors": cloud.has_colors(),
                "xyz": [[float(v) for v in p] for p in cloud.points],
                "rgb": [[float(v) for v in c] for c in cloud.colors]})
json.dump(out, sys.stdout)
