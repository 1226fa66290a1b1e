#!/usr/bin/python3
"""Golden numbers for tests/evaluator/evo_agreement_test.cc.

Writes a small ground-truth / estimate pair in TUM form and scores it the way evo does
(evo/core/sync.py associate_trajectories, evo/core/geometry.py umeyama_alignment, evo_ape
translation part with numpy statistics), re-implemented here from those algorithms with numpy
(Debian python3-numpy); evo itself is not installable offline. Run: /usr/bin/python3 evo_reference.py
"""
import math
import numpy as np


def tum_text(stamps, positions, quats):
    return "".join(
        "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n" % ((t,) + tuple(p) + tuple(q))
        for t, p, q in zip(stamps, positions, quats))


def parse(text):
    rows = np.array([[float(v) for v in l.split()] for l in text.splitlines()])
    return rows[:, 0], rows[:, 1:4], rows[:, 4:8]


def matching_time_indices(stamps_1, stamps_2, max_diff, offset_2=0.0):
    idx1, idx2 = [], []
    stamps_2 = stamps_2 + offset_2
    for i1, s1 in enumerate(stamps_1):
        diffs = np.abs(stamps_2 - s1)
        i2 = int(np.argmin(diffs))
        if diffs[i2] <= max_diff:
            idx1.append(i1)
            idx2.append(i2)
    return idx1, idx2


def associate(t_ref, t_est, max_diff):
    snd_longer = len(t_est) > len(t_ref)
    if snd_longer:
        i_short, i_long = matching_time_indices(t_ref, t_est, max_diff)
        return i_short, i_long
    i_short, i_long = matching_time_indices(t_est, t_ref, max_diff)
    return i_long, i_short


def umeyama(x, y, with_scale):
    m, n = x.shape
    mean_x = x.mean(axis=1)
    mean_y = y.mean(axis=1)
    sigma_x = 1.0 / n * (np.linalg.norm(x - mean_x[:, np.newaxis]) ** 2)
    outer_sum = np.zeros((m, m))
    for i in range(n):
        outer_sum += np.outer((y[:, i] - mean_y), (x[:, i] - mean_x))
    cov_xy = np.multiply(1.0 / n, outer_sum)
    u, d, v = np.linalg.svd(cov_xy)
    s = np.eye(m)
    if np.linalg.det(u) * np.linalg.det(v) < 0.0:
        s[m - 1, m - 1] = -1
    r = u.dot(s).dot(v)
    c = 1 / sigma_x * np.trace(np.diag(d).dot(s)) if with_scale else 1.0
    t = mean_y - np.multiply(c, r.dot(mean_x))
    return r, t, c


def ape(p_ref, p_est, mode):
    if mode == "none":
        aligned = p_est
        c = 1.0
    else:
        r, t, c = umeyama(p_est.T, p_ref.T, mode == "sim3")
        aligned = (c * (r @ p_est.T)).T + t
    e = np.linalg.norm(p_ref - aligned, axis=1)
    return dict(rmse=math.sqrt(np.mean(e ** 2)), mean=np.mean(e), median=np.median(e),
                std=np.std(e), min=np.min(e), max=np.max(e), sse=np.sum(e ** 2), scale=c)


def main():
    n = 25
    t_ref = 100.0 + np.arange(n) / 30.0
    p_ref = np.stack([np.sin(0.3 * np.arange(n)), 0.2 * np.cos(0.5 * np.arange(n)),
                      0.05 * np.arange(n)], axis=1)
    q_ref = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    angle = 0.7
    rot = np.array([[math.cos(angle), 0, math.sin(angle)], [0, 1, 0],
                    [-math.sin(angle), 0, math.cos(angle)]])
    noise = 0.01 * np.stack([np.sin(1.7 * np.arange(n) + k) for k in range(3)], axis=1)
    p_est = (0.8 * (rot @ p_ref.T)).T + np.array([1.0, -2.0, 0.5]) + noise
    jitter = 0.003 * np.sin(2.3 * np.arange(n))
    keep = [i for i in range(n) if i != 7]
    t_est = (t_ref + jitter)[keep]
    gt_text = tum_text(t_ref, p_ref, q_ref)
    est_text = tum_text(t_est, p_est[keep], q_ref[keep])
    t_g, p_g, _ = parse(gt_text)
    t_e, p_e, _ = parse(est_text)
    i_ref, i_est = associate(t_g, t_e, 0.02)
    print("GT:\n" + gt_text + "EST:\n" + est_text)
    print("pairs", len(i_ref))
    for mode in ("se3", "sim3", "none"):
        print(mode, {k: "%.15g" % v for k, v in ape(p_g[i_ref], p_e[i_est], mode).items()})


main()
