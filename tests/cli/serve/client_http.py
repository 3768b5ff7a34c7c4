#!/usr/bin/python3
"""A client of the OpenVLA / OpenVLA-OFT HTTP protocol (as vla-scripts/deploy.py's docstring and
openvla_utils.get_action_from_server do it: POST /act with the observation as json-numpy JSON,
the answer decoded with json-numpy), checking what eq-serve's tests need.

Usage:
  client_http.py equivariance PROTOCOL PROXY_URL SERVER_URL
      Sends the scene and its three quarter turns (np.rot90, counter-clockwise as displayed),
      plain and double-encoded, through the proxy, and checks that the executed action turns
      with the scene exactly as a pixel vector (components 0, 1) and a planar angle (component
      5) turn, the other components unchanged (the oracle is written here, independently of
      eq-tools: a quarter turn maps (vx, vy) to (vy, -vx) and adds pi/2). Asks the server
      directly too, and checks that the bare policy is NOT equivariant (so this test can fail).
  client_http.py send PROTOCOL URL INSTRUCTION
      One request; prints the decoded answer as JSON (the string "error" for the servers' error).
  client_http.py keepalive PROXY_URL
      Seven openvla requests on one raw socket (HTTP/1.1 keep-alive), each with
      "Accept-Encoding: gzip, deflate, br" as requests sends it: each must be answered 200 on the
      same connection, uncompressed (no Content-Encoding), as uvicorn answers.
  client_http.py errors PROXY_URL DEAD_PROXY_URL
      The failure cases of man eq-serve(1), ERRORS, against a proxy of the openvla stand-in run
      with --upstream-timeout 1.5 --max-request-bytes 400000 --threads 4, and a proxy whose
      server is down: each gets the protocol's own error form, quickly, and the proxy answers
      GET /healthz after them all; 4 requests that each wait 1 s upstream take less than 3 s.
Exit 0 when the checks hold, 1 (with the reason on stderr) when not.
"""
import json
import math
import os
import sys

import numpy as np
import requests

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import jsonnp  # noqa: E402
import policy  # noqa: E402


def observation(protocol, image, instruction, wrist):
    if protocol == "openvla":
        return {"image": image, "instruction": instruction, "unnorm_key": "bridge_orig"}
    return {"full_image": image, "wrist_image": wrist,
            "state": np.arange(8, dtype=np.float64) / 10, "instruction": instruction}


def post(url, obs, double=False):
    body = jsonnp.dumps(obs)
    if double:
        body = json.dumps({"encoded": body})
    r = requests.post(url + "/act", data=body, headers={"Content-Type": "application/json"},
                      timeout=20)
    answer = jsonnp.loads(r.text)
    if double and answer != "error":
        assert isinstance(answer, str), f"a double-encoded answer must be a string: {answer!r}"
        answer = jsonnp.loads(answer)
    return answer


def as_chunk(protocol, answer):
    if isinstance(answer, str):
        raise SystemExit(f"client_http.py: the answer is {answer!r}")
    chunk = [answer] if protocol == "openvla" else list(answer)
    for a in chunk:
        assert isinstance(a, np.ndarray) and a.dtype == np.float32 and a.shape == (7,), a
    return np.stack(chunk).astype(np.float64)




def angle_gap(a, b):
    return np.abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def equivariance(protocol, proxy, server):
    image = policy.scene()
    wrist = policy.scene(size=96, seed=3)
    worst_plain = 0.0
    for double in (False, True):
        base = as_chunk(protocol, post(proxy, observation(protocol, image, "pick", wrist), double))
        for k in (1, 2, 3):
            obs = observation(protocol, np.ascontiguousarray(np.rot90(image, k)), "pick",
                              np.ascontiguousarray(np.rot90(wrist, k)))
            got = as_chunk(protocol, post(proxy, obs, double))
            want = policy.turned(base, k)
            vec = np.abs(got[:, [0, 1, 2, 3, 4, 6]] - want[:, [0, 1, 2, 3, 4, 6]]).max()
            ang = angle_gap(got[:, 5], want[:, 5]).max()
            if vec != 0.0 or ang > 1e-6:
                print(f"client_http.py: turn {k} (double-encoded {double}): executed {got[0]} "
                      f"but the turned action is {want[0]} (vector gap {vec}, angle gap {ang})",
                      file=sys.stderr)
                return 1
            if not double:
                direct = as_chunk(protocol, post(server, obs))
                plain = as_chunk(protocol, post(server, observation(protocol, image, "pick", wrist)))
                worst_plain = max(worst_plain, float(np.abs(direct[:, :2] - policy.turned(plain, k)[:, :2]).max()))
    if worst_plain < 1e-3:
        print(f"client_http.py: the bare policy looks equivariant (gap {worst_plain}): the test "
              "would prove nothing", file=sys.stderr)
        return 1
    print(f"equivariant through the proxy (exact), bare policy off by {worst_plain:.3f}")
    return 0


def errors(proxy, dead):
    import base64
    import concurrent.futures
    import time

    def raw(url, body, limit=5.0):
        start = time.monotonic()
        r = requests.post(url + "/act", data=body, headers={"Content-Type": "application/json"},
                          timeout=20)
        took = time.monotonic() - start
        assert took < limit, f"{body[:60]!r}: answered after {took:.1f} s"
        return r.status_code, r.text

    image = policy.scene()
    good = jsonnp.dumps(observation("openvla", image, "pick", None))
    bad_dtype = jsonnp.dumps(observation("openvla", image[:64, :64].astype(np.float32), "pick", None))
    short = json.loads(good)
    short["image"]["__numpy__"] = base64.b64encode(b"\0" * 30).decode()
    not_b64 = json.loads(good)
    not_b64["image"]["__numpy__"] = "!" * len(not_b64["image"]["__numpy__"])
    cases = [  # name, url, body, expected status, expected body test
        ("upstream error", proxy, jsonnp.dumps(observation("openvla", image, "fail", None)), 200, '"error"'),
        ("upstream garbage", proxy, jsonnp.dumps(observation("openvla", image, "garbage", None)), 200, '"error"'),
        ("upstream 500", proxy, jsonnp.dumps(observation("openvla", image, "status500", None)), 200, '"error"'),
        ("upstream timeout", proxy, jsonnp.dumps(observation("openvla", image, "sleep:3", None)), 200, '"error"'),
        ("upstream down", dead, good, 200, '"error"'),
        ("not json", proxy, "{not json", 422, "detail"),
        ("not an object", proxy, "[1, 2]", 422, "detail"),
        ("no image", proxy, '{"instruction": "pick"}', 200, '"error"'),
        ("image not uint8", proxy, bad_dtype, 200, '"error"'),
        ("data short of the shape", proxy, json.dumps(short), 200, '"error"'),
        ("not base64", proxy, json.dumps(not_b64), 200, '"error"'),
        ("oversized", proxy, good + " " * 300000, 413, "--max-request-bytes"),
        ("still serving", proxy, good, 200, "__numpy__"),
    ]
    for name, url, body, status, text in cases:
        got_status, got_body = raw(url, body, 2.5)
        if got_status != status or text not in got_body:
            print(f"client_http.py: {name}: got {got_status} {got_body[:200]!r}, expected {status} "
                  f"with {text!r}", file=sys.stderr)
            return 1
    if requests.get(proxy + "/healthz", timeout=5).status_code != 200:
        print("client_http.py: /healthz did not answer 200", file=sys.stderr)
        return 1
    slow = jsonnp.dumps(observation("openvla", image, "sleep:1", None))
    start = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        answers = list(pool.map(lambda _: raw(proxy, slow, 10.0), range(4)))
    took = time.monotonic() - start
    if any(a[0] != 200 or "__numpy__" not in a[1] for a in answers) or took > 3.0:
        print(f"client_http.py: 4 concurrent requests of 1 s took {took:.1f} s: {answers[0]}",
              file=sys.stderr)
        return 1
    print(f"all {len(cases)} cases answered as the protocol does; 4 concurrent in {took:.1f} s")
    return 0


def keepalive(proxy):
    import socket
    import urllib.parse
    url = urllib.parse.urlparse(proxy)
    body = jsonnp.dumps(observation("openvla", policy.scene(), "pick", None)).encode()
    head = (f"POST /act HTTP/1.1\r\nHost: {url.netloc}\r\nContent-Type: application/json\r\n"
            f"Accept-Encoding: gzip, deflate, br\r\nContent-Length: {len(body)}\r\n\r\n").encode()
    with socket.create_connection((url.hostname, url.port), timeout=10) as sock:
        buffer = b""
        for i in range(7):
            sock.sendall(head + body)
            while b"\r\n\r\n" not in buffer:
                data = sock.recv(65536)
                if not data:
                    print(f"client_http.py: the proxy closed the connection before answer {i + 1}",
                          file=sys.stderr)
                    return 1
                buffer += data
            header, buffer = buffer.split(b"\r\n\r\n", 1)
            lines = header.decode("latin-1").split("\r\n")
            fields = {k.strip().lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:])}
            n = int(fields["content-length"])
            while len(buffer) < n:
                buffer += sock.recv(65536)
            answer, buffer = buffer[:n], buffer[n:]
            if not lines[0].startswith("HTTP/1.1 200") or "content-encoding" in fields:
                print(f"client_http.py: answer {i + 1}: {lines[0]}, {fields}", file=sys.stderr)
                return 1
            action = np.asarray(jsonnp.loads(answer.decode()))
            if action.shape != (7,) or fields.get("connection", "").lower() == "close" and i < 6:
                print(f"client_http.py: answer {i + 1}: {fields}, {answer[:100]!r}", file=sys.stderr)
                return 1
    print("7 answers on one connection, uncompressed")
    return 0


def main(argv):
    if argv[1] == "equivariance":
        return equivariance(argv[2], argv[3], argv[4])
    if argv[1] == "send":
        answer = post(argv[3], observation(argv[2], policy.scene(), argv[4], policy.scene(96, 3)))
        print(jsonnp.dumps(answer if isinstance(answer, str) else np.asarray(answer).tolist()))
        return 0
    if argv[1] == "keepalive":
        return keepalive(argv[2])
    if argv[1] == "errors":
        return errors(argv[2], argv[3])
    raise SystemExit("client_http.py: unknown command " + argv[1])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
