"""msgpack_numpy.py: numpy arrays in msgpack, as openpi's openpi_client/msgpack_numpy.py packs them
(written from it): an array is the map {b"__ndarray__": True, b"data": its raw bytes, b"dtype":
its dtype.str such as "<f4", b"shape": its shape}; a numpy scalar {b"__npgeneric__": True,
b"data": its value, b"dtype": ...}; object, void and complex dtypes are refused, as openpi does
(no pickle). Unpacking turns those maps back into numpy values (read-only arrays over the
message's bytes). Packed with msgpack's default use_bin_type=True (str keys travel as str, the
markers' bytes keys as bin). The stand-ins and clients of tests/cli/serve/ use this module too
(tests/cli/serve/msgpacknp.py loads it)."""

import functools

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


packb = functools.partial(msgpack.packb, default=pack_array)
unpackb = functools.partial(msgpack.unpackb, object_hook=unpack_array)
# What openpi's client and server keep per connection.
Packer = functools.partial(msgpack.Packer, default=pack_array)
Unpacker = functools.partial(msgpack.Unpacker, object_hook=unpack_array)
