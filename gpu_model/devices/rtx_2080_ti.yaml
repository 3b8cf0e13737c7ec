# NVIDIA GeForce RTX 2080 Ti (Turing TU102, compute capability 7.5). Schema: gpu_model/devices/README.md.
schema: vapr.device/1
name: rtx_2080_ti
description: NVIDIA GeForce RTX 2080 Ti
sms: {value: 68, source: "Turing architecture whitepaper: RTX 2080 Ti, 68 SMs"}
sm_clock_mhz: {value: 1545, source: "NVIDIA RTX 2080 Ti reference boost clock, 1545 MHz"}
memory_clock_mhz: {value: 1750, source: "derived: 14 Gb/s GDDR6 = 1750 MHz command clock x 8"}
l2_size_mib: {value: 5.5, source: "Turing architecture whitepaper: 5.5 MB L2 (5632 KB) on RTX 2080 Ti"}
dram_bandwidth_gbps: {value: 616, source: "NVIDIA RTX 2080 Ti: 616 GB/s (352-bit, 14 Gb/s GDDR6)"}
lsu_lanes_per_sm: {value: 16, source: "Turing whitepaper SM diagram: 4 partitions x 4 LD/ST units"}
warp_schedulers_per_sm: {value: 4, source: "Turing whitepaper: 4 SM processing blocks, one warp scheduler each"}
max_warps_per_sm: {value: 32, source: "CUDA C++ Programming Guide, compute capability 7.5: 32 resident warps per SM"}
l2_bytes_per_cycle_per_sm: {value: 64, source: "assumption: one 64 B L2 slice port per SM per SM clock; not published, not measured"}
l2_hit_latency_cycles: {value: 190, source: "assumption: order of published pointer-chase microbenchmarks on Turing; not measured here"}
dram_latency_ns: {value: 400, source: "assumption: order of published pointer-chase microbenchmarks on Turing; not measured here"}
# The chip, for synth's converter-cost share report (optional keys).
process: "TSMC 12 nm FFN (NVIDIA Turing architecture whitepaper)"
die_area_mm2: {value: 754, source: "NVIDIA Turing architecture whitepaper: TU102, 18.6 billion transistors, 754 mm2"}
die_sms: {value: 72, source: "NVIDIA Turing architecture whitepaper: the full TU102 has 72 SMs (RTX 2080 Ti enables 68)"}
board_power_w: {value: 250, source: "NVIDIA RTX 2080 Ti reference specification: 250 W graphics card power (Founders Edition 260 W)"}
