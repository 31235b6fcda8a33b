#!/usr/bin/env python3
"""Prints a one-wall CAVE config for the large-wall tests (library_wall_large.sh,
library_wall_late.sh): the template's front wall alone at 256 x 256 on one node, the head
fixed at the world's origin, on the given multicast group and port.
Usage: front_wall_config.py TEMPLATE GROUP PORT"""
import json
import re
import sys

if len(sys.argv) != 4:
    sys.exit(__doc__)
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["group"], c["net"]["port"] = sys.argv[2], int(sys.argv[3])
c["world"] = {"origin": [0.2, 1.6, 0.3], "scale": 1}
c["walls"] = [w for w in c["walls"] if w["name"] == "front"]
c["walls"][0]["resolution"] = [256, 256]
c["nodes"] = [{"name": "front-node", "walls": ["front"]}]
c["tracker"] = {"source": "fixed", "position": [0.2, 1.6, 0.3]}
json.dump(c, sys.stdout, indent=1)
