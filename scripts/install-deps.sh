#!/usr/bin/env bash
# Installs every build, test and runtime dependency from Debian 12 packages.
# Idempotent: apt-get skips what is already installed. Single source of truth
# for README command (1), command (2) and .ci/run.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ca-certificates
  # The package: man pages from --help, and file(1), which cpack -G DEB's
  # dependency scan (dpkg-shlibdeps) needs to find the ELF binaries.
  help2man file
  libtorch-dev
  # libtorch is satisfied by the reference libblas3 (about 30x slower); name
  # OpenBLAS explicitly. The OpenMP flavour matches libtorch's own threading.
  libopenblas0-openmp
  libopenmesh-dev libtinyobjloader-dev
  # KD-tree of the ablation's mesh metrics (header-only).
  libnanoflann-dev
  # Animated GIF turntables (render --turntable, the viewer's Export panel).
  libgif-dev
  # scripts/ablate_remeshing.sh: the budget sweep's plot (docs/remeshing-budgets.png).
  gnuplot-nox
  # glTF 2.0 (.glb) export of meshes.
  libtinygltf-dev
  libglfw3-dev libimgui-dev libglm-dev libosmesa6-dev libstb-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  zlib1g-dev libpcre2-dev
  libcurl4-openssl-dev
  googletest libgtest-dev libbenchmark-dev
  # scripts/fuzz.sh: clang-14 and libFuzzer's runtime (libclang-rt-14-dev is
  # only recommended by clang, and recommends are not installed), ccache for
  # its rebuilds, llvm for llvm-symbolizer (readable sanitizer stack traces).
  clang libclang-rt-14-dev llvm ccache
  # The viewer's window under Xvfb: GLX and Mesa's software (llvmpipe) driver.
  xvfb xauth libglx-mesa0 libgl1-mesa-dri
  # ctest cli.batch_slurm_array: a throwaway single-node Slurm for the batch
  # array test (the daemons, not the slurm-wlm metapackage and its 30 plugin
  # packages: 3 MB download, 13 MB installed; no service is configured).
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
