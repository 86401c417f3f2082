// A sequence's camera.json.
#include "fuzz_harness.hpp"
#include "glassnav/io/tum_sequence.hpp"

#include <cstdlib>

GLASSNAV_FUZZ_TARGET({
  const glassnav::SequenceCamera camera = glassnav::parseCameraJson(input, "camera.json");
  // A camera that parses is valid: validate() must not throw.
  try {
    camera.validate();
  } catch (const glassnav::Error&) {
    std::abort();
  }
})
