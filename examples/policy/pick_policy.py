#!/usr/bin/python3
"""pick_policy.py: a tiny top-down pick policy that is deliberately NOT equivariant.

Reads one image on stdin (PNG, or binary netpbm: PGM/PPM P5/P6, PAM P7; 8-bit) and prints one
JSON action on stdout:

    {"pick": [x, y], "angle": radians}

in the image's pixel frame: x = column, y = row (pixel centres, [0, 0] = top-left pixel), the
angle counter-clockwise as displayed (conventions section 1).

What it does, and why turning the scene does not turn its action:
  - the brightest object is the connected region of bright pixels (above the midpoint between
    the table's median brightness and the brightest pixel) that holds the brightest pixel;
  - pick = the object's topmost pixel, the leftmost of those. "Topmost-leftmost" is tied to the
    image axes: turn the scene a quarter turn and another corner of the object is topmost-left;
  - angle = the object's principal axis, folded into [0, pi/2). A grasp axis is defined up to
    half a turn (period pi); folding it to a quarter turn is a bias: after a quarter turn of the
    scene the axis has turned by pi/2, and the folded angle comes out the same.
Wrapped in eq-canon / eq-uncanon, the same policy becomes equivariant (see ../demo.sh).

The environment variable EQ_INSTRUCTION, when set, is accepted and ignored. Only numpy and the
standard library are used; the PNG decoder handles 8-bit (and 16-bit, reduced to 8-bit) gray,
gray+alpha, RGB, RGBA and palette images, filter types 0-4, without interlacing.
"""

import json
import struct
import sys
import zlib

import numpy as np

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class BadImage(Exception):
    pass


def _unfilter(raw, width, height, bpp):
    """Undoes the PNG row filters (types 0-4) of `raw`; returns rows x (width * bpp) uint8."""
    stride = width * bpp
    if len(raw) < height * (stride + 1):
        raise BadImage("the PNG's image data is too short")
    rows = np.frombuffer(raw, np.uint8, height * (stride + 1)).reshape(height, stride + 1)
    out = np.zeros((height, stride), np.uint8)
    prior = np.zeros(stride, np.int32)
    for y in range(height):
        kind, line = rows[y, 0], rows[y, 1:].astype(np.int32)
        if kind == 0:
            cur = line
        elif kind == 1:  # Sub: a running sum per channel
            cur = np.cumsum(line.reshape(width, bpp), axis=0).reshape(stride) & 0xFF
        elif kind == 2:  # Up
            cur = (line + prior) & 0xFF
        elif kind in (3, 4):  # Average, Paeth: each byte depends on the one before it
            cur = np.zeros(stride, np.int32)
            for i in range(stride):
                a = cur[i - bpp] if i >= bpp else 0
                b = prior[i]
                if kind == 3:
                    pred = (a + b) >> 1
                else:
                    c = prior[i - bpp] if i >= bpp else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (line[i] + pred) & 0xFF
        else:
            raise BadImage("unknown PNG filter type %d" % kind)
        out[y] = cur
        prior = cur.astype(np.int32)
    return out


def decode_png(data):
    """Returns an H x W x C uint8 array (C = 1, 2, 3 or 4) from the bytes of one PNG."""
    pos, idat, palette, header = 8, [], None, None
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"PLTE":
            palette = np.frombuffer(body, np.uint8).reshape(-1, 3)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise BadImage("the PNG has no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(colour)
    if channels is None or depth not in (8, 16) or interlace != 0:
        raise BadImage("unsupported PNG: colour type %d, bit depth %d, interlace %d"
                       % (colour, depth, interlace))
    bpp = channels * depth // 8
    pixels = _unfilter(zlib.decompress(b"".join(idat)), width, height, bpp)
    image = pixels.reshape(height, width, bpp)
    if depth == 16:
        image = image[:, :, 0::2]  # the high bytes
    if colour == 3:
        if palette is None:
            raise BadImage("the palette PNG has no PLTE chunk")
        image = palette[image[:, :, 0]]
    return image


def _netpbm_tokens(data, pos, count):
    """Reads `count` header tokens (skipping whitespace and comments); returns them and the end."""
    tokens = []
    while len(tokens) < count:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while pos < len(data) and data[pos:pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        if start == pos:
            raise BadImage("the netpbm header is cut short")
        tokens.append(data[start:pos])
    return tokens, pos + 1  # one whitespace byte ends the header


def decode_netpbm(data):
    """Returns an H x W x C uint8 array from binary PGM (P5), PPM (P6) or PAM (P7)."""
    magic = data[:2]
    if magic in (b"P5", b"P6"):
        (w, h, maxval), pos = _netpbm_tokens(data, 2, 3)
        width, height, depth, maxval = int(w), int(h), (1 if magic == b"P5" else 3), int(maxval)
    else:
        fields, pos = {}, 2
        while True:
            line_end = data.index(b"\n", pos)
            line = data[pos:line_end].strip()
            pos = line_end + 1
            if line == b"ENDHDR":
                break
            if line and not line.startswith(b"#"):
                key, _, value = line.partition(b" ")
                fields[key] = value.strip()
        width, height = int(fields[b"WIDTH"]), int(fields[b"HEIGHT"])
        depth, maxval = int(fields[b"DEPTH"]), int(fields[b"MAXVAL"])
    if maxval > 255:
        raw = np.frombuffer(data, ">u2", width * height * depth, pos)
        return (raw >> 8).astype(np.uint8).reshape(height, width, depth)
    return np.frombuffer(data, np.uint8, width * height * depth, pos).reshape(height, width, depth)


def decode_image(data):
    if data.startswith(PNG_MAGIC):
        return decode_png(data)
    if data[:2] in (b"P5", b"P6", b"P7"):
        return decode_netpbm(data)
    raise BadImage("the input is neither PNG nor binary PGM/PPM/PAM")


def brightest_object(image):
    """The pixels (rows, cols) of the bright connected region holding the brightest pixel."""
    colour = image[:, :, :3] if image.shape[2] >= 3 else image[:, :, :1]
    grey = colour.astype(np.float64).mean(axis=2)
    threshold = (np.median(grey) + grey.max()) / 2.0
    mask = grey > threshold
    seed = np.unravel_index(np.argmax(grey), grey.shape)
    seen = np.zeros_like(mask)
    seen[seed] = True
    stack, rows, cols = [seed], [], []
    height, width = mask.shape
    while stack:  # flood fill, 4-connected
        y, x = stack.pop()
        rows.append(y)
        cols.append(x)
        for ny, nx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
            if 0 <= ny < height and 0 <= nx < width and mask[ny, nx] and not seen[ny, nx]:
                seen[ny, nx] = True
                stack.append((ny, nx))
    return np.array(rows), np.array(cols)


def act(image):
    rows, cols = brightest_object(image)
    top = rows.min()
    left = cols[rows == top].min()
    # The principal axis in display coordinates (u right, v up), as an angle CCW from +x.
    u = cols - cols.mean()
    v = -(rows - rows.mean())
    axis = 0.5 * np.arctan2(2.0 * (u * v).mean(), (u * u).mean() - (v * v).mean())
    angle = float(np.mod(axis, np.pi / 2))  # the bias: [0, pi/2) instead of a half turn
    return {"pick": [int(left), int(top)], "angle": angle}


def main():
    try:
        image = decode_image(sys.stdin.buffer.read())
    except (BadImage, ValueError, KeyError, zlib.error) as e:
        print("pick_policy.py: cannot read the image: %s" % e, file=sys.stderr)
        return 2
    print(json.dumps(act(image)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
