#!/usr/bin/python3
"""eqstream.py: read and write the frame streams of eq-tools, and serve a policy on one.

A frame stream (eq(7), "Streams and formats") is frames one after another, each self-delimiting:

    png   8-bit gray, gray+alpha, RGB, RGBA and palette images (16-bit too), not interlaced;
          the frame ends with its IEND chunk
    pnm   binary P5 (gray) and P6 (RGB), maxval 1 to 65535
    pam   P7 with WIDTH, HEIGHT, DEPTH 1-4, MAXVAL 1-65535 and TUPLTYPE lines, up to ENDHDR
    pfm   Pf (gray) and PF (RGB) 32-bit floats; the rows are stored bottom to top

Frames may be mixed in one stream; whitespace after a netpbm frame is skipped, as netpbm does.

The reader never reads past the end of the frame it returns: it asks its binary stream (for
example sys.stdin.buffer) for exactly the bytes it needs, a netpbm header one byte at a time, a
PNG chunk by chunk, so that a producer that writes one frame and waits for an answer (a closed
loop) is never waited on for bytes it has not sent. At a clean end of input (no byte of a new
frame) it returns None; a frame cut short raises StreamError naming the frame (1-based):
"frame 3 of standard input is truncated: expected 27648 bytes of pixels, got 100".

Decoded images are numpy arrays H x W x C (C = 1 to 4 channels, in the file's order: gray,
gray+alpha, RGB, RGBA), uint8 for maxval <= 255 and 8-bit PNG, uint16 for maxval > 255 and
16-bit PNG, float32 for PFM. Integer samples with a maxval other than 255 or 65535 are scaled
to the full range of their type, as eq-tools do (Frame.maxval keeps the file's maxval).

Serving a policy: write one function from an image to a JSON-able action and call serve():

    import eqstream

    def act(image):                   # H x W x C numpy array
        return {"pick": [10, 20], "angle": 0.0}

    if __name__ == "__main__":
        raise SystemExit(eqstream.serve(act))

The program then reads frames on standard input and, for each, prints one compact JSON line
and flushes it before it reads on: the stream protocol of `eq-check policy --stream` and of a
closed loop through `eq-canon | POLICY | eq-uncanon`. numpy scalars and arrays in the action
are converted to JSON numbers and lists. An answer that is an object gets the frame echo
"eq_frame": N, the 1-based number of the frame it answers (eq(7), The stream protocol), so that
eq-uncanon and eq-check name a policy that prints two lines for one frame, or none for another,
exactly; they take it out again. serve(act, echo_frame=False) leaves it out.

Writing: encode_pam, encode_pnm, encode_png, encode_pfm turn an array into the bytes of one
frame; write_frame(stream, image, format) writes one.

Run as a program, `eqstream.py info [FILE]` prints one JSON line per frame of FILE (default
standard input): its number, format, width, height, channels, sample type, maxval, tupltype
and byte count.

Only numpy and the standard library are needed. PIL, when installed, decodes the PNG frames
the numpy decoder does not handle (interlaced, or 1, 2 and 4-bit samples).
"""

import io
import json
import os
import struct
import sys
import zlib

import numpy as np

__all__ = ["FRAME_ECHO", "Frame", "FrameReader", "StreamError", "decode", "encode_pam",
           "encode_pfm", "encode_png", "encode_pnm", "read_frames", "serve", "with_frame_echo",
           "write_frame"]

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FORMATS = ("png", "pnm", "pam", "pfm")
_WHITESPACE = b" \t\n\r\v\f"
_MAX_CHUNK = 0x7FFFFFFF  # the PNG specification's limit on a chunk's length
_MAX_HEADER = 4096       # bytes of a netpbm header (comments included) before we give up
_TUPLTYPES = {1: "GRAYSCALE", 2: "GRAYSCALE_ALPHA", 3: "RGB", 4: "RGB_ALPHA"}
FRAME_ECHO = "eq_frame"  # the stream protocol's frame echo


class StreamError(Exception):
    """A frame that is cut short, mis-framed or in a format this module does not read."""


class Frame:
    """One frame of a stream.

    number    1-based position in the stream
    format    "png", "pnm", "pam" or "pfm"
    image     H x W x C numpy array (see the module's documentation), or None when the reader
              was asked not to decode
    data      the frame's bytes exactly as read (forward them, or save them, unchanged)
    maxval    the netpbm maxval (PNG: 255 or 65535; PFM: None)
    tupltype  PAM's TUPLTYPE ("" when absent; None for other formats)
    width, height, channels   from the header, also when the frame is not decoded
    """

    __slots__ = ("number", "format", "image", "data", "maxval", "tupltype", "width", "height",
                 "channels")

    def __init__(self, number, fmt, data, width, height, channels, maxval=None, tupltype=None,
                 image=None):
        self.number, self.format, self.data = number, fmt, data
        self.width, self.height, self.channels = width, height, channels
        self.maxval, self.tupltype, self.image = maxval, tupltype, image

    def __repr__(self):
        return "Frame(%d, %s, %dx%dx%d)" % (self.number, self.format, self.width, self.height,
                                            self.channels)


class FrameReader:
    """Reads the frames of a binary stream one at a time; iterate over it, or call read().

    stream   a binary file object: sys.stdin.buffer, open(path, "rb"), a pipe's file object;
             raw (unbuffered) streams that return short reads are fine
    name     how messages name the stream ("standard input", "'x.pam'")
    decode   False to only delimit frames (Frame.image is None): the cheapest way to consume
             a stream, e.g. for a policy that answers without looking
    """

    def __init__(self, stream, name="standard input", decode=True):
        if isinstance(stream, io.TextIOBase):
            stream = stream.buffer
        self._stream = stream
        self.name = name
        self.decode = decode
        self.frames_read = 0
        self._after_netpbm = False

    def __iter__(self):
        while True:
            frame = self.read()
            if frame is None:
                return
            yield frame

    def read(self):
        """The next frame, or None at a clean end of the stream. Raises StreamError."""
        number = self.frames_read + 1
        what = "frame %d of %s" % (number, self.name)
        first = self._stream.read(1)
        while first and self._after_netpbm and first in _WHITESPACE:
            first = self._stream.read(1)
        if not first:
            return None
        if first == PNG_MAGIC[:1]:
            frame = self._read_png(number, what, first)
        elif first == b"P":
            second = self._exact(1, what, "it ends inside its magic number", first)
            if second == b"P7":
                frame = self._read_pam(number, what, second)
            elif second in (b"P5", b"P6"):
                frame = self._read_pnm(number, what, second)
            elif second in (b"Pf", b"PF"):
                frame = self._read_pfm(number, what, second)
            else:
                raise StreamError("%s is not a frame eqstream reads (starts with %r; it reads "
                                  "P5, P6, P7, Pf, PF and PNG)" % (what, second))
        else:
            raise StreamError("%s is not a frame eqstream reads (starts with byte %02x)"
                              % (what, first[0]))
        self.frames_read = number
        self._after_netpbm = frame.format != "png"
        return frame

    # -- reading exactly ---------------------------------------------------------------------

    def _exact(self, count, what, short, prefix=b""):
        """`prefix` + exactly `count` more bytes; StreamError(what + short) when cut short."""
        parts, got = [prefix], 0
        while got < count:
            part = self._stream.read(count - got)
            if not part:
                raise StreamError("%s is truncated: %s" % (what, short.format(got=got)))
            parts.append(part)
            got += len(part)
        return b"".join(parts)

    def _pixels(self, header, count, what):
        return self._exact(count, what, "expected %d bytes of pixels, got {got}" % count,
                           header)

    def _header_byte(self, buf, what):
        """Reads one byte of a netpbm header and appends it to `buf`."""
        byte = self._stream.read(1)
        if not byte:
            raise StreamError("%s is truncated: it ends inside its netpbm header" % what)
        buf += byte
        if len(buf) > _MAX_HEADER:
            raise StreamError("%s has a bad netpbm header: longer than %d bytes"
                              % (what, _MAX_HEADER))
        return byte

    def _tokens(self, data, count, what):
        """Reads `count` whitespace-separated header tokens after `data` (comments skipped),
        and the one whitespace byte after the last; returns (tokens, header bytes)."""
        buf = bytearray(data)
        tokens, token, comment = [], bytearray(), False
        while len(tokens) < count:
            byte = self._header_byte(buf, what)
            if comment:
                comment = byte not in b"\n\r"
            elif byte in _WHITESPACE:
                if token:
                    tokens.append(bytes(token))
                    token = bytearray()
            elif byte == b"#" and not token:
                comment = True
            else:
                token += byte
        return tokens, bytes(buf)

    # -- netpbm ------------------------------------------------------------------------------

    def _read_pnm(self, number, what, magic):
        tokens, header = self._tokens(magic, 3, what)
        width, height, maxval = (_header_int(t, what, name)
                                 for t, name in zip(tokens, ("width", "height", "maxval")))
        if not 1 <= maxval <= 65535:
            raise StreamError("%s has a bad netpbm header: its maxval is %d (1 to 65535)"
                              % (what, maxval))
        channels = 1 if magic == b"P5" else 3
        size = width * height * channels * (1 if maxval < 256 else 2)
        data = self._pixels(header, size, what)
        frame = Frame(number, "pnm", data, width, height, channels, maxval)
        if self.decode:
            frame.image = _netpbm_image(data, len(header), width, height, channels, maxval)
        return frame

    def _read_pam(self, number, what, magic):
        buf = bytearray(magic)
        fields, tupltype, line = {}, [], bytearray()
        while True:
            byte = self._header_byte(buf, what)
            if byte != b"\n":
                line += byte
                continue
            text = line.strip()
            line = bytearray()
            if not text or text.startswith(b"#"):
                continue
            if text == b"ENDHDR":
                break
            key, _, value = text.partition(b" ")
            key, value = key.decode("latin-1"), value.strip()
            if key == "TUPLTYPE":
                tupltype.append(value.decode("latin-1"))
            elif key in ("WIDTH", "HEIGHT", "DEPTH", "MAXVAL"):
                fields[key] = _header_int(value, what, key)
            else:
                raise StreamError("%s has a bad netpbm header: unknown line %r"
                                  % (what, text.decode("latin-1")))
        for key in ("WIDTH", "HEIGHT", "DEPTH", "MAXVAL"):
            if key not in fields:
                raise StreamError("%s has a bad netpbm header: no %s line" % (what, key))
        width, height = fields["WIDTH"], fields["HEIGHT"]
        channels, maxval = fields["DEPTH"], fields["MAXVAL"]
        if not 1 <= channels <= 4:
            raise StreamError("%s has a bad netpbm header: its DEPTH is %d; eqstream reads 1 to 4 "
                              "channels" % (what, channels))
        if not 1 <= maxval <= 65535:
            raise StreamError("%s has a bad netpbm header: its MAXVAL is %d (1 to 65535)"
                              % (what, maxval))
        header = bytes(buf)
        size = width * height * channels * (1 if maxval < 256 else 2)
        data = self._pixels(header, size, what)
        frame = Frame(number, "pam", data, width, height, channels, maxval, " ".join(tupltype))
        if self.decode:
            frame.image = _netpbm_image(data, len(header), width, height, channels, maxval)
        return frame

    def _read_pfm(self, number, what, magic):
        tokens, header = self._tokens(magic, 3, what)
        width = _header_int(tokens[0], what, "width")
        height = _header_int(tokens[1], what, "height")
        try:
            scale = float(tokens[2])
        except ValueError:
            raise StreamError("%s has a bad netpbm header: its scale is %r"
                              % (what, tokens[2].decode("latin-1"))) from None
        if scale == 0 or scale != scale:
            raise StreamError("%s has a bad netpbm header: its scale is %s" % (what, scale))
        channels = 1 if magic == b"Pf" else 3
        data = self._pixels(header, width * height * channels * 4, what)
        frame = Frame(number, "pfm", data, width, height, channels)
        if self.decode:
            dtype = "<f4" if scale < 0 else ">f4"
            raw = np.frombuffer(data, dtype, width * height * channels, len(header))
            frame.image = raw.reshape(height, width, channels)[::-1].astype(np.float32)
        return frame

    # -- PNG ---------------------------------------------------------------------------------

    def _read_png(self, number, what, first):
        signature = self._exact(7, what, "it ends inside the PNG signature", first)
        if signature != PNG_MAGIC:
            raise StreamError("%s is not a frame eqstream reads (a bad PNG signature)" % what)
        parts, chunks = [signature], []
        while True:
            head = self._stream.read(8)
            if len(head) < 8:
                head = self._exact(8 - len(head), what, "it ends %s" % (
                    "inside a PNG chunk's header (%d of 8 bytes)" if head else
                    "before its IEND chunk (after %d chunks)") % (len(head) or len(chunks)), head)
            length, kind = struct.unpack(">I4s", head)
            name = kind.decode("latin-1")
            if length > _MAX_CHUNK:
                raise StreamError("%s is not a valid PNG: chunk '%s' claims %d bytes"
                                  % (what, name, length))
            if not chunks and kind != b"IHDR":
                raise StreamError("%s is not a valid PNG: its first chunk is '%s', not 'IHDR'"
                                  % (what, name))
            body = self._exact(length + 4, what,
                               "expected %d bytes of PNG chunk '%s', got {got}" % (length + 4, name))
            crc = struct.unpack(">I", body[-4:])[0]
            if zlib.crc32(kind + body[:-4]) & 0xFFFFFFFF != crc:
                raise StreamError("%s is not a valid PNG: %s: CRC error" % (what, name))
            parts += (head, body)
            chunks.append((kind, body[:-4]))
            if kind == b"IEND":
                break
        data = b"".join(parts)
        if len(chunks[0][1]) != 13:
            raise StreamError("%s is not a valid PNG: IHDR is %d bytes, not 13"
                              % (what, len(chunks[0][1])))
        width, height, depth, colour = struct.unpack(">IIBB", chunks[0][1][:10])
        channels = {0: 1, 2: 3, 3: 3, 4: 2, 6: 4}.get(colour, 0)
        frame = Frame(number, "png", data, width, height, channels,
                      65535 if depth == 16 else 255)
        if self.decode:
            frame.image = _decode_png_chunks(chunks, what, data)
        return frame


def _header_int(token, what, name):
    try:
        value = int(token)
    except ValueError:
        value = -1
    if value < 0 or (name.lower() in ("width", "height") and value == 0):
        raise StreamError("%s has a bad netpbm header: its %s is %r"
                          % (what, name, token.decode("latin-1")))
    return value


def _netpbm_image(data, offset, width, height, channels, maxval):
    count = width * height * channels
    if maxval < 256:
        image = np.frombuffer(data, np.uint8, count, offset).reshape(height, width, channels)
        if maxval != 255:
            image = _scale(image, maxval, 255, np.uint8)
        return image
    image = np.frombuffer(data, ">u2", count, offset).reshape(height, width, channels)
    image = image.astype(np.uint16)
    if maxval != 65535:
        image = _scale(image, maxval, 65535, np.uint16)
    return image


def _scale(image, maxval, full, dtype):
    """Samples in [0, maxval] to [0, full], rounded; samples above maxval are clamped."""
    wide = np.minimum(image.astype(np.int64), maxval)
    return ((wide * full + maxval // 2) // maxval).astype(dtype)


# -- PNG decoding ------------------------------------------------------------------------------

def _unfilter(raw, width, height, bpp, what):
    """Undoes the PNG row filters (types 0-4) of `raw`: returns height x (width * bpp) uint8.

    Rows filtered with None or Sub (all the rows eq-tools write) do not depend on the row above:
    they are undone together by numpy. Up rows are a numpy operation each; Average and Paeth
    depend on the byte to their left, so they are a Python loop per byte (slow for large images,
    fine for a few hundred pixels a side)."""
    stride = width * bpp
    if len(raw) < height * (stride + 1):
        raise StreamError("%s is not a valid PNG: its image data is %d bytes, not %d"
                          % (what, len(raw), height * (stride + 1)))
    rows = np.frombuffer(raw, np.uint8, height * (stride + 1)).reshape(height, stride + 1)
    kinds, lines = rows[:, 0], rows[:, 1:]
    if kinds.max(initial=0) > 4:
        y = int(np.argmax(kinds > 4))
        raise StreamError("%s is not a valid PNG: row %d has filter type %d"
                          % (what, y, kinds[y]))
    out = np.empty((height, stride), np.uint8)
    none, sub = kinds == 0, kinds == 1
    out[none] = lines[none]
    # Sub: a running sum per channel along the row, modulo 256.
    out[sub] = np.cumsum(lines[sub].reshape(-1, width, bpp), axis=1,
                         dtype=np.uint8).reshape(-1, stride)
    zero = np.zeros(stride, np.uint8)
    for y in np.flatnonzero(kinds >= 2):  # in order: each needs the row above, already done
        prior = out[y - 1] if y > 0 else zero
        if kinds[y] == 2:  # Up
            out[y] = lines[y] + prior
        else:
            out[y] = np.frombuffer(_unfilter_serial(int(kinds[y]), lines[y].tobytes(),
                                                    prior.tobytes(), bpp), np.uint8)
    return out


def _unfilter_serial(kind, line, prior, bpp):
    cur = bytearray(line)
    for i in range(len(cur)):
        a = cur[i - bpp] if i >= bpp else 0
        b = prior[i]
        if kind == 3:
            pred = (a + b) >> 1
        else:
            c = prior[i - bpp] if i >= bpp else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
        cur[i] = (cur[i] + pred) & 0xFF
    return bytes(cur)


def _decode_png_chunks(chunks, what, data):
    width, height, depth, colour, compression, filtering, interlace = struct.unpack(
        ">IIBBBBB", chunks[0][1])
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(colour)
    if channels is None or compression != 0 or filtering != 0:
        raise StreamError("%s is not a valid PNG: colour type %d, compression %d, filter %d"
                          % (what, colour, compression, filtering))
    if depth not in (8, 16) or interlace != 0 or (colour == 3 and depth != 8):
        return _decode_png_pil(data, what, depth, interlace)
    if width == 0 or height == 0:
        raise StreamError("%s is not a valid PNG: its size is %dx%d" % (what, width, height))
    idat = b"".join(body for kind, body in chunks if kind == b"IDAT")
    try:
        raw = zlib.decompress(idat)
    except zlib.error as e:
        raise StreamError("%s is not a valid PNG: IDAT: %s" % (what, e)) from None
    bpp = channels * depth // 8
    pixels = _unfilter(raw, width, height, bpp, what)
    if depth == 16:
        image = pixels.view(">u2").reshape(height, width, channels).astype(np.uint16)
    else:
        image = pixels.reshape(height, width, channels)
    if colour == 3:
        palettes = [body for kind, body in chunks if kind == b"PLTE"]
        if not palettes or len(palettes[0]) % 3:
            raise StreamError("%s is not a valid PNG: the palette image has no PLTE chunk" % what)
        palette = np.frombuffer(palettes[0], np.uint8).reshape(-1, 3)
        if image.max() >= len(palette):
            raise StreamError("%s is not a valid PNG: an index is beyond its palette" % what)
        image = palette[image[:, :, 0]]
    return image


def _decode_png_pil(data, what, depth, interlace):
    try:
        from PIL import Image  # optional: only for what the numpy decoder does not do
    except ImportError:
        raise StreamError("%s is a PNG eqstream cannot decode without PIL (bit depth %d, "
                          "interlace %d)" % (what, depth, interlace)) from None
    try:
        with Image.open(io.BytesIO(data)) as png:
            if png.mode == "P":
                png = png.convert("RGBA" if "transparency" in png.info else "RGB")
            elif png.mode == "1":
                png = png.convert("L")
            image = np.asarray(png)
    except (OSError, ValueError) as e:
        raise StreamError("%s is not a valid PNG: %s" % (what, e)) from None
    if image.dtype not in (np.uint8, np.uint16):
        image = image.astype(np.uint16)
    return image.reshape(image.shape[0], image.shape[1], -1)


# -- convenience -------------------------------------------------------------------------------

def read_frames(stream, name="standard input", decode=True):
    """Iterates over the frames of a binary stream (see FrameReader)."""
    return iter(FrameReader(stream, name, decode))


def decode(data, name="the image"):
    """The image (H x W x C array) of the first frame in `data` (bytes). Raises StreamError."""
    frame = FrameReader(io.BytesIO(data), name).read()
    if frame is None:
        raise StreamError("%s holds no image" % name)
    return frame.image


def _as_3d(image):
    image = np.asarray(image)
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError("an image is H x W or H x W x C, not %s" % (image.shape,))
    return image


def encode_pam(image, tupltype=None, maxval=None):
    """One P7 frame of a uint8 or uint16 image (1 to 4 channels). TUPLTYPE defaults to
    GRAYSCALE, GRAYSCALE_ALPHA, RGB or RGB_ALPHA by channel count ("" writes none)."""
    image = _as_3d(image)
    height, width, channels = image.shape
    if not 1 <= channels <= 4:
        raise ValueError("a PAM frame has 1 to 4 channels, not %d" % channels)
    maxval = maxval or (65535 if image.dtype == np.uint16 else 255)
    if tupltype is None:
        tupltype = _TUPLTYPES[channels]
    header = "P7\nWIDTH %d\nHEIGHT %d\nDEPTH %d\nMAXVAL %d\n%sENDHDR\n" % (
        width, height, channels, maxval, "TUPLTYPE %s\n" % tupltype if tupltype else "")
    return header.encode("ascii") + _samples(image, maxval)


def encode_pnm(image, maxval=None):
    """One P5 (1 channel) or P6 (3 channels) frame of a uint8 or uint16 image."""
    image = _as_3d(image)
    height, width, channels = image.shape
    if channels not in (1, 3):
        raise ValueError("a PNM frame has 1 or 3 channels, not %d" % channels)
    maxval = maxval or (65535 if image.dtype == np.uint16 else 255)
    header = "P%d\n%d %d\n%d\n" % (5 if channels == 1 else 6, width, height, maxval)
    return header.encode("ascii") + _samples(image, maxval)


def _samples(image, maxval):
    if maxval < 256:
        if image.dtype != np.uint8:
            raise ValueError("maxval %d needs uint8 samples, not %s" % (maxval, image.dtype))
        return np.ascontiguousarray(image).tobytes()
    if image.dtype != np.uint16:
        raise ValueError("maxval %d needs uint16 samples, not %s" % (maxval, image.dtype))
    return image.astype(">u2").tobytes()


def encode_pfm(image):
    """One PF (3 channels) or Pf (1 channel) frame of a float image, little-endian, rows
    bottom to top as the format says."""
    image = _as_3d(image)
    height, width, channels = image.shape
    if channels not in (1, 3):
        raise ValueError("a PFM frame has 1 or 3 channels, not %d" % channels)
    header = "%s\n%d %d\n-1\n" % ("Pf" if channels == 1 else "PF", width, height)
    return header.encode("ascii") + image[::-1].astype("<f4").tobytes()


def encode_png(image, level=6):
    """One non-interlaced PNG of a uint8 or uint16 image (1 to 4 channels: gray, gray+alpha,
    RGB, RGBA), every row with the Sub filter, compressed by zlib at `level`."""
    image = _as_3d(image)
    height, width, channels = image.shape
    if not 1 <= channels <= 4:
        raise ValueError("a PNG has 1 to 4 channels, not %d" % channels)
    if image.dtype == np.uint8:
        depth, rows = 8, np.ascontiguousarray(image).reshape(height, -1)
    elif image.dtype == np.uint16:
        depth = 16
        rows = np.frombuffer(image.astype(">u2").tobytes(), np.uint8).reshape(height, -1)
    else:
        raise ValueError("a PNG holds uint8 or uint16 samples, not %s" % image.dtype)
    bpp = channels * depth // 8
    filtered = np.empty((height, rows.shape[1] + 1), np.uint8)
    filtered[:, 0] = 1
    filtered[:, 1:bpp + 1] = rows[:, :bpp]
    filtered[:, bpp + 1:] = rows[:, bpp:] - rows[:, :-bpp]

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    colour = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    header = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)
    return (PNG_MAGIC + chunk(b"IHDR", header) +
            chunk(b"IDAT", zlib.compress(filtered.tobytes(), level)) + chunk(b"IEND", b""))


_ENCODERS = {"pam": encode_pam, "pnm": encode_pnm, "png": encode_png, "pfm": encode_pfm}


def encode(image, fmt):
    """The bytes of one frame of `image` in format `fmt` ("png", "pnm", "pam" or "pfm")."""
    if fmt not in _ENCODERS:
        raise ValueError("unknown frame format %r (png, pnm, pam or pfm)" % (fmt,))
    return _ENCODERS[fmt](image)


def write_frame(stream, image, fmt):
    """Writes one frame of `image` in format `fmt` to a binary stream and flushes it."""
    stream.write(encode(image, fmt))
    stream.flush()


# -- serving a policy --------------------------------------------------------------------------

def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError("%s is not JSON serialisable" % type(value).__name__)


def action_line(action):
    """The compact one-line JSON text of an action (numpy values converted); raises ValueError
    for what JSON cannot hold (NaN, infinities, other objects)."""
    try:
        return json.dumps(action, separators=(",", ":"), allow_nan=False, default=_json_default)
    except TypeError as e:
        raise ValueError(str(e)) from None


def with_frame_echo(answer, number):
    """`answer` with the frame echo "eq_frame": number added, when it is an object (a dict) that
    has none; anything else unchanged."""
    if isinstance(answer, dict) and FRAME_ECHO not in answer:
        answer = dict(answer)
        answer[FRAME_ECHO] = number
    return answer


def serve(act, stdin=None, stdout=None, prog=None, decode=True, frames=False, echo_frame=True):
    """The stream-filter loop: for each frame on `stdin` (default sys.stdin.buffer), calls
    act(image), or act(frame) with frames=True, and writes its answer to `stdout` (default
    sys.stdout) as one compact JSON line, flushed before the next frame is read; with
    echo_frame, an object answer carries "eq_frame": the frame's number (with_frame_echo).

    decode=False leaves frames undecoded (use with frames=True: frame.data, frame.width, ...).
    Returns the exit status: 0 at a clean end of input; 2 after a bad frame, an answer that is
    not JSON, or a closed standard output, with one line "PROG: message" on stderr (PROG
    defaults to the script's name). Exceptions raised by act() propagate."""
    prog = prog or (sys.argv[0].rsplit("/", 1)[-1] if sys.argv and sys.argv[0] else "eqstream")
    stdin = stdin if stdin is not None else sys.stdin.buffer
    stdout = stdout if stdout is not None else sys.stdout
    reader = FrameReader(stdin, "standard input", decode)
    try:
        for frame in reader:
            answer = act(frame if frames else frame.image)
            if echo_frame:
                answer = with_frame_echo(answer, frame.number)
            try:
                line = action_line(answer)
            except ValueError as e:
                print("%s: the answer to frame %d is not JSON: %s" % (prog, frame.number, e),
                      file=sys.stderr)
                return 2
            stdout.write(line + "\n")
            stdout.flush()
    except StreamError as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 2
    except BrokenPipeError:
        print("%s: standard output was closed after %d frames" % (prog, reader.frames_read),
              file=sys.stderr)
        try:  # what is left in the buffer goes nowhere, so that the exit does not fail on it
            os.dup2(os.open(os.devnull, os.O_WRONLY), stdout.fileno())
        except (AttributeError, OSError, ValueError):
            pass
        return 2
    return 0


def _info(argv):
    path = argv[0] if argv else "-"
    stream = sys.stdin.buffer if path == "-" else open(path, "rb")
    name = "standard input" if path == "-" else "'%s'" % path
    try:
        for frame in FrameReader(stream, name):
            print(json.dumps({"frame": frame.number, "format": frame.format,
                              "width": frame.width, "height": frame.height,
                              "channels": frame.image.shape[2], "dtype": str(frame.image.dtype),
                              "maxval": frame.maxval, "tupltype": frame.tupltype,
                              "bytes": len(frame.data)}), flush=True)
    except StreamError as e:
        print("eqstream.py: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] != "info" or len(sys.argv) > 3:
        print("usage: eqstream.py info [FILE]   (one JSON line per frame)", file=sys.stderr)
        sys.exit(2)
    sys.exit(_info(sys.argv[2:]))
