#!/usr/bin/env python3
"""Compares the live node's run with the offline run of the same bag:
   compare_live.py OFFLINE_RUN LIVE_RUN RECORDED_BAG SEQUENCE_BAG
Checks: the node received every message of the bag (none late, malformed or
missing), published one odometry per offline step with the same poses
(within 5 mm), published coloured registered scans, wrote a map. Prints the
figures; exits 1 on a failed check."""
import json
import math
import os
import sys

import rosbag

offline, live, recorded, sequence = sys.argv[1:5]


def tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                v = [float(x) for x in line.split()]
                rows.append((round(v[0] * 1e9), v[1:4]))
    return rows


failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


summary = json.load(open(os.path.join(live, "summary.json")))
check(summary["status"] == "ok", "live run status ok (%s)" % summary.get("error"))
in_bag = {t: i.message_count for t, i in rosbag.Bag(sequence).get_type_and_topic_info()[1].items()}
for topic, counts in summary["topics"].items():
    check(counts["received"] == in_bag.get(topic, -1),
          "%s: %d of %d messages received" % (topic, counts["received"], in_bag.get(topic, -1)))
    check(counts["late"] == 0 and counts["malformed"] == 0 and counts["missing"] == 0,
          "%s: late %d, malformed %d, missing %d" % (topic, counts["late"], counts["malformed"], counts["missing"]))

off = tum(os.path.join(offline, "trajectory.tum"))
liv = tum(os.path.join(live, "trajectory.tum"))
odo, clouds, coloured = [], 0, False
for topic, msg, _ in rosbag.Bag(recorded).read_messages():
    if topic == "/hylivo/odometry":
        p = msg.pose.pose.position
        odo.append((msg.header.stamp.to_nsec(), [p.x, p.y, p.z]))
    else:
        clouds += 1
        coloured = coloured or any(f.name == "rgb" for f in msg.fields) and msg.width > 0
check(len(odo) == len(off), "odometry messages %d, offline steps %d" % (len(odo), len(off)))
check(len(liv) == len(off), "live trajectory.tum %d poses, offline %d" % (len(liv), len(off)))
offline_at = dict(off)
diffs = [math.dist(p, offline_at[t]) for t, p in odo if t in offline_at]
check(len(diffs) == len(odo), "every odometry stamp is an offline step (%d of %d)" % (len(diffs), len(odo)))
worst = max(diffs) if diffs else float("inf")
check(worst <= 0.005, "largest position difference live - offline %.6f m" % worst)
check(clouds > 0 and coloured, "registered scans published: %d (coloured: %s)" % (clouds, coloured))
check(os.path.exists(os.path.join(live, "map.ply")), "live run folder has map.ply")
print(json.dumps({"steps": len(off), "odometry": len(odo), "max_diff_m": worst, "clouds": clouds}))
sys.exit(1 if failures else 0)
