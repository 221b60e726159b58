#pragma once
// The angle constants, once. Each float constant is its double rounded once to float,
// which is what every copy this replaced held (a literal of 16-20 digits with an f, or a
// float quotient such as 3.14159265358979f / 180.0f): the values are bit for bit the
// same, so nothing computed from them changed. tests/common/rotation_test.cpp checks it.

namespace myoface {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = kPi / 2.0;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

constexpr float kPiF = static_cast<float>(kPi);
constexpr float kHalfPiF = static_cast<float>(kHalfPi);
constexpr float kDegToRadF = static_cast<float>(kDegToRad);
constexpr float kRadToDegF = static_cast<float>(kRadToDeg);

}  // namespace myoface
