"""msgpack-numpy as openpi's client defines it (Physical-Intelligence/openpi 15a9616,
packages/openpi-client/src/openpi_client/msgpack_numpy.py): the codec of
examples/sim/msgpack_numpy.py, written from it, loaded from there so that the project has one
copy. It gives pack_array, unpack_array, packb, unpackb, Packer and Unpacker.
"""
import importlib.util
import os

_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "examples", "sim",
                     "msgpack_numpy.py")
_SPEC = importlib.util.spec_from_file_location("eq_msgpack_numpy", _PATH)
_CODEC = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(_CODEC)

pack_array = _CODEC.pack_array
unpack_array = _CODEC.unpack_array
packb = _CODEC.packb
unpackb = _CODEC.unpackb
Packer = _CODEC.Packer
Unpacker = _CODEC.Unpacker
