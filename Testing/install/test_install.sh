#!/usr/bin/env bash
# Install.find_package: `cmake --install` of the build tree gives the wsplat application in bin/
# and a package that an outside project finds with find_package(WaveletSplat): Applications/wsplat
# and Examples/ are configured as projects of their own against the installed prefix and built,
# and their wsplat renders a phantom with the installed library.
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -eu
B="$1"
S="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$B" --prefix "$T/prefix" >/dev/null
test -f "$T/prefix/lib/cmake/WaveletSplat/WaveletSplatConfig.cmake"
# The phantoms and the stress harness are part of the library: their headers are installed.
for h in wsplatPhantom.h wsplatStress.h wsplatRenderer.h wsplatScreen.h; do
  test -f "$T/prefix/include/WaveletSplat/$h" || { echo "$h not installed"; exit 1; }
done
# The application and the peers' script of its benchmark are installed.
test -x "$T/prefix/bin/wsplat"
test -f "$T/prefix/share/WaveletSplat/peers/rtk_joseph.py"
for p in Applications/wsplat Examples; do
  d="$T/$(basename $p)"
  cmake -S "$S/$p" -B "$d" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$T/prefix" >"$T/configure.log" 2>&1 ||
    { cat "$T/configure.log"; exit 1; }
  cmake --build "$d" -j 2 >"$T/build.log" 2>&1 || { tail -40 "$T/build.log"; exit 1; }
done
# The outside build links the installed library, not the build tree's.
ldd "$T/wsplat/bin/wsplat" | grep -q "$T/prefix/lib/libWaveletSplat.so" ||
  { echo "wsplat does not load the installed libWaveletSplat"; ldd "$T/wsplat/bin/wsplat" | grep -i wavelet; exit 1; }
# Its image is the build tree's wsplat's, and near the closed form.
"$T/wsplat/bin/wsplat" render phantom:blobs:48 --size 64 --json --reference --output "$T/x.vti" >"$T/x.json"
"$B/bin/wsplat" render phantom:blobs:48 --size 64 --output "$T/y.vti" >/dev/null
/usr/bin/python3 -c "import json,sys; d=json.load(open('$T/x.json')); assert d['reference_error'] < 1e-3, d; print('reference error', d['reference_error'])"
/usr/bin/python3 "$S/Testing/compare_vti.py" "$T/x.vti" "$T/y.vti" 1e-7
test -x "$T/Examples/bin/SwapMapper"
echo "1 passed"
