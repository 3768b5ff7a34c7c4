"""msgpack_numpy.py: numpy arrays in msgpack, as openpi's openpi_client/msgpack_numpy.py packs them
(written from it): an array is the map {b"__ndarray__": True, b"data": its raw bytes, b"dtype":
its dtype.str such as "<f4", b"shape": its shape}; a numpy scalar {b"__npgeneric__": True,
b"data": its value, b"dtype": ...}; object, void and complex dtypes are refused, as openpi does
(no pickle). Unpacking turns those maps back into numpy values (read-only arrays over the
message's bytes)."""

import msgpack
import numpy as np


def pack_array(obj):
    if isinstance(obj, (np.ndarray, np.generic)) and obj.dtype.kind in ("V", "O", "c"):
        raise ValueError("unsupported dtype %s" % obj.dtype)
    if isinstance(obj, np.ndarray):
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str,
                b"shape": obj.shape}
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    return obj


def unpack_array(obj):
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]),
                          shape=obj[b"shape"])
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


def packb(obj):
    return msgpack.packb(obj, default=pack_array)


def unpackb(data):
    return msgpack.unpackb(data, object_hook=unpack_array)
