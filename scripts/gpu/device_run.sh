#!/usr/bin/env bash
# One call on a leased CUDA machine (docs/gpu.md):
# builds seil against that machine's PyTorch and the Debian packages in .gpu-debs/
# (scripts/gpu/fetch_debs.sh), then, within a time budget, runs the GPU items of the issues:
# `seil bench --device cuda` and the paper-protocol Table I grid (experiments/table1_paper_cuda.json),
# resuming it from results/table1_paper_cuda/ when that folder was carried. Everything it measured
# comes back under $OUT (docs/gpu.md says how to unpack it).
#
#   run(carry=[".gpu-debs", "results/table1_paper_cuda"], timeout_s=600,
#       command="SEIL_GPU_BUDGET_S=540 bash scripts/gpu/device_run.sh")
#
# The budget must end before the call's limit (timeout_s, or less where less device time is
# left: read `status` first; docs/gpu.md), or nothing is packed.
#
# Environment (all optional):
#   OUT                     where results go (the device tool sets it; default /tmp/seil-gpu-out)
#   SEIL_GPU_BUDGET_S       seconds the whole script may take (default 540: a 600 s call, with margin)
#   SEIL_GPU_DEVICE         cuda (default), or cpu to rehearse the script on a machine without one
#   SEIL_GPU_GRID           the grid file (default experiments/table1_paper_cuda.json)
#   SEIL_GPU_BENCH_FLAGS    extra `seil bench` flags (the rehearsal passes --quick)
#   SEIL_TORCH_CMAKE_PREFIX libtorch's CMake prefix (default: python3's torch.utils.cmake_prefix_path)
#   SEIL_CXX_STANDARD       17 or 20 (default: 20 for PyTorch 2.13 and later, else 17)
set -uo pipefail
cd "$(dirname "$0")/../.." || exit 1
start=$SECONDS
OUT=${OUT:-/tmp/seil-gpu-out}
mkdir -p "$OUT"
exec > >(tee "$OUT/device_run.log") 2>&1
tee_pid=$!
# The log's last lines reach the file before the call returns.
trap 'exec >&- 2>&-; wait $tee_pid' EXIT

budget=${SEIL_GPU_BUDGET_S:-540}
device=${SEIL_GPU_DEVICE:-cuda}
grid=${SEIL_GPU_GRID:-experiments/table1_paper_cuda.json}
grid_out=results/$(basename "$grid" .json)
left() { echo $((budget - (SECONDS - start))); }
say() { echo "[device_run +$((SECONDS - start)) s] $*"; }
fail() {
  say "FAILED: $*"
  exit 1
}
status=0  # a failed step after the build is reported, and what exists is still packed
failed() {
  say "FAILED: $*"
  status=1
}

say "what this machine has"
uname -srm
echo "cores: $(nproc)"
g++ --version | head -1
cmake --version | head -1
command -v ninja >/dev/null && echo "ninja $(ninja --version)"
command -v nvcc >/dev/null && nvcc --version | tail -1
command -v nvidia-smi >/dev/null && nvidia-smi -L
if [ -n "${SEIL_TORCH_CMAKE_PREFIX:-}" ]; then
  torch_prefix=$SEIL_TORCH_CMAKE_PREFIX
  torch_version=""
else
  torch_prefix=$(python3 -c 'import torch; print(torch.utils.cmake_prefix_path)') || fail "python3 has no torch"
  torch_version=$(python3 -c 'import torch; print(torch.__version__, "cuda", torch.version.cuda, torch.cuda.is_available())')
  echo "torch $torch_version"
  # Debian's libraries (spdlog, fmt) are built with the C++11 ABI: a libtorch without it cannot
  # link against them.
  [ "$(python3 -c 'import torch; print(torch._C._GLIBCXX_USE_CXX11_ABI)')" = True ] ||
    fail "this PyTorch is built with the old C++ ABI; Debian's libraries use the new one"
fi
std=${SEIL_CXX_STANDARD:-17}
if [ -z "${SEIL_CXX_STANDARD:-}" ] && [ -n "$torch_version" ]; then
  read -r major minor < <(echo "$torch_version" | sed -E 's/^([0-9]+)\.([0-9]+).*/\1 \2/')
  if [ "$major" -gt 2 ] || { [ "$major" -eq 2 ] && [ "$minor" -ge 13 ]; }; then std=20; fi
fi

say "unpacking $(ls .gpu-debs/*.deb 2>/dev/null | wc -l) packages"
ls .gpu-debs/*.deb >/dev/null 2>&1 || fail ".gpu-debs/ holds no .deb files: run scripts/gpu/fetch_debs.sh here and carry .gpu-debs"
prefix=/tmp/seil-prefix
rm -rf "$prefix"
mkdir -p "$prefix"
for deb in .gpu-debs/*.deb; do dpkg -x "$deb" "$prefix" || fail "dpkg -x $deb"; done
libdir=$prefix/usr/lib/x86_64-linux-gnu
libpath=$libdir:$prefix/lib/x86_64-linux-gnu:$libdir/hdf5/serial
# Debian's MuJoCo CMake files name two things of the system they were built on: OpenGL (seil
# links none: MuJoCo runs headless here, and the renderer dlopens EGL or OSMesa) and the
# system's qhull headers (mujoco's own headers do not include them).
sed -i '/find_dependency(OpenGL)/d' "$libdir/cmake/mujoco/mujocoConfig.cmake"
sed -i 's#;/usr/include/libqhull_r/##' "$libdir/cmake/mujoco/mujocoTargets.cmake"
# pkg-config from the prefix, reading only the prefix's .pc files, with their paths moved into it.
cat >"$prefix/pkg-config" <<EOF
#!/bin/sh
LD_LIBRARY_PATH=$libpath PKG_CONFIG_SYSROOT_DIR=$prefix PKG_CONFIG_LIBDIR=$libdir/pkgconfig:$prefix/usr/share/pkgconfig exec $prefix/usr/bin/pkgconf "\$@"
EOF
chmod +x "$prefix/pkg-config"

say "configuring (C++$std, libtorch from $torch_prefix)"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cuda=()
# Hopper only: no probe of the GPU, no fallback list of architectures this nvcc may have dropped.
[ "$device" = cuda ] && cuda=(-DTORCH_CUDA_ARCH_LIST=9.0 -DCMAKE_CUDA_ARCHITECTURES=90
  -DCMAKE_CUDA_COMPILER="$(command -v nvcc)")
cmake -S . -B build-gpu "${generator[@]}" "${cuda[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD="$std" \
  -DSEIL_BUILD_TESTS=OFF -DSEIL_BUILD_BENCH=OFF -DSEIL_BUILD_PYTHON=OFF \
  -DCMAKE_PREFIX_PATH="$prefix/usr;$torch_prefix" \
  -DPKG_CONFIG_EXECUTABLE="$prefix/pkg-config" \
  -DHDF5_C_COMPILER_EXECUTABLE="$prefix/no-h5cc" \
  -DHDF5_C_INCLUDE_DIR="$prefix/usr/include/hdf5/serial" \
  -DHDF5_C_LIBRARY_hdf5="$libdir/hdf5/serial/libhdf5.so" >/tmp/configure.log 2>&1 ||
  { cp /tmp/configure.log "$OUT/"; tail -40 /tmp/configure.log; fail "configure (log: configure.log)"; }
# Nothing may come from the system's /usr but libtorch (the rehearsal's) and CUDA (/usr/local):
# a package found there here would be missing there.
from_system=$(grep -E '^[A-Za-z0-9_]+:(FILEPATH|PATH|STRING|UNINITIALIZED|INTERNAL)=/usr/(include|lib|share)' \
  build-gpu/CMakeCache.txt | grep -v -E '^(Torch|Caffe2|c10|kineto|TORCH|CAFFE2|C10|LIBTORCH|CMAKE_|_|pkgcfg_lib_(EGL|OSMESA)_)' |
  grep -v -E '^(Protobuf|Unwind|gflags|glog)_' |  # Debian's libtorch's own (the rehearsal's)
  grep -v -E '=/usr/lib/x86_64-linux-gnu/(cmake/Torch|cmake/Caffe2|libtorch|libc10)')
# ... and no compile or link command may name a system header or library folder.
from_ninja=""
[ -f build-gpu/build.ninja ] && from_ninja=$(ninja -C build-gpu -t commands seil |
  grep -o -E '(-I|-isystem |[ :,"])/usr/(include|lib)[^ :"]*' |
  grep -v -E 'libtorch|libc10|libprotobuf|libglog|libgflags|/usr/include/torch' | sort -u)
if [ -n "$from_system$from_ninja" ]; then
  echo "$from_system"
  echo "$from_ninja"
  cp /tmp/configure.log "$OUT/"
  fail "configure took the entries above from the system, not from the prefix"
fi
grep -E "^(HDF5_hdf5_LIBRARY_RELEASE|mujoco_DIR|spdlog_DIR|ZLIB_LIBRARY_RELEASE|PNG_LIBRARY_RELEASE|Torch_DIR):" \
  build-gpu/CMakeCache.txt

say "building seil on $(nproc) cores"
cmake --build build-gpu --target seil -j"$(nproc)" >/tmp/build.log 2>&1 ||
  { cp /tmp/build.log "$OUT/"; grep -E "error|Error" /tmp/build.log | head -30; fail "build (log: build.log)"; }
# The prefix's libraries for seil alone (Debian 12's libssl, curl, ... must not shadow the
# image's for its own tools); a file, not a function, so that timeout can run it. SEIL_LDD=1
# lists the libraries seil loads under the very environment it runs in.
seil=$prefix/seil
cat >"$seil" <<EOF
#!/bin/sh
LD_LIBRARY_PATH=$libpath\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH} exec \${SEIL_LDD:+ldd} $PWD/build-gpu/seil "\$@"
EOF
chmod +x "$seil"
libraries=$(SEIL_LDD=1 "$seil")
grep -E "not found|torch|c10|mujoco|hdf5" <<<"$libraries"
grep -q "not found" <<<"$libraries" && fail "a library of seil is not found"

say "bench (device $device; $(left) s left)"
# The bench keys are the CPU figures' (README), measured here with the networks on the GPU.
# --foreground: one SIGTERM, to seil alone (a second one means "stop at once" to seil).
if [ "$(left)" -ge 300 ]; then
  timeout --foreground -k 20 $(($(left) / 3)) "$seil" bench --device "$device" --out /tmp/bench \
    ${SEIL_GPU_BENCH_FLAGS:-} || failed "bench (exit $?): its figures are missing"
  # At most 8 files come back: the two that hold the figures.
  mkdir -p "$OUT/bench"
  cp /tmp/bench/summary.json /tmp/bench/comparison.md "$OUT/bench/" 2>/dev/null
else
  failed "bench skipped: under 300 s left"
fi

say "experiment $grid into $grid_out ($(left) s left)"
# Stopped with one SIGTERM before the budget ends, each run finishes its step or evaluation
# (50 paper-protocol episodes) and saves its checkpoint: the folder that comes back resumes on
# the next lease. 150 s are kept for that and for packing.
seconds=$(($(left) - 150))
[ "$seconds" -gt 60 ] || fail "no time left for the experiment"
timeout --foreground -k 120 "$seconds" "$seil" experiment --grid "$grid" --out "$grid_out"
code=$?
case $code in
  0) say "experiment finished" ;;
  124) say "experiment stopped at the budget: resumable" ;;
  *) failed "experiment (exit $code)" ;;
esac
for _ in $(seq 60); do  # a run killed with its parent stops at its next safe point
  pgrep -f "build-gpu/seil train" >/dev/null || break
  sleep 1
done
"$seil" experiment --grid "$grid" --out "$grid_out" --aggregate-only >/dev/null 2>&1 || true

say "packing $grid_out"
# At most 8 files of 16 MiB, 64 MiB in all, come back, and the next lease must carry the
# checkpoints back with .gpu-debs (16 MB) under the 64 MiB a call takes: every text file of
# the grid, and the last.ckpt of each unfinished run while 40 MiB hold them (a paper-protocol
# SEIL checkpoint is ~23 MB; the grid runs one run at a time, so one is unfinished), so the
# next lease resumes it. Demonstrations stay (rebuilt exactly from their seeds), and so do
# best.ckpt files (the table needs only the metrics).
find "$grid_out" -type f ! -name '*.ckpt' ! -name '*.h5' ! -name '*.partial' >/tmp/pack.txt
room=$((40 * 1024 * 1024))
while read -r ckpt; do
  run_dir=$(dirname "$ckpt")
  [ -f "$run_dir/summary.json" ] && continue  # finished: nothing to resume
  size=$(stat -c %s "$ckpt")
  if [ "$size" -le "$room" ]; then
    echo "$ckpt" >>/tmp/pack.txt
    room=$((room - size))
  else
    say "no room to bring back $ckpt: that run restarts from step 0"
  fi
done < <(find "$grid_out" -name last.ckpt | sort)
tar -czf /tmp/results.tar.gz -T /tmp/pack.txt -C /tmp configure.log  # the log shows what configure found
split -b 15M -d /tmp/results.tar.gz "$OUT/$(basename "$grid_out").tar.gz.part"
parts=$(ls "$OUT/$(basename "$grid_out")".tar.gz.part* | wc -l)
[ "$parts" -le 4 ] || say "WARNING: $parts archive parts: with the log, bench and table.md, over the 8 files that come back"
cp "$grid_out/table.md" "$OUT/" 2>/dev/null || true
ls -la "$OUT"
say "done (exit $status)"
exit $status
