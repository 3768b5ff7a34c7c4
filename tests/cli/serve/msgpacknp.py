"""msgpack-numpy as openpi's client defines it (Physical-Intelligence/openpi 15a9616,
packages/openpi-client/src/openpi_client/msgpack_numpy.py), written from it, not copied:

  an array    {b"__ndarray__": True, b"data": its bytes, b"dtype": dtype.str, b"shape": shape}
  a scalar    {b"__npgeneric__": True, b"data": item(), b"dtype": dtype.str}
  (object, void and complex dtypes refused), packed with msgpack's default use_bin_type=True (so
  str keys travel as str, the markers' bytes keys as bin); unpacking turns such maps back
  (np.ndarray over the message's buffer, read-only).
"""
import functools

import msgpack
import numpy as np


def pack_array(obj):
    if isinstance(obj, (np.ndarray, np.generic)) and obj.dtype.kind in ("V", "O", "c"):
        raise ValueError(f"Unsupported dtype: {obj.dtype}")
    if isinstance(obj, np.ndarray):
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str,
                b"shape": obj.shape}
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    return obj


def unpack_array(obj):
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]), shape=obj[b"shape"])
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


Packer = functools.partial(msgpack.Packer, default=pack_array)
packb = functools.partial(msgpack.packb, default=pack_array)
Unpacker = functools.partial(msgpack.Unpacker, object_hook=unpack_array)
unpackb = functools.partial(msgpack.unpackb, object_hook=unpack_array)
