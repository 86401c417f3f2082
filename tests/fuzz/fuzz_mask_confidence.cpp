// masks/<stem>.json confidences.
#include "fuzz_harness.hpp"
#include "glassnav/io/tum_sequence.hpp"

#include <cstdlib>

GLASSNAV_FUZZ_TARGET({
  for (const auto& [label, confidence] : glassnav::parseMaskConfidence(input, "mask.json"))
    if (label < 1 || label > 65535 || !(confidence >= 0.0 && confidence <= 1.0)) std::abort();
})
