#!/usr/bin/env python3
"""Waits (at most 60 s) until every topic given has a subscriber (or, for
/hylivo/* topics, a publisher and a subscriber) at the ROS master."""
import sys
import time

import rosgraph

master = rosgraph.Master("/hylivo_test")
deadline = time.time() + 60
while time.time() < deadline:
    pubs, subs, _ = master.getSystemState()
    sub = {t for t, nodes in subs if nodes}
    pub = {t for t, nodes in pubs if nodes}
    if all(t in sub and (not t.startswith("/hylivo") or t in pub) for t in sys.argv[1:]):
        sys.exit(0)
    time.sleep(0.2)
sys.exit("timed out waiting for subscribers of " + " ".join(sys.argv[1:]))
