#!/usr/bin/env python3
"""same-outputs.py OLD NEW (directories from bench/render-image-set.sh): every image (.png, .pfm) byte-identical, every JSON equal but for timing,
memory and its own paths."""
import json, os, sys
old, new = sys.argv[1:3]
def strip(j):
    j.pop('time', None); j.pop('image', None); j.pop('pfm', None)
    j.get('memory', {}).pop('peak_rss_bytes', None); j.get('rays', {}).pop('per_s', None)
    return j
names = sorted(os.listdir(old)); bad = []
assert names == sorted(os.listdir(new)), 'different file sets'
for n in names:
    a, b = open(os.path.join(old, n), 'rb').read(), open(os.path.join(new, n), 'rb').read()
    same = strip(json.loads(a)) == strip(json.loads(b)) if n.endswith('.json') else a == b
    if not same: bad.append(n)
print(len(names), 'files compared;', 'differ:', bad)
sys.exit(1 if bad else 0)
