#!/usr/bin/python3
"""Open3D's RGB-D odometry as a peer for bench_odometry: frame to frame over a sequence folder.

For each frame i >= 1: o3d.pipelines.odometry.compute_rgbd_odometry(frame i, frame i - 1,
intrinsic, identity, RGBDOdometryJacobianFromHybridTerm(), OdometryOption()) gives T, which maps
frame i's points into frame i - 1's, so that pose_i = pose_{i-1} T (camera-to-world, frame 0 at
the origin). A failed alignment counts as lost and keeps the last motion (constant velocity), so
every frame gets a pose. Images come through o3d.io.read_image (colour 8-bit sRGB, depth 16-bit
PNG at metres x --depth-scale), RGBDImage.create_from_color_and_depth with --depth-trunc
(10 m) and the colour converted to intensity. OdometryOption keeps its defaults (depth_min 0,
depth_max 4 m, depth_diff_max 0.03 m, 20/10/5 iterations). Threads: OMP_NUM_THREADS.

Usage: open3d_odometry.py --seq SEQ --out OUT.txt [--rgb-dir DIR] [--depth-scale 5000]
       [--depth-trunc 10]
SEQ holds associations.txt (t rgb/NNNNNN.png t depth/NNNNNN.png) and camera.json (intrinsics);
--rgb-dir takes the colour images from another folder by file name (coded images). Writes OUT.txt
(TUM, camera-to-world, one pose per frame) and prints one JSON line: frames, tracked, lost,
seconds (the loop, reading included), fps, open3d (version).
"""
import argparse
import json
import os
import time

import numpy as np


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seq", required=True, help="sequence folder")
    parser.add_argument("--out", required=True, help="TUM trajectory to write")
    parser.add_argument("--rgb-dir", help="colour images by file name (default: SEQ/rgb paths)")
    parser.add_argument("--depth-scale", type=float, default=5000.0)
    parser.add_argument("--depth-trunc", type=float, default=10.0)
    return parser.parse_args()


def associations(seq):
    """[(timestamp, rgb path, depth path)] from SEQ/associations.txt."""
    frames = []
    with open(os.path.join(seq, "associations.txt")) as f:
        for line in f:
            fields = line.split()
            if len(fields) >= 4 and not line.startswith("#"):
                frames.append((float(fields[0]), os.path.join(seq, fields[1]),
                               os.path.join(seq, fields[3])))
    return frames


def quaternion(r):
    """(qx, qy, qz, qw) of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    if t > 0:
        s = 2 * np.sqrt(t + 1)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * np.sqrt(1 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    return q


def main():
    args = parse_args()
    import open3d as o3d
    odo = o3d.pipelines.odometry
    with open(os.path.join(args.seq, "camera.json")) as f:
        c = json.load(f)["intrinsics"]
    intrinsic = o3d.camera.PinholeCameraIntrinsic(int(c["width"]), int(c["height"]), c["fx"],
                                                  c["fy"], c["cx"], c["cy"])
    frames = associations(args.seq)
    option, jacobian = odo.OdometryOption(), odo.RGBDOdometryJacobianFromHybridTerm()

    def read(rgb, depth):
        if args.rgb_dir:
            rgb = os.path.join(args.rgb_dir, os.path.basename(rgb))
        return o3d.geometry.RGBDImage.create_from_color_and_depth(
            o3d.io.read_image(rgb), o3d.io.read_image(depth), depth_scale=args.depth_scale,
            depth_trunc=args.depth_trunc, convert_rgb_to_intensity=True)

    start = time.perf_counter()
    poses, motion, tracked = [np.eye(4)], np.eye(4), 1
    previous = read(frames[0][1], frames[0][2])
    for _, rgb, depth in frames[1:]:
        current = read(rgb, depth)
        ok, transform, _ = odo.compute_rgbd_odometry(current, previous, intrinsic, np.eye(4),
                                                     jacobian, option)
        if ok:
            motion, tracked = transform, tracked + 1
        poses.append(poses[-1] @ motion)
        previous = current
    seconds = time.perf_counter() - start
    with open(args.out, "w") as f:
        for (t, _, _), pose in zip(frames, poses):
            q = quaternion(pose[:3, :3])
            f.write(f"{t:.6f} " + " ".join(f"{v:.9f}" for v in list(pose[:3, 3]) + q) + "\n")
    print(json.dumps({"frames": len(frames), "tracked": tracked, "lost": len(frames) - tracked,
                      "seconds": seconds, "fps": len(frames) / seconds,
                      "open3d": o3d.__version__}))


if __name__ == "__main__":
    main()
