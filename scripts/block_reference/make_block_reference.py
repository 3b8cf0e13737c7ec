#!/usr/bin/env python3
"""Reference vectors for vapr's block formats (core/block_convert.h) and E8M0 (core/e8m0.h).

  make_block_reference.py OUT.txt[.gz] [--cuda-include DIR]

Run once; the output is committed as tests/core/data/block_reference.txt.gz and read by
tests/core/block_convert_test.cc (the core tests do not run Python). Needs numpy and
ml_dtypes (build/pyenv has both; this file was made with ml_dtypes 0.7.0). With
--cuda-include (a CUDA 12.8+ include folder), CUDA's host E8M0 conversions are added too,
through cuda_e8m0.cc compiled with g++.

Nothing here calls vapr. ml_dtypes does every element and scale conversion; the block rules
are written out below from the specifications, independently of the C++:
- E8M0 decode of every code and ml_dtypes' float32 -> float8_e8m0fnu on powers of two,
  their midpoints and neighbours, zeros, negatives and specials.
- Elements under a given scale 2^s: ml_dtypes' astype of clip(v / 2^s, -max, max), in float64
  (exact, since 2^s is a power of two); the clip is OCP's saturation (ml_dtypes' FP8 casts do
  not saturate by themselves, and clipping before rounding equals saturating after it).
- MX blocks (OCP MX v1.0 section 6.3): scale exponent floor(log2(amax)) - emax_elem from
  np.frexp, clamped to [-127, 127]; 2^-127 for an all-zero block; NaN scale (0xFF) and zero
  codes when the block holds NaN or Inf.
- NVFP4 blocks: the FP32 recipe of block_convert.h in numpy float32 arithmetic, E4M3 and E2M1
  by ml_dtypes after clipping to 448 and 6.

Line formats (hex): `d CODE FP32` (E8M0 decode), `n FP32 CODE` (E8M0 nearest, ml_dtypes),
`c FP32 RZ RZSAT RP RPSAT` (CUDA), `x FMT S FP32 CODE` (element), `m FMT N FP32*N SCALE CODE*N`
(MX block), `v TENSOR_SCALE N FP32*N SCALE CODE*N` (NVFP4 block).
"""
import gzip
import os
import subprocess
import sys
import tempfile

import ml_dtypes
import numpy as np

ELEMENTS = {  # name in vapr's kBlockFormats -> (ml_dtypes type, emax_elem, max finite, width)
    "mxfp8e4m3": (ml_dtypes.float8_e4m3fn, 8, 448.0, 8),
    "mxfp8e5m2": (ml_dtypes.float8_e5m2, 15, 57344.0, 8),
    "mxfp6e2m3": (ml_dtypes.float6_e2m3fn, 2, 7.5, 6),
    "mxfp6e3m2": (ml_dtypes.float6_e3m2fn, 4, 28.0, 6),
    "mxfp4": (ml_dtypes.float4_e2m1fn, 2, 6.0, 4),
}
RNG = np.random.default_rng(20270121)


def f32(x):
    return np.asarray(x, dtype=np.float32)


def bits(x):
    return f32(x).view(np.uint32)


def codes_of(values, dtype, width):
    storage = np.uint8
    return values.astype(dtype).view(storage).astype(np.uint32) & np.uint32((1 << width) - 1)


def hexs(a, digits):
    return " ".join(f"{int(v):0{digits}x}" for v in np.ravel(a))


def e8m0_lines():
    out = []
    decoded = np.arange(256, dtype=np.uint8).view(ml_dtypes.float8_e8m0fnu).astype(np.float32)
    for code in range(256):
        out.append(f"d {code:02x} {int(bits(decoded[code])):08x}")
    inputs = []
    for k in range(-149, 128):
        p = np.ldexp(np.float64(1.0), k)
        for v in (p, 1.5 * p):
            if v >= 2.0 ** -149 and v < 2.0 ** 128:
                x = np.float32(v)
                if float(x) == v:  # only values that are exact in FP32
                    inputs += [x, np.nextafter(x, np.float32(0)), np.nextafter(x, np.float32(np.inf))]
    inputs += [0.0, -0.0, -1.0, -1.5, np.inf, -np.inf, np.nan, np.finfo(np.float32).max]
    x = f32(inputs)
    x = x[np.isfinite(x) | np.isnan(x) | np.isinf(x)]
    ref = x.astype(ml_dtypes.float8_e8m0fnu).view(np.uint8)
    for v, c in zip(bits(x), ref):
        out.append(f"n {int(v):08x} {int(c):02x}")
    return out, bits(x)


def cuda_lines(include_dir, inputs):
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as tmp:
        exe = os.path.join(tmp, "cuda_e8m0")
        subprocess.run(["g++", "-std=c++17", "-O1", "-I", include_dir,
                        os.path.join(here, "cuda_e8m0.cc"), "-o", exe], check=True)
        text = "\n".join(f"{int(v):08x}" for v in inputs) + "\n"
        result = subprocess.run([exe], input=text, capture_output=True, text=True, check=True)
    return ["c " + line for line in result.stdout.split("\n") if line]


def element_inputs(dtype, width, maxv, scale):
    all_codes = np.arange(1 << width, dtype=np.uint8)
    values = all_codes.view(dtype).astype(np.float64)
    pos = np.unique(values[np.isfinite(values) & (values >= 0)])
    mids = (pos[:-1] + pos[1:]) / 2
    x = np.ldexp(np.concatenate([pos, mids]), scale)
    x32 = f32(x)
    assert np.all(x32.astype(np.float64) == x), "values and midpoints must be exact in FP32"
    x32 = np.concatenate([x32, f32(np.ldexp([maxv * 1.01, maxv * 1.5, maxv * 2, maxv * 4], scale))])
    x32 = np.concatenate([x32, np.nextafter(x32, np.float32(0)), np.nextafter(x32, np.float32(np.inf))])
    lo, hi = np.log2(pos[1] / 4), np.log2(maxv * 2)
    rand = f32(np.ldexp(np.exp2(RNG.uniform(lo, hi, 60)), scale))
    x32 = np.concatenate([x32, rand])
    signs = RNG.integers(0, 2, x32.size).astype(bool)
    x32 = np.where(signs, -x32, x32).astype(np.float32)
    return x32[np.isfinite(x32)]


def element_lines():
    out = []
    for name, (dtype, emax, maxv, width) in ELEMENTS.items():
        for scale in (-127, 0, 110 - emax):
            x = element_inputs(dtype, width, maxv, scale)
            scaled = np.clip(x.astype(np.float64) / 2.0 ** scale, -maxv, maxv)
            for v, c in zip(bits(x), codes_of(scaled, dtype, width)):
                out.append(f"x {name} {scale} {int(v):08x} {int(c):02x}")
    return out


def mx_reference(x, dtype, emax, maxv, width):
    a = np.abs(x.astype(np.float64))
    if not np.all(np.isfinite(a)):
        return 0xFF, np.zeros(x.size, dtype=np.uint32)
    amax = a.max()
    if amax == 0:
        s = -127
    else:
        _, e = np.frexp(amax)  # amax = m * 2^e, 0.5 <= m < 1: floor(log2(amax)) = e - 1
        s = int(np.clip(int(e) - 1 - emax, -127, 127))
    scaled = np.clip(x.astype(np.float64) / 2.0 ** s, -maxv, maxv)
    return s + 127, codes_of(scaled, dtype, width)


def tie_block(dtype, width, maxv, scale, n=32):
    """Exact midpoints between neighbouring element values, times 2^scale; the first value is
    the element maximum, so the block's scale is 2^scale and every other element is a tie."""
    values = np.arange(1 << width, dtype=np.uint8).view(dtype).astype(np.float64)
    pos = np.unique(values[np.isfinite(values) & (values >= 0)])
    mids = (pos[:-1] + pos[1:]) / 2
    picks = RNG.choice(mids, n) * np.where(RNG.integers(0, 2, n) == 1, -1.0, 1.0)
    picks[0] = maxv
    return f32(np.ldexp(picks, scale))


def edge_blocks(emax, maxv, dtype, width):
    """Blocks of 32 (or fewer) FP32 values, each an edge case of the scale rule."""
    n = 32
    base = lambda: f32(RNG.uniform(-1, 1, n))  # noqa: E731
    blocks = [
        f32(np.zeros(n)),                                            # all zero: scale 2^-127
        f32([0.0, -0.0] * 16),                                       # signed zeros
        f32(np.where(np.arange(n) == 3, 2.0 ** 5, base())),          # amax exactly 2^5
        f32(np.where(np.arange(n) == 0, np.nextafter(np.float32(64), np.float32(0)), base())),
        f32(np.where(np.arange(n) == 7, -maxv * 1.99, base())),      # overflows the element range
        f32(RNG.uniform(-1, 1, n) * 2.0 ** -130),                    # FP32 subnormals only
        f32(RNG.uniform(-1, 1, n) * 2.0 ** (emax - 128)),            # below the clamp: 2^-127
        f32(np.where(np.arange(n) == 1, 2.0 ** (emax - 127), base() * 2.0 ** (emax - 140))),
        f32(np.where(np.arange(n) == 2, np.finfo(np.float32).max, base() * 1e30)),  # top scale
        f32(np.where(np.arange(n) == 5, np.nan, base())),            # NaN -> NaN scale
        f32(np.where(np.arange(n) == 9, -np.inf, base())),           # Inf -> NaN scale
        base()[:1], base()[:7] * 1e-3, base()[:31] * 77.0,           # partial blocks
        tie_block(dtype, width, maxv, 0), tie_block(dtype, width, maxv, -20),  # ties
    ]
    for _ in range(10):  # random blocks with a wide dynamic range
        expo = RNG.uniform(-12, 12, n) + RNG.uniform(-100, 100)
        sign = np.where(RNG.integers(0, 2, n) == 1, -1.0, 1.0)
        blocks.append(f32(sign * np.exp2(expo)))
    return blocks


def mx_lines():
    out = []
    for name, (dtype, emax, maxv, width) in ELEMENTS.items():
        for block in edge_blocks(emax, maxv, dtype, width):
            scale, codes = mx_reference(block, dtype, emax, maxv, width)
            out.append(f"m {name} {block.size} {hexs(bits(block), 8)} {scale:02x} {hexs(codes, 2)}")
    return out


def nvfp4_reference(x, tensor_scale):
    ts = np.float32(tensor_scale)
    if not np.all(np.isfinite(x)) or not (ts > 0 and np.isfinite(ts)):
        return 0x7F, np.zeros(x.size, dtype=np.uint32)
    amax = np.max(np.abs(x)).astype(np.float32)
    ratio = np.float32(np.float32(amax / np.float32(6)) / ts)
    scale = f32(min(ratio, np.float32(448))).astype(ml_dtypes.float8_e4m3fn)
    decode_scale = np.float32(scale.astype(np.float32) * ts)
    if decode_scale == 0:
        return int(scale.view(np.uint8)), np.where(np.signbit(x), 8, 0).astype(np.uint32)
    q = np.clip((x / decode_scale).astype(np.float32), np.float32(-6), np.float32(6))
    return int(scale.view(np.uint8)), codes_of(q, ml_dtypes.float4_e2m1fn, 4)


def nvfp4_lines():
    out = []
    blocks = []
    for block in edge_blocks(2, 6.0, ml_dtypes.float4_e2m1fn, 4):
        blocks += [block[:16], block[16:]] if block.size > 16 else [block]
    for block in blocks:
        finite = np.abs(block[np.isfinite(block)])
        amax = np.float32(finite.max()) if finite.size else np.float32(0)
        # tensor scales: this block's own amax (the block is the tensor's largest), a tensor
        # 3x and 1000x larger, and one smaller than the block (its scale saturates at 448)
        # and s_t = 1, under which a block of amax 6 has s_b = 1 and keeps its E2M1 ties
        for factor in (1.0, 3.0, 1000.0, 0.25, None):
            if factor is None:
                ts = np.float32(1)
            else:
                with np.errstate(over="ignore"):  # FLT_MAX * 3: an infinite amax, left out
                    t_amax = np.float32(amax * np.float32(factor))
                if not np.isfinite(t_amax):
                    continue
                ts = np.float32(1) if t_amax == 0 else max(np.float32(t_amax / np.float32(2688)),
                                                           np.float32(2.0 ** -126))
            scale, codes = nvfp4_reference(block, ts)
            out.append(f"v {int(bits(ts)):08x} {block.size} {hexs(bits(block), 8)} {scale:02x} "
                       f"{hexs(codes, 2)}")
    return out


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    out_path = args[0]
    cuda = args[args.index("--cuda-include") + 1] if "--cuda-include" in args else None
    lines, e8m0_inputs = e8m0_lines()
    if cuda:
        lines += cuda_lines(cuda, e8m0_inputs)
    lines += element_lines() + mx_lines() + nvfp4_lines()
    header = [
        "# Reference vectors for core/e8m0.h and core/block_convert.h (tests/core/block_convert_test.cc).",
        f"# Made by scripts/block_reference/make_block_reference.py with ml_dtypes {ml_dtypes.__version__}, "
        f"numpy {np.__version__}" + (", CUDA host headers" if cuda else "") + "; the script says what each line is.",
    ]
    data = ("\n".join(header + lines) + "\n").encode("ascii")
    if out_path.endswith(".gz"):  # mtime 0: the same inputs give the same bytes
        with open(out_path, "wb") as raw, gzip.GzipFile(filename="", fileobj=raw, mode="wb", mtime=0) as f:
            f.write(data)
    else:
        with open(out_path, "wb") as f:
            f.write(data)
    print(f"wrote {len(lines)} vectors to {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
