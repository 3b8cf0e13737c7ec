# NVIDIA Jetson AGX Orin 64GB, 15 W power mode (Ampere GA10B, compute capability 8.7). Schema: gpu_model/devices/README.md.
schema: vapr.device/1
name: jetson_agx_orin_15w
description: NVIDIA Jetson AGX Orin 64GB, 15 W power mode
sms: {value: 6, source: "NVIDIA Jetson AGX Orin power mode 15W: 3 TPCs (6 SMs) online"}
sm_clock_mhz: {value: 421, source: "Jetson AGX Orin 15W mode: GPU max 420.75 MHz (421 MHz)"}
memory_clock_mhz: {value: 2133, source: "Jetson AGX Orin 15W mode: EMC max 2133 MHz"}
l2_size_mib: {value: 4, source: "Jetson AGX Orin 64GB technical brief: 4 MB L2"}
dram_bandwidth_gbps: {value: 136.5, source: "derived: 204.8 GB/s (Jetson AGX Orin 64GB datasheet, LPDDR5 at 3200 MHz EMC) x 2133/3200 for the 15W EMC cap"}
lsu_lanes_per_sm: {value: 16, source: "Ampere GA10x SM diagram: 4 partitions x 4 LD/ST units"}
warp_schedulers_per_sm: {value: 4, source: "Ampere whitepaper: 4 SM sub-partitions, one warp scheduler each"}
max_warps_per_sm: {value: 48, source: "CUDA C++ Programming Guide, compute capability 8.7: 48 resident warps per SM"}
l2_bytes_per_cycle_per_sm: {value: 64, source: "assumption: one 64 B L2 slice port per SM per SM clock; not published, not measured"}
l2_hit_latency_cycles: {value: 200, source: "assumption: order of published pointer-chase microbenchmarks on Ampere; not measured here"}
dram_latency_ns: {value: 500, source: "assumption: order of published LPDDR5 SoC latencies; not measured here"}
# The chip, for synth's converter-cost share report (optional keys).
process: "not published by NVIDIA for the Orin SoC"
die_sms: {value: 16, source: "NVIDIA Jetson AGX Orin Series technical brief: the Orin GPU has 2 GPCs, 8 TPCs, 16 SMs"}
board_power_w: {value: 15, source: "NVIDIA Jetson AGX Orin power mode 15W: the module power budget (CPU, GPU, DLA, memory)"}
