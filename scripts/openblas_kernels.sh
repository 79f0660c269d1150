# Sourced (bash) by scripts/check_experiments_unchanged.sh and by the ctest
# scripts that run on a chosen set of OpenBLAS's kernels (OPENBLAS_CORETYPE):
# which sets this CPU can run.

# kernels_run_here NAME: whether this CPU has the instructions of OpenBLAS's
# NAME kernels (OpenBLAS would fault otherwise)
kernels_run_here() {
  case "$1" in
    SkylakeX|Cooperlake|SapphireRapids) grep -qw avx512f /proc/cpuinfo ;;
    *) grep -qw avx2 /proc/cpuinfo && grep -qw fma /proc/cpuinfo ;;
  esac
}

# require_haswell_kernels: exit 77 (ctest: skipped) where the Haswell kernels,
# those the shipped results and models were made with, cannot run
require_haswell_kernels() {
  if ! kernels_run_here Haswell; then
    echo "no AVX2 and FMA: OpenBLAS's Haswell kernels do not run here"
    exit 77
  fi
}
