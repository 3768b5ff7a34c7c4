#!/usr/bin/python3
"""Small LIBERO-layout HDF5 files for tests/cli/dataset_hdf5.sh, and the checks of eq-dataset
hdf5, with h5py and numpy (independent of eq-tools).

  hdf5_fixture.py make DIR             DIR/plain.hdf5 (contiguous, h5py's defaults, as LIBERO
                                       writes), DIR/packed.hdf5 (chunked, gzip), their quarter
                                       turned copies under DIR/turned, and damaged files
  hdf5_fixture.py check IN OUT         OUT against IN: every other dataset and attribute equal
                                       (values, types, chunking, compression), images turned by
                                       each step's element; writes OUT.actions.jsonl
  hdf5_fixture.py roundtrip IN BACK    BACK (eq-uncanon's actions) equals IN's within 1e-9
  hdf5_fixture.py set DIR N            N files DIR/task_<k>.hdf5 of 2 demos each (2 to 4 steps),
                                       for the scale-out tests
  hdf5_fixture.py same A B             the image and action datasets of A and B are equal
  hdf5_fixture.py checkwide IN OUT     DIR/wide.hdf5 (made by make: 24 rows x 28 columns, chunked,
                                       gzip) canonicalized with -g C2 --canvas keep: every image
                                       dataset keeps its shape and layout, each step's images
                                       are np.rot90 by 2 x its element, other datasets equal
"""
import json
import os
import sys

import h5py
import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from dataset_scenes import SIDE, scene  # noqa: E402

DEMOS = [4, 3]
IMAGES = ("obs/agentview_rgb", "obs/eye_in_hand_rgb")


def turn_action(a):
    # np.rot90 of the images is world +90 degrees about z with pixel_to_world [[1,0],[0,-1]]:
    # (x, y) -> (-y, x) for the position and axis-angle deltas; z and the gripper stay.
    return np.stack([-a[:, 1], a[:, 0], a[:, 2], -a[:, 4], a[:, 3], a[:, 5], a[:, 6]], axis=1)


def make_file(path, packed, turned):
    rng = np.random.default_rng(7)
    kw = dict(chunks=True, compression="gzip", compression_opts=4) if packed else {}
    with h5py.File(path, "w") as f:
        f.attrs["layout"] = "libero"
        data = f.create_group("data")
        data.attrs["env_name"] = "libero_test"
        data.attrs["problem_info"] = json.dumps({"language_instruction": "put the bowl away"})
        data.attrs["env_args"] = json.dumps({"type": 1, "env_kwargs": {"camera_heights": SIDE}})
        data.attrs["num_demos"] = len(DEMOS)
        data.attrs["total"] = sum(DEMOS)
        for i, steps in enumerate(DEMOS):
            g = data.create_group(f"demo_{i}")
            g.attrs["num_samples"] = steps
            g.attrs["model_file"] = "<mujoco model=\"x\"/>"
            g.attrs["init_state"] = rng.normal(size=20)
            agent = np.stack([scene(rng) for _ in range(steps)])
            wrist = np.stack([scene(rng) for _ in range(steps)])
            actions = rng.uniform(-1, 1, (steps, 7))
            actions[:, 6] = rng.choice([-1.0, 1.0], steps)
            if turned:
                agent, wrist = np.rot90(agent, axes=(1, 2)), np.rot90(wrist, axes=(1, 2))
                actions = turn_action(actions)
            g.create_dataset("actions", data=actions, **kw)
            g.create_dataset("obs/agentview_rgb", data=agent, **kw)
            g.create_dataset("obs/eye_in_hand_rgb", data=wrist, **kw)
            g.create_dataset("obs/ee_pos", data=rng.normal(size=(steps, 3)), **kw)
            g.create_dataset("obs/gripper_states", data=rng.normal(size=(steps, 2)), **kw)
            g.create_dataset("obs/joint_states", data=rng.normal(size=(steps, 7)).astype(np.float32),
                             **kw)
            g.create_dataset("states", data=rng.normal(size=(steps, 20)), **kw)
            g.create_dataset("rewards", data=np.eye(1, steps, steps - 1, dtype=np.uint8)[0], **kw)
            g.create_dataset("dones", data=np.eye(1, steps, steps - 1, dtype=np.uint8)[0], **kw)
            g["obs/agentview_rgb"].attrs["camera"] = "agentview"
        f.create_dataset("mask/train", data=np.array([b"demo_0", b"demo_1"]))


def make_wide(path):
    """Two demos of 24 x 28 (rows x columns) images, chunked and gzip-compressed."""
    rng = np.random.default_rng(11)
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        data.attrs["num_demos"] = 2
        for i, steps in enumerate(DEMOS):
            g = data.create_group(f"demo_{i}")
            for key in IMAGES:
                frames = np.stack([np.concatenate([s, s[:, :4]], axis=1)
                                   for s in (scene(rng) for _ in range(steps))])
                g.create_dataset(key, data=frames, chunks=(2, 8, 8, 3), compression="gzip")
            g.create_dataset("actions", data=rng.uniform(-1, 1, (steps, 7)))


def check_wide(src, out):
    bad = 0
    with h5py.File(src, "r") as fa, h5py.File(out, "r") as fb:
        for i, steps in enumerate(DEMOS):
            demo = f"data/demo_{i}"
            recs = [json.loads(s) for s in fb[demo + "/eq_transforms"].asstr()[()]]
            for key in IMAGES:
                a, b = fa[f"{demo}/{key}"], fb[f"{demo}/{key}"]
                if not same_layout(a, b) or b.shape != (steps, SIDE, SIDE + 4, 3):
                    print(f"FAIL {out}: {demo}/{key} is {b.shape} {b.chunks}, not {a.shape} {a.chunks}")
                    bad = 1
                    continue
                for t, r in enumerate(recs):
                    if not np.array_equal(np.rot90(a[t], 2 * r["element"]), b[t]):
                        print(f"FAIL {out}: {demo} step {t} {key} not turned by {r['element']}")
                        bad = 1
            if len({r["element"] for r in recs}) < 1 or len(recs) != steps:
                print(f"FAIL {out}: {demo} has {len(recs)} records"); bad = 1
    return bad


def make_set(out, files):
    os.makedirs(out, exist_ok=True)
    for k in range(files):
        rng = np.random.default_rng(200 + k)
        with h5py.File(f"{out}/task_{k}.hdf5", "w") as f:
            data = f.create_group("data")
            data.attrs["env_name"] = f"libero_task_{k}"
            data.attrs["num_demos"] = 2
            for i in range(2):
                steps = 2 + (k + i) % 3
                g = data.create_group(f"demo_{i}")
                g.attrs["num_samples"] = steps
                for key in IMAGES:
                    g.create_dataset(key, data=np.stack([scene(rng) for _ in range(steps)]))
                actions = rng.uniform(-1, 1, (steps, 7))
                g.create_dataset("actions", data=actions)
                g.create_dataset("obs/ee_pos", data=rng.normal(size=(steps, 3)))


def make(out):
    os.makedirs(out + "/turned", exist_ok=True)
    os.makedirs(out + "/bad", exist_ok=True)
    for name, packed in (("plain", False), ("packed", True)):
        make_file(f"{out}/{name}.hdf5", packed, False)
        make_file(f"{out}/turned/{name}.hdf5", packed, True)
    make_wide(f"{out}/wide.hdf5")
    raw = open(f"{out}/plain.hdf5", "rb").read()
    open(f"{out}/bad/cut.hdf5", "wb").write(raw[:len(raw) // 2])
    make_file(f"{out}/bad/shape.hdf5", False, False)
    with h5py.File(f"{out}/bad/shape.hdf5", "a") as f:
        del f["data/demo_1/obs/eye_in_hand_rgb"]
        f["data/demo_1/obs/eye_in_hand_rgb"] = np.zeros((3, SIDE, SIDE), np.float32)
    make_file(f"{out}/bad/short.hdf5", False, False)
    with h5py.File(f"{out}/bad/short.hdf5", "a") as f:
        del f["data/demo_1/obs/eye_in_hand_rgb"]
        f["data/demo_1/obs/eye_in_hand_rgb"] = np.zeros((2, SIDE, SIDE, 3), np.uint8)


def same_layout(a, b):
    return (a.dtype == b.dtype and a.shape == b.shape and a.chunks == b.chunks and
            a.compression == b.compression and a.compression_opts == b.compression_opts and
            a.shuffle == b.shuffle and a.fillvalue == b.fillvalue)


def attrs_equal(a, b):
    if set(a.attrs.keys()) != set(b.attrs.keys()):
        return False
    return all(np.array_equal(a.attrs[k], b.attrs[k]) for k in a.attrs.keys())


def check(src, out):
    bad = 0
    lines = []
    with h5py.File(src, "r") as fa, h5py.File(out, "r") as fb:
        names = []
        fa.visit(names.append)
        for name in names + ["/"]:
            a = fa[name]
            if name not in fb:
                print(f"FAIL {out}: {name} missing"); bad = 1; continue
            b = fb[name]
            if not attrs_equal(a, b):
                print(f"FAIL {out}: attributes of {name} differ"); bad = 1
            if isinstance(a, h5py.Dataset):
                if not same_layout(a, b):
                    print(f"FAIL {out}: {name} layout {b.dtype} {b.shape} {b.chunks} "
                          f"{b.compression} vs {a.dtype} {a.shape} {a.chunks} {a.compression}")
                    bad = 1
                base = name.rsplit("/", 1)[-1]
                if not (name.endswith(IMAGES) or base == "actions"):
                    if not np.array_equal(a[()], b[()]):
                        print(f"FAIL {out}: untouched {name} changed"); bad = 1
        extra = []
        fb.visit(extra.append)
        for name in set(extra) - set(names):
            if not name.endswith("/eq_transforms"):
                print(f"FAIL {out}: unexpected {name}"); bad = 1
        for i, steps in enumerate(DEMOS):
            demo = f"data/demo_{i}"
            recs = [json.loads(s) for s in fb[demo + "/eq_transforms"].asstr()[()]]
            if len(recs) != steps:
                print(f"FAIL {out}: {demo}/eq_transforms has {len(recs)} records"); bad = 1
            for t, r in enumerate(recs):
                for key in IMAGES:
                    if not np.array_equal(np.rot90(fa[f"{demo}/{key}"][t], r["element"]),
                                          fb[f"{demo}/{key}"][t]):
                        print(f"FAIL {out}: {demo} step {t} {key} not np.rot90"); bad = 1
                lines.append(json.dumps({"actions": list(fb[demo + "/actions"][t])}))
    with open(out + ".actions.jsonl", "w") as f:
        f.write("\n".join(lines) + "\n")
    return bad


def roundtrip(src, back):
    with h5py.File(src, "r") as f:
        original = np.concatenate([f[f"data/demo_{i}/actions"][()] for i in range(len(DEMOS))])
    mapped = np.array([json.loads(l)["actions"] for l in open(back)])
    if mapped.shape != original.shape:
        print(f"FAIL round trip: shape {mapped.shape}"); return 1
    worst = np.abs(mapped - original).max()
    if worst > 1e-9:
        print(f"FAIL round trip: off by {worst}"); return 1
    return 0


def same(a_path, b_path):
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        for i in range(len(DEMOS)):
            for key in IMAGES + ("actions",):
                name = f"data/demo_{i}/{key}"
                if not np.array_equal(a[name][()], b[name][()]):
                    print(f"FAIL invariance: {name} differs"); return 1
    return 0


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "make":
        make(sys.argv[2])
    elif cmd == "check":
        sys.exit(check(sys.argv[2], sys.argv[3]))
    elif cmd == "roundtrip":
        sys.exit(roundtrip(sys.argv[2], sys.argv[3]))
    elif cmd == "checkwide":
        sys.exit(check_wide(sys.argv[2], sys.argv[3]))
    elif cmd == "set":
        make_set(sys.argv[2], int(sys.argv[3]))
    elif cmd == "same":
        sys.exit(same(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(f"hdf5_fixture.py: unknown command {cmd!r}")
