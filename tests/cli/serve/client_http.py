#!/usr/bin/python3
"""The clients of the OpenVLA and OpenVLA-OFT servers, written from (not copied):
  moojink/openvla-oft 213c5ff, experiments/robot/openvla_utils.py get_action_from_server (after
  json_numpy.patch(): requests.post(server_endpoint, json=observation), a new connection per
  request, then response.json(), whatever the status) and experiments/robot/aloha/
  run_aloha_eval.py prepare_observation (full_image, left_wrist_image, right_wrist_image, state);
  openvla/openvla c8f03f4, vla-scripts/deploy.py's client example (requests.post(url, json={
  "image": ..., "instruction": ...}).json()).
requests serialises json= with the json module unless simplejson is installed, which would
bypass json_numpy.patch() (the real clients are installed without it); so that this fixture
behaves as they do either way, requests is pointed at the json module.

Module use (the tests' inline checks): get_action_from_server, openvla_act, the observations.
Commands:
  client_http.py act URL openvla|libero|aloha|bridge [TURNS]
      one request (the scene turned TURNS quarter turns) to URL/act; prints the decoded answer
      as JSON (lists; the string "error" as it is, a FastAPI error as its object).
  client_http.py equivariance PROXY_URL SERVER_URL
      (the check of eq-serve(1)'s example, not a client's) the LIBERO scene and its three
      quarter turns through PROXY_URL and to SERVER_URL, OpenVLA-OFT's way: through the proxy
      every chunk must be the world turn of the first (oracle.py: R a, within 1e-9), straight
      from the server it must not be (or the check would prove nothing). Exit 1 when not.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import jsonnp  # noqa: E402

jsonnp.patch()

import numpy as np  # noqa: E402
import requests  # noqa: E402
import requests.models  # noqa: E402

import policy  # noqa: E402

requests.models.complexjson = json


def get_action_from_server(observation, server_endpoint="http://0.0.0.0:8777/act"):
    response = requests.post(server_endpoint, json=observation)
    return response.json()


def openvla_act(url, image, instruction, unnorm_key=None):
    payload = {"image": image, "instruction": instruction}
    if unnorm_key is not None:
        payload["unnorm_key"] = unnorm_key
    return requests.post(url + "/act", json=payload).json()


def libero_observation(k=0, instruction="put the bowl on the plate"):
    """OFT's LIBERO client: the agent view and the wrist view (224 x 224 x 3 uint8), the 8-D
    proprio state (float64), the task."""
    return {"full_image": policy.rot90(policy.scene(224, 7), k),
            "wrist_image": policy.scene(224, 3),
            "state": np.array([0.05, -0.02, 1.1, 3.1, 0.02, -0.01, 0.04, -0.04]),
            "instruction": instruction}


def aloha_observation(k=0, instruction="fold the towel"):
    """OFT's ALOHA client (prepare_observation): three cameras, 14-D joint state."""
    return {"full_image": policy.rot90(policy.scene(224, 7), k),
            "left_wrist_image": policy.scene(224, 3),
            "right_wrist_image": policy.scene(224, 5),
            "state": np.linspace(-0.5, 0.5, 14),
            "instruction": instruction}


def bridge_observation(k=0, instruction="put the spoon in the pot"):
    return {"full_image": policy.rot90(policy.scene(224, 7), k), "state": np.zeros(7),
            "instruction": instruction}


def as_json(answer):
    if isinstance(answer, np.ndarray):
        return answer.tolist()
    if isinstance(answer, list):
        return [as_json(a) for a in answer]
    return answer


def equivariance(proxy, server):
    import math
    import oracle

    def chunks(url):
        out = []
        for k in range(4):
            answer = get_action_from_server(libero_observation(k), url + "/act")
            out.append([[float(x) for x in a] for a in answer])
        return out

    def worst(c):
        return max(oracle.gap(row, oracle.libero_turn(base, k * math.pi / 2))
                   for k in (1, 2, 3) for row, base in zip(c[k], c[0]))

    through, bare = worst(chunks(proxy)), worst(chunks(server))
    if through > 1e-9 or bare < 1e-3:
        print(f"client_http.py: through the proxy off by {through}, the bare server by {bare}",
              file=sys.stderr)
        return 1
    print(f"every turned scene's chunk is R a within 1e-9; the bare server's is off by {bare:.3f}")
    return 0


def main(argv):
    if len(argv) == 4 and argv[1] == "equivariance":
        return equivariance(argv[2], argv[3])
    if len(argv) < 3 or argv[1] != "act":
        raise SystemExit("usage: client_http.py act URL openvla|libero|aloha|bridge [TURNS]")
    url, kind = argv[2], argv[3]
    k = int(argv[4]) if len(argv) > 4 else 0
    if kind == "openvla":
        answer = openvla_act(url, policy.rot90(policy.scene(224, 7), k), "pick up the cup")
    else:
        obs = {"libero": libero_observation, "aloha": aloha_observation,
               "bridge": bridge_observation}[kind](k)
        answer = get_action_from_server(obs, url + "/act")
    print(json.dumps(as_json(answer)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
