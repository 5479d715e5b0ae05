#!/usr/bin/env bash
# Install Mitsuba 3 (+ numpy) and the LLVM library that its fast CPU backend (llvm_ad_rgb) needs.
# Idempotent: re-running it only checks. Meant for a fresh Debian 12 (bookworm) machine, run as root
# (or with sudo available). Not used by CI.
#
#   bash benches/mitsuba/setup.sh
#   source benches/mitsuba/env.sh      # exports DRJIT_LIBLLVM_PATH for the current shell
set -euo pipefail

PY=${PYTHON:-python3}
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# 1. Python packages (PyPI wheels ship the scalar_* and llvm_ad_* variants).
if "$PY" -c "import mitsuba, numpy" 2>/dev/null; then
  echo "mitsuba $("$PY" -c 'import mitsuba; print(mitsuba.__version__)') already installed"
else
  "$PY" -m pip install mitsuba numpy
fi

# 2. libLLVM for Dr.Jit's LLVM backend. Debian 12 ships libllvm19 in main (1:19.1.7-3~deb12u1).
find_llvm() {
  for f in /usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
           /usr/lib/x86_64-linux-gnu/libLLVM-19.so.1 /usr/lib/llvm-19/lib/libLLVM.so \
           /usr/lib/aarch64-linux-gnu/libLLVM-19.so; do
    if [ -e "$f" ]; then echo "$f"; return 0; fi
  done
  return 1
}
if LLVM_SO="$(find_llvm)"; then
  echo "libLLVM 19 already present: $LLVM_SO"
else
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y libllvm19
  LLVM_SO="$(find_llvm)"
fi

# 3. Remember the path for later shells.
echo "export DRJIT_LIBLLVM_PATH=$LLVM_SO" > "$HERE/env.sh"
export DRJIT_LIBLLVM_PATH="$LLVM_SO"

# 4. Check that both variants load and render.
"$PY" - <<'PYEOF'
import mitsuba as mi
for v in ("scalar_rgb", "llvm_ad_rgb"):
    mi.set_variant(v)
    img = mi.render(mi.load_dict(mi.cornell_box()), spp=1)
    print(f"{v}: ok, image {tuple(mi.TensorXf(img).shape)}")
PYEOF
echo "done. In new shells: export DRJIT_LIBLLVM_PATH=$LLVM_SO  (or: source $HERE/env.sh)"
