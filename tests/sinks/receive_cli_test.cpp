// `myoface receive` round-trips all three protocols: frames sent by UdpStreamSink over
// loopback come out of the receiver's CSV with the values sent; a malformed datagram in
// the stream is rejected with a reason and counted, and the receiver carries on.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/platform/sinks/udp_sender.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

using test::MakeLandmarks;
using test::MakeState;
using test::Split;
using test::TestRig;

constexpr int kFrames = 12;

class ReceiveCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef MYOFACE_CLI
    GTEST_SKIP() << "the myoface executable is not part of this build";
#else
    dir_ = test::TempDir();
    csv_ = dir_ + "/received.csv";
    record_ = dir_ + "/record.csv";
    port_ = test::FreeUdpPort();
#endif
  }
  void TearDown() override {
    std::remove(csv_.c_str());
    std::remove(record_.c_str());
    if (!dir_.empty()) std::remove(dir_.c_str());
  }

  /// Starts the receiver, sends one malformed datagram then kFrames frames.
  void Run(Protocol protocol, std::vector<FaceState>* sent) {
#ifdef MYOFACE_CLI
    ASSERT_TRUE(rx_.Start({MYOFACE_CLI, "receive", "--port", std::to_string(port_), "--protocol",
                           ProtocolName(protocol), "--csv", csv_, "--count",
                           std::to_string(kFrames), "--timeout", "10", "--quiet"}));
    ASSERT_TRUE(test::WaitUntilUdpBound(port_, 10.0)) << rx_.err();
    const std::string dest = "127.0.0.1:" + std::to_string(port_);
    UdpSender raw;
    ASSERT_TRUE(raw.Open(dest.c_str(), nullptr).ok());
    const uint8_t garbage[12] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', 0, 1, 2, 3, 4};
    ASSERT_TRUE(raw.Send(garbage, sizeof garbage));

    TestRig rig;
    UdpSinkConfig cfg;
    cfg.protocol = protocol;
    cfg.destination = dest.c_str();
    UdpStreamSink sink;
    ASSERT_TRUE(sink.Init(cfg, rig.names(), nullptr).ok());
    CsvRecordWriter record;
    ASSERT_TRUE(record.Open(record_.c_str(), rig.names()).ok());
    // As the run loop does: the receivers' values computed once, for the stream and the record.
    Retargeter retarget;
    ASSERT_TRUE(retarget.Init(rig.names()).ok());
    ReceiverValues values;
    for (int n = 0; n < kFrames; ++n) {
      sent->push_back(MakeState(rig, n));
      // The solver holds the last state through a lost frame; OpenSeeFace, like its own
      // tracker, sends nothing for a frame with no face to show at all.
      if (protocol == Protocol::kOpenSeeFace && !sent->back().valid) sent->back().holding = true;
      Landmarks lm = MakeLandmarks(n);
      retarget.Compute(sent->back(), &values);
      StreamFrame frame{&sent->back(), &lm, nullptr, 0};
      frame.receiver = &values;
      ASSERT_TRUE(sink.Send(frame).ok());
      ASSERT_TRUE(record.Write(sent->back(), values.arkit).ok());
    }
    ASSERT_TRUE(record.Close().ok());
    EXPECT_EQ(sink.stats().total_errors(), 0u);
    EXPECT_EQ(rx_.Wait(20.0), 0) << rx_.err();
    EXPECT_NE(rx_.err().find("rejected datagram 1 (12 bytes)"), std::string::npos) << rx_.err();
    EXPECT_NE(rx_.err().find(std::to_string(kFrames) + " frames, 1 rejected"), std::string::npos)
        << rx_.err();
#else
    (void)protocol;
    (void)sent;
#endif
  }

  std::vector<std::vector<std::string>> Rows() {
    std::vector<std::vector<std::string>> rows;
    for (const std::string& line : Split(test::ReadFile(csv_), '\n')) {
      if (!line.empty()) rows.push_back(Split(line, ','));
    }
    return rows;
  }

  std::string dir_, csv_, record_;
  uint16_t port_ = 0;
  test::Child rx_;
};

TEST_F(ReceiveCliTest, MyofaceCsvEqualsTheSendersRecord) {
  std::vector<FaceState> sent;
  Run(Protocol::kMyoface, &sent);
  const std::string received = test::ReadFile(csv_);
  ASSERT_FALSE(received.empty());
  EXPECT_EQ(received, test::ReadFile(record_))
      << "the received CSV must equal `run --record` byte for byte";
}

TEST_F(ReceiveCliTest, VmcCsvCarriesTheBlendShapesAndTracking) {
  std::vector<FaceState> sent;
  Run(Protocol::kVmc, &sent);
  auto rows = Rows();
  ASSERT_EQ(rows.size(), 1u + kFrames);
  std::vector<std::string> h = rows[0];
  ASSERT_EQ(h[0], "time");
  ASSERT_EQ(h[3], "tracking");
  ASSERT_EQ(h[4], "Joy");
  ASSERT_EQ(h[8], "A");
  ASSERT_EQ(h[13], "Blink");
  ASSERT_EQ(h[14], "Blink_L");
  for (int n = 0; n < kFrames; ++n) {
    const auto& r = rows[1 + n];
    ASSERT_EQ(r.size(), h.size());
    EXPECT_NEAR(std::stod(r[0]), sent[n].time_s, 1e-5);
    EXPECT_EQ(r[3], sent[n].valid ? "1" : "0") << "frame " << n;
    EXPECT_NEAR(std::stod(r[4]), 0.625, 1e-6);  // Joy <- happiness
    // Eye closures 0.25 (left) and 0.5 (right): Blink closes both by the common 0.25,
    // Blink_L / Blink_R add what each eye closes beyond it.
    EXPECT_NEAR(std::stod(r[13]), 0.25, 1e-6);  // Blink
    EXPECT_NEAR(std::stod(r[14]), 0.0, 1e-6);   // Blink_L
    EXPECT_NEAR(std::stod(r[15]), 0.25, 1e-6);  // Blink_R
  }
}

TEST_F(ReceiveCliTest, OpenSeeFaceCsvCarriesThePoseAndFeatures) {
  std::vector<FaceState> sent;
  Run(Protocol::kOpenSeeFace, &sent);
  auto rows = Rows();
  ASSERT_EQ(rows.size(), 1u + kFrames);
  const auto& h = rows[0];
  ASSERT_EQ(h[2], "success");
  ASSERT_EQ(h[12], "pitch");
  ASSERT_EQ(h[13], "yaw");
  ASSERT_EQ(h[30], "mouth_open");
  for (int n = 0; n < kFrames; ++n) {
    const auto& r = rows[1 + n];
    ASSERT_EQ(r.size(), h.size());
    EXPECT_NEAR(std::stod(r[0]), sent[n].time_s, 1e-6);
    EXPECT_EQ(r[2], "1") << "solved or held";
    EXPECT_NEAR(std::stod(r[3]), 640, 1e-6);     // width from the landmarks' image
    EXPECT_NEAR(std::stod(r[5]), 0.5, 1e-6);     // right eye open = 1 - 0.5
    EXPECT_NEAR(std::stod(r[6]), 0.75, 1e-6);    // left eye open = 1 - 0.25
    EXPECT_NEAR(std::stod(r[30]), 0.375, 1e-6);  // mouth_open = jaw_open
  }
}

}  // namespace
}  // namespace myoface::sinks
