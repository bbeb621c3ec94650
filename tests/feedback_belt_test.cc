#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sinks.h"

namespace wayfind::feedback {
namespace {

namespace fs = std::filesystem;

// Everything the master side of a pty has received within `wait_ms`.
std::string Drain(int fd, int wait_ms = 200) {
  std::string got;
  char buf[512];
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, wait_ms) > 0) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    got.append(buf, static_cast<size_t>(n));
    wait_ms = 50;
  }
  return got;
}

TEST(BeltLine, EncodesIntensityAndPulseRatePerMotor) {
  const BeltPattern p = BeltFor({{0.0, 0.4}, {80 * M_PI / 180, 2.5}});
  // Ahead at 0.4 m: motor 3 strong at 8 Hz; far left at 2.5 m: motor 0 weak at 1 Hz.
  EXPECT_EQ(BeltLine(p), "BELT 51 0 0 221 0 0 0 10 0 0 80 0 0 0\n")
      << "intensities 255 (1 - d / 3 m), pulse rates in tenths of Hz, docs/belt.md";
}

TEST(BeltLink, WritesPatternsToAPseudoTerminalOnChangeAndAsKeepalive) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  BeltLink belt(name, 115200, 0.2);
  const BeltPattern ahead = BeltFor({{0.0, 1.0}});
  EXPECT_TRUE(belt.Send(0.00, ahead));
  EXPECT_TRUE(belt.Send(0.05, ahead));  // unchanged, within the keepalive: nothing sent
  EXPECT_TRUE(belt.Send(0.10, ahead));
  EXPECT_EQ(Drain(master), BeltLine(ahead));
  EXPECT_TRUE(belt.Send(0.25, ahead));  // 250 ms since the last line: sent again
  EXPECT_EQ(Drain(master), BeltLine(ahead));
  const BeltPattern left = BeltFor({{70 * M_PI / 180, 0.6}});
  EXPECT_TRUE(belt.Send(0.26, left));  // changed: sent at once
  EXPECT_EQ(Drain(master), BeltLine(left));
  belt.Off(0.3);
  EXPECT_EQ(Drain(master), "BELT 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
  EXPECT_EQ(belt.lines(), 4);
  EXPECT_TRUE(belt.ok());
  // The belt is unplugged: the next write fails, the link says so and does not throw.
  ::close(master);
  ::close(slave);
  EXPECT_FALSE(belt.Send(1.0, ahead));
  EXPECT_FALSE(belt.ok());
  EXPECT_NE(belt.error().find(name), std::string::npos) << belt.error();
  EXPECT_FALSE(belt.Send(1.5, left)) << "a failed link stays failed";
}

TEST(BeltLink, WritesToAFileAndRejectsABadPathOrBaud) {
  const fs::path dir = fs::temp_directory_path() / ("wayfind_belt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "belt.txt").string();
  {
    BeltLink belt(path);
    for (int i = 1; i <= 10; ++i) belt.Send(0.1 * i, BeltFor({{0.0, 0.3 * i}}));
    belt.Off(1.0);
  }
  std::ifstream in(path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string head;
    int v = 0, fields = 0;
    words >> head;
    EXPECT_EQ(head, "BELT");
    while (words >> v) {
      EXPECT_GE(v, 0);
      EXPECT_LE(v, 255);
      ++fields;
    }
    EXPECT_EQ(fields, 14) << line;
    ++lines;
  }
  // 0.3 ... 2.4 m differ; 2.7 m is 2.4 m's pattern (intensity floor 0.2) 0.1 s later, so not
  // sent; 3 m is off; Off() always writes.
  EXPECT_EQ(lines, 10);
  try {
    BeltLink bad("/nonexistent_dir/belt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open belt /nonexistent_dir/belt"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(BeltLink(path, 1234), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wayfind::feedback
