#!/usr/bin/python3
"""Times CodedVO's own coded-image generator (the paper's published coded_generator.py, MIT,
in ../shared/peers/codedvo; imported from there, never copied) on one frame, for bench_code.

For each requested path (linear: its gather model; occlusion: use_nonlinear=True, its Ikoma et
al. 2021 eq. 5 path) it does what its process_folder does for one file: cv2.imread of the sRGB
PNG and of the TUM depth PNG (metres x scale), Camera.capture, cv2.imwrite of the coded PNG, and
reports the seconds of each stage. The bank is loaded as its main() does ((D, K, K, 3) npy moved
to (D, 3, K, K), depth layers linspace(0.5, 6, 27)). One warm-up capture on a 32x32 crop per
path first, so that PyTorch's one-time start-up is not charged to the frame.

Usage: codedvo_peer.py --peer-dir DIR --bank BANK.npy --rgb RGB.png --depth DEPTH.png
       --out-dir OUT [--depth-scale 5000] [--threads 2] [--paths linear,occlusion]
Prints one JSON object: {"torch": version, "threads": n, "<path>": {read_s, capture_s, write_s,
cpu_s}}; cpu_s is the process's CPU seconds (all threads) over the frame.
"""
import argparse
import json
import os
import sys
import time


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--peer-dir", required=True, help="folder holding coded_generator.py")
    parser.add_argument("--bank", required=True, help="PSF bank .npy, (D, K, K, 3) float32")
    parser.add_argument("--rgb", required=True, help="all-in-focus sRGB PNG")
    parser.add_argument("--depth", required=True, help="16-bit depth PNG, metres x depth-scale")
    parser.add_argument("--depth-scale", type=float, default=5000.0)
    parser.add_argument("--out-dir", required=True, help="receives <path>.png")
    parser.add_argument("--threads", type=int, default=2, help="torch.set_num_threads")
    parser.add_argument("--paths", default="linear,occlusion")
    return parser.parse_args()


def time_path(camera, args, out_path, cv2):
    start, cpu_start = time.perf_counter(), time.process_time()
    image = cv2.cvtColor(cv2.imread(args.rgb), cv2.COLOR_BGR2RGB)
    raw_depth = cv2.imread(args.depth, cv2.IMREAD_ANYCOLOR | cv2.IMREAD_ANYDEPTH)
    if raw_depth is None:
        raise SystemExit(f"codedvo_peer: {args.depth}: cannot read the depth PNG")
    metric_depth = raw_depth / args.depth_scale
    read = time.perf_counter()
    coded = camera.capture(image.astype("float32"), metric_depth)
    captured = time.perf_counter()
    cv2.imwrite(out_path, cv2.cvtColor(coded, cv2.COLOR_RGB2BGR))
    written = time.perf_counter()
    return {"read_s": read - start, "capture_s": captured - read, "write_s": written - captured,
            "cpu_s": time.process_time() - cpu_start}


def main():
    args = parse_args()
    sys.dont_write_bytecode = True  # No __pycache__ in the peer's (read-only) folder.
    sys.path.insert(0, os.path.abspath(args.peer_dir))
    import cv2
    import numpy as np
    import torch
    from coded_generator import Camera

    torch.set_num_threads(args.threads)
    psfs = torch.from_numpy(np.moveaxis(np.load(args.bank), -1, 1))
    depth_layers = torch.linspace(0.5, 6, psfs.shape[0])
    os.makedirs(args.out_dir, exist_ok=True)
    result = {"torch": torch.__version__, "threads": torch.get_num_threads()}
    for path in args.paths.split(","):
        if path not in ("linear", "occlusion"):
            raise SystemExit(f"codedvo_peer: unknown path '{path}' (linear, occlusion)")
        camera = Camera("phasecam-27", psfs, depth_layers, use_nonlinear=path == "occlusion")
        warm = np.full((32, 32, 3), 128, np.float32)
        camera.capture(warm, np.full((32, 32), 1.0, np.float64))
        result[path] = time_path(camera, args, os.path.join(args.out_dir, path + ".png"), cv2)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
