#!/usr/bin/env python3
"""An independent check that a BVH and the joints .npy written beside it agree.

Reads the BVH with its own parser and forward kinematics (plain Python, no code shared with
maskctl's reader) and compares every joint of every frame with the npy [T,22,3] (metres).
Prints the largest and mean distance and the bone-length spread of the npy, and exits 1 when
the largest distance exceeds --tolerance (metres, default 1 mm).

    python3 tools/check_bvh_npy.py out/walk.bvh out/walk.npy [--tolerance 0.001] [--scale 0.01]
"""
import argparse
import array
import ast
import json
import math
import sys

SMPL22 = ["pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2", "left_ankle",
          "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar", "right_collar", "head",
          "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"]
PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]


def read_npy(path):
    with open(path, "rb") as f:
        if f.read(6) != b"\x93NUMPY":
            sys.exit(f"{path}: not an .npy file")
        major = f.read(2)[0]
        hlen = int.from_bytes(f.read(2 if major == 1 else 4), "little")
        header = ast.literal_eval(f.read(hlen).decode("latin1"))
        if header["descr"] != "<f4" or header["fortran_order"]:
            sys.exit(f"{path}: little-endian float32 in C order expected, found {header}")
        data = array.array("f")
        data.frombytes(f.read())
    return header["shape"], data


def rot(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    if axis == "X":
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == "Y":
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def read_bvh(path):
    words = open(path).read().split()
    joints, stack, i = [], [], 0
    while words[i] != "MOTION":
        w = words[i]
        if w in ("ROOT", "JOINT"):
            joints.append({"name": words[i + 1], "parent": stack[-1] if stack else -1, "channels": []})
            i += 2
        elif w == "End":
            joints.append({"name": None, "parent": stack[-1], "channels": []})
            i += 2
        elif w == "{":
            stack.append(len(joints) - 1)
            i += 1
        elif w == "}":
            stack.pop()
            i += 1
        elif w == "OFFSET":
            joints[stack[-1]]["offset"] = [float(x) for x in words[i + 1:i + 4]]
            i += 4
        elif w == "CHANNELS":
            n = int(words[i + 1])
            joints[stack[-1]]["channels"] = words[i + 2:i + 2 + n]
            i += 2 + n
        else:
            i += 1
    frames = int(words[i + 2])
    values = [float(x) for x in words[i + 6:]]
    nch = sum(len(j["channels"]) for j in joints)
    if len(values) != frames * nch:
        sys.exit(f"{path}: {frames} frames x {nch} channels expected, found {len(values)} values")
    return joints, frames, nch, values


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bvh")
    ap.add_argument("npy")
    ap.add_argument("--tolerance", type=float, default=1e-3, help="largest allowed distance (m)")
    ap.add_argument("--scale", type=float, default=0.01, help="BVH units to metres (maskctl writes cm)")
    a = ap.parse_args()
    shape, xyz = read_npy(a.npy)
    joints, frames, nch, values = read_bvh(a.bvh)
    if len(shape) != 3 or shape[1:] != (22, 3) or shape[0] != frames:
        sys.exit(f"{a.npy}: shape {shape} does not match the BVH's {frames} frames x 22 joints")
    index = {j["name"]: k for k, j in enumerate(joints) if j["name"]}
    worst, total, count = 0.0, 0.0, 0
    lengths = [[] for _ in range(22)]
    for t in range(frames):
        v = values[t * nch:(t + 1) * nch]
        c = 0
        R, P = [None] * len(joints), [None] * len(joints)
        for k, j in enumerate(joints):
            off = list(j.get("offset", [0, 0, 0]))
            local = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
            for ch in j["channels"]:
                if ch.endswith("position"):
                    off["XYZ".index(ch[0])] = v[c]
                else:
                    local = mul(local, rot(ch[0], v[c]))
                c += 1
            if j["parent"] < 0:
                R[k], P[k] = local, off
            else:
                p = j["parent"]
                R[k] = mul(R[p], local)
                P[k] = [P[p][i] + apply(R[p], off)[i] for i in range(3)]
        for s, name in enumerate(SMPL22):
            bvh_p = [x * a.scale for x in P[index[name]]]
            npy_p = xyz[(t * 22 + s) * 3:(t * 22 + s) * 3 + 3]
            d = math.dist(bvh_p, npy_p)
            worst, total, count = max(worst, d), total + d, count + 1
            if PARENTS[s] >= 0:
                q = xyz[(t * 22 + PARENTS[s]) * 3:(t * 22 + PARENTS[s]) * 3 + 3]
                lengths[s].append(math.dist(npy_p, q))
    spread = 0.0
    for ls in lengths[1:]:
        m = sum(ls) / len(ls)
        spread = max(spread, math.sqrt(max(0.0, sum(x * x for x in ls) / len(ls) - m * m)))
    result = {"frames": frames, "max_distance_m": worst, "mean_distance_m": total / count,
              "bone_length_std_max_m": spread, "tolerance_m": a.tolerance, "pass": worst <= a.tolerance}
    print(json.dumps(result))
    return 0 if result["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
