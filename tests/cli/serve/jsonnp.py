"""json-numpy, as Crimson-Crow/json-numpy defines it (written from its json_numpy.py, not copied):
an array travels as {"__numpy__": base64 of its C-order bytes, "dtype": numpy's descr, "shape": [...]},
and the decoder turns every such object back into an array, wherever it is.

patch() makes the json module speak it, as the OpenVLA servers do with json_numpy.patch(), so
that FastAPI's request parsing and JSONResponse use it. (requests uses simplejson when it is
installed, as on Debian, so clients call dumps/loads themselves.)
"""
import base64
import json

import numpy as np
from numpy.lib.format import descr_to_dtype, dtype_to_descr

_dumps, _loads = json.dumps, json.loads


def default(o):
    if isinstance(o, (np.ndarray, np.generic)):
        return {"__numpy__": base64.b64encode(np.ascontiguousarray(o).tobytes()).decode(),
                "dtype": dtype_to_descr(o.dtype), "shape": list(o.shape)}
    raise TypeError(f"Object of type {type(o).__name__} is not JSON serializable")


def object_hook(d):
    if "__numpy__" in d:
        a = np.frombuffer(base64.b64decode(d["__numpy__"]), descr_to_dtype(d["dtype"]))
        return a.reshape(d["shape"]) if d["shape"] else a[0]
    return d


def dumps(obj, **kw):
    kw.setdefault("default", default)
    return _dumps(obj, **kw)


def loads(text, **kw):
    kw.setdefault("object_hook", object_hook)
    return _loads(text, **kw)


def patch():
    json.dumps, json.loads = dumps, loads
