// The serial ADC line protocol: arbitrary bytes, split at arbitrary points, never yield a bogus sample.
#include "fuzz_harness.hpp"
#include "glassnav/contact/line_protocol.hpp"

#include <cmath>
#include <cstdlib>

GLASSNAV_FUZZ_TARGET({
  if (input.empty()) return 0;
  glassnav::LineProtocolConfig cfg;
  cfg.modules = 1 + static_cast<unsigned char>(input[0]) % 4;
  glassnav::LineParser parser(cfg);
  std::vector<glassnav::ContactSample> samples;
  // The first byte also chooses the chunk size, so line reassembly across reads is exercised.
  const std::size_t chunk = 1 + static_cast<unsigned char>(input[0]) / 4 % 17;
  for (std::size_t i = 1; i < input.size(); i += chunk)
    parser.feed(input.data() + i, std::min(chunk, input.size() - i), static_cast<double>(i), samples);
  for (const auto& s : samples) {
    if (static_cast<int>(s.values.size()) != cfg.modules) std::abort();
    for (double v : s.values)
      if (!(v >= 0.0 && v <= cfg.reference_voltage)) std::abort();
  }
  std::vector<std::int64_t> counts;
  glassnav::parseCountLine(input, cfg.modules, 4095, counts);
})
