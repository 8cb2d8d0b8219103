#!/usr/bin/env bash
# The CUDA backend's GPU check in one go (benchmarks/README.md, docs/solver.md 15): equivalence
# with the CPU, throughput at N = 40 / 80 / 160 against this machine's CPU cores, and the resonant
# scene at N = 80 (16 periods) and N = 160 (what is left of the budget), under 10 minutes.
#
#   bash benchmarks/gpu_check.sh                 # results in $OUT, else ./gpu-check-out
#   bash benchmarks/gpu_check.sh --resume        # continue the resonant runs from their state files
#   NUMBA_ENABLE_CUDASIM=1 bash benchmarks/gpu_check.sh --smoke   # N = 6 on the simulator, no GPU
#
# Works offline on a bare GPU machine with numpy, scipy, numba and numba-cuda: the project runs from
# the working tree (PYTHONPATH=src), nothing is installed and no package index is asked.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${OUT:-$PWD/gpu-check-out}"
mkdir -p "$out"
export PYTHONPATH="$PWD/src${PYTHONPATH:+:$PYTHONPATH}"
python="${PYTHON:-python3}"
{
    date -u +%Y-%m-%dT%H:%M:%SZ
    git rev-parse HEAD 2>/dev/null || true
    "$python" -c "import numba, numpy; print('numba', numba.__version__, 'numpy', numpy.__version__)"  || true
    "$python" -c "import numba_cuda; print('numba-cuda', numba_cuda.__version__)" || true
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv || true
    nproc
} > "$out/environment.txt" 2>&1
"$python" benchmarks/gpu_check.py --require-gpu --out "$out" "$@" 2>&1 | tee "$out/gpu_check.log"
exit "${PIPESTATUS[0]}"
