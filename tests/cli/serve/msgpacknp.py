"""msgpack-numpy as openpi's openpi_client/msgpack_numpy.py defines it (written from it, not
copied): an array is packed as {b"__ndarray__": True, b"data": its bytes, b"dtype": dtype.str,
b"shape": shape}, a numpy scalar as {b"__npgeneric__": True, b"data": item, b"dtype": dtype.str};
unpacking turns such maps back (byte-string keys: msgpack's bin type)."""
import msgpack
import numpy as np


def _pack(obj):
    if isinstance(obj, (np.ndarray, np.generic)) and obj.dtype.kind in "VOc":
        raise ValueError(f"unsupported dtype {obj.dtype}")
    if isinstance(obj, np.ndarray):
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str, b"shape": obj.shape}
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    return obj


def _unpack(obj):
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]), shape=obj[b"shape"])
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


def packb(obj):
    return msgpack.packb(obj, default=_pack)


def unpackb(data):
    return msgpack.unpackb(data, object_hook=_unpack)
