#!/usr/bin/env bash
# Builds scripts/bench_pinocchio.cpp against the Pinocchio that the `pin`
# wheel installs in .venv (headers and shared libraries under cmeel.prefix,
# Eigen from the cmeel-eigen wheel) and prints ns per call. Run from the
# repository root after scripts/test.sh has made the venv.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
"$VENV/bin/pip" install -q cmeel-eigen >/dev/null
PREFIX=$("$VENV/bin/python" -c 'import cmeel, sys; print(cmeel.__path__[0] + ".prefix")' 2>/dev/null || true)
[ -d "$PREFIX" ] || PREFIX=$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix)
OUT=${OUT_DIR:-target}/bench_pinocchio
mkdir -p "$(dirname "$OUT")"
if [ ! -x "$OUT" ] || [ scripts/bench_pinocchio.cpp -nt "$OUT" ]; then
g++ -O3 -DNDEBUG -std=c++17 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 \
  -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
  -I"$PREFIX/include" -I"$PREFIX/include/eigen3" scripts/bench_pinocchio.cpp -o "$OUT" \
  -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_default -lboost_serialization -lboost_filesystem
fi
"$VENV/bin/python" -c '
import pinocchio as pin
pin.buildModelFromUrdf("urdf/allegro_hand_right.urdf").saveToBinary("'"$OUT"'.model.bin")'
"$OUT" "$OUT.model.bin"
