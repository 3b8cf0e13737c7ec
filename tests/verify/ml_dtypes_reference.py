#!/usr/bin/env python3
"""vapr's encoder against ml_dtypes (and numpy's float16), one more independent reference.

Inputs: every combination of the top 16 FP32 bits (sign, exponent, 7 mantissa bits) with ten
low halves around the tie positions of FP16 (bit 12) and BF16/FP8/FP6/FP4 (bit 15 and above),
655,360 values. vapr encodes them with `vapr encode-file`; ml_dtypes converts them with
astype(). Results must match bit for bit, NaNs as "both NaN".

One documented difference is excluded and counted: ml_dtypes turns NaN into -0 for the
finite FP6/FP4 types, where vapr follows CUDA (+max). ml_dtypes' FP8 conversions do not
saturate, so they are compared with vapr's :nosat variants.
usage: ml_dtypes_reference.py VAPR_BINARY WORK_DIR
"""
import os
import subprocess
import sys

import ml_dtypes
import numpy as np

CASES = [  # vapr format, numpy dtype, code bits, finite-only (NaN excluded)
    ("e4m3fn:nosat", ml_dtypes.float8_e4m3fn, 8, False),
    ("e5m2:nosat", ml_dtypes.float8_e5m2, 8, False),
    ("e2m3fn", ml_dtypes.float6_e2m3fn, 6, True),
    ("e3m2fn", ml_dtypes.float6_e3m2fn, 6, True),
    ("e2m1fn", ml_dtypes.float4_e2m1fn, 4, True),
    ("fp16", np.float16, 16, False),
    ("bf16", ml_dtypes.bfloat16, 16, False),
]


def inputs():
    rng = np.random.default_rng(20261213)
    upper = np.arange(1 << 16, dtype=np.uint32) << 16
    lows = [0, 1, 0x0FFF, 0x1000, 0x1001, 0x7FFF, 0x8000, 0x8001, 0xFFFF]
    parts = [upper | np.uint32(low) for low in lows]
    parts.append(upper | rng.integers(0, 1 << 16, size=upper.size, dtype=np.uint32))
    return np.concatenate(parts)


def main():
    vapr, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    bits = inputs()
    values = bits.view(np.float32)
    in_path = os.path.join(work, "inputs.f32")
    bits.tofile(in_path)
    failures = 0
    for fmt, dtype, width, finite_only in CASES:
        out_path = os.path.join(work, f"codes_{fmt.replace(':', '_')}.u32")
        subprocess.run([vapr, "encode-file", "--format", fmt, in_path, out_path], check=True,
                       stderr=subprocess.DEVNULL)
        got = np.fromfile(out_path, dtype=np.uint32)
        with np.errstate(over="ignore", invalid="ignore"):
            ref_values = values.astype(dtype)
        storage = np.uint16 if width == 16 else np.uint8
        want = ref_values.view(storage).astype(np.uint32) & np.uint32((1 << width) - 1)
        is_nan_input = np.isnan(values)
        got_values = got.astype(storage).view(dtype).astype(np.float32) if width in (8, 16) else None
        same = got == want
        if got_values is not None:  # both NaN counts as equal
            same |= np.isnan(got_values) & np.isnan(ref_values.astype(np.float32))
        excluded = 0
        if finite_only:
            excluded = int(is_nan_input.sum())
            same |= is_nan_input
        bad = np.flatnonzero(~same)
        status = "ok" if bad.size == 0 else "MISMATCH"
        print(f"{fmt:<14} vs ml_dtypes {np.dtype(dtype).name:<14} {values.size} inputs, "
              f"{bad.size} mismatches, {excluded} NaN inputs excluded (documented) {status}")
        for i in bad[:5]:
            print(f"    input 0x{bits[i]:08x}: vapr 0x{got[i]:x}, ml_dtypes 0x{want[i]:x}")
        failures += bad.size
    print(f"ml_dtypes {ml_dtypes.__version__}, numpy {np.__version__}: {failures} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
