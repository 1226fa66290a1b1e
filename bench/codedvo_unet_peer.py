#!/usr/bin/python3
"""The depth-net bench's peer: the released CodedVO U-Net (../shared/peers/codedvo/unet.py,
U_Net, run from there, not copied) under Debian's python3-torch, on the CPU.

infer: reads each coded PNG (cv2, BGR -> RGB, / 255), runs U_Net in eval mode under
       torch.no_grad(), batch 1, and writes the depth as a 16-bit PNG x 5000: what the released
       evaluate.py does per frame, plus the write that `codedvo predict` does too.
train: steps of the released trainer.py's loop on batches of `batch` frames (Adam, lr 1e-4,
       the released weighted_mse_loss with w = 2^(-0.3 d) over 0 < d <= 6 m).
Prints one JSON line: per-frame or per-step seconds, start-up seconds and peak RSS (MB).
"""
import argparse
import json
import os
import resource
import sys
import time

os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402


def load_rgb(path):
    image = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    scale = 65535.0 if image.dtype == np.uint16 else 255.0
    rgb = cv2.cvtColor(image, cv2.COLOR_BGR2RGB).astype(np.float32) / scale
    return torch.from_numpy(rgb).permute(2, 0, 1).unsqueeze(0)


def load_depth(path):
    depth = cv2.imread(path, cv2.IMREAD_UNCHANGED).astype(np.float32)
    if depth.ndim == 3:
        depth = depth[:, :, 0]
    return torch.from_numpy(np.nan_to_num(depth)).unsqueeze(0).unsqueeze(0)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=["infer", "train"])
    parser.add_argument("--peer-dir", required=True)
    parser.add_argument("--frames", nargs="+", required=True)
    parser.add_argument("--depths", nargs="*", default=[])
    parser.add_argument("--out", default="")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=3)
    parser.add_argument("--steps", type=int, default=3)
    args = parser.parse_args()
    start = time.perf_counter()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    sys.path.insert(0, args.peer_dir)
    from unet import U_Net, init_weights  # noqa: E402
    from config import weighted_mse_loss  # noqa: E402

    model = U_Net()
    init_weights(model)
    startup = time.perf_counter() - start
    times = []
    if args.mode == "infer":
        model.eval()
        os.makedirs(args.out, exist_ok=True)
        with torch.no_grad():
            for path in args.frames:
                t = time.perf_counter()
                depth = model(load_rgb(path))[0, 0].numpy()
                png = np.clip(np.round(depth * 5000.0), 0, 65535).astype(np.uint16)
                cv2.imwrite(os.path.join(args.out, os.path.basename(path)), png)
                times.append(time.perf_counter() - t)
    else:
        model.train()
        optimiser = torch.optim.Adam(model.parameters(), lr=1e-4)
        for step in range(args.steps):
            t = time.perf_counter()
            first = step * args.batch
            picks = [(first + i) % len(args.frames) for i in range(args.batch)]
            x = torch.cat([load_rgb(args.frames[i]) for i in picks])
            d = torch.cat([load_depth(args.depths[i]) for i in picks])
            valid = (d > 0) & (d <= 6.0)
            w = torch.where(valid, torch.pow(2.0, -0.3 * d), torch.zeros_like(d))
            optimiser.zero_grad()
            loss = weighted_mse_loss(model(x), d, w)
            loss.backward()
            optimiser.step()
            times.append(time.perf_counter() - t)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps({"seconds": times, "startup_s": startup, "peak_mb": peak_mb}))


if __name__ == "__main__":
    main()
