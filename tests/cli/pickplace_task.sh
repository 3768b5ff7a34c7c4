#!/usr/bin/env bash
# The pick-and-place benchmark's success test, scene generator, renderer, augmentation and
# statistics (examples/pickplace/test_task.py) against cases computed by hand. Skipped (77)
# without Debian's python3-numpy and python3-pil (scripts/setup-deps installs them).
set -u
py=/usr/bin/python3
if ! "$py" -c 'import numpy, PIL' 2>/dev/null; then
  echo "pickplace_task.sh: needs python3-numpy and python3-pil" >&2
  exit 77
fi
cd "$EQ_SOURCE_DIR/examples/pickplace" || exit 1
# Bytecode goes to a temporary folder, not into the source tree.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
PYTHONPYCACHEPREFIX="$tmp" exec "$py" -m unittest -v test_task
