// The inference node's own checks of its options, made before any DDS entity
// or model (the adapter's; the engine's rules are engine_test.cpp's).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "inference/inference_node.hpp"

namespace rotorguard::inference {
namespace {

// Waiting for room in the ring with a best-effort IMU reader is refused by the
// node itself, before the model is read or a DDS entity made (the model path
// here does not exist, and that is not what is reported).
TEST(InferenceNodeOptions, WaitingWhenFullNeedsTheReliableReader) {
  InferenceOptions o;
  o.model = "/nonexistent/model.rgm";
  o.imu_best_effort = true;
  o.wait_when_full = true;
  try {
    InferenceNode node(o);
    ADD_FAILURE() << "built a node that waits for a best-effort writer";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--when-full wait needs the reliable IMU reader"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rotorguard::inference
