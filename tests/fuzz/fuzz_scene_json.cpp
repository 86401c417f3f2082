// Scene files (docs/SCENES.md): any text is either a valid scene or a glassnav::Error.
#include "fuzz_harness.hpp"
#include "glassnav/io/scene.hpp"

#include <cstdlib>

GLASSNAV_FUZZ_TARGET({
  const glassnav::Scene scene = glassnav::parseScene(input, "fuzz.json");
  // A scene that loads must survive a round trip; an Error there is a bug, not bad input.
  try {
    glassnav::parseScene(glassnav::sceneToJson(scene), "roundtrip.json");
  } catch (const glassnav::Error&) {
    std::abort();
  }
})
