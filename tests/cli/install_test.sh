#!/usr/bin/env bash
# skinray installed like a tool: `cmake --install BUILD --prefix DIR` and the .deb that
# `cpack -G DEB` makes from the same rules. From each, skinray runs from another folder, loads
# the image module installed beside it (not the build's), and writes the same comparison still
# as the build's skinray, byte for byte; the engine shaders are in share/skinray/shaders.
# Usage: install_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$(readlink -f "$1")
work=$2
rm -rf "$work"
mkdir -p "$work"
work=$(readlink -f "$work")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
still=(compare --scene arm --resolution 16 --size 96x72 --spp 1 --focus none)

# The build's own still, the reference.
"$build/renderer/cli/skinray" "${still[@]}" -o "$work/build.png" > /dev/null

# Runs skinray at $1 from an unrelated folder; its still must be the build's and its image
# module the one in $2.
check_installed() {
  local skinray=$1 module=$2 name=$3
  [ -x "$skinray" ] || fail "$name: no executable $skinray"
  [ -f "$module" ] || fail "$name: no image module $module"
  mkdir -p "$work/$name.cwd"
  (cd "$work/$name.cwd" && LD_DEBUG=files "$skinray" "${still[@]}" -o "$work/$name.png" \
    > "$work/$name.out" 2> "$work/$name.ld")
  local loaded
  loaded=$(grep -o 'file=[^ ]*libskinray_images.so' "$work/$name.ld" | head -n 1 | cut -d= -f2)
  [ "$(readlink -f "$loaded")" = "$(readlink -f "$module")" ] ||
    fail "$name: loaded the image module '$loaded', not $module"
  cmp -s "$work/build.png" "$work/$name.png" || fail "$name: its still differs from the build's"
  "$skinray" --version | head -n 1 | grep -q '^skinray ' || fail "$name: --version"
  echo "$name: $skinray runs, loads $module, and writes the build's still"
}

# cmake --install into a prefix.
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
check_installed "$work/prefix/bin/skinray" "$work/prefix/lib/skinray/libskinray_images.so" \
  prefix
unexpected=$(cd "$work/prefix" && find . -type f | grep -v -e '^./bin/skinray$' \
  -e '^./lib/skinray/libskinray_images.so$' -e '^./share/skinray/shaders/exact_normal.glsl$' \
  -e '^./share/skinray/shaders/three_exact_normals.js$' || true)
[ -z "$unexpected" ] || fail "the install holds more than skinray, its module and shaders: $unexpected"
for shader in exact_normal.glsl three_exact_normals.js; do
  [ -s "$work/prefix/share/skinray/shaders/$shader" ] || fail "the install has no $shader"
done

# The .deb, extracted (not installed: the test leaves the system as it was).
command -v dpkg-shlibdeps > /dev/null ||
  fail "dpkg-shlibdeps is missing (Debian package dpkg-dev, installed by .ci/run)"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" > cpack.log) ||
  { cat "$work/deb/_CPack_Packages/"*/DEB/*.log 2> /dev/null || true; fail "cpack -G DEB"; }
deb=$(ls "$work"/deb/*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for package in libembree3 libopenimageio2.4 fonts-dejavu-core; do
  grep -q "$package" <<< "$depends" || fail "the .deb does not depend on $package: $depends"
done
dpkg-deb -x "$deb" "$work/root"
check_installed "$work/root/usr/bin/skinray" "$work/root/usr/lib/skinray/libskinray_images.so" \
  deb
echo "deb: $(basename "$deb"), Depends: $depends"
