#!/usr/bin/env bash
# Installs the build into a fresh prefix, then builds a tiny outside project against it twice:
# with find_package(vapr) and with pkg-config. Usage: consumer_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/vapr"
test -f "$work/prefix/lib/cmake/vapr/vaprConfig.cmake"
cmake -S "$src/tests/install/consumer" -B "$work/cmake" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/cmake" > "$work/build.log"
"$work/cmake/consumer"
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" c++ "$src/tests/install/consumer/main.cpp" -o "$work/consumer_pc" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs vapr)
"$work/consumer_pc"
"$work/prefix/bin/vapr" convert --format e4m3fn 1.0 | grep -q "code 0x38"
# The Python module, where it was built, imports from the installed tree.
site="$work/prefix/lib/python3/site-packages"
if compgen -G "$site/vapr*.so" > /dev/null && [[ -x $build/pyenv/bin/python3 ]]; then
  PYTHONPATH="$site" "$build/pyenv/bin/python3" -c \
    "import numpy, vapr; assert vapr.quantize(numpy.float32([0.1]), 'e4m3fn')[0] == 0.1015625"
  echo "installed Python module imports and converts"
fi
echo "installed tree: find_package(vapr), pkg-config vapr and bin/vapr all work"
