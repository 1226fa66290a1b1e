// Small float vectors for scene geometry and shading. Kept header-only and free of third-party
// headers so that scene and renderer public headers stay light.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace codedvo::scenes {

struct Vec2f {
  float x = 0.0f;
  float y = 0.0f;
};

struct Vec3f {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;

  float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

inline Vec3f operator+(Vec3f a, Vec3f b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3f operator-(Vec3f a, Vec3f b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3f operator-(Vec3f a) {
  return {-a.x, -a.y, -a.z};
}
inline Vec3f operator*(Vec3f a, Vec3f b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
inline Vec3f operator*(Vec3f a, float s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline Vec3f operator*(float s, Vec3f a) {
  return a * s;
}
inline Vec3f operator/(Vec3f a, float s) {
  return a * (1.0f / s);
}
inline Vec3f& operator+=(Vec3f& a, Vec3f b) {
  return a = a + b;
}
inline Vec3f& operator*=(Vec3f& a, Vec3f b) {
  return a = a * b;
}
inline Vec3f& operator*=(Vec3f& a, float s) {
  return a = a * s;
}
inline float Dot(Vec3f a, Vec3f b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3f Cross(Vec3f a, Vec3f b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float Length(Vec3f a) {
  return std::sqrt(Dot(a, a));
}
// a / |a|, or a unchanged when it is zero.
inline Vec3f Normalize(Vec3f a) {
  const float len = Length(a);
  return len > 0.0f ? a / len : a;
}
inline Vec3f Min(Vec3f a, Vec3f b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3f Max(Vec3f a, Vec3f b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
// The IEEE-754 bit pattern of f (distinguishes -0 from 0; hashable).
inline uint32_t FloatBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

inline float MaxComponent(Vec3f a) {
  return std::max(a.x, std::max(a.y, a.z));
}
inline float Average(Vec3f a) {
  return (a.x + a.y + a.z) / 3.0f;
}

}  // namespace codedvo::scenes
