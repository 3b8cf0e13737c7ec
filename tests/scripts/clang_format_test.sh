#!/usr/bin/env bash
# Every tracked C++/CUDA file is laid out as .clang-format says (clang-format --dry-run
# --Werror); a self-check first shows that the check rejects a misformatted line.
# Usage: clang_format_test.sh CLANG_FORMAT SOURCE_DIR
set -uo pipefail
clang_format=$1 src=$2
cd "$src" || exit 1
if printf 'int  x ;\n' | "$clang_format" --dry-run --Werror --assume-filename=check.cpp > /dev/null 2>&1; then
  echo "FAIL: $clang_format accepted a misformatted line"; exit 1
fi
if [[ -d .git ]]; then
  mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.cc' '*.cu' '*.cuh')
else
  mapfile -t files < <(find . -path ./build -prune -o -path './build-*' -prune -o \
                       \( -name '*.cpp' -o -name '*.h' -o -name '*.cc' -o -name '*.cu' -o -name '*.cuh' \) -print)
fi
bad=()
for f in "${files[@]}"; do
  "$clang_format" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  echo "FAIL: ${#bad[@]} of ${#files[@]} files differ from .clang-format (fix with clang-format -i FILE):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "ok: ${#files[@]} files laid out as .clang-format says"
