#include "common/tracking.h"

#include "common/hid_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "common/hid_report.h"

namespace glcave::tracking {
namespace {

TEST(PoseLog, CsvAndJsonLinesAreReadAndInterpolated) {
  const char* csv =
      "t,x,y,z,qx,qy,qz,qw\n"
      "0.0, 0, 1.7, 0, 0, 0, 0, 1\n"
      "1.0, 1, 1.7, 0, 0, 0.7071067811865476, 0, 0.7071067811865476\n";
  std::string err;
  auto log = parsePoseLog(csv, "head.csv", QuatOrder::kXyzw, &err);
  ASSERT_TRUE(log) << err;
  ASSERT_EQ(log->poses.size(), 2u);
  Pose mid = samplePoseLog(*log, 500'000, false);
  EXPECT_NEAR(mid.position.x, 0.5, 1e-12);
  // Half of a 90 degree yaw.
  EXPECT_NEAR(glm::angle(mid.orientation), M_PI / 4, 1e-9);
  Pose after = samplePoseLog(*log, 5'000'000, false);  // holds the last pose
  EXPECT_NEAR(after.position.x, 1.0, 1e-12);
  Pose looped = samplePoseLog(*log, 1'250'000, true);
  EXPECT_NEAR(looped.position.x, 0.25, 1e-12);

  const char* jsonl =
      "{\"t\": 0.0, \"p\": [0, 1.6, 0], \"q\": [1, 0, 0, 0]}\n"
      "{\"t\": 0.5, \"p\": [0, 1.6, -1], \"q\": [1, 0, 0, 0]}\n";
  auto j = parsePoseLog(jsonl, "head.jsonl", QuatOrder::kWxyz, &err);
  ASSERT_TRUE(j) << err;
  EXPECT_NEAR(samplePoseLog(*j, 250'000, false).position.z, -0.5, 1e-12);
}

TEST(PoseLog, BadLinesAreNamedWithFileAndLine) {
  std::string err;
  EXPECT_FALSE(parsePoseLog("0,0,0,0,0,0,0,1\n0.5,1,2\n", "h.csv", QuatOrder::kXyzw, &err));
  EXPECT_EQ(err, "h.csv:2: expected 8 fields (t,x,y,z,q0,q1,q2,q3), got 3");
  EXPECT_FALSE(
      parsePoseLog("1,0,0,0,0,0,0,1\n0.5,0,0,0,0,0,0,1\n", "h.csv", QuatOrder::kXyzw, &err));
  EXPECT_EQ(err, "h.csv:2: time does not increase");
  EXPECT_FALSE(parsePoseLog("0,0,0,0,0,0,0,2\n", "h.csv", QuatOrder::kXyzw, &err));
  EXPECT_NE(err.find("h.csv:1: quaternion is not unit length"), std::string::npos);
  EXPECT_FALSE(parsePoseLog("{\"t\": 0, \"p\": [0, 0]}\n", "h.jsonl", QuatOrder::kXyzw, &err));
  EXPECT_EQ(err, "h.jsonl:1: \"p\" must be [x, y, z]");
  EXPECT_FALSE(parsePoseLog("# only a comment\n", "h.csv", QuatOrder::kXyzw, &err));
  EXPECT_EQ(err, "h.csv: no samples");
  EXPECT_FALSE(loadPoseLog("/nonexistent.csv", QuatOrder::kXyzw, &err));
  EXPECT_EQ(err, "/nonexistent.csv: cannot open the pose log");
}

TEST(PoseSources, FixedAndCircle) {
  Pose p{{0, 1.7, 0.3}, glm::angleAxis(0.5, glm::dvec3(0, 1, 0))};
  auto fixed = fixedSource(p);
  EXPECT_EQ(fixed->at(123456).position, p.position);
  auto circle = circlePath({0, 1.7, 0}, 0.5, 4.0);
  for (int64_t t = 0; t < 4'000'000; t += 250'000) {
    Pose q = circle->at(t);
    glm::dvec3 flat(q.position.x, 0, q.position.z);
    EXPECT_NEAR(glm::length(flat), 0.5, 1e-9);
    // It looks at the centre: its -z axis points from the head to the centre.
    glm::dvec3 forward = q.orientation * glm::dvec3(0, 0, -1);
    glm::dvec3 to = glm::normalize(glm::dvec3(0, q.position.y, 0) - q.position);
    EXPECT_NEAR(glm::dot(glm::normalize(glm::dvec3(forward.x, 0, forward.z)),
                         glm::normalize(glm::dvec3(to.x, 0, to.z))),
                1.0, 1e-9);
  }
}

// Builds an HDK report: version, sequence, four int16 Q1.14 values.
std::vector<uint8_t> hdkReport(uint8_t version, const double raw[4], size_t size = 32) {
  std::vector<uint8_t> r(size, 0);
  r[0] = version;
  r[1] = 7;
  for (int k = 0; k < 4; ++k) {
    auto v = static_cast<int16_t>(std::lround(raw[k] * 16384));
    r[2 + 2 * static_cast<size_t>(k)] = static_cast<uint8_t>(v & 0xFF);
    r[3 + 2 * static_cast<size_t>(k)] = static_cast<uint8_t>((v >> 8) & 0xFF);
  }
  return r;
}

TEST(HidReport, OsvrHdkReportsDecodeToTheExpectedPoses) {
  const HidLayout& l = osvrHdkLayout();
  std::string err;
  // Identity.
  double id[4] = {0, 0, 0, 1};
  auto p = decodeHidReport(l, hdkReport(1, id), &err);
  ASSERT_TRUE(p) << err;
  EXPECT_NEAR(p->orientation.w, 1, 1e-4);
  // A 90 degree turn about the device's k axis, raw (0, 0, s, s), is a turn about the
  // tracker's y axis: y = raw[2], z = -raw[1].
  double s = std::sqrt(0.5);
  double yaw[4] = {0, 0, s, s};
  p = decodeHidReport(l, hdkReport(2, yaw, 16), &err);
  ASSERT_TRUE(p) << err;
  EXPECT_NEAR(p->orientation.y, s, 1e-4);
  EXPECT_NEAR(p->orientation.z, 0, 1e-4);
  EXPECT_NEAR(p->orientation.w, s, 1e-4);
  // Raw y maps to tracker -z.
  double pitch[4] = {0, s, 0, s};
  p = decodeHidReport(l, hdkReport(3, pitch), &err);
  ASSERT_TRUE(p) << err;
  EXPECT_NEAR(p->orientation.z, -s, 1e-4);
}

// The live source's thread over a reader standing in for the device (no HID device here):
// reports are decoded in order, a bad one is counted and skipped, the position is the one
// given, and when the device goes the last pose is held and said.
TEST(HidSource, TheLatestGoodReportIsThePoseAndAGoneDeviceHoldsIt) {
  const double s = std::sqrt(0.5);
  const double id[4] = {0, 0, 0, 1}, yaw[4] = {0, 0, s, s}, zero[4] = {0, 0, 0, 0};
  std::vector<std::vector<uint8_t>> reports = {hdkReport(1, id), hdkReport(1, zero),
                                               hdkReport(2, yaw, 16)};
  std::mutex mu;
  size_t next = 0;
  bool release = false;  // the device "goes" only once the test has looked
  ReportReader read = [&](uint8_t* buf, size_t size, int) -> int {
    std::lock_guard<std::mutex> lock(mu);
    if (next < reports.size()) {
      const auto& r = reports[next++];
      std::memcpy(buf, r.data(), std::min(size, r.size()));
      return static_cast<int>(r.size());
    }
    return release ? -1 : 0;
  };
  auto src = hidReportSource(osvrHdkLayout(), read, {0.1, 1.6, 0.2}, "osvr-hdk test");
  for (int k = 0; k < 200 && src->describe().find("2 reports") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  Pose p = src->at(0);
  EXPECT_EQ(p.position, glm::dvec3(0.1, 1.6, 0.2));
  EXPECT_NEAR(p.orientation.y, s, 1e-4);  // the last good one: the yaw
  EXPECT_NEAR(p.orientation.w, s, 1e-4);
  EXPECT_NE(src->describe().find("2 reports, 1 refused, e.g. OSVR HDK report: quaternion length 0"),
            std::string::npos)
      << src->describe();
  {
    std::lock_guard<std::mutex> lock(mu);
    release = true;
  }
  for (int k = 0; k < 200 && src->describe().find("gone") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_NE(src->describe().find("the device is gone, holding the last pose"), std::string::npos);
  EXPECT_NEAR(src->at(1'000'000).orientation.y, s, 1e-4);
}

TEST(HidSource, SpecsAndAMissingDeviceAreOneLine) {
  std::string err;
  auto spec = parseHidSpec("osvr-hdk:/dev/hidraw7", &err);
  ASSERT_TRUE(spec) << err;
  EXPECT_EQ(spec->profile, "osvr-hdk");
  EXPECT_EQ(spec->device, "/dev/hidraw7");
  EXPECT_FALSE(parseHidSpec("osvr-hdk:", &err));
  EXPECT_NE(err.find("expected PROFILE or PROFILE:/dev/hidrawN"), std::string::npos);
  EXPECT_FALSE(parseHidSpec("vive", &err));
  EXPECT_EQ(err, "hid: unknown profile 'vive' (known: osvr-hdk)");
  // hidapi is installed (libhidapi-hidraw0), but there is no such device on this machine.
  EXPECT_FALSE(openHidSource({"osvr-hdk", "/nonexistent/hidraw"}, {0, 1.7, 0}, &err));
  EXPECT_TRUE(err.find("cannot open /nonexistent/hidraw") != std::string::npos ||
              err.find("cannot be loaded") != std::string::npos)
      << err;
}

TEST(HidReport, BadReportsAreRefusedWithAReason) {
  const HidLayout& l = osvrHdkLayout();
  std::string err;
  double id[4] = {0, 0, 0, 1};
  EXPECT_FALSE(decodeHidReport(l, std::vector<uint8_t>(8, 0), &err));
  EXPECT_EQ(err, "OSVR HDK report: 8 bytes, expected 16..32");
  EXPECT_FALSE(decodeHidReport(l, hdkReport(9, id), &err));
  EXPECT_EQ(err, "OSVR HDK report: version 9 not in 1..3");
  double zero[4] = {0, 0, 0, 0};
  EXPECT_FALSE(decodeHidReport(l, hdkReport(1, zero), &err));
  EXPECT_NE(err.find("quaternion length 0"), std::string::npos);
}

}  // namespace
}  // namespace glcave::tracking

namespace glcave::tracking {
namespace {

TEST(TrackingHands, HandBesideFollowsTheHeadInItsFrame) {
  Pose head;
  head.position = {1, 1.7, 2};
  head.orientation = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 1, 0));  // looks along -x
  auto right = handBeside(fixedSource(head), true);
  auto left = handBeside(fixedSource(head), false);
  for (int64_t t : {0LL, 500000LL, 1300000LL}) {
    Pose r = right->at(t), l = left->at(t);
    // Turned to look along -x, the head's right is -z and its front is -x.
    EXPECT_NEAR(r.position.z, 2 - 0.22, 1e-9);
    EXPECT_NEAR(l.position.z, 2 + 0.22, 1e-9);
    EXPECT_NEAR(r.position.x, 1 - 0.25, 1e-9);
    EXPECT_LT(r.position.y, 1.7 - 0.29);  // 0.4 below, swinging by 0.1
    EXPECT_GT(r.position.y, 1.7 - 0.51);
    EXPECT_NEAR(std::fabs(glm::dot(r.orientation, head.orientation)), 1, 1e-12);
  }
  // The swing: a quarter period (0.5 s) moves the left hand up by 0.1 m; the hands are half
  // a period apart.
  EXPECT_NEAR(left->at(500000).position.y - left->at(0).position.y, 0.1, 1e-9);
  EXPECT_NEAR(left->at(500000).position.y + right->at(500000).position.y, 2 * (1.7 - 0.4), 1e-9);
  EXPECT_NE(right->describe().find("right hand beside"), std::string::npos);
}

}  // namespace
}  // namespace glcave::tracking

namespace glcave::tracking {
namespace {

TEST(TrackingEnvironment, TheShimsHeadAndHandsFromItsVariables) {
  const char* vars[] = {"GLCAVE_HEAD_LOG",   "GLCAVE_HEAD",      "GLCAVE_HEAD_PATH",
                        "GLCAVE_HEAD_ORDER", "GLCAVE_HAND_LEFT", "GLCAVE_HAND_RIGHT"};
  for (const char* v : vars) unsetenv(v);
  auto none = sourcesFromEnvironment();
  EXPECT_FALSE(none.head || none.left || none.right);
  EXPECT_TRUE(none.errors.empty());

  setenv("GLCAVE_HEAD", "0.1,1.6,0.2", 1);
  setenv("GLCAVE_HAND_LEFT", "path", 1);
  setenv("GLCAVE_HAND_RIGHT", "0.3,1.1,-0.2", 1);
  auto env = sourcesFromEnvironment();
  ASSERT_TRUE(env.head && env.left && env.right);
  EXPECT_TRUE(env.errors.empty());
  EXPECT_NEAR(env.head->at(0).position.y, 1.6, 1e-12);
  EXPECT_NEAR(env.right->at(0).position.z, -0.2, 1e-12);
  // The 'path' hand is beside the head it was given: 0.22 left, 0.4 (+-0.1) below, ahead.
  Pose l = env.left->at(0);
  EXPECT_NEAR(l.position.x, 0.1 - 0.22, 1e-9);
  EXPECT_NEAR(l.position.z, 0.2 - 0.25, 1e-9);

  // A fixed head with its orientation (w, x, y, z), as glcave run passes a config's fixed
  // tracker: 90 degrees about y, not normalised in the text.
  setenv("GLCAVE_HEAD", "0.1,1.6,0.2,2,0,2,0", 1);
  auto turned = sourcesFromEnvironment();
  ASSERT_TRUE(turned.head);
  EXPECT_TRUE(turned.errors.empty());
  Pose t = turned.head->at(0);
  EXPECT_NEAR(t.position.z, 0.2, 1e-12);
  glm::dvec3 fwd = t.orientation * glm::dvec3(0, 0, -1);
  EXPECT_NEAR(fwd.x, -1, 1e-9);
  EXPECT_NEAR(fwd.z, 0, 1e-9);
  for (const char* bad_pose : {"0,1,0,0,0,0,0", "0,1,0,1,0", "0,1,0,1,0,0,0,7", "0,1,nan"}) {
    setenv("GLCAVE_HEAD", bad_pose, 1);
    auto refused = sourcesFromEnvironment();
    EXPECT_FALSE(refused.head) << bad_pose;
    ASSERT_EQ(refused.errors.size(), 1u) << bad_pose;
    EXPECT_NE(refused.errors[0].find("expected x,y,z in metres, or x,y,z,w,qx,qy,qz"),
              std::string::npos)
        << refused.errors[0];
  }

  setenv("GLCAVE_HEAD", "here", 1);
  setenv("GLCAVE_HAND_RIGHT", "log:/nonexistent/hand.csv", 1);
  auto bad = sourcesFromEnvironment();
  EXPECT_FALSE(bad.head);
  EXPECT_FALSE(bad.right);
  ASSERT_EQ(bad.errors.size(), 2u);
  EXPECT_NE(bad.errors[0].find("GLCAVE_HEAD=here: expected x,y,z"), std::string::npos);
  EXPECT_NE(bad.errors[1].find("GLCAVE_HAND_RIGHT=log:/nonexistent/hand.csv"), std::string::npos);
  for (const char* v : vars) unsetenv(v);
}

}  // namespace
}  // namespace glcave::tracking
