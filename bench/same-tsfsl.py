#!/usr/bin/env python3
"""same-tsfsl.py OLD.tsfsl NEW.tsfsl: two .tsfsl files compared section by section (formats/tsfsl-format.md:
header, section table of 48-byte entries), the metadata's creation timings ("seconds") masked, so that a
conversion before and after a change can be shown to give the same file. Prints "identical", "identical but
the metadata timings ..." (exit 0) or "DIFFER: ..." (exit 1). Reads the layout on its own, on purpose (an
oracle apart from formats/)."""
import json, struct, sys

def parse(path):
    d = open(path, 'rb').read()
    size, tab, n = struct.unpack_from('<QQI', d, 16)
    assert size == len(d)
    secs = []
    for i in range(n):
        t, brick, field, _, off, sz, h, cnt = struct.unpack_from('<IIIIQQQQ', d, tab + 48 * i)
        secs.append((t, brick, field, off, sz, h, cnt, d[off:off + sz]))
    return d, secs

a, sa = parse(sys.argv[1]); b, sb = parse(sys.argv[2])
if a == b: print('identical'); sys.exit(0)
bad = []
if len(sa) != len(sb): bad.append('section count %d vs %d' % (len(sa), len(sb)))
for x, y in zip(sa, sb):
    if x[0] == 1 and y[0] == 1:  # metadata: compare JSON without the timings
        ja, jb = json.loads(x[7]), json.loads(y[7])
        def strip(j):
            if isinstance(j, dict): return {k: strip(v) for k, v in j.items() if k != 'seconds'}
            if isinstance(j, list): return [strip(v) for v in j]
            return j
        if strip(ja) != strip(jb): bad.append('metadata differs beyond seconds')
        continue
    if x[:3] != y[:3] or x[3:5] != y[3:5] or x[6] != y[6] or x[7] != y[7]:
        bad.append('section type %d brick %d field %d differs' % x[:3])
# every byte outside the metadata payload, the metadata entry's checksum and the header's two
# checksums must be equal
meta = [i for i, s in enumerate(sa) if s[0] == 1][0]
tab = struct.unpack_from('<Q', a, 24)[0]
mask = set(range(40, 48)) | set(range(56, 64)) | set(range(tab + 48 * meta + 24, tab + 48 * meta + 48))  # its size, checksum, count
mask |= set(range(sa[meta][3], sa[meta][3] + max(sa[meta][4], sb[meta][4])))
if len(a) == len(b):
    diff = [i for i in range(len(a)) if a[i] != b[i] and i not in mask]
    if diff: bad.append('%d bytes differ outside metadata/checksums, first at %d' % (len(diff), diff[0]))
else:
    bad.append('sizes differ %d vs %d' % (len(a), len(b)))
print('DIFFER: ' + '; '.join(bad) if bad else 'identical but the metadata timings ("seconds": %d vs %d bytes of metadata) and the checksums over them' % (sa[meta][4], sb[meta][4]))
sys.exit(1 if bad else 0)
