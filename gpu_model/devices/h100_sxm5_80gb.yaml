# NVIDIA H100 SXM5 80GB (Hopper GH100, compute capability 9.0). Schema: gpu_model/devices/README.md.
schema: vapr.device/1
name: h100_sxm5_80gb
description: NVIDIA H100 SXM5 80GB
sms: {value: 132, source: "NVIDIA H100 Tensor Core GPU datasheet / Hopper architecture whitepaper (H100 SXM5: 132 SMs)"}
sm_clock_mhz: {value: 1980, source: "NVIDIA H100 SXM5 max boost clock, 1980 MHz"}
memory_clock_mhz: {value: 2619, source: "derived: 3.35 TB/s over the 5120-bit HBM3 bus = 5.23 Gb/s per pin, double data rate"}
l2_size_mib: {value: 50, source: "Hopper architecture whitepaper: 50 MB L2 on H100 SXM5"}
dram_bandwidth_gbps: {value: 3350, source: "NVIDIA H100 SXM5 datasheet: 3.35 TB/s HBM3"}
measured_copy_bandwidth_gbps: {value: 3030, source: "measured here: device-to-device copy on the project's H100 (DESIGN.md Model side)"}
lsu_lanes_per_sm: {value: 32, source: "Hopper whitepaper SM diagram: 4 partitions x 8 LD/ST units"}
warp_schedulers_per_sm: {value: 4, source: "Hopper whitepaper: 4 SM sub-partitions, one warp scheduler each"}
max_warps_per_sm: {value: 64, source: "CUDA C++ Programming Guide, compute capability 9.0: 64 resident warps per SM"}
l2_bytes_per_cycle_per_sm: {value: 64, source: "assumption: one 64 B L2 slice port per SM per SM clock; not published, not measured"}
l2_hit_latency_cycles: {value: 260, source: "assumption: order of published pointer-chase microbenchmarks on Hopper; not measured here"}
dram_latency_ns: {value: 480, source: "assumption: order of published pointer-chase microbenchmarks on Hopper; not measured here"}
# The chip, for synth's converter-cost share report (optional keys).
process: "TSMC 4N (NVIDIA Hopper architecture whitepaper)"
die_area_mm2: {value: 814, source: "NVIDIA Hopper architecture whitepaper: GH100, 80 billion transistors, 814 mm2"}
die_sms: {value: 144, source: "NVIDIA Hopper architecture whitepaper: the full GH100 has 144 SMs (H100 SXM5 enables 132)"}
board_power_w: {value: 700, source: "NVIDIA H100 datasheet: H100 SXM max thermal design power up to 700 W (configurable)"}
