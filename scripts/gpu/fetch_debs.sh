#!/usr/bin/env bash
# Downloads into .gpu-debs/ (git-ignored) the Debian 12 packages that a CUDA machine with a
# pip-installed PyTorch lacks to build and run seil (docs/gpu.md): the headers
# and CMake files seil builds against, and the shared libraries seil loads that are not PyTorch's
# or the C library's. scripts/gpu/device_run.sh unpacks them into a private prefix there.
#
# The runtime list is read from the binary that scripts/setup.sh built, so that it follows the
# packages this Debian release ships: run setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/../.."

BINARY=build/seil
[ -x "$BINARY" ] || { echo "fetch_debs: $BINARY not found: run ./scripts/setup.sh first" >&2; exit 1; }

DEV_PACKAGES=(
  libeigen3-dev libmujoco-dev libhdf5-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libbenchmark-dev libgoogle-perftools-dev libpng-dev zlib1g-dev libgif-dev  # FindPNG looks for zlib first
  libegl-dev libgl-dev libosmesa6-dev  # headers only: the renderer loads EGL or OSMesa at run time
  pkgconf-bin libpkgconf3              # CMake's pkg_check_modules needs a pkg-config
)

# The package of every shared library seil loads, except PyTorch's own (the GPU machine brings a
# CUDA build of it) and the C and C++ runtimes (a newer one there runs Debian 12's libraries).
is_provided_there() {
  case "$1" in
    libtorch* | libc6 | libstdc++6 | libgcc-s1 | gcc-12-base) return 0 ;;
    *) return 1 ;;
  esac
}
# dpkg records a file under the path its package installed it to: /lib or /usr/lib (usrmerge).
package_of() {
  local real
  real=$(readlink -f "$1")
  for candidate in "$real" "${real#/usr}" "/usr$real"; do
    dpkg -S "$candidate" 2>/dev/null | head -1 | cut -d: -f1 && return 0
  done
  return 0
}
direct=$(readelf -d "$BINARY" | sed -n 's/.*NEEDED.*\[\(.*\)\]/\1/p' | grep -v -E '^lib(torch|c10)')
runtime=()
for lib in $direct; do
  path=$(ldconfig -p | awk -v l="$lib" '!found && $1 == l && /x86-64/ {print $NF; found = 1}')
  [ -n "$path" ] || { echo "fetch_debs: $lib (needed by $BINARY) is not in the linker cache" >&2; exit 1; }
  for dep in "$path" $(ldd "$path" | awk '$3 ~ /^\// {print $3}'); do
    pkg=$(package_of "$dep")
    [ -n "$pkg" ] || { echo "fetch_debs: no package owns $dep" >&2; exit 1; }
    is_provided_there "$pkg" || runtime+=("$pkg")
  done
done
# The development packages' own libraries (libhdf5-dev's C++ and Fortran ones) are not needed:
# seil links the C library alone.
mapfile -t packages < <(printf '%s\n' "${DEV_PACKAGES[@]}" "${runtime[@]}" | sort -u)

mkdir -p .gpu-debs
rm -f .gpu-debs/*.deb
(cd .gpu-debs && apt-get download "${packages[@]}" 2>&1 | grep -v -e "unsandboxed" -e "^Get:" -e "^Fetched" || true)
count=$(ls .gpu-debs/*.deb | wc -l)
if [ "$count" -ne "${#packages[@]}" ]; then
  echo "fetch_debs: asked for ${#packages[@]} packages, got $count .deb files" >&2
  exit 1
fi
printf '%s\n' "${packages[@]}" >.gpu-debs/packages.txt
echo "fetch_debs: ${count} packages, $(du -sh .gpu-debs | cut -f1), in .gpu-debs/ (list: .gpu-debs/packages.txt)"
