#!/usr/bin/env python3
# Scores the world output of `vmocap track` (result.json's world_up, camera_from_world,
# joints3d_world and contacts; docs/FORMATS.md): floor tilt against a render's truth, the feet on the
# floor and their skate in contact frames (ours, and the truth's where a truth is given), and the
# 2D/3D error and jitter of the motion (with a truth). Needs numpy (Debian's python3-numpy).
#
# usage: bench/world_eval.py RESULT.json [TRUTH.json] [--json]
#   TRUTH.json: a render's truth from ../shared/tools/render (camera R, t; joints2d, joints3d_cam,
#   joints3d_world, world z up, floor z = 0).
# Prints one "key value" line per figure (or one JSON object with --json):
#   tilt_err_deg              angle between our world up and the truth's, in the camera frame
#   pitch_deg, roll_deg       our camera tilt (world/ground.h conventions)
#   own_contact_frames        frames with a contact in result.json (per foot, summed)
#   own_height_cm_mean/max    our lowest foot point in our contact frames (|height|, cm)
#   own_within_2cm            fraction of those within 2 cm of the floor
#   own_skate_mm              our contact point's horizontal move per contact frame (mean, mm;
#                             the same point in both frames: score_contacts)
#   truth_*                   the same over the truth's contact frames (a foot whose ankle or toe is
#                             within 3 cm of its lowest and moves under 0.3 m/s)
#   contact_agree             fraction of frames where our and the truth's contacts agree (per foot)
#   err2d_px, jitter2d_px     mean 2D error; mean |second difference| of the landmarks (ours / truth)
#   accel_err2d_px            mean |our second difference - the truth's| (jitter against the truth)
#   pa_mpjpe_mm, jitter3d_mm  12 limb joints, per-frame similarity alignment; 3D jitter (and
#   accel_err3d_mm)           accel_err3d_mm) scaled by the truth's leg length over ours
import json
import sys

import numpy as np

NAMES = ["head_top", "neck", "chest", "pelvis"] + [
    s + n for s in ("l_", "r_") for n in
    ("shoulder", "elbow", "wrist", "hand_tip", "hip", "knee", "ankle", "toe")]
LIMBS = [s + n for s in ("l_", "r_") for n in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")]


def points(frames, key, names=NAMES):
    return np.array([[f[key][n] for n in names] for f in frames], dtype=float)


def hspeed(p, fps):
    """Horizontal speed (x, y of a z-up frame) per frame, central differences, m/s."""
    d = np.zeros(len(p))
    if len(p) > 1:
        q = np.vstack([p[:1], p, p[-1:]])
        step = (q[2:] - q[:-2])[:, :2]
        span = np.full(len(p), 2.0)
        span[0] = span[-1] = 1.0
        d = np.linalg.norm(step, axis=1) / span * fps
    return d


def procrustes_error(a, b):
    """Mean distance after the best similarity transform of a onto b (per frame), metres."""
    ma, mb = a.mean(0), b.mean(0)
    a0, b0 = a - ma, b - mb
    u, s, vt = np.linalg.svd(a0.T @ b0)
    d = np.sign(np.linalg.det(u @ vt))
    s[-1] *= d
    u[:, -1] *= d
    r = u @ vt
    scale = s.sum() / (a0 ** 2).sum()
    return np.linalg.norm(scale * a0 @ r - b0, axis=1).mean()


def foot_series(world, side):
    """Ankle, toe (F x 3) of one side of a z-up motion."""
    return world[:, NAMES.index(side + "_ankle")], world[:, NAMES.index(side + "_toe")]


def heel_height(ankle, toe, frames, side):
    """Height (z) of the model's heel point per frame: result.json's feet_world where it has it,
    else the ankle less the median ankle-to-toe height where the foot is flat (an estimate)."""
    if all("feet_world" in f for f in frames):
        return np.array([f["feet_world"][side + "_heel"][2] for f in frames])
    flat = np.array([f["contacts"][side + "_heel"] and f["contacts"][side + "_toe"] for f in frames])
    drop = float(np.median((ankle[:, 2] - toe[:, 2])[flat])) if flat.any() else 0.066
    return ankle[:, 2] - drop


def score_contacts(prefix, contact, low, heel, toe, ankle, tip, out):
    """Heights of the lowest foot point over contact frames, and the skate between consecutive
    contact frames: the horizontal step of the point in contact in both (the ankle for the heel,
    the toe), the smaller where both or, as the foot rolls from heel to toe, neither is. (Measuring
    the ankle in one frame and the toe in the next counted a foot's length as skate.)"""
    heights, skate = [], []
    for side in "lr":
        c = contact[side]
        heights += list(np.abs(low[side][c]))
        both = c[1:] & c[:-1]
        a_step = np.linalg.norm(np.diff(ankle[side][:, :2], axis=0), axis=1)
        t_step = np.linalg.norm(np.diff(tip[side][:, :2], axis=0), axis=1)
        h2 = heel[side][1:] & heel[side][:-1]
        t2 = toe[side][1:] & toe[side][:-1]
        step = np.where(h2 & ~t2, a_step, np.where(t2 & ~h2, t_step, np.minimum(a_step, t_step)))
        skate += list(step[both])
    heights = np.array(heights)
    out[prefix + "contact_frames"] = int(len(heights))
    if len(heights):
        out[prefix + "height_cm_mean"] = round(100 * heights.mean(), 2)
        out[prefix + "height_cm_max"] = round(100 * heights.max(), 2)
        out[prefix + "within_2cm"] = round(float((heights <= 0.02).mean()), 3)
    if skate:
        out[prefix + "skate_mm"] = round(1000 * float(np.mean(skate)), 1)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    as_json = "--json" in sys.argv
    result = json.load(open(args[0]))
    truth = json.load(open(args[1])) if len(args) > 1 else None
    fps = result.get("fps", 30.0)
    frames = result["frames"]
    out = {}
    r_cw = np.array(result["camera_from_world"]["R"])
    up = r_cw @ np.array([0, 0, 1.0])
    out["pitch_deg"] = round(float(np.degrees(np.arcsin(-up[2]))), 2)
    out["roll_deg"] = round(float(np.degrees(np.arctan2(-up[0], -up[1]))), 2)
    world = points(frames, "joints3d_world")
    names4 = ["l_heel", "l_toe", "r_heel", "r_toe"]
    own = {s: np.array([f["contacts"][s + "_heel"] or f["contacts"][s + "_toe"] for f in frames])
           for s in "lr"}
    heel = {s: np.array([f["contacts"][s + "_heel"] for f in frames]) for s in "lr"}
    toe = {s: np.array([f["contacts"][s + "_toe"] for f in frames]) for s in "lr"}
    low, ankle, tip = {}, {}, {}
    for s in "lr":
        ankle[s], tip[s] = foot_series(world, s)
        low[s] = np.minimum(heel_height(ankle[s], tip[s], frames, s), tip[s][:, 2])
    score_contacts("own_", own, low, heel, toe, ankle, tip, out)
    if truth:
        tf = truth["frames"][: len(frames)]
        first = frames[0]["frame"]
        tf = [f for f in truth["frames"] if first <= f["frame"] <= frames[-1]["frame"]]
        r_true = np.array(truth["camera"]["R"])
        up_true = r_true @ np.array([0, 0, 1.0])
        out["tilt_err_deg"] = round(float(np.degrees(np.arccos(np.clip(up @ up_true, -1, 1)))), 2)
        tw = points(tf, "joints3d_world")
        tcontact, theel, ttoe = {}, {}, {}
        for s in "lr":
            a, t = foot_series(tw, s)
            theel[s] = (a[:, 2] < a[:, 2].min() + 0.03) & (hspeed(a, fps) < 0.3)
            ttoe[s] = (t[:, 2] < t[:, 2].min() + 0.03) & (hspeed(t, fps) < 0.3)
            tcontact[s] = theel[s] | ttoe[s]
        score_contacts("truth_", tcontact, low, theel, ttoe, ankle, tip, out)
        agree = [float((own[s] == tcontact[s]).mean()) for s in "lr"]
        out["contact_agree"] = round(float(np.mean(agree)), 3)
        j2 = points(frames, "joints", NAMES[1:])
        t2 = points(tf, "joints2d", NAMES[1:])
        out["err2d_px"] = round(float(np.linalg.norm(j2 - t2, axis=2).mean()), 2)
        acc = lambda p: np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=-1).mean()
        accel = lambda p: p[2:] - 2 * p[1:-1] + p[:-2]
        out["jitter2d_px"] = round(float(acc(j2)), 3)
        out["jitter2d_truth_px"] = round(float(acc(t2)), 3)
        out["accel_err2d_px"] = round(float(np.linalg.norm(accel(j2) - accel(t2), axis=-1).mean()), 3)
        j3 = points(frames, "joints3d", LIMBS)
        t3 = points(tf, "joints3d_cam", LIMBS)
        out["pa_mpjpe_mm"] = round(1000 * float(np.mean([procrustes_error(a, b) for a, b in zip(j3, t3)])), 1)
        leg = lambda p: np.linalg.norm(p[:, LIMBS.index("l_hip")] - p[:, LIMBS.index("l_knee")], axis=1).mean() + \
            np.linalg.norm(p[:, LIMBS.index("l_knee")] - p[:, LIMBS.index("l_ankle")], axis=1).mean()
        scale = leg(t3) / leg(j3)
        out["jitter3d_mm"] = round(1000 * scale * float(acc(j3)), 2)
        out["jitter3d_truth_mm"] = round(1000 * float(acc(t3)), 2)
        out["accel_err3d_mm"] = round(
            1000 * float(np.linalg.norm(scale * accel(j3) - accel(t3), axis=-1).mean()), 2)
    if as_json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(k, v)


if __name__ == "__main__":
    main()
