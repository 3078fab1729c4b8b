#!/usr/bin/env python3
"""Local accuracy of a trajectory against the truth, per stretch of frames.

Usage: bench/local_accuracy.py GT.txt EST.txt STEP SPAN [AT]
  GT.txt, EST.txt: TUM files (t tx ty tz qx qy qz qw, world_from_sensor), matched by timestamp
  STEP: frames apart (1: LiDAR frame to frame; 10: cameras 10 frames apart)
  SPAN: frames per stretch (500)
  AT: frames, comma-separated (a chunked run's seams, e.g. 95,185,...): also the error of the step
      from frame f-1 to f at each of them, where ownership passes from one chunk to the next
Prints, per stretch, the median error of the relative motion over STEP frames: translation (mm)
and rotation (deg). Absolute errors over a drive without a loop are bounded only by what it can
observe; these are the figures docs/long_recordings.md and BENCHMARKS.md quote.
"""
import math
import sys


def load(path):
    poses = {}
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            poses[round(v[0], 4)] = v[1:]
    return poses


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz]


def qinv(q):
    return [-q[0], -q[1], -q[2], q[3]]


def rotate(q, v):
    return qmul(qmul(q, [v[0], v[1], v[2], 0.0]), qinv(q))[:3]


def relative(a, b):  # a^-1 b as translation + quaternion
    t = [b[i] - a[i] for i in range(3)]
    return rotate(qinv(a[3:]), t) + qmul(qinv(a[3:]), b[3:])


def angle_deg(q):
    return 2 * math.degrees(math.acos(min(1.0, abs(q[3]))))


def main():
    gt, est = load(sys.argv[1]), load(sys.argv[2])
    step, span = int(sys.argv[3]), int(sys.argv[4])
    times = sorted(t for t in est if t in gt)
    for first in range(0, len(times), span):
        last = min(first + span, len(times))
        dt, dr = [], []
        for i in range(first, last - step):
            e = relative(est[times[i]], est[times[i + step]])
            g = relative(gt[times[i]], gt[times[i + step]])
            dt.append(math.dist(e[:3], g[:3]))
            dr.append(angle_deg(qmul(qinv(g[3:]), e[3:])))
        if not dt:
            continue
        dt.sort()
        dr.sort()
        print(f"frames {first}-{last - 1}: median {1000 * dt[len(dt) // 2]:.2f} mm / {dr[len(dr) // 2]:.4f} deg")
    for f in (int(x) for x in sys.argv[5].split(',')) if len(sys.argv) > 5 else []:
        if not 0 < f < len(times):
            continue
        e = relative(est[times[f - 1]], est[times[f]])
        g = relative(gt[times[f - 1]], gt[times[f]])
        print(f"step {f - 1}-{f}: {1000 * math.dist(e[:3], g[:3]):.1f} mm / {angle_deg(qmul(qinv(g[3:]), e[3:])):.3f} deg")


if __name__ == '__main__':
    main()
