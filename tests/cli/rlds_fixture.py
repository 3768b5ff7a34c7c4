#!/usr/bin/python3
"""Small RLDS TFRecord shards for tests/cli/dataset_rlds.sh, and the checks of eq-dataset rlds.

The framing (uint64 length, masked CRC-32C of it, data, masked CRC-32C of the data) and the
CRC-32C itself (bit by bit) are written here independently of eq-tools; the tf.train.Example
messages come from python3-protobuf, with the Python classes protoc made from the committed
schema files (lib/eq/dataset/proto), whose field numbers are tensorflow's.

  rlds_fixture.py make PYDIR DIR        two shards of a LIBERO-like RLDS set, their quarter
                                        turned copy under DIR/turned, and damaged shards
  rlds_fixture.py check PYDIR DIR OUT   OUT/<shard> against DIR/<shard>: framing, images,
                                        untouched features; writes OUT/actions.jsonl (the
                                        canonical actions, one per step) for eq-uncanon
  rlds_fixture.py roundtrip DIR BACK    the actions eq-uncanon mapped back (BACK) equal the
                                        original ones within 1e-9
  rlds_fixture.py set PYDIR DIR N       N shards of 2 episodes each (2 to 4 steps), for the
                                        scale-out tests: DIR/libero-train.tfrecord-0000K-of-N,
                                        dataset_info.json and features.json
  rlds_fixture.py tamper PYDIR SHARD R K I
                                        adds 0.5 to value I of float feature K of record R of
                                        SHARD, framed again with correct CRCs (for --check)
"""
import io
import json
import os
import struct
import sys

import numpy as np
from PIL import Image

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from dataset_scenes import SIDE, scene  # noqa: E402

SHARDS = ["libero-train.tfrecord-00000-of-00002", "libero-train.tfrecord-00001-of-00002"]
EPISODES = [[3, 2], [4]]  # steps per episode, per shard


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def masked(data):
    crc = crc32c(data)
    return ((((crc >> 15) | (crc << 17)) & 0xFFFFFFFF) + 0xA282EAD8) & 0xFFFFFFFF


def write_shard(path, records):
    with open(path, "wb") as f:
        for data in records:
            head = struct.pack("<Q", len(data))
            f.write(head + struct.pack("<I", masked(head)) + data + struct.pack("<I", masked(data)))


def read_shard(path):
    raw = open(path, "rb").read()
    records, pos = [], 0
    while pos < len(raw):
        (length,) = struct.unpack_from("<Q", raw, pos)
        (crc,) = struct.unpack_from("<I", raw, pos + 8)
        assert crc == masked(raw[pos:pos + 8]), f"{path}: bad length CRC at {pos}"
        data = raw[pos + 12:pos + 12 + length]
        (crc,) = struct.unpack_from("<I", raw, pos + 12 + length)
        assert crc == masked(data), f"{path}: bad data CRC at {pos}"
        records.append(data)
        pos += 16 + length
    return records


def png(pixels):
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="PNG")
    return out.getvalue()


def jpeg(pixels):
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="JPEG", quality=95)
    return out.getvalue()


def decode(data):
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def turn_action(a):
    """The action of the scene turned by np.rot90 (image CCW as displayed): with pixel_to_world
    [[1, 0], [0, -1]] that is world +90 degrees about z, (x, y) -> (-y, x), for the position
    delta and the axis-angle delta alike; z and the gripper stay."""
    return [-a[1], a[0], a[2], -a[4], a[3], a[5], a[6]]


def episode(pb, rng, steps, index, turned):
    ex = pb.Example()
    f = ex.features.feature
    images, wrists, actions, states = [], [], [], []
    for _ in range(steps):
        img, wrist = scene(rng), scene(rng)
        action = [float(np.float32(v)) for v in rng.uniform(-1, 1, 6)] + [float(rng.choice([-1, 1]))]
        state = [float(np.float32(v)) for v in rng.uniform(-1, 1, 8)]
        if turned:
            img, wrist, action = np.rot90(img).copy(), np.rot90(wrist).copy(), turn_action(action)
        images.append(png(img))
        wrists.append(png(wrist) if turned else jpeg(wrist))
        actions += action
        states += state
    f["steps/observation/image"].bytes_list.value.extend(images)
    f["steps/observation/wrist_image"].bytes_list.value.extend(wrists)
    f["steps/action"].float_list.value.extend(actions)
    f["steps/observation/state"].float_list.value.extend(states)
    f["steps/is_first"].int64_list.value.extend([1] + [0] * (steps - 1))
    f["steps/is_last"].int64_list.value.extend([0] * (steps - 1) + [1])
    f["steps/language_instruction"].bytes_list.value.extend([b"put the bowl on the plate"] * steps)
    f["episode_metadata/file_path"].bytes_list.value.append(f"demo_{index}.hdf5".encode())
    return ex


def make(pydir, out):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    os.makedirs(out + "/turned", exist_ok=True)
    os.makedirs(out + "/bad", exist_ok=True)
    for folder in (out, out + "/turned"):
        with open(folder + "/dataset_info.json", "w") as f:
            json.dump({"name": "libero_test", "version": "1.0.0", "splits": [
                {"name": "train", "shardLengths": ["2", "1"]}]}, f)
        with open(folder + "/features.json", "w") as f:
            f.write('{"featuresDict": {"features": {"steps": {}}}}\n')
    index = 0
    for shard, lengths in zip(SHARDS, EPISODES):
        for turned, folder in ((False, out), (True, out + "/turned")):
            rng = np.random.default_rng(index)  # the same scenes for both copies
            examples, i = [], index
            for steps in lengths:
                examples.append(episode(pb, rng, steps, i, turned))
                i += 1
            write_shard(f"{folder}/{shard}", [e.SerializeToString() for e in examples])
        index += len(lengths)
    # The turned copy's wrist images must be the original's decoded JPEG pixels turned.
    for shard in SHARDS:
        orig = [pb.Example.FromString(r) for r in read_shard(f"{out}/{shard}")]
        turned = [pb.Example.FromString(r) for r in read_shard(f"{out}/turned/{shard}")]
        for a, b in zip(orig, turned):
            wa = a.features.feature["steps/observation/wrist_image"].bytes_list.value
            wb = b.features.feature["steps/observation/wrist_image"].bytes_list.value
            for k in range(len(wa)):
                wb[k] = png(np.rot90(decode(wa[k])).copy())
        write_shard(f"{out}/turned/{shard}", [e.SerializeToString() for e in turned])

    good = open(f"{out}/{SHARDS[0]}", "rb").read()
    first = read_shard(f"{out}/{SHARDS[0]}")[0]
    # A data byte of record 1 flipped (bad CRC); the shard cut inside record 1.
    bad = bytearray(good)
    bad[16 + len(first) + 12 + 40] ^= 0x10
    open(f"{out}/bad/crc-train.tfrecord-00000-of-00001", "wb").write(bytes(bad))
    open(f"{out}/bad/cut-train.tfrecord-00000-of-00001", "wb").write(good[:16 + len(first) + 30])
    # Wrong shapes: an action of 20 values in a 3-step episode; a wrist list one image short.
    ex = pb.Example.FromString(first)
    del ex.features.feature["steps/action"].float_list.value[-1]
    write_shard(f"{out}/bad/shape-train.tfrecord-00000-of-00001", [ex.SerializeToString()])
    ex = pb.Example.FromString(first)
    del ex.features.feature["steps/observation/wrist_image"].bytes_list.value[-1]
    write_shard(f"{out}/bad/short-train.tfrecord-00000-of-00001", [ex.SerializeToString()])
    # Not an Example at all, with correct framing.
    write_shard(f"{out}/bad/junk-train.tfrecord-00000-of-00001", [b"\xff\xff\xff\xff junk"])


def make_set(pydir, out, shards):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    os.makedirs(out, exist_ok=True)
    with open(out + "/dataset_info.json", "w") as f:
        json.dump({"name": "libero_test", "version": "1.0.0", "splits": [
            {"name": "train", "shardLengths": ["2"] * shards}]}, f)
    with open(out + "/features.json", "w") as f:
        f.write('{"featuresDict": {"features": {"steps": {}}}}\n')
    for k in range(shards):
        rng = np.random.default_rng(100 + k)
        examples = [episode(pb, rng, 2 + (k + e) % 3, 2 * k + e, False) for e in range(2)]
        write_shard(f"{out}/libero-train.tfrecord-{k:05d}-of-{shards:05d}",
                    [e.SerializeToString() for e in examples])


def features(ex):
    return ex.features.feature


def check(pydir, src, out):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    bad = 0
    lines = []
    for shard in SHARDS:
        orig = [pb.Example.FromString(r) for r in read_shard(f"{src}/{shard}")]
        canon = [pb.Example.FromString(r) for r in read_shard(f"{out}/{shard}")]
        recs = [json.loads(l) for l in open(f"{out}/{shard}.eq.jsonl")]
        if len(orig) != len(canon):
            print(f"FAIL {shard}: {len(canon)} episodes, not {len(orig)}")
            return 1
        step_records = iter(recs)
        for e, (a, b) in enumerate(zip(orig, canon)):
            fa, fb = features(a), features(b)
            if set(fa.keys()) != set(fb.keys()):
                print(f"FAIL {shard} episode {e}: keys {sorted(fb.keys())}"); bad = 1
            for key in fa.keys():
                if key in ("steps/observation/image", "steps/observation/wrist_image",
                           "steps/action"):
                    continue
                if fa[key] != fb[key]:
                    print(f"FAIL {shard} episode {e}: {key} changed"); bad = 1
            steps = len(fa["steps/observation/image"].bytes_list.value)
            for t in range(steps):
                r = next(step_records)
                if r["episode"] != e or r["step"] != t:
                    print(f"FAIL {shard}: record for episode {r['episode']} step {r['step']}, "
                          f"expected {e} {t}"); bad = 1
                k = r["element"]
                for key in ("steps/observation/image", "steps/observation/wrist_image"):
                    before = decode(fa[key].bytes_list.value[t])
                    after_bytes = fb[key].bytes_list.value[t]
                    if not after_bytes.startswith(b"\x89PNG"):
                        print(f"FAIL {shard} {e}/{t} {key}: not PNG"); bad = 1
                    if not np.array_equal(np.rot90(before, k), decode(after_bytes)):
                        print(f"FAIL {shard} {e}/{t} {key}: not np.rot90(image, {k})"); bad = 1
                av = list(fb["steps/action"].float_list.value[7 * t:7 * t + 7])
                lines.append(json.dumps({"action": av}))
        if next(step_records, None) is not None:
            print(f"FAIL {shard}: more records than steps"); bad = 1
    with open(f"{out}/actions.jsonl", "w") as f:
        f.write("\n".join(lines) + "\n")
    return bad


def roundtrip(pydir, src, back):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    original = []
    for shard in SHARDS:
        for r in read_shard(f"{src}/{shard}"):
            v = list(pb.Example.FromString(r).features.feature["steps/action"].float_list.value)
            original += [v[i:i + 7] for i in range(0, len(v), 7)]
    mapped = [json.loads(l)["action"] for l in open(back)]
    if len(mapped) != len(original):
        print(f"FAIL round trip: {len(mapped)} actions, not {len(original)}")
        return 1
    worst = max(abs(x - y) for a, b in zip(original, mapped) for x, y in zip(a, b))
    if worst > 1e-9:
        print(f"FAIL round trip: off by {worst}")
        return 1
    return 0


def tamper(pydir, shard, record, key, index):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    records = read_shard(shard)
    ex = pb.Example()
    ex.ParseFromString(records[record])
    ex.features.feature[key].float_list.value[index] += 0.5
    records[record] = ex.SerializeToString(deterministic=True)
    write_shard(shard, records)


if __name__ == "__main__":
    command = sys.argv[1]
    if command == "make":
        make(sys.argv[2], sys.argv[3])
    elif command == "check":
        sys.exit(check(sys.argv[2], sys.argv[3], sys.argv[4]))
    elif command == "roundtrip":
        sys.exit(roundtrip(sys.argv[2], sys.argv[3], sys.argv[4]))
    elif command == "set":
        make_set(sys.argv[2], sys.argv[3], int(sys.argv[4]))
    elif command == "tamper":
        tamper(sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5], int(sys.argv[6]))
    else:
        sys.exit(f"rlds_fixture.py: unknown command {command!r}")
