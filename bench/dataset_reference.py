#!/usr/bin/python3
"""The inputs of bench/dataset.sh, and the Python way of doing eq-dataset's job on them.

  dataset_reference.py make PYDIR DIR [DEMOS STEPS SIDE SHARDS]
      DIR/libero.hdf5, a LIBERO-layout file (h5py's defaults, contiguous, as LIBERO's
      create_dataset.py writes): DEMOS demos (50) of STEPS steps (150), each with two SIDE x SIDE
      RGB cameras (128), actions (T x 7), obs/ee_pos, obs/ee_ori, obs/gripper_states,
      obs/joint_states, states, rewards, dones and LIBERO's attributes; and DIR/rlds/, the same
      content as RLDS episodes in SHARDS (4) TFRecord shards (PNG steps, as tfds writes LIBERO's
      RLDS set), with dataset_info.json and features.json. PYDIR holds the Python modules protoc
      made from lib/eq/dataset/proto (tf.train.Example).
  dataset_reference.py hdf5 IN OUT [-j N]
      eq-dataset hdf5 -i obs/agentview_rgb -i obs/eye_in_hand_rgb -s libero_hdf5_step.schema.json
      done with h5py, numpy and OpenCV's Python module: OUT a copy of IN (h5py's copy of every
      object), each demo's images canonical (bench/reference.py's C4 orbit and moment scorer on
      the agent view; the wrist view turned alike), its actions in the canonical frame, its
      transform records in eq_transforms and in OUT.eq.jsonl.
  dataset_reference.py rlds PYDIR OUTDIR SHARD... [-j N]
      eq-dataset rlds -i steps/observation/image -i steps/observation/wrist_image -s
      libero_step.schema.json: each shard read with its framing and CRCs checked (python3-crc32c),
      every Example parsed, its two image lists decoded (cv2.imdecode), canonicalized, encoded
      as PNG (cv2.imencode), its actions mapped, and written to OUTDIR/NAME with correct CRCs,
      records to OUTDIR/NAME.eq.jsonl.

-j N runs N worker processes (multiprocessing, one demo or episode per job, outputs in input
order); every process runs OpenCV on one thread. The work alone (imports excluded) is printed
on stderr.
"""
import json
import os
import struct
import sys
import time

import cv2
import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference import canonicalize  # noqa: E402  (bench/reference.py: orbit and scorer)

cv2.setNumThreads(1)

IMAGES = ("obs/agentview_rgb", "obs/eye_in_hand_rgb")
RLDS_IMAGES = ("steps/observation/image", "steps/observation/wrist_image")


# ---------------------------------------------------------------------------------------------
# The inputs.

def demo_scenes(rng, steps, side):
    """Two cameras of a table with three objects that drift across it: smooth rendered-looking
    frames with a little sensor noise (from a bank of noise frames), no symmetry (no ties)."""
    y, x = np.mgrid[0:side, 0:side].astype(np.float32)
    table = np.stack([90 + 40 * y / side, 70 + 30 * x / side, 50 + 0 * x], axis=2)
    noise = rng.normal(0, 2.0, (7, side, side, 3)).astype(np.float32)
    cams = []
    for _ in range(2):
        start = rng.uniform(0.15, 0.85, (3, 2)) * side
        drift = rng.uniform(-0.3, 0.3, (3, 2)) * side / steps
        colours = rng.uniform(60, 200, (3, 3)).astype(np.float32)
        radii = rng.uniform(0.06, 0.14, 3) * side
        frames = np.empty((steps, side, side, 3), np.uint8)
        for t in range(steps):
            img = table + noise[t % len(noise)]
            for (cx, cy), (dx, dy), colour, r in zip(start, drift, colours, radii):
                gx = np.exp(-(x[0] - cx - t * dx) ** 2 / (2 * r * r))
                gy = np.exp(-(y[:, 0] - cy - t * dy) ** 2 / (2 * r * r))
                img += np.outer(gy, gx)[..., None] * colour
            np.clip(img, 0, 255, out=img)
            frames[t] = img
        cams.append(frames)
    return cams


def crc32c(data):
    import crc32c as c
    return c.crc32c(data)


def masked_crc(data):
    crc = crc32c(data)
    return ((((crc >> 15) | (crc << 17)) & 0xFFFFFFFF) + 0xA282EAD8) & 0xFFFFFFFF


def frame(record):
    header = struct.pack("<Q", len(record))
    return (header + struct.pack("<I", masked_crc(header)) + record +
            struct.pack("<I", masked_crc(record)))


def read_records(path):
    with open(path, "rb") as f:
        raw = f.read()
    pos, index = 0, 0
    while pos < len(raw):
        if pos + 12 > len(raw):
            raise SystemExit(f"{path}: record {index} is cut short")
        header = raw[pos:pos + 8]
        (length,) = struct.unpack_from("<Q", raw, pos)
        if struct.unpack_from("<I", raw, pos + 8)[0] != masked_crc(header):
            raise SystemExit(f"{path}: record {index} has a bad length CRC")
        data = raw[pos + 12:pos + 12 + length]
        if len(data) != length or pos + 16 + length > len(raw):
            raise SystemExit(f"{path}: record {index} is cut short")
        if struct.unpack_from("<I", raw, pos + 12 + length)[0] != masked_crc(data):
            raise SystemExit(f"{path}: record {index} has a bad data CRC")
        yield data
        pos += 16 + length
        index += 1


def make(pydir, out, demos=50, steps=150, side=128, shards=4):
    import h5py
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    rng = np.random.default_rng(19)
    os.makedirs(out + "/rlds", exist_ok=True)
    episodes = []
    with h5py.File(out + "/libero.hdf5", "w") as f:
        data = f.create_group("data")
        data.attrs["env_name"] = "libero_bench"
        data.attrs["problem_info"] = json.dumps({"language_instruction": "put the bowl away"})
        data.attrs["env_args"] = json.dumps({"type": 1, "env_kwargs": {"camera_heights": side}})
        data.attrs["num_demos"] = demos
        data.attrs["total"] = demos * steps
        for i in range(demos):
            g = data.create_group(f"demo_{i}")
            g.attrs["num_samples"] = steps
            g.attrs["model_file"] = "<mujoco model=\"bench\"/>"
            g.attrs["init_state"] = rng.normal(size=40)
            agent, wrist = demo_scenes(rng, steps, side)
            actions = rng.uniform(-1, 1, (steps, 7))
            actions[:, 6] = rng.choice([-1.0, 1.0], steps)
            actions = actions.astype(np.float32).astype(np.float64)
            state = rng.normal(size=(steps, 8)).astype(np.float32)
            g["actions"] = actions
            g["obs/agentview_rgb"] = agent
            g["obs/eye_in_hand_rgb"] = wrist
            g["obs/ee_pos"] = rng.normal(size=(steps, 3))
            g["obs/ee_ori"] = rng.normal(size=(steps, 3))
            g["obs/gripper_states"] = rng.normal(size=(steps, 2))
            g["obs/joint_states"] = rng.normal(size=(steps, 7))
            g["states"] = rng.normal(size=(steps, 40))
            g["rewards"] = np.eye(1, steps, steps - 1, dtype=np.uint8)[0]
            g["dones"] = np.eye(1, steps, steps - 1, dtype=np.uint8)[0]
            ex = pb.Example()
            feature = ex.features.feature
            for key, frames in zip(RLDS_IMAGES, (agent, wrist)):
                feature[key].bytes_list.value.extend(
                    cv2.imencode(".png", np.ascontiguousarray(im[:, :, ::-1]))[1].tobytes()
                    for im in frames)
            feature["steps/action"].float_list.value.extend(actions.ravel().tolist())
            feature["steps/observation/state"].float_list.value.extend(state.ravel().tolist())
            feature["steps/is_first"].int64_list.value.extend([1] + [0] * (steps - 1))
            feature["steps/is_last"].int64_list.value.extend([0] * (steps - 1) + [1])
            feature["steps/language_instruction"].bytes_list.value.extend(
                [b"put the bowl away"] * steps)
            feature["episode_metadata/file_path"].bytes_list.value.append(
                f"demo_{i}.hdf5".encode())
            episodes.append(ex.SerializeToString())
        f.create_dataset("mask/train", data=np.array([f"demo_{i}".encode() for i in range(demos)]))
    lengths = []
    for s in range(shards):
        mine = episodes[s::shards]
        lengths.append(str(len(mine)))
        with open(f"{out}/rlds/libero_bench-train.tfrecord-{s:05d}-of-{shards:05d}", "wb") as f:
            for record in mine:
                f.write(frame(record))
    with open(out + "/rlds/dataset_info.json", "w") as f:
        json.dump({"name": "libero_bench", "version": "1.0.0",
                   "splits": [{"name": "train", "shardLengths": lengths}]}, f)
    with open(out + "/rlds/features.json", "w") as f:
        f.write('{"featuresDict": {"features": {"steps": {}}}}\n')


# ---------------------------------------------------------------------------------------------
# The job.

def canonical_actions(actions, element):
    """LIBERO's step action in the canonical frame of a C4 element (libero_step.schema.json:
    pixel_to_world [[1, 0], [0, -1]], so np.rot90 by k is a world turn of k * 90 degrees about
    +z), for the position delta and the axis-angle delta; z and the gripper stay."""
    a = np.array(actions, np.float64)
    for _ in range(element % 4):
        a = np.array([-a[1], a[0], a[2], -a[4], a[3], a[5], a[6]])
    return a


def canonical_step(agent, wrist, actions):
    canonical, record = canonicalize(agent)
    element = record["element"]
    return canonical, np.rot90(wrist, element), canonical_actions(actions, element), record


# HDF5: one demo per job. Workers open the input once per process (h5py handles do not cross
# a fork).
HDF5_IN = {}


def hdf5_demo_job(args):
    import h5py
    path, demo = args
    if path not in HDF5_IN:
        HDF5_IN[path] = h5py.File(path, "r")
    g = HDF5_IN[path]["data/" + demo]
    agent, wrist, actions = g[IMAGES[0]][()], g[IMAGES[1]][()], g["actions"][()]
    out_agent, out_wrist = np.empty_like(agent), np.empty_like(wrist)
    out_actions = np.empty_like(actions)
    records = []
    for t in range(len(agent)):
        out_agent[t], out_wrist[t], out_actions[t], record = canonical_step(
            agent[t], wrist[t], actions[t])
        records.append(json.dumps(record))
    return demo, out_agent, out_wrist, out_actions, records


def run_jobs(items, job, jobs):
    if jobs == 1:
        for item in items:
            yield job(item)
        return
    import multiprocessing
    with multiprocessing.Pool(jobs) as pool:
        yield from pool.imap(job, items)


def hdf5(src, out, jobs):
    import h5py
    with h5py.File(src, "r") as fi:
        demos = sorted((k for k in fi["data"].keys() if k.startswith("demo_")),
                       key=lambda k: int(k[5:]))
    with h5py.File(src, "r") as fi, h5py.File(out + ".tmp", "w") as fo:
        for key, value in fi.attrs.items():
            fo.attrs[key] = value
        for name in fi:
            fi.copy(fi[name], fo, name)
        lines = []
        for demo, agent, wrist, actions, records in run_jobs(
                [(src, d) for d in demos], hdf5_demo_job, jobs):
            g = fo["data/" + demo]
            g[IMAGES[0]][...] = agent
            g[IMAGES[1]][...] = wrist
            g["actions"][...] = actions
            g.create_dataset("eq_transforms", data=records, dtype=h5py.string_dtype())
            for t, r in enumerate(records):
                lines.append(r[:-1] + f', "demo": "{demo}", "step": {t}}}\n')
    with open(out + ".eq.jsonl", "w") as f:
        f.writelines(lines)
    os.replace(out + ".tmp", out)
    return len(lines)


# RLDS: one episode per job.
PB = {}


def rlds_episode_job(args):
    index, record = args
    ex = PB["pb"].Example.FromString(record)
    feature = ex.features.feature
    agent_list = feature[RLDS_IMAGES[0]].bytes_list.value
    wrist_list = feature[RLDS_IMAGES[1]].bytes_list.value
    action_list = feature["steps/action"].float_list.value
    actions = np.array(action_list, np.float64).reshape(len(agent_list), -1)
    lines = []
    for t in range(len(agent_list)):
        agent = cv2.imdecode(np.frombuffer(agent_list[t], np.uint8), cv2.IMREAD_UNCHANGED)
        wrist = cv2.imdecode(np.frombuffer(wrist_list[t], np.uint8), cv2.IMREAD_UNCHANGED)
        agent, wrist, actions[t], rec = canonical_step(agent, wrist, actions[t])
        agent_list[t] = cv2.imencode(".png", np.ascontiguousarray(agent))[1].tobytes()
        wrist_list[t] = cv2.imencode(".png", np.ascontiguousarray(wrist))[1].tobytes()
        rec["episode"], rec["step"] = index, t
        lines.append(json.dumps(rec) + "\n")
    action_list[:] = actions.astype(np.float32).ravel().tolist()
    return ex.SerializeToString(deterministic=True), lines


def rlds(pydir, outdir, shards, jobs):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    PB["pb"] = pb
    steps = 0
    for shard in shards:
        name = os.path.basename(shard)
        with open(f"{outdir}/{name}.tmp", "wb") as f, open(f"{outdir}/{name}.eq.jsonl", "w") as r:
            for record, lines in run_jobs(enumerate(read_records(shard)), rlds_episode_job, jobs):
                f.write(frame(record))
                r.writelines(lines)
                steps += len(lines)
        os.replace(f"{outdir}/{name}.tmp", f"{outdir}/{name}")
    return steps


def main(argv):
    jobs = int(argv[argv.index("-j") + 1]) if "-j" in argv else 1
    if "-j" in argv:
        del argv[argv.index("-j"):argv.index("-j") + 2]
    t0 = time.perf_counter()
    if argv[1] == "make":
        make(argv[2], argv[3], *map(int, argv[4:]))
        return
    if argv[1] == "hdf5":
        steps = hdf5(argv[2], argv[3], jobs)
    elif argv[1] == "rlds":
        steps = rlds(argv[2], argv[3], argv[4:], jobs)
    else:
        raise SystemExit(f"dataset_reference.py: unknown command {argv[1]!r}")
    seconds = time.perf_counter() - t0
    print(f"dataset_reference.py {argv[1]}: {steps} steps in {seconds:.2f} s of work, "
          f"{steps / seconds:.0f} steps/s", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv)
