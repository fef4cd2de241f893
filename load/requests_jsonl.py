#!/usr/bin/env python3
"""Write N plan requests, one per line, for `stepstare plan --jsonl` and the
streamed batch: AHG + tour on circles (radius 900-1500 m, centres within
2.5 km of nadir, 6-23 cells, median 12) with the Table 1 camera inline.

    python3 load/requests_jsonl.py 10000 > requests.jsonl
"""
import json
import random
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
rng = random.Random(7)
camera = {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480}
for _ in range(n):
    roi = {"type": "circle", "center_m": [rng.uniform(-2500, 2500), rng.uniform(-2500, 2500)], "radius_m": rng.uniform(900, 1500)}
    request = {"profile": {"camera": camera, "resolution_threshold_m": 2.0},
               "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
               "roi": roi, "method": "ahg", "path": "tour"}
    print(json.dumps(request))
