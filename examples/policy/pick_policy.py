#!/usr/bin/python3
"""pick_policy.py: a tiny top-down pick policy that is deliberately NOT equivariant.

Reads one image on stdin (PNG, or binary netpbm: PGM/PPM P5/P6, PAM P7, PFM) and prints one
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
standard library are used; the images are decoded by ../closedloop/eqstream.py (16-bit samples
reduced to 8-bit). ../closedloop/policy.py is the same policy as a persistent stream filter.
"""

import json
import os
import sys

import numpy as np

# The frame decoder lives in ../closedloop/eqstream.py (found through this file's real path, so
# the script runs from any folder, also through a symbolic link).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))),
                                "closedloop"))
import eqstream  # noqa: E402

BadImage = eqstream.StreamError


def decode_image(data):
    """The first frame of `data` (PNG, P5, P6, P7 or PFM bytes) as an H x W x C array; 16-bit
    samples are reduced to their high byte. Raises BadImage."""
    image = eqstream.decode(data)
    if image.dtype == np.uint16:
        image = (image >> 8).astype(np.uint8)
    return image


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
    except BadImage as e:
        print("pick_policy.py: cannot read the image: %s" % e, file=sys.stderr)
        return 2
    print(json.dumps(act(image)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
