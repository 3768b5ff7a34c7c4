#!/usr/bin/python3
"""fake_policy.py: a stand-in policy for the tabletop's tests, on the stream protocol.

    fake_policy.py [--garbage-at N] [--crash-at N] [--sleep-at N:S] [--extra-line-at N]
                   [--log-starts FILE]

For each frame (read with eqstream.py) it answers a valid action that does nothing useful
({"pick": [1, 1], "place": [1, 1], "yaw": 0.0}: a corner of the table, where no block lies). Its
frames are numbered from 1 over its whole life, so "at N" counts frames since it started:
  --garbage-at N     answers a line that is not JSON to frame N
  --missing-at N     answers {"pick": [1, 1]} (no place, no yaw) to frame N
  --crash-at N       exits with status 3 after reading frame N, without answering
  --sleep-at N:S     sleeps S seconds before answering frame N
  --extra-line-at N  answers frame N twice
  --log-starts FILE  appends a line to FILE when it starts (the tests count restarts)
  --once FILE        misbehave only in the first life: when FILE exists at the start, behave
                     (the first start makes it), so that a restarted policy answers well
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "closedloop"))
import eqstream  # noqa: E402

ACTION = '{"pick":[1,1],"place":[1,1],"yaw":0.0}'


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--garbage-at", type=int, default=0)
    ap.add_argument("--missing-at", type=int, default=0)
    ap.add_argument("--crash-at", type=int, default=0)
    ap.add_argument("--sleep-at", default="0:0")
    ap.add_argument("--extra-line-at", type=int, default=0)
    ap.add_argument("--log-starts")
    ap.add_argument("--once")
    args = ap.parse_args()
    if args.once:
        if os.path.exists(args.once):
            args.garbage_at = args.missing_at = args.crash_at = args.extra_line_at = 0
            args.sleep_at = "0:0"
        else:
            open(args.once, "w").close()
    if args.log_starts:
        with open(args.log_starts, "a") as f:
            f.write("%d\n" % os.getpid())
    sleep_at, seconds = (float(x) for x in args.sleep_at.split(":"))
    for frame in eqstream.FrameReader(sys.stdin.buffer, decode=False):
        n = frame.number
        if n == args.crash_at:
            os._exit(3)
        if n == sleep_at:
            time.sleep(seconds)
        if n == args.garbage_at:
            line = "this is not an action"
        elif n == args.missing_at:
            line = '{"pick":[1,1]}'
        else:
            line = ACTION
        sys.stdout.write((line + "\n") * (2 if n == args.extra_line_at else 1))
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
