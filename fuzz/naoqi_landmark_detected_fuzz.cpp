// parseLandmarkDetected on a value tree decoded from the bytes (lists, ints, floats with NaN,
// Inf, huge and denormal values, strings, accessors that throw), then every mark through
// observeNaomark: each step either fails with a message that names the value's path, or gives
// marks inside NAOqi's documented ranges and observations with finite positions and covariances.
#include "support/fake_naoqi_value.hpp"
#include "support/fuzz_input.hpp"

#include <comap/adapters/naoqi_convert.hpp>
#include <comap/core/naomark.hpp>

#include <vector>

namespace {

using comap::test::FakeValue;

FakeValue decode(comap::fuzz::FuzzInput& in, int depth) {
  const std::uint8_t kind = in.byte() % 16;
  if (kind < 6 && depth < 5) {
    std::vector<FakeValue> elements(in.count(7), FakeValue(0));
    for (auto& element : elements) element = decode(in, depth + 1);
    return FakeValue::list(std::move(elements));
  }
  if (kind < 9) return FakeValue(static_cast<int>(in.int32()));
  if (kind < 14) return FakeValue(in.number());
  if (kind < 15) return FakeValue(in.text(12).c_str());
  return FakeValue(FakeValue::Throwing{});
}

template <typename Scalar> void checkImage(const FakeValue& value) {
  const auto image = comap::naoqi::parseLandmarkDetected<Scalar>(value);
  if (!image) {
    COMAP_FUZZ_CHECK(image.error().message.rfind("LandmarkDetected", 0) == 0);
    return;
  }
  for (const auto& mark : image->marks) {
    COMAP_FUZZ_CHECK(std::abs(mark.alpha) <= comap::pi<Scalar> / 2 && std::abs(mark.beta) <= comap::pi<Scalar> / 2);
    COMAP_FUZZ_CHECK(mark.size_x > Scalar(0) && mark.size_x < comap::pi<Scalar>);
    COMAP_FUZZ_CHECK(mark.T_robot_camera.matrix().allFinite());
    const auto observation = comap::observeNaomark(mark, Scalar(0.155));
    if (!observation) continue;
    COMAP_FUZZ_CHECK(observation->p_robot.allFinite());
    COMAP_FUZZ_CHECK(comap::fuzz::isCovariance(observation->covariance));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  comap::fuzz::FuzzInput in(data, size);
  const FakeValue value = decode(in, 0);
  checkImage<double>(value);
  checkImage<float>(value);
  return 0;
}
