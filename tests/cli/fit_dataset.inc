# Shared by tests/cli/eq-fit_dataset.sh and cli/torch/eq-fit_torch_dataset.sh (sourced, not a
# test of its own): skips (exit 77) without h5py, numpy, PIL, python3-protobuf, protoc or the
# dataset plug-in; makes $tmp (removed at exit) and the datasets of fit_dataset_fixture.py in
# $d = $tmp/d; sets fit, py and fail=0.
fit="$EQ_BIN/eq-fit"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$py" -c 'import h5py, numpy, PIL, google.protobuf' 2>/dev/null || {
  echo "python3-h5py, python3-numpy, python3-pil or python3-protobuf is not installed" >&2; exit 77; }
command -v protoc >/dev/null || { echo "protoc is not installed" >&2; exit 77; }
[ -e "$EQ_BIN/plugins/eq_datasets.so" ] || {
  echo "the dataset plug-in was not built (libhdf5-dev, libprotobuf-dev)" >&2; exit 77; }
mkdir "$tmp/py"
protoc --python_out="$tmp/py" -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$(dirname "${BASH_SOURCE[0]}")/fit_dataset_fixture.py" make "$tmp/py" "$tmp/d" || exit 1
d=$tmp/d
