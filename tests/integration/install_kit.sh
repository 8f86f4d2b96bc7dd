#!/usr/bin/env bash
# [P1] acceptance 1: `cmake --install` into a temporary prefix; examples/controller_shim, copied out of the source
# tree, configures and builds against that prefix only (no build-tree, source-tree or venv path anywhere in what it
# reads or builds with); then the shim drives stewart-calibd (installed) with stewart-sim (installed) standing in
# for the lab's controller, through a short (8 + 4 pose) schedule, inside scripts/netns-run (kit_netns.py).
#   tests/integration/install_kit.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(cd "$1" && pwd -P)
build=$(cd "$2" && pwd -P)
venv=$(cd "$src/.venv" && pwd -P)
tmp=$(mktemp -d /tmp/stewart-install-kit-XXXX)
prefix=$tmp/prefix
t0=$SECONDS
fail() { echo "install_kit: FAILED: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
echo "install: $(find "$prefix" -type f | wc -l) files, $(du -sh "$prefix" | cut -f1) in $((SECONDS - t0)) s"

# What a consumer reads: no path of the build machine's trees.
leaks=$(grep -rlF -e "$build" -e "$src" -e "$venv" -e "site-packages" \
          "$prefix/lib/cmake" "$prefix/lib/pkgconfig" "$prefix/lib/stewart-calib/python" \
          "$prefix/lib/python3" "$prefix/include" "$prefix/lib/systemd" "$prefix/libexec" 2>/dev/null || true)
[[ -z $leaks ]] || fail "build-machine paths in installed files: $leaks"
for exe in stewart-calibd stewart stewart-sim; do
  rp=$(readelf -d "$prefix/bin/$exe" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p;s/.*(RPATH).*\[\(.*\)\]/\1/p')
  [[ $rp == '$ORIGIN/../lib/stewart-calib' ]] || fail "$exe: RUNPATH '$rp', expected \$ORIGIN/../lib/stewart-calib"
  lcm_so=$(ldd "$prefix/bin/$exe" | awk '/liblcm\.so/ {print $3}')
  [[ $exe == stewart ]] && continue  # the command line does not use LCM
  [[ $(realpath "${lcm_so:-none}") == "$prefix/lib/stewart-calib/liblcm.so.1" ]] || fail "$exe loads liblcm from '$lcm_so'"
done
"$prefix/bin/stewart-calibd" --help > /dev/null
"$prefix/bin/stewart" --help > /dev/null

# The example, outside the source tree, against the prefix only.
cp -r "$src/examples/controller_shim" "$tmp/shim-src"
t1=$SECONDS
cmake -S "$tmp/shim-src" -B "$tmp/shim-build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF > "$tmp/shim-configure.log" || { cat "$tmp/shim-configure.log"; exit 1; }
cmake --build "$tmp/shim-build" > "$tmp/shim-build.log" || { cat "$tmp/shim-build.log"; exit 1; }
echo "shim: configured and built against $prefix in $((SECONDS - t1)) s"
leaks=$(grep -lF -e "$build" -e "$src" -e "$venv" "$tmp/shim-build/build.ninja" "$tmp/shim-build/CMakeCache.txt" \
          "$tmp/shim-build/compile_commands.json" 2>/dev/null || true)
[[ -z $leaks ]] || fail "the shim's build uses build-machine paths: $(grep -hoF -e "$build" -e "$src" -e "$venv" $leaks | sort -u)"
grep -q "stewart_calib_DIR:PATH=$prefix/lib/cmake/stewart_calib" "$tmp/shim-build/CMakeCache.txt" ||
  fail "stewart_calib was not found in $prefix"
inc=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags-only-I stewart_calib | awk '{print substr($1, 3)}')
[[ $(realpath "$inc") == "$prefix/include/stewart_calib" ]] || fail "pkg-config: include directory '$inc'"

"$src/scripts/netns-run" "$venv/bin/python" "$src/tests/integration/kit_netns.py" --prefix "$prefix" \
  --shim "$tmp/shim-build/controller-shim" --source "$src" --tmp "$tmp"
echo "install_kit: passed in $((SECONDS - t0)) s"
rm -rf "$tmp"
