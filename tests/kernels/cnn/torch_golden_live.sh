#!/usr/bin/env bash
# Regenerates the PyTorch golden data with this machine's python3-torch and runs the fp32 golden test on it.
#   torch_golden_live.sh PYTHON MAKE_GOLDEN_PY OUT_DIR TEST_BINARY
# Exit 77 (CTest: skipped) when torch is not installed, except under CI=true, where that is a failure.
set -euo pipefail
python=$1 make_golden=$2 out=$3 test_binary=$4
if ! "$python" -c "import torch" 2>/dev/null; then
  echo "torch_golden_live: $python cannot import torch (install Debian's python3-torch: toolchains/install-deps.sh --torch)"
  if [ "${CI:-}" = "true" ]; then exit 1; fi
  exit 77
fi
rm -rf "$out"
"$python" "$make_golden" --out "$out"
ATTSLAM_CNN_GOLDEN_DIR="$out" "$test_binary"
