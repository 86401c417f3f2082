// Scene files (docs/SCENES.md): any text is either a valid scene or a glassnav::Error.
#include "fuzz_harness.hpp"
#include "glassnav/io/scene.hpp"

GLASSNAV_FUZZ_TARGET({
  const glassnav::Scene scene = glassnav::parseScene(input, "fuzz.json");
  // A scene that loads must survive a round trip.
  glassnav::parseScene(glassnav::sceneToJson(scene), "roundtrip.json");
})
