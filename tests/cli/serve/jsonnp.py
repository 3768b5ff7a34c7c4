"""json-numpy as Crimson-Crow/json-numpy 2.1.0 (commit 4fe42fd, json_numpy.py) defines it, written
from that file (not copied), for the stand-ins and clients of the OpenVLA servers, which import
json_numpy and call json_numpy.patch():

  default(o)      a numpy array or scalar becomes {"__numpy__": base64 of its bytes (C order;
                  a non-contiguous array is copied), "dtype": numpy.lib.format.dtype_to_descr,
                  "shape": the shape ([] for a scalar)};
  object_hook(d)  every object with "__numpy__" is decoded with base64.b64decode (which skips
                  characters outside the alphabet), numpy.lib.format.descr_to_dtype and
                  numpy.frombuffer, then reshaped, or its element 0 taken when the shape is
                  empty: a bad array raises (binascii.Error, ValueError, KeyError, TypeError),
                  which FastAPI answers 400 "There was an error parsing the body";
  patch()         json.dumps, json.loads, json.dump and json.load replaced by versions with
                  these hooks (so FastAPI's request parsing, JSONResponse and requests' json=
                  speak it).
"""
import json
from base64 import b64decode, b64encode

from numpy import frombuffer, generic, ndarray
from numpy.lib.format import descr_to_dtype, dtype_to_descr

_dumps, _loads, _dump, _load = json.dumps, json.loads, json.dump, json.load


def default(o):
    if isinstance(o, (ndarray, generic)):
        data = o.data if o.flags["C_CONTIGUOUS"] else o.tobytes()
        return {"__numpy__": b64encode(data).decode(), "dtype": dtype_to_descr(o.dtype),
                "shape": o.shape}
    raise TypeError(f"Object of type {o.__class__.__name__} is not JSON serializable")


def object_hook(d):
    if "__numpy__" in d:
        array = frombuffer(b64decode(d["__numpy__"]), descr_to_dtype(d["dtype"]))
        shape = d["shape"]
        return array.reshape(shape) if shape else array[0]
    return d


def dumps(*args, **kwargs):
    kwargs.setdefault("default", default)
    return _dumps(*args, **kwargs)


def loads(*args, **kwargs):
    hook = kwargs.pop("object_hook", None)
    kwargs["object_hook"] = object_hook if hook is None else (lambda d: object_hook(hook(d)))
    return _loads(*args, **kwargs)


def dump(*args, **kwargs):
    kwargs.setdefault("default", default)
    return _dump(*args, **kwargs)


def load(fp, **kwargs):
    return loads(fp.read(), **kwargs)


def patch():
    json.dumps, json.loads, json.dump, json.load = dumps, loads, dump, load
