#!/usr/bin/python3
"""policy.py: the example pick policy as a persistent stream filter.

    examples/closedloop/policy.py [--null] [misbehaviour options]

Started once, it reads frames on standard input one after another (PNG, P5, P6, P7 PAM, PFM;
see eqstream.py) and, for each, prints one JSON line and flushes it before reading the next:

    {"pick":[x,y],"angle":radians,"eq_frame":N}

the action of ../policy/pick_policy.py (the same deliberately non-equivariant policy: the
topmost-leftmost pixel of the brightest object, its axis folded into [0, pi/2)), whose code it
imports. This is the protocol of `eq-check policy --stream` and of the closed loop
`eq-canon -t FIFO | policy.py | eq-uncanon -t FIFO` (eq(7), CLOSED LOOP). It exits 0 at the
end of its input, 2 (with a message) for a frame it cannot read. EQ_INSTRUCTION is ignored.

--null answers {"pick":[0,0],"angle":0.0} (and the echo) for every frame as soon as the
frame's last byte has been read, without decoding it: the policy that "answers at once" of the
benchmarks, whose step time is the cost of the stream itself.

--log-starts FILE appends one line to FILE when the policy starts (tests count the starts).

Each answer carries the stream protocol's frame echo, "eq_frame": N (eqstream.py); --no-echo
leaves it out, as a policy that does not know of it would.

To test what reads its answers, it can misbehave on purpose at frame N (1-based; each option
may be repeated):
  --extra-line-at N       print the answer to frame N twice (in one write: the lines arrive
                          together; with the echo, both say frame N)
  --no-line-at N          print nothing for frame N (and carry on with frame N+1)
  --garbage-at N          print a line that is not JSON for frame N
  --crash-at N[:HOW]      after reading frame N, die without answering: HOW is an exit status
                          (default 3) or a signal name such as SEGV or KILL
  --sleep-at N:SECONDS    sleep before answering frame N
"""

import argparse
import os
import signal
import sys
import time

here = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(os.path.dirname(here), "policy"))
import eqstream  # noqa: E402
import pick_policy  # noqa: E402

NULL_ACTION = {"pick": [0, 0], "angle": 0.0}


def frame_number(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("frames are numbered from 1, not %s" % text)
    return value


def crash_spec(text):
    number, _, how = text.partition(":")
    how = how or "3"
    if how.isdigit():
        return frame_number(number), ("status", int(how))
    name = how.upper() if how.upper().startswith("SIG") else "SIG" + how.upper()
    if not hasattr(signal, name):
        raise argparse.ArgumentTypeError("unknown signal %r" % how)
    return frame_number(number), ("signal", getattr(signal, name))


def sleep_spec(text):
    number, sep, seconds = text.partition(":")
    if not sep:
        raise argparse.ArgumentTypeError("expected N:SECONDS, not %r" % text)
    return frame_number(number), float(seconds)


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="policy.py", description="The example pick policy as a persistent stream filter.")
    parser.add_argument("--null", action="store_true",
                        help="answer a fixed action for each frame without decoding it")
    parser.add_argument("--log-starts", metavar="FILE", help="append a line to FILE at start")
    parser.add_argument("--no-echo", action="store_true",
                        help='leave the frame echo ("eq_frame") out of the answers')
    parser.add_argument("--extra-line-at", type=frame_number, action="append", default=[],
                        metavar="N")
    parser.add_argument("--no-line-at", type=frame_number, action="append", default=[],
                        metavar="N")
    parser.add_argument("--garbage-at", type=frame_number, action="append", default=[],
                        metavar="N")
    parser.add_argument("--crash-at", type=crash_spec, action="append", default=[],
                        metavar="N[:HOW]")
    parser.add_argument("--sleep-at", type=sleep_spec, action="append", default=[],
                        metavar="N:SECONDS")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    if args.log_starts:
        with open(args.log_starts, "a") as log:
            log.write("%d\n" % os.getpid())
    crashes, sleeps = dict(args.crash_at), dict(args.sleep_at)
    misbehaves = bool(crashes or sleeps or args.extra_line_at or args.no_line_at or
                      args.garbage_at)

    def act(frame):
        return NULL_ACTION if args.null else pick_policy.act(frame.image)

    if not misbehaves:
        return eqstream.serve(act, prog="policy.py", decode=not args.null, frames=True,
                              echo_frame=not args.no_echo)

    out = sys.stdout
    reader = eqstream.FrameReader(sys.stdin.buffer, decode=not args.null)
    try:
        for frame in reader:
            n = frame.number
            if n in crashes:
                kind, value = crashes[n]
                out.flush()
                if kind == "signal":
                    signal.signal(value, signal.SIG_DFL)
                    os.kill(os.getpid(), value)
                os._exit(value)
            if n in sleeps:
                time.sleep(sleeps[n])
            if n in args.no_line_at:
                continue
            if n in args.garbage_at:
                out.write("this is not JSON, frame %d\n" % n)
            else:
                answer = act(frame)
                if not args.no_echo:
                    answer = eqstream.with_frame_echo(answer, n)
                line = eqstream.action_line(answer) + "\n"
                out.write(line * 2 if n in args.extra_line_at else line)
            out.flush()
    except eqstream.StreamError as e:
        print("policy.py: %s" % e, file=sys.stderr)
        return 2
    except BrokenPipeError:
        print("policy.py: standard output was closed after %d frames" % reader.frames_read,
              file=sys.stderr)
        os.dup2(os.open(os.devnull, os.O_WRONLY), out.fileno())  # nothing left to flush
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
