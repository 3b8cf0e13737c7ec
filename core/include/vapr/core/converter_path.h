// The converter path the project proposes, in the one number every part sizes it by: an SM's
// converter units take one warp's worth of values, 32, a cycle in each direction. sim/ builds
// its units to that rate, gpu_model/ prices conversions at it (and gives a block format as
// many quantiser/dequantiser pairs as the rate needs), synth/'s share report costs that many
// converters per SM.
#pragma once

namespace vapr::core {

inline constexpr int kConverterValuesPerSmCycle = 32;

}  // namespace vapr::core
