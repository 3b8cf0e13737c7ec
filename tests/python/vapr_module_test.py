#!/usr/bin/env python3
"""The Python module `vapr` against the C++ library and ml_dtypes.

1. Bit-exact with the C++ library: on the 2^22 boundary inputs, every preset and a few catalog
   formats, `vapr.encode` equals `vapr encode-file` (the CLI on the same library) code for code,
   and `vapr.decode` of every code equals the CLI's `--decode`.
2. ml_dtypes: quantize equals ml_dtypes' round trip where the format exists (NaN aside for
   FP6/FP4, which ml_dtypes maps to -0 where vapr and CUDA give +max), and an 8-bit code array
   views as the ml_dtypes array of the same values.
3. Stochastic rounding takes its random words from random=; pack/unpack round-trip; bad input is
   a ValueError or TypeError naming the problem.
Usage: vapr_module_test.py MODULE_DIR VAPR_BINARY
"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, sys.argv[1])
import numpy as np  # noqa: E402
import ml_dtypes  # noqa: E402
import vapr  # noqa: E402

VAPR_BIN = sys.argv[2]
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def cli_codes(bits, fmt, tmp):
    src, dst = os.path.join(tmp, "in.f32"), os.path.join(tmp, "out.bin")
    bits.tofile(src)
    subprocess.run([VAPR_BIN, "encode-file", "--format", fmt, src, dst], check=True, capture_output=True)
    return np.fromfile(dst, dtype=np.uint32)


def cli_decoded(codes, fmt, tmp):
    src, dst = os.path.join(tmp, "codes.bin"), os.path.join(tmp, "dec.f32")
    codes.astype(np.uint32).tofile(src)
    subprocess.run([VAPR_BIN, "encode-file", "--format", fmt, "--decode", src, dst], check=True, capture_output=True)
    return np.fromfile(dst, dtype=np.uint32)


bits = vapr.boundary_inputs()
check(bits.size == 1 << 22, f"boundary set has {bits.size} inputs")
values = bits.view(np.float32)
with tempfile.TemporaryDirectory() as tmp:
    for fmt in ["e4m3fn", "e5m2", "e3m2fn", "e2m3fn", "e2m1fn", "fp16", "bf16", "E3M4", "E2M2", "E5M4"]:
        ours = vapr.encode(values, fmt).astype(np.uint32)
        check(np.array_equal(ours, cli_codes(bits, fmt, tmp)), f"{fmt}: encode differs from vapr encode-file")
        all_codes = np.arange(1 << vapr.width(fmt), dtype=np.uint32)
        decoded = vapr.decode(all_codes, fmt).view(np.uint32)
        check(np.array_equal(decoded, cli_decoded(all_codes, fmt, tmp)), f"{fmt}: decode differs from the CLI")
    print("bit-exact with vapr encode-file on", bits.size, "inputs x 10 formats")

# quantize (a fused path with a fast case for normal values) equals decode(encode(x)) everywhere.
for fmt in ["e4m3fn", "e5m2", "e3m2fn", "e2m3fn", "e2m1fn", "fp16", "bf16", "E3M4", "E5M4", "E8M1", "E8M7", "E2M0",
            "E4M0", "E1M3", "e4m3fn:ftz", "fp16:sat", "e5m2:nosat", "E3M2:ieee", "E6M9:rtz"]:
    q = vapr.quantize(values, fmt).view(np.uint32)
    d = vapr.decode(vapr.encode(values, fmt), fmt).view(np.uint32)
    same = (q == d) | (np.isnan(q.view(np.float32)) & np.isnan(d.view(np.float32)))
    check(bool(same.all()), f"{fmt}: quantize differs from decode(encode) on {int((~same).sum())} of {values.size}")
print("quantize == decode(encode) on the boundary set, 19 formats")

finite = values[np.isfinite(values)]
for fmt, dtype, nan_differs in [("e4m3fn", ml_dtypes.float8_e4m3fn, False), ("e5m2", ml_dtypes.float8_e5m2, False),
                                ("e2m3fn", ml_dtypes.float6_e2m3fn, True), ("e3m2fn", ml_dtypes.float6_e3m2fn, True),
                                ("e2m1fn", ml_dtypes.float4_e2m1fn, True), ("fp16", np.float16, False),
                                ("bf16", ml_dtypes.bfloat16, False)]:
    x = finite if nan_differs else values
    ours = vapr.quantize(x, fmt)
    theirs = x.astype(dtype).astype(np.float32)
    same = (ours.view(np.uint32) == theirs.view(np.uint32)) | (np.isnan(ours) & np.isnan(theirs))
    # e4m3fn/e5m2: ml_dtypes does not saturate (overflow -> NaN / Inf) where vapr's presets do.
    if fmt in ("e4m3fn", "e5m2"):
        same |= np.abs(x) > float(ml_dtypes.finfo(dtype).max)
    check(bool(same.all()), f"{fmt}: quantize differs from ml_dtypes on {int((~same).sum())} values")
    if fmt in ("e4m3fn", "e5m2", "e2m1fn", "e2m3fn", "e3m2fn"):
        codes = vapr.encode(x[:4096], fmt)
        check(codes.dtype == np.uint8, f"{fmt}: codes are {codes.dtype}, expected uint8")
        view = codes.view(dtype).astype(np.float32)
        same_view = (view.view(np.uint32) == vapr.decode(codes, fmt).view(np.uint32)) | np.isnan(view)
        check(bool(same_view.all()), f"{fmt}: codes viewed as ml_dtypes differ")
        back = vapr.decode(x[:4096].astype(dtype), fmt)  # an ml_dtypes array decodes as its codes
        check(np.array_equal(back.view(np.uint32), x[:4096].astype(dtype).astype(np.float32).view(np.uint32)),
              f"{fmt}: decode of an ml_dtypes array")
print("agrees with ml_dtypes")

# Stochastic rounding: 1 + 2^-12 in FP16 lies a quarter of the way to the next code; the random
# word is added to the 32 bits below the kept bit (0x40000000 here), so it rounds up from 0xC0000000.
x = np.full(4, 1.0 + 2.0 ** -12, dtype=np.float32)
r = np.array([0, 0xBFFFFFFF, 0xC0000000, 0xFFFFFFFF], dtype=np.uint32)  # carry from 0xC0000000: 2^32 - 2^30
got = vapr.encode(x, "fp16", rounding="sr", random=r)
check(list(got) == [0x3C00, 0x3C00, 0x3C01, 0x3C01], f"stochastic rounding gave {[hex(v) for v in got]}")
codes = vapr.encode(np.linspace(-3, 3, 1001, dtype=np.float32), "E3M2")
words = vapr.pack(codes, "E3M2")
check(words.size == (1001 + 4) // 5, f"pack gave {words.size} words")
check(np.array_equal(vapr.unpack(words, "E3M2", 1001), codes), "unpack(pack(codes)) != codes")
check(np.array_equal(vapr.dequantize(codes, "E3M2"), vapr.quantize(np.linspace(-3, 3, 1001, dtype=np.float32), "E3M2")),
      "dequantize(encode(x)) != quantize(x)")

grid = np.arange(24, dtype=np.float32).reshape(2, 3, 4) / 7
q = vapr.quantize(grid, "e4m3fn")
check(q.shape == (2, 3, 4) and q.strides == (48, 16, 4), f"quantize keeps shape and C strides: {q.shape} {q.strides}")
check(np.array_equal(q, grid.astype(ml_dtypes.float8_e4m3fn).astype(np.float32)), "2-D quantize")

for call, expected in [(lambda: vapr.encode(x, "e9m9"), ValueError), (lambda: vapr.encode(x, "fp16", rounding="sr"), ValueError),
                       (lambda: vapr.encode(x, "fp16", random=r), ValueError), (lambda: vapr.decode(x, "fp16"), TypeError),
                       (lambda: vapr.decode(np.array([300], dtype=np.uint16), "e4m3fn"), ValueError),
                       (lambda: vapr.unpack(words[:3], "E3M2", 1001), ValueError)]:
    try:
        call()
        check(False, f"no {expected.__name__}")
    except expected as e:
        print(f"{expected.__name__}: {e}")
print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
