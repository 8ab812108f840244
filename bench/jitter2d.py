#!/usr/bin/env python3
# Jitter of the detector alone and of vmocap against a render's truth (issue 21's goal): the mean 2D
# landmark acceleration (|second difference|, px per frame squared) of the truth, of detections.json
# and of a vmocap result.json, over the landmarks and frames all three have, and the mean
# |acceleration - the truth's|. Needs numpy (Debian's python3-numpy).
#
# usage: bench/jitter2d.py TRUTH.json DETECTIONS.json RESULT.json
import json
import sys

import numpy as np
truth_p, det_p, res_p = sys.argv[1:4]
truth = {f['frame']: f['joints2d'] for f in json.load(open(truth_p))['frames']}
det = {f['frame']: f['joints'] for f in json.load(open(det_p))['frames']}
res = {f['frame']: f['joints'] for f in json.load(open(res_p))['frames']}
names = sorted(set.intersection(*[set(next(iter(d.values())).keys()) for d in (truth, det, res)]))
frames = sorted(set(truth) & set(det) & set(res))
frames = [f for f in frames if all(n in det[f] for n in names)]
def arr(d):
    return np.array([[ (d[f][n][:2]) for n in names] for f in frames], dtype=float)
T, D, R = arr(truth), arr(det), arr(res)
acc = lambda p: np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=2)
at, ad, ar = acc(T), acc(D), acc(R)
print(f"{len(frames)} frames, {len(names)} landmarks: accel truth {at.mean():.2f}, mediapipe {ad.mean():.2f}, vmocap {ar.mean():.2f}; "
      f"|accel - truth's| mediapipe {np.abs(ad-at).mean():.2f}, vmocap {np.abs(ar-at).mean():.2f}")
