#!/usr/bin/python3
"""driver.py: plays a top-down pick environment in a closed loop with a policy command.

    examples/closedloop/driver.py [options] -- COMMAND [ARG...]

COMMAND is started once (without a shell; use `bash -c '...'` for a pipeline, e.g.
`eq-canon -g C4 -o pam -t rec | policy | eq-uncanon -t rec -s pick.schema.json`). At each step
the driver renders the scene as one frame (--format png or pam, --size pixels a side, RGB),
writes it to COMMAND's standard input, waits for ONE line on COMMAND's standard output, reads
it as a JSON action {"pick":[x,y], "angle":radians} in the frame's pixels (x = column, y = row,
angle counter-clockwise as displayed), applies it, and goes on, --steps times. Then it closes
COMMAND's standard input and waits for COMMAND to exit.

The environment (deterministic for a --seed; the same actions give the same frames):
  - a textured wooden table (examples/scenes/make_scenes.py's table), 96 x 96 world units,
    drawn at --size pixels a side, the world's unit square scaled to the pixels
  - a bright L-shaped block of random arm lengths, thickness, position and orientation, and a
    dimmer disc (a distractor) elsewhere
  - a pick whose point lands inside the block takes it: a new block (and distractor) spawns
    from the random generator; a pick that misses nudges the block: it moves 4 units along
    the action's angle and turns by a tenth of it, staying on the table.

Any of these ends the run with a message naming the step on stderr, and exit status 2:
  - no line within --timeout seconds (from the frame's first byte written to the line's end);
    COMMAND's process group is then killed
  - COMMAND closes its standard output or stops reading its standard input
  - a line that is not a JSON object with "pick": [x, y] (finite numbers) and, if present, a
    numeric "angle"
  - a second line for one step: found when it came with the answer, or is there when the next
    frame is due, or at the end (all output after the last answer is an error)
  - COMMAND exits with a non-zero status or a signal after its standard input is closed, or
    does not exit within --timeout seconds.

--save DIR writes DIR/frames.<format> (every frame sent, concatenated) and DIR/actions.jsonl
(every line received, verbatim), so the same frames can be run through a batch pipeline and
compared; --stats FILE writes the per-step round-trip times in nanoseconds (from just before
the frame's first byte is written to the answer's last byte read) and their summary as JSON.
Files are written whole, at the end of a successful run, or not at all. The summary line on
stderr gives the steps, picks and the median and 99th percentile of the step time in ms
(the first --warmup steps are left out of the figures, not of the run).

Only numpy and the standard library are needed.
"""

import argparse
import errno
import fcntl
import json
import math
import os
import select
import signal
import subprocess
import sys
import time

import numpy as np

here = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(os.path.dirname(here), "scenes"))
import eqstream  # noqa: E402
import make_scenes  # noqa: E402

PROG = "driver.py"
WORLD = 96.0         # the table's side in world units
MAX_LINE = 1 << 20   # bytes of one answer
F_SETPIPE_SZ = 1031  # Linux fcntl: the pipe's capacity


class RunError(Exception):
    """Ends the run: the message names the step."""


class PickScene:
    """The environment: one L-shaped block and a distractor disc on a table."""

    def __init__(self, seed, size):
        self.rng = np.random.default_rng(seed)
        self.size = size
        self.scale = size / WORLD
        self.table = make_scenes.table(size, size, np.random.default_rng(seed + 1))
        # The world position of every pixel centre.
        y, x = np.mgrid[0:size, 0:size].astype(np.float64)
        self.world_x = (x + 0.5) / self.scale
        self.world_y = (y + 0.5) / self.scale
        self.picks = 0
        self.spawn()

    def spawn(self):
        rng = self.rng
        self.cx, self.cy = rng.uniform(22.0, WORLD - 22.0, 2)
        self.degrees = rng.uniform(0.0, 360.0)
        self.length = rng.uniform(14.0, 26.0)     # the long arm, along u
        self.height = rng.uniform(12.0, 22.0)     # the short arm, along v
        self.thickness = rng.uniform(5.0, 8.0)
        for _ in range(100):  # the distractor, away from the block
            dx, dy = rng.uniform(10.0, WORLD - 10.0, 2)
            if math.hypot(dx - self.cx, dy - self.cy) > 30.0:
                break
        self.distractor = (dx, dy)
        self.shade_seed = int(rng.integers(1 << 31))

    def inside(self, x, y):
        """Whether world points (x, y) (arrays or numbers) lie on the block."""
        t = math.radians(self.degrees)
        dx, dy = np.asarray(x) - self.cx, np.asarray(y) - self.cy
        # Into the block's frame: undo its counter-clockwise turn as displayed (y down).
        u = math.cos(t) * dx - math.sin(t) * dy
        v = math.sin(t) * dx + math.cos(t) * dy
        half_l, half_h, w = self.length / 2, self.height / 2, self.thickness
        long_arm = (u >= -half_l) & (u < half_l) & (v >= half_h - w) & (v < half_h)
        short_arm = (u >= -half_l) & (u < -half_l + w) & (v >= -half_h) & (v < half_h)
        return long_arm | short_arm

    def render(self):
        """The observation: size x size x 3 uint8."""
        image = self.table.copy()
        dx, dy = self.distractor
        disc = (self.world_x - dx) ** 2 + (self.world_y - dy) ** 2 <= 6.0 ** 2
        image[disc] = make_scenes.DISTRACTOR
        mask = self.inside(self.world_x, self.world_y)
        shade = np.random.default_rng(self.shade_seed).integers(-2, 3, size=(int(mask.sum()), 1))
        image[mask] = make_scenes.BLOCK + shade
        return np.clip(np.round(image), 0, 255).astype(np.uint8)

    def apply(self, pick, angle):
        """Executes a pick at pixel `pick` with gripper angle `angle`; True when it took the
        block."""
        x, y = (pick[0] + 0.5) / self.scale, (pick[1] + 0.5) / self.scale
        if bool(self.inside(x, y)):
            self.picks += 1
            self.spawn()
            return True
        self.cx = min(max(self.cx + 4.0 * math.cos(angle), 16.0), WORLD - 16.0)
        self.cy = min(max(self.cy - 4.0 * math.sin(angle), 16.0), WORLD - 16.0)
        self.degrees = (self.degrees + math.degrees(angle) / 10.0) % 360.0
        return False


def parse_action(line):
    """(pick, angle) from one answer line; raises ValueError saying what is wrong."""
    try:
        action = json.loads(line)
    except (ValueError, UnicodeDecodeError) as e:
        raise ValueError("not JSON (%s)" % e) from None
    if not isinstance(action, dict):
        raise ValueError("not a JSON object")
    pick = action.get("pick")
    if (not isinstance(pick, list) or len(pick) != 2 or
            not all(isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                    for c in pick)):
        raise ValueError('its "pick" is not [x, y] of two finite numbers')
    angle = action.get("angle", 0.0)
    if isinstance(angle, bool) or not isinstance(angle, (int, float)) or not math.isfinite(angle):
        raise ValueError('its "angle" is not a finite number')
    return pick, float(angle)


def shown(data, limit=80):
    text = data.decode("utf-8", "replace")
    text = "".join(c if c.isprintable() else "?" for c in text)
    return repr(text if len(text) <= limit else text[:limit] + "...")


class Command:
    """COMMAND, started once in its own process group, with pipes on stdin and stdout."""

    def __init__(self, argv, timeout, frame_bytes):
        self.argv, self.timeout = argv, timeout
        try:
            self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         start_new_session=True)
        except OSError as e:
            raise RunError("cannot start %s: %s" % (shown(" ".join(argv).encode()), e))
        self.fd_in, self.fd_out = self.proc.stdin.fileno(), self.proc.stdout.fileno()
        try:  # one frame fits in the pipe, when the system allows it
            fcntl.fcntl(self.fd_in, F_SETPIPE_SZ, min(max(frame_bytes, 65536), 1 << 20))
        except OSError:
            pass
        os.set_blocking(self.fd_in, False)
        self.pending = bytearray()  # bytes read after the last answer
        self.eof = False

    def status_text(self, wait=1.0):
        try:
            code = self.proc.wait(wait)
        except subprocess.TimeoutExpired:
            return "it is still running"
        if code < 0:
            return "it was killed by signal %d (%s)" % (-code, signal.Signals(-code).name)
        return "it exited with status %d" % code

    def kill(self):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except OSError:
                pass
        self.proc.wait()

    def _read_available(self):
        try:
            data = os.read(self.fd_out, 65536)
        except BlockingIOError:
            return
        if not data:
            self.eof = True
        self.pending += data
        if len(self.pending) > MAX_LINE and b"\n" not in self.pending:
            raise RunError("COMMAND printed a line longer than %d bytes" % MAX_LINE)

    def step(self, number, frame):
        """Sends one frame, returns (answer line, round-trip ns)."""
        poller = select.poll()
        poller.register(self.fd_out, select.POLLIN)
        if poller.poll(0):  # what came after the last answer, before this frame is sent
            self._read_available()
        if b"\n" in self.pending:
            raise RunError("step %d: COMMAND printed %s before it was sent frame %d (a second "
                           "line for step %d?)" % (number, shown(self.pending.split(b"\n")[0]),
                                                  number, number - 1))
        if self.eof:
            raise RunError("step %d: COMMAND closed its standard output before frame %d was "
                           "sent; %s" % (number, number, self.status_text()))
        view, written = memoryview(frame), 0
        start = time.perf_counter_ns()
        deadline = start + int(self.timeout * 1e9)
        poller.register(self.fd_in, select.POLLOUT)
        while True:
            if written < len(view):
                try:
                    written += os.write(self.fd_in, view[written:])
                except BlockingIOError:
                    pass
                except BrokenPipeError:
                    raise RunError("step %d: COMMAND stopped reading its standard input after "
                                   "%d of the frame's %d bytes; %s"
                                   % (number, written, len(view), self.status_text())) from None
                if written == len(view):
                    poller.unregister(self.fd_in)
            end = self.pending.find(b"\n")
            if end >= 0:
                now = time.perf_counter_ns()
                if written < len(view):
                    raise RunError("step %d: COMMAND answered %s before it read the whole frame "
                                   "(%d of %d bytes)" % (number, shown(self.pending[:end]),
                                                         written, len(view)))
                line = bytes(self.pending[:end])
                del self.pending[:end + 1]
                if b"\n" in self.pending:
                    raise RunError("step %d: COMMAND printed two lines for frame %d: %s, then %s"
                                   % (number, number, shown(line),
                                      shown(self.pending.split(b"\n")[0])))
                return line, now - start
            if self.eof:
                raise RunError("step %d: COMMAND closed its standard output without answering "
                               "frame %d%s; %s" % (number, number,
                                                   " (after printing %s)" % shown(self.pending)
                                                   if self.pending else "", self.status_text()))
            left = deadline - time.perf_counter_ns()
            if left <= 0:
                self.kill()
                raise RunError("step %d: COMMAND gave no answer to frame %d within %g s; its "
                               "process group was killed" % (number, number, self.timeout))
            for fd, events in poller.poll(max(1, left // 1000000)):
                if fd == self.fd_out:
                    self._read_available()
                elif events & (select.POLLERR | select.POLLHUP) and written < len(view):
                    raise RunError("step %d: COMMAND closed its standard input after %d of the "
                                   "frame's %d bytes; %s" % (number, written, len(view),
                                                             self.status_text()))

    def finish(self, steps):
        """Closes COMMAND's stdin and waits for it to exit 0 without printing more."""
        self.proc.stdin.close()
        deadline = time.monotonic() + self.timeout
        os.set_blocking(self.fd_out, False)
        while not self.eof:
            left = deadline - time.monotonic()
            if left <= 0:
                self.kill()
                raise RunError("after the last step (%d), COMMAND did not close its standard "
                               "output within %g s of the end of its input; its process group "
                               "was killed" % (steps, self.timeout))
            if select.select([self.fd_out], [], [], left)[0]:
                self._read_available()
        if self.pending.strip():
            self.kill()
            raise RunError("after the last step (%d), COMMAND printed more: %s (more lines than "
                           "frames)" % (steps, shown(self.pending.split(b"\n")[0])))
        try:
            code = self.proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            self.kill()
            raise RunError("after the last step (%d), COMMAND did not exit within %g s of the "
                           "end of its input; its process group was killed"
                           % (steps, self.timeout)) from None
        if code != 0:
            raise RunError("after the last step (%d), COMMAND %s" % (steps, self.status_text()[3:]))


def percentile(sorted_values, q):
    """The nearest-rank q-th percentile of a sorted list."""
    rank = max(1, math.ceil(q / 100.0 * len(sorted_values)))
    return sorted_values[rank - 1]


def write_whole(path, data):
    """Writes `data` (bytes) to `path` through a temporary name: the file is whole or absent."""
    temporary = "%s.tmp%d" % (path, os.getpid())
    with open(temporary, "wb") as out:
        out.write(data)
    os.replace(temporary, path)


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, usage="%(prog)s [options] -- COMMAND [ARG...]",
        description="Plays a pick environment in a closed loop with COMMAND (see the source's "
                    "documentation).")
    parser.add_argument("--steps", type=int, default=100, help="steps to play (default 100)")
    parser.add_argument("--size", type=int, default=96, help="frame side in pixels (default 96)")
    parser.add_argument("--format", choices=("png", "pam"), default="png",
                        help="frame format (default png)")
    parser.add_argument("--seed", type=int, default=1, help="the environment's seed (default 1)")
    parser.add_argument("--timeout", type=float, default=10.0,
                        help="seconds per step, and for COMMAND to exit at the end (default 10)")
    parser.add_argument("--save", metavar="DIR", help="write DIR/frames.FORMAT, DIR/actions.jsonl")
    parser.add_argument("--stats", metavar="FILE", help="write the step times as JSON")
    parser.add_argument("--warmup", type=int, default=0,
                        help="steps left out of the timing figures (default 0)")
    parser.add_argument("command", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.command[:1] == ["--"]:
        args.command = args.command[1:]
    if not args.command:
        parser.error("no COMMAND after --")
    if args.steps < 1 or args.size < 8 or args.timeout <= 0 or not 0 <= args.warmup < args.steps:
        parser.error("bad value: --steps %d, --size %d, --timeout %g, --warmup %d (steps >= 1, "
                     "size >= 8, timeout > 0, 0 <= warmup < steps)"
                     % (args.steps, args.size, args.timeout, args.warmup))
    return args


def run(args):
    scene = PickScene(args.seed, args.size)
    frames, lines, times = [], [], []
    command = Command(args.command, args.timeout, args.size * args.size * 3 + 100)
    try:
        for number in range(1, args.steps + 1):
            frame = eqstream.encode(scene.render(), args.format)
            line, elapsed = command.step(number, frame)
            try:
                pick, angle = parse_action(line)
            except ValueError as e:
                raise RunError("step %d: COMMAND answered %s, which is not an action: %s"
                               % (number, shown(line), e)) from None
            scene.apply(pick, angle)
            times.append(elapsed)
            if args.save:
                frames.append(frame)
                lines.append(line)
        command.finish(args.steps)
    except BaseException:
        command.kill()
        raise
    timed = sorted(times[args.warmup:])
    summary = {"steps": args.steps, "picks": scene.picks, "format": args.format,
               "size": args.size, "seed": args.seed, "warmup": args.warmup,
               "command": args.command,
               "median_ms": percentile(timed, 50) / 1e6, "p99_ms": percentile(timed, 99) / 1e6,
               "round_trip_ns": times}
    if args.save:
        os.makedirs(args.save, exist_ok=True)
        write_whole(os.path.join(args.save, "frames." + args.format), b"".join(frames))
        write_whole(os.path.join(args.save, "actions.jsonl"), b"".join(l + b"\n" for l in lines))
    if args.stats:
        write_whole(args.stats, (json.dumps(summary) + "\n").encode())
    print("%s: %d steps, %d picks, step time median %.3f ms, p99 %.3f ms"
          % (PROG, args.steps, scene.picks, summary["median_ms"], summary["p99_ms"]),
          file=sys.stderr)


def main(argv=None):
    args = parse_args(argv)
    try:
        run(args)
    except RunError as e:
        print("%s: %s" % (PROG, e), file=sys.stderr)
        return 2
    except OSError as e:
        if e.errno == errno.ENOSPC or e.filename:
            print("%s: %s" % (PROG, e), file=sys.stderr)
            return 2
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main())
