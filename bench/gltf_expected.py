"""result.json -> tests/blender/check_gltf.py's EXPECTED: the landmark joints of every sixth frame in glTF
axes (metres, Y up: glTF = (world x, world z, -world y)), to check a `vmocap track --gltf` file against
the result.json of the same run in Blender (docs/experiments/gltf.md).
Usage: python3 bench/gltf_expected.py R.json EXPECTED.json
"""
import json, sys
r = json.load(open(sys.argv[1]))
names = {"chest": "Spine", "neck": "Neck", "head_top": "HeadTop",
         "l_shoulder": "LeftArm", "l_elbow": "LeftForeArm", "l_wrist": "LeftHand", "l_hand_tip": "LeftHandTip",
         "r_shoulder": "RightArm", "r_elbow": "RightForeArm", "r_wrist": "RightHand", "r_hand_tip": "RightHandTip",
         "l_hip": "LeftUpLeg", "l_knee": "LeftLeg", "l_ankle": "LeftFoot", "l_toe": "LeftToe",
         "r_hip": "RightUpLeg", "r_knee": "RightLeg", "r_ankle": "RightFoot", "r_toe": "RightToe"}
frames = r["frames"]
height = dict(r["dimensions"])["height"] if isinstance(r["dimensions"], list) else r["dimensions"]["height"]
out = {"height": height, "fps": r["fps"], "num_frames": len(frames), "frames": []}
for i in range(0, len(frames), max(1, len(frames) // 6)):
    w = frames[i]["joints3d_world"]
    joints = {names[k]: [v[0], v[2], -v[1]] for k, v in w.items() if k in names}
    # Hips is the Waist's origin, the hip joints' midpoint (the pelvis landmark may sit above it).
    joints["Hips"] = [(a + b) / 2 for a, b in zip(joints["LeftUpLeg"], joints["RightUpLeg"])]
    out["frames"].append({"frame": i, "joints": joints})
json.dump(out, open(sys.argv[2], "w"), indent=1)
