// examples/06_serial_adc_loop end to end: a 30 Hz RGB-D recording rendered from the corridor scene, the
// ADC protocol streamed at 1 kHz into a real pseudo-terminal with one bump on module 0. Asserts outcomes
// only (every frame through, the events with their poses), never timing.
#if defined(GLASSNAV_SERIAL_LOOP_EXAMPLE) && defined(GLASSNAV_RENDER_TOOL)

#include "glassnav/geometry/pose_buffer.hpp"

#include "contact_test_support.hpp"
#include "shell_tool.hpp"
#include "spawn.hpp"

#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <fstream>
#include <regex>
#include <sstream>

using namespace glassnav;
using namespace glassnav::test;

namespace {

std::string slurp(const std::filesystem::path& path) {
  return test::readText(path);
}

// data/scenes/corridor.traj.txt (10 Hz) resampled at 30 Hz over its first `seconds`, through PoseBuffer.
int writeTrajectory30Hz(const std::filesystem::path& out, double seconds) {
  std::ifstream in(std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/corridor.traj.txt");
  PoseBufferConfig c;
  c.max_gap = 0.2;
  PoseBuffer poses(c);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t, x, y, z, qx, qy, qz, qw;
    ls >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    poses.add(t, T);
  }
  std::ofstream f(out);
  f.precision(9);
  int n = 0;
  for (double t = 0.0; t <= seconds + 1e-9; t = ++n / 30.0) {
    const Eigen::Isometry3d T = *poses.at(t);
    const Eigen::Quaterniond q(T.linear());
    f << t << ' ' << T.translation().x() << ' ' << T.translation().y() << ' ' << T.translation().z() << ' '
      << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  return n;
}

int wait(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("06_serial_adc_loop: replayed RGB-D, the serial ADC on a pty, poses at the events' times",
          "[contact][serial][example]") {
  TempDir dir;
  const int frames = writeTrajectory30Hz(dir.path / "traj.txt", 6.0);
  REQUIRE(frames == 181);
  const std::string seq = (dir.path / "seq").string();
  REQUIRE(wait(spawnProcess({GLASSNAV_RENDER_TOOL, std::string(GLASSNAV_SOURCE_DIR) + "/data/scenes/corridor.json",
                             "--trajectory", (dir.path / "traj.txt").string(), "--out", seq, "--width", "320",
                             "--height", "240", "--fx", "168.6", "--fy", "168.6", "--cx", "159.5", "--cy",
                             "119.5", "--quiet"},
                            (dir.path / "render.out").string(), (dir.path / "render.err").string())) == 0);

  Pty pty;
  const pid_t pid = spawnProcess({GLASSNAV_SERIAL_LOOP_EXAMPLE, seq, pty.path, "11.0", "0.0", "1.5"},
                                 (dir.path / "out.txt").string(), (dir.path / "err.txt").string());
  REQUIRE(pid > 0);
  // The ADC: 1 kHz lines in 4 ms chunks, 1500 ± 2 counts at rest; one 150 ms bump of +400 counts on
  // module 0 starting 4 s in (the camera starts 1.5 s in and runs 6 s).
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-2, 2);
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  pid_t done = 0;
  for (long k = 0; (done = ::waitpid(pid, &status, WNOHANG)) == 0; ++k) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t > 20.0) break;
    std::string chunk;
    for (int i = 0; i < 4; ++i) {
      const bool bump = t >= 4.0 && t < 4.15;
      chunk += line({1500 + noise(rng) + (bump ? 400 : 0), 1500 + noise(rng)});
    }
    pty.write(chunk);
    std::this_thread::sleep_until(start + std::chrono::microseconds(4000 * (k + 1)));
  }
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL("the example did not finish within 20 s");
  }
  const std::string out = slurp(dir.path / "out.txt");
  INFO(out.substr(out.size() > 3000 ? out.size() - 3000 : 0) << slurp(dir.path / "err.txt"));
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);

  std::smatch m;
  REQUIRE(std::regex_search(out, m, std::regex("frames: (\\d+) processed, (\\d+) dropped")));
  CHECK(std::stoi(m[1]) + std::stoi(m[2]) == frames);  // none lost silently
  CHECK(std::stoi(m[1]) > 0);
  CHECK(out.find("detector calibrated") != std::string::npos);
  CHECK(out.find("contact events: 1 contact, 1 release, 0 fault, 0 without a pose") != std::string::npos);
  // The body pose of the contact, interpolated at its time: on the recorded path (x from 0.6 m on, 1.45 m
  // high with the camera 0.1 m ahead of the centre).
  REQUIRE(std::regex_search(out, m, std::regex("contact event: contact on module 0 at t = ([0-9.]+) s, body at "
                                               "\\(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\\)")));
  CHECK(std::stod(m[1]) > 1.5);  // after the first pose (the example's clock starts when it is ready)
  CHECK(std::stod(m[2]) > 0.4);
  CHECK(std::stod(m[2]) < 6.0);
  CHECK(std::stod(m[4]) == Approx(1.45).margin(0.05));
  // Not touching, so the navigator counts the contact as unexpected; it mapped the corridor's glass.
  REQUIRE(std::regex_search(out, m, std::regex("navigator: (\\d+) surfaces, \\d+ new trajectories, (\\d+) "
                                               "unexpected contacts")));
  CHECK(std::stoi(m[1]) >= 1);
  CHECK(std::stoi(m[2]) == 1);
}

#endif
