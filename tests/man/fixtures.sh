#!/bin/bash
# Makes the files the EXAMPLES of man/*.[17] use, in the folder given:
#   bash tests/man/fixtures.sh DIR        (env EQ_SOURCE_DIR = repo root, optional)
#
# Fixtures (the pages' sources list the ones they use in a roff comment):
#   photo.png         a non-square colour photo, 451x300 RGB (scikit-image's chelsea.png)
#   camera.png        a square grey photo, 512x512 (scikit-image's camera.png)
#   coins.png         a non-square grey photo, 384x303 (scikit-image's coins.png)
#   height.pfm        a 1-channel float height map of photo.png's size (a bump, in metres)
#   a.pam, b.pam      two small 64x48 RGB PAM frames (P7), a bright blob in each
#   l.pgm, l-moved.pgm  a shaded L-shaped block on a black 48x40 table (P5), and the same
#                     block turned a quarter turn and moved elsewhere on a 40x48 table
#   scene.png         a tabletop scene: the first of $EQ_SOURCE_DIR/examples/scenes/*.png,
#                     or scikit-image's coffee.png when there is none
#   pick_policy.py    $EQ_SOURCE_DIR/examples/policy/pick_policy.py (a non-equivariant policy
#                     that reads an image on stdin and prints {"pick":[x,y],"angle":rad})
#   stream_policy.py  $EQ_SOURCE_DIR/examples/closedloop/policy.py (the same policy, persistent:
#                     one JSON line per frame of a stream on stdin); both are symbolic links
#   driver.py         $EQ_SOURCE_DIR/examples/closedloop/driver.py (a closed-loop environment
#                     that sends one frame, waits for the action, and sends the next)
#   top_light.py      $EQ_SOURCE_DIR/examples/scorers/top_light.py (an external scorer program)
#   standin_http.py   $EQ_SOURCE_DIR/tests/cli/serve/standin_http.py (a stand-in OpenVLA /
#                     OpenVLA-OFT policy server: standin_http.py PROTOCOL PORTFILE)
#   client_http.py    $EQ_SOURCE_DIR/tests/cli/serve/client_http.py (a client of those servers);
#                     both symbolic links
#   pick.schema.json  $EQ_SOURCE_DIR/examples/pick.schema.json, or an equivalent schema
#                     (/pick pixel_point, /angle planar_angle) when the file is not there yet
#   step.schema.json  $EQ_SOURCE_DIR/examples/libero_step.schema.json (a LIBERO step action)
#   rlds/             for eq-dataset.1 and eq-fit.1 only (PAGE given as the second argument), when protoc and
#                     python3-protobuf are installed: two RLDS shards of a LIBERO-like set,
#                     libero-train.tfrecord-0000{0,1}-of-00002, with dataset_info.json and
#                     features.json (tests/cli/rlds_fixture.py)
#   libero.hdf5       for eq-dataset.1 and eq-fit.1 only, when python3-h5py is installed: a LIBERO-layout file
#                     of two demos (tests/cli/hdf5_fixture.py)
#   demo.schema.json  $EQ_SOURCE_DIR/examples/libero_hdf5_step.schema.json
# Only perl and coreutils are needed; python is used only to find scikit-image's data when it
# is not at the Debian path, and for the RLDS shards.
set -euo pipefail

dir=${1:?usage: fixtures.sh DIR [PAGE]}
page=${2:-}
src=${EQ_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}

die() {
  echo "fixtures.sh: $*" >&2
  exit 2
}

data=/usr/lib/python3/dist-packages/skimage/data
if [ ! -r "$data/chelsea.png" ]; then
  data=$(/usr/bin/python3 -c 'import os, skimage; print(os.path.dirname(skimage.__file__) + "/data")' \
    2>/dev/null || true)
fi
[ -r "$data/chelsea.png" ] || die "cannot find scikit-image's data (install python3-skimage)"

cp "$data/chelsea.png" "$dir/photo.png"
cp "$data/camera.png" "$dir/camera.png"
cp "$data/coins.png" "$dir/coins.png"

scene=""
for f in "$src"/examples/scenes/*.png; do
  if [ -r "$f" ]; then
    scene=$f
    break
  fi
done
cp "${scene:-$data/coffee.png}" "$dir/scene.png"

# Linked, not copied: the scripts import their neighbours (../closedloop/eqstream.py) through
# their real paths.
if [ -r "$src/examples/policy/pick_policy.py" ]; then
  ln -s "$src/examples/policy/pick_policy.py" "$dir/pick_policy.py"
fi
if [ -r "$src/examples/closedloop/policy.py" ]; then
  ln -s "$src/examples/closedloop/policy.py" "$dir/stream_policy.py"
  ln -s "$src/examples/closedloop/driver.py" "$dir/driver.py"
fi
if [ -r "$src/tests/cli/serve/standin_http.py" ]; then
  ln -s "$src/tests/cli/serve/standin_http.py" "$dir/standin_http.py"
  ln -s "$src/tests/cli/serve/client_http.py" "$dir/client_http.py"
fi
if [ -r "$src/examples/scorers/top_light.py" ]; then
  cp "$src/examples/scorers/top_light.py" "$dir/top_light.py"
fi
if [ -r "$src/examples/pick.schema.json" ]; then
  cp "$src/examples/pick.schema.json" "$dir/pick.schema.json"
else
  cat >"$dir/pick.schema.json" <<'EOF'
{"fields": [{"path": "/pick", "type": "pixel_point"},
            {"path": "/angle", "type": "planar_angle"}]}
EOF
fi

cp "$src/examples/libero_step.schema.json" "$dir/step.schema.json"
if { [ "$page" = eq-dataset.1 ] || [ "$page" = eq-fit.1 ]; } && command -v protoc >/dev/null &&
  /usr/bin/python3 -c 'import google.protobuf, numpy, PIL' 2>/dev/null; then
  mkdir "$dir/.py" "$dir/rlds"
  protoc --python_out="$dir/.py" -I "$src/lib/eq/dataset/proto" \
    "$src"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto
  /usr/bin/python3 "$src/tests/cli/rlds_fixture.py" make "$dir/.py" "$dir/.rlds"
  mv "$dir"/.rlds/libero-train.* "$dir"/.rlds/*.json "$dir/rlds/"
  rm -rf "$dir/.py" "$dir/.rlds"
fi
if { [ "$page" = eq-dataset.1 ] || [ "$page" = eq-fit.1 ]; } && /usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null; then
  /usr/bin/python3 "$src/tests/cli/hdf5_fixture.py" make "$dir/.h5"
  mv "$dir/.h5/plain.hdf5" "$dir/libero.hdf5"
  rm -rf "$dir/.h5"
fi
cp "$src/examples/libero_hdf5_step.schema.json" "$dir/demo.schema.json"

# Two PAM frames with a Gaussian blob each, and a height map of photo.png's size.
perl - "$dir" <<'EOF'
use strict;
use warnings;
my $dir = shift;

sub pam {
  my ($path, $w, $h, $cx, $cy, @rgb) = @_;
  open(my $f, '>:raw', $path) or die "$path: $!";
  print $f "P7\nWIDTH $w\nHEIGHT $h\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n";
  for my $y (0 .. $h - 1) {
    for my $x (0 .. $w - 1) {
      my $v = exp(-(($x - $cx)**2 + ($y - $cy)**2) / 60.0);
      print $f pack('C3', map { int(20 + $_ * $v + 0.5) } @rgb);
    }
  }
  close($f) or die "$path: $!";
}
pam("$dir/a.pam", 64, 48, 15, 10, 230, 120, 40);
pam("$dir/b.pam", 64, 48, 50, 36, 40, 200, 120);

# An L of 4x14 and 10x4 pixels, shaded 90 + 4 y + 3 x: at (5, 3) on a 48x40 table, and turned
# a quarter turn counter-clockwise as displayed ((x, y) -> (y, 9 - x)) at (21, 30) on 40x48.
sub pgm {
  my ($path, $w, $h, $turned, $ox, $oy) = @_;
  my @pixels = (0) x ($w * $h);
  for my $y (0 .. 13) {
    for my $x (0 .. 9) {
      next unless $x < 4 || $y >= 10;
      my ($u, $v) = $turned ? ($y, 9 - $x) : ($x, $y);
      $pixels[($oy + $v) * $w + $ox + $u] = 90 + 4 * $y + 3 * $x;
    }
  }
  open(my $f, '>:raw', $path) or die "$path: $!";
  print $f "P5\n$w $h\n255\n", pack('C*', @pixels);
  close($f) or die "$path: $!";
}
pgm("$dir/l.pgm", 48, 40, 0, 5, 3);
pgm("$dir/l-moved.pgm", 40, 48, 1, 21, 30);

open(my $png, '<:raw', "$dir/photo.png") or die "photo.png: $!";
read($png, my $head, 24) == 24 or die "photo.png: short file";
close($png);
my ($w, $h) = unpack('N2', substr($head, 16, 8));
open(my $pfm, '>:raw', "$dir/height.pfm") or die "height.pfm: $!";
print $pfm "Pf\n$w $h\n-1.0\n";    # negative scale: little-endian floats
for (my $y = $h - 1; $y >= 0; --$y) {    # PFM rows run bottom to top
  print $pfm pack('f<*', map { 0.05 * exp(-(($_ - 0.7 * $w)**2 + ($y - 0.3 * $h)**2) / 3200.0) }
                          0 .. $w - 1);
}
close($pfm) or die "height.pfm: $!";
EOF
