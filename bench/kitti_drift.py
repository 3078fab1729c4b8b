#!/usr/bin/env python3
"""Drift as KITTI's odometry benchmark measures it: translation (%) and rotation (deg / 100 m).

Usage: bench/kitti_drift.py GT.txt EST.txt [LENGTHS]
  GT.txt, EST.txt: TUM files (t tx ty tz qx qy qz qw, world_from_sensor), matched by timestamp
  LENGTHS: segment lengths in metres, comma-separated (default 100,200,...,800; lengths longer than
           the drive are skipped)
For every 10th frame as a start and every length, the segment ends at the first frame whose
distance along the true path from the start reaches the length; its error is the relative pose of
the estimate against the truth's over the segment, translation divided by the length and
rotation (deg) per 100 m. Prints the means per length and over all segments (devkit's
evaluate_odometry: step 10, lengths 100-800 m).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from local_accuracy import load, relative, qmul, qinv, angle_deg  # noqa: E402


def main():
    gt, est = load(sys.argv[1]), load(sys.argv[2])
    lengths = [float(x) for x in sys.argv[3].split(',')] if len(sys.argv) > 3 else [100.0 * k for k in range(1, 9)]
    times = sorted(t for t in est if t in gt)
    dist = [0.0]
    for a, b in zip(times, times[1:]):
        dist.append(dist[-1] + math.dist(gt[a][:3], gt[b][:3]))
    per_length = {L: [] for L in lengths}
    for i in range(0, len(times), 10):
        for L in lengths:
            j = next((k for k in range(i, len(times)) if dist[k] - dist[i] >= L), None)
            if j is None:
                continue
            g = relative(gt[times[i]], gt[times[j]])
            e = relative(est[times[i]], est[times[j]])
            t_err = math.dist(g[:3], e[:3]) / L
            r_err = angle_deg(qmul(qinv(g[3:]), e[3:])) / L * 100
            per_length[L].append((t_err, r_err))
    everything = []
    for L in lengths:
        errs = per_length[L]
        if not errs:
            continue
        everything += errs
        print(f"{L:.0f} m: {100 * sum(e[0] for e in errs) / len(errs):.3f} %, "
              f"{sum(e[1] for e in errs) / len(errs):.4f} deg/100 m ({len(errs)} segments)")
    if everything:
        print(f"all: {100 * sum(e[0] for e in everything) / len(everything):.3f} %, "
              f"{sum(e[1] for e in everything) / len(everything):.4f} deg/100 m ({len(everything)} segments)")


if __name__ == '__main__':
    main()
