#!/usr/bin/env python3
"""Draws the landmarks of one keyframe of a keys.json on that video frame (PNG), to check hand-placed keys.

Standard library only: the drawing is an ffmpeg filter graph (drawbox + drawtext), so it runs wherever
ffmpeg does. Colours: subject's left green, right red, trunk/head yellow. Labels: the landmark name without
its side prefix (e.g. "elbow"), placed to the right for the subject's left side and to the left for the right.

usage: draw_keys.py KEYS.json FRAME VIDEO OUT.png [--crop W:H:X:Y]
"""
import json
import subprocess
import sys

FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
BOX_PX = 9  # half size of the marker square, pixels (the videos are 1080x1920)


def colour(name):
    if name.startswith("l_"):
        return "lime"
    if name.startswith("r_"):
        return "red"
    return "yellow"


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    keys_path, frame, video, out = argv[1], int(argv[2]), argv[3], argv[4]
    crop = argv[6] if len(argv) > 6 and argv[5] == "--crop" else None
    with open(keys_path) as f:
        keys = json.load(f)
    key = next((k for k in keys["keyframes"] if k["frame"] == frame), None)
    if key is None:
        sys.exit(f"{keys_path}: no keyframe {frame}")
    filters = [f"select=eq(n\\,{frame})"]
    for name, (x, y) in key["joints"].items():
        c = colour(name)
        filters.append(f"drawbox=x={x - BOX_PX:.0f}:y={y - BOX_PX:.0f}:w={2 * BOX_PX + 1}:"
                       f"h={2 * BOX_PX + 1}:color={c}:t=fill")
        filters.append(f"drawbox=x={x:.0f}:y={y:.0f}:w=1:h=1:color=black:t=fill")
        label = name[2:] if name[:2] in ("l_", "r_") else name
        tx = x + 14 if not name.startswith("r_") else x - 14 - 11 * len(label)
        filters.append(f"drawtext=fontfile={FONT}:text={label}:x={tx:.0f}:y={y - 10:.0f}:"
                       f"fontsize=20:fontcolor={c}:borderw=2:bordercolor=black")
    if crop:
        filters.append(f"crop={crop}")
    subprocess.run(["ffmpeg", "-v", "error", "-y", "-i", video, "-vf", ",".join(filters),
                    "-frames:v", "1", "-update", "1", out], check=True)


if __name__ == "__main__":
    main(sys.argv)
