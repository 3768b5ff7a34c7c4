#!/usr/bin/python3
"""lockstep.py: checks that a filter answers each input before the next one is sent.

    lockstep.py --expect frames:K|lines:K [--timeout S] PIECE... -- COMMAND [ARG...]

Each PIECE is a file whose bytes are one input (a frame, a line). COMMAND is started once; for
each piece in turn its bytes are written to COMMAND's standard input, which stays open, and K
output frames (png, pnm, pam or pfm, read with examples/closedloop/eqstream.py) or K lines must
come back on its standard output within the timeout before the next piece is sent. A filter
that waits for input n + 1 before it answers input n times out here. Exits 0 when every piece
was answered, 1 (naming the piece) when one was not.
"""

import argparse
import os
import queue
import subprocess
import sys
import threading

here = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(here)), "examples", "closedloop"))
import eqstream  # noqa: E402


def main():
    parser = argparse.ArgumentParser(prog="lockstep.py")
    parser.add_argument("--expect", required=True)
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("pieces", nargs="+")
    argv = sys.argv[1:]
    split = argv.index("--")
    args = parser.parse_args(argv[:split])
    command = argv[split + 1:]
    kind, _, count = args.expect.partition(":")
    child = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    answers = queue.Queue()

    def read_output():
        try:
            if kind == "frames":
                for _ in eqstream.read_frames(child.stdout, "the output", decode=False):
                    answers.put("frame")
            else:
                for _ in child.stdout:
                    answers.put("line")
        except eqstream.StreamError as e:
            answers.put("error: %s" % e)
        answers.put(None)

    threading.Thread(target=read_output, daemon=True).start()
    status = 0
    try:
        for n, piece in enumerate(args.pieces, 1):
            child.stdin.write(open(piece, "rb").read())
            child.stdin.flush()
            for _ in range(int(count)):
                try:
                    got = answers.get(timeout=args.timeout)
                except queue.Empty:
                    print("lockstep.py: input %d (%s) got no answer within %g s: the filter "
                          "waited for the next input" % (n, piece, args.timeout), file=sys.stderr)
                    return 1
                if got is None or got.startswith("error"):
                    print("lockstep.py: input %d (%s): the output ended (%s)" % (n, piece, got),
                          file=sys.stderr)
                    return 1
    finally:
        try:
            child.stdin.close()
        except BrokenPipeError:
            pass
        try:
            child.wait(timeout=args.timeout)
        except subprocess.TimeoutExpired:
            child.kill()
            status = 1
    if child.returncode != 0:
        print("lockstep.py: the filter exited with status %s" % child.returncode, file=sys.stderr)
        return 1
    return status


if __name__ == "__main__":
    sys.exit(main())
