#!/usr/bin/env bash
# Open MPI's runtime for the GPU machine, which may not have it: Debian's
# Open MPI relocated under one prefix (mpirun, orted, the MCA plugins, help files, config) plus
# every non-libc shared library it and the bundled vapr need, packed as .gpu_carry/openmpi.tar.xz
# (about 12 MB). Carry .gpu_carry with the call; on the GPU machine:
#   tar xJf .gpu_carry/openmpi.tar.xz
#   export OPAL_PREFIX=$PWD/.gpu_openmpi/prefix PATH=$PWD/.gpu_openmpi/prefix/bin:$PATH
#   export LD_LIBRARY_PATH=$PWD/.gpu_openmpi/deps:$OPAL_PREFIX/lib/x86_64-linux-gnu/openmpi/lib:$LD_LIBRARY_PATH
#   export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
#   mpirun -np 2 --oversubscribe .gpu_bundle/bin/vapr ...
# Open MPI finds its plugins and help files through OPAL_PREFIX, with Debian's layout below it
# (lib/x86_64-linux-gnu/openmpi/...). Checked here by running the relocated mpirun with
# OPAL_PREFIX set (this machine also has the system copy, so that check cannot prove that
# nothing is missing; the first GPU call's summary will).
#   scripts/gpu/bundle_openmpi.sh [VAPR_BINARY]
set -euo pipefail
cd "$(dirname "$0")/../.."
vapr_bin=${1:-build/cli/vapr}
multiarch=lib/x86_64-linux-gnu
root=.gpu_openmpi
rm -rf "$root" && mkdir -p "$root/prefix/bin" "$root/prefix/$multiarch" "$root/prefix/share" "$root/prefix/etc" "$root/deps"
cp -L /usr/bin/orterun "$root/prefix/bin/mpirun"
cp -L /usr/bin/orted "$root/prefix/bin/"
cp -rL /usr/$multiarch/openmpi "$root/prefix/$multiarch/"
cp -rL /usr/share/openmpi "$root/prefix/share/"
cp -rL /etc/openmpi "$root/prefix/etc/"
for f in "$root"/prefix/bin/* $(find "$root/prefix/$multiarch" -name '*.so*') "$vapr_bin"; do
  ldd "$f" 2>/dev/null | awk '/=>/ {print $3}'
done | sort -u | grep -vE '/(libc|libm|libdl|libpthread|librt|libgcc_s|libstdc\+\+)\.so' | grep -v "^$PWD/$root" |
  xargs -r -I{} cp -L {} "$root/deps/"
# The relocated runtime must start two ranks of the binary.
OPAL_PREFIX=$PWD/$root/prefix LD_LIBRARY_PATH=$PWD/$root/deps:$PWD/$root/prefix/$multiarch/openmpi/lib \
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  "$root/prefix/bin/mpirun" -np 2 --oversubscribe "$vapr_bin" --version
mkdir -p .gpu_carry
tar cJf .gpu_carry/openmpi.tar.xz "$root"
ls -la .gpu_carry/openmpi.tar.xz
